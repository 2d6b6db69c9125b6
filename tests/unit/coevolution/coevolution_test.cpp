// The co-evolution loop against a closed form (scalar game), the rate fit against exact
// geometric sequences, and the market game's data against its definition.
#include "coevo/coevolution/coevolution.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>
#include <vector>

#include "coevo/coevolution/market_game.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/file_game.hpp"
#include "coevo/gne/forward_backward.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "generators.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace co = coevo::coevolution;
namespace gne = coevo::gne;
namespace dyn = coevo::dynamics;

TEST(ObservedRate, ExactOnGeometricSequences) {
  for (double rate : {0.3, 0.65, 0.97}) {
    std::vector<double> e;
    for (int k = 0; k < 40; ++k) e.push_back(5.0 * std::pow(rate, k));
    double ratio = 0;
    EXPECT_NEAR(co::observed_rate(e, 1e-300, &ratio), rate, 1e-12);
    EXPECT_NEAR(ratio, rate, 1e-12);
  }
  EXPECT_TRUE(std::isnan(co::observed_rate({1.0}, 0.0)));
}

// One firm, one follower, one influencer, no constraints that bind:
//   J = 1/2 q (a x + b k y - xbar)^2 + 1/2 r y^2  =>  y*(x) = -k b q (a x - xbar) / (q b^2 k^2 + r),
//   x+ = a (1 - s) x + s xbar, s = q b^2 k^2 / (q b^2 k^2 + r): rate |a (1 - s)|, x* = s xbar / (1 - a (1 - s)).
/// One agent on a scalar system x+ = a x + b k y, cost q/2 (a x + b k y - xbar)^2 + r/2 y^2, an
/// inactive box: the GNE and the loop have closed forms.
gne::QuadraticGame scalar_game(double a, double b, double k, double q, double r, double xbar) {
  Mat A(1, 1), B(1, 1);
  A << a;
  B << b;
  gne::QuadraticGame game(SpMat(A.sparseView()), SpMat(B.sparseView()));
  gne::QuadraticAgent agent;
  agent.K = k * Mat::Identity(1, 1);
  agent.Q = gne::Weight::scalar(q);
  agent.xbar = Vec::Constant(1, xbar);
  agent.R = r * Mat::Identity(1, 1);
  agent.local = gne::Box(Vec::Constant(1, -1e6), Vec::Constant(1, 1e6));
  game.add_agent(agent);
  return game;
}

gne::Settings tight_gne_settings() {
  gne::Settings gs;
  gs.eps_abs = 1e-13;
  return gs;
}

TEST(CoEvolution, ScalarGameMatchesClosedForm) {
  const double a = 0.8, b = 0.5, k = 0.9, q = 2.0, r = 0.3, xbar = 4.0;
  const auto game = scalar_game(a, b, k, q, r, xbar);
  gne::SolodovTseng<gne::QuadraticGame> solver(tight_gne_settings());
  co::Settings cs;
  cs.eps = 1e-12;
  co::CoEvolution loop(game, solver, cs);
  const auto& res = loop.run(Vec::Constant(1, -3.0));
  ASSERT_TRUE(res.converged) << res.message;
  const double s = q * b * b * k * k / (q * b * b * k * k + r);
  const double rate = std::abs(a * (1 - s));
  const double xstar = s * xbar / (1 - a * (1 - s));
  EXPECT_NEAR(res.x_final(0), xstar, 1e-10);
  EXPECT_NEAR(res.observed_rate, rate, 1e-6);
  ASSERT_TRUE(res.equilibrium.done);
  EXPECT_NEAR(res.equilibrium.x_star(0), xstar, 1e-10);
  EXPECT_LE(res.equilibrium.residual, 1e-10);
  EXPECT_FALSE(res.state_constraint_active);
  // The recorded trajectory follows the closed form step by step.
  double x = -3.0;
  for (const auto& rec : res.trajectory) {
    EXPECT_NEAR(rec.x(0), x, 1e-9 * (1 + std::abs(x)));
    EXPECT_NEAR(rec.y(0), -k * b * q * (a * x - xbar) / (q * b * b * k * k + r), 1e-9);
    x = a * (1 - s) * x + s * xbar;
  }
}

