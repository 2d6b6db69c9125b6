// Kernels of the exact design (compiled in src/certificate/exact_kernels.cpp). Exposed for tests
// and benchmarks; the public entry point is coevo/certificate/exact_design.hpp.
// All h-functions here work with B (n x m); the caller multiplies by sqrt(N) for Bbar.
#pragma once
#include <functional>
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

struct DareResult {
  Mat Y;
  int iterations = 0;
  bool converged = false;
  double residual = 0.0;  ///< ||Riccati residual||_F / max(1, ||Y||_F)
};

/// Stabilizing solution of the DARE Y = Ad^T Y (I + G Y)^{-1} Ad + H (structure-preserving
/// doubling), G, H symmetric. For the bounded-real case G = -Bd Bd^T, H = Cd^T Cd.
[[nodiscard]] DareResult kyp_sda_dare(const Mat& Ad, const Mat& G, const Mat& H, int max_iter,
                                      double tol);

/// Extremes of a sparse symmetric matrix by Lanczos (no reorthogonalization, the extreme Ritz
/// values are unaffected by ghosts). lambda_min <= true values inside; Ritz values lie inside the
/// spectrum. Optionally returns the Ritz vector of lambda_max (second pass).
struct LanczosResult {
  double lambda_max = 0.0;
  double lambda_min = 0.0;
  int iterations = 0;
  bool converged = false;
  Vec v_max;
};
[[nodiscard]] LanczosResult kyp_lanczos_extremes(const SpMat& A, int max_iter, double tol,
                                                 bool want_vector);

struct CgResult {
  int iterations = 0;
  bool converged = false;
  bool indefinite = false;   ///< a direction with p^T P p <= 0 was met: P is not SPD
  double relative_residual = 0.0;  ///< max_j ||r_j|| / ||b_j||
};

/// Block (multi right-hand side) CG for (shift I + sign A) Y = B with Jacobi preconditioning; one
/// sparse-times-block product per iteration. Y is the initial guess on entry.
/// With a unit vector `w` (an approximate eigenvector of A; empty for none) the iteration is
/// deflated (Saad-Yeung-Erhel-Guyomarc'h): x0 = w (w^T P b)/(w^T P w) and directions kept
/// P-orthogonal to w; then no preconditioner is used.
[[nodiscard]] CgResult kyp_block_cg(const SpMat& A, double shift, double sign, const Mat& B,
                                    Mat& Y, double tol, int max_iter, const Vec& w = Vec());

/// A == A^T exactly (pattern and values), proven in one pass over the entries with one cursor
/// per column (O(nnz), no transpose formed). Needs compressed storage with sorted row indices
/// (Eigen's usual state); false means "not proven": not exactly symmetric, or an explicit zero on
/// one side only, or unsorted storage (callers then use a tolerance check).
[[nodiscard]] bool exactly_symmetric(const SpMat& A);

/// An n x m block stored row by row (the m right-hand sides of one node are contiguous): the
/// block CG and Lanczos kernels below read a row of A once and update all m columns with it.
using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// P = shift I + sign A for a sparse symmetric A (both triangles stored, compressed), applied
/// without forming P: row i of A is read from column i of the CSC storage (symmetry), the
/// diagonal is p_ii = fl(shift + sign a_ii) (shift alone where A has no diagonal entry).
class ShiftedSymmetric {
 public:
  ShiftedSymmetric(const SpMat& A, double shift, double sign);
  [[nodiscard]] Index rows() const { return m_diag.size(); }
  [[nodiscard]] double shift() const { return m_shift; }
  [[nodiscard]] double sign() const { return m_sign; }
  [[nodiscard]] const Vec& diagonal() const { return m_diag; }
  /// Largest number of stored entries in a row of P (diagonal included): the length k of the
  /// dot products in the rounding allowance gamma_{k+2} of residual().
  [[nodiscard]] int max_row_terms() const { return m_max_terms; }
  /// Y = P X; with pdot, also pdot(j) = sum_i X(i, j) Y(i, j).
  void apply(const Block& X, Block& Y, Vec* pdot = nullptr) const;
  /// The same on raw row-major storage (n x m; pdot of length m, zeroed by the caller, or null).
  void apply_raw(const double* x, double* y, Index m, double* pdot) const;
  /// Rows [i0, i1) of the same (y and x are the whole n x m blocks; pdot sums over those rows).
  void apply_rows(const double* x, double* y, Index m, double* pdot, Index i0, Index i1) const;
  /// R = B - P Y; returns || |B| + |P| |Y| ||_F (computed in the same pass), so that
  /// ||fl(R) - (B - P Y)||_F <= gamma_{k+2} times it, k = max_row_terms().
  double residual(const Block& B, const Block& Y, Block& R) const;
  /// The M-matrix test for a Z-matrix P (off-diagonal <= 0): x > 0 and
  /// P x - g |P| |x| > 0 componentwise (g = the rounding allowance) prove that P is a
  /// nonsingular M-matrix, i.e. (P symmetric) positive definite.
  [[nodiscard]] bool m_matrix_test(const Vec& x, double g) const;

