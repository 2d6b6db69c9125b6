// Sparse symmetric test matrices and dense references shared by the Krylov tests
// (tests/unit/linalg/krylov_test.cpp, tests/unit/exact/exact_krylov_test.cpp).
#pragma once
#include <Eigen/Dense>
#include <random>
#include <vector>

#include "coevo/core/types.hpp"

namespace coevo::test {

/// n x n symmetric, off-diagonal entries 0.02 (u - 0.3) with probability `density`, diagonal
/// diag + 0.01 u (u uniform in [0, 1], fixed seed).
inline SpMat random_sparse_symmetric(Index n, double density, double diag, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<coevo::Triplet> t;
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j)
      if (u(g) < density) {
        const double v = 0.02 * (u(g) - 0.3);
        t.emplace_back(static_cast<int>(i), static_cast<int>(j), v);
        t.emplace_back(static_cast<int>(j), static_cast<int>(i), v);
      }
  for (Index i = 0; i < n; ++i) t.emplace_back(static_cast<int>(i), static_cast<int>(i), diag + 0.01 * u(g));
  SpMat A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

/// r x c matrix with i.i.d. entries uniform in [-1, 1] (the distribution of Mat::Random), from a
/// fixed seed: the test data are the same on every run.
inline Mat uniform_matrix(Index r, Index c, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat M(r, c);
  for (Index j = 0; j < c; ++j)
    for (Index i = 0; i < r; ++i) M(i, j) = u(g);
  return M;
}

/// lambda_max(Y^T Y), Y = (rho I + sign A)^{-1} B, dense.
inline double dense_gram(const SpMat& A, const Mat& B, double rho, double sign) {
  Mat P = sign * Mat(A);
  P.diagonal().array() += rho;
  const Mat Y = P.llt().solve(B);
  Eigen::SelfAdjointEigenSolver<Mat> es(Y.transpose() * Y, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

}  // namespace coevo::test