// run() on a temporary loop returns the result by value: a reference bound to it outlives the
// loop (under ASan a dangling member reference would be reported here). Checked against the
// closed form of the scalar game above, written again here.
TEST(CoEvolution, RunOnATemporaryLoopReturnsAResultThatOutlivesIt) {
  const double a = 0.7, b = 1.0, k = 1.0, q = 1.0, r = 1.0, xbar = 2.0;
  const auto game = scalar_game(a, b, k, q, r, xbar);
  gne::SolodovTseng<gne::QuadraticGame> solver(tight_gne_settings());
  co::Settings cs;
  cs.eps = 1e-12;
  const auto& res = co::CoEvolution(game, solver, cs).run(Vec::Constant(1, 5.0));
  ASSERT_TRUE(res.converged) << res.message;
  const double s = q * b * b * k * k / (q * b * b * k * k + r);
  EXPECT_NEAR(res.x_final(0), s * xbar / (1 - a * (1 - s)), 1e-10);
  ASSERT_FALSE(res.trajectory.empty());
  EXPECT_NEAR(res.trajectory.front().x(0), 5.0, 1e-15);
}

// What the concepts accept and refuse (the refusal with its message: the compile-fail ctest
// CoEvolution.CompileFail.GameWithoutDynamics).
static_assert(gne::Game<gne::QuadraticGame> && gne::Game<gne::AffineGame> && gne::Game<gne::FileGame>);
static_assert(co::DynamicGame<gne::QuadraticGame>);
static_assert(!co::DynamicGame<gne::AffineGame>, "AffineGame has no next_state / input / A / B");
static_assert(!gne::Game<int> && !co::DynamicGame<int>);
static_assert(gne::SolverFor<gne::SolodovTseng<gne::QuadraticGame>, gne::QuadraticGame>);
static_assert(gne::SolverFor<gne::Extragradient<gne::AffineGame>, gne::AffineGame>);
static_assert(gne::SolverFor<gne::ForwardBackward<gne::QuadraticGame>, gne::QuadraticGame>);
static_assert(!gne::SolverFor<gne::SolodovTseng<gne::AffineGame>, gne::QuadraticGame>, "a solver for another game");

// The loop owns what it runs: built from temporaries (nothing outlives the statement but the
// loop), and a copy: changing the caller's game afterwards does not change the loop's. Checked
// against the closed form of the scalar game.
TEST(CoEvolution, OwnsItsGameAndSolver) {
  const double a = 0.8, b = 0.5, k = 0.9, q = 2.0, r = 0.3, xbar = 4.0;
  const double s = q * b * b * k * k / (q * b * b * k * k + r);
  const double xstar = s * xbar / (1 - a * (1 - s));
  co::Settings cs;
  cs.eps = 1e-12;
  co::CoEvolution from_temporaries(scalar_game(a, b, k, q, r, xbar),
                                   gne::SolodovTseng<gne::QuadraticGame>(tight_gne_settings()), cs);
  const auto& r1 = from_temporaries.run(Vec::Constant(1, -3.0));
  ASSERT_TRUE(r1.converged) << r1.message;
  EXPECT_NEAR(r1.x_final(0), xstar, 1e-10);

  auto game = scalar_game(a, b, k, q, r, xbar);
  gne::SolodovTseng<gne::QuadraticGame> solver(tight_gne_settings());
  co::CoEvolution loop(game, solver, cs);
  game.set_target(0, Vec::Constant(1, -100.0));  // the caller's copy only
  const auto& r2 = loop.run(Vec::Constant(1, -3.0));
  ASSERT_TRUE(r2.converged) << r2.message;
  EXPECT_NEAR(r2.x_final(0), xstar, 1e-10);
  EXPECT_EQ(loop.game().agent(0).xbar(0), xbar);
  EXPECT_TRUE(coevo::is_usable(loop.solver().result().status));
  EXPECT_EQ(solver.result().status, coevo::Status::Unsolved);  // the caller's solver was not used
  // the loop's own game can be changed between runs: new target, new closed form
  loop.game().set_target(0, Vec::Constant(1, 1.0));
  const auto& r3 = loop.run(Vec::Constant(1, 0.0));
  ASSERT_TRUE(r3.converged) << r3.message;
  EXPECT_NEAR(r3.x_final(0), s * 1.0 / (1 - a * (1 - s)), 1e-10);
}

