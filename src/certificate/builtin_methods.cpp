// The design methods compiled into libcoevo, in the order coevo-market tries them
// (coevo/certificate/methods.hpp). Each reports `verified` only when its own
// independent check of the matrix inequality (or of the rigorous frequency bound) passed.
#include <memory>
#include <sstream>
#include <string>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/certificate/methods.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "common.hpp"

namespace coevo::certificate {

namespace {

CertifiedGain exact_gain(const ExactResult& r, double rho) {
  return {rho, r.verified ? r.omega_certified : 0.0, r.verified, r.status, r.message, r.info.total_s};
}

// theta_hat = ||q|| ||A_F|| ||B_F|| needs ||A_F||_2, which the designer computes anyway (for the
// symmetric A_F, max |lambda| from its one Lanczos run): the set-up takes theta_hat as a function
// of that norm, so there is one spectral computation of A_F in all, not two.
PreparedMethod exact_prepare(const dynamics::MarketInstance& inst) {
  auto designer = std::make_shared<ExactDesigner>();
  designer->setup(
      inst.A_F, inst.B_F_dense(), inst.N, [&inst](double norm_A_F) { return dynamics::theta_hat(inst, norm_A_F); },
      dynamics::eta_function(inst));  // eigenvalues of B^T B once
  PreparedMethod p;
  p.largest_omega = [designer](double rho) { return exact_gain(designer->solve(rho), rho); };
  p.spectral_radius = designer->spectral().spectral_radius;
  return p;
}

// eq:LMI_test exactly, through the KYP lemma (docs/exact-design.md): a fresh set-up for one rho
// (design() and frontier() use exact_prepare once per instance instead).
CertifiedGain exact_largest_omega(const dynamics::MarketInstance& inst, double rho) {
  return exact_prepare(inst).largest_omega(rho);
}

// The same on the general light-touch data (A dense, theta_hat and eta as given).
PreparedMethod exact_prepare_general(const LightTouchProblem& lt) {
  lt.validate();
  auto designer = std::make_shared<ExactDesigner>();
  designer->setup(lt.A, lt.B, static_cast<int>(lt.N), lt.theta_hat, lt.eta);
  PreparedMethod p;
  p.largest_omega = [designer](double rho) { return exact_gain(designer->solve(rho), rho); };
  p.spectral_radius = designer->spectral().spectral_radius;
  return p;
}

// eq:LMI_test (prop:controller-omega-BMI) by our SDP solver, verified on the printed inequality.
CertifiedGain full_gain(const LightTouchProblem& lt, double rho) {
  const auto r = largest_omega(lt, rho);
  const bool ok = r.certified && r.certificate.verified;
  return {rho, ok ? r.omega : 0.0, ok, r.certificate.status, r.certificate.message, r.time_s};
}

CertifiedGain full_largest_omega(const dynamics::MarketInstance& inst, double rho) {
  return full_gain(LightTouchProblem::from(inst), rho);
}

PreparedMethod full_prepare_general(const LightTouchProblem& lt) {
  lt.validate();
  auto shared = std::make_shared<const LightTouchProblem>(lt);
  PreparedMethod p;
  p.largest_omega = [shared](double rho) { return full_gain(*shared, rho); };
  return p;
}

// th:decomposition: start.lmi2 + the condition derived from end.lmi2 (docs/certificates.md). What
// depends only on the instance is computed once here: theta_hat (one ||A_F||_2, which is also the
// spectral radius of the symmetric A_F that design() starts its grid at), eta's eigenvalues of
// B^T B, and delta_1, delta_2 (from the same Lanczos run of tau_L and ||B_F||), validated once.
PreparedMethod reduced_prepare(const dynamics::MarketInstance& inst) {
  auto prepared = detail::prepare_network(inst);
  auto net = std::make_shared<const NetworkProblem>(std::move(prepared.problem));
  const auto deltas = prepared.deltas;
  PreparedMethod p;
  p.largest_omega = [net, deltas](double rho) {
    const auto r = detail::reduced_largest_omega_validated(*net, deltas, rho);
    const bool ok = r.certified && r.certificate.verified;
    std::string message = r.certificate.message;
    if (!ok) {
      std::ostringstream os;  // docs/certificates.md: the reduced condition needs rho > alpha + delta_1
      os << "th:decomposition: no omega certified at rho = " << rho << " (" << r.lmi_solves
         << " solves; the reduced condition needs rho > alpha + delta_1 = " << net->alpha + deltas.delta1 << ")";
      message = os.str();
    }
    return CertifiedGain{rho, ok ? r.omega : 0.0, ok, r.certificate.status, message, r.time_s};
  };
  p.spectral_radius = net->norm_A_F;
  return p;
}

CertifiedGain reduced_largest_omega(const dynamics::MarketInstance& inst, double rho) {
  return reduced_prepare(inst).largest_omega(rho);
}

Method method(std::string name, std::string description,
              CertifiedGain (*largest)(const dynamics::MarketInstance&, double),
              PreparedMethod (*prepare)(const dynamics::MarketInstance&),
              PreparedMethod (*prepare_general)(const LightTouchProblem&)) {
  Method m;
  m.name = std::move(name);
  m.description = std::move(description);
  m.largest_omega = largest;
  if (prepare) m.prepare = prepare;
  if (prepare_general) m.prepare_general = prepare_general;
  return m;
}

}  // namespace

void register_builtin_methods(MethodRegistry& registry) {
  registry.add(method("exact", "eq:LMI_test exactly, by the KYP lemma (two-point formula / level set)",
                      &exact_largest_omega, &exact_prepare, &exact_prepare_general));
  Method reduced = method("reduced", "th:decomposition: start.lmi2 + eq:lmi2_controller as derived from end.lmi2",
                          &reduced_largest_omega, &reduced_prepare, nullptr);
  reduced.not_applicable = "not applicable: th:decomposition needs the network structure A = alpha I - tau L";
  registry.add(std::move(reduced));
  registry.add(method("full", "prop:controller-omega-BMI: eq:LMI_test by the in-house SDP solver (slow beyond n_F ~ 50)",
                      &full_largest_omega, nullptr, &full_prepare_general));
}

}  // namespace coevo::certificate
