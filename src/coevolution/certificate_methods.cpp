// The certificate methods compiled into libcoevo, in the order coevo-market tries them
// (see coevo/coevolution/certificates.hpp). Each reports `verified` only when its own
// independent check of the matrix inequality (or of the rigorous frequency bound) passed.
#include <memory>
#include <sstream>
#include <string>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/coevolution/certificates.hpp"

namespace coevo::coevolution {

namespace {

CertifiedGain exact_gain(const certificate::ExactResult& r, double rho) {
  return {rho, r.verified ? r.omega_certified : 0.0, r.verified, r.status, r.message, r.info.total_s};
}

// theta_hat = ||q|| ||A_F|| ||B_F|| needs ||A_F||_2, which the designer computes anyway (for the
// symmetric A_F, max |lambda| from its one Lanczos run): the set-up takes theta_hat as a function
// of that norm, so there is one spectral computation of A_F in all, not two.
PreparedMethod exact_prepare(const dynamics::MarketInstance& inst) {
  auto designer = std::make_shared<certificate::ExactDesigner>();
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

// eq:LMI_test (prop:controller-omega-BMI) by our SDP solver, verified on the printed inequality.
CertifiedGain full_largest_omega(const dynamics::MarketInstance& inst, double rho) {
  const auto r = certificate::largest_omega(certificate::LightTouchProblem::from(inst), rho);
  const bool ok = r.certified && r.certificate.verified;
  return {rho, ok ? r.omega : 0.0, ok, r.certificate.status, r.certificate.message, r.time_s};
}

// th:decomposition: start.lmi2 + the condition derived from end.lmi2 (docs/certificates.md). What
// depends only on the instance is computed once here: theta_hat (one ||A_F||_2, which is also the
// spectral radius of the symmetric A_F that design() starts its grid at), eta's eigenvalues of
// B^T B, and delta_1, delta_2 (two more Lanczos runs at large n_F).
PreparedMethod reduced_prepare(const dynamics::MarketInstance& inst) {
  auto net = std::make_shared<const certificate::NetworkProblem>(certificate::NetworkProblem::from(inst));
  const auto deltas = certificate::network_deltas(*net);
  PreparedMethod p;
  p.largest_omega = [net, deltas](double rho) {
    const auto r = certificate::reduced_largest_omega(*net, deltas, rho);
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

}  // namespace

void register_builtin_certificate_methods(CertificateRegistry& registry) {
  registry.add({"exact", "eq:LMI_test exactly, by the KYP lemma (two-point formula / level set)",
                &exact_largest_omega, &exact_prepare});
  registry.add({"reduced", "th:decomposition: start.lmi2 + eq:lmi2_controller as derived from end.lmi2",
                &reduced_largest_omega, &reduced_prepare});
  registry.add({"full", "prop:controller-omega-BMI: eq:LMI_test by the in-house SDP solver (slow beyond n_F ~ 50)",
                &full_largest_omega, {}});
}

}  // namespace coevo::coevolution
