// Internal helpers of src/certificate (not installed).
#pragma once
#include <Eigen/Eigenvalues>
#include <functional>
#include <memory>
#include <string>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/lmi_certificate.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/symmetric_eigen.hpp"

namespace coevo::certificate::detail {

void check_settings(const Settings& s);
lmi::SdpBackend backend_of(const Settings& s);
/// Adds the normalization of docs/certificates.md and the margin objective.
void normalize(lmi::Model& m, const lmi::Variable& X, const lmi::Variable& lambda,
               bool lambda_unbounded, const Settings& s);
using linalg::lambda_min_sym;  // of the symmetric part
using linalg::lambda_max_sym;
double condition_number_spd(const Mat& X);
double spectral_radius_dense(const Mat& A);
void fill_from_solution(LmiTestResult& c, const lmi::Solution& s);
/// omega in [0, 1], rho in (0, 1], eta(omega) > 0 and finite, else invalid_input naming `who`.
void check_light_touch_point(const LightTouchProblem& p, double omega, double rho, const char* who);

inline SpMat sp(const Mat& M) { return SpMat(M.sparseView()); }

/// The game constants every market certificate uses (prop:controller-omega-BMI): theta_hat and
/// eta(omega) of the instance's game (dynamics::eta_function: the eigenvalues of B^T B once, no
/// copy of the instance), and ||A_F||_2 that theta_hat needed (one spectral computation).
struct MarketConstants {
  double theta_hat = 0.0;
  double norm_A_F = 0.0;
  std::function<double(double)> eta;
  std::string source;
};
inline MarketConstants market_constants(const dynamics::MarketInstance& inst) {
  const double norm_A_F = dynamics::spectral_norm(inst.A_F);
  return {dynamics::theta_hat(inst, norm_A_F), norm_A_F, dynamics::eta_function(inst),
          "theta_hat = ||q|| ||A_F|| ||B_F|| (prop:controller-omega-BMI); eta(omega) = lambda_min(sym dF/dy) at K_i = omega I"};
}

/// th:decomposition's set-up for one instance, validated once: NetworkProblem::from(inst) (one
/// Lanczos run of tau_L for ||A_F||, sr(A_F) and delta_1; ||B_F|| and eta's eigenvalues of B^T B),
/// its validate() without a second symmetry test of tau_L (from() proved it), and network_deltas.
struct PreparedNetwork {
  NetworkProblem problem;
  NetworkDeltas deltas;
};
PreparedNetwork prepare_network(const dynamics::MarketInstance& inst);

/// reduced_largest_omega on a problem already validated (p.validate() reads all of tau_L: ~16
/// products with A_F at 10^6, which the prepared method pays once, not at every rho).
ReducedOmegaResult reduced_largest_omega_validated(const NetworkProblem& p, const NetworkDeltas& d, double rho,
                                                   ReducedVariant variant = ReducedVariant::Derived,
                                                   const Settings& settings = {}, double tol = 1e-6);

}  // namespace coevo::certificate::detail