// Settings::callback sees every step and stops the run with Status::Interrupted; verbose output
// goes to Settings::log; time_limit_s stops with Status::TimeLimit.
TEST(CoEvolution, CallbackLogAndTimeLimitFollowTheHouseConventions) {
  const auto game = scalar_game(0.8, 0.5, 0.9, 2.0, 0.3, 4.0);
  gne::SolodovTseng<gne::QuadraticGame> solver(tight_gne_settings());
  co::Settings cs;
  cs.eps = 1e-12;
  std::vector<int> seen;
  cs.callback = [&](const co::StepRecord& rec) {
    seen.push_back(rec.k);
    return rec.k < 2;
  };
  std::ostringstream log;
  cs.verbose = true;
  cs.log = &log;
  co::CoEvolution loop(game, solver, cs);
  const auto& r = loop.run(Vec::Constant(1, -3.0));
  EXPECT_EQ(r.status, coevo::Status::Interrupted);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(r.steps, 3);
  EXPECT_NE(r.message.find("callback"), std::string::npos);
  EXPECT_NE(log.str().find("step 2 "), std::string::npos) << log.str();
  EXPECT_EQ(log.str().find("step 3 "), std::string::npos) << log.str();

  // 20 ms per step (a slow callback) against a 50 ms limit: the run stops after about three
  // steps, long before the ~35 steps it needs to converge (rate 0.34 from 3 to 1e-12)
  co::Settings timed;
  timed.eps = 1e-12;
  timed.time_limit_s = 0.05;
  timed.callback = [](const co::StepRecord&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return true;
  };
  const auto& t = co::CoEvolution(game, solver, timed).run(Vec::Constant(1, -3.0));
  EXPECT_EQ(t.status, coevo::Status::TimeLimit) << t.message;
  EXPECT_FALSE(t.converged);
  EXPECT_GE(t.time_s, 0.05);
  EXPECT_LE(t.steps, 10);
}

