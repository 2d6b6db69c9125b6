// Extreme eigenvalues of symmetric matrices: dense (Eigen's self-adjoint solver on the symmetric
// part) and the power iteration for the top eigenvalue of a positive semidefinite operator given
// only by its product. Header-only. Large sparse matrices: linalg/lanczos.hpp.
#pragma once
#include <cmath>

#include <Eigen/Eigenvalues>

#include "coevo/core/types.hpp"

namespace coevo::linalg {

/// lambda_max of the symmetric part (M + M^T) / 2 of a square dense matrix (0 for an empty one).
/// For an exactly symmetric M the symmetric part is M itself (the halving is exact).
template <typename Derived>
[[nodiscard]] double lambda_max_sym(const Eigen::MatrixBase<Derived>& M);

/// lambda_min of the symmetric part (M + M^T) / 2 (0 for an empty matrix).
template <typename Derived>
[[nodiscard]] double lambda_min_sym(const Eigen::MatrixBase<Derived>& M);

struct PowerIterationResult {
  double lambda = 0.0;  ///< the last ||M v|| (a lower bound of lambda_max(M) for M PSD, |v| = 1)
  int iterations = 0;
  bool converged = false;  ///< two successive estimates within rel_tol (or M v = 0: lambda = 0)
};

/// Power iteration for the largest eigenvalue of a symmetric positive semidefinite M given by
/// apply(v, w): w = M v. Starts from v (normalized here); stops when two successive estimates
/// ||M v_k|| agree to rel_tol relative, or after max_iter products.
template <typename Apply>
[[nodiscard]] PowerIterationResult power_iteration(Apply&& apply, Vec v, int max_iter, double rel_tol);

// ---------------------------------------------------------------------------------------------

namespace detail {
template <typename Derived>
Vec symmetric_eigenvalues(const Eigen::MatrixBase<Derived>& M) {
  const Mat S = M;
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}
}  // namespace detail

template <typename Derived>
double lambda_max_sym(const Eigen::MatrixBase<Derived>& M) {
  if (M.rows() == 0) return 0.0;
  return detail::symmetric_eigenvalues(M)(M.rows() - 1);
}

template <typename Derived>
double lambda_min_sym(const Eigen::MatrixBase<Derived>& M) {
  if (M.rows() == 0) return 0.0;
  return detail::symmetric_eigenvalues(M)(0);
}

template <typename Apply>
PowerIterationResult power_iteration(Apply&& apply, Vec v, int max_iter, double rel_tol) {
  PowerIterationResult out;
  v.normalize();
  Vec w(v.size());
  for (int it = 0; it < max_iter; ++it) {
    out.iterations = it + 1;
    apply(v, w);
    const double nl = w.norm();
    if (nl == 0) {
      out.lambda = 0.0;
      out.converged = true;
      return out;
    }
    v = w / nl;
    const bool done = std::abs(nl - out.lambda) <= rel_tol * nl;
    out.lambda = nl;
    if (done) {
      out.converged = true;
      break;
    }
  }
  return out;
}

}  // namespace coevo::linalg
