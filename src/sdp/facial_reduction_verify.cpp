// Facial reduction, step 2: the independent checks (include/coevo/sdp/facial_reduction.hpp,
// docs/sdp.md "Facial reduction"): an exposing vector's Z = sum y_i F_i, and a bound on the trace of
// every feasible Y of (D) that the acceptance of a face's answer needs.
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/facial_reduction.hpp"

namespace coevo::sdp {

using detail::fr::block_eig;
using detail::fr::BlockEig;
using detail::fmt;
using detail::fr::is_dense;

ExposingCheck verify_exposing_vector(const Problem& p, const Vec& y, const ExposingTolerances& tol) {
  p.validate();
  if (y.size() != p.num_variables())
    throw invalid_input("verify_exposing_vector: y has size " + std::to_string(y.size()) + ", expected m = " +
                        std::to_string(p.num_variables()));
  if (!y.allFinite()) throw invalid_input("verify_exposing_vector: y has a non-finite entry");
  ExposingCheck ch;
  const BlockMatrix Z = primal_slack(p, y, false);  // sum_{i>=1} y_i F_i, from the data
  double z2 = 0.0;
  for (const Mat& B : Z.blocks) z2 += B.squaredNorm();
  ch.norm_Z = std::sqrt(z2);
  const BlockEig be = block_eig(p, Z);
  if (!be.ok) {
    ch.why = "the eigenvalues of Z = sum y_i F_i could not be computed";
    return ch;
  }
  ch.lambda_max = be.lambda_max;
  ch.c_dot_y = p.c.dot(y);
  const double cy_scale = p.c.norm() * y.norm();  // the rounding scale of c^T y
  ch.c_dot_y_rel = cy_scale > 0.0 ? std::abs(ch.c_dot_y) / cy_scale : 0.0;
  if (!(be.lambda_max > 0.0)) {
    ch.why = "Z = sum y_i F_i has no positive eigenvalue (lambda_max = " + fmt("%.3g", be.lambda_max) + ")";
    return ch;
  }
  const double allow = tol.allowance * be.lambda_max, gap = tol.gap * be.lambda_max;
  // the split: all eigenvalues sorted; the null part ends at the largest ratio mu_{j+1} / mu_j
  // (mu_j floored at the allowance) with mu_{j+1} > gap, which must be >= kClearGap
  constexpr double kClearGap = 1e3;
  std::vector<double> all;
  ch.lambda_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.blocks.size(); ++k)
    for (Index j = 0; j < be.values[k].size(); ++j) {
      all.push_back(be.values[k](j));
      ch.lambda_min = std::min(ch.lambda_min, be.values[k](j));
    }
  if (ch.lambda_min < -allow) {
    ch.why = "Z = sum y_i F_i is not ⪰ 0: eigenvalue " + fmt("%.3g", ch.lambda_min) + " (lambda_max " +
             fmt("%.3g", be.lambda_max) + ", allowance " + fmt("%.2g", tol.allowance) + " relative)";
    return ch;
  }
  std::sort(all.begin(), all.end());
  double thr = -std::numeric_limits<double>::infinity();  // eigenvalues <= thr: the face
  if (all.front() <= gap) {
    double best = 0.0;
    for (std::size_t j = 0; j + 1 < all.size(); ++j) {
      if (!(all[j + 1] > gap)) continue;
      const double ratio = all[j + 1] / std::max(all[j], allow);
      if (ratio > best) {
        best = ratio;
        thr = all[j];
      }
    }
    if (best < kClearGap) {
      ch.why = "no clear gap in the spectrum of Z (largest ratio " + fmt("%.3g", best) + " < " + fmt("%g", kClearGap) + ")";
      return ch;
    }
  }
  ch.lambda_min_range = std::numeric_limits<double>::infinity();
  ch.V.resize(p.blocks.size());
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const Vec& v = be.values[k];
    std::vector<Index> null;
    for (Index j = 0; j < v.size(); ++j) {
      if (v(j) <= thr) {
        null.push_back(j);
        ch.null_spread = std::max(ch.null_spread, std::abs(v(j)));
      } else {
        ++ch.rank;
        ch.lambda_min_range = std::min(ch.lambda_min_range, v(j));
      }
    }
    Mat Vk = Mat::Zero(v.size(), static_cast<Index>(null.size()));
    for (std::size_t t = 0; t < null.size(); ++t) {
      if (is_dense(p, k))
        Vk.col(static_cast<Index>(t)) = be.vectors[k].col(null[t]);
      else
        Vk(null[t], static_cast<Index>(t)) = 1.0;
    }
    ch.V[k] = std::move(Vk);
  }
  if (ch.rank == 0) {
    ch.why = "Z = sum y_i F_i is zero up to the allowance";
    return ch;
  }
  if (ch.c_dot_y_rel > tol.c_rounding) {
    ch.why = "c^T y = " + fmt("%.3g", ch.c_dot_y) + " is not zero (" + fmt("%.3g", ch.c_dot_y_rel) +
             " of ||c|| ||y||, allowed " + fmt("%.2g", tol.c_rounding) + ")";
    return ch;
  }
  ch.valid = true;
  return ch;
}

