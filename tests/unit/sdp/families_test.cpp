// SDPLIB's max-cut (mcp), graph bisection (gpp) and Lovasz theta families (issue 17 item 4) on
// graphs whose optimal values are known in closed form, and on random graphs of the script's kind
// (scripts/sdplib_families.py) against bounds computed here from the graph. Every answer is also
// checked from the data (check_solution: X = sum x_i F_i - F_0 and Y psd, (D)'s equations, gap).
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
#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/detail/facial_reduction_sparse.hpp"
#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/solver.hpp"
#include "families_generator.hpp"

namespace {

using coevo::Status;
using coevo::sdp::Problem;
using coevo::test::Graph;

constexpr double kPi = std::numbers::pi;

// Solves p at the defaults; the status must be optimal and the pair must check out at 1e-8.
coevo::sdp::Result solve_checked(const Problem& p, const std::string& what) {
  const auto r = coevo::sdp::solve(p, coevo::sdp::Settings{});
  std::cout << "[ info ] " << what << ": " << coevo::to_string(r.status) << ", " << r.info.iterations
            << " iterations, c'x = " << r.info.primal_objective << "\n";
  EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(c.rel_gap, 1e-8) << what;
  EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
  EXPECT_LE(c.primal_cone_violation, 1e-8) << what << ": X = sum x_i F_i - F_0 must be psd";
  EXPECT_LE(c.dual_cone_violation, 1e-8) << what;
  EXPECT_LE(c.slack_residual, 1e-8) << what;
  return r;
}

void expect_value(double v, double ref, const std::string& what) {
  EXPECT_LE(std::abs(v - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what << ": " << v << " vs " << ref;
}

coevo::Mat laplacian(const Graph& g) {
  coevo::Mat L = coevo::Mat::Zero(g.n, g.n);
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const auto [a, b] = g.edges[e];
    const double w = g.weights[e];
    L(a, a) += w;
    L(b, b) += w;
    L(a, b) -= w;
    L(b, a) -= w;
  }
  return L;
}

// Max-cut relaxation (mcp). Odd cycle C_n: n/2 (1 + cos(pi/n)) (Goemans-Williamson: consecutive
// unit vectors at angle pi (n-1)/n; optimal since lambda_max(L) n / 4 is the same number).
// Bipartite graphs: the total weight (each edge gives w (1 - Y_ab)/2 <= w, and Y = s s' with s the
// sides' signs attains it).
TEST(SdpFamilies, MaxCutClosedForms) {
  for (int n : {5, 31, 125}) {
    const auto r = solve_checked(coevo::test::maxcut_problem(coevo::test::cycle_graph(n)), "mcp C_" + std::to_string(n));
    expect_value(r.info.primal_objective, 0.5 * n * (1.0 + std::cos(kPi / n)), "mcp C_" + std::to_string(n));
  }
  for (unsigned seed : {1u, 2u}) {
    std::vector<int> side;
    const Graph g = coevo::test::random_bipartite_graph(124, 0.1, seed, side);
    double total = 0.0;
    for (double w : g.weights) total += w;
    const std::string what = "mcp bipartite n = 124, seed " + std::to_string(seed);
    const auto r = solve_checked(coevo::test::maxcut_problem(g), what);
    expect_value(r.info.primal_objective, total, what);
  }
}

// Lovasz theta (theta). Odd cycle: n cos(pi/n) / (1 + cos(pi/n)) (Lovasz 1979); Paley graph of a
// prime q = 1 mod 4: sqrt(q) (vertex-transitive and self-complementary: theta(G) theta(G') = q).
TEST(SdpFamilies, ThetaClosedForms) {
  for (int n : {7, 51}) {
    const double c = std::cos(kPi / n);
    const auto r = solve_checked(coevo::test::theta_problem(coevo::test::cycle_graph(n)), "theta C_" + std::to_string(n));
    expect_value(r.info.primal_objective, n * c / (1.0 + c), "theta C_" + std::to_string(n));
  }
  const Graph g = coevo::test::paley_graph(61);
  ASSERT_EQ(g.edges.size(), 61u * 30u / 2u);
  const auto r = solve_checked(coevo::test::theta_problem(g), "theta Paley(61), m = 916");
  expect_value(r.info.primal_objective, std::sqrt(61.0), "theta Paley(61)");
}

// A random graph of theta1's size (n = 50, 103 edges, m = 104; the first 103 edges of a
// G(50, 0.12) draw) and its complement (m = 1123): theta(G) theta(G') >= n (Lovasz), both solved,
// and alpha(G) <= theta(G) with a greedy independent set.
TEST(SdpFamilies, ThetaRandomGraphSandwich) {
  constexpr int n = 50;
  const Graph big = coevo::test::random_graph(n, 0.12, 7);
  ASSERT_GE(big.edges.size(), 103u);
  Graph g;
  g.n = n;
  for (std::size_t e = 0; e < 103; ++e) g.add(big.edges[e].first, big.edges[e].second);
  Graph comp;
  comp.n = g.n;
  std::vector<std::vector<bool>> adj(n, std::vector<bool>(n, false));
  for (const auto& [a, b] : g.edges) adj[a][b] = adj[b][a] = true;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (!adj[a][b]) comp.add(a, b);
  const double t = solve_checked(coevo::test::theta_problem(g), "theta random n = 50, m = 104").info.primal_objective;
  const double tc = solve_checked(coevo::test::theta_problem(comp), "theta of the complement, m = 1123").info.primal_objective;
  EXPECT_GE(t * tc, n * (1.0 - 1e-8));
  std::vector<bool> blocked(n, false);
  int alpha = 0;
  for (int a = 0; a < n; ++a)
    if (!blocked[a]) {
      ++alpha;
      for (int b = 0; b < n; ++b)
        if (adj[a][b]) blocked[b] = true;
    }
  EXPECT_GE(t, alpha - 1e-8);
}

// Graph bisection (gpp). Y 1 = 0 is forced, so (D) has no strictly feasible Y (facial reduction
// applies; the answer's x must still give X psd in the original space). Value: -(n/4) lambda_2(L)
// when Y can be built from lambda_2's eigenvectors with unit diagonal: the cycle C_n (cos and sin
// vectors: -n (1 - cos(2 pi/n)) / 2) and the hypercube Q_d (a coordinate's sign vector: -2^(d-1)).
TEST(SdpFamilies, BisectionClosedForms) {
  for (int n : {20, 100}) {
    const auto r = solve_checked(coevo::test::bisection_problem(coevo::test::cycle_graph(n)), "gpp C_" + std::to_string(n));
    expect_value(r.info.primal_objective, -0.5 * n * (1.0 - std::cos(2.0 * kPi / n)), "gpp C_" + std::to_string(n));
  }
  const auto r = solve_checked(coevo::test::bisection_problem(coevo::test::hypercube_graph(7)), "gpp Q_7");
  expect_value(r.info.primal_objective, -64.0, "gpp Q_7");
}

// Sparse random gpp (gpp124-1's kind: n = 124, density 0.02), where the double run stalls and the
// solver answers through facial reduction: the lifted x gives X psd in the original space (before:
// lambda_min(X) ~ -0.06 relative, psd on the face only). Bounds from the graph: -(n/4) lambda_2(L)
// >= value (Y 1 = 0 and tr Y = n), and value >= -cut(S) for any balanced split S (Y = s s' with
// s = +-1 by side: <L/4, s s'> = cut(S)), here the best of 200 random splits.
TEST(SdpFamilies, BisectionSparseRandomGraphThroughTheFace) {
  for (unsigned seed : {1u, 2u}) {
    const Graph g = coevo::test::random_graph(124, 0.02, seed);
    const std::string what = "gpp n = 124 density 0.02, seed " + std::to_string(seed);
    const auto r = solve_checked(coevo::test::bisection_problem(g), what);
    if (r.facial_reduction.reductions > 0) {
      EXPECT_TRUE(r.facial_reduction.x_lifted) << what;
    }
    const double v = r.info.primal_objective;
    Eigen::SelfAdjointEigenSolver<coevo::Mat> es(laplacian(g), Eigen::EigenvaluesOnly);
    EXPECT_LE(v, -0.25 * g.n * es.eigenvalues()(1) + 1e-8) << what;
    std::mt19937 gen(seed);
    std::vector<int> perm(static_cast<std::size_t>(g.n));
    for (int a = 0; a < g.n; ++a) perm[static_cast<std::size_t>(a)] = a;
    double best = 1e300;
    for (int trial = 0; trial < 200; ++trial) {
      std::shuffle(perm.begin(), perm.end(), gen);
      std::vector<int> s(static_cast<std::size_t>(g.n));
      for (int k = 0; k < g.n; ++k) s[static_cast<std::size_t>(perm[static_cast<std::size_t>(k)])] = k < g.n / 2 ? 1 : -1;
      double cut = 0.0;
      for (const auto& [a, b] : g.edges) cut += s[static_cast<std::size_t>(a)] != s[static_cast<std::size_t>(b)] ? 1.0 : 0.0;
      best = std::min(best, cut);
    }
    EXPECT_GE(v, -best - 1e-8) << what;
  }
}

// The face of gpp is exposed by the data alone: F_1 = J is psd with c_1 = 0, so y = e_1
// (detail::fr::data_exposing_vector, no auxiliary problem); max-cut and theta have no such
// constraint. The reduced problem (F_i -> V'F_iV, J dropped as implied) carries Problem::factors
// (the E_ii become v_i v_i', one term each), and every Schur kernel gives the same value there as
// the closed form of the cycle (the factors describe the entries: setup checks them).
TEST(SdpFamilies, BisectionFaceFromTheDataAndItsFactors) {
  const Problem p = coevo::test::bisection_problem(coevo::test::cycle_graph(30));
  const auto y = coevo::sdp::detail::fr::data_exposing_vector(p);
  ASSERT_TRUE(y.has_value());
  EXPECT_EQ((*y)(0), 1.0);
  EXPECT_EQ(y->cwiseAbs().sum(), 1.0);
  EXPECT_FALSE(coevo::sdp::detail::fr::data_exposing_vector(coevo::test::maxcut_problem(coevo::test::cycle_graph(30))));
  EXPECT_FALSE(coevo::sdp::detail::fr::data_exposing_vector(coevo::test::theta_problem(coevo::test::paley_graph(29))));
  const auto chk = coevo::sdp::verify_exposing_vector(p, *y);
  ASSERT_TRUE(chk.valid) << chk.why;
  const auto red = coevo::sdp::reduce_to_face(p, chk.V);
  ASSERT_TRUE(red.valid) << red.why;
  EXPECT_EQ(red.problem.num_variables(), 30);  // <J, Y> = 0 holds on the face: implied, dropped
  ASSERT_EQ(red.problem.factors.size(), 1u);
  const double ref = -0.5 * 30 * (1.0 - std::cos(2.0 * kPi / 30));
  for (auto kern : {coevo::sdp::SchurKernel::Auto, coevo::sdp::SchurKernel::Factored, coevo::sdp::SchurKernel::Dense}) {
    coevo::sdp::Settings st;
    st.schur_kernel = kern;
    const auto r = coevo::sdp::solve(red.problem, st);
    const std::string what = "reduced gpp C_30, kernel " + std::to_string(static_cast<int>(kern));
    EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
    expect_value(r.info.primal_objective, ref, what);
  }
}

// The sparse basis of a face the data expose exactly (detail/facial_reduction_sparse.hpp) on gpp C_30:
// V = [I; -1'] up to a permutation (each column e_j - e_p), every E_jj but the pivot's stays one entry,
// J is dropped as implied, the reduced problem gives the cycle's closed form, the same value as the
// orthonormal reduction (reduce_to_face), and its basis is exactly the face (V'1 = 0, angle 0).
TEST(SdpFamilies, BisectionSparseFaceBasis) {
  const int n = 30;
  const Problem p = coevo::test::bisection_problem(coevo::test::cycle_graph(n));
  const auto y = coevo::sdp::detail::fr::data_exposing_vector(p);
  ASSERT_TRUE(y.has_value());
  const auto chk = coevo::sdp::verify_exposing_vector(p, *y);
  ASSERT_TRUE(chk.valid) << chk.why;
  const auto red = coevo::sdp::detail::fr::reduce_to_sparse_face(p, *y, chk);
  ASSERT_TRUE(red.has_value());
  ASSERT_TRUE(red->valid) << red->why;
  const coevo::Mat& V = red->V[0];
  ASSERT_EQ(V.rows(), n);
  ASSERT_EQ(V.cols(), n - 1);
  EXPECT_EQ((V.transpose() * coevo::Vec::Ones(n)).cwiseAbs().maxCoeff(), 0.0);  // exactly the face 1-perp
  for (int j = 0; j < n - 1; ++j) {
    EXPECT_EQ((V.col(j).array() != 0.0).count(), 2) << "column " << j;
    EXPECT_EQ(V.col(j).sum(), 0.0);
  }
  EXPECT_LE(red->basis_angle, 1e-14);  // (the rounding of the orthonormal Q the bound is computed with)
  ASSERT_EQ(red->kept.size(), static_cast<std::size_t>(n));  // <J, Y> = 0 dropped
  EXPECT_EQ(red->kept[0], 1);
  int single = 0;
  for (std::size_t i = 1; i < red->problem.F.size(); ++i) single += red->problem.F[i].size() == 1 ? 1 : 0;
  EXPECT_EQ(single, n - 1);  // the pivot's E_pp becomes 1 1' (dense), every other E_jj one entry
  const double ref = -0.5 * n * (1.0 - std::cos(2.0 * kPi / n));
  const auto r = coevo::sdp::solve(red->problem, coevo::sdp::Settings{});
  EXPECT_EQ(r.status, Status::Solved) << r.message;
  expect_value(r.info.primal_objective, ref, "reduced gpp C_30, sparse basis");
  const auto dense = coevo::sdp::reduce_to_face(p, chk.V);
  ASSERT_TRUE(dense.valid) << dense.why;
  const auto rd = coevo::sdp::solve(dense.problem, coevo::sdp::Settings{});
  expect_value(r.info.primal_objective, rd.info.primal_objective, "sparse against orthonormal reduction");
  // the solver takes this face before its runs: one reduction, no auxiliary problem, the closed form
  const auto full = solve_checked(p, "gpp C_30 (face from the data, before the runs)");
  expect_value(full.info.primal_objective, ref, "gpp C_30");
  EXPECT_EQ(full.facial_reduction.reductions, 1);
  EXPECT_EQ(full.facial_reduction.auxiliary_iterations, 0);
  EXPECT_NE(full.message.find("before the runs"), std::string::npos) << full.message;
  // the callback stops the run on the face: the checkpoint is in the original space, 3 iterations
  coevo::sdp::Settings st;
  st.callback = [](const coevo::sdp::IterationInfo& ii) { return ii.iteration < 3; };
  const auto stopped = coevo::sdp::solve(p, st);
  EXPECT_EQ(stopped.status, Status::Interrupted) << stopped.message;
  EXPECT_EQ(stopped.info.iterations, 3);
  ASSERT_EQ(stopped.x.size(), p.num_variables());
  ASSERT_EQ(stopped.Y.blocks.size(), 1u);
  EXPECT_EQ(stopped.Y.blocks[0].rows(), n);
  EXPECT_LE((stopped.Y.blocks[0] * coevo::Vec::Ones(n)).norm(), 1e-12 * (1.0 + stopped.Y.blocks[0].norm()));
}

// Not gpp-specific: the Lovasz theta problem of a random graph (n = 40, no edge among vertices
// 0..4) with one extra constraint <u u' + w w', Y> = 0 (c = 0, u = e_0 + e_1, w = e_2 - e_3 + 2 e_4:
// rank 2, sparse) forcing Y u = Y w = 0 (the projector onto the face, scaled, is strictly feasible
// there: one face). The sparse route (two pivots) and the orthonormal reduction agree; the default
// solve goes through the face before its runs and its pair checks out on the original data at 1e-8.
// A rank-one F plus 1e-9 on a diagonal entry outside its support (verified face: the 1e-9 is below
// the gap) is not of exact low rank: no sparse basis (the orthonormal route applies).
TEST(SdpFamilies, SparseFaceOfALowRankConstraint) {
  Graph g0 = coevo::test::random_graph(40, 0.15, 5), g;
  g.n = g0.n;
  for (std::size_t e = 0; e < g0.edges.size(); ++e)
    if (g0.edges[e].second >= 5) {
      g.edges.push_back(g0.edges[e]);
      g.weights.push_back(g0.weights[e]);
    }
  Problem p = coevo::test::theta_problem(g);
  const auto i = p.add_variable(0.0);
  const std::vector<std::pair<int, double>> u{{0, 1.0}, {1, 1.0}}, w{{2, 1.0}, {3, -1.0}, {4, 2.0}};
  for (const auto* v : {&u, &w})
    for (const auto& [a, va] : *v)
      for (const auto& [b, vb] : *v)
        if (a <= b) p.add_entry(i, 0, a, b, va * vb);
  p.validate();
  const auto y = coevo::sdp::detail::fr::data_exposing_vector(p);
  ASSERT_TRUE(y.has_value());
  const auto chk = coevo::sdp::verify_exposing_vector(p, *y);
  ASSERT_TRUE(chk.valid) << chk.why;
  EXPECT_EQ(chk.rank, 2);
  const auto red = coevo::sdp::detail::fr::reduce_to_sparse_face(p, *y, chk);
  ASSERT_TRUE(red.has_value());
  ASSERT_TRUE(red->valid) << red->why;
  EXPECT_EQ(red->problem.blocks[0].size, 38);
  EXPECT_LE(red->basis_angle, 1e-14);
  const auto rs = coevo::sdp::solve(red->problem, coevo::sdp::Settings{});
  const auto dense = coevo::sdp::reduce_to_face(p, chk.V);
  ASSERT_TRUE(dense.valid) << dense.why;
  const auto rd = coevo::sdp::solve(dense.problem, coevo::sdp::Settings{});
  ASSERT_EQ(rs.status, Status::Solved) << rs.message;
  ASSERT_EQ(rd.status, Status::Solved) << rd.message;
  expect_value(rs.info.primal_objective, rd.info.primal_objective, "sparse against orthonormal reduction");
  const auto full = solve_checked(p, "theta n = 40 with <u u' + w w', Y> = 0");
  expect_value(full.info.primal_objective, rd.info.primal_objective, "default solve against the reduced problem");
  EXPECT_EQ(full.facial_reduction.reductions, 1);
  // not exact: F = u u' + 1e-9 E_77
  Problem q = coevo::test::theta_problem(g);
  const auto iq = q.add_variable(0.0);
  for (const auto& [a, va] : u)
    for (const auto& [b, vb] : u)
      if (a <= b) q.add_entry(iq, 0, a, b, va * vb);
  q.add_entry(iq, 0, 7, 7, 1e-9);
  const auto yq = coevo::sdp::detail::fr::data_exposing_vector(q);
  ASSERT_TRUE(yq.has_value());
  const auto cq = coevo::sdp::verify_exposing_vector(q, *yq);
  ASSERT_TRUE(cq.valid) << cq.why;
  EXPECT_FALSE(coevo::sdp::detail::fr::reduce_to_sparse_face(q, *yq, cq).has_value());
}

}  // namespace
