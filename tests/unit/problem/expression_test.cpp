// Expression-defined f_i (problem::ExpressionCost): the game against the quadratic path, the
// constants derived from the supplied bounds, the sampled and trajectory checks of those bounds
// (a true bound passes, a false one is reported), refusals and the file format.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <sstream>

#include "coevo/coevolution/coevolution.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/problem/bounds.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/expression_game.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/problem.hpp"
#include "problem_fixtures.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace pr = coevo::problem;
namespace gne = coevo::gne;
namespace co = coevo::coevolution;
using ::testing::HasSubstr;

std::string exact(double v) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << v << ")";
  return os.str();
}

// f(y) = 1/2 y' R y + r' y and its gradient R y + r written out as expressions in y[k].
pr::ExpressionCost as_expression(const pr::QuadraticCost& c) {
  const Index p = c.R.rows();
  pr::ExpressionCost e;
  for (Index i = 0; i < p; ++i) {
    std::string g = exact(c.r(i));
    for (Index j = 0; j < p; ++j) {
      e.f += (e.f.empty() ? "" : " + ") + exact(0.5 * c.R(i, j)) + "*y[" + std::to_string(i) + "]*y[" + std::to_string(j) + "]";
      g += " + " + exact(c.R(i, j)) + "*y[" + std::to_string(j) + "]";
    }
    e.f += " + " + exact(c.r(i)) + "*y[" + std::to_string(i) + "]";
    e.gradient.push_back(g);
  }
  Eigen::SelfAdjointEigenSolver<Mat> es(c.R);
  e.mu = es.eigenvalues().minCoeff();  // the true modulus and Lipschitz constant of R y + r
  e.L = es.eigenvalues().maxCoeff();
  return e;
}

Vec random_vec(Index n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vec v(n);
  for (Index k = 0; k < n; ++k) v(k) = g(rng);
  return v;
}

// f(y) = sum_k log(1 + e^{y_k}) + 1/2 y_k^2: grad = sigmoid(y) + y, strongly convex with modulus
// 1 and gradient Lipschitz with constant 1.25 (sigmoid' <= 1/4), exactly.
pr::ExpressionCost softplus_cost(Index p, double mu, double L) {
  pr::ExpressionCost e;
  for (Index k = 0; k < p; ++k) {
    const std::string y = "y[" + std::to_string(k) + "]";
    e.f += (k ? " + " : "") + ("log(1 + exp(" + y + ")) + 0.5*" + y + "^2");
    e.gradient.push_back("1/(1 + exp(-" + y + ")) + " + y);
  }
  e.mu = mu;
  e.L = L;
  return e;
}

// Two agents (p_i = 2), Schur A, boxes [-2, 3]: agent 0 with the softplus expression cost and the
// supplied (mu, L); agent 1 the same, or (second_quadratic) a quadratic f_1 with R = 4 I.
pr::Problem mixed_problem(double mu, double L, bool second_quadratic = false) {
  auto pb = coevo::test::random_problem(3, 2, {2, 2}, 5, /*symmetric=*/true);
  pb.shared.clear();
  pb.agents[0].cost = softplus_cost(2, mu, L);
  if (second_quadratic) pb.agents[1].cost = pr::QuadraticCost{4.0 * Mat::Identity(2, 2), Vec::Zero(2)};
  else pb.agents[1].cost = softplus_cost(2, mu, L);
  pb.x0 = Vec::Constant(3, 5.0);
  return pb;
}

