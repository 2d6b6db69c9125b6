// lambda_max_sym / lambda_min_sym against closed forms and power_iteration against the dense
// eigensolver.
#include "coevo/linalg/symmetric_eigen.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "generators.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;

// Path Laplacian P_n (dense): eigenvalues 2 - 2 cos(pi k / n), k = 0..n-1.
Mat path_laplacian(Index n) {
  Mat L = Mat::Zero(n, n);
  for (Index i = 0; i + 1 < n; ++i) {
    L(i, i) += 1.0;
    L(i + 1, i + 1) += 1.0;
    L(i, i + 1) = L(i + 1, i) = -1.0;
  }
  return L;
}

TEST(SymmetricEigen, ExtremesOfThePathLaplacian) {
  const Index n = 40;
  const Mat L = path_laplacian(n);
  EXPECT_NEAR(coevo::linalg::lambda_max_sym(L), 2.0 - 2.0 * std::cos(std::numbers::pi * (n - 1) / n), 1e-13);
  EXPECT_NEAR(coevo::linalg::lambda_min_sym(L), 0.0, 1e-13);
  // Only the symmetric part counts: adding a skew-symmetric part changes nothing.
  Mat S = Mat::Zero(n, n);
  S(0, 3) = 5.0;
  S(3, 0) = -5.0;
  EXPECT_NEAR(coevo::linalg::lambda_max_sym(L + S), coevo::linalg::lambda_max_sym(L), 1e-13);
  EXPECT_EQ(coevo::linalg::lambda_max_sym(Mat(0, 0)), 0.0);
}

TEST(SymmetricEigen, PowerIterationMatchesTheDenseSolver) {
  const Mat C = coevo::test::random_matrix(30, 12, 5);
  const Mat M = C.transpose() * C;
  const auto pw = coevo::linalg::power_iteration([&](const Vec& v, Vec& w) { w.noalias() = M * v; }, Vec::Ones(12),
                                                 5000, 1e-14);
  EXPECT_TRUE(pw.converged);
  const double ref = Eigen::SelfAdjointEigenSolver<Mat>(M, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  EXPECT_LE(pw.lambda, ref * (1.0 + 1e-12));  // ||M v|| <= lambda_max for a unit v
  EXPECT_NEAR(pw.lambda, ref, 1e-6 * ref);
  const auto zero = coevo::linalg::power_iteration([](const Vec&, Vec& w) { w.setZero(); }, Vec::Ones(3), 10, 1e-8);
  EXPECT_EQ(zero.lambda, 0.0);
  EXPECT_TRUE(zero.converged);
}

}  // namespace
