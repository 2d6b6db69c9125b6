// Proposition prop:controller-omega-BMI (scalar regulation K_i = omega I_m) through the LMI
// eq:LMI_test at fixed (omega, rho), Algorithm alg:bisection exactly as printed, an improved
// search with far fewer LMI solves, the (omega, rho) frontier and the smallest certified rho at
// a given omega (docs/certificates.md).
//
//   auto inst = coevo::dynamics::read_instance_json("small_n20.instance.json");
//   auto lt = coevo::certificate::LightTouchProblem::from(inst);
//   auto c = coevo::certificate::certify_light_touch(lt, 0.5, 0.79);  // c.verified, c.margin
//   auto w = coevo::certificate::largest_omega(lt, 0.79);             // w.omega
#pragma once
#include <functional>
#include <vector>

#include "coevo/certificate/lmi_certificate.hpp"
#include "coevo/certificate/search.hpp"

namespace coevo::dynamics {
struct MarketInstance;
}

namespace coevo::certificate {

/// The data of eq:LMI_test: x+ = A x + omega Bbar y, Bbar = [B ... B] (N copies, firm-major y),
/// and the constants theta_hat and eta(omega) (the game's strong monotonicity at gain omega).
struct LightTouchProblem {
  Mat A;        ///< n x n, Schur
  Mat B;        ///< n x m
  Index N = 1;  ///< firms
  double theta_hat = 0.0;
  std::function<double(double)> eta;  ///< eta(omega) > 0 on [0, 1]
  std::string constants_source = "given";