std::string message_of(const pr::Problem& pb) {
  try {
    pb.check();
  } catch (const coevo::invalid_input& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(ExpressionCost, EqualToQuadraticGivesTheSamePseudoGradientCostsAndGne) {
  const auto qp = coevo::test::random_problem(4, 2, {2, 3}, 21, /*symmetric=*/false);
  auto ep = qp;
  ep.agents[1].cost = as_expression(std::get<pr::QuadraticCost>(qp.agents[1].cost));
  ASSERT_TRUE(ep.has_expression_costs());
  ASSERT_FALSE(qp.has_expression_costs());
  const double omega = 0.7;
  const auto qg = pr::make_game(qp, omega);
  const auto eg = pr::make_expression_game(ep, omega);
  EXPECT_FALSE(eg.is_expression(0));
  EXPECT_TRUE(eg.is_expression(1));
  std::mt19937 rng(3);
  for (int s = 0; s < 5; ++s) {
    const Vec y = random_vec(qg.dimension(), rng), x = random_vec(4, rng);
    Vec Fq, Fe;
    qg.pseudo_gradient(y, x, Fq);
    eg.pseudo_gradient(y, x, Fe);
    EXPECT_LE((Fq - Fe).norm(), 1e-12 * (1 + Fq.norm()));
    for (Index i = 0; i < 2; ++i) EXPECT_NEAR(qg.cost(i, y, x), eg.cost(i, y, x), 1e-12 * (1 + std::abs(qg.cost(i, y, x))));
  }
  gne::Settings gs;
  gs.eps_abs = 1e-11;
  gne::SolodovTseng<gne::QuadraticGame> sq(gs);
  gne::SolodovTseng<pr::ExpressionGame> se(gs);
  const Vec x = qp.initial_state();
  const auto& rq = sq.solve(qg, x);
  const auto& re = se.solve(eg, x);
  ASSERT_TRUE(coevo::is_usable(rq.status)) << rq.message;
  ASSERT_TRUE(coevo::is_usable(re.status)) << re.message;
  EXPECT_LE((rq.y - re.y).norm(), 1e-8 * (1 + rq.y.norm()));
}

TEST(ExpressionCost, ConstantsAreBoundsOfTheExactOnes) {
  const auto qp = coevo::test::random_problem(4, 2, {2, 3}, 22, /*symmetric=*/true);
  auto ep = qp;
  ep.agents[0].cost = as_expression(std::get<pr::QuadraticCost>(qp.agents[0].cost));
  const pr::Constants cq(qp), ce(ep);
  EXPECT_TRUE(cq.exact());
  EXPECT_FALSE(ce.exact());
  EXPECT_FALSE(ce.at(0.5).exact);
  for (const double omega : {0.0, 0.3, 1.0}) {
    EXPECT_LE(ce.eta(omega), cq.eta(omega) + 1e-12);  // mu_0 I <= R_0 in D
    EXPECT_GE(ce.ell(omega), cq.ell(omega) - 1e-12);  // triangle inequality
    EXPECT_DOUBLE_EQ(ce.theta(omega), cq.theta(omega));
  }
  // the derived bounds, written out: lambda_min(sym(omega^2 M + blkdiag(mu_0 I, R_1)))
  const double omega = 0.4;
  Mat J = omega * omega * cq.M() + cq.D();
  const auto& e0 = std::get<pr::ExpressionCost>(ep.agents[0].cost);
  J.topLeftCorner(2, 2) += e0.mu * Mat::Identity(2, 2) - std::get<pr::QuadraticCost>(qp.agents[0].cost).R;
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (J + J.transpose()));
  EXPECT_NEAR(ce.eta(omega), es.eigenvalues().minCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(ce.supplied_lipschitz(), e0.L);
}

TEST(ExpressionGame, OnAQuadraticProblemItHasTheQuadraticGamesConstants) {
  const auto pb = coevo::test::random_problem(3, 2, {2, 1}, 24, /*symmetric=*/false);
  const auto eg = pr::make_expression_game(pb, 0.8);
  const auto qg = pr::make_game(pb, 0.8);
  const auto ce = eg.constants(), cq = qg.constants();  // cq: gne::QuadraticGame's own formulas
  EXPECT_TRUE(ce.exact);
  EXPECT_NEAR(ce.eta, cq.eta, 1e-10 * (1 + std::abs(cq.eta)));
  EXPECT_NEAR(ce.ell, cq.ell, 1e-10 * (1 + cq.ell));
  EXPECT_NEAR(ce.theta, cq.theta, 1e-10 * (1 + cq.theta));
}

TEST(BoundCheck, ExactConstantsOfAQuadraticProblemPass) {
  const auto pb = coevo::test::random_problem(4, 2, {2, 3}, 23, /*symmetric=*/false);
  const auto bc = pr::check_bounds(pb, 0.6, 500, 7);
  EXPECT_TRUE(bc.ok) << bc.message;
  EXPECT_TRUE(bc.exact);
  EXPECT_EQ(bc.pairs, 500);
  const pr::Constants c(pb);
  EXPECT_DOUBLE_EQ(bc.supplied_eta, c.eta(0.6));
  EXPECT_GE(bc.observed_eta, c.eta(0.6) - 1e-9);
  EXPECT_LE(bc.observed_ell, c.ell(0.6) + 1e-9);
  EXPECT_GT(bc.observed_eta, 0.0);
  EXPECT_THAT(bc.message, HasSubstr("exact constants"));
}

TEST(BoundCheck, TrueSuppliedBoundsPassSampledAndAlongATrajectory) {
  const auto pb = mixed_problem(1.0, 1.25, /*second_quadratic=*/true);
  const double omega = 0.2;
  const auto bc = pr::check_bounds(pb, omega, 2000, 1, 2.0);
  EXPECT_TRUE(bc.ok) << bc.message;
  EXPECT_FALSE(bc.exact);
  EXPECT_GE(bc.observed_eta, bc.supplied_eta);
  EXPECT_LE(bc.observed_ell, bc.supplied_ell);
  EXPECT_THAT(bc.message, HasSubstr("not a proof"));

  gne::Settings gs;
  gs.eps_abs = 1e-11;
  co::Settings cs;
  cs.max_iter = 30;
  co::CoEvolution loop(pr::make_expression_game(pb, omega), gne::SolodovTseng<pr::ExpressionGame>(gs), cs);
  const auto& run = loop.run(pb.initial_state());
  std::vector<Vec> ys;
  for (const auto& s : run.trajectory) ys.push_back(s.y);
  ASSERT_GE(ys.size(), 3U);
  const auto bt = pr::check_trajectory_bounds(pb, omega, ys);
  EXPECT_TRUE(bt.ok) << bt.message;
  EXPECT_GE(bt.pairs, 1);
}

TEST(BoundCheck, FalseSuppliedMonotonicityBoundIsCaughtSampledAndAlongATrajectory) {
  // the true modulus of the softplus part is 1: mu = 3 is false
  const auto pb = mixed_problem(3.0, 3.5);
  const double omega = 0.1;
  const auto bc = pr::check_bounds(pb, omega, 500, 2, 2.0);
  EXPECT_FALSE(bc.ok);
  EXPECT_TRUE(bc.eta_violated);
  EXPECT_LT(bc.observed_eta, bc.supplied_eta);
  EXPECT_EQ(bc.eta_step, -1);
  ASSERT_EQ(bc.eta_y.size(), 4);
  // the reported pair really has the reported ratio (recomputed on make_expression_game's F)
  const auto game = pr::make_expression_game(pb, omega);
  Vec Fy, Fz;
  game.pseudo_gradient(bc.eta_y, Vec::Zero(3), Fy);
  game.pseudo_gradient(bc.eta_z, Vec::Zero(3), Fz);
  const Vec d = bc.eta_y - bc.eta_z;
  EXPECT_NEAR((Fy - Fz).dot(d) / d.squaredNorm(), bc.observed_eta, 1e-9);
  EXPECT_THAT(bc.message, HasSubstr("supplied eta bound violated on a sampled pair: observed"));
  EXPECT_THAT(bc.message, HasSubstr("the certificate does not hold"));

  gne::Settings gs;
  gs.eps_abs = 1e-11;
  co::Settings cs;
  cs.max_iter = 30;
  co::CoEvolution loop(pr::make_expression_game(pb, omega), gne::SolodovTseng<pr::ExpressionGame>(gs), cs);
  const auto& run = loop.run(pb.initial_state());
  std::vector<Vec> ys;
  for (const auto& s : run.trajectory) ys.push_back(s.y);
  const auto bt = pr::check_trajectory_bounds(pb, omega, ys);
  EXPECT_FALSE(bt.ok);
  EXPECT_TRUE(bt.eta_violated);
  ASSERT_GE(bt.eta_step, 0);
  EXPECT_THAT(bt.message, HasSubstr("supplied eta bound violated at step " + std::to_string(bt.eta_step) + ": observed"));
  const Vec& yk = ys[static_cast<std::size_t>(bt.eta_step)];
  const Vec& yk1 = ys[static_cast<std::size_t>(bt.eta_step) + 1];
  EXPECT_EQ(bt.eta_y, yk);
  EXPECT_EQ(bt.eta_z, yk1);
}

TEST(BoundCheck, FalseSuppliedLipschitzBoundIsCaught) {
  // grad f is 1.25-Lipschitz near 0 (sigmoid' = 1/4 there): L = 0.6 is false
  const auto pb = mixed_problem(0.5, 0.6);
  const auto bc = pr::check_bounds(pb, 0.1, 500, 3, 1.0);
  EXPECT_FALSE(bc.ok);
  EXPECT_TRUE(bc.ell_violated);
  EXPECT_FALSE(bc.eta_violated);
  EXPECT_GT(bc.observed_ell, bc.supplied_ell);
  EXPECT_THAT(bc.message, HasSubstr("supplied ell bound violated"));
}

TEST(BoundCheck, RefusesBadArguments) {
  const auto pb = mixed_problem(1.0, 1.25);
  EXPECT_THROW((void)pr::check_bounds(pb, -1.0), coevo::invalid_input);
  EXPECT_THROW((void)pr::check_bounds(pb, 0.5, 0), coevo::invalid_input);
  EXPECT_THROW((void)pr::check_bounds(pb, 0.5, 10, 1, 0.0), coevo::invalid_input);
  EXPECT_THROW((void)pr::check_trajectory_bounds(pb, 0.5, {Vec::Zero(4), Vec::Zero(3)}), coevo::invalid_input);
  const auto empty = pr::check_trajectory_bounds(pb, 0.5, {Vec::Zero(4)});
  EXPECT_TRUE(empty.ok);
  EXPECT_EQ(empty.pairs, 0);
}

TEST(ExpressionCost, RefusalsNameTheField) {
  auto base = mixed_problem(1.0, 1.25);
  auto with = [&](auto edit) {
    auto pb = base;
    edit(std::get<pr::ExpressionCost>(pb.agents[0].cost));
    return message_of(pb);
  };
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.gradient.pop_back(); }), HasSubstr("agents[0] (agent a).cost.gradient"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.gradient[1] = "y[1] + foo"; }),
              HasSubstr("cost.gradient[1]: cannot parse expression 'y[1] + foo'"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.f = "y[0] * (2"; }), HasSubstr("cost.f: cannot parse"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.f = ""; }), HasSubstr("cost.f"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.gradient[0] = "y[2]"; }), HasSubstr("y[2]"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.gradient[1] = "2*y[1]"; }),
              HasSubstr("cost.gradient[1]: expected the derivative of f along y[1]"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.mu = -1; }), HasSubstr("cost.mu"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.L = 0.5; }), HasSubstr("cost.L: expected a finite Lipschitz constant >= mu"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.mu = NAN; }), HasSubstr("cost.mu"));
  EXPECT_THAT(with([](pr::ExpressionCost& c) { c.f = "log(y[0] - 100)"; }), HasSubstr("cost.f: expected a finite value"));
  EXPECT_EQ(message_of(base), "(no exception)");
  try {
    (void)pr::make_game(base, 0.5);
    ADD_FAILURE() << "make_game accepted an expression cost";
  } catch (const coevo::invalid_input& e) {
    EXPECT_THAT(e.what(), HasSubstr("make_expression_game"));
  }
  EXPECT_THROW((void)pr::make_expression_game(base, -0.5), coevo::invalid_input);
}

