// The large-n path of issue 7 against dense references computed here: the block Lanczos
// quadrature of B^T (rho I -+ A)^{-2} B on a case-study network (rank-deficient B, a deflating
// Krylov block; the kernels alone: tests/unit/linalg/krylov_test.cpp), the z = -1 shortcut for A >= 0 (positive semidefinite), and rho_min / the
// frontier by the quadrature against the same designer with explicit solves.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/linalg/block_cg.hpp"
#include "coevo/linalg/lanczos.hpp"
#include "../linalg/sparse_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace cc = coevo::certificate;
namespace la = coevo::linalg;
using coevo::test::dense_gram;
using coevo::test::random_sparse_symmetric;
using coevo::test::uniform_matrix;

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
  const SpMat A = random_sparse_symmetric(600, 0.01, 0.5, 21);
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
