// Forwarding header: the design-method registry moved to coevo/certificate/methods.hpp
// (certificate::Method, MethodRegistry, CertifiedGain, Design). The old names stay as aliases.
#pragma once
#include "coevo/certificate/methods.hpp"
#include "coevo/dynamics/case_study.hpp"

namespace coevo::coevolution {

using CertifiedGain = certificate::CertifiedGain;
using PreparedMethod = certificate::PreparedMethod;
using CertificateMethod = certificate::Method;
using CertificateRegistry = certificate::MethodRegistry;
using Design = certificate::Design;
using DesignSettings = certificate::DesignSettings;
using certificate::design;
using certificate::frontier;

inline void register_builtin_certificate_methods(CertificateRegistry& registry) {
  certificate::register_builtin_methods(registry);
}
[[nodiscard]] inline CertificateRegistry builtin_certificate_methods() { return certificate::builtin_methods(); }

}  // namespace coevo::coevolution
