// problem::Constants against (a) the market's own constants (dynamics::game_constants) on the
// market written as a Problem, and (b) brute force on random problems with p_i != m and
// non-symmetric A: the Jacobians dF/dy and dF/dx rebuilt column by column from the game's
// pseudo-gradient (F is affine, so differences are exact up to rounding), the eigenvalues of the
// symmetric part, and sampled monotonicity / Lipschitz ratios.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <limits>
#include <random>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/market.hpp"
#include "problem_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace pr = coevo::problem;

TEST(Constants, MarketAsProblemGivesTheMarketConstants) {
  coevo::dynamics::MarketSettings s;
  s.N = 4;
  s.m = 3;
  s.n_F = 40;
  s.num_edges = 120;
  s.seed = 31;
  const auto inst = coevo::dynamics::generate_market(s);
  const pr::Constants c(pr::from_market(inst));
  for (double omega : {0.0, 0.2, 0.5, 0.9, 1.0}) {
    const auto gc = coevo::dynamics::game_constants(inst, omega);
    EXPECT_NEAR(c.eta(omega), gc.eta, 1e-12 * gc.eta) << "omega " << omega;
    EXPECT_NEAR(c.ell(omega), gc.ell, 1e-12 * gc.ell) << "omega " << omega;
    EXPECT_NEAR(c.theta_hat_bound(), gc.theta_hat, 1e-13 * gc.theta_hat);
  }
  EXPECT_EQ(c.theta_hat_bound(), coevo::dynamics::theta_hat(inst));  // the same operations
  // the exact theta_hat = ||q|| ||B' A|| never exceeds the paper's bound ||q|| ||A|| ||B||
  Vec q = inst.q;
  const double exact = q.norm() * Eigen::JacobiSVD<Mat>(Mat(inst.B_F).transpose() * Mat(inst.A_F)).singularValues()(0);
  EXPECT_NEAR(c.theta_hat(), exact, 1e-12 * exact);
  EXPECT_LE(c.theta_hat(), c.theta_hat_bound() * (1 + 1e-14));
}

// dF/dy and dF/dx column by column from the game (F affine: F(e_j, 0) - F(0, 0)).
struct Jacobians {
  Mat Jy, Jx;
};
Jacobians brute_force_jacobians(const pr::Problem& pb, double omega) {
  const auto game = pr::make_game(pb, omega);
  const Index p = pb.p(), n = pb.n();
  Vec F0, F;
  game.pseudo_gradient(Vec::Zero(p), Vec::Zero(n), F0);
  Jacobians J{Mat(p, p), Mat(p, n)};
  for (Index j = 0; j < p; ++j) {
    game.reset_state_cache();
    game.pseudo_gradient(Vec::Unit(p, j), Vec::Zero(n), F);
    J.Jy.col(j) = F - F0;
  }
  for (Index j = 0; j < n; ++j) {
    game.reset_state_cache();
    game.pseudo_gradient(Vec::Zero(p), Vec::Unit(n, j), F);
    J.Jx.col(j) = F - F0;
  }
  return J;
}

