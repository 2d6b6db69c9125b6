// Lanczos / Arnoldi against the dense eigensolver and against closed forms (path-graph Laplacian).
#include "coevo/dynamics/spectral.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <vector>

#include "coevo/core/errors.hpp"
#include "generators.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Triplet;
namespace dyn = coevo::dynamics;

// Laplacian of the path P_n: eigenvalues 2 - 2 cos(pi k / n), k = 0..n-1.
SpMat path_laplacian(Index n) {
  std::vector<Triplet> t;
  for (Index i = 0; i + 1 < n; ++i) {
    const int a = static_cast<int>(i), b = static_cast<int>(i + 1);
    t.emplace_back(a, a, 1.0);
    t.emplace_back(b, b, 1.0);
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
  }
  SpMat L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

TEST(Spectral, LanczosMatchesClosedFormOnPathLaplacian) {
  const Index n = 2000;
  const SpMat L = path_laplacian(n);
  dyn::SpectralSettings s;
  s.dense_threshold = 10;  // force Lanczos
  const auto sp = dyn::symmetric_extreme_eigenvalues(L, s);
  const double lmax = 2.0 - 2.0 * std::cos(std::numbers::pi * static_cast<double>(n - 1) / n);
  EXPECT_NEAR(sp.lambda_max, lmax, 1e-10);
  EXPECT_NEAR(sp.lambda_min, 0.0, 1e-9);
}

TEST(Spectral, LanczosMatchesDenseOnRandomSparse) {
  const Index n = 400;
  Mat R = coevo::test::random_matrix(n, n, 47);  // seeded (std::mt19937): the same matrix every run
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      if (std::abs(i - j) > 3) R(i, j) = 0.0;
  const Mat S = R + R.transpose();
  const SpMat Sp = S.sparseView();
  dyn::SpectralSettings s;
  s.dense_threshold = 10;
  Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
  const auto sp = dyn::symmetric_extreme_eigenvalues(Sp, s);
  EXPECT_NEAR(sp.lambda_min, es.eigenvalues()(0), 1e-9);
  EXPECT_NEAR(sp.lambda_max, es.eigenvalues()(n - 1), 1e-9);
  EXPECT_NEAR(dyn::spectral_radius_symmetric(Sp, s), es.eigenvalues().cwiseAbs().maxCoeff(), 1e-9);
  // Rectangular 2-norm against the dense SVD.
  const Mat Rr = R.leftCols(37);
  Eigen::JacobiSVD<Mat> svd(Rr);
  EXPECT_NEAR(dyn::spectral_norm(SpMat(Rr.sparseView()), s), svd.singularValues()(0), 1e-9);
  // Non-symmetric spectral radius (Arnoldi) against the dense eigensolver.
  Eigen::EigenSolver<Mat> ges(R, false);
  EXPECT_NEAR(dyn::spectral_radius(SpMat(R.sparseView()), s), ges.eigenvalues().cwiseAbs().maxCoeff(),
              1e-8);
}

TEST(Spectral, RejectsNonSquare) {
  EXPECT_THROW((void)dyn::symmetric_extreme_eigenvalues(SpMat(3, 4)), coevo::invalid_input);
}

}  // namespace