// Several agents with local boxes that bind, no shared rows: every step of the loop and its final
// equilibrium check recomputed here from the game's matrices with Eigen alone (not the loop's
// self-reported residuals):
//   x_{k+1} = A x_k + B sum_i K_i y_{k,i}                     (eq:closed_loop_dynamics)
//   F_i(y, x) = K_i' B' Q_i (A x + B K y - xbar_i) + R_i y_i  (eq:costfun_new)
//   natural residual ||y - clip(y - F(y, x), lo, hi)||_2 of y_k at x_k (a GNE of the boxes),
//   x* = (I - A)^{-1} B K y* with y* the GNE at x* (Definition def:e_GNEP).
TEST(CoEvolution, EveryStepRecheckedFromTheGameMatrices) {
  const Index n = 6, m = 2, N = 3, p_i = 2;
  const Mat A = coevo::test::random_stable(n, 71, 0.6);
  const Mat B = 0.5 * coevo::test::random_matrix(n, m, 72);
  gne::QuadraticGame game(SpMat(A.sparseView()), SpMat(B.sparseView()));
  std::vector<Mat> K(N);
  std::vector<Vec> xbar(N);
  const Vec q = Vec::LinSpaced(N, 1.0, 2.0), r = Vec::LinSpaced(N, 0.5, 1.5);
  const Vec lo = Vec::Constant(p_i, -0.4), hi = Vec::Constant(p_i, 0.3);
  for (Index i = 0; i < N; ++i) {
    K[static_cast<std::size_t>(i)] = coevo::test::random_matrix(m, p_i, 80 + static_cast<unsigned>(i));
    xbar[static_cast<std::size_t>(i)] = 3.0 * coevo::test::random_matrix(n, 1, 90 + static_cast<unsigned>(i)).col(0);
    gne::QuadraticAgent agent;
    agent.K = K[static_cast<std::size_t>(i)];
    agent.Q = gne::Weight::scalar(q(i));
    agent.xbar = xbar[static_cast<std::size_t>(i)];
    agent.R = r(i) * Mat::Identity(p_i, p_i);
    agent.local = gne::Box(lo, hi);
    game.add_agent(agent);
  }
  Mat BK(n, N * p_i);  // B [K_1 ... K_N]
  for (Index i = 0; i < N; ++i) BK.middleCols(i * p_i, p_i) = B * K[static_cast<std::size_t>(i)];
  const auto F = [&](const Vec& y, const Vec& x) {
    const Vec next = A * x + BK * y;
    Vec out(N * p_i);
    for (Index i = 0; i < N; ++i)
      out.segment(i * p_i, p_i) = (B * K[static_cast<std::size_t>(i)]).transpose() * (q(i) * (next - xbar[static_cast<std::size_t>(i)])) +
                                  r(i) * y.segment(i * p_i, p_i);
    return out;
  };
  const auto natural_residual = [&](const Vec& y, const Vec& x) {
    Vec z = y - F(y, x);
    for (Index i = 0; i < N; ++i) z.segment(i * p_i, p_i) = z.segment(i * p_i, p_i).cwiseMax(lo).cwiseMin(hi);
    return (y - z).norm();
  };
  gne::Settings gs;
  gs.eps_abs = 1e-11;
  gne::SolodovTseng<gne::QuadraticGame> solver(gs);
  co::Settings cs;
  cs.eps = 1e-10;
  co::CoEvolution loop(game, solver, cs);
  const Vec x0 = Vec::LinSpaced(n, -2.0, 2.0);
  const auto& res = loop.run(x0);
  ASSERT_TRUE(res.converged) << res.message;
  ASSERT_EQ(res.trajectory.size(), static_cast<std::size_t>(res.steps + 1));
  ASSERT_GE(res.steps, 5);
  EXPECT_EQ(res.trajectory.front().x, x0);
  int binding = 0;
  for (std::size_t k = 0; k < res.trajectory.size(); ++k) {
    const auto& rec = res.trajectory[k];
    const double nr = natural_residual(rec.y, rec.x);
    EXPECT_LE(nr, gs.eps_abs + 1e-13) << "step " << k << ": y_k is not a GNE at x_k";
    EXPECT_NEAR(rec.gne_residual, nr, 1e-12) << "step " << k;
    for (Index e = 0; e < rec.y.size(); ++e)
      if (rec.y(e) == lo(e % p_i) || rec.y(e) == hi(e % p_i)) ++binding;
    if (k + 1 < res.trajectory.size()) {
      const Vec next = A * rec.x + BK * rec.y;
      EXPECT_LE((res.trajectory[k + 1].x - next).norm(), 1e-13 * (1.0 + next.norm())) << "step " << k;
      EXPECT_NEAR(rec.step_norm, (next - rec.x).norm(), 1e-12 * (1.0 + next.norm())) << "step " << k;
    }
  }
  EXPECT_GT(binding, 0) << "the boxes never bind: the projection is not exercised";
  EXPECT_EQ(res.x_final, res.trajectory.back().x);
  // the final equilibrium check (Definition def:e_GNEP) redone here
  ASSERT_TRUE(res.equilibrium.done);
  const Vec& ys = res.equilibrium.y_star;
  const Vec xs = (Mat::Identity(n, n) - A).partialPivLu().solve(BK * res.y_final);
  EXPECT_LE((res.equilibrium.x_star - xs).norm(), 1e-10 * (1.0 + xs.norm()));
  EXPECT_LE(natural_residual(ys, res.equilibrium.x_star), 1e-9);
  EXPECT_LE(((Mat::Identity(n, n) - A) * res.equilibrium.x_star - BK * ys).norm(), 1e-8);
  EXPECT_LE(res.equilibrium.residual, 1e-8);
}

