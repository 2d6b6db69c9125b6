// C++ twins of scripts/sdplib_families.py's generators (issue 17 item 4): SDPLIB's max-cut (mcp),
// graph bisection (gpp) and Lovasz theta families in the layout of mcp100 / gpp100 / theta1, for
// any graph. The graphs are built by the tests (structured ones with closed-form values, random
// ones with the script's definitions and the standard library's RNG).
#pragma once
#include <random>
#include <utility>
#include <vector>

#include "coevo/sdp/problem.hpp"

namespace coevo::test {

struct Graph {
  int n = 0;
  std::vector<std::pair<int, int>> edges;  // i < j
  std::vector<double> weights;             // per edge
  void add(int a, int b, double w = 1.0) {
    if (a > b) std::swap(a, b);
    edges.emplace_back(a, b);
    weights.push_back(w);
  }
};

// F_matrix += sign * L / 4 (weighted Laplacian).
inline void add_quarter_laplacian(sdp::Problem& p, Index matrix, const Graph& g, double sign) {
  std::vector<double> deg(static_cast<std::size_t>(g.n), 0.0);
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const auto [a, b] = g.edges[e];
    deg[static_cast<std::size_t>(a)] += g.weights[e];
    deg[static_cast<std::size_t>(b)] += g.weights[e];
    p.add_entry(matrix, 0, a, b, -0.25 * sign * g.weights[e]);
  }
  for (int a = 0; a < g.n; ++a)
    if (deg[static_cast<std::size_t>(a)] != 0.0) p.add_entry(matrix, 0, a, a, 0.25 * sign * deg[static_cast<std::size_t>(a)]);
}

// mcp: (D) max <L/4, Y>, diag(Y) = 1 (F_i = E_ii, c_i = 1); m = n.
inline sdp::Problem maxcut_problem(const Graph& g) {
  sdp::Problem p;
  p.add_block(sdp::BlockKind::Dense, g.n);
  for (int a = 0; a < g.n; ++a) p.add_entry(p.add_variable(1.0), 0, a, a, 1.0);
  add_quarter_laplacian(p, 0, g, +1.0);
  return p;
}

// gpp: (D) max <-L/4, Y>, <J, Y> = 0 (F_1 = J, c_1 = 0), diag(Y) = 1; m = n + 1.
inline sdp::Problem bisection_problem(const Graph& g) {
  sdp::Problem p;
  p.add_block(sdp::BlockKind::Dense, g.n);
  const Index j = p.add_variable(0.0);
  for (int a = 0; a < g.n; ++a)
    for (int b = a; b < g.n; ++b) p.add_entry(j, 0, a, b, 1.0);
  for (int a = 0; a < g.n; ++a) p.add_entry(p.add_variable(1.0), 0, a, a, 1.0);
  add_quarter_laplacian(p, 0, g, -1.0);
  return p;
}

// theta: (D) max <J, Y>, trace(Y) = 1 (F_1 = I, c_1 = 1), Y_ij = 0 per edge (F = 1/2 at (i, j)).
inline sdp::Problem theta_problem(const Graph& g) {
  sdp::Problem p;
  p.add_block(sdp::BlockKind::Dense, g.n);
  const Index t = p.add_variable(1.0);
  for (int a = 0; a < g.n; ++a) p.add_entry(t, 0, a, a, 1.0);
  for (const auto& [a, b] : g.edges) p.add_entry(p.add_variable(0.0), 0, a, b, 0.5);
  for (int a = 0; a < g.n; ++a)
    for (int b = a; b < g.n; ++b) p.add_entry(0, 0, a, b, 1.0);
  return p;
}

inline Graph cycle_graph(int n) {
  Graph g;
  g.n = n;
  for (int a = 0; a < n; ++a) g.add(a, (a + 1) % n);
  return g;
}

inline Graph hypercube_graph(int d) {
  Graph g;
  g.n = 1 << d;
  for (int a = 0; a < g.n; ++a)
    for (int k = 0; k < d; ++k)
      if (a < (a ^ (1 << k))) g.add(a, a ^ (1 << k));
  return g;
}

// Paley graph of a prime q = 1 mod 4: a ~ b iff a - b is a nonzero square mod q.
inline Graph paley_graph(int q) {
  std::vector<bool> square(static_cast<std::size_t>(q), false);
  for (int x = 1; x < q; ++x) square[static_cast<std::size_t>((x * x) % q)] = true;
  Graph g;
  g.n = q;
  for (int a = 0; a < q; ++a)
    for (int b = a + 1; b < q; ++b)
      if (square[static_cast<std::size_t>(b - a)]) g.add(a, b);
  return g;
}

// G(n, p) with unit weights (the script's mcp/gpp graphs).
inline Graph random_graph(int n, double density, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Graph g;
  g.n = n;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (u(gen) < density) g.add(a, b);
  return g;
}

// A random bipartite graph (random sides, edge probability `density` across) with weights in
// [1, 2]; `side[a]` is 0 or 1.
inline Graph random_bipartite_graph(int n, double density, unsigned seed, std::vector<int>& side) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  side.assign(static_cast<std::size_t>(n), 0);
  for (auto& s : side) s = u(gen) < 0.5 ? 0 : 1;
  Graph g;
  g.n = n;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (side[static_cast<std::size_t>(a)] != side[static_cast<std::size_t>(b)] && u(gen) < density)
        g.add(a, b, 1.0 + u(gen));
  return g;
}

}  // namespace coevo::test