TEST(Constants, RandomProblemsAgainstBruteForce) {
  struct Case {
    Index n, m;
    std::vector<Index> sizes;
    bool symmetric;
  };
  const std::vector<Case> cases = {{5, 3, {2, 4, 3}, false}, {7, 2, {3, 1}, false}, {4, 4, {4, 4, 4}, true},
                                   {6, 3, {1, 2, 5, 3}, false}};
  unsigned seed = 100;
  for (const auto& cs : cases) {
    const auto pb = coevo::test::random_problem(cs.n, cs.m, cs.sizes, ++seed, cs.symmetric);
    const pr::Constants c(pb);
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    for (double omega : {0.0, 0.3, 1.0}) {
      const auto J = brute_force_jacobians(pb, omega);
      const Mat S = 0.5 * (J.Jy + J.Jy.transpose());
      const double eta_bf = Eigen::SelfAdjointEigenSolver<Mat>(S).eigenvalues()(0);
      const double ell_bf = Eigen::JacobiSVD<Mat>(J.Jy).singularValues()(0);
      const double theta_bf = Eigen::JacobiSVD<Mat>(J.Jx).singularValues()(0);
      const double scale = 1.0 + J.Jy.norm();
      EXPECT_NEAR(c.eta(omega), eta_bf, 1e-10 * scale) << "seed " << seed << " omega " << omega;
      EXPECT_NEAR(c.ell(omega), ell_bf, 1e-10 * scale) << "seed " << seed << " omega " << omega;
      EXPECT_NEAR(c.theta(omega), theta_bf, 1e-10 * (1.0 + J.Jx.norm())) << "seed " << seed << " omega " << omega;
      // sampled ratios: (F(y1) - F(y2))'(y1 - y2) >= eta |dy|^2, |F(y1) - F(y2)| <= ell |dy|,
      // |F(y, x1) - F(y, x2)| <= theta |dx|, and the largest sampled ratios come close
      const auto game = pr::make_game(pb, omega);
      const Index p = pb.p(), n = pb.n();
      double best_ell = 0.0, best_theta = 0.0, worst_eta = 1e300;
      for (int t = 0; t < 400; ++t) {
        Vec y1(p), y2(p), x1(n), x2(n);
        for (Index k = 0; k < p; ++k) y1(k) = g(rng), y2(k) = g(rng);
        for (Index k = 0; k < n; ++k) x1(k) = g(rng), x2(k) = g(rng);
        Vec F1, F2, F3;
        game.pseudo_gradient(y1, x1, F1);
        game.pseudo_gradient(y2, x1, F2);
        game.pseudo_gradient(y1, x2, F3);
        const Vec dy = y1 - y2, dx = x1 - x2;
        const double mono = (F1 - F2).dot(dy) / dy.squaredNorm();
        const double lip = (F1 - F2).norm() / dy.norm();
        const double lipx = (F1 - F3).norm() / dx.norm();
        EXPECT_GE(mono, c.eta(omega) - 1e-10 * scale);
        EXPECT_LE(lip, c.ell(omega) + 1e-10 * scale);
        EXPECT_LE(lipx, c.theta(omega) + 1e-10 * (1.0 + J.Jx.norm()));
        worst_eta = std::min(worst_eta, mono);
        best_ell = std::max(best_ell, lip);
        best_theta = std::max(best_theta, lipx);
      }
      EXPECT_GE(best_ell, 0.3 * c.ell(omega));  // random directions reach a fair part of the norm
      if (omega > 0) {
        EXPECT_GE(best_theta, 0.3 * c.theta(omega));
      }
      EXPECT_LE(worst_eta, c.ell(omega) + 1e-10 * scale);
    }
    // the paper's bound is an upper bound on the exact theta_hat, theta(omega) = omega theta_hat
    EXPECT_LE(c.theta_hat(), c.theta_hat_bound() * (1 + 1e-12));
    EXPECT_NEAR(c.theta(0.25), 0.25 * c.theta_hat(), 1e-15 * c.theta_hat());
    // the bound's factors, independently: ||col(Q_i A)|| from the stacked dense matrix
    Mat stacked(pb.N() * pb.n(), pb.n());
    for (Index i = 0; i < pb.N(); ++i) {
      const auto& a = pb.agents[static_cast<std::size_t>(i)];
      Mat Q = a.Q.kind == coevo::gne::Weight::Kind::Scalar   ? Mat(a.Q.s * Mat::Identity(pb.n(), pb.n()))
              : a.Q.kind == coevo::gne::Weight::Kind::Diagonal ? Mat(a.Q.diag.asDiagonal())
                                                              : a.Q.dense;
      stacked.middleRows(i * pb.n(), pb.n()) = Q * Mat(pb.A);
    }
    const double nqa = Eigen::JacobiSVD<Mat>(stacked).singularValues()(0);
    EXPECT_NEAR(c.norm_QA(), nqa, 1e-10 * nqa);
    double nbk = 0.0;
    for (const auto& a : pb.agents) nbk = std::max(nbk, Eigen::JacobiSVD<Mat>(Mat(pb.B) * a.Kbar).singularValues()(0));
    EXPECT_NEAR(c.norm_BKbar(), nbk, 1e-10 * nbk);
    // eta_function returns the same values and outlives the Constants object
    auto f = pr::Constants(pb).eta_function();
    EXPECT_DOUBLE_EQ(f(0.6), c.eta(0.6));
    const auto mc = c.at(0.6);
    EXPECT_TRUE(mc.exact);
    EXPECT_DOUBLE_EQ(mc.eta, c.eta(0.6));
  }
}

TEST(Constants, RefusesNonFiniteOmega) {
  const pr::Constants c(coevo::test::random_problem(3, 2, {2}, 4, true));
  EXPECT_THROW((void)c.eta(std::numeric_limits<double>::infinity()), coevo::invalid_input);
}

}  // namespace
