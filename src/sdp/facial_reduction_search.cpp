// Facial reduction, step 1: the search for an exposing vector from the data alone
// (include/coevo/sdp/facial_reduction.hpp, docs/sdp.md "Facial reduction"): Permenter and Parrilo's
// auxiliary problem, solved by the same Solver, its answer kept only when verify_exposing_vector passes.
#include <Eigen/QR>
#include <algorithm>
#include <optional>
#include <utility>
#include <vector>

#include "coevo/sdp/detail/facial_reduction.hpp"
#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/solver.hpp"

namespace coevo::sdp {

namespace detail::fr {

std::optional<Vec> data_exposing_vector(const Problem& p, int max_checked) {
  const Index m = p.num_variables();
  int checked = 0;
  for (Index i = 0; i < m && checked < max_checked; ++i) {
    if (p.c(i) != 0.0) continue;
    const auto& F = p.F[static_cast<std::size_t>(i + 1)];
    if (F.empty()) continue;
    // diagonal entries (summed per position) and their common sign
    std::vector<std::vector<std::pair<Index, double>>> diag(p.blocks.size());
    auto diag_at = [&](std::size_t k, Index r) {
      for (const auto& [row, v] : diag[k])
        if (row == r) return v;
      return 0.0;
    };
    for (const Entry& e : F)
      if (e.row == e.col || !is_dense(p, static_cast<std::size_t>(e.block))) {
        auto& d = diag[static_cast<std::size_t>(e.block)];
        auto it = std::find_if(d.begin(), d.end(), [&](const auto& q) { return q.first == e.row; });
        if (it == d.end())
          d.emplace_back(e.row, e.value);
        else
          it->second += e.value;
      }
    int sign = 0;
    bool ok = true;
    for (const auto& d : diag)
      for (const auto& [row, v] : d) {
        (void)row;
        const int sv = v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
        if (sv != 0 && sign != 0 && sv != sign) ok = false;
        if (sv != 0) sign = sv;
      }
    if (!ok || sign == 0) continue;
    for (const Entry& e : F) {
      const auto k = static_cast<std::size_t>(e.block);
      if (e.row == e.col || !is_dense(p, k)) continue;
      const double a = diag_at(k, e.row), b = diag_at(k, e.col);
      if (!(e.value * e.value <= (1.0 + 1e-12) * a * b)) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    ++checked;
    Vec y = Vec::Zero(m);
    y(i) = static_cast<double>(sign);
    if (verify_exposing_vector(p, y).valid) return y;
  }
  return std::nullopt;
}

}  // namespace detail::fr

ExposingSearch search_exposing_vector(const Problem& p, const Settings& settings) {
  p.validate();
  ExposingSearch out;
  const Index m = p.num_variables();
  if (m == 0) return out;
  // a constraint that exposes a face by itself needs no auxiliary problem
  if (auto y = detail::fr::data_exposing_vector(p)) {
    out.y = std::move(y);
    return out;
  }
  // (c^T; tr F^T) y = (0; 1): solved for the pivots P (rank 1 or 2 of the 2 x m matrix), chosen with
  // few entries so that the auxiliary F_j = F_j + (its multiples of F_P) stay sparse.
  Mat M(2, m);
  std::vector<double> nnz(static_cast<std::size_t>(m));
  for (Index i = 0; i < m; ++i) {
    double tr = 0.0;
    for (const Entry& e : p.F[static_cast<std::size_t>(i + 1)])
      if (e.row == e.col) tr += e.value;
    M(0, i) = p.c(i);
    M(1, i) = tr;
    nnz[static_cast<std::size_t>(i)] = 1.0 + static_cast<double>(p.F[static_cast<std::size_t>(i + 1)].size());
  }
  const double scale = M.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return out;
  std::vector<Index> piv;
  Vec dir;  // the first pivot column, normalised
  for (int pass = 0; pass < 2; ++pass) {
    double best = 0.0;
    Index arg = -1;
    for (Index i = 0; i < m; ++i) {
      if (std::find(piv.begin(), piv.end(), i) != piv.end()) continue;
      Vec col = M.col(i);
      if (pass == 1) col -= dir * dir.dot(col);
      const double score = col.norm() / nnz[static_cast<std::size_t>(i)];
      if (col.norm() > 1e-9 * scale && score > best) {
        best = score;
        arg = i;
      }
    }
    if (arg < 0) break;
    piv.push_back(arg);
    if (pass == 0) dir = M.col(arg).normalized();
  }
  const auto np = static_cast<Index>(piv.size());
  Mat MP(2, np);
  for (Index j = 0; j < np; ++j) MP.col(j) = M.col(piv[static_cast<std::size_t>(j)]);
  const Vec b{{0.0, 1.0}};
  if (np == 0) return out;  // no pivot: c and the traces vanish together (Z = 0 only)
  const auto qr = MP.colPivHouseholderQr();
  const Vec alpha = qr.solve(b);  // y_P at y_R = 0
  if ((MP * alpha - b).norm() > 1e-9) return out;  // tr Z = 0 whenever c^T y = 0: only Z = 0
  std::vector<bool> is_piv(static_cast<std::size_t>(m), false);
  for (Index i : piv) is_piv[static_cast<std::size_t>(i)] = true;
  std::vector<Index> free;
  for (Index i = 0; i < m; ++i)
    if (!is_piv[static_cast<std::size_t>(i)]) free.push_back(i);
  // y_P = alpha - MP^+ M_R y_R (exact when MP is square; with rank 1, M_R must lie in its range)
  const auto nf = static_cast<Index>(free.size());
  Mat MR(2, nf);
  for (Index j = 0; j < nf; ++j) MR.col(j) = M.col(free[static_cast<std::size_t>(j)]);
  const Mat Bcoef = nf > 0 ? Mat(qr.solve(MR)) : Mat(np, 0);  // np x nf (no zero-size solve: Eigen binds a null reference)
  if (nf > 0 && (MP * Bcoef - MR).norm() > 1e-9 * (1.0 + MR.norm())) return out;
  auto assemble = [&](const Vec& yR) {
    Vec y = Vec::Zero(m);
    for (Index j = 0; j < nf; ++j) y(free[static_cast<std::size_t>(j)]) = yR(j);
    const Vec yP = alpha - (nf > 0 ? Vec(Bcoef * yR) : Vec::Zero(np));
    for (Index j = 0; j < np; ++j) y(piv[static_cast<std::size_t>(j)]) = yP(j);
    return y;
  };
  if (nf == 0) {
    const Vec y = assemble(Vec::Zero(0));
    if (verify_exposing_vector(p, y).valid) out.y = y;
    return out;
  }
  // the auxiliary problem: (P) min 0 s.t. sum_R y_j F'_j - F'_0 ⪰ 0 with F'_j = F_j - sum_P Bcoef F_P
  // and F'_0 = -sum_P alpha F_P (Permenter and Parrilo's auxiliary problem with tr Z = 1)
  Problem aux;
  aux.blocks = p.blocks;
  aux.resize_variables(nf);
  auto add_scaled = [&](std::size_t target, std::size_t source, double w) {
    if (w == 0.0) return;
    for (const Entry& e : p.F[source]) aux.F[target].push_back({e.block, e.row, e.col, w * e.value});
  };
  for (Index j = 0; j < np; ++j) add_scaled(0, static_cast<std::size_t>(piv[static_cast<std::size_t>(j)] + 1), -alpha(j));
  for (Index jr = 0; jr < nf; ++jr) {
    const auto t = static_cast<std::size_t>(jr + 1);
    add_scaled(t, static_cast<std::size_t>(free[static_cast<std::size_t>(jr)] + 1), 1.0);
    for (Index j = 0; j < np; ++j)
      add_scaled(t, static_cast<std::size_t>(piv[static_cast<std::size_t>(j)] + 1), -Bcoef(j, jr));
  }
  // (a search, not an answer: no restart, re-solve or endgame; at most 60 iterations; the caller's
  // callback, if any, sees its iterations)
  Settings st = settings;
  st.facial_reduction = FacialReduction::Off;
  st.extended_endgame = false;
  st.restart_on_growth = false;
  st.quad_precision_on_failure = false;
  st.rescale_on_failure = false;
  st.max_iter = std::min(settings.max_iter, 60);
  st.verbose = false;
  const Result r = solve(aux, st);
  out.iterations = r.info.iterations;
  out.status = r.status;
  if (r.x.size() != nf || !r.x.allFinite()) return out;
  if (r.status == Status::PrimalInfeasible || r.status == Status::DualInfeasible) return out;
  const Vec y = assemble(r.x);
  if (verify_exposing_vector(p, y).valid) out.y = y;
  return out;
}

std::optional<Vec> find_exposing_vector(const Problem& p, const Settings& settings) {
  Settings st = settings;
  st.callback = nullptr;
  return search_exposing_vector(p, st).y;
}

}  // namespace coevo::sdp