TEST(ExpressionCost, FileRoundTripAndRefusals) {
  const auto pb = mixed_problem(1.0, 1.25, /*second_quadratic=*/true);
  const std::string text = pr::format_problem(pb);
  const auto back = pr::parse_problem(text, "mixed.json");
  const auto& a = std::get<pr::ExpressionCost>(pb.agents[0].cost);
  const auto& b = std::get<pr::ExpressionCost>(back.agents[0].cost);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.gradient, b.gradient);
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_EQ(a.L, b.L);
  EXPECT_TRUE(std::holds_alternative<pr::QuadraticCost>(back.agents[1].cost));
  EXPECT_EQ(pr::format_problem(back), text);

  auto refused = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    if (at == std::string::npos) return std::string("(pattern not found: ") + from + ")";
    t.replace(at, from.size(), to);
    try {
      (void)pr::parse_problem(t, "mixed.json");
    } catch (const coevo::parse_error& e) {
      return std::string(e.what());
    }
    return std::string("(no exception)");
  };
  EXPECT_THAT(refused("\"mu\":", "\"nu\":"), HasSubstr("unknown field"));
  EXPECT_THAT(refused("\"mu\": 1.0", "\"mu\": \"one\""), HasSubstr("field 'mu'"));
  EXPECT_THAT(refused("\"cost\": {", "\"R\": 1, \"cost\": {"), HasSubstr("excludes the fields 'R' and 'r'"));
  EXPECT_THAT(refused("\"gradient\": [", "\"gradient\": [\"1\","), HasSubstr("field 'gradient'"));
  EXPECT_THAT(refused("\"gradient\": [", "\"gradient\": 3, \"x\": ["), HasSubstr("gradient"));
  EXPECT_THAT(refused("\"L\": 1.25", "\"L\": 0.25"), HasSubstr("mixed.json"));
  EXPECT_THAT(refused("\"L\": 1.25", "\"L\": 0.25"), HasSubstr("cost.L"));
}

}  // namespace
