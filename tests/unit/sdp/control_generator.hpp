// The control-type LMI generator of the sdp tests (solver_test.cpp, polish_test.cpp).
#pragma once
#include <random>

#include "coevo/sdp/problem.hpp"

namespace coevo::test {

// A control-type LMI of SDPLIB's "control" kind (control1..control11 have exactly this shape:
// m = n(n+1)/2 + n + 1, blocks 2n and n): maximise t over symmetric P, diagonal R and t with
//   [ -(A'P + PA) + sum_k r_k c_k c_k'   -PB     ]
//   [ -B'P                               diag(r) ]  - t I  ⪰ 0,        P ⪰ I,
// A, B, C random with entries of the magnitudes of SDPLIB's files (|A|, |B| <= 50, |C| <= 30).
inline sdp::Problem control_type_lmi(int n, unsigned seed) {
  using sdp::BlockKind;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  coevo::Mat A(n, n), B(n, n), C(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      A(i, j) = 50.0 * u(gen);
      B(i, j) = 50.0 * u(gen);
      C(i, j) = 30.0 * u(gen);
    }
  sdp::Problem p;
  const auto b1 = p.add_block(BlockKind::Dense, 2 * n);
  const auto b2 = p.add_block(BlockKind::Dense, n);
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const auto v = p.add_variable(0.0);
      coevo::Mat E = coevo::Mat::Zero(n, n);
      E(a, b) = E(b, a) = 1.0;
      coevo::Mat M = coevo::Mat::Zero(2 * n, 2 * n);
      M.topLeftCorner(n, n) = A.transpose() * E + E * A;
      M.topRightCorner(n, n) = E * B;
      M.bottomLeftCorner(n, n) = (E * B).transpose();
      for (int i = 0; i < 2 * n; ++i)
        for (int j = i; j < 2 * n; ++j)
          if (M(i, j) != 0.0) p.add_entry(v, b1, i, j, -M(i, j));
      p.add_entry(v, b2, a, b, 1.0);
    }
  for (int k = 0; k < n; ++k) {
    const auto v = p.add_variable(0.0);
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) p.add_entry(v, b1, i, j, -C(k, i) * C(k, j));
    p.add_entry(v, b1, n + k, n + k, 1.0);
  }
  const auto t = p.add_variable(-1.0);
  for (int i = 0; i < 2 * n; ++i) p.add_entry(t, b1, i, i, -1.0);
  for (int i = 0; i < n; ++i) p.add_entry(0, b2, i, i, 1.0);
  return p;
}

}  // namespace coevo::test
