// The Krylov kernels against dense references computed here: the row-wise product and residual
// of P = shift I + sign A, the fused block CG (and its indefiniteness report), the block Lanczos
// quadrature of B^T (rho I -+ A)^{-2} B with a rank-deficient B, and the Lanczos extremes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "coevo/linalg/block_cg.hpp"
#include "coevo/linalg/lanczos.hpp"
#include "sparse_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
using coevo::test::dense_gram;
using coevo::test::random_sparse_symmetric;
using coevo::test::uniform_matrix;
namespace la = coevo::linalg;

TEST(BlockCg, RowWiseProductResidualAndBlockCgMatchDense) {
  const SpMat A = random_sparse_symmetric(150, 0.05, 0.4, 1);
  const Mat B = uniform_matrix(150, 3, 101);
  for (double sign : {-1.0, 1.0}) {
    const double shift = 0.9;
    const la::ShiftedSymmetric op(A, shift, sign);
    Mat P = sign * Mat(A);
    P.diagonal().array() += shift;
    la::Block X = uniform_matrix(150, 3, 102), Y;
    Vec pdot;
    op.apply(X, Y, &pdot);
    EXPECT_LE((Mat(Y) - P * Mat(X)).norm(), 1e-14 * (P.norm() * Mat(X).norm()));
    EXPECT_NEAR(pdot(1), Mat(X).col(1).dot(P * Mat(X).col(1)), 1e-13);
    la::Block R;
    const la::Block Bb = B;
    const double absn = op.residual(Bb, X, R);
    EXPECT_LE((Mat(R) - (B - P * Mat(X))).norm(), 1e-14 * absn);
    EXPECT_NEAR(absn, (B.cwiseAbs() + P.cwiseAbs() * Mat(X).cwiseAbs()).norm(), 1e-12 * absn);
    la::Block Ycg = la::Block::Zero(150, 3);
    const auto cg = la::block_cg_rows(op, Bb, Ycg, 1e-13, 1000);
    EXPECT_TRUE(cg.converged);
    EXPECT_FALSE(cg.indefinite);
    const Mat Yd = P.llt().solve(B);
    EXPECT_LE((Mat(Ycg) - Yd).norm(), 1e-11 * Yd.norm());
  }
  // Indefinite: shift below lambda_max(A) is reported.
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
  const la::ShiftedSymmetric bad(A, es.eigenvalues().maxCoeff() - 1e-3, -1.0);
  la::Block Y0 = la::Block::Zero(150, 3);
  EXPECT_TRUE(la::block_cg_rows(bad, la::Block(B), Y0, 1e-13, 2000).indefinite);
}

TEST(BlockLanczosQuadrature, MatchesDenseSolves) {
  const SpMat A = random_sparse_symmetric(400, 0.02, 0.5, 3);
  Mat B = uniform_matrix(400, 4, 103);
  B.col(3) = B.col(1);  // rank deficient, as two macro influencers
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
  la::BlockLanczosQuadrature q(A, la::Block(B));
  q.extend(60);
  for (double gap : {1e-1, 1e-3, 1e-6}) {
    const double rho = lmax + gap * (lmax - lmin);
    for (double sign : {-1.0, 1.0}) {
      const double ref = dense_gram(A, B, rho, sign);
      EXPECT_NEAR(q.gram_lambda_max(rho, sign, q.steps()), ref, 1e-9 * ref) << "gap " << gap << " sign " << sign;
    }
  }
  // Below the top of the spectrum the estimate says: not positive definite.
  EXPECT_EQ(q.gram_lambda_max(lmax - 1e-3 * (lmax - lmin), -1.0, q.steps()), std::numeric_limits<double>::infinity());
}

TEST(Lanczos, ExtremesAndRitzVectorMatchDense) {
  const SpMat A = random_sparse_symmetric(300, 0.03, 0.5, 7);
  const Mat Ad = Mat(A);
  Eigen::SelfAdjointEigenSolver<Mat> es(Ad, Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
  const auto lz = la::lanczos_extremes(A, 300, 1e-13, true);
  EXPECT_TRUE(lz.converged);
  // Ritz values lie inside the spectrum.
  EXPECT_LE(lz.lambda_max, lmax + 1e-12);
  EXPECT_GE(lz.lambda_min, lmin - 1e-12);
  EXPECT_NEAR(lz.lambda_max, lmax, 1e-10 * (lmax - lmin));
  EXPECT_NEAR(lz.lambda_min, lmin, 1e-10 * (lmax - lmin));
  ASSERT_EQ(lz.v_max.size(), 300);
  EXPECT_NEAR(lz.v_max.norm(), 1.0, 1e-12);
  EXPECT_LE((A * lz.v_max - lz.lambda_max * lz.v_max).norm(), 1e-6 * (lmax - lmin));
}

}  // namespace
