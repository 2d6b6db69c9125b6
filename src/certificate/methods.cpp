// The design-method registry and the designs built on largest_omega (coevo/certificate/methods.hpp).
#include "coevo/certificate/methods.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/search.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "common.hpp"

namespace coevo::certificate {

std::optional<std::string> DesignSettings::validate() const {
  std::ostringstream os;
  if (!(rho_start >= 0 && rho_start < 1)) os << "rho_start must lie in [0, 1), got " << rho_start;
  else if (!(rho_step > 0 && rho_step < 1)) os << "rho_step must lie in (0, 1), got " << rho_step;
  else if (!(omega_min > 0 && omega_min <= 1)) os << "omega_min must lie in (0, 1], got " << omega_min;
  else return std::nullopt;
  return os.str();
}

void MethodRegistry::add(Method method) {
  if (method.name.empty()) throw invalid_input("MethodRegistry::add: the method name is empty");
  if (!method.largest_omega)
    throw invalid_input("MethodRegistry::add: method '" + method.name + "' has no largest_omega function");
  if (find(method.name)) throw invalid_input("MethodRegistry::add: method '" + method.name + "' is already registered");
  m_methods.push_back(std::move(method));
}

PreparedMethod Method::for_instance(const dynamics::MarketInstance& inst) const {
  if (prepare) return prepare(inst);
  PreparedMethod p;
  p.largest_omega = [this, &inst](double rho) { return largest_omega(inst, rho); };
  return p;
}

const Method* MethodRegistry::find(const std::string& name) const {
  for (const auto& m : m_methods)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& m : m_methods) out.push_back(m.name);
  return out;
}

MethodRegistry builtin_methods() {
  MethodRegistry r;
  register_builtin_methods(r);
  return r;
}

PreparedMethod Method::for_problem(const LightTouchProblem& p) const {
  if (!prepare_general) throw invalid_input("design method '" + name + "': " + not_applicable);
  return prepare_general(p);
}

namespace {

/// The per-test hook of design() and frontier(): the verbose line and the callback. Returns false
/// when the callback asks to stop.
class TestHook {
 public:
  TestHook(const DesignSettings& s, std::string method) : m_s(s), m_method(std::move(method)) {}
  bool operator()(const CertifiedGain& g) {
    ++m_tests;
    if (!m_s.verbose && !m_s.callback) return true;
    const DesignInfo info{m_method, g.rho, g.verified ? g.omega : 0.0, g.verified, g.status, m_tests, m_timer.seconds()};
    if (m_s.verbose)
      log_stream(m_s.log) << "design " << (m_method.empty() ? "?" : m_method) << ": test " << info.tests
                          << " rho = " << info.rho << " omega = " << info.omega
                          << (info.verified ? " verified" : " not certified") << " (" << info.elapsed_s << " s)\n";
    return !m_s.callback || m_s.callback(info);
  }
  [[nodiscard]] int tests() const { return m_tests; }
  [[nodiscard]] std::string stop_message() const {
    return "stopped by the callback after " + std::to_string(m_tests) + (m_tests == 1 ? " test" : " tests");
  }

