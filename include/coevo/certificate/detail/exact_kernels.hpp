// Kernels of the exact design proper: the KYP resolvent norm, level sets of the symplectic pencil,
// the bracketing sweep, and the rounding bounds of the LMI check. Exposed for tests, benchmarks
// and coevo::gain; the public entry point is coevo/certificate/exact_design.hpp. The generic
// numerics it uses (Lanczos, block CG, Riccati doubling, Brent) are in coevo/linalg/.
// All h-functions here work with B (n x m); the caller multiplies by sqrt(N) for Bbar.
//
// Templates on the scalar S (the rounding allowances are those of S), compiled in libcoevo for
// double and long double (extern templates below; definitions in exact_kernels_impl.hpp and
// exact_lmi_test_impl.hpp). The double overloads without template arguments accept any Eigen
// expression (they forward to S = double).
#pragma once
#include <optional>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "coevo/core/scalar_types.hpp"
#include "coevo/core/types.hpp"

namespace coevo::certificate::detail {

template <typename S>
using Same = std::type_identity_t<S>;  // a parameter that takes S without deducing it

/// ||(rho e^{i theta} I - A)^{-1} B||_2 by a complex LU and the m x m Gram matrix (+inf when
/// the matrix is singular to working precision).
template <typename S>
[[nodiscard]] S kyp_sigma_max(const MatX<S>& A, const MatX<S>& B, Same<S> rho, Same<S> theta);

template <typename S>
struct BasicLevelSetResult {
  S h = 0;      ///< best lower bound found (a value of the function)
  S upper = 0;  ///< level with no unit-circle eigenvalue (h <= upper), or the last level
  S theta = 0;  ///< maximizing frequency
  int iterations = 0;
  bool converged = false;
};
using LevelSetResult = BasicLevelSetResult<double>;

/// sup_{|z|=1} ||(rho z I - A)^{-1} B|| for dense A with spectral radius < rho, by the
/// Bruinsma-Steinbuch level-set iteration on the discrete-time symplectic pencil
/// z [I 0; I/s Ahat^T] - [Ahat S/s; 0 I], Ahat = A/rho, S = B B^T / rho^2 (paper-free; see
/// docs/exact-design.md). `initial_thetas` are extra test frequencies (e.g. pole angles).
template <typename S>
[[nodiscard]] BasicLevelSetResult<S> kyp_level_set(const MatX<S>& A, const MatX<S>& B, Same<S> rho,
                                                   Same<S> rel_tol, int max_iter, Same<S> circle_tol,
                                                   const std::vector<S>& initial_thetas = {});

/// Angles in [0, pi] of the pencil eigenvalues on the unit circle at level `sigma` (sorted);
/// nothing when the eigenvalue computation failed.
template <typename S>
[[nodiscard]] std::optional<std::vector<S>> kyp_unit_circle_angles(const MatX<S>& A, const MatX<S>& B,
                                                                   Same<S> rho, Same<S> sigma,
                                                                   Same<S> circle_tol);

template <typename S>
struct BasicSweepResult {
  S lower = 0;  ///< max of the sampled values (a value of the function)
  S upper = 0;  ///< rigorous upper bound from resolvent-norm perturbation on each arc
  S theta = 0;
  int evaluations = 0;
  bool converged = false;  ///< upper <= lower (1 + rel_gap)
};
using SweepResult = BasicSweepResult<double>;

/// Adaptive frequency sweep on [0, pi] with a rigorous bracket: on an arc of half-width d around
/// z_c, ||G(z)|| <= ||G(z_c)|| / (1 - rho d ||(rho z_c I - A)^{-1}||) (Neumann series).
template <typename S>
[[nodiscard]] BasicSweepResult<S> kyp_sweep(const MatX<S>& A, const MatX<S>& B, Same<S> rho, int points,
                                            int max_evaluations, Same<S> rel_gap);

/// The matrix of eq:LMI_test (certificate::kyp_lmi_test_matrix in S).
template <typename S>
[[nodiscard]] MatX<S> kyp_lmi_test_matrix(const MatX<S>& A, const MatX<S>& B, int N, const MatX<S>& X,
                                          Same<S> lambda, Same<S> c, Same<S> omega, Same<S> rho);

/// Entrywise bound E >= |M - fl(M)| on the rounding made when kyp_lmi_test_matrix forms the
/// matrix of eq:LMI_test from (A, B, X, lambda, c, omega, rho) in S (Higham's gamma_k bounds of
/// its products and sums, docs/exact-design.md section 6), X symmetric.
template <typename S>
[[nodiscard]] MatX<S> kyp_lmi_test_formation_error(const MatX<S>& A, const MatX<S>& B, int N,
                                                   const MatX<S>& X, Same<S> lambda, Same<S> c,
                                                   Same<S> omega, Same<S> rho);

/// True only when every symmetric matrix within E of S entrywise (|S' - S| <= E) is positive
/// definite, proven in floating point: S - diag(E 1) (Gershgorin), Jacobi-scaled, shifted down by
/// the scaling's rounding and Demmel's backward error bound of Cholesky, factors by LLT.
/// E = 0 proves S itself (the symmetric part of S) positive definite. `safety` >= 1 multiplies
/// every allowance (a stricter test).
template <typename S>
[[nodiscard]] bool proven_positive_definite(const MatX<S>& M, const MatX<S>& E, Same<S> safety = 1);

/// The rigorous check of eq:LMI_test (certificate::kyp_check_lmi_test in S).
template <typename S>
[[nodiscard]] bool kyp_check_lmi_test(const MatX<S>& A, const MatX<S>& B, int N, const MatX<S>& X,
                                      Same<S> lambda, Same<S> c, Same<S> omega, Same<S> rho,
                                      S* max_eig = nullptr, Same<S> tol = 0, Same<S> safety = 1);

// ---- double, for any Eigen expression ---------------------------------------------------------

[[nodiscard]] inline double kyp_sigma_max(const Mat& A, const Mat& B, double rho, double theta) {
  return kyp_sigma_max<double>(A, B, rho, theta);
}
[[nodiscard]] inline LevelSetResult kyp_level_set(const Mat& A, const Mat& B, double rho, double rel_tol,
                                                  int max_iter, double circle_tol,
                                                  const std::vector<double>& initial_thetas = {}) {
  return kyp_level_set<double>(A, B, rho, rel_tol, max_iter, circle_tol, initial_thetas);
}
[[nodiscard]] inline std::optional<std::vector<double>> kyp_unit_circle_angles(const Mat& A, const Mat& B,
                                                                               double rho, double sigma,
                                                                               double circle_tol) {
  return kyp_unit_circle_angles<double>(A, B, rho, sigma, circle_tol);
}
[[nodiscard]] inline SweepResult kyp_sweep(const Mat& A, const Mat& B, double rho, int points,
                                           int max_evaluations, double rel_gap) {
  return kyp_sweep<double>(A, B, rho, points, max_evaluations, rel_gap);
}
[[nodiscard]] inline Mat kyp_lmi_test_formation_error(const Mat& A, const Mat& B, int N, const Mat& X,
                                                      double lambda, double c, double omega, double rho) {
  return kyp_lmi_test_formation_error<double>(A, B, N, X, lambda, c, omega, rho);
}
[[nodiscard]] inline bool proven_positive_definite(const Mat& M, const Mat& E, double safety = 1.0) {
  return proven_positive_definite<double>(M, E, safety);
}

#define COEVO_EXACT_KERNELS(EXTERN, S)                                                                  \
  EXTERN template S kyp_sigma_max<S>(const MatX<S>&, const MatX<S>&, S, S);                             \
  EXTERN template BasicLevelSetResult<S> kyp_level_set<S>(const MatX<S>&, const MatX<S>&, S, S, int, S, \
                                                          const std::vector<S>&);                       \
  EXTERN template std::optional<std::vector<S>> kyp_unit_circle_angles<S>(const MatX<S>&, const MatX<S>&, \
                                                                          S, S, S);                     \
  EXTERN template BasicSweepResult<S> kyp_sweep<S>(const MatX<S>&, const MatX<S>&, S, int, int, S);     \
  EXTERN template MatX<S> kyp_lmi_test_matrix<S>(const MatX<S>&, const MatX<S>&, int, const MatX<S>&, S, \
                                                 S, S, S);                                              \
  EXTERN template MatX<S> kyp_lmi_test_formation_error<S>(const MatX<S>&, const MatX<S>&, int,          \
                                                          const MatX<S>&, S, S, S, S);                  \
  EXTERN template bool proven_positive_definite<S>(const MatX<S>&, const MatX<S>&, S);                  \
  EXTERN template bool kyp_check_lmi_test<S>(const MatX<S>&, const MatX<S>&, int, const MatX<S>&, S, S, \
                                             S, S, S*, S, S);

COEVO_EXACT_KERNELS(extern, double)
COEVO_EXACT_KERNELS(extern, long double)

}  // namespace coevo::certificate::detail
