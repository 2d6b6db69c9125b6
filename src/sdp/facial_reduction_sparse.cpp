// Facial reduction, step 3 for a face the data expose exactly: a sparse basis of null(Z) from a
// pivoted Cholesky of Z, the reduced matrices V'F_iV accumulated entry by entry, the independent
// constraints found by peeling (include/coevo/sdp/detail/facial_reduction_sparse.hpp, docs/sdp.md
// "Facial reduction at scale (session 13)").
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/detail/facial_reduction_blocks.hpp"
#include "coevo/sdp/detail/facial_reduction_sparse.hpp"

namespace coevo::sdp::detail::fr {

namespace {

using SparseVec = std::vector<std::pair<Index, double>>;

// Per original block: V'e_a for every row a (a sparse vector over the face's columns), and V dense.
struct BlockMap {
  Index r = 0;
  std::vector<SparseVec> row;
  Mat V;
};

// A pivoted Cholesky remainder below kExactRank u lambda_max(Z) counts as exact low rank (the sums
// of a data-exposed Z are exact or a few roundings off; an auxiliary problem's Z is ~1e-12 off and
// takes the orthonormal route).
constexpr double kExactRank = 64.0;
constexpr double kPrivate = 1e-6;  // a private entry >= kPrivate ||column|| proves independence

std::uint64_t key_of(Index block, Index row, Index col) {
  return (static_cast<std::uint64_t>(block) << 48) | (static_cast<std::uint64_t>(row) << 24) |
         static_cast<std::uint64_t>(col);
}

// The basis of null(Z_k) for a dense block of exact rank n - null_dim; nothing when not exact.
std::optional<BlockMap> dense_map(const Mat& Zk, Index null_dim, double lambda_max, double lambda_min_range,
                                  double& angle) {
  const Index n = Zk.rows(), rank = n - null_dim;
  BlockMap bm;
  bm.r = null_dim;
  bm.row.resize(static_cast<std::size_t>(n));
  if (rank == 0) {
    for (Index a = 0; a < n; ++a) bm.row[static_cast<std::size_t>(a)] = {{a, 1.0}};
    bm.V = Mat::Identity(n, n);
    return bm;
  }
  if (4 * rank > n) return std::nullopt;
  Mat S = 0.5 * (Zk + Zk.transpose());
  Mat L(n, rank);
  std::vector<Index> piv;
  std::vector<char> is_piv(static_cast<std::size_t>(n), 0);
  for (Index t = 0; t < rank; ++t) {
    Index j = -1;
    double d = 0.0;
    for (Index a = 0; a < n; ++a)
      if (!is_piv[static_cast<std::size_t>(a)] && S(a, a) > d) {
        d = S(a, a);
        j = a;
      }
    if (j < 0) return std::nullopt;
    const Vec l = S.col(j) / std::sqrt(d);
    L.col(t) = l;
    S.noalias() -= l * l.transpose();
    is_piv[static_cast<std::size_t>(j)] = 1;
    piv.push_back(j);
  }
  if (S.cwiseAbs().maxCoeff() > kExactRank * std::numeric_limits<double>::epsilon() * lambda_max) return std::nullopt;
  // v_R = e_j, v_P = -(L_P')^{-1} L_j' for the rows j outside P (L' v = 0)
  std::vector<Index> rest;
  for (Index a = 0; a < n; ++a)
    if (!is_piv[static_cast<std::size_t>(a)]) rest.push_back(a);
  Mat LP(rank, rank), LR(static_cast<Index>(rest.size()), rank);
  for (Index s = 0; s < rank; ++s) LP.row(s) = L.row(piv[static_cast<std::size_t>(s)]);
  for (std::size_t l = 0; l < rest.size(); ++l) LR.row(static_cast<Index>(l)) = L.row(rest[l]);
  const Mat W = -LP.transpose().partialPivLu().solve(LR.transpose());  // rank x (n - rank)
  if (!W.allFinite()) return std::nullopt;
  bm.V = Mat::Zero(n, null_dim);
  for (std::size_t l = 0; l < rest.size(); ++l) {
    bm.V(rest[l], static_cast<Index>(l)) = 1.0;
    bm.row[static_cast<std::size_t>(rest[l])] = {{static_cast<Index>(l), 1.0}};
  }
  for (Index t = 0; t < rank; ++t) {
    auto& img = bm.row[static_cast<std::size_t>(piv[static_cast<std::size_t>(t)])];
    for (Index l = 0; l < null_dim; ++l)
      if (W(t, l) != 0.0) {
        img.emplace_back(l, W(t, l));
        bm.V(piv[static_cast<std::size_t>(t)], l) = W(t, l);
      }
  }
  // sin of the angle to the verified face: ||Z Q||_F / lambda_min_range (Q orthonormal, span V)
  const Mat Q = Eigen::HouseholderQR<Mat>(bm.V).householderQ() * Mat::Identity(n, null_dim);
  angle = std::max(angle, Mat(Zk * Q).norm() / lambda_min_range);
  return bm;
}

}  // namespace

std::optional<ReducedProblem> reduce_to_sparse_face(const Problem& p, const Vec& y, const ExposingCheck& chk) {
  if (!chk.valid || chk.V.size() != p.blocks.size()) return std::nullopt;
  const std::size_t K = p.blocks.size();
  const BlockMatrix Z = primal_slack(p, y, false);
  ReducedProblem rp;
  rp.V.resize(K);
  rp.block_of.assign(K, -1);
  std::vector<BlockMap> maps(K);
  for (std::size_t k = 0; k < K; ++k) {
    const Index n = p.blocks[k].size, r = chk.V[k].cols();
    if (is_dense(p, k)) {
      auto bm = dense_map(Z.blocks[k], r, chk.lambda_max, chk.lambda_min_range, rp.basis_angle);
      if (!bm) return std::nullopt;
      maps[k] = std::move(*bm);
    } else {  // a selection of entries (verify_exposing_vector's V)
      maps[k].r = r;
      maps[k].row.resize(static_cast<std::size_t>(n));
      maps[k].V = chk.V[k];
      for (Index t = 0; t < r; ++t)
        for (Index a = 0; a < n; ++a)
          if (std::abs(chk.V[k](a, t)) > 1e-12) maps[k].row[static_cast<std::size_t>(a)] = {{t, 1.0}};
    }
    add_face_block(rp, k, p.blocks[k].kind, maps[k].V);
  }
  if (face_is_zero(rp)) return rp;
  // V'F_iV entry by entry: an entry w at (a, b) gives w (u v' + v u') with u = V'e_a, v = V'e_b
  // (w u u' when a = b), accumulated on the upper triangle
  const Index m = p.num_variables();
  std::vector<std::vector<std::pair<std::uint64_t, double>>> img(static_cast<std::size_t>(m + 1));
  std::unordered_map<std::uint64_t, double> acc;
  for (Index i = 0; i <= m; ++i) {
    acc.clear();
    for (const Entry& e : p.F[static_cast<std::size_t>(i)]) {
      const auto k = static_cast<std::size_t>(e.block);
      const int b = rp.block_of[k];
      if (b < 0) continue;
      const SparseVec& u = maps[k].row[static_cast<std::size_t>(e.row)];
      if (!is_dense(p, k)) {
        for (const auto& [t, w] : u) acc[key_of(b, t, t)] += e.value * w;
        continue;
      }
      const SparseVec& v = maps[k].row[static_cast<std::size_t>(e.col)];
      if (e.row == e.col) {
        for (const auto& [s, us] : u)
          for (const auto& [t, ut] : u)
            if (s <= t) acc[key_of(b, s, t)] += e.value * us * ut;
      } else {
        for (const auto& [s, us] : u)
          for (const auto& [t, vt] : v)
            acc[key_of(b, std::min(s, t), std::max(s, t))] += (s == t ? 2.0 : 1.0) * e.value * us * vt;
      }
    }
    double big = 0.0;
    for (const auto& [key, v] : acc) big = std::max(big, std::abs(v));
    auto& out = img[static_cast<std::size_t>(i)];
    for (const auto& [key, v] : acc)
      if (std::abs(v) > 1e-14 * big) out.emplace_back(key, v);  // (rounding noise of the cancellations)
    std::sort(out.begin(), out.end());
  }
  // independent constraints: columns (isometric svec, normalised) with an entry no other remaining
  // column has are independent of the rest (distance >= that entry); peeled in order, the rest by QR
  auto svec = [](std::uint64_t key) {
    const auto row = static_cast<Index>((key >> 24) & 0xffffff), col = static_cast<Index>(key & 0xffffff);
    return row == col ? 1.0 : std::sqrt(2.0);
  };
  Vec cn = Vec::Zero(m);
  std::unordered_map<std::uint64_t, int> count;
  for (Index i = 0; i < m; ++i) {
    double s = 0.0;
    for (const auto& [key, v] : img[static_cast<std::size_t>(i + 1)]) s += svec(key) * svec(key) * v * v;
    cn(i) = std::sqrt(s);
    if (!(cn(i) > 1e-12 * frob_of(p, static_cast<std::size_t>(i + 1)))) cn(i) = 0.0;  // reduced to zero
    if (cn(i) > 0.0)
      for (const auto& [key, v] : img[static_cast<std::size_t>(i + 1)]) ++count[key];
  }
  enum : char { kCore = 0, kPeeled = 1, kZero = 2 };
  std::vector<char> state(static_cast<std::size_t>(m), kCore);
  for (Index i = 0; i < m; ++i)
    if (cn(i) == 0.0) state[static_cast<std::size_t>(i)] = kZero;
  for (bool changed = true; changed;) {
    changed = false;
    for (Index i = 0; i < m; ++i) {
      if (state[static_cast<std::size_t>(i)] != kCore) continue;
      const auto& col = img[static_cast<std::size_t>(i + 1)];
      const bool priv = std::any_of(col.begin(), col.end(), [&](const auto& kv) {
        return count[kv.first] == 1 && svec(kv.first) * std::abs(kv.second) >= kPrivate * cn(i);
      });
      if (!priv) continue;
      state[static_cast<std::size_t>(i)] = kPeeled;
      for (const auto& kv : col) --count[kv.first];
      changed = true;
    }
  }
  std::vector<Index> core;
  std::unordered_map<std::uint64_t, Index> pos;
  for (Index i = 0; i < m; ++i)
    if (state[static_cast<std::size_t>(i)] == kCore) {
      core.push_back(i);
      for (const auto& kv : img[static_cast<std::size_t>(i + 1)]) pos.emplace(kv.first, static_cast<Index>(pos.size()));
    }
  const auto nc = static_cast<Index>(core.size()), D = static_cast<Index>(pos.size());
  if (static_cast<double>(D) * static_cast<double>(nc) > kMaxDenseEntries) {
    rp.why = "the constraints without a private entry on the face are too many for the dense QR (" + std::to_string(D) +
             " x " + std::to_string(nc) + ")";
    return rp;
  }
  Mat S = Mat::Zero(D, nc);
  for (Index j = 0; j < nc; ++j)
    for (const auto& [key, v] : img[static_cast<std::size_t>(core[static_cast<std::size_t>(j)] + 1)])
      S(pos[key], j) = svec(key) * v / cn(core[static_cast<std::size_t>(j)]);
  std::vector<char> kept_core(static_cast<std::size_t>(nc), 0);
  std::vector<Index> ck_idx;  // the kept core columns (positions in core)
  if (nc > 0) {
    Eigen::ColPivHouseholderQR<Mat> qr(S);
    qr.setThreshold(1e-10);
    for (Index j = 0; j < qr.rank(); ++j) kept_core[static_cast<std::size_t>(qr.colsPermutation().indices()(j))] = 1;
  }
  for (Index j = 0; j < nc; ++j)
    if (kept_core[static_cast<std::size_t>(j)]) ck_idx.push_back(j);
  // every dropped constraint must be implied: a zero column with c_j ~ 0, a dropped core column a
  // combination of the kept core columns (the peeled ones cannot take part: their private entries)
  // whose c_j is the same combination of theirs
  const double cscale = p.c.size() > 0 ? p.c.cwiseAbs().maxCoeff() : 0.0;
  const auto r = static_cast<Index>(ck_idx.size());
  Mat Sk(D, r);
  Vec ck(r);
  for (Index l = 0; l < r; ++l) {
    const Index i = core[static_cast<std::size_t>(ck_idx[static_cast<std::size_t>(l)])];
    Sk.col(l) = S.col(ck_idx[static_cast<std::size_t>(l)]);
    ck(l) = p.c(i) / cn(i);
  }
  const Eigen::HouseholderQR<Mat> qk(Sk);
  auto refuse = [&](Index j, double off) {
    rp.why = "constraint " + std::to_string(j + 1) + " is linearly dependent on the others on the face but its c_" +
             std::to_string(j + 1) + " is not implied (relative mismatch " + fmt("%.3g", off) +
             "): (D) would be infeasible on the face";
  };
  for (Index i = 0; i < m; ++i) {
    if (state[static_cast<std::size_t>(i)] != kZero) continue;
    const double off = std::abs(p.c(i)) / (std::abs(p.c(i)) + cscale + 1e-300);
    rp.implied_residual = std::max(rp.implied_residual, off);
    if (off > 1e-8) {
      refuse(i, off);
      return rp;
    }
  }
  for (Index j = 0; j < nc; ++j) {
    if (kept_core[static_cast<std::size_t>(j)]) continue;
    const Index i = core[static_cast<std::size_t>(j)];
    double resid = S.col(j).norm(), pred = 0.0, size = 0.0;
    if (r > 0) {
      const Vec alpha = qk.solve(Vec(S.col(j)));
      resid = (Sk * alpha - S.col(j)).norm();
      pred = cn(i) * alpha.dot(ck);
      size = cn(i) * alpha.cwiseAbs().dot(ck.cwiseAbs());
    }
    const double off = std::abs(p.c(i) - pred) / (std::abs(p.c(i)) + size + cscale + 1e-300);
    rp.implied_residual = std::max(rp.implied_residual, off);
    if (resid > 1e-8 || off > 1e-8) {
      refuse(i, off);
      return rp;
    }
  }
  for (Index i = 0; i < m; ++i)
    if (state[static_cast<std::size_t>(i)] == kPeeled) rp.kept.push_back(i);
  for (Index l : ck_idx) rp.kept.push_back(core[static_cast<std::size_t>(l)]);
  std::sort(rp.kept.begin(), rp.kept.end());
  if (rp.kept.empty()) {
    rp.why = "no constraint is left on the face";
    return rp;
  }
  // the reduced problem
  rp.problem.resize_variables(static_cast<Index>(rp.kept.size()));
  auto put = [&](std::size_t target, std::size_t source) {
    for (const auto& [key, v] : img[source]) {
      const auto b = static_cast<Index>(key >> 48);
      const auto row = static_cast<Index>((key >> 24) & 0xffffff), col = static_cast<Index>(key & 0xffffff);
      rp.problem.F[target].push_back({b, row, col, v});
    }
  };
  put(0, 0);
  for (std::size_t l = 0; l < rp.kept.size(); ++l) {
    rp.problem.c(static_cast<Index>(l)) = p.c(rp.kept[l]);
    put(l + 1, static_cast<std::size_t>(rp.kept[l] + 1));
  }
  rp.problem.validate();
  rp.valid = true;
  return rp;
}

}  // namespace coevo::sdp::detail::fr
