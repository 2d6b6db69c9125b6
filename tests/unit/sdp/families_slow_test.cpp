// SDPLIB's max-cut, theta and bisection families at held-out sizes (issue 17 item 4; slow label):
// the closed forms of families_test.cpp on graphs of mcp500's, theta3's and gpp250's sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <iostream>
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

}  // namespace
