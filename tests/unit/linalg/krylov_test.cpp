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

TEST(Lanczos, ThickRestartLargestMatchesDenseAtBothEnds) {
  const Index n = 600;
  const SpMat A = random_sparse_symmetric(n, 0.02, 0.5, 11);
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues()(n - 1), lmin = es.eigenvalues()(0);
  const double c = 2.0;  // c I - A and c I + A are positive definite here (spectrum within [0.3, 0.7])
  ASSERT_LT(lmax, c);
  for (const double sign : {1.0, -1.0}) {
    const double want = sign > 0 ? c + lmax : c - lmin;
    for (const Index basis : {Index{12}, Index{40}}) {
      const auto top = la::lanczos_largest(A, c, sign, basis, 2000, 1e-13);
      EXPECT_TRUE(top.converged) << "sign " << sign << " basis " << basis;
      // the residual bounds the error (Weyl), and the test bounds the residual
      EXPECT_LE(std::abs(top.lambda - want), top.residual + 1e-14 * want);
      EXPECT_LE(top.residual, 1e-13 * top.lambda);
      EXPECT_NEAR(top.lambda, want, 1e-12 * want) << "sign " << sign << " basis " << basis;
      EXPECT_GE(top.products, 1);
    }
  }
}

TEST(Lanczos, ThickRestartInvariantSpaceAndRestartLimit) {
  // n below the basis: the Krylov space becomes the whole space, the answer is exact.
  const SpMat S = random_sparse_symmetric(7, 0.5, 0.5, 3);
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(S), Eigen::EigenvaluesOnly);
  const auto small = la::lanczos_largest(S, 0.0, 1.0, 20, 0, 1e-15);
  EXPECT_TRUE(small.converged);
  EXPECT_NEAR(small.lambda, es.eigenvalues()(6), 1e-14);
  // No restart allowed and an unreachable tolerance: not converged, and the Ritz value is
  // still inside the spectrum (a lower bound of lambda_max).
  const SpMat A = random_sparse_symmetric(800, 0.02, 0.5, 5);
  Eigen::SelfAdjointEigenSolver<Mat> ea(Mat(A), Eigen::EigenvaluesOnly);
  const auto top = la::lanczos_largest(A, 0.0, 1.0, 4, 0, 1e-16);
  EXPECT_FALSE(top.converged);
  EXPECT_EQ(top.restarts, 0);
  EXPECT_LE(top.lambda, ea.eigenvalues()(799) + 1e-14);
  EXPECT_GT(top.residual, 0.0);
}

}  // namespace
