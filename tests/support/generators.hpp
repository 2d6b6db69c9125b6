// Random test data in one place: Gaussian matrices, stable (Schur) matrices with a chosen
// spectral radius, and the dense spectral radius they are scaled with. Deterministic for a
// given seed (std::mt19937, the standard's fixed algorithm; std::normal_distribution is
// implementation-defined, so exact values may differ between standard libraries, never the
// properties the tests check).
#pragma once
#include <Eigen/Dense>
#include <random>

#include "coevo/core/types.hpp"

namespace coevo::test {

/// r x c matrix with i.i.d. standard normal entries (column by column).
inline Mat random_matrix(Index r, Index c, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  Mat M(r, c);
  for (Index j = 0; j < c; ++j)
    for (Index i = 0; i < r; ++i) M(i, j) = normal(gen);
  return M;
}

/// Symmetric n x n: the symmetric part of a Gaussian matrix.
inline Mat random_symmetric(Index n, unsigned seed) {
  const Mat M = random_matrix(n, n, seed);
  return 0.5 * (M + M.transpose());
}

/// Spectral radius of a dense square matrix (eigenvalues by the QR algorithm).
inline double spectral_radius(const Mat& A) {
  return Eigen::EigenSolver<Mat>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

/// Random n x n matrix scaled to spectral radius sr (Schur when sr < 1); symmetric on request.
inline Mat random_stable(Index n, unsigned seed, double sr, bool symmetric = false) {
  Mat A = symmetric ? random_symmetric(n, seed) : random_matrix(n, n, seed);
  return A * (sr / spectral_radius(A));
}

}  // namespace coevo::test
