// Facial reduction, step 3: the problem restricted to a verified face, and the lift of its answer
// (include/coevo/sdp/facial_reduction.hpp, docs/sdp.md "Facial reduction"): F_i -> V'F_iV, a
// linearly independent subset of the constraints, every dropped one checked implied.
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/detail/facial_reduction_blocks.hpp"
#include "coevo/sdp/facial_reduction.hpp"

namespace coevo::sdp {

using detail::fr::add_face_block;
using detail::fr::block_of_matrix;
using detail::fr::congruence_of_entries;
using detail::fr::face_is_zero;
using detail::fmt;
using detail::fr::frob_of;
using detail::fr::is_dense;
using detail::fr::kMaxDenseEntries;

BlockMatrix ReducedProblem::lift(const std::vector<BlockSpec>& original_blocks, const BlockMatrix& W) const {
  BlockMatrix Y = BlockMatrix::zeros(original_blocks);
  for (std::size_t k = 0; k < original_blocks.size(); ++k) {
    const int b = block_of[k];
    if (b < 0) continue;
    const Mat& Wb = W.blocks[static_cast<std::size_t>(b)];
    if (original_blocks[k].kind == BlockKind::Dense)
      Y.blocks[k] = V[k] * Wb * V[k].transpose();
    else
      Y.blocks[k] = V[k] * Wb;  // a selection: scatters the entries
  }
  return Y;
}

Vec ReducedProblem::lift_x(Index m, const Vec& x_reduced) const {
  Vec x = Vec::Zero(m);
  for (std::size_t l = 0; l < kept.size(); ++l) x(kept[l]) = x_reduced(static_cast<Index>(l));
  return x;
}

ReducedProblem reduce_to_face(const Problem& p, const std::vector<Mat>& V) {
  p.validate();
  const std::size_t K = p.blocks.size();
  if (V.size() != K)
    throw invalid_input("reduce_to_face: V has " + std::to_string(V.size()) + " blocks, the problem has " +
                        std::to_string(K));
  ReducedProblem rp;
  rp.V.resize(K);
  rp.block_of.assign(K, -1);
  std::vector<bool> identity(K, false);
  for (std::size_t k = 0; k < K; ++k) {
    const Index n = p.blocks[k].size;
    if (V[k].rows() != n || V[k].cols() > n || !V[k].allFinite())
      throw invalid_input("reduce_to_face: V of block " + std::to_string(k) + " is " + std::to_string(V[k].rows()) + "x" +
                          std::to_string(V[k].cols()) + " or not finite (block size " + std::to_string(n) + ")");
    const Index r = V[k].cols();
    if ((Mat(V[k].transpose() * V[k]) - Mat::Identity(r, r)).norm() > 1e-10 * (1.0 + static_cast<double>(r)))
      throw invalid_input("reduce_to_face: V of block " + std::to_string(k) + " is not orthonormal");
    if (!is_dense(p, k))
      for (Index j = 0; j < r; ++j)
        if ((V[k].col(j).array().abs() > 1e-12).count() != 1)
          throw invalid_input("reduce_to_face: V of diagonal block " + std::to_string(k) + " does not select entries");
    identity[k] = r == n;
    add_face_block(rp, k, p.blocks[k].kind, identity[k] ? Mat(Mat::Identity(n, n)) : V[k]);
  }
  if (face_is_zero(rp)) return rp;
  const Index m = p.num_variables();
  Index D = 0;  // svec length of the reduced space
  for (const auto& b : rp.problem.blocks) D += b.kind == BlockKind::Dense ? b.size * (b.size + 1) / 2 : b.size;
  if (static_cast<double>(D) * static_cast<double>(m) > kMaxDenseEntries) {
    rp.why = "the reduced problem is too large for the dense reduction (" + std::to_string(D) + " x " +
             std::to_string(m) + ")";
    return rp;
  }
  // V' F_i V per kept block, and its isometric svec
  std::vector<std::vector<Mat>> G(static_cast<std::size_t>(m + 1), std::vector<Mat>(K));
  Mat S = Mat::Zero(D, m);
  for (Index i = 0; i <= m; ++i) {
    const auto fi = static_cast<std::size_t>(i);
    Index row = 0;
    for (std::size_t k = 0; k < K; ++k) {
      if (rp.block_of[k] < 0) continue;
      Mat& g = G[fi][k];
      if (is_dense(p, k))
        g = identity[k] ? block_of_matrix(p, fi, k) : congruence_of_entries(p, fi, k, rp.V[k]);
      else
        g = rp.V[k].transpose() * block_of_matrix(p, fi, k);  // the selected entries
      if (i == 0) continue;
      if (is_dense(p, k)) {
        for (Index b = 0; b < g.rows(); ++b)
          for (Index a = 0; a <= b; ++a) S(row++, i - 1) = (a == b ? 1.0 : std::sqrt(2.0)) * g(a, b);
      } else {
        for (Index j = 0; j < g.rows(); ++j) S(row++, i - 1) = g(j, 0);
      }
    }
  }
  // independent constraints: column-pivoted QR of the normalised svec columns
  Vec cn(m);
  for (Index i = 0; i < m; ++i) {
    const double orig = frob_of(p, static_cast<std::size_t>(i + 1));
    cn(i) = S.col(i).norm();
    if (!(cn(i) > 1e-12 * orig)) cn(i) = 0.0;  // reduced to zero (up to rounding)
    if (cn(i) > 0.0) S.col(i) /= cn(i);
    else S.col(i).setZero();
  }
  // (S = Q R by the blocked Householder QR, then the column-pivoted QR of R: R = Q'S has S's column
  // norms and column dependencies, so the rank and the pivots are S's, at the cost of a pivoted QR
  // of an m x m matrix instead of a D x m one: qap9's face 0.28 s -> 0.06 s)
  std::vector<bool> is_kept(static_cast<std::size_t>(m), false);
  {  // (its own scope: the factors are freed before the implied check allocates)
    const Index k0 = std::min(D, m);
    Mat R0 = Eigen::HouseholderQR<Mat>(S).matrixQR().topRows(k0);
    R0.triangularView<Eigen::StrictlyLower>().setZero();
    Eigen::ColPivHouseholderQR<Mat> qr(R0);
    qr.setThreshold(1e-10);
    const Index rank = qr.rank();
    for (Index j = 0; j < rank; ++j) is_kept[static_cast<std::size_t>(qr.colsPermutation().indices()(j))] = true;
  }
  for (Index i = 0; i < m; ++i)
    if (is_kept[static_cast<std::size_t>(i)]) rp.kept.push_back(i);
  if (rp.kept.empty()) {
    rp.why = "no constraint is left on the face";
    return rp;
  }
  // every dropped constraint must be implied: s_j = sum_l alpha_l s_l and c_j = sum_l alpha_l c_l (scaled)
  const auto r = static_cast<Index>(rp.kept.size());
  Mat Sk(D, r);
  Vec ck(r);
  for (Index l = 0; l < r; ++l) {
    Sk.col(l) = S.col(rp.kept[static_cast<std::size_t>(l)]);
    ck(l) = p.c(rp.kept[static_cast<std::size_t>(l)]) / cn(rp.kept[static_cast<std::size_t>(l)]);
  }
  const Eigen::HouseholderQR<Mat> qk(Sk);
  const double cscale = p.c.cwiseAbs().maxCoeff();
  // the least-squares alpha of every dropped column in one solve (blocked: qap9's 180 columns
  // 0.35-0.5 s -> ~0.05 s one by one)
  std::vector<Index> dropped;
  for (Index j = 0; j < m; ++j)
    if (!is_kept[static_cast<std::size_t>(j)] && cn(j) > 0.0) dropped.push_back(j);
  Mat Sd(D, static_cast<Index>(dropped.size()));
  for (std::size_t t = 0; t < dropped.size(); ++t) Sd.col(static_cast<Index>(t)) = S.col(dropped[t]);
  // (no solve with zero columns: Eigen binds a reference to their null data, a UBSan report)
  const Mat alphas = dropped.empty() ? Mat(r, 0) : Mat(qk.solve(Sd));
  const Mat resids = dropped.empty() ? Mat(D, 0) : Mat(Sk * alphas - Sd);
  std::size_t next = 0;  // the position of j in `dropped`
  for (Index j = 0; j < m; ++j) {
    if (is_kept[static_cast<std::size_t>(j)]) continue;
    double pred = 0.0, size = 0.0, resid = 0.0;
    if (cn(j) > 0.0) {
      const auto t = static_cast<Index>(next++);
      resid = resids.col(t).norm();
      pred = cn(j) * alphas.col(t).dot(ck);
      size = cn(j) * alphas.col(t).cwiseAbs().dot(ck.cwiseAbs());
    }
    const double off = std::abs(p.c(j) - pred) / (std::abs(p.c(j)) + size + cscale + 1e-300);
    rp.implied_residual = std::max(rp.implied_residual, off);
    if (resid > 1e-8 || off > 1e-8) {
      rp.why = "constraint " + std::to_string(j + 1) + " is linearly dependent on the others on the face but its c_" +
               std::to_string(j + 1) + " is not implied (relative mismatch " + fmt("%.3g", off) +
               "): (D) would be infeasible on the face";
      return rp;
    }
  }
  // the reduced problem (entries below 1e-14 of the matrix's largest are rounding noise of V'F_iV)
  rp.problem.resize_variables(r);
  auto put = [&](Index target, std::size_t fi) {
    double big = 0.0;
    for (std::size_t k = 0; k < K; ++k)
      if (rp.block_of[k] >= 0 && G[fi][k].size() > 0) big = std::max(big, G[fi][k].cwiseAbs().maxCoeff());
    for (std::size_t k = 0; k < K; ++k) {
      const int b = rp.block_of[k];
      if (b < 0) continue;
      const Mat& g = G[fi][k];
      const bool dense = is_dense(p, k);
      for (Index col = 0; col < g.rows(); ++col)
        for (Index row = 0; row <= col; ++row) {
          if (!dense && row != col) continue;
          const double v = dense ? g(row, col) : g(col, 0);
          if (std::abs(v) > 1e-14 * big)
            rp.problem.F[static_cast<std::size_t>(target)].push_back({b, row, col, v});
        }
    }
  };
  put(0, 0);
  for (Index l = 0; l < r; ++l) {
    rp.problem.c(l) = p.c(rp.kept[static_cast<std::size_t>(l)]);
    put(l + 1, static_cast<std::size_t>(rp.kept[static_cast<std::size_t>(l)] + 1));
  }
  // Problem::factors of a reduced dense block: V'F_iV = sum over F_i's entries (row, col, w) of
  // w (v_row v_col' + v_col v_row') (v_a = row a of V), a pool of the n rows of V, for the kept F_i
  // with at most kMaxFactorTerms entries there (gpp's E_ii: 1); the longer ones (qap9: 19 of 568,
  // one with 3322) are left `unfactored`, and the block is described only when they are at most a
  // quarter of the kept F_i. The Schur pairs of two short F_i then cost ~12 T_i T_j instead of a dense
  // pass per constraint (V'E_iiV is dense of rank one).
  constexpr std::size_t kMaxFactorTerms = 4;
  for (std::size_t k = 0; k < K; ++k) {
    const int b = rp.block_of[k];
    if (b < 0 || identity[k] || !is_dense(p, k)) continue;
    BlockFactors bf;
    bf.block = b;
    bf.terms.resize(static_cast<std::size_t>(r + 1));
    for (Index l = 0; l < r && 4 * static_cast<Index>(bf.unfactored.size()) <= r; ++l) {
      auto& list = bf.terms[static_cast<std::size_t>(l + 1)];
      for (const Entry& e : p.F[static_cast<std::size_t>(rp.kept[static_cast<std::size_t>(l)] + 1)])
        if (static_cast<std::size_t>(e.block) == k) list.push_back({e.row, e.col, e.row == e.col ? e.value : 2.0 * e.value});
      if (list.size() > kMaxFactorTerms) {
        list.clear();
        bf.unfactored.push_back(l + 1);
      }
    }
    if (4 * static_cast<Index>(bf.unfactored.size()) > r) continue;
    bf.V = rp.V[k].transpose().sparseView();
    rp.problem.factors.push_back(std::move(bf));
  }
  rp.problem.validate();
  rp.valid = true;
  return rp;
}

}  // namespace coevo::sdp
