// Random general problems for the problem module's tests: any n, m, p_i (p_i != m allowed), a
// symmetric or non-symmetric Schur A (spectral radius 0.8), weights cycling scalar / diagonal /
// dense, SPD R_i, boxes, one shared block with state dependence.
#pragma once
#include <Eigen/Eigenvalues>
#include <random>
#include <string>
#include <vector>

#include "coevo/problem/problem.hpp"

namespace coevo::test {

inline problem::Problem random_problem(Index n, Index m, const std::vector<Index>& sizes, unsigned seed,
                                       bool symmetric) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  auto randn = [&](Index r, Index c) {
    Mat M(r, c);
    for (Index j = 0; j < c; ++j)
      for (Index i = 0; i < r; ++i) M(i, j) = g(rng);
    return M;
  };
  problem::Problem pb;
  pb.name = "random " + std::to_string(seed);
  Mat A = randn(n, n);
  if (symmetric) A = 0.5 * (A + A.transpose());
  Eigen::EigenSolver<Mat> es(A);
  A *= 0.8 / es.eigenvalues().cwiseAbs().maxCoeff();
  pb.A = A.sparseView();
  pb.B = randn(n, m).sparseView();
  Index p = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const Index pi = sizes[i];
    problem::Agent a;
    a.name = std::string("agent ") + static_cast<char>('a' + static_cast<int>(i));
    a.Kbar = randn(m, pi);
    switch (i % 3) {
      case 0: a.Q = gne::Weight::scalar(0.5 + static_cast<double>(i)); break;
      case 1: a.Q = gne::Weight::diagonal(randn(n, 1).col(0).cwiseAbs() + Vec::Constant(n, 0.1)); break;
      default: {
        const Mat L = randn(n, n);
        a.Q = gne::Weight::full(L * L.transpose() / static_cast<double>(n) + 0.1 * Mat::Identity(n, n));
      }
    }
    a.xbar = randn(n, 1).col(0);
    const Mat L = randn(pi, pi);
    a.cost = problem::QuadraticCost{L * L.transpose() / static_cast<double>(pi) + Mat::Identity(pi, pi), randn(pi, 1).col(0)};
    a.local = gne::Box(Vec::Constant(pi, -2.0), Vec::Constant(pi, 3.0));
    pb.agents.push_back(std::move(a));
    p += pi;
  }
  problem::SharedRows s;
  s.C = randn(2, p).cwiseAbs().sparseView();
  s.d = Vec::Constant(2, 4.0);
  s.E = (0.1 * randn(2, n)).sparseView();
  pb.shared.push_back(std::move(s));
  pb.x0 = 0.1 * randn(n, 1).col(0);
  return pb;
}

}  // namespace coevo::test
