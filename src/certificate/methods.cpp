// The design-method registry and the designs built on largest_omega (coevo/certificate/methods.hpp).
#include "coevo/certificate/methods.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coevo/core/errors.hpp"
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
  const auto& largest_omega = prepared.largest_omega;
  // omega_min is the grid search's threshold (alg:bisection's epsilon); at a given rho the design
  // is whatever the method certified there, however small
  auto take = [&](const CertifiedGain& g, double threshold) {
    ++d.evaluations;
    d.status = g.status;
    d.message = g.message;
    if (g.verified && g.omega > 0.0 && g.omega >= threshold) {
      d.found = true;
      d.omega = g.omega;
      d.rho = g.rho;
      d.verified = g.verified;
      return true;
    }
    return false;
  };
  if (rho) {
    if (!(*rho > 0 && *rho <= 1)) {
      std::ostringstream os;
      os << "design: rho must lie in (0, 1], got " << *rho;
      throw invalid_input(os.str());
    }
    if (!take(largest_omega(*rho), 0.0)) {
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
    (void)search::first_rho_on_scan(r0, s.rho_step, [&](double r) { return take(largest_omega(r), s.omega_min); });
    if (!d.found) d.message = "no omega >= " + std::to_string(s.omega_min) + " certified for any rho < 1";
  }
  d.time_s = timer.seconds();
  return d;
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
                                    const std::vector<double>& rhos) {
  return frontier(method.for_instance(inst), rhos);
}

std::vector<CertifiedGain> frontier(const Method& method, const LightTouchProblem& p, const std::vector<double>& rhos) {
  return frontier(method.for_problem(p), rhos);
}

std::vector<CertifiedGain> frontier(const PreparedMethod& prepared, const std::vector<double>& rhos) {
  if (!prepared.largest_omega) throw invalid_input("frontier: the prepared method has no largest_omega");
  return search::frontier(rhos, prepared.largest_omega);
}

}  // namespace coevo::certificate