TraceBound dual_trace_bound(const Problem& p) {
  p.validate();
  TraceBound tb;
  const Index m = p.num_variables();
  Index D = 0;  // svec length
  for (const auto& b : p.blocks) D += b.kind == BlockKind::Dense ? b.size * (b.size + 1) / 2 : b.size;
  if (m == 0) {
    tb.why = "no constraint: (D)'s feasible set is the whole cone";
    return tb;
  }
  // above 1e6 svec entries: the normal equations of the sparse svec matrix (m x m; the dense
  // column-pivoted QR costs 2 D m^2, 4e9 flops at gpp250's size), as long as m is moderate
  const bool sparse = static_cast<double>(D) * static_cast<double>(m) > 1e6;
  if (sparse && static_cast<double>(m) * static_cast<double>(m) > detail::fr::kMaxDenseEntries) {
    tb.why = "too large for the least-squares fit (" + std::to_string(D) + " x " + std::to_string(m) + ")";
    return tb;
  }
  // the isometric svec of F_1..F_m and of I: x_hat is the least-squares fit sum x_i F_i ~ I (how it
  // is found does not matter: only the recomputed S below counts)
  Vec t = Vec::Zero(D);
  std::vector<Index> offset(p.blocks.size() + 1, 0);
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    const Index n = p.blocks[k].size;
    offset[k + 1] = offset[k] + (is_dense(p, k) ? n * (n + 1) / 2 : n);
  }
  auto pos = [&](const Entry& e) {  // svec position of the upper-triangle entry (row <= col)
    const auto k = static_cast<std::size_t>(e.block);
    return is_dense(p, k) ? offset[k] + e.col * (e.col + 1) / 2 + e.row : offset[k] + e.row;
  };
  for (std::size_t k = 0; k < p.blocks.size(); ++k)
    for (Index j = 0; j < p.blocks[k].size; ++j) t(is_dense(p, k) ? offset[k] + j * (j + 1) / 2 + j : offset[k] + j) = 1.0;
  Vec xh;
  if (!sparse) {
    Mat S = Mat::Zero(D, m);
    for (Index i = 0; i < m; ++i)
      for (const Entry& e : p.F[static_cast<std::size_t>(i + 1)])
        S(pos(e), i) += (e.row == e.col ? 1.0 : std::sqrt(2.0)) * e.value;
    xh = S.completeOrthogonalDecomposition().solve(t);
  } else {
    std::vector<Eigen::Triplet<double>> trip;
    for (Index i = 0; i < m; ++i)
      for (const Entry& e : p.F[static_cast<std::size_t>(i + 1)])
        trip.emplace_back(static_cast<int>(pos(e)), static_cast<int>(i),
                          (e.row == e.col ? 1.0 : std::sqrt(2.0)) * e.value);
    SpMat S(static_cast<int>(D), static_cast<int>(m));
    S.setFromTriplets(trip.begin(), trip.end());  // (duplicates summed)
    Mat N = Mat(SpMat(S.transpose() * S));
    const double ridge = 1e-12 * (N.trace() / static_cast<double>(m) + 1e-300);  // (a rank-deficient S)
    N.diagonal().array() += ridge;
    xh = N.ldlt().solve(Vec(S.transpose() * t));
  }
  if (!xh.allFinite()) {
    tb.why = "the least-squares fit sum x_i F_i ~ I is not finite";
    return tb;
  }
  // S(x_hat) recomputed from the data; its eigenvalues lowered by a rounding allowance that covers
  // the assembly (m terms) and the eigensolver (n_k): u (m + n) sum_i |x_i| ||F_i||_F
  const BlockMatrix M = primal_slack(p, xh, false);
  double mass = 0.0;
  for (Index i = 0; i < m; ++i) mass += std::abs(xh(i)) * detail::fr::frob_of(p, static_cast<std::size_t>(i + 1));
  Index nmax = 0;
  for (const auto& b : p.blocks) nmax = std::max(nmax, b.size);
  const double allowance = std::numeric_limits<double>::epsilon() * static_cast<double>(m + nmax) * mass;
  tb.lambda_min = lambda_min(p.blocks, M) - allowance;
  tb.c_dot_x = p.c.dot(xh);
  tb.x = xh;
  if (!(tb.lambda_min > 0.0)) {
    tb.why = "no positive definite combination of the F_i found (the least-squares fit to I has lambda_min " +
             fmt("%.3g", tb.lambda_min + allowance) + "): (D)'s feasible set may be unbounded";
    return tb;
  }
  // every feasible Y: lambda_min tr Y <= <S(x_hat), Y> = sum x_i <F_i, Y> = c'x_hat
  tb.bound = std::max(0.0, tb.c_dot_x) / tb.lambda_min;
  tb.valid = true;
  return tb;
}

}  // namespace coevo::sdp
