// SDPLIB's QAP relaxation (the family qap5..qap10) built from a flow and a distance matrix, for
// the tests of tests/unit/sdp/qap_test.cpp and qap_slow_test.cpp (scripts/qap_sdp.py writes the same problem as an SDPA
// file for CSDP and the benches; docs/sdp.md, "QAP above qap5").
//
// The structure was read off SDPLIB's qap5.dat-s and qap_relaxation() rebuilds that file exactly
// from the A, B recovered from its F_0 (test SdpQap.GeneratorRebuildsSdplibQap5). One dense block
// of size n^2 + 1, index 0 the constant and 1 + a n + b the product x_ab (facility a at location
// b); (D) max <F_0, Y> with F_0 = -(A kron B) on the n^2 block, i.e. min trace((A kron B) Y), s.t.
//   <J, Ybar> = n^2                                 sum of all entries of the n^2 block
//   tr Ybar + sum_b Y_(ab),(ab) = n + 1             a = 0..n-1
//   tr Ybar + sum_a Y_(ab),(ab) = n + 1             b = 1..n-1
//   Y_0p = Y_pp                                      p = 1..n^2 (arrow)
//   Y_00 + <J, Ybar> = n^2 + 1
//   Y_pq = 0 for p != q with the same facility, then for the same location (gangster)
// m = n^3 + 2n + 1 (qap5: 136, qap6: 229, qap7: 358, qap8: 529). At a permutation matrix P,
// Y = [1; vec] [1; vec]' with vec_(ab) = P_ab is feasible with -<F_0, Y> = sum A_aa' B_{p(a) p(a')},
// so -(the optimal value) is a lower bound on the QAP minimum (equal to it on qap5).
#pragma once
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/QR>

#include "coevo/core/types.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/sdpa_io.hpp"

namespace coevo::test {

inline sdp::Problem qap_relaxation(const coevo::Mat& A, const coevo::Mat& B) {
  using sdp::BlockKind;
  const auto n = static_cast<int>(A.rows());
  const int N = n * n + 1;
  auto idx = [n](int a, int b) { return 1 + a * n + b; };
  sdp::Problem p;
  const auto blk = p.add_block(BlockKind::Dense, N);
  auto all_ones = [&](coevo::Index v) {
    for (int r = 1; r < N; ++r)
      for (int s = r; s < N; ++s) p.add_entry(v, blk, r, s, 1.0);
  };
  all_ones(p.add_variable(static_cast<double>(n * n)));
  for (int group = 0; group < 2 * n - 1; ++group) {  // facilities a = 0..n-1, then locations b = 1..n-1
    const auto v = p.add_variable(static_cast<double>(n + 1));
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const bool in = group < n ? a == group : b == group - n + 1;
        p.add_entry(v, blk, idx(a, b), idx(a, b), in ? 2.0 : 1.0);
      }
  }
  for (int q = 1; q < N; ++q) {
    const auto v = p.add_variable(0.0);
    p.add_entry(v, blk, 0, q, 1.0);
    p.add_entry(v, blk, q, q, -2.0);
  }
  {
    const auto v = p.add_variable(static_cast<double>(n * n + 1));
    p.add_entry(v, blk, 0, 0, 1.0);
    all_ones(v);
  }
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int b2 = b + 1; b2 < n; ++b2) p.add_entry(p.add_variable(0.0), blk, idx(a, b), idx(a, b2), 1.0);
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a)
      for (int a2 = a + 1; a2 < n; ++a2) p.add_entry(p.add_variable(0.0), blk, idx(a, b), idx(a2, b), 1.0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int a2 = 0; a2 < n; ++a2)
        for (int b2 = 0; b2 < n; ++b2) {
          const double v = A(a, a2) * B(b, b2);
          if (idx(a, b) <= idx(a2, b2) && v != 0.0) p.add_entry(0, blk, idx(a, b), idx(a2, b2), -v);
        }
  return p;
}

/// The face of qap_relaxation(A, B) (n = A.rows()): no feasible Y of the full relaxation is
/// positive definite, since w' Y w = 0 for w = (-1, indicator of facility a) and w = (-1, indicator
/// of location b) (2n - 1 independent vectors; Zhao, Karisch, Rendl, Wolkowicz 1998), so every
/// feasible Y = V W V' with V (n^2 + 1 x (n-1)^2 + 1) an orthonormal basis of their orthogonal
/// complement (from a Householder QR of the w).
inline coevo::Mat qap_face_basis(int n) {
  const int N = n * n + 1;
  coevo::Mat Wt = coevo::Mat::Zero(N, 2 * n - 1);
  for (int k = 0; k < 2 * n - 1; ++k) {
    Wt(0, k) = -1.0;
    for (int t = 0; t < n; ++t) Wt(1 + (k < n ? k * n + t : t * n + (k - n + 1)), k) = 1.0;
  }
  const coevo::Mat Q = Eigen::HouseholderQR<coevo::Mat>(Wt).householderQ();
  return Q.rightCols(N - (2 * n - 1));
}

