// Kernels of the exact design proper (compiled in src/certificate/exact_kernels.cpp and
// exact_lmi_test.cpp): the KYP resolvent norm, level sets of the symplectic pencil, the bracketing
// sweep, and the rounding bounds of the LMI check. Exposed for tests and benchmarks; the public
// entry point is coevo/certificate/exact_design.hpp. The generic numerics it uses (Lanczos, block
// CG, Riccati doubling, Brent) are in coevo/linalg/.
// All h-functions here work with B (n x m); the caller multiplies by sqrt(N) for Bbar.
#pragma once
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "coevo/core/types.hpp"

namespace coevo::certificate::detail {

/// ||(rho e^{i theta} I - A)^{-1} B||_2 by a complex LU and the m x m Gram matrix (+inf when
/// the matrix is singular to working precision).
[[nodiscard]] double kyp_sigma_max(const Mat& A, const Mat& B, double rho, double theta);

struct LevelSetResult {
  double h = 0.0;      ///< best lower bound found (a value of the function)
  double upper = 0.0;  ///< level with no unit-circle eigenvalue (h <= upper), or the last level
  double theta = 0.0;  ///< maximizing frequency
  int iterations = 0;
  bool converged = false;
};

/// sup_{|z|=1} ||(rho z I - A)^{-1} B|| for dense A with spectral radius < rho, by the
/// Bruinsma-Steinbuch level-set iteration on the discrete-time symplectic pencil
/// z [I 0; I/s Ahat^T] - [Ahat S/s; 0 I], Ahat = A/rho, S = B B^T / rho^2 (paper-free; see
/// docs/exact-design.md). `initial_thetas` are extra test frequencies (e.g. pole angles).
[[nodiscard]] LevelSetResult kyp_level_set(const Mat& A, const Mat& B, double rho, double rel_tol,
                                           int max_iter, double circle_tol,
                                           const std::vector<double>& initial_thetas = {});

/// Angles in [0, pi] of the pencil eigenvalues on the unit circle at level `sigma` (sorted);
/// nothing when the eigenvalue computation failed.
[[nodiscard]] std::optional<std::vector<double>> kyp_unit_circle_angles(
    const Mat& A, const Mat& B, double rho, double sigma, double circle_tol);

struct SweepResult {
  double lower = 0.0;  ///< max of the sampled values (a value of the function)
  double upper = 0.0;  ///< rigorous upper bound from resolvent-norm perturbation on each arc
  double theta = 0.0;
  int evaluations = 0;
  bool converged = false;  ///< upper <= lower (1 + rel_gap)
};

/// Adaptive frequency sweep on [0, pi] with a rigorous bracket: on an arc of half-width d around
/// z_c, ||G(z)|| <= ||G(z_c)|| / (1 - rho d ||(rho z_c I - A)^{-1}||) (Neumann series).
[[nodiscard]] SweepResult kyp_sweep(const Mat& A, const Mat& B, double rho, int points,
                                    int max_evaluations, double rel_gap);

/// Entrywise bound E >= |M - fl(M)| on the rounding made when kyp_lmi_test_matrix forms the
/// matrix of eq:LMI_test from (A, B, X, lambda, c, omega, rho) in double precision (Higham's
/// gamma_k bounds of its products and sums, docs/exact-design.md section 6), X symmetric.
[[nodiscard]] Mat kyp_lmi_test_formation_error(const Mat& A, const Mat& B, int N, const Mat& X,
                                               double lambda, double c, double omega, double rho);

/// True only when every symmetric matrix within E of S entrywise (|S' - S| <= E) is positive
/// definite, proven in floating point: S - diag(E 1) (Gershgorin), Jacobi-scaled, shifted down by
/// the scaling's rounding and Demmel's backward error bound of Cholesky, factors by LLT.
/// E = 0 proves S itself (the symmetric part of S) positive definite. `safety` >= 1 multiplies
/// every allowance (a stricter test).
[[nodiscard]] bool proven_positive_definite(const Mat& S, const Mat& E, double safety = 1.0);

}  // namespace coevo::certificate::detail