 private:
  const SpMat* m_A;
  double m_shift, m_sign;
  Vec m_diag;
  int m_max_terms = 1;
};

/// Jacobi-preconditioned CG for P Y = B, m recurrences sharing one pass over P per iteration
/// (fused: the product, the m inner products and the updates run over the rows of the blocks).
/// Y is the initial guess on entry (an empty Y, or one of the wrong size, means zero, and saves
/// the first product). Stops when max_j ||r_j|| / ||b_j|| <= tol (recursive residual); returns
/// the recursive residual (the caller computes the true one).
[[nodiscard]] CgResult kyp_block_cg_rows(const ShiftedSymmetric& P, const Block& B, Block& Y, double tol,
                                         int max_iter);

/// One block Lanczos run of a sparse symmetric A from the n x m block B, kept only as its block
/// tridiagonal T_K (the basis is not stored: three n x m blocks of memory), gives for every rho
/// the block Gauss-quadrature estimate
///     B^T (rho I + sign A)^{-2} B  ~  R0^T E1^T (rho I + sign T_K)^{-2} E1 R0,   B = Q1 R0,
/// evaluated by a block Cholesky of rho I + sign T_K (O(K m^3) per rho). So one Krylov run serves
/// all the shifts of a frontier. The run is on E = A - c I (c a diagonal value of A such that
/// a_ii - c is exact, Sterbenz): the same Krylov space, with the small eigenvalues of E resolved
/// to absolute accuracy eps ||E|| instead of eps ||A||. Local re-orthogonalization only; an
/// estimate, not a bound: callers check it against explicit solves.
class BlockLanczosQuadrature {
 public:
  BlockLanczosQuadrature(const SpMat& A, const Block& B);
  /// Runs `steps` more block steps; false when the run broke down (numerically invariant
  /// Krylov space: the estimates with the present steps are then exact).
  bool extend(int steps);
  [[nodiscard]] int steps() const { return static_cast<int>(m_diag_blocks.size()); }
  [[nodiscard]] bool broken_down() const { return m_breakdown; }
  [[nodiscard]] double shift() const { return m_c; }
  /// lambda_max of the estimate of B^T (rho I + sign A)^{-2} B from the first k <= steps()
  /// blocks; +inf when rho I + sign T_k is not positive definite (then, by Cauchy interlacing in
  /// exact arithmetic, neither is rho I + sign A). Blocks shrink when the Krylov space deflates.
  [[nodiscard]] double gram_lambda_max(double rho, double sign, int k) const;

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

/// Brent's method for a root of f in [a, b] with f(a) f(b) <= 0; stops when the bracket is
/// narrower than `width_tol`.
/// On return *other_end (if given) is the other end of the final bracket, f(b) f(other) <= 0.
[[nodiscard]] double kyp_brent(const std::function<double(double)>& f, double a, double b,
                               double fa, double fb, double width_tol, int max_iter,
                               int* iterations, double* other_end = nullptr);

}  // namespace coevo::certificate::detail
