// The DARE doubling solver against an independent residual check of the bounded-real Riccati
// equation in its other (Schur-complement) form, and the closed loop it stabilizes.
#include "coevo/linalg/riccati.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "generators.hpp"

namespace {

using coevo::Mat;
using coevo::test::random_matrix;
using coevo::test::random_stable;
using coevo::test::spectral_radius;

TEST(Riccati, DoublingSolvesTheDare) {
  const int n = 8;
  const Mat A = random_stable(n, 3, 0.9);
  const Mat B = 0.05 * random_matrix(n, 2, 4);
  const Mat G = -B * B.transpose();
  const Mat H = 0.01 * Mat::Identity(n, n);
  const auto dr = coevo::linalg::dare_doubling(A, G, H, 100, 1e-15);
  ASSERT_TRUE(dr.converged);
  EXPECT_LE(dr.residual, 1e-12);
  // Independent residual check of Y = A^T Y A + H + A^T Y B (I - B^T Y B)^{-1} B^T Y A.
  const Mat& Y = dr.Y;
  const Mat W = Mat::Identity(2, 2) - B.transpose() * Y * B;
  const Mat R = A.transpose() * Y * A + H + A.transpose() * Y * B * W.inverse() * B.transpose() * Y * A - Y;
  EXPECT_LE(R.norm(), 1e-12 * Y.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat>(W).eigenvalues().minCoeff(), 0.0);
  // Stabilizing: closed loop A + B (I - B^T Y B)^{-1} B^T Y A is Schur.
  const Mat Acl = A + B * W.inverse() * B.transpose() * Y * A;
  EXPECT_LT(spectral_radius(Acl), 1.0);
}

TEST(Riccati, ScalarClosedForm) {
  // n = 1, G = 0: Y = a^2 Y + h, so Y = h / (1 - a^2).
  Mat A(1, 1), G = Mat::Zero(1, 1), H(1, 1);
  A << 0.6;
  H << 0.32;
  const auto dr = coevo::linalg::dare_doubling(A, G, H, 100, 1e-15);
  ASSERT_TRUE(dr.converged);
  EXPECT_NEAR(dr.Y(0, 0), 0.32 / (1.0 - 0.36), 1e-14);
}

}  // namespace
