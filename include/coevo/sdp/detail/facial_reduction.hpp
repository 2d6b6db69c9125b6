// Helpers shared by the steps of facial reduction (src/sdp/facial_reduction_*.cpp; the public API
// is coevo/sdp/facial_reduction.hpp): per-block views of the sparse F_i, their congruences, and the
// per-block eigen-decomposition of a block matrix.
#pragma once
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coevo/sdp/detail/format.hpp"
#include "coevo/sdp/problem.hpp"

namespace coevo::sdp::detail::fr {

// Sizes above which the dense linear algebra of the search / the reduction / the trace bound is not
// attempted (stored transformed matrices m * sum n_k^2, svec matrix rows * m): ~160 MB of doubles.
constexpr double kMaxDenseEntries = 2e7;

inline bool is_dense(const Problem& p, std::size_t k) { return p.blocks[k].kind == BlockKind::Dense; }

// F_i restricted to block k: n x n (dense) or n x 1 (diagonal).
inline Mat block_of_matrix(const Problem& p, std::size_t i, std::size_t k) {
  const Index n = p.blocks[k].size;
  Mat M = is_dense(p, k) ? Mat::Zero(n, n) : Mat::Zero(n, 1);
  for (const Entry& e : p.F[i]) {
    if (static_cast<std::size_t>(e.block) != k) continue;
    if (!is_dense(p, k)) {
      M(e.row, 0) += e.value;
    } else {
      M(e.row, e.col) += e.value;
      if (e.row != e.col) M(e.col, e.row) += e.value;
    }
  }
  return M;
}

// ||F_i||_F from its upper-triangle entries.
inline double frob_of(const Problem& p, std::size_t i) {
  double s = 0.0;
  for (const Entry& e : p.F[i]) s += (e.row == e.col ? 1.0 : 2.0) * e.value * e.value;
  return std::sqrt(s);
}

// Q' M Q for a dense block matrix M given by the sparse entries of F_i on block k: entry by entry
// (~2 r^2 flops each, r = Q.cols()), or through the dense block when that costs less (2 n^2 r +
// 2 n r^2: gpp's F_1 = J with n^2 / 2 entries).
inline Mat congruence_of_entries(const Problem& p, std::size_t i, std::size_t k, const Mat& Q) {
  double count = 0.0;
  for (const Entry& e : p.F[i])
    if (static_cast<std::size_t>(e.block) == k) count += 1.0;
  const auto n = static_cast<double>(Q.rows()), r = static_cast<double>(Q.cols());
  if (count * r * r > n * (n + r) * r) {
    const Mat M = block_of_matrix(p, i, k);
    return Mat(Q.transpose() * (M * Q));
  }
  Mat G = Mat::Zero(Q.cols(), Q.cols());
  for (const Entry& e : p.F[i]) {
    if (static_cast<std::size_t>(e.block) != k) continue;
    if (e.row == e.col)
      G.noalias() += e.value * Q.row(e.row).transpose() * Q.row(e.row);
    else
      G.noalias() += e.value * (Q.row(e.row).transpose() * Q.row(e.col) + Q.row(e.col).transpose() * Q.row(e.row));
  }
  return G;
}

// Eigen-decomposition per block of a block matrix (ascending; diagonal blocks: the entries).
struct BlockEig {
  std::vector<Vec> values;
  std::vector<Mat> vectors;  // dense blocks only
  double lambda_max = 0.0;
  bool ok = true;
};

inline BlockEig block_eig(const Problem& p, const BlockMatrix& M) {
  BlockEig be;
  be.values.resize(p.blocks.size());
  be.vectors.resize(p.blocks.size());
  be.lambda_max = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    if (!M.blocks[k].allFinite()) {
      be.ok = false;
      return be;
    }
    if (is_dense(p, k)) {
      const Mat S = 0.5 * (M.blocks[k] + M.blocks[k].transpose());
      Eigen::SelfAdjointEigenSolver<Mat> es(S);
      if (es.info() != Eigen::Success) {
        be.ok = false;
        return be;
      }
      be.values[k] = es.eigenvalues();
      be.vectors[k] = es.eigenvectors();
    } else {
      be.values[k] = M.blocks[k].col(0);
    }
    if (be.values[k].size() > 0) be.lambda_max = std::max(be.lambda_max, be.values[k].maxCoeff());
  }
  return be;
}

// An exposing vector the data give without an auxiliary problem: y = +-e_i for a constraint with
// c_i = 0 whose F_i is psd (or nsd) by itself (gpp's <J, Y> = 0: every feasible Y has Y 1 = 0).
// Candidates pass a cheap necessary test (diagonal entries of one sign, |F_rs|^2 <= F_rr F_ss for
// every off-diagonal entry), at most `max_checked` of them go through verify_exposing_vector
// (src/sdp/facial_reduction_search.cpp). Nothing when none passes.
std::optional<Vec> data_exposing_vector(const Problem& p, int max_checked = 4);

// Trace of a block matrix (diagonal blocks store their diagonal).
inline double block_trace(const Problem& p, const BlockMatrix& M) {
  double t = 0.0;
  for (std::size_t k = 0; k < p.blocks.size(); ++k) t += is_dense(p, k) ? M.blocks[k].trace() : M.blocks[k].sum();
  return t;
}

}  // namespace coevo::sdp::detail::fr
