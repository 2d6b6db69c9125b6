// Lanczos / Arnoldi against the dense eigensolver and against closed forms (path-graph Laplacian).
#include "coevo/dynamics/spectral.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "generators.hpp"
#include "shared_data.hpp"

// Spectra's Lanczos as an independent reference on the real graph (too large for the dense
// solver in a unit test: 40 s at n = 4039); the library uses coevo's own Lanczos.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>
#pragma GCC diagnostic pop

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

// n x n symmetric with about `per_row` off-diagonal entries per row, uniform in [-1, 1] at random
// positions, and a random diagonal (seeded: the same matrix every run).
SpMat random_sparse_symmetric(Index n, int per_row, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<Index> col(0, n - 1);
  std::vector<Triplet> t;
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(static_cast<int>(i), static_cast<int>(i), u(g));
    for (int k = 0; k < per_row / 2; ++k) {
      const Index j = col(g);
      if (j == i) continue;
      const double v = u(g);
      t.emplace_back(static_cast<int>(i), static_cast<int>(j), v);
      t.emplace_back(static_cast<int>(j), static_cast<int>(i), v);
    }
  }
  SpMat A(n, n);
  A.setFromTriplets(t.begin(), t.end());  // duplicates summed: still symmetric
  return A;
}

TEST(Spectral, LanczosMatchesDenseOnRandomSparseSymmetric) {
  dyn::SpectralSettings s;
  s.dense_threshold = 10;  // force Lanczos
  for (const Index n : {300, 1000, 2000}) {
    const SpMat A = random_sparse_symmetric(n, 6, static_cast<unsigned>(n));
    Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
    const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(n - 1);
    const double scale = std::max(std::abs(lmin), std::abs(lmax));
    const auto sp = dyn::symmetric_extreme_eigenvalues(A, s);
    EXPECT_NEAR(sp.lambda_min, lmin, 1e-8 * scale) << "n = " << n;
    EXPECT_NEAR(sp.lambda_max, lmax, 1e-8 * scale) << "n = " << n;
    EXPECT_NEAR(dyn::symmetric_lambda_max(A, s), lmax, 1e-8 * scale) << "n = " << n;
    EXPECT_NEAR(dyn::spectral_radius_symmetric(A, s), scale, 1e-8 * scale) << "n = " << n;
  }
}

TEST(Spectral, LanczosOnTheFacebookLaplacian) {
  COEVO_REQUIRE_SHARED("graphs");
  const auto edges = dyn::read_edge_list((coevo::test::shared_path("graphs") / "facebook_combined.txt").string());
  Index n = 0;
  std::vector<Triplet> t;
  for (const auto& e : edges) {
    n = std::max({n, e.i + 1, e.j + 1});
    const int a = static_cast<int>(e.i), b = static_cast<int>(e.j);
    t.emplace_back(a, a, 1.0);
    t.emplace_back(b, b, 1.0);
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
  }
  ASSERT_EQ(n, 4039);
  SpMat L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  L.makeCompressed();
  const auto sp = dyn::symmetric_extreme_eigenvalues(L);
  // Reference: Spectra's implicitly restarted Lanczos for lambda_max; lambda_min of a Laplacian is 0.
  Spectra::SparseSymMatProd<double, Eigen::Lower, Eigen::ColMajor, int> op(L);
  Spectra::SymEigsSolver<decltype(op)> ref(op, 1, 40);
  ref.init();
  ref.compute(Spectra::SortRule::LargestAlge, 1000, 1e-14);
  ASSERT_EQ(ref.info(), Spectra::CompInfo::Successful);
  const double lmax = ref.eigenvalues()(0);
  EXPECT_NEAR(sp.lambda_max, lmax, 1e-8 * lmax);
  EXPECT_NEAR(sp.lambda_min, 0.0, 1e-8 * lmax);
  EXPECT_NEAR(dyn::symmetric_lambda_max(L), lmax, 1e-8 * lmax);
  // Grone-Merris: lambda_max >= max degree + 1 (1045 + 1 on this graph).
  EXPECT_GE(sp.lambda_max, 1046.0);
}

TEST(Spectral, RejectsNonSquare) {
  EXPECT_THROW((void)dyn::symmetric_extreme_eigenvalues(SpMat(3, 4)), coevo::invalid_input);
}

}  // namespace
