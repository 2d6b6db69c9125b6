// The SDP data of the scalar-generic interior-point method (detail/dense_ipm.hpp) in its scalar:
// every dense block as one DenseMat, every LP entry as its own 1 x 1 block; the operators
// out += w F_i and <F_i, G>, and the conversions back to double.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include "coevo/sdp/detail/dense_kernels.hpp"
#include "coevo/sdp/problem.hpp"

namespace coevo::sdp::detail {

/// One stored entry of F_i: (block, row, column, value) in the dense layout.
template <class S>
struct DenseEntry {
  int block, r, c;
  S v;
};

template <class S>
using DenseBlocks = std::vector<DenseMat<S>>;

template <class S>
struct DenseProblem {
  int m = 0;
  std::vector<int> size;                       // per dense-layout block
  std::vector<int> base;                       // original block -> first dense-layout block
  std::vector<std::vector<DenseEntry<S>>> F;  // F[0..m]
  std::vector<S> c;
  int ntot = 0;
  /// Per block, the positions (r, c) and (c, r) of every F_i, i >= 1: the entries of
  /// X^{-1} F_j Y that the Schur matrix reads.
  std::vector<std::vector<std::pair<int, int>>> needed;

  explicit DenseProblem(const Problem& p) : m(static_cast<int>(p.num_variables())) {
    for (const auto& b : p.blocks) {
      base.push_back(static_cast<int>(size.size()));
      if (b.kind == BlockKind::Dense) {
        size.push_back(static_cast<int>(b.size));
      } else {
        for (Index t = 0; t < b.size; ++t) size.push_back(1);
      }
      ntot += static_cast<int>(b.size);
    }
    F.resize(static_cast<std::size_t>(m) + 1);
    for (std::size_t i = 0; i < p.F.size(); ++i)
      for (const auto& e : p.F[i]) {
        const auto k = static_cast<std::size_t>(e.block);
        if (p.blocks[k].kind == BlockKind::Dense)
          F[i].push_back({base[k], static_cast<int>(e.row), static_cast<int>(e.col), S(e.value)});
        else
          F[i].push_back({base[k] + static_cast<int>(e.row), 0, 0, S(e.value)});
      }
    for (int i = 0; i < m; ++i) c.push_back(S(p.c(i)));
    needed.resize(size.size());
    std::vector<std::vector<char>> seen(size.size());
    for (std::size_t k = 0; k < size.size(); ++k)
      seen[k].assign(static_cast<std::size_t>(size[k]) * static_cast<std::size_t>(size[k]), 0);
    for (std::size_t i = 1; i < F.size(); ++i)
      for (const auto& e : F[i])
        for (const auto& [a, b] : {std::pair{e.r, e.c}, std::pair{e.c, e.r}}) {
          const auto k = static_cast<std::size_t>(e.block);
          char& flag = seen[k][static_cast<std::size_t>(a) * static_cast<std::size_t>(size[k]) + static_cast<std::size_t>(b)];
          if (!flag) needed[k].emplace_back(a, b);
          flag = 1;
        }
  }

  [[nodiscard]] DenseBlocks<S> zeros() const {
    DenseBlocks<S> B;
    for (int s : size) B.emplace_back(s);
    return B;
  }
  /// out += w F_i
  void scatter(std::size_t i, S w, DenseBlocks<S>& out) const {
    for (const auto& e : F[i]) {
      out[static_cast<std::size_t>(e.block)](e.r, e.c) += w * e.v;
      if (e.r != e.c) out[static_cast<std::size_t>(e.block)](e.c, e.r) += w * e.v;
    }
  }
  /// <F_i, G> (G need not be symmetric)
  [[nodiscard]] S inner(std::size_t i, const DenseBlocks<S>& G) const {
    S s = 0;
    for (const auto& e : F[i]) {
      const DenseMat<S>& B = G[static_cast<std::size_t>(e.block)];
      s += e.r == e.c ? e.v * B(e.r, e.r) : e.v * (B(e.r, e.c) + B(e.c, e.r));
    }
    return s;
  }
};

template <class S>
S blocks_dot(const DenseBlocks<S>& A, const DenseBlocks<S>& B) {
  S s = 0;
  for (std::size_t k = 0; k < A.size(); ++k) s += dot(A[k], B[k]);
  return s;
}

/// Dense-layout blocks -> a double BlockMatrix with the original structure.
template <class S>
BlockMatrix to_double(const Problem& p, const DenseProblem<S>& q, const DenseBlocks<S>& B) {
  BlockMatrix out = BlockMatrix::zeros(p.blocks);
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const int b0 = q.base[k];
    if (p.blocks[k].kind == BlockKind::Dense) {
      const DenseMat<S>& Q = B[static_cast<std::size_t>(b0)];
      for (int i = 0; i < Q.n; ++i)
        for (int j = 0; j < Q.n; ++j) out.blocks[k](i, j) = static_cast<double>(Q(i, j));
    } else {
      for (Index t = 0; t < p.blocks[k].size; ++t)
        out.blocks[k](t, 0) = static_cast<double>(B[static_cast<std::size_t>(b0 + t)](0, 0));
    }
  }
  return out;
}

/// Every block of a double BlockMatrix positive definite (Cholesky; diagonal blocks entry-wise).
inline bool positive_definite(const std::vector<BlockSpec>& spec, const BlockMatrix& M) {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      if (!(M.blocks[k].minCoeff() > 0.0)) return false;
    } else {
      Eigen::LLT<Mat> llt(M.blocks[k]);
      if (llt.info() != Eigen::Success) return false;
    }
  }
  return true;
}

/// Largest eigenvalue (in double) over the blocks.
template <class S>
double lambda_max(const DenseBlocks<S>& B) {
  double v = 0.0;
  for (const DenseMat<S>& Q : B) {
    Mat D(Q.n, Q.n);
    for (int i = 0; i < Q.n; ++i)
      for (int j = 0; j < Q.n; ++j) D(i, j) = static_cast<double>(Q(i, j));
    Eigen::SelfAdjointEigenSolver<Mat> es(D, Eigen::EigenvaluesOnly);
    if (es.info() == Eigen::Success) v = std::max(v, es.eigenvalues().maxCoeff());
  }
  return v;
}

}  // namespace coevo::sdp::detail