/// The facially reduced relaxation of qap_relaxation(A, B) on the face of qap_face_basis:
/// F_i -> V' F_i V, and only a linearly independent subset of the constraints (column-pivoted QR
/// of their svec; the others are implied). Same optimal value, with a strictly feasible W: the
/// reference for the value of the full problem (scripts/qap_sdp.py --reduced writes the same).
inline sdp::Problem qap_relaxation_reduced(const sdp::Problem& full, int n) {
  const int N = n * n + 1;
  const coevo::Mat V = qap_face_basis(n);  // orthonormal, orthogonal to every w
  const auto r = static_cast<int>(V.cols());
  auto dense = [&](std::size_t i) {
    coevo::Mat M = coevo::Mat::Zero(N, N);
    for (const auto& e : full.F[i]) {
      M(e.row, e.col) += e.value;
      if (e.row != e.col) M(e.col, e.row) += e.value;
    }
    return coevo::Mat(V.transpose() * M * V);
  };
  const auto m = static_cast<int>(full.num_variables());
  std::vector<coevo::Mat> R;
  coevo::Mat svec(r * (r + 1) / 2, m);
  for (int i = 0; i < m; ++i) {
    R.push_back(dense(static_cast<std::size_t>(i + 1)));
    int k = 0;
    for (int a = 0; a < r; ++a)
      for (int b = a; b < r; ++b) svec(k++, i) = (a == b ? 1.0 : 2.0) * R.back()(a, b);
  }
  Eigen::ColPivHouseholderQR<coevo::Mat> qr(svec);
  qr.setThreshold(1e-9);
  std::vector<int> keep;
  for (Eigen::Index j = 0; j < qr.rank(); ++j) keep.push_back(qr.colsPermutation().indices()(j));
  std::sort(keep.begin(), keep.end());
  sdp::Problem p;
  const auto blk = p.add_block(sdp::BlockKind::Dense, r);
  auto put = [&](coevo::Index v, const coevo::Mat& M) {
    for (int a = 0; a < r; ++a)
      for (int b = a; b < r; ++b)
        if (std::abs(M(a, b)) > 1e-14) p.add_entry(v, blk, a, b, M(a, b));
  };
  put(0, dense(0));
  for (int i : keep) put(p.add_variable(full.c(i)), R[static_cast<std::size_t>(i)]);
  return p;
}

/// A nug-like instance (QAPLIB's Nugent problems): A the Manhattan distances of n distinct cells of
/// a grid, B symmetric integer flows 0..9, both with zero diagonal.
inline void qap_random_instance(int n, unsigned seed, coevo::Mat& A, coevo::Mat& B) {
  std::mt19937 gen(seed);
  const int side = std::max(2, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
  std::vector<int> cells(static_cast<std::size_t>(side * (side + 1)));
  std::iota(cells.begin(), cells.end(), 0);
  std::shuffle(cells.begin(), cells.end(), gen);
  A.resize(n, n);
  B.setZero(n, n);
  std::uniform_int_distribution<int> flow(0, 9);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int ci = cells[static_cast<std::size_t>(i)], cj = cells[static_cast<std::size_t>(j)];
      A(i, j) = std::abs(ci / (side + 1) - cj / (side + 1)) + std::abs(ci % (side + 1) - cj % (side + 1));
      if (j > i) B(i, j) = B(j, i) = flow(gen);
    }
}

/// min over permutations p of sum_{a, a'} A_aa' B_{p(a) p(a')} (brute force, n <= 8).
inline double qap_minimum(const coevo::Mat& A, const coevo::Mat& B) {
  const auto n = static_cast<int>(A.rows());
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double v = 0.0;
    for (int a = 0; a < n; ++a)
      for (int a2 = 0; a2 < n; ++a2) v += A(a, a2) * B(perm[static_cast<std::size_t>(a)], perm[static_cast<std::size_t>(a2)]);
    best = std::min(best, v);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

// CSDP's two objective values on p (its primal max <F_0, Y> is (D) here), or nothing when csdp is
// not on the PATH or printed no values.
inline std::optional<std::pair<double, double>> csdp_objectives(const sdp::Problem& p, const std::string& tag) {
  if (std::system("command -v csdp >/dev/null 2>&1") != 0) return std::nullopt;
  const auto dir = std::filesystem::temp_directory_path();
  const auto in = dir / ("coevo_qap_" + tag + ".dat-s"), sol = dir / ("coevo_qap_" + tag + ".sol"),
             log = dir / ("coevo_qap_" + tag + ".log");
  sdp::write_sdpa(p, in);
  const std::string cmd = "OMP_NUM_THREADS=1 csdp '" + in.string() + "' '" + sol.string() + "' > '" + log.string() + "' 2>&1";
  [[maybe_unused]] const int rc = std::system(cmd.c_str());
  std::ifstream f(log);
  std::string line;
  std::optional<double> pobj, dobj;
  while (std::getline(f, line)) {
    double v = 0.0;
    if (std::sscanf(line.c_str(), "Primal objective value: %lf", &v) == 1) pobj = v;
    if (std::sscanf(line.c_str(), "Dual objective value: %lf", &v) == 1) dobj = v;
  }
  std::filesystem::remove(in);
  std::filesystem::remove(sol);
  std::filesystem::remove(log);
  if (!pobj || !dobj) return std::nullopt;
  return std::make_pair(*pobj, *dobj);
}

}  // namespace coevo::test
