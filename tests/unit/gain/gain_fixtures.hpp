// Random small problems for the gain tests: symmetric or non-symmetric Schur A (spectral radius
// sr), nonnegative Kbar_i (eq:control_opt's sign constraint holds at the nominal gain), weights
// cycling scalar / diagonal / dense, SPD R_i, loose boxes, no state-dependent rows (so that
// Theorem th:stability covers the simulated run). `scale` multiplies the Q_i: a larger scale
// makes the nominal gain uncertifiable (omega* < 1).
#pragma once
#include <Eigen/Eigenvalues>
#include <random>
#include <string>
#include <vector>

#include "coevo/problem/problem.hpp"

namespace coevo::test {

inline problem::Problem gain_problem(Index n, Index m, const std::vector<Index>& sizes, unsigned seed, bool symmetric,
                                     double sr = 0.7, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto randn = [&](Index r, Index c) {
    Mat M(r, c);
    for (Index j = 0; j < c; ++j)
      for (Index i = 0; i < r; ++i) M(i, j) = g(rng);
    return M;
  };
  problem::Problem pb;
  pb.name = "gain random " + std::to_string(seed);
  Mat A = randn(n, n);
  if (symmetric) A = 0.5 * (A + A.transpose());
  Eigen::EigenSolver<Mat> es(A, false);
  A *= sr / es.eigenvalues().cwiseAbs().maxCoeff();
  pb.A = A.sparseView();
  pb.B = randn(n, m).sparseView();
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const Index pi = sizes[i];
    problem::Agent a;
    a.name = std::string("agent ") + static_cast<char>('a' + static_cast<int>(i));
    a.Kbar.resize(m, pi);
    for (Index c = 0; c < pi; ++c)
      for (Index r = 0; r < m; ++r) a.Kbar(r, c) = u(rng) < 0.3 ? 0.0 : u(rng);
    switch (i % 3) {
      case 0: a.Q = gne::Weight::scalar(scale * (0.5 + static_cast<double>(i))); break;
      case 1: a.Q = gne::Weight::diagonal(scale * (randn(n, 1).col(0).cwiseAbs() + Vec::Constant(n, 0.1))); break;
      default: {
        const Mat L = randn(n, n);
        a.Q = gne::Weight::full(scale * (L * L.transpose() / static_cast<double>(n) + 0.1 * Mat::Identity(n, n)));
      }
    }
    a.xbar = randn(n, 1).col(0);
    const Mat L = randn(pi, pi);
    a.cost = problem::QuadraticCost{L * L.transpose() / static_cast<double>(pi) + Mat::Identity(pi, pi), randn(pi, 1).col(0)};
    a.local = gne::Box(Vec::Constant(pi, -50.0), Vec::Constant(pi, 50.0));
    pb.agents.push_back(std::move(a));
  }
  pb.x0 = randn(n, 1).col(0);
  return pb;
}

}  // namespace coevo::test
