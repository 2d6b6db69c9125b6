// The exact light-touch design (docs/exact-design.md) on the distributed network: the two-point
// formula for symmetric A_F,
//     h(rho) = sqrt(N) max(||(rho I - A)^{-1} B||, ||(rho I + A)^{-1} B||),
// with one PETSc KSP solve (CG, Jacobi or GAMG) per column of B and side, the m x m Gram matrix of
// the solutions by reductions, the extreme eigenvalues of A by SLEPc (Krylov-Schur, Hermitian),
// and the small scalar part (omega*(rho) from h, the monotonicity check of omega^2/eta) done by
// the one-process certificate::ExactDesigner on a 1 x 1 stand-in (the same code, so the same
// omega for the same h). rho_min, the frontier and the rigorous frequency-bound certificate
// (Backing::FrequencyBound: Gershgorin / M-matrix bounds on the spectrum, distributed residual
// norms with their rounding allowances) follow the one-process formulas step by step.
//
//   coevo::distributed::DistributedDesigner d;
//   d.setup(market.net, N, theta_of_norm_A, eta);        // collective
//   auto r = d.solve(0.9);                               // identical ExactResult on every rank
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/distributed/network.hpp"

namespace coevo::distributed {

/// House names (core/log.hpp): verbose, log, callback (once per h evaluation; false stops
/// rho_min / frontier with Status::Interrupted).
struct DistributedExactSettings {
  double cg_tol = 1e-12;     ///< KSP relative residual per column, ||r_j|| <= cg_tol ||b_j||
  int cg_max_iter = 20000;
  std::string pc = "jacobi";  ///< "jacobi", "gamg" or "none"
  /// h(rho)'s solves: "ksp" (one PETSc CG per column of B) or "block-cg" (block CG over the m
  /// columns: one MatMatMult per iteration, m x m reductions; per-column KSP from its iterate when
  /// the block Gram matrix loses rank; Jacobi or no preconditioner, not GAMG)
  std::string h_solver = "ksp";
  double root_tol = 1e-15;   ///< rho_min: relative tolerance on rho (as ExactSettings::root_tol)
  int root_max_iter = 200;
  int monotonicity_checks = 16;
  bool certify = true;       ///< solve(): the frequency-bound certificate (b)
  double certificate_margin = 1e-6;
  double eps_tol = 1e-13;    ///< relative residual of the lambda_max(A), lambda_min(A) estimates
  int eps_max_iter = 3000;   ///< Lanczos steps, or SLEPc EPS restarts
  /// "lanczos": one plain Lanczos run for both ends (SLEPc when it does not converge), "slepc":
  /// SLEPc Krylov-Schur per end (command-line -eps_* options apply)
  std::string eigen = "lanczos";
  bool verbose = false;
  std::ostream* log = nullptr;  ///< standard output when null, rank 0 only
  std::function<bool(const certificate::HEvaluation&)> callback;
  [[nodiscard]] std::optional<std::string> validate() const;
};

class DistributedDesigner {
 public:
  explicit DistributedDesigner(DistributedExactSettings settings = {});
  ~DistributedDesigner();
  DistributedDesigner(DistributedDesigner&&) noexcept;
  DistributedDesigner& operator=(DistributedDesigner&&) noexcept;

  /// Collective. Keeps a reference to `net` (it must outlive the designer). Throws invalid_input
  /// when A is not exactly symmetric, not Schur, N < 1 or theta_hat <= 0.
  void setup(const DistributedNetwork& net, int N, double theta_hat, certificate::EtaFunction eta);
  /// theta_hat from ||A||_2 = max(|lambda_min|, |lambda_max|) (SLEPc), as the one-process overload.
  void setup(const DistributedNetwork& net, int N, const std::function<double(double)>& theta_hat_of_norm_A,
             certificate::EtaFunction eta);
  [[nodiscard]] double theta_hat() const;
  [[nodiscard]] double norm_A();

  /// Collective: h(rho) by 2 m (m when lambda_min(A) >= 0 is proven) KSP solves.
  [[nodiscard]] certificate::HEvaluation h(double rho);
  [[nodiscard]] double omega_star_from_h(double h_value) const;
  /// Collective: omega*(rho) with the frequency-bound certificate.
  [[nodiscard]] certificate::ExactResult solve(double rho);
  /// Collective: smallest rho > spectral radius with theta_hat omega^2 h(rho) <= eta(omega).
  [[nodiscard]] certificate::RhoMinResult rho_min(double omega = 1.0);
  [[nodiscard]] certificate::FrontierResult frontier(std::vector<double> rhos);
  /// rho_min(1) and `points - 1` values sr + f (rho_min(1) - sr), f geometric in [1e-2, 1).
  [[nodiscard]] certificate::FrontierResult frontier(int points);
  /// Collective on first call: the SLEPc estimates (Gershgorin enclosure and flags always). When
  /// Gershgorin proves lambda_min(A) >= 0 (or lambda_max(A) <= 0), only the other end is computed
  /// (it is the spectral radius) and lambda_min (lambda_max) stays NaN.
  [[nodiscard]] const certificate::SpectralInfo& spectral();
  [[nodiscard]] const certificate::SpectralInfo& spectral_known() const;
  [[nodiscard]] const DistributedExactSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// B^T B (m x m) from the local rows and one MPI_Allreduce (identical on every rank).
[[nodiscard]] coevo::Mat gram(const DistributedNetwork& net);

/// A one-process stand-in with the market's q, r and an m x m B_F with the same B_F^T B_F
/// (B_F = diag(sqrt g) V^T from the eigenvectors of the Gram matrix): dynamics::eta_function and
/// dynamics::theta_hat(inst, norm_A) on it give the market's eta(omega) and theta_hat, since they
/// depend on B_F only through B_F^T B_F (eta) and ||B_F|| (theta_hat).
[[nodiscard]] dynamics::MarketInstance reduced_instance(const DistributedMarket& market);

}  // namespace coevo::distributed
