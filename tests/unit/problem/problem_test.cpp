// problem::Problem: validation messages, properties, make_game against the market game and
// against a dense formula of eq:costfun_new's pseudo-gradient written out here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/problem/market.hpp"
#include "coevo/problem/problem.hpp"
#include "problem_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace pr = coevo::problem;
using ::testing::HasSubstr;

std::string message_of(const pr::Problem& pb) {
  try {
    (void)pb.validate();
  } catch (const coevo::invalid_input& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Problem, ValidRandomProblemHasItsProperties) {
  const auto pb = coevo::test::random_problem(5, 3, {2, 4, 3}, 11, /*symmetric=*/false);
  const auto props = pb.validate();
  EXPECT_EQ(props.n, 5);
  EXPECT_EQ(props.m, 3);
  EXPECT_EQ(props.N, 3);
  EXPECT_EQ(props.p, 9);
  EXPECT_FALSE(props.symmetric_A);
  EXPECT_TRUE(props.schur);
  EXPECT_TRUE(props.design_ready);
  EXPECT_FALSE(props.kbar_identity);
  EXPECT_FALSE(props.kbar_uniform);
  // the spectral radius against Eigen's general eigensolver on the dense A
  Eigen::EigenSolver<Mat> es{Mat(pb.A)};
  EXPECT_NEAR(props.spectral_radius, es.eigenvalues().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(pb.offset(2), 6);
  EXPECT_EQ(pb.Kbar().cols(), 9);
}

TEST(Problem, BadDataIsRefusedNamingFieldAndAgent) {
  const auto good = coevo::test::random_problem(4, 2, {2, 3}, 3, true);
  {
    auto pb = good;
    pb.agents[1].Kbar = Mat::Ones(3, 3);
    EXPECT_THAT(message_of(pb), HasSubstr("agents[1] (agent b).Kbar: expected an m x p_i matrix with m = 2"));
  }
  {
    auto pb = good;
    pb.A.coeffRef(1, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THAT(message_of(pb), HasSubstr("Problem: A: expected finite entries"));
  }
  {
    auto pb = good;
    std::get<pr::QuadraticCost>(pb.agents[0].cost).R(0, 1) += 1.0;
    EXPECT_THAT(message_of(pb), HasSubstr("agents[0] (agent a).R: expected a symmetric matrix"));
  }
  {
    auto pb = good;
    pb.agents[1].Q = coevo::gne::Weight::scalar(-1.0);
    EXPECT_THAT(message_of(pb), HasSubstr("agents[1] (agent b).Q: expected a weight >= 0"));
  }
  {
    auto pb = good;
    pb.agents[1].Q = coevo::gne::Weight::diagonal(Vec::Constant(4, 1.0));
    pb.agents[1].Q.diag(2) = -0.5;
    EXPECT_THAT(message_of(pb), HasSubstr("agents[1] (agent b).Q (diagonal): expected entries >= 0"));
  }
  {
    auto pb = good;
    pb.agents[0].xbar = Vec::Zero(3);
    EXPECT_THAT(message_of(pb), HasSubstr("agents[0] (agent a).xbar: expected 4 entries, found 3"));
  }
  {
    auto pb = good;
    pb.agents[0].local = coevo::gne::BudgetSet{3, 1.0};
    EXPECT_THAT(message_of(pb), HasSubstr("agents[0] (agent a).local: expected a set of dimension p_i = 2"));
  }
  {
    auto pb = good;
    pb.shared[0].d = Vec::Zero(7);
    EXPECT_THAT(message_of(pb), HasSubstr("shared[0].d: expected"));
  }
  {
    auto pb = good;
    pb.next_state_bounds = pr::StateBounds{Vec::Ones(4), Vec::Zero(4)};
    EXPECT_THAT(message_of(pb), HasSubstr("next_state_bounds: expected lower <= upper"));
  }
  {
    auto pb = good;
    pb.agents.clear();
    EXPECT_THAT(message_of(pb), HasSubstr("agents: expected at least one agent"));
  }
}

TEST(Problem, UnstableAIsAPropertyNotAnError) {
  auto pb = coevo::test::random_problem(4, 2, {2, 2}, 5, true);
  pb.A = (1.5 * Mat::Identity(4, 4)).sparseView();
  const auto props = pb.validate();
  EXPECT_FALSE(props.schur);
  EXPECT_FALSE(props.design_ready);
  EXPECT_NEAR(props.spectral_radius, 1.5, 1e-14);
  EXPECT_THAT(props.message, HasSubstr("pre-stabilizing"));
  EXPECT_NO_THROW((void)pr::make_game(pb, 0.5));  // the game is defined for any A
}

TEST(Problem, MakeGameRefusesBadOmega) {
  const auto pb = coevo::test::random_problem(3, 2, {2}, 1, true);
  EXPECT_THROW((void)pr::make_game(pb, -0.1), coevo::invalid_input);
  EXPECT_THROW((void)pr::make_game(pb, std::nan("")), coevo::invalid_input);
}

// F_i = K_i' B' Q_i (A x + B K y - xbar_i) + R_i y_i + r_i with dense Eigen, from the problem's data.
Vec dense_pseudo_gradient(const pr::Problem& pb, double omega, const Vec& y, const Vec& x) {
  const Mat A(pb.A), B(pb.B);
  const Mat K = omega * pb.Kbar();
  const Vec next = A * x + B * (K * y);
  Vec F(pb.p());
  for (Index i = 0; i < pb.N(); ++i) {
    const auto& a = pb.agents[static_cast<std::size_t>(i)];
    Mat Q;
    if (a.Q.kind == coevo::gne::Weight::Kind::Scalar) Q = a.Q.s * Mat::Identity(pb.n(), pb.n());
    else if (a.Q.kind == coevo::gne::Weight::Kind::Diagonal) Q = a.Q.diag.asDiagonal();
    else Q = a.Q.dense;
    const auto& c = std::get<pr::QuadraticCost>(a.cost);
    const Vec yi = y.segment(pb.offset(i), a.p());
    Vec Fi = (omega * a.Kbar).transpose() * B.transpose() * Q * (next - a.xbar);
    if (c.R.size() > 0) Fi += c.R * yi;
    if (c.r.size() > 0) Fi += c.r;
    F.segment(pb.offset(i), a.p()) = Fi;
  }
  return F;
}

TEST(Problem, MakeGameMatchesTheDenseCostsOfEqCostfunNew) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto pb = coevo::test::random_problem(6, 3, {2, 5, 3}, seed, seed % 2 == 0);
    const double omega = 0.7;
    const auto game = pr::make_game(pb, omega);
    ASSERT_EQ(game.dimension(), 10);
    std::mt19937 rng(seed);
    std::normal_distribution<double> g;
    for (int t = 0; t < 3; ++t) {
      Vec y(10), x(6);
      for (Index k = 0; k < 10; ++k) y(k) = g(rng);
      for (Index k = 0; k < 6; ++k) x(k) = g(rng);
      Vec F;
      game.pseudo_gradient(y, x, F);
      const Vec ref = dense_pseudo_gradient(pb, omega, y, x);
      EXPECT_LE((F - ref).norm(), 1e-12 * (1.0 + ref.norm())) << "seed " << seed;
      // u = K y, x+ = A x + B K y
      EXPECT_LE((game.next_state(y, x) - (Mat(pb.A) * x + Mat(pb.B) * (omega * pb.Kbar() * y))).norm(), 1e-12 * (1 + x.norm() + y.norm()));
    }
    // the shared rows: the problem's own C y <= d + E x, then the agents' polyhedra
    const auto& sc = game.shared_constraints();
    EXPECT_GE(sc.rows(), pb.shared[0].C.rows());
  }
}

TEST(Problem, FromMarketGivesTheMarketGame) {
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = 4;
  s.n_F = 30;
  s.num_edges = 80;
  s.seed = 7;
  const auto inst = coevo::dynamics::generate_market(s);
  const auto pb = pr::from_market(inst);
  const auto props = pb.validate();
  EXPECT_TRUE(props.kbar_identity);
  EXPECT_TRUE(props.kbar_uniform);
  EXPECT_TRUE(props.symmetric_A);
  EXPECT_TRUE(props.schur);
  for (double omega : {0.0, 0.35, 1.0}) {
    const auto mine = pr::make_game(pb, omega);
    const auto theirs = coevo::coevolution::make_market_game(inst, omega);
    ASSERT_EQ(mine.dimension(), theirs.dimension());
    const Vec y = Vec::LinSpaced(mine.dimension(), 0.0, 1.0);
    const Vec x = Vec::LinSpaced(inst.n_F, -0.5, 0.5);
    Vec F1, F2;
    mine.pseudo_gradient(y, x, F1);
    theirs.pseudo_gradient(y, x, F2);
    EXPECT_LE((F1 - F2).norm(), 1e-13 * (1 + F2.norm())) << "omega " << omega;
    const auto &c1 = mine.shared_constraints(), &c2 = theirs.shared_constraints();
    ASSERT_EQ(c1.rows(), c2.rows());
    EXPECT_LE((Mat(c1.C) - Mat(c2.C)).norm(), 0.0);
    Vec r1, r2;
    c1.rhs(x, r1);
    c2.rhs(x, r2);
    EXPECT_LE((r1 - r2).norm(), 1e-13 * (1 + r2.norm()));
    for (Index i = 0; i < inst.N; ++i)
      EXPECT_DOUBLE_EQ(mine.cost(i, y, x), theirs.cost(i, y, x));
  }
}

TEST(Problem, AgentPolyhedronBecomesSharedRowsOnItsOwnBlock) {
  auto pb = coevo::test::random_problem(4, 2, {2, 3}, 9, true);
  pb.shared.clear();
  Mat G(1, 3);
  G << 1.0, -2.0, 0.5;
  pb.agents[1].polyhedron = pr::LocalRows{G, Vec::Constant(1, 0.25)};
  const auto game = pr::make_game(pb, 0.5);
  const auto& sc = game.shared_constraints();
  ASSERT_EQ(sc.rows(), 1);
  const Mat C(sc.C);
  Mat expected = Mat::Zero(1, 5);
  expected.rightCols(3) = G;
  EXPECT_EQ(C, expected);
  EXPECT_EQ(sc.d(0), 0.25);
}

}  // namespace
