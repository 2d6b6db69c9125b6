// Symmetric Lanczos on sparse matrices, the one in coevo (the exact design and
// dynamics::symmetric_* / spectral_radius_symmetric both use it): the extreme eigenvalues
// (single vector, three-term recurrence), the largest eigenvalue of shift I + sign A to a
// residual tolerance (thick restart, full reorthogonalization), and one block Lanczos run (with
// deflation) kept as its block tridiagonal matrix for Gauss-quadrature estimates of
// B^T (rho I + sign A)^{-2} B at every shift rho. Header-only; definitions in
// detail/lanczos_impl.hpp, the row kernels (AVX2 dispatch) in src/linalg/.
#pragma once
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/linalg/sparse_symmetric.hpp"

namespace coevo::linalg {

struct LanczosResult {
  double lambda_max = 0.0;
  double lambda_min = 0.0;
  int iterations = 0;
  bool converged = false;
  Vec v_max;  ///< unit Ritz vector of lambda_max (when asked for)
};

/// Extremes of a sparse symmetric matrix (both triangles stored) by Lanczos without
/// reorthogonalization (the extreme Ritz values are unaffected by ghosts) from a fixed
/// pseudo-random start: Ritz values lie inside the spectrum, so lambda_min <= true values and the
/// true lambda_max >= the returned one. Converged when both extremes changed by at most
/// tol max(|lambda|) over 10 steps (or the Krylov space became invariant); at most
/// min(max_iter, n) steps. With want_vector, a second pass regenerates the Lanczos vectors and
/// returns the Ritz vector of lambda_max.
[[nodiscard]] inline LanczosResult lanczos_extremes(const SpMat& A, int max_iter, double tol, bool want_vector);

/// Result of lanczos_largest.
struct LanczosTop {
  double lambda = 0.0;    ///< the largest Ritz value (a lower bound of lambda_max up to rounding)
  double residual = 0.0;  ///< ||P y - lambda y|| of its unit Ritz vector y: |lambda_max - lambda| <= residual
  int restarts = 0;
  int products = 0;  ///< products with P
  bool converged = false;
};

/// lambda_max of P = shift I + sign A (A sparse symmetric, both triangles stored; P is applied
/// through ShiftedSymmetric, never formed) by thick-restart Lanczos (Wu and Simon, SIAM J.
/// Matrix Anal. Appl. 22, 2000) with full reorthogonalization (classical Gram-Schmidt, twice)
/// on a basis of `basis` vectors (capped at n), keeping the basis/2 largest Ritz pairs at each
/// restart. Converged when the residual of the top Ritz pair is at most
/// tol * max(|lambda|, eps^(2/3)) (then |lambda_max - lambda| is at most that residual, Weyl),
/// or the Krylov space became invariant; at most max_restarts restarts. Deterministic start
/// (the one of lanczos_extremes). Throws nothing; converged says whether the test was met.
[[nodiscard]] inline LanczosTop lanczos_largest(const SpMat& A, double shift, double sign, Index basis,
                                                int max_restarts, double tol);

/// One block Lanczos run of a sparse symmetric A from the n x m block B, kept only as its block
/// tridiagonal T_K (the basis is not stored: three n x m blocks of memory), gives for every rho
/// the block Gauss-quadrature estimate
///     B^T (rho I + sign A)^{-2} B  ~  R0^T E1^T (rho I + sign T_K)^{-2} E1 R0,   B = Q1 R0,
/// evaluated by a block Cholesky of rho I + sign T_K (O(K m^3) per rho). So one Krylov run serves
/// all the shifts of a frontier. The run is on E = A - c I (c a diagonal value of A such that
/// a_ii - c is exact, Sterbenz): the same Krylov space, with the small eigenvalues of E resolved
/// to absolute accuracy eps ||E|| instead of eps ||A||. Local re-orthogonalization only; an
/// estimate, not a bound: callers check it against explicit solves. Keeps a pointer to A.
class BlockLanczosQuadrature {
 public:
  inline BlockLanczosQuadrature(const SpMat& A, const Block& B);
  /// Runs `steps` more block steps; false when the run broke down (numerically invariant
  /// Krylov space: the estimates with the present steps are then exact).
  inline bool extend(int steps);
  [[nodiscard]] int steps() const { return static_cast<int>(m_diag_blocks.size()); }
  [[nodiscard]] bool broken_down() const { return m_breakdown; }
  [[nodiscard]] double shift() const { return m_c; }
  /// lambda_max of the estimate of B^T (rho I + sign A)^{-2} B from the first k <= steps()
  /// blocks; +inf when rho I + sign T_k is not positive definite (then, by Cauchy interlacing in
  /// exact arithmetic, neither is rho I + sign A). Blocks shrink when the Krylov space deflates.
  [[nodiscard]] inline double gram_lambda_max(double rho, double sign, int k) const;

 private:
  const SpMat* m_A;
  double m_c = 0.0;
  ShiftedSymmetric m_E;
  Block m_prev, m_cur, m_next, m_work;
  Mat m_R0;                                       // r_0 x m: B = Q_1 R0
  std::vector<Mat> m_diag_blocks, m_sub_blocks;  // A_k (r_k x r_k), B_k (r_{k+1} x r_k), T_{k+1,k} = B_k
  double m_E_norm = 0.0;                          // Gershgorin bound of ||E|| (deflation floor)
  bool m_breakdown = false;
};

}  // namespace coevo::linalg

#include "coevo/linalg/detail/lanczos_impl.hpp"
