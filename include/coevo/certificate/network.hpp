// The network certificates of the case study (docs/certificates.md):
//  - Theorem th:CL_S_proc (start.lmi, end.lmi): full-block S-procedure for eq:LTI_Delta,
//    x+ = alpha x + [I I] gamma, zeta = (x, omega u), gamma = Delta zeta,
//    Delta = blkdiag(-tau L_F, Bbar_F);
//  - Theorem th:decomposition (start.lmi2, end.lmi2) with eq:lmi2_controller: the reduced
//    certificate in six scalars, which needs only delta_1 = sigma_max(tau L_F) and
//    delta_2 = sigma_max(Bbar_F), and its light-touch design by bisection on omega^2.
#pragma once
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coevo/certificate/lmi_certificate.hpp"

namespace coevo::dynamics {
struct MarketInstance;
}

namespace coevo::certificate {

/// eq:LTI_Delta's data: A_F = alpha I - tau L_F (so tau L_F = alpha I - A_F), B_F, N firms.
struct NetworkProblem {
  double alpha = 0.75;
  SpMat tau_L;  ///< tau L_F, n x n symmetric
  SpMat B_F;    ///< n x m
  Index N = 1;
  double theta_hat = 0.0;
  std::function<double(double)> eta;
  std::string constants_source = "given";
  /// ||A_F||_2 (= its spectral radius: A_F is symmetric), the Ritz estimate, when from() computed it, else NaN
  double norm_A_F = std::numeric_limits<double>::quiet_NaN();
  /// What from() computed along with norm_A_F, else NaN: the extreme eigenvalues of tau_L (one
  /// Lanczos run gives them both, and ||A_F|| = max |alpha - lambda|) and ||B_F||_2.
  /// network_deltas uses them instead of new spectral computations; set them to NaN (or build
  /// the problem by hand) after changing tau_L or B_F.
  double tau_L_lambda_min = std::numeric_limits<double>::quiet_NaN();
  double tau_L_lambda_max = std::numeric_limits<double>::quiet_NaN();
  double norm_B_F = std::numeric_limits<double>::quiet_NaN();
  /// How far tau_L_lambda_min / _max may be from the true eigenvalues (the Lanczos run's residual
  /// estimates plus rounding; 0 when computed densely, NaN when not computed). theta_hat uses
  /// ||A_F|| with them (an upper bound), network_deltas' delta_1 too; norm_A_F (the spectral
  /// radius design() starts at) is the plain Ritz estimate, a lower bound.
  double tau_L_allowance_min = std::numeric_limits<double>::quiet_NaN();
  double tau_L_allowance_max = std::numeric_limits<double>::quiet_NaN();
  /// Products with tau_L of from()'s one Lanczos run (linalg::lanczos_ends; 0 when dense or not
  /// run; the thick-restart fallback after a run that did not settle is not counted)
  int lanczos_products = 0;