  /// A = A_F, B = B_F, N, theta_hat = dynamics::theta_hat, eta = dynamics::eta(inst, .).
  static LightTouchProblem from(const dynamics::MarketInstance& inst);
  [[nodiscard]] Mat Bbar() const;
  /// c(omega) = theta_hat / eta(omega).
  [[nodiscard]] double c(double omega) const;
  void validate() const;
};

/// eq:LMI_test at (omega, rho). The certificate records theta = theta_hat * omega and
/// eta(omega). Throws coevo::invalid_input for bad data (omega outside [0, 1], rho outside
/// (0, 1], unstable A, eta(omega) <= 0).
LmiTestResult certify_light_touch(const LightTouchProblem& p, double omega, double rho,
                                const Settings& settings = {});

/// Independent check of eq:LMI_test as printed at (X, lambda): the (2n + N m)-square matrix is
/// built with Eigen and its largest eigenvalue computed; margin = min(-lambda_max, lambda_min(X)).
struct PrintedCheck {
  double lambda_max = 0.0;
  double lambda_min_X = 0.0;
  double margin = 0.0;
  bool holds = false;
};
PrintedCheck check_lmi_test(const LightTouchProblem& p, double omega, double rho, const Mat& X,
                            double lambda, double rel_tol = 1e-9);

/// One point of a search.
struct OmegaResult {
  double rho = 0.0;
  double omega = 0.0;      ///< largest verified omega found (0 when none)
  bool certified = false;  ///< some omega > 0 verified
  LmiTestResult certificate; ///< at (omega, rho) when certified
  int lmi_solves = 0;
  double time_s = 0.0;
};

/// h(rho)^2 = min g s.t. [A'PA - rho^2 P + I, A'P Bt; Bt'PA, Bt'P Bt - g I] ⪯ 0, P ⪰ 0
/// (bounded-real lemma, Bt = sqrt(N) B): h(rho) = sup_|z|=1 ||(rho z I - A)^{-1} Bbar||. One SDP
/// (with the default backend, retried once with fraction-to-boundary 0.9 when it stalls); a guide
/// for the searches below, never a certificate.
struct GainResult {
  double h = 0.0;
  Status status = Status::Unsolved;
  double time_s = 0.0;
};
GainResult bounded_real_gain(const LightTouchProblem& p, double rho, const Settings& settings = {});

/// How largest_omega, smallest_rho, frontier and improved_search search. Every answer ends with a
/// verified eq:LMI_test certificate; a guide only proposes where to look.
///  - Exact (default): the guide is the exact KYP level of docs/exact-design.md (eq:LMI_test at
///    (omega, rho) is feasible iff c(omega) omega^2 h(rho) < 1, h from the two-point formula or
///    the level-set algorithm, milliseconds for n in the hundreds): eq:LMI_test is solved and
///    checked just inside the predicted boundary; bisection takes over if that check fails.
///    Since no feasible omega exceeds the exact omega*, a candidate verified at omega*(1 - tol)
///    is within tol of the best eq:LMI_test can certify.
///  - BoundedReal: the same with h from one bounded-real SDP (bounded_real_gain), and for
///    smallest_rho regula falsi on 1/h; a guide that depends on the SDP solver only.
///  - Bisection: plain bisection with one eq:LMI_test per step (no guide).
enum class Search { Exact, BoundedReal, Bisection };

/// Largest omega in (0, 1] with eq:LMI_test verified at rho, to absolute `tol` (feasibility is
/// monotone in omega: docs/certificates.md). Tries omega = 1 first.
OmegaResult largest_omega(const LightTouchProblem& p, double rho, const Settings& settings = {},
                          double tol = 1e-6, Search search = Search::Exact);

/// Smallest verified rho at the given omega on (spectral radius of A, 1], to `tol`.
OmegaResult smallest_rho(const LightTouchProblem& p, double omega, const Settings& settings = {},
                         double tol = 1e-6, Search search = Search::Exact);

/// The frontier: for each rho, the largest certified omega ("all pairs (omega, rho)").
std::vector<OmegaResult> frontier(const LightTouchProblem& p, const std::vector<double>& rhos,
                                  const Settings& settings = {}, double tol = 1e-6,
                                  Search search = Search::Exact);

/// Algorithm alg:bisection exactly as printed: rho_0 = epsilon, omega_0 = 1; on infeasibility
/// omega <- max(omega - varsigma, epsilon), or when omega <= epsilon: omega <- 1,
/// rho <- min(rho + varsigma, 1); stop at the first feasible LMI. Added stop (the paper's loop
/// would not end): infeasible at rho = 1 and omega <= epsilon, or max_solves reached.
struct Algorithm2Result {
  bool certified = false;
  double omega = 0.0;
  double rho = 1.0;
  LmiTestResult certificate;
  int lmi_solves = 0;
  bool hit_max_solves = false;
  double time_s = 0.0;
};
Algorithm2Result algorithm2(const LightTouchProblem& p, double epsilon, double varsigma,
                            const Settings& settings = {}, int max_solves = 1000000);

/// Improved search: the same grids as Algorithm 2, searched by bisection (feasibility is
/// monotone: decreasing in omega, increasing in rho), so grid_omega / grid_rho equal
/// Algorithm 2's answer in O(log) solves; then omega refined by bisection at that rho.
/// With Search::Exact the KYP level predicts the grid answer (k, j) and four eq:LMI_test solves
/// confirm it (feasible at (omega_min, rho_k) and (omega_j, rho_k), not at (omega_min,
/// rho_{k-1}) and (omega_{j-1}, rho_k): exactly Algorithm 2's stopping point); any disagreement
/// falls back to the bisection over the grids. The refinement is guided the same way.
struct ImprovedResult {
  bool certified = false;
  double grid_rho = 1.0;    ///< = Algorithm 2's rho
  double grid_omega = 0.0;  ///< = Algorithm 2's omega
  double omega = 0.0;       ///< refined: largest verified omega at grid_rho (>= grid_omega)
  LmiTestResult certificate;  ///< at (omega, grid_rho)
  int lmi_solves = 0;
  double time_s = 0.0;
};
ImprovedResult improved_search(const LightTouchProblem& p, double epsilon, double varsigma,
                               const Settings& settings = {}, double tol = 1e-6,
                               Search search = Search::Exact);

/// The grids Algorithm 2 visits (coevo/certificate/search.hpp).
using search::algorithm2_omega_grid;
using search::algorithm2_rho_grid;

}  // namespace coevo::certificate
