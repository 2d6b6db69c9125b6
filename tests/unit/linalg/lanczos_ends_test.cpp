// linalg::lanczos_ends (both extremes from one Lanczos run) against dense eigensolvers and a
// closed-form spectrum.
#include "coevo/linalg/lanczos_ends.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "sparse_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
namespace la = coevo::linalg;

/// lanczos_ends(A, tol_min, tol_max) converged, each residual within its tolerance, and the dense
/// extreme eigenvalues within those residuals (Weyl: a Ritz value with residual r is within r of
/// an eigenvalue, plus rounding).
la::LanczosEnds expect_ends_match_dense(const SpMat& A, double tol_min, double tol_max) {
  const auto r = la::lanczos_ends(A, tol_min, tol_max, 5000);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.residual_min, tol_min);
  EXPECT_LE(r.residual_max, tol_max);
  const auto ev = Eigen::SelfAdjointEigenSolver<Mat>(Mat(A), Eigen::EigenvaluesOnly).eigenvalues();
  EXPECT_NEAR(r.lambda_min, ev(0), r.residual_min + 1e-13);
  EXPECT_NEAR(r.lambda_max, ev(ev.size() - 1), r.residual_max + 1e-13);
  return r;
}

TEST(LanczosEnds, RandomSparseMatchesTheDenseSpectrumWithinTheResiduals) {
  const auto r = expect_ends_match_dense(coevo::test::random_sparse_symmetric(600, 0.02, 1.0, 7), 1e-12, 1e-12);
  EXPECT_LT(r.iterations, 600);  // far fewer steps than the dimension
}

TEST(LanczosEnds, ClosedFormSpectrumOfTheSecondDifferenceMatrix) {
  // tridiag(-1, 2, -1) of size n: eigenvalues 2 - 2 cos(k pi / (n + 1)), k = 1..n
  const Index n = 300;
  std::vector<coevo::Triplet> t;
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(static_cast<int>(i), static_cast<int>(i), 2.0);
    if (i + 1 < n) {
      t.emplace_back(static_cast<int>(i), static_cast<int>(i + 1), -1.0);
      t.emplace_back(static_cast<int>(i + 1), static_cast<int>(i), -1.0);
    }
  }
  SpMat T(n, n);
  T.setFromTriplets(t.begin(), t.end());
  const double pi = std::numbers::pi, h = pi / static_cast<double>(n + 1);
  const double lmin = 2.0 - 2.0 * std::cos(h), lmax = 2.0 - 2.0 * std::cos(static_cast<double>(n) * h);
  const auto r = la::lanczos_ends(T, 1e-10, 1e-10, 5000);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.lambda_min, lmin, r.residual_min + 1e-13);
  EXPECT_NEAR(r.lambda_max, lmax, r.residual_max + 1e-13);
  EXPECT_NEAR(r.lambda_min, lmin, 1e-10);
  EXPECT_NEAR(r.lambda_max, lmax, 1e-10);
}

TEST(LanczosEnds, InvariantKrylovSpaceGivesExactValues) {
  // diag(1, 2, 3, 4, 5): the Krylov space is the whole space after 5 steps
  SpMat D(5, 5);
  for (int i = 0; i < 5; ++i) D.insert(i, i) = i + 1.0;
  D.makeCompressed();
  const auto r = la::lanczos_ends(D, 1e-14, 1e-14, 100);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 5);
  EXPECT_NEAR(r.lambda_min, 1.0, 1e-13);
  EXPECT_NEAR(r.lambda_max, 5.0, 1e-13);
}

TEST(LanczosEnds, ReportsNoConvergenceWhenTheStepBudgetIsTooSmall) {
  const SpMat A = coevo::test::random_sparse_symmetric(600, 0.02, 1.0, 7);
  const auto r = la::lanczos_ends(A, 1e-14, 1e-14, 15);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 15);
  const auto ev = Eigen::SelfAdjointEigenSolver<Mat>(Mat(A), Eigen::EigenvaluesOnly).eigenvalues();
  // Ritz values lie inside the spectrum (up to rounding) even before convergence
  EXPECT_GE(r.lambda_min, ev(0) - 1e-13);
  EXPECT_LE(r.lambda_max, ev(ev.size() - 1) + 1e-13);
}

TEST(LanczosEnds, UncompressedStorageGivesTheSameRun) {
  const SpMat A = coevo::test::random_sparse_symmetric(400, 0.03, 1.0, 3);
  SpMat U(A.rows(), A.cols());  // the same matrix, built by insert(): not compressed
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) U.insert(it.row(), it.col()) = it.value();
  ASSERT_FALSE(U.isCompressed());
  const auto a = la::lanczos_ends(A, 1e-11, 1e-11, 2000), u = la::lanczos_ends(U, 1e-11, 1e-11, 2000);
  ASSERT_TRUE(a.converged);
  EXPECT_EQ(a.iterations, u.iterations);
  EXPECT_EQ(a.lambda_min, u.lambda_min);
  EXPECT_EQ(a.lambda_max, u.lambda_max);
}

TEST(LanczosEnds, EachEndStopsAtItsOwnTolerance) {
  // a loose tolerance at one end and a tight one at the other: each end within its own
  (void)expect_ends_match_dense(coevo::test::random_sparse_symmetric(600, 0.02, 1.0, 5), 1e-4, 1e-12);
}

}  // namespace