  static NetworkProblem from(const dynamics::MarketInstance& inst);
  [[nodiscard]] Index n() const { return tau_L.rows(); }
  [[nodiscard]] double c(double omega) const { return theta_hat / eta(omega); }
  void validate() const;
};

/// delta_max,1 = sigma_max(tau L_F) (symmetric: its spectral radius) and delta_max,2 =
/// sigma_max(Bbar_F) = sqrt(N) ||B_F||_2: from what NetworkProblem::from computed when present
/// (tau_L_lambda_min/max plus their allowances: delta_1 is then an upper bound; norm_B_F), else
/// by Lanczos above a few hundred nodes.
struct NetworkDeltas {
  double delta1 = 0.0;
  double delta2 = 0.0;
};
NetworkDeltas network_deltas(const NetworkProblem& p);

// ---- th:CL_S_proc ------------------------------------------------------------------------

/// The full-block S-procedure certificate: X (n), the multiplier P = [R S; S' T] (n' + 2n,
/// n' = n + N m) and lambda at (omega, rho); the light-touch version scales D by omega and the
/// lambda term by omega^2 (omega = 1 is the theorem as printed). Normalization: trace(X) = n and
/// trace(P) <= trace_cap * (n' + 2n) (a bound; docs/certificates.md).
struct SProcedureCertificate {
  LmiTestResult base;  ///< X, lambda, margin over start.lmi, end.lmi, X > 0
  Mat P;             ///< [R S; S' T]
  double start_margin = 0.0;  ///< lambda_min of start.lmi
  double end_margin = 0.0;    ///< -lambda_max of end.lmi
};
SProcedureCertificate certify_s_procedure(const NetworkProblem& p, double omega, double rho,
                                          const Settings& settings = {});

/// Independent check of start.lmi and end.lmi at given X, P, lambda (dense, any n).
struct SProcedureCheck {
  double start_lambda_min = 0.0;
  double end_lambda_max = 0.0;
  double X_lambda_min = 0.0;
  bool holds = false;
};
SProcedureCheck check_s_procedure(const NetworkProblem& p, double omega, double rho, const Mat& X,
                                  const Mat& P, double lambda, double rel_tol = 1e-9);

// ---- th:decomposition, eq:lmi2_controller ---------------------------------------------------

/// Which 4 x 4 condition: Derived is what follows from end.lmi2 with omega D (gamma-gamma block
/// chi 1 1^T + diag(t)); AsPrinted is eq:lmi2_controller as printed (chi I_2 + diag(t)), kept
/// for comparison only: it is not implied by the theorem and never certifies by itself.
enum class ReducedVariant { Derived, AsPrinted };

struct ReducedCertificate {
  ReducedVariant variant = ReducedVariant::Derived;
  bool verified = false;   ///< scalar conditions and the 4 x 4 matrix checked with Eigen
  double margin = 0.0;
  Status status = Status::Unsolved;
  std::string message;
  double omega = 0.0, rho = 0.0;
  double chi = 0.0, lambda = 0.0, r1 = 0.0, r2 = 0.0, t1 = 0.0, t2 = 0.0;  ///< the theorem's scalars
  /// sigma of the congruence diag(1, 1, sigma, 1) the check is made in (sigma = omega > 0, else
  /// 1): gamma_2 and its multipliers r2, t2 scale like omega (docs/certificates.md)
  double gamma2_scale = 1.0;
  NetworkDeltas deltas;
  ConstantsUsed constants;
  double time_s = 0.0;
};

/// start.lmi2 + the 4 x 4 condition at (omega, rho), with chi = 1 (w.l.o.g.: the conditions are
/// a cone in (chi, lambda, r, t) and chi > 0), solved in the variables sigma^2 r2, sigma^2 t2 of
/// the congruence diag(1, 1, sigma, 1), sigma = omega, with lambda, -t1, -sigma^2 t2 <= lambda_cap.
/// `verified` is check_reduced's verdict.
ReducedCertificate certify_reduced(const NetworkProblem& p, const NetworkDeltas& deltas,
                                   double omega, double rho,
                                   ReducedVariant variant = ReducedVariant::Derived,
                                   const Settings& settings = {});

/// The 4 x 4 matrix (x, gamma_1, gamma_2, u) of the chosen variant at the given scalars, in the
/// congruence diag(1, 1, sigma, 1) (sigma = 1: eq:lmi2_controller as derived; any sigma > 0 has
/// the same inertia).
Mat reduced_matrix(ReducedVariant variant, double alpha, double c, double omega, double rho,
                   double chi, double lambda, double r1, double r2, double t1, double t2,
                   double sigma = 1.0);

/// The independent check of a reduced certificate with Eigen and plain arithmetic, each condition
/// against the size of its own terms (scale-invariant: a large multiplier in one condition does not
/// raise the threshold of another): the (x, gamma) 3 x 3 block G of reduced_matrix at
/// c.gamma2_scale, negative diagonal and -lambda_max(D G D) > rel_tol with D = diag(|G_ii|^-1/2)
/// (same inertia, unit diagonal); the u entry lambda - omega^2 r2 > rel_tol max(lambda, omega^2
/// r2); start.lmi2 r_j + t_j delta_j^2 (j = 2 times sigma^2) > rel_tol times its larger term; and
/// the signs chi, r_j > 0, lambda >= 0. `theta_over_eta` is c = theta_hat / eta(omega).
struct ReducedCheck {
  double block_margin = 0.0;  ///< -lambda_max(D G D) of the (x, gamma) block (dimensionless)
  double u_margin = 0.0;      ///< lambda - omega^2 r2
  double start1 = 0.0;        ///< r1 + t1 delta1^2
  double start2 = 0.0;        ///< sigma^2 (r2 + t2 delta2^2)
  double margin = 0.0;        ///< the smallest of the above and chi, r1, sigma^2 r2
  bool holds = false;
};
ReducedCheck check_reduced(const ReducedCertificate& c, double alpha, double theta_over_eta,
                           double rel_tol = 1e-9);

/// Lifts a reduced certificate to X = chi I, R = diag(r1 I_n, r2 I_{Nm}), T = diag(t1, t2) (x)
/// I_n, S = 0 and checks start.lmi / end.lmi at full size (an independent check of the
/// reduction; dense, for moderate n). Each matrix M is checked as D M D, D = diag(|M_ii|^-1/2)
/// (same inertia, unit diagonal): the margins reported are those of the scaled matrices.
SProcedureCheck check_lifted(const NetworkProblem& p, const ReducedCertificate& c,
                             double rel_tol = 1e-9);

/// Largest omega in (0, 1] certified by the reduced condition at rho, by bisection on omega^2
/// (monotone: docs/certificates.md). omega = 0 when nothing is certified.
struct ReducedOmegaResult {
  double rho = 0.0;
  double omega = 0.0;
  bool certified = false;
  ReducedCertificate certificate;
  int lmi_solves = 0;
  double time_s = 0.0;
};
ReducedOmegaResult reduced_largest_omega(const NetworkProblem& p, const NetworkDeltas& deltas,
                                         double rho,
                                         ReducedVariant variant = ReducedVariant::Derived,
                                         const Settings& settings = {}, double tol = 1e-6);

/// The reduced light-touch design: Algorithm alg:bisection's grid answer found by bisection
/// (as improved_search), with the reduced condition; then omega refined at that rho.
struct ReducedDesign {
  bool certified = false;
  double rho = 1.0;
  double grid_omega = 0.0;
  double omega = 0.0;
  ReducedCertificate certificate;
  int lmi_solves = 0;
  double time_s = 0.0;
};
ReducedDesign reduced_design(const NetworkProblem& p, double epsilon, double varsigma,
                             const Settings& settings = {}, double tol = 1e-6);

}  // namespace coevo::certificate
