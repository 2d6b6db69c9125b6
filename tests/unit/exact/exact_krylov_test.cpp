// The large-n kernels of issue 7 against dense references computed here: the row-wise product
// and residual of P = shift I + sign A, the fused block CG, the block Lanczos quadrature of
// B^T (rho I -+ A)^{-2} B (also with a rank-deficient B and a deflating Krylov block, as on the
// case-study networks), the z = -1 shortcut for A >= 0 (positive semidefinite), and rho_min / the
// frontier by the quadrature against the same designer with explicit solves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/linalg/block_cg.hpp"
#include "coevo/linalg/lanczos.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace cc = coevo::certificate;
namespace la = coevo::linalg;

SpMat random_symmetric(Index n, double density, double diag, unsigned seed) {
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
Mat uniform_matrix(Index r, Index c, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Mat M(r, c);
  for (Index j = 0; j < c; ++j)
    for (Index i = 0; i < r; ++i) M(i, j) = u(g);
  return M;
}

/// lambda_max(Y^T Y), Y = (rho I + sign A)^{-1} B, dense.
double dense_gram(const SpMat& A, const Mat& B, double rho, double sign) {
  Mat P = sign * Mat(A);
  P.diagonal().array() += rho;
  const Mat Y = P.llt().solve(B);
  Eigen::SelfAdjointEigenSolver<Mat> es(Y.transpose() * Y, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

TEST(ExactKrylov, RowWiseProductResidualAndBlockCgMatchDense) {
  const SpMat A = random_symmetric(150, 0.05, 0.4, 1);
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

TEST(ExactKrylov, QuadratureMatchesDenseSolves) {
  const SpMat A = random_symmetric(400, 0.02, 0.5, 3);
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

coevo::dynamics::MarketInstance market(Index nF, Index m, unsigned seed) {
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = m;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = seed;
  return coevo::dynamics::generate_market(s);
}

TEST(ExactKrylov, QuadratureOnCaseStudyNetworkWithDeflation) {
  // m = 8: influencers 3 and 7 follow everybody with weight 12 (identical columns of B), and
  // A 1 lies in the span of B (the Krylov block deflates at the first step).
  const auto inst = market(1500, 8, 5);
  const Mat B = inst.B_F_dense();
  Eigen::SelfAdjointEigenSolver<Mat> es(inst.A_F_dense(), Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
  la::BlockLanczosQuadrature q(inst.A_F, la::Block(B));
  q.extend(120);
  for (double gap : {1e-2, 1e-4, 1e-6}) {
    const double rho = lmax + gap * (lmax - lmin);
    const double ref = dense_gram(inst.A_F, B, rho, -1.0);
    EXPECT_NEAR(q.gram_lambda_max(rho, -1.0, q.steps()), ref, 1e-9 * ref) << "gap " << gap;
  }
}

TEST(ExactKrylov, PlusSideSkippedOnlyWhenDominated) {
  // A = case-study A_F (nonnegative, Gershgorin lambda_min >= 0): h is the z = +1 value; the same
  // matrix shifted to an indefinite one keeps both sides. Reference: dense two-point formula.
  const auto inst = market(300, 4, 9);
  const Mat B = inst.B_F_dense();
  cc::ExactSettings s;
  s.solve_method = cc::SolveMethod::BlockCg;
  s.certify = false;
  for (double shift : {0.0, -0.6}) {
    SpMat I(inst.n_F, inst.n_F);
    I.setIdentity();
    const SpMat A = SpMat(inst.A_F + shift * I);
    cc::ExactDesigner d(s);
    d.setup(A, B, 3, 0.05, cc::constant_eta(1.0));
    Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
    const double sr = es.eigenvalues().cwiseAbs().maxCoeff();
    for (double gap : {1e-3, 1e-1}) {
      const double rho = sr + gap;
      const double ref = std::sqrt(3.0 * std::max(dense_gram(A, B, rho, -1.0), dense_gram(A, B, rho, 1.0)));
      EXPECT_NEAR(d.h(rho).h, ref, 1e-10 * ref) << "shift " << shift << " gap " << gap;
    }
  }
}

TEST(ExactKrylov, FrontierAndRhoMinByQuadratureMatchExplicitSolves) {
  const auto inst = market(2000, 6, 13);
  const Mat B = inst.B_F_dense();
  auto eta = [](double w) { return 1.0 + 0.01 * w * w; };
  cc::ExactSettings kry, exp;
  kry.solve_method = exp.solve_method = cc::SolveMethod::BlockCg;
  kry.certify = exp.certify = false;
  exp.krylov_frontier = false;
  cc::ExactDesigner dk(kry), de(exp);
  const double theta_hat = 2e-3;
  dk.setup(inst.A_F, B, 3, theta_hat, eta);
  de.setup(inst.A_F, B, 3, theta_hat, eta);
  const auto rk = dk.rho_min(1.0), re = de.rho_min(1.0);
  ASSERT_EQ(rk.status, coevo::Status::Solved);
  ASSERT_EQ(re.status, coevo::Status::Solved);
  const double sr = dk.spectral().spectral_radius;
  EXPECT_NEAR(rk.rho - sr, re.rho - sr, 1e-8 * (re.rho - sr));
  const auto fk = dk.frontier(20), fe = de.frontier(20);
  ASSERT_EQ(fk.points.size(), fe.points.size());
  EXPECT_EQ(fe.krylov_steps, 0);
  // Either the quadrature passed its explicit check, or it was rejected and the points recomputed
  // (rho_min's own check may already have rejected it: then no quadrature is used at all).
  if (fk.krylov_steps > 0 && !(fk.krylov_check <= kry.krylov_check_tol)) {
    EXPECT_NE(fk.message.find("recomputed by explicit solves"), std::string::npos) << fk.message;
  }
  for (std::size_t k = 0; k < fk.points.size(); ++k) {
    EXPECT_NEAR(fk.points[k].h, fe.points[k].h, 1e-8 * fe.points[k].h) << k;
    EXPECT_NEAR(fk.points[k].omega, fe.points[k].omega, 1e-8) << k;
  }
}

}  // namespace

namespace {

TEST(ExactKrylov, DesignerUsesTheQuadratureWhenItPassesTheCheck) {
  // A generic sparse symmetric A (no rounding-level structure): the quadrature passes its
  // explicit check and the frontier equals the explicit-solve frontier.
  const SpMat A = random_symmetric(600, 0.01, 0.5, 21);
  const Mat B = uniform_matrix(600, 3, 104).cwiseAbs() * 0.01;
  cc::ExactSettings kry, exp;
  kry.solve_method = exp.solve_method = cc::SolveMethod::BlockCg;
  kry.certify = exp.certify = false;
  exp.krylov_frontier = false;
  cc::ExactDesigner dk(kry), de(exp);
  dk.setup(A, B, 2, 1.0, cc::constant_eta(1.0));
  de.setup(A, B, 2, 1.0, cc::constant_eta(1.0));
  const auto fk = dk.frontier(12), fe = de.frontier(12);
  EXPECT_GT(fk.krylov_steps, 0);
  EXPECT_LE(fk.krylov_check, kry.krylov_check_tol) << fk.message;
  ASSERT_EQ(fk.points.size(), fe.points.size());
  EXPECT_NEAR(fk.rho_min_at_omega_1, fe.rho_min_at_omega_1, 1e-9 * fe.rho_min_at_omega_1);
  for (std::size_t k = 0; k < fk.points.size(); ++k) {
    EXPECT_NEAR(fk.points[k].h, fe.points[k].h, 1e-8 * fe.points[k].h) << k;
    EXPECT_NEAR(fk.points[k].omega, fe.points[k].omega, 1e-8) << k;
  }
}

}  // namespace