 private:
  const DesignSettings& m_s;
  std::string m_method;
  Timer m_timer;
  int m_tests = 0;
};

/// design() on a prepared method; `spectral_radius()` is asked only when the set-up did not
/// compute it and the scan starts at it.
template <class SpectralRadius>
Design design_prepared(const PreparedMethod& prepared, const std::string& method_name, const DesignSettings& s,
                       std::optional<double> rho, const SpectralRadius& spectral_radius) {
  if (auto err = s.validate()) throw invalid_input("DesignSettings: " + *err);
  if (!prepared.largest_omega) throw invalid_input("design: the prepared method '" + method_name + "' has no largest_omega");
  Timer timer;
  Design d;
  d.method = method_name;
  TestHook hook(s, method_name);
  const auto& largest_omega = prepared.largest_omega;
  // omega_min is the grid search's threshold (alg:bisection's epsilon); at a given rho the design
  // is whatever the method certified there, however small. A test's certified point is kept even
  // when the callback then stops the design (it was verified before the stop).
  auto take = [&](const CertifiedGain& g, double threshold) {
    ++d.evaluations;
    d.status = g.status;
    d.message = g.message;
    const bool accepted = g.verified && g.omega > 0.0 && g.omega >= threshold;
    if (accepted) {
      d.found = true;
      d.omega = g.omega;
      d.rho = g.rho;
      d.verified = g.verified;
    }
    if (!hook(g)) {
      d.status = Status::Interrupted;
      d.message = hook.stop_message() + (accepted ? " (the last test certified this point)" : "");
      return search::Verdict::Stop;
    }
    return accepted ? search::Verdict::Accept : search::Verdict::Reject;
  };
  if (rho) {
    if (!(*rho > 0 && *rho <= 1)) {
      std::ostringstream os;
      os << "design: rho must lie in (0, 1], got " << *rho;
      throw invalid_input(os.str());
    }
    (void)take(largest_omega(*rho), 0.0);
    if (!d.found) {
      d.rho = *rho;
      d.omega = 0.0;
    }
  } else {
    // paper alg:bisection: the smallest rho on the grid with a certified omega >= omega_min
    double r0 = s.rho_start;
    if (s.start_at_spectral_radius) {
      const double sr = std::isnan(prepared.spectral_radius) ? spectral_radius() : prepared.spectral_radius;
      d.spectral_radius = sr;
      r0 = search::scan_start(r0, s.rho_step, sr);
    }
    const auto scan =
        search::scan_rho(r0, s.rho_step, [&](double r) { return take(largest_omega(r), s.omega_min); });
    if (!d.found && !scan.stopped)
      d.message = "no omega >= " + std::to_string(s.omega_min) + " certified for any rho < 1";
  }
  d.time_s = timer.seconds();
  return d;
}

std::vector<CertifiedGain> frontier_prepared(const PreparedMethod& prepared, const std::vector<double>& rhos,
                                             const DesignSettings& s, const std::string& method_name) {
  if (!prepared.largest_omega) throw invalid_input("frontier: the prepared method has no largest_omega");
  TestHook hook(s, method_name);
  auto out = search::frontier_until(rhos, prepared.largest_omega, [&](const CertifiedGain& g) { return hook(g); });
  for (std::size_t k = out.size(); k < rhos.size(); ++k)  // not tested: the callback stopped the frontier
    out.push_back(CertifiedGain{rhos[k], 0.0, false, Status::Interrupted, hook.stop_message(), 0.0});
  return out;
}

}  // namespace

Design design(const PreparedMethod& prepared, const std::string& method_name, const dynamics::MarketInstance& inst,
              const DesignSettings& s, std::optional<double> rho) {
  return design_prepared(prepared, method_name, s, rho, [&] { return dynamics::spectral_radius(inst.A_F); });
}

Design design(const PreparedMethod& prepared, const std::string& method_name, const LightTouchProblem& p,
              const DesignSettings& s, std::optional<double> rho) {
  return design_prepared(prepared, method_name, s, rho, [&] { return detail::spectral_radius_dense(p.A); });
}

Design design(const Method& method, const dynamics::MarketInstance& inst, const DesignSettings& s,
              std::optional<double> rho) {
  if (auto err = s.validate()) throw invalid_input("DesignSettings: " + *err);
  Timer timer;
  Design d = design(method.for_instance(inst), method.name, inst, s, rho);
  d.time_s = timer.seconds();  // with the set-up
  return d;
}

Design design(const Method& method, const LightTouchProblem& p, const DesignSettings& s, std::optional<double> rho) {
  if (auto err = s.validate()) throw invalid_input("DesignSettings: " + *err);
  Timer timer;
  Design d = design(method.for_problem(p), method.name, p, s, rho);
  d.time_s = timer.seconds();  // with the set-up
  return d;
}

std::vector<CertifiedGain> frontier(const Method& method, const dynamics::MarketInstance& inst,
                                    const std::vector<double>& rhos, const DesignSettings& s) {
  return frontier_prepared(method.for_instance(inst), rhos, s, method.name);
}

std::vector<CertifiedGain> frontier(const Method& method, const LightTouchProblem& p, const std::vector<double>& rhos,
                                    const DesignSettings& s) {
  return frontier_prepared(method.for_problem(p), rhos, s, method.name);
}

std::vector<CertifiedGain> frontier(const PreparedMethod& prepared, const std::vector<double>& rhos,
                                    const DesignSettings& s, const std::string& method_name) {
  return frontier_prepared(prepared, rhos, s, method_name);
}

}  // namespace coevo::certificate