TEST(CoEvolution, ActiveStateBoundIsFlagged) {
  // Same scalar game with a next-state bound that binds: x+ <= 0.5 while the target is 4.
  Mat A(1, 1), B(1, 1);
  A << 0.8;
  B << 0.5;
  gne::QuadraticGame game(SpMat(A.sparseView()), SpMat(B.sparseView()));
  gne::QuadraticAgent agent;
  agent.K = Mat::Identity(1, 1);
  agent.Q = gne::Weight::scalar(2.0);
  agent.xbar = Vec::Constant(1, 4.0);
  agent.R = 0.3 * Mat::Identity(1, 1);
  agent.local = gne::Box(Vec::Constant(1, -10), Vec::Constant(1, 10));
  game.add_agent(agent);
  game.set_next_state_bounds(Vec::Constant(1, -100.0), Vec::Constant(1, 0.5));
  gne::SolodovTseng<gne::QuadraticGame> solver;
  co::CoEvolution loop(game, solver);
  const auto& res = loop.run(Vec::Constant(1, 0.0));
  ASSERT_TRUE(res.converged) << res.message;
  EXPECT_TRUE(res.state_constraint_active);
  EXPECT_EQ(res.first_active_step, 0);
  EXPECT_NEAR(res.x_final(0), 0.5, 1e-8);
}

TEST(CoEvolution, RejectsBadInput) {
  Mat A = Mat::Identity(2, 2) * 0.5, B = Mat::Ones(2, 1);
  gne::QuadraticGame game(SpMat(A.sparseView()), SpMat(B.sparseView()));
  gne::QuadraticAgent agent;
  agent.K = Mat::Identity(1, 1);
  agent.Q = gne::Weight::scalar(1.0);
  agent.xbar = Vec::Ones(2);
  agent.R = Mat::Identity(1, 1);
  agent.local = gne::Orthant{1};
  game.add_agent(agent);
  gne::SolodovTseng<gne::QuadraticGame> solver;
  co::Settings cs;
  cs.eps = -1;
  co::CoEvolution bad(game, solver, cs);
  EXPECT_THROW(bad.run(Vec::Zero(2)), coevo::invalid_input);
  co::CoEvolution loop(game, solver);
  EXPECT_THROW(loop.run(Vec::Zero(3)), coevo::invalid_input);
}

TEST(MarketGame, DataFollowTheDefinition) {
  dyn::MarketSettings s;
  s.N = 3;
  s.m = 2;
  s.n_F = 12;
  s.num_edges = 20;
  const auto inst = dyn::generate_market(s);
  const double omega = 0.7;
  const auto game = co::make_market_game(inst, omega);
  EXPECT_EQ(game.num_agents(), 3);
  EXPECT_EQ(game.dimension(), 6);
  // F_i = omega B' q_i (A x + omega B sum y - xbar_i) + r_i y_i, evaluated by hand.
  const Vec x = Vec::LinSpaced(12, 1.0, 30.0);
  const Vec y = Vec::LinSpaced(6, 2.0, 9.0);
  Vec F;
  game.pseudo_gradient(y, x, F);
  const Mat A = inst.A_F_dense(), B = inst.B_F_dense();
  const Vec u = omega * (y.segment(0, 2) + y.segment(2, 2) + y.segment(4, 2));
  for (Index i = 0; i < 3; ++i) {
    const Vec Fi = omega * inst.q(i) * B.transpose() * (A * x + B * u - inst.xbar.row(i).transpose()) +
                   inst.r(i) * y.segment(2 * i, 2);
    EXPECT_LE((F.segment(2 * i, 2) - Fi).norm(), 1e-10 * Fi.norm());
  }
  // Shared rows: 2 income limits, then 2 n_F state bounds (affine in x).
  const auto& S = game.shared_constraints();
  EXPECT_EQ(S.rows(), 2 + 2 * 12);
  Vec rhs;
  S.rhs(x, rhs);
  const Vec slack = rhs - S.C * y;
  EXPECT_NEAR(slack(0), inst.iota(0) - (y(0) + y(2) + y(4)), 1e-9);
  const Vec next = A * x + B * u;
  Vec lower_slack(12), upper_slack(12);
  // Whichever order the rows have, the slacks are {next, xmax - next} as multisets per follower.
  std::vector<double> got(slack.data() + 2, slack.data() + slack.size());
  std::vector<double> want;
  for (Index f = 0; f < 12; ++f) {
    want.push_back(next(f));
    want.push_back(inst.xmax(f) - next(f));
  }
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(got[k], want[k], 1e-8 * (1 + std::abs(want[k])));
  // eta of the game equals the case-study formula.
  EXPECT_NEAR(game.constants().eta, dyn::eta(inst, omega), 1e-10);
}

}  // namespace
