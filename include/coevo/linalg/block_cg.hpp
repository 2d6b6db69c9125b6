// Block (multi right-hand side) conjugate gradients for shifted sparse symmetric systems
// (shift I + sign A) Y = B: Jacobi-preconditioned or deflated by an approximate eigenvector, and
// a fused row-major variant with one pass over P per iteration. Header-only; definitions in
// detail/block_cg_impl.hpp.
#pragma once
#include "coevo/core/types.hpp"
#include "coevo/linalg/sparse_symmetric.hpp"

namespace coevo::linalg {

struct CgResult {
  int iterations = 0;
  bool converged = false;
  bool indefinite = false;         ///< a direction with p^T P p <= 0 was met: P is not SPD
  double relative_residual = 0.0;  ///< max_j ||r_j|| / ||b_j||
};

/// Block CG for (shift I + sign A) Y = B with Jacobi preconditioning; one sparse-times-block
/// product per iteration. Y is the initial guess on entry (zero when its size is wrong).
/// With a unit vector `w` (an approximate eigenvector of A; empty for none) the iteration is
/// deflated (Saad-Yeung-Erhel-Guyomarc'h): x0 = w (w^T P b)/(w^T P w) and directions kept
/// P-orthogonal to w; then no preconditioner is used. Returns the true residual at the end.
[[nodiscard]] inline CgResult block_cg(const SpMat& A, double shift, double sign, const Mat& B, Mat& Y, double tol,
                                       int max_iter, const Vec& w = Vec());

/// Jacobi-preconditioned CG for P Y = B, m recurrences sharing one pass over P per iteration
/// (fused: the product, the m inner products and the updates run over the rows of the blocks).
/// Y is the initial guess on entry (an empty Y, or one of the wrong size, means zero, and saves
/// the first product). Stops when max_j ||r_j|| / ||b_j|| <= tol (recursive residual); returns
/// the recursive residual (the caller computes the true one).
[[nodiscard]] inline CgResult block_cg_rows(const ShiftedSymmetric& P, const Block& B, Block& Y, double tol,
                                            int max_iter);

}  // namespace coevo::linalg

#include "coevo/linalg/detail/block_cg_impl.hpp"
