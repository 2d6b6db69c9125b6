// SDPLIB's max-cut, theta and bisection families at held-out sizes (issue 17 item 4; slow label):
// the closed forms of families_test.cpp on graphs of mcp500's, theta3's and gpp250's sizes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/solver.hpp"
#include "families_generator.hpp"

namespace {

using coevo::Status;
using coevo::sdp::Problem;

void expect_closed_form(const Problem& p, double ref, const std::string& what) {
  const auto r = coevo::sdp::solve(p, coevo::sdp::Settings{});
  std::cout << "[ info ] " << what << ": " << coevo::to_string(r.status) << ", " << r.info.iterations
            << " iterations, c'x = " << r.info.primal_objective << " (closed form " << ref << ")\n";
  EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
  EXPECT_LE(std::abs(r.info.primal_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(c.rel_gap, 1e-8) << what;
  EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
  EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
  EXPECT_LE(c.dual_cone_violation, 1e-8) << what;
}

// mcp500's size: a random weighted bipartite graph, value = total weight.
TEST(SdpFamiliesSlow, MaxCutBipartiteAtMcp500Size) {
  std::vector<int> side;
  const auto g = coevo::test::random_bipartite_graph(500, 0.05, 3, side);
  double total = 0.0;
  for (double w : g.weights) total += w;
  expect_closed_form(coevo::test::maxcut_problem(g), total, "mcp bipartite n = 500");
}

// Between theta2's and theta3's m: Paley(101), m = 2526, theta = sqrt(101).
TEST(SdpFamiliesSlow, ThetaPaley101) {
  expect_closed_form(coevo::test::theta_problem(coevo::test::paley_graph(101)), std::sqrt(101.0), "theta Paley(101)");
}

// gpp250's size: hypercube Q_8 (n = 256, m = 257), value -2^7; and the cycle C_250.
TEST(SdpFamiliesSlow, BisectionAtGpp250Size) {
  expect_closed_form(coevo::test::bisection_problem(coevo::test::hypercube_graph(8)), -128.0, "gpp Q_8");
  expect_closed_form(coevo::test::bisection_problem(coevo::test::cycle_graph(250)),
                     -0.5 * 250 * (1.0 - std::cos(2.0 * std::numbers::pi / 250)), "gpp C_250");
}

// gpp500's size (issue 17 item 4, session 13): a random graph n = 500, density 0.1 (the kind of
// gpp500-2 whose double run stalled at reduced accuracy and whose face was refused by size before).
// The face the data expose (<J, Y> = 0) is solved on its sparse basis before any run on the full
// problem: optimal, checked on the original data at 1e-8, one reduction and no auxiliary problem, and
// the value inside the graph's bounds: <= -(n/4) lambda_2(L), >= -(the best of 50 random balanced cuts).
TEST(SdpFamiliesSlow, BisectionAtGpp500SizeThroughTheSparseFace) {
  const int n = 500;
  const auto g = coevo::test::random_graph(n, 0.1, 2);
  const Problem p = coevo::test::bisection_problem(g);
  const auto r = coevo::sdp::solve(p, coevo::sdp::Settings{});
  std::cout << "[ info ] gpp n = 500 density 0.1: " << coevo::to_string(r.status) << ", " << r.info.iterations
            << " iterations, c'x = " << r.info.primal_objective << "\n";
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(c.rel_gap, 1e-8);
  EXPECT_LE(c.dual_equation_residual, 1e-8);
  EXPECT_LE(c.primal_cone_violation, 1e-8);
  EXPECT_LE(c.dual_cone_violation, 1e-8);
  EXPECT_EQ(r.facial_reduction.reductions, 1);
  EXPECT_EQ(r.facial_reduction.auxiliary_iterations, 0);
  EXPECT_NE(r.message.find("sparse basis"), std::string::npos) << r.message;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const auto [a, b] = g.edges[e];
    L(a, a) += g.weights[e];
    L(b, b) += g.weights[e];
    L(a, b) -= g.weights[e];
    L(b, a) -= g.weights[e];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(L, Eigen::EigenvaluesOnly);
  EXPECT_LE(r.info.primal_objective, -0.25 * n * es.eigenvalues()(1) + 1e-7 * n);
  std::mt19937 gen(2);
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) perm[static_cast<std::size_t>(a)] = a;
  double best = 1e300;
  for (int trial = 0; trial < 50; ++trial) {
    std::shuffle(perm.begin(), perm.end(), gen);
    double cut = 0.0;
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
      const auto [a, b] = g.edges[e];
      const bool sa = perm[static_cast<std::size_t>(a)] < n / 2, sb = perm[static_cast<std::size_t>(b)] < n / 2;
      cut += sa != sb ? g.weights[e] : 0.0;
    }
    best = std::min(best, cut);
  }
  EXPECT_GE(r.info.primal_objective, -best - 1e-7 * n);
}

}  // namespace
