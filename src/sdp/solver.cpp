// The interior-point SDP solver (include/coevo/sdp/solver.hpp, docs/sdp.md).
//
// Variables (SDPA form): x in R^m, the slack X = sum_i x_i F_i - F_0 - Rp ⪰ 0 (Rp is the primal
// residual of an infeasible iterate), Y ⪰ 0 with rd_i = c_i - <F_i, Y>.
//
// Newton system of the central path X Y = mu I, HKM direction (Helmberg-Rendl-Vanderbei-
// Wolkowicz, Kojima-Shindoh-Hara, Monteiro; the direction CSDP uses):
//   dX = sum_j dx_j F_j + Rp
//   dY = sym( sigma mu X^{-1} - Y - (Y dX + Corr) X^{-1} )        Corr = dY_a dX_a (Mehrotra)
//   M dx = ( <F_i, sigma mu X^{-1} - Y - (Y Rp + Corr) X^{-1}> )_i - rd,
//   M_ij = <F_i, Y F_j X^{-1}>                                     (symmetric positive definite)
// so that <F_i, dY> = rd_i and dX keeps the residual shrinking: Rp <- (1 - alpha_p) Rp.
//
// Schur matrix per dense block, for constraint j against every constraint i with nnz_i <= nnz_j
// (constraints sorted by nnz, as in Fujisawa-Kojima-Nakata 1997):
//   F1: G = Y F_j X^{-1} dense (through the k_j rows/columns F_j touches), M_ij = <F_i, G>;
//   F2: T = F_j X^{-1} on those k_j rows only, each needed G(r,s) = Y(r,:) T(:,s) on demand;
//   F3: from the nonzeros only, with v' = v (off-diagonal) or v/2 (diagonal) entries:
//       M_ij = sum_{(r,s,w) in F_i} sum_{(p,q,v) in F_j} w' v' [Y_rp Xi_qs + Y_rq Xi_ps + Y_sp Xi_qr + Y_sq Xi_pr].
// The kernel with the smallest flop estimate is chosen per (block, j) at setup.
#include "coevo/sdp/solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/dense_ipm.hpp"

namespace coevo::sdp {
namespace {

enum class Kernel { F1, F2, F3, LowRank, Factored };

struct Term {  // one constraint matrix restricted to one dense block
  Index con = 0;  // matrix index: 0 = F_0, i >= 1 = F_i
  std::vector<int> r, s;
  std::vector<double> v;   // entry value
  std::vector<double> vh;  // v/2 on the diagonal, v off it
  std::vector<int> idx;    // distinct row/column indices touched, ascending
  Mat fsub;                // the matrix restricted to idx x idx
  Mat U;                   // eigenvectors of fsub with nonzero eigenvalue (idx.size() x rank)
  Vec lam;                 // those eigenvalues: F = sum_t lam_t u_t u_t' (u_t = U(:,t) on idx)
  Index col0 = 0;          // first column of this term's vectors in DenseBlock::W / Z
  bool lowrank_ok = false; // factors exist for this term and every term after it
  std::vector<FactorTerm> ft;  // Problem::factors of this block: F = sum w (v_a v_b' + v_b v_a') / 2
  Kernel kernel = Kernel::F3;
  Kernel classic = Kernel::F3;  // the best of F1/F2/F3 (fallback when the fast kernels' M fails)
  double cost = 0.0;       // flop estimate of `kernel` for this term's Schur pairs
  [[nodiscard]] Index rank() const { return lam.size(); }
  [[nodiscard]] Index nnz() const { return static_cast<Index>(v.size()); }
};

struct DenseBlock {
  Index n = 0;
  std::vector<Term> terms;  // F_1..F_m present here, sorted by nnz descending
  Term f0;
  Mat W, Z;  // LowRank kernel workspace: columns Y u_t and X^{-1} u_t of the terms using it
  bool factored = false;  // Problem::factors describe every F_i here (checked at setup)
  SpMat V;                // their pool of vectors (n x r)
  Mat WV, GY, GX;         // Y V (or X^{-1} V), V'YV, V'X^{-1}V
};

struct LpBlock {
  Index n = 0;
  std::vector<std::vector<std::pair<int, double>>> at;  // per position: (i - 1, (F_i)_kk)
  Vec f0;
};

double sq(double a) { return a * a; }

// F1 for one constraint j = terms[a]: M_ij += <F_i, G> (G = Y F_j X^{-1}) for every term i >= a,
// accumulated in the scalar type of Mout.
template <class MatG, class MatT>
void add_f1_column(const std::vector<Term>& terms, std::size_t a, const MatG& G, MatT& Mout) {
  using S = typename MatT::Scalar;
  const Index cj = terms[a].con - 1;
  for (std::size_t b = a; b < terms.size(); ++b) {
    const Term& ti = terms[b];
    S acc = 0;
    for (std::size_t e = 0; e < ti.v.size(); ++e)
      acc += static_cast<S>(ti.vh[e]) * (G(ti.r[e], ti.s[e]) + G(ti.s[e], ti.r[e]));
    const Index ci = ti.con - 1;
    Mout(std::max(ci, cj), std::min(ci, cj)) += acc;
  }
}

// Cholesky of Ms (lower triangle); on failure shift the diagonal by delta (1 + max_i |M_ii|),
// delta = first, first * 100, ... <= last (each try counted in `shifts`).
template <class MatT>
bool factor_shifted(const MatT& Ms, Eigen::LLT<MatT>& llt, typename MatT::Scalar first,
                    typename MatT::Scalar last, int& shifts) {
  using S = typename MatT::Scalar;
  llt.compute(Ms);
  if (llt.info() == Eigen::Success) return true;
  const S dmax = Ms.diagonal().cwiseAbs().maxCoeff();
  for (S delta = first; delta <= last; delta *= 100) {
    MatT Mr = Ms;
    Mr.diagonal().array() += delta * (1 + dmax);
    ++shifts;
    llt.compute(Mr);
    if (llt.info() == Eigen::Success) return true;
  }
  return false;
}

// LP block: M_ij += sum_k (F_i)_kk (F_j)_kk Y_k / X_k over the positions k the two share (lower
// triangle), in the scalar type of Mout (double, or long double for the extended Schur matrix).
template <class MatT>
void add_lp_schur(const LpBlock& L, const Mat& Yb, const Mat& Xi, MatT& Mout) {
  using S = typename MatT::Scalar;
  for (std::size_t q = 0; q < L.at.size(); ++q) {
    const S d = static_cast<S>(Yb(static_cast<Index>(q), 0)) * static_cast<S>(Xi(static_cast<Index>(q), 0));
    const auto& list = L.at[q];
    for (std::size_t a = 0; a < list.size(); ++a)
      for (std::size_t b = 0; b <= a; ++b) {
        const int i = std::max(list[a].first, list[b].first);
        const int j = std::min(list[a].first, list[b].first);
        Mout(i, j) += static_cast<S>(list[a].second) * list[b].second * d;
      }
  }
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

}  // namespace

struct Solver::Impl {
  // ---- data (setup) ----
  Index m = 0;
  Index ntot = 0;
  std::vector<BlockSpec> spec;
  std::vector<int> where;  // block k -> index into dense or lp
  std::vector<DenseBlock> dense;
  std::vector<LpBlock> lp;
  Vec c;
  double norm_c = 0.0, norm_F0 = 0.0, max_norm_F = 0.0;

  // ---- iterates and workspace (sized at setup) ----
  Vec x, dx, dxa, rd, rhs, Aty, err;
  double refine_tol = 0.0;  // absolute size of <F_i,dY> - rd worth a refinement step
  double last_refine_error = 0.0;  // ||<F_i,dY> - rd|| after the last direction's refinement
  BlockMatrix X, Y, Xinv, Rp, dX, dY, dXa, dYa, tmp, tmp2;
  std::vector<Eigen::LLT<Mat>> lltX, lltY;
  Mat M;
  Eigen::LLT<Mat> lltM;
  // Extended precision (long double) Schur matrix, switched on for the rest of the solve once the
  // double one is too inaccurate to keep <F_i, dY> = rd_i (see schur_extended()).
  using MatE = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using VecE = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  bool extended = false;
  bool extended_failed = false;  // tried once and it did not reduce the error: not again
  int extended_since = -1;  // iteration at which `extended` was switched on
  MatE ME;
  Eigen::LLT<MatE> lltME;
  Vec solve_schur(const Vec& r) const {
    if (!extended) return lltM.solve(r);
    return lltME.solve(r.cast<long double>()).cast<double>();
  }
  Eigen::SelfAdjointEigenSolver<Mat> eig;
  int regularisations = 0;

  void build(const Problem& p);
  void attach_factors(const Problem& p);
  void apply_A(const Vec& y, BlockMatrix& out) const;          // out = sum y_i F_i
  void adjoint(const BlockMatrix& G, Vec& out) const;          // out_i = <F_i, sym(G)>
  double f0_dot(const BlockMatrix& G) const;                   // <F_0, G>
  void schur();
  void schur_extended();
  bool factor_schur_extended();
  SchurKernel forced = SchurKernel::Auto;
  bool classic_only = false;  // set when M from the LowRank/Factored kernels failed to factor
  Kernel kernel_of(const Term& t) const {
    if (classic_only && forced == SchurKernel::Auto) return t.classic;
    switch (forced) {
      case SchurKernel::Dense: return Kernel::F1;
      case SchurKernel::Mixed: return Kernel::F2;
      case SchurKernel::Sparse: return Kernel::F3;
      case SchurKernel::LowRank: return t.lowrank_ok ? Kernel::LowRank : Kernel::F3;
      case SchurKernel::Factored: return t.kernel == Kernel::Factored || !t.ft.empty() ? Kernel::Factored : Kernel::F3;
      default: return t.kernel;  // the cheapest by the setup estimate (t.classic: of F1/F2/F3)
    }
  }
  bool factor_schur();
  [[nodiscard]] bool fast_kernels_in_use() const {
    for (const auto& D : dense)
      for (const auto& t : D.terms)
        if (kernel_of(t) == Kernel::LowRank || kernel_of(t) == Kernel::Factored) return true;
    return false;
  }
  void direction(double sigma_mu, bool corrector, Vec& dxo, BlockMatrix& dXo, BlockMatrix& dYo);
  double max_step(const std::vector<Eigen::LLT<Mat>>& llt, const BlockMatrix& V,
                  const BlockMatrix& dV);
  bool factor_iterates();
  void build_gram();
  bool project_dual();
  double polish_primal_certificate(BlockMatrix& Yc);
  // Flops of one extended Schur matrix (F1 for every constraint: k_j^2 n + 2 k_j n^2 per block);
  // generic long double code runs at ~0.1 GFlop/s, so it is used only up to kExtendedFlops
  // (control3: 1e7, i.e. ~0.1 s; arch0: 6e7 and the m = 1276 bounded-real LMIs: ~6e8 are excluded).
  // Raised from 3e7 to 1.5e8 (issue 17 item 4): control-type LMIs with blocks of 40 (control4's
  // size, 4e7) and 50 (control5, 1.2e8) end AlmostSolved in double, as control3 did, and some of
  // them end optimal with 1-4 extended iterations (docs/sdp.md). Above kExtendedCheapFlops (the old cap) the
  // extended matrix is kept for at most kExtendedCostlyIterations iterations (see run()).
  static constexpr double kExtendedFlops = 1.5e8;
  static constexpr double kExtendedCheapFlops = 3e7;
  static constexpr int kExtendedCostlyIterations = 4;
  // Away from the endgame (the direction failing at a large gap, see run()) the extended matrix is
  // taken only when it is cheap: its build plus its long double Cholesky (m^3 / 3) <= 3e6 flops,
  // ~0.03 s per iteration (hinf2: 2e4; the m = 275 S-procedure LMIs of the certificate tests,
  // 9e6, are left in double: there it tripled the solve time for no change in the answer).
  static constexpr double kExtendedEarlyFlops = 3e6;
  [[nodiscard]] double extended_build_flops() const {
    double f = 0.0;
    for (const auto& D : dense)
      for (const auto& t : D.terms) {
        const auto k = static_cast<double>(t.idx.size());
        const auto nn = static_cast<double>(D.n);
        f += k * k * nn + 2.0 * k * nn * nn;
      }
    return f;
  }
  [[nodiscard]] double extended_flops() const {
    const auto mm = static_cast<double>(m);
    return extended_build_flops() + mm * mm * mm / 3.0;
  }
  [[nodiscard]] bool extended_affordable() const { return extended_build_flops() <= kExtendedFlops; }
  void run(const Settings& st, Result& res);  // the method from the default start
  // Initial point X0 = start_X * 10 beta I, Y0 = start_Y * 10 alpha I (1 = CSDP's start; the
  // restart of Solver::solve() raises them, see there). After run(): how far the returned iterate
  // outgrew that start, lambda_max(X) / lambda(X0) and lambda_max(Y) / lambda(Y0) over all blocks.
  double start_X = 1.0, start_Y = 1.0;
  double growth_X = 0.0, growth_Y = 0.0;
  // Number given to the first iterate of run() in the log and the callback: a later run of the
  // same solve() continues the numbering of the earlier ones.
  int first_iteration = 0;
  Problem original;                           // kept for the rescaling fallback
  Eigen::LLT<Mat> lltG;  // Gram matrix G_ij = <F_i, F_j> (for the dual projection)
  bool gram_built = false, gram_ok = false;
};

// ----------------------------------------------------------------------------------------------
// setup

void Solver::Impl::build(const Problem& p) {
  m = p.num_variables();
  spec = p.blocks;
  ntot = p.total_dimension();
  c = p.c;
  norm_c = c.norm();
  where.assign(spec.size(), -1);
  dense.clear();
  lp.clear();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Dense) {
      where[k] = static_cast<int>(dense.size());
      dense.push_back({});
      dense.back().n = spec[k].size;
    } else {
      where[k] = static_cast<int>(lp.size());
      lp.push_back({});
      lp.back().n = spec[k].size;
      lp.back().at.resize(static_cast<std::size_t>(spec[k].size));
      lp.back().f0 = Vec::Zero(spec[k].size);
    }
  }
  // merge duplicates, drop zeros: (matrix, block, row, col) -> value
  std::vector<double> fnorm2(static_cast<std::size_t>(m + 1), 0.0);
  for (std::size_t i = 0; i < p.F.size(); ++i) {
    std::map<std::tuple<Index, Index, Index>, double> acc;
    for (const auto& e : p.F[i]) acc[{e.block, e.row, e.col}] += e.value;
    std::map<Index, Term> terms;  // per dense block
    for (const auto& [key, val] : acc) {
      if (val == 0.0) continue;
      const auto [blk, r, s] = key;
      fnorm2[i] += (r == s ? 1.0 : 2.0) * val * val;
      const auto kk = static_cast<std::size_t>(blk);
      if (spec[kk].kind == BlockKind::Diagonal) {
        auto& L = lp[static_cast<std::size_t>(where[kk])];
        if (i == 0)
          L.f0(r) = val;
        else
          L.at[static_cast<std::size_t>(r)].push_back({static_cast<int>(i) - 1, val});
      } else {
        auto& t = terms[blk];
        t.con = static_cast<Index>(i);
        t.r.push_back(static_cast<int>(r));
        t.s.push_back(static_cast<int>(s));
        t.v.push_back(val);
        t.vh.push_back(r == s ? 0.5 * val : val);
      }
    }
    for (auto& [blk, t] : terms) {
      std::vector<int> idx(t.r);
      idx.insert(idx.end(), t.s.begin(), t.s.end());
      std::sort(idx.begin(), idx.end());
      idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
      t.idx = idx;
      const auto k = static_cast<Index>(idx.size());
      t.fsub = Mat::Zero(k, k);
      for (std::size_t e = 0; e < t.v.size(); ++e) {
        const auto a = std::lower_bound(idx.begin(), idx.end(), t.r[e]) - idx.begin();
        const auto b = std::lower_bound(idx.begin(), idx.end(), t.s[e]) - idx.begin();
        t.fsub(a, b) = t.v[e];
        t.fsub(b, a) = t.v[e];
      }
      auto& D = dense[static_cast<std::size_t>(where[static_cast<std::size_t>(blk)])];
      if (i == 0)
        D.f0 = std::move(t);
      else
        D.terms.push_back(std::move(t));
    }
  }
  norm_F0 = std::sqrt(fnorm2[0]);
  max_norm_F = 0.0;
  for (Index i = 1; i <= m; ++i) max_norm_F = std::max(max_norm_F, std::sqrt(fnorm2[static_cast<std::size_t>(i)]));

  attach_factors(p);

  // Kernel choice per (block, j) by flop estimate.
  Eigen::SelfAdjointEigenSolver<Mat> es;
  for (auto& D : dense) {
    std::stable_sort(D.terms.begin(), D.terms.end(),
                     [](const Term& a, const Term& b) { return a.nnz() > b.nnz(); });
    double tail = 0.0, tail_k = 0.0, tail_kr = 0.0;
    bool tail_factored = true;  // every term after this one has its eigen-factors
    const double n = static_cast<double>(D.n);
    Index lr_cols = 0;
    for (auto it = D.terms.rbegin(); it != D.terms.rend(); ++it) {
      tail += static_cast<double>(it->nnz());
      const double k = static_cast<double>(it->idx.size());
      const double c1 = 2 * k * k * n + 2 * k * n * n + 2 * tail;
      const double c2 = 2 * k * k * n + 4 * k * tail;
      const double c3 = 10 * static_cast<double>(it->nnz()) * tail;
      double best = std::min({c1, c2, c3});
      it->kernel = (c3 <= c1 && c3 <= c2) ? Kernel::F3 : (c2 <= c1 ? Kernel::F2 : Kernel::F1);
      it->classic = it->kernel;
      // LowRank: F_j = sum_t lam_t u_t u_t' from the eigenvectors of its k x k support; the
      // factorisation (~9 k^3 flops, once) is only worth it when it costs less than a Schur pass.
      const bool factor = !D.factored && k <= 96 && 9 * k * k * k <= best + 2 * tail;
      if (factor) {
        es.compute(it->fsub);
        const Vec& ev = es.eigenvalues();
        const double big = ev.cwiseAbs().maxCoeff();
        std::vector<Index> keep;
        for (Index t = 0; t < ev.size(); ++t)
          if (std::abs(ev(t)) > 1e-13 * big) keep.push_back(t);
        it->lam.resize(static_cast<Index>(keep.size()));
        it->U.resize(it->fsub.rows(), static_cast<Index>(keep.size()));
        for (std::size_t t = 0; t < keep.size(); ++t) {
          it->lam(static_cast<Index>(t)) = ev(keep[t]);
          it->U.col(static_cast<Index>(t)) = es.eigenvectors().col(keep[t]);
        }
        const double r = static_cast<double>(it->rank());
        tail_k += k;
        tail_kr += k * r;
        // Y u_t and X^{-1} u_t (4 n k r), then per pair (i after j): r_j (2 k_i + 4 k_i r_i)
        const double c4 = 4 * n * k * r + r * (2 * tail_k + 4 * tail_kr);
        if (tail_factored) {  // eligible: every pair (i after j) can use the factors
          it->lowrank_ok = true;
          it->col0 = lr_cols;
          lr_cols += it->rank();
          if (c4 < best) {
            it->kernel = Kernel::LowRank;
            best = c4;
          }
        }
      } else {
        tail_factored = false;
      }
      it->cost = best;
    }
    D.W.resize(D.n, lr_cols);
    D.Z.resize(D.n, lr_cols);
    if (D.factored) {
      // Factored: Y V, V'YV, V'X^{-1}V once (~4 n nnz(V) + 2 r nnz(V)), then ~12 T_i T_j per pair.
      double tail_t = 0.0;
      for (auto it = D.terms.rbegin(); it != D.terms.rend(); ++it) {
        const double T = static_cast<double>(it->ft.size());
        tail_t += T;
        if (12.0 * T * tail_t < it->cost) it->kernel = Kernel::Factored;
      }
      D.WV.resize(D.n, D.V.cols());
      D.GY.resize(D.V.cols(), D.V.cols());
      D.GX.resize(D.V.cols(), D.V.cols());
    }
  }

  // workspace
  x = Vec::Zero(m);
  dx = dxa = rd = rhs = Aty = err = Vec::Zero(m);
  for (BlockMatrix* B : {&X, &Y, &Xinv, &Rp, &dX, &dY, &dXa, &dYa, &tmp, &tmp2})
    *B = BlockMatrix::zeros(spec);
  // default-construct in place: copying a fresh Eigen::LLT reads its uninitialised m_info
  lltX.clear();
  lltX.resize(spec.size());
  lltY.clear();
  lltY.resize(spec.size());
  M = Mat::Zero(m, m);
}

// Problem::factors: check that every described block's F_i are reproduced by their terms (else
// invalid_input: a wrong description would silently give a wrong Schur matrix), then keep them.
void Solver::Impl::attach_factors(const Problem& p) {
  for (std::size_t f = 0; f < p.factors.size(); ++f) {
    const BlockFactors& bf = p.factors[f];
    DenseBlock& D = dense[static_cast<std::size_t>(where[static_cast<std::size_t>(bf.block)])];
    std::vector<int> pos(static_cast<std::size_t>(m + 1), -1);  // matrix index -> D.terms slot
    for (std::size_t a = 0; a < D.terms.size(); ++a) pos[static_cast<std::size_t>(D.terms[a].con)] = static_cast<int>(a);
    SpMat V = bf.V;
    V.makeCompressed();
    std::map<std::pair<int, int>, double> ex;
    for (Index i = 1; i <= m; ++i) {
      const auto& list = bf.terms[static_cast<std::size_t>(i)];
      ex.clear();
      for (const FactorTerm& t : list)
        for (SpMat::InnerIterator ia(V, static_cast<int>(t.a)); ia; ++ia)
          for (SpMat::InnerIterator ib(V, static_cast<int>(t.b)); ib; ++ib) {
            const int r = static_cast<int>(std::min(ia.row(), ib.row()));
            const int c2 = static_cast<int>(std::max(ia.row(), ib.row()));
            ex[{r, c2}] += (r == c2 ? t.weight : 0.5 * t.weight) * ia.value() * ib.value();
          }
      const int slot = pos[static_cast<std::size_t>(i)];
      double big = 0.0;
      for (const auto& [rc, d] : ex) big = std::max(big, std::abs(d));
      if (slot >= 0) {
        const Term& t = D.terms[static_cast<std::size_t>(slot)];
        for (std::size_t e = 0; e < t.v.size(); ++e) {
          big = std::max(big, std::abs(t.v[e]));
          ex[{t.r[e], t.s[e]}] -= t.v[e];
        }
      }
      for (const auto& [rc, d] : ex)
        if (std::abs(d) > 1e-9 * big)
          throw invalid_input("sdp::Solver::setup: factors[" + std::to_string(f) + "] do not reproduce F_" +
                              std::to_string(i) + " on block " + std::to_string(bf.block) + " at (" +
                              std::to_string(rc.first) + ", " + std::to_string(rc.second) + "): difference " +
                              fmt("%.3e", d));
      if (slot >= 0) D.terms[static_cast<std::size_t>(slot)].ft = list;
    }
    D.factored = true;
    D.V = std::move(V);
  }
}

// ----------------------------------------------------------------------------------------------
// operators

void Solver::Impl::apply_A(const Vec& y, BlockMatrix& out) const {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    Mat& B = out.blocks[k];
    B.setZero();
    if (spec[k].kind == BlockKind::Dense) {
      for (const Term& t : dense[static_cast<std::size_t>(where[k])].terms) {
        const double w = y(t.con - 1);
        if (w == 0.0) continue;
        for (std::size_t e = 0; e < t.v.size(); ++e) {
          B(t.r[e], t.s[e]) += w * t.v[e];
          if (t.r[e] != t.s[e]) B(t.s[e], t.r[e]) += w * t.v[e];
        }
      }
    } else {
      const auto& L = lp[static_cast<std::size_t>(where[k])];
      for (std::size_t q = 0; q < L.at.size(); ++q)
        for (const auto& [i, v] : L.at[q]) B(static_cast<Index>(q), 0) += y(i) * v;
    }
  }
}

void Solver::Impl::adjoint(const BlockMatrix& G, Vec& out) const {
  out.setZero();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& B = G.blocks[k];
    if (spec[k].kind == BlockKind::Dense) {
      for (const Term& t : dense[static_cast<std::size_t>(where[k])].terms) {
        double s = 0.0;
        for (std::size_t e = 0; e < t.v.size(); ++e) s += t.vh[e] * (B(t.r[e], t.s[e]) + B(t.s[e], t.r[e]));
        out(t.con - 1) += s;
      }
    } else {
      const auto& L = lp[static_cast<std::size_t>(where[k])];
      for (std::size_t q = 0; q < L.at.size(); ++q)
        for (const auto& [i, v] : L.at[q]) out(i) += v * B(static_cast<Index>(q), 0);
    }
  }
}

double Solver::Impl::f0_dot(const BlockMatrix& G) const {
  double s = 0.0;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& B = G.blocks[k];
    if (spec[k].kind == BlockKind::Dense) {
      const Term& t = dense[static_cast<std::size_t>(where[k])].f0;
      for (std::size_t e = 0; e < t.v.size(); ++e) s += t.vh[e] * (B(t.r[e], t.s[e]) + B(t.s[e], t.r[e]));
    } else {
      s += lp[static_cast<std::size_t>(where[k])].f0.dot(B.col(0));
    }
  }
  return s;
}

// M_ij = <F_i, Y F_j X^{-1}> (lower triangle), see the kernels in the file comment.
void Solver::Impl::schur() {
  M.setZero();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& Yb = Y.blocks[k];
    const Mat& Xi = Xinv.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      add_lp_schur(lp[static_cast<std::size_t>(where[k])], Yb, Xi, M);
      continue;
    }
    DenseBlock& D = dense[static_cast<std::size_t>(where[k])];
    const Index n = D.n;
    Mat Yg, Tm, G;
    if (D.factored) {
      bool used = false;
      for (const Term& t : D.terms) used = used || kernel_of(t) == Kernel::Factored;
      if (used) {
        D.WV.noalias() = Yb * D.V;
        D.GY.noalias() = D.V.transpose() * D.WV;
        D.WV.noalias() = Xi * D.V;
        D.GX.noalias() = D.V.transpose() * D.WV;
      }
    }
    for (std::size_t a = 0; a < D.terms.size(); ++a) {
      const Term& tj = D.terms[a];
      const Index cj = tj.con - 1;
      const Kernel kern = kernel_of(tj);
      if (kern == Kernel::Factored) {
        // <sym(g,h), Y sym(p,q) X^{-1}> = (GY_hp GX_qg + GY_hq GX_pg + GY_gp GX_qh + GY_gq GX_ph) / 4
        const Index r = D.GY.rows();
        const double* gy = D.GY.data();
        const double* gx = D.GX.data();
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          double acc = 0.0;
          for (const FactorTerm& s : tj.ft) {
            const double* yp = gy + s.a * r;  // column p of GY (= row p)
            const double* yq = gy + s.b * r;
            const double* xp = gx + s.a * r;
            const double* xq = gx + s.b * r;
            double part = 0.0;
            for (const FactorTerm& t : ti.ft)
              part += t.weight * (yp[t.b] * xq[t.a] + yq[t.b] * xp[t.a] + yp[t.a] * xq[t.b] + yq[t.a] * xp[t.b]);
            acc += s.weight * part;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += 0.25 * acc;
        }
        continue;
      }
      if (kern == Kernel::LowRank) {
        // M_ij = sum_{t in i, s in j} lam_t mu_s (u_t' Y v_s) (u_t' X^{-1} v_s)
        const auto kj = static_cast<Index>(tj.idx.size());
        for (Index s = 0; s < tj.rank(); ++s) {
          auto w = D.W.col(tj.col0 + s);
          auto z = D.Z.col(tj.col0 + s);
          w.setZero();
          z.setZero();
          for (Index e = 0; e < kj; ++e) {
            const double u = tj.U(e, s);
            w += u * Yb.col(tj.idx[static_cast<std::size_t>(e)]);
            z += u * Xi.col(tj.idx[static_cast<std::size_t>(e)]);
          }
        }
        double gy[128], gz[128];  // k_i <= 96 for every factored term
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          const auto ki = static_cast<Index>(ti.idx.size());
          const int* ix = ti.idx.data();
          double acc = 0.0;
          for (Index s = 0; s < tj.rank(); ++s) {
            const double* w = D.W.col(tj.col0 + s).data();
            const double* z = D.Z.col(tj.col0 + s).data();
            for (Index e = 0; e < ki; ++e) {
              gy[e] = w[ix[e]];
              gz[e] = z[ix[e]];
            }
            double row = 0.0;
            for (Index t = 0; t < ti.rank(); ++t) {
              const double* u = ti.U.col(t).data();
              double py = 0.0, pz = 0.0;
              for (Index e = 0; e < ki; ++e) {
                py += u[e] * gy[e];
                pz += u[e] * gz[e];
              }
              row += ti.lam(t) * py * pz;
            }
            acc += tj.lam(s) * row;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += acc;
        }
        continue;
      }
      if (kern == Kernel::F3) {
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          double s = 0.0;
          for (std::size_t e = 0; e < ti.v.size(); ++e) {
            const int r = ti.r[e], q2 = ti.s[e];
            double se = 0.0;
            for (std::size_t f = 0; f < tj.v.size(); ++f) {
              const int p = tj.r[f], q = tj.s[f];
              se += tj.vh[f] * (Yb(r, p) * Xi(q, q2) + Yb(r, q) * Xi(p, q2) + Yb(q2, p) * Xi(q, r) +
                                Yb(q2, q) * Xi(p, r));
            }
            s += ti.vh[e] * se;
          }
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += s;
        }
        continue;
      }
      const auto kk = static_cast<Index>(tj.idx.size());
      Yg.resize(kk, n);
      Mat Xg(kk, n);
      for (Index t = 0; t < kk; ++t) {
        Yg.row(t) = Yb.row(tj.idx[static_cast<std::size_t>(t)]);
        Xg.row(t) = Xi.row(tj.idx[static_cast<std::size_t>(t)]);
      }
      Tm.noalias() = tj.fsub * Xg;  // rows idx of F_j X^{-1}
      if (kern == Kernel::F1) {
        G.noalias() = Yg.transpose() * Tm;  // Y F_j X^{-1}
        add_f1_column(D.terms, a, G, M);
      } else {
        for (std::size_t b = a; b < D.terms.size(); ++b) {
          const Term& ti = D.terms[b];
          double s = 0.0;
          for (std::size_t e = 0; e < ti.v.size(); ++e)
            s += ti.vh[e] * (Yg.col(ti.r[e]).dot(Tm.col(ti.s[e])) + Yg.col(ti.s[e]).dot(Tm.col(ti.r[e])));
          const Index ci = ti.con - 1;
          M(std::max(ci, cj), std::min(ci, cj)) += s;
        }
      }
    }
  }
}

// Dense Cholesky of M. Remedy on loss of definiteness (rounding near the optimum, or linearly
// dependent F_i): shift the diagonal by delta * (1 + max_i M_ii), delta = 1e-14, 1e-12, ..., 1e-6.
bool Solver::Impl::factor_schur() { return m == 0 || factor_shifted(M, lltM, 1e-14, 1e-6, regularisations); }

// M_ij = <F_i, Y F_j X^{-1}> in long double (64-bit mantissa: ~3 more digits than double), with
// the F1 formula for every pair. Near the optimum of a degenerate problem (control2/3) the double
// M has entries ~1/mu and rcond ~ 1e-16..1e-18: its rounding error (~eps max M_ii |dx|) makes
// <F_i, dY> - rd as large as rd itself and iterative refinement against the true residual cannot
// converge with a double factor. The extended matrix and factor are exact to ~1e-19 max M_ii for
// the same Y and X^{-1} that form dY, so the refinement in direction() converges again.
void Solver::Impl::schur_extended() {
  ME.setZero(m, m);
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& Yb = Y.blocks[k];
    const Mat& Xi = Xinv.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      add_lp_schur(lp[static_cast<std::size_t>(where[k])], Yb, Xi, ME);
      continue;
    }
    const DenseBlock& D = dense[static_cast<std::size_t>(where[k])];
    const Index n = D.n;
    const MatE Ye = Yb.cast<long double>();
    const MatE Xe = Xi.cast<long double>();
    MatE Yg, Tm, G;
    for (std::size_t a = 0; a < D.terms.size(); ++a) {
      const Term& tj = D.terms[a];
      const auto kk = static_cast<Index>(tj.idx.size());
      Yg.resize(kk, n);
      MatE Xg(kk, n);
      for (Index t = 0; t < kk; ++t) {
        Yg.row(t) = Ye.row(tj.idx[static_cast<std::size_t>(t)]);
        Xg.row(t) = Xe.row(tj.idx[static_cast<std::size_t>(t)]);
      }
      Tm.noalias() = tj.fsub.cast<long double>() * Xg;
      G.noalias() = Yg.transpose() * Tm;  // Y F_j X^{-1}
      add_f1_column(D.terms, a, G, ME);
    }
  }
}

// The same remedy in long double, from delta = 1e-18 (6 shifts up to 1e-8).
bool Solver::Impl::factor_schur_extended() {
  return m == 0 || factor_shifted(ME, lltME, 1e-18L, 1e-8L, regularisations);
}

// HKM direction for target sigma_mu; with corrector, the Mehrotra term dY_a dX_a is included.
void Solver::Impl::direction(double sigma_mu, bool corrector, Vec& dxo, BlockMatrix& dXo,
                             BlockMatrix& dYo) {
  // G = sigma mu X^{-1} - Y - (Y Rp + Corr) X^{-1}
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& Yb = Y.blocks[k];
    const Mat& Xi = Xinv.blocks[k];
    Mat& G = tmp.blocks[k];
    if (spec[k].kind == BlockKind::Dense) {
      Mat& T = tmp2.blocks[k];
      T.noalias() = Yb * Rp.blocks[k];
      if (corrector) T.noalias() += dYa.blocks[k] * dXa.blocks[k];
      G = sigma_mu * Xi - Yb;
      G.noalias() -= T * Xi;
    } else {
      G = sigma_mu * Xi - Yb;
      G.array() -= Yb.array() * Rp.blocks[k].array() * Xi.array();
      if (corrector) G.array() -= dYa.blocks[k].array() * dXa.blocks[k].array() * Xi.array();
    }
  }
  adjoint(tmp, rhs);
  rhs -= rd;
  dxo = m > 0 ? solve_schur(rhs) : Vec();
  // Two steps of iterative refinement against the unshifted M (its lower triangle): the Schur
  // matrix is ill-conditioned near the optimum and <F_i, dY> = rd_i relies on this solve.
  for (int ref = 0; ref < 2 && m > 0; ++ref) {
    if (extended) {
      const VecE de = dxo.cast<long double>();
      VecE r = rhs.cast<long double>();
      r.noalias() -= ME.selfadjointView<Eigen::Lower>() * de;
      dxo = (de + lltME.solve(r)).cast<double>();
    } else {
      Vec r = rhs;
      r.noalias() -= M.selfadjointView<Eigen::Lower>() * dxo;
      dxo += lltM.solve(r);
    }
  }
  // dX = sum dx_j F_j + Rp ; dY = sym(sigma mu X^{-1} - Y - (Y dX + Corr) X^{-1})
  const auto form = [&] {
    apply_A(dxo, dXo);
    for (std::size_t k = 0; k < spec.size(); ++k) {
      dXo.blocks[k] += Rp.blocks[k];
      const Mat& Yb = Y.blocks[k];
      const Mat& Xi = Xinv.blocks[k];
      Mat& D = dYo.blocks[k];
      if (spec[k].kind == BlockKind::Dense) {
        Mat& T = tmp2.blocks[k];
        T.noalias() = Yb * dXo.blocks[k];
        if (corrector) T.noalias() += dYa.blocks[k] * dXa.blocks[k];
        Mat& G = tmp.blocks[k];
        G = sigma_mu * Xi - Yb;
        G.noalias() -= T * Xi;
        D = 0.5 * (G + G.transpose());
      } else {
        D = sigma_mu * Xi - Yb;
        D.array() -= Yb.array() * dXo.blocks[k].array() * Xi.array();
        if (corrector) D.array() -= dYa.blocks[k].array() * dXa.blocks[k].array() * Xi.array();
      }
    }
  };
  form();
  // Refinement on the whole system: rounding in forming M and dY can leave
  // e = (<F_i, dY>)_i - rd well above the tolerance near the optimum; since d<F_i, dY>/d dx = -M,
  // dx += M^{-1} e removes it (at most twice, only when e is significant).
  // Incremental correction: dx += ddx, dX += A^T ddx, dY -= sym(Y (A^T ddx) X^{-1}). Recomputing
  // dY from the corrected dx would repeat the rounding of (Y dX) X^{-1} (~eps |Y| |dX| |X^{-1}|,
  // as large as <F_i, dY> - rd itself near the optimum); the correction alone rounds at
  // ~eps |Y| |A^T ddx| |X^{-1}| and shrinks with ddx. A correction is kept only if it reduces
  // ||e|| (on an ill-posed problem such as gpp100 the solve with M can make it grow).
  last_refine_error = 0.0;
  if (m == 0) return;
  adjoint(dYo, err);
  err -= rd;
  last_refine_error = err.norm();
  Vec corr(m);
  for (int ref = 0; ref < (extended ? 3 : 2) && last_refine_error > refine_tol; ++ref) {
    const Vec ddx = solve_schur(err);
    apply_A(ddx, tmp);
    for (std::size_t k = 0; k < spec.size(); ++k) {
      Mat& C = tmp2.blocks[k];
      if (spec[k].kind == BlockKind::Dense) {
        C.noalias() = Y.blocks[k] * tmp.blocks[k] * Xinv.blocks[k];
        C = 0.5 * (C + C.transpose()).eval();
      } else {
        C = Y.blocks[k].array() * tmp.blocks[k].array() * Xinv.blocks[k].array();
      }
    }
    adjoint(tmp2, corr);  // e after the correction: e - A(C), A linear
    const Vec e_new = err - corr;
    const double e_norm = e_new.norm();
    // Keep it only if it reduces ||e|| and does not reshape the direction: a correction larger than
    // dY/10 comes from the near-null space of M (ill-posed gpp100) and costs the step length.
    // (A correction below 1e-6 ||Y|| is kept regardless: in the endgame dY itself is that small.)
    double c2 = 0.0, d2 = 0.0, y2 = 0.0;
    for (std::size_t k = 0; k < spec.size(); ++k) {
      c2 += tmp2.blocks[k].squaredNorm();
      d2 += dYo.blocks[k].squaredNorm();
      y2 += Y.blocks[k].squaredNorm();
    }
    if (!(e_norm < last_refine_error) || (c2 > 0.01 * d2 && c2 > 1e-12 * y2)) break;
    dxo += ddx;
    for (std::size_t k = 0; k < spec.size(); ++k) {
      dXo.blocks[k] += tmp.blocks[k];
      dYo.blocks[k] -= tmp2.blocks[k];
    }
    err = e_new;
    last_refine_error = e_norm;
  }
}

// Largest alpha with V + alpha dV ⪰ 0 (infinity if none): -1 / lambda_min(L^{-1} dV L^{-T}).
double Solver::Impl::max_step(const std::vector<Eigen::LLT<Mat>>& llt, const BlockMatrix& V,
                              const BlockMatrix& dV) {
  double alpha = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < spec.size(); ++k) {
    const Mat& d = dV.blocks[k];
    if (spec[k].kind == BlockKind::Diagonal) {
      const Mat& v = V.blocks[k];
      for (Index q = 0; q < d.rows(); ++q)
        if (d(q, 0) < 0.0) alpha = std::min(alpha, -v(q, 0) / d(q, 0));
      continue;
    }
    Mat W = d;
    llt[k].matrixL().solveInPlace(W);
    W.transposeInPlace();
    llt[k].matrixL().solveInPlace(W);
    eig.compute(W, Eigen::EigenvaluesOnly);
    const double lmin = eig.eigenvalues()(0);
    if (lmin < 0.0) alpha = std::min(alpha, -1.0 / lmin);
  }
  return alpha;
}

bool Solver::Impl::factor_iterates() {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      if ((X.blocks[k].array() <= 0.0).any() || (Y.blocks[k].array() <= 0.0).any()) return false;
      Xinv.blocks[k] = X.blocks[k].cwiseInverse();
      continue;
    }
    lltX[k].compute(X.blocks[k]);
    lltY[k].compute(Y.blocks[k]);
    if (lltX[k].info() != Eigen::Success || lltY[k].info() != Eigen::Success) return false;
    Xinv.blocks[k].setIdentity();
    lltX[k].solveInPlace(Xinv.blocks[k]);
    Xinv.blocks[k] = 0.5 * (Xinv.blocks[k] + Xinv.blocks[k].transpose()).eval();
  }
  return true;
}

// G_ij = <F_i, F_j>: the Schur kernels with Y = X^{-1} = I.
void Solver::Impl::build_gram() {
  gram_built = true;
  if (m == 0) return;
  BlockMatrix saveY = Y, saveXi = Xinv;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Dense) {
      Y.blocks[k].setIdentity();
      Xinv.blocks[k].setIdentity();
    } else {
      Y.blocks[k].setOnes();
      Xinv.blocks[k].setOnes();
    }
  }
  schur();
  lltG.compute(M);
  gram_ok = lltG.info() == Eigen::Success && lltG.rcond() > 1e-12;
  Y = std::move(saveY);
  Xinv = std::move(saveXi);
}

// Dual projection: Y <- Y + sum_j z_j F_j with G z = rd, the least-squares correction that makes
// <F_i, Y> = c_i hold to rounding; accepted only if Y stays positive definite (Cholesky).
// Forming dY from dX loses digits near the optimum (entries of X^{-1} grow like 1/mu and
// cancel), so the dual residual can stall above eps_feas although the iterates are optimal.
// Farkas certificate of (P) infeasibility from a diverging Y: Yc = Y / <F_0, Y> has <F_0, Yc> = 1
// and small r = (<F_i, Yc>)_i. Remove r by the weighted projection Yc <- Yc + Yc S Yc,
// S = sum z_j F_j, <F_i, Yc F_j Yc> z = -r (the correction stays in range(Yc), so Yc stays
// positive definite for small z; checked by Cholesky). <F_0, Yc> changes by <F_0, Yc S Yc> and is
// renormalised. Returns ||r|| of the result (the input's if no step was accepted).
double Solver::Impl::polish_primal_certificate(BlockMatrix& Yc) {
  Vec r(m), r2(m);
  adjoint(Yc, r);
  double best = r.norm();
  if (m == 0) return best;
  BlockMatrix saveY = Y, saveXi = Xinv;
  Y = Yc;
  Xinv = Yc;
  BlockMatrix cand = Yc;
  Eigen::LLT<Mat> test;
  for (int pass = 0; pass < 3 && best > 0.0; ++pass) {
    schur();
    lltG.compute(M);
    if (lltG.info() != Eigen::Success) break;
    const Vec z = lltG.solve(-r);
    apply_A(z, tmp);
    bool pd = true;
    for (std::size_t k = 0; k < spec.size() && pd; ++k) {
      if (spec[k].kind == BlockKind::Diagonal) {
        cand.blocks[k] = Yc.blocks[k].array() + Yc.blocks[k].array().square() * tmp.blocks[k].array();
        pd = (cand.blocks[k].array() > 0.0).all();
      } else {
        cand.blocks[k] = Yc.blocks[k];
        cand.blocks[k].noalias() += Yc.blocks[k] * tmp.blocks[k] * Yc.blocks[k];
        cand.blocks[k] = 0.5 * (cand.blocks[k] + cand.blocks[k].transpose()).eval();
        test.compute(cand.blocks[k]);
        pd = test.info() == Eigen::Success;
      }
    }
    if (!pd) break;
    const double f0 = f0_dot(cand);
    if (!(f0 > 0.0)) break;
    for (auto& B : cand.blocks) B /= f0;
    adjoint(cand, r2);
    if (!(r2.norm() < best)) break;
    best = r2.norm();
    r = r2;
    std::swap(Yc, cand);
    Y = Yc;
    Xinv = Yc;
  }
  Y = std::move(saveY);
  Xinv = std::move(saveXi);
  return best;
}

bool Solver::Impl::project_dual() {
  // Weighted projection: Y <- Y + Y S Y with S = sum_j z_j F_j and M'_ij = <F_i, Y F_j Y>,
  // M' z = rd. The correction lies in the range of Y, so Y + Y S Y = Y^{1/2}(I + Y^{1/2} S Y^{1/2})Y^{1/2}
  // stays positive definite for small z (checked by Cholesky; rejected otherwise).
  if (m == 0) return false;
  BlockMatrix saveXi = Xinv;
  Xinv = Y;
  schur();
  Xinv = std::move(saveXi);
  lltG.compute(M);
  if (lltG.info() != Eigen::Success) return false;
  Vec z = lltG.solve(rd);
  for (int ref = 0; ref < 2; ++ref) {
    Vec r = rd;
    r.noalias() -= M.selfadjointView<Eigen::Lower>() * z;
    z += lltG.solve(r);
  }
  apply_A(z, tmp);
  Eigen::LLT<Mat> test;
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      tmp2.blocks[k] = Y.blocks[k].array() + Y.blocks[k].array().square() * tmp.blocks[k].array();
      if ((tmp2.blocks[k].array() <= 0.0).any()) return false;
    } else {
      tmp2.blocks[k] = Y.blocks[k];
      tmp2.blocks[k].noalias() += Y.blocks[k] * tmp.blocks[k] * Y.blocks[k];
      tmp2.blocks[k] = 0.5 * (tmp2.blocks[k] + tmp2.blocks[k].transpose()).eval();
      test.compute(tmp2.blocks[k]);
      if (test.info() != Eigen::Success) return false;
    }
  }
  // keep the projection only if it really reduces the dual residual
  Vec Aty2(m);
  adjoint(tmp2, Aty2);
  if ((c - Aty2).norm() >= 0.5 * rd.norm()) return false;
  std::swap(Y, tmp2);
  return factor_iterates();
}

// ----------------------------------------------------------------------------------------------
// public

Solver::Solver(Settings settings) : m_settings(std::move(settings)) {}
Solver::~Solver() = default;
Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;

void Solver::setup(const Problem& problem) {
  problem.validate();
  Timer t;
  m_impl = std::make_unique<Impl>();
  m_impl->build(problem);
  m_impl->original = problem;
  m_result = Result{};
  m_result.info.setup_time_s = t.seconds();
}

const char* status_code(Status s) noexcept {
  switch (s) {
    case Status::Solved: return "optimal";
    case Status::AlmostSolved: return "reduced_accuracy";
    case Status::PrimalInfeasible: return "primal_infeasible";
    case Status::DualInfeasible: return "dual_infeasible";
    case Status::MaxIterations: return "max_iterations";
    case Status::TimeLimit: return "time_limit";
    case Status::Interrupted: return "interrupted";
    default: return "numerical_error";
  }
}


void Solver::Impl::run(const Settings& st, Result& res) {
  Impl& w = *this;
  Timer timer;
  const double setup_time = res.info.setup_time_s;
  res = Result{};
  res.info.setup_time_s = setup_time;
  w.regularisations = 0;
  w.classic_only = false;
  w.extended = false;
  w.extended_failed = false;
  w.extended_since = -1;
  w.refine_tol = 0.1 * st.eps_feas * (1.0 + w.norm_c);
  w.forced = st.schur_kernel;

  // Initial point (after CSDP's initsoln): x = 0, Y = alpha I, X = beta I.
  const double n = static_cast<double>(std::max<Index>(w.ntot, 1));
  double alpha = 0.0;
  {
    // ||F_i||_F per constraint
    Vec fn = Vec::Zero(w.m);
    for (const auto& D : w.dense)
      for (const auto& t : D.terms)
        for (std::size_t e = 0; e < t.v.size(); ++e)
          fn(t.con - 1) += (t.r[e] == t.s[e] ? 1.0 : 2.0) * sq(t.v[e]);
    for (const auto& L : w.lp)
      for (const auto& list : L.at)
        for (const auto& [i, v] : list) fn(i) += sq(v);
    for (Index i = 0; i < w.m; ++i)
      alpha = std::max(alpha, (1.0 + std::abs(w.c(i))) / (1.0 + std::sqrt(fn(i))));
    alpha *= n;
    if (w.m == 0) alpha = 1.0;
  }
  const double beta = (1.0 + std::max(w.max_norm_F, w.norm_F0)) / std::sqrt(n);
  w.x.setZero();
  for (std::size_t k = 0; k < w.spec.size(); ++k) {
    if (w.spec[k].kind == BlockKind::Dense) {
      w.X.blocks[k].setIdentity();
      w.Y.blocks[k].setIdentity();
    } else {
      w.X.blocks[k].setOnes();
      w.Y.blocks[k].setOnes();
    }
    w.X.blocks[k] *= 10.0 * beta * w.start_X;
    w.Y.blocks[k] *= 10.0 * alpha * w.start_Y;
  }

  // best iterate (by the largest of the three relative errors)
  double best_merit = std::numeric_limits<double>::infinity();
  Vec best_x;
  BlockMatrix best_X, best_Y;
  Info best_info;

  auto print_header = [&] {
    if (!st.verbose) return;
    coevo::log_stream(st.log) << "coevo-sdp: m = " << w.m << ", blocks = " << w.spec.size() << ", n = " << w.ntot
            << " (HKM, Mehrotra predictor-corrector)\n"
            << " it     primal-obj       dual-obj   rel-gap   p-infeas  d-infeas        mu   "
               "alpha-p  alpha-d   sigma\n";
  };
  print_header();

  double step_p = 0.0, step_d = 0.0, sigma = 0.0;
  double cert_best = std::numeric_limits<double>::infinity();  // best scaled Farkas residual so far
  double polish_below = 1e-3;  // polish the Farkas certificate once raw is below this
  int small_steps = 0;
  int last_progress = 0;
  double mu0 = 1.0, pinf0 = 1.0, dinf0 = 1.0;
  constexpr double kLagSigma = 0.3;
  constexpr int kStallIterations = 10;
  Status stop = Status::Unsolved;
  std::string why;

  // lambda_max(X) / lambda(X0) and lambda_max(Y) / lambda(Y0) of the current iterate, over all
  // blocks; growth_X / growth_Y keep the largest value seen at the points where it is measured.
  w.growth_X = 0.0;
  w.growth_Y = 0.0;
  auto measure_growth = [&] {
    const double x0 = 10.0 * beta * w.start_X, y0 = 10.0 * alpha * w.start_Y;
    for (std::size_t k = 0; k < w.spec.size(); ++k) {
      double lx = 0.0, ly = 0.0;
      if (w.spec[k].kind == BlockKind::Diagonal) {
        lx = w.X.blocks[k].maxCoeff();
        ly = w.Y.blocks[k].maxCoeff();
      } else if (w.X.blocks[k].size() > 0) {
        w.eig.compute(w.X.blocks[k], Eigen::EigenvaluesOnly);
        lx = w.eig.eigenvalues().maxCoeff();
        w.eig.compute(w.Y.blocks[k], Eigen::EigenvaluesOnly);
        ly = w.eig.eigenvalues().maxCoeff();
      }
      w.growth_X = std::max(w.growth_X, lx / x0);
      w.growth_Y = std::max(w.growth_Y, ly / y0);
    }
  };

  auto finish_with_best = [&](Status fallback, const std::string& reason) {
    measure_growth();  // the last iterate (the best one is measured at the end of run())
    // Restore the best iterate; classify it against the tolerances and reduced tolerances.
    if (best_x.size() == w.m && !best_X.blocks.empty()) {
      const int performed = res.info.iterations;  // the iterations made, not the best one's number
      w.x = best_x;
      w.X = best_X;
      w.Y = best_Y;
      res.info = best_info;
      res.info.iterations = performed;
    }
    const double f = st.reduced_factor;
    const bool ok = res.info.primal_infeasibility <= st.eps_feas &&
                    res.info.dual_infeasibility <= st.eps_feas && res.info.rel_gap <= st.eps_gap;
    const bool almost = res.info.primal_infeasibility <= f * st.eps_feas &&
                        res.info.dual_infeasibility <= f * st.eps_feas &&
                        res.info.rel_gap <= f * st.eps_gap;
    if (ok) {
      stop = Status::Solved;
      why = "optimal (best iterate; " + reason + ")";
    } else if (almost) {
      stop = Status::AlmostSolved;
      // Which tolerance was met at full and which only at reduced accuracy.
      auto met = [&](const char* name, double value, double tol) {
        return std::string(name) + " " + fmt("%.2g", value) +
               (value <= tol ? " <= " + fmt("%g", tol) : " <= " + fmt("%g", f * tol) + " only");
      };
      why = "solved to reduced accuracy (tolerances x" + fmt("%g", f) + "): " +
            met("primal infeasibility", res.info.primal_infeasibility, st.eps_feas) + ", " +
            met("dual infeasibility", res.info.dual_infeasibility, st.eps_feas) + ", " +
            met("relative gap", res.info.rel_gap, st.eps_gap) + "; stopped: " + reason;
    } else {
      stop = fallback;
      why = reason;
    }
  };

  int it = 0;
  if (!w.factor_iterates()) {
    finish_with_best(Status::NumericalError, "the initial point is not positive definite");
    it = -1;  // skip the loop
  }
  for (; it >= 0; ++it) {
    // residuals
    w.apply_A(w.x, w.Rp);
    double xy = 0.0;
    for (std::size_t k = 0; k < w.spec.size(); ++k) {
      w.Rp.blocks[k] -= w.X.blocks[k];
      xy += w.X.blocks[k].cwiseProduct(w.Y.blocks[k]).sum();
    }
    // Rp = A(x) - X - F_0: subtract F_0 entry-wise
    for (std::size_t k = 0; k < w.spec.size(); ++k) {
      Mat& B = w.Rp.blocks[k];
      if (w.spec[k].kind == BlockKind::Dense) {
        const Term& t = w.dense[static_cast<std::size_t>(w.where[k])].f0;
        for (std::size_t e = 0; e < t.v.size(); ++e) {
          B(t.r[e], t.s[e]) -= t.v[e];
          if (t.r[e] != t.s[e]) B(t.s[e], t.r[e]) -= t.v[e];
        }
      } else {
        B.col(0) -= w.lp[static_cast<std::size_t>(w.where[k])].f0;
      }
    }
    double rp2 = 0.0;
    for (const auto& B : w.Rp.blocks) rp2 += B.squaredNorm();
    w.adjoint(w.Y, w.Aty);
    w.rd = w.c - w.Aty;
    {
      const double dinf = w.rd.norm() / (1.0 + w.norm_c);
      if (st.dual_projection && dinf > 0.1 * st.eps_feas && dinf < 1e-4 && w.project_dual()) {
        w.adjoint(w.Y, w.Aty);
        w.rd = w.c - w.Aty;
        xy = 0.0;
        for (std::size_t k = 0; k < w.spec.size(); ++k)
          xy += w.X.blocks[k].cwiseProduct(w.Y.blocks[k]).sum();
      }
    }
    const double pobj = w.c.dot(w.x);
    const double dobj = w.f0_dot(w.Y);
    const double mu = xy / n;
    IterationInfo ii;
    ii.iteration = w.first_iteration + it;
    if (it == 0) {
      mu0 = mu;
      pinf0 = std::max(std::sqrt(rp2) / (1.0 + w.norm_F0), 1e-300);
      dinf0 = std::max(w.rd.norm() / (1.0 + w.norm_c), 1e-300);
    }
    ii.primal_objective = pobj;
    ii.dual_objective = dobj;
    ii.rel_gap = std::abs(pobj - dobj) / (1.0 + std::abs(pobj) + std::abs(dobj));
    ii.primal_infeasibility = std::sqrt(rp2) / (1.0 + w.norm_F0);
    ii.dual_infeasibility = w.rd.norm() / (1.0 + w.norm_c);
    ii.mu = mu;
    ii.step_primal = step_p;
    ii.step_dual = step_d;
    ii.sigma = sigma;
    ii.time_s = timer.seconds();
    res.info.iterations = it;
    res.info.primal_objective = pobj;
    res.info.dual_objective = dobj;
    res.info.rel_gap = ii.rel_gap;
    res.info.primal_infeasibility = ii.primal_infeasibility;
    res.info.dual_infeasibility = ii.dual_infeasibility;
    res.info.mu = mu;
    if (st.verbose) {
      char line[200];
      std::snprintf(line, sizeof line,
                    "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e %8.2e %8.2e %7.2e\n", ii.iteration, pobj, dobj,
                    ii.rel_gap, ii.primal_infeasibility, ii.dual_infeasibility, mu, step_p, step_d,
                    sigma);
      coevo::log_stream(st.log) << line;
    }
    if (st.callback && !st.callback(ii)) {
      // Checkpoint: the caller stopped the solve (core/log.hpp); the current iterate is returned.
      stop = Status::Interrupted;
      why = "stopped by the callback at iteration " + std::to_string(ii.iteration);
      measure_growth();
      break;
    }

    const double merit = std::max({ii.primal_infeasibility / st.eps_feas,
                                   ii.dual_infeasibility / st.eps_feas, ii.rel_gap / st.eps_gap});
    if (merit < 0.9 * best_merit) last_progress = it;
    if (merit < best_merit) {
      best_merit = merit;
      best_x = w.x;
      best_X = w.X;
      best_Y = w.Y;
      best_info = res.info;
    }
    if (merit <= 1.0) {
      stop = Status::Solved;
      why = "optimal: relative gap and infeasibilities below tolerance";
      break;
    }
    // Farkas certificates of the diverging iterates.
    // (P) infeasible: Y ⪰ 0 with <F_0, Y> > 0 and ||(<F_i, Y>)|| / <F_0, Y> small.
    // The normalised certificate (Y/<F_0,Y>, r = A(Y)/<F_0,Y>) proves only that every feasible x
    // has x^T r >= 1, i.e. ||x|| >= 1/||r||: no feasible x within that radius. It is claimed only
    // when that radius exceeds the scale of the iterates by 1/eps_infeas (||r|| (1 + ||x||) <=
    // eps_infeas); a residual small only relative to the data (e.g. 6e-7 with ||x|| ~ 1e6 on a
    // feasible bounded-real SDP with P scaled by 1000) is no proof.
    // The raw Y/<F_0,Y> is polished (polish_primal_certificate) once it is within 1e-3 of that.
    if (dobj > 0.0) {
      const double scale = 1.0 + w.x.norm();
      const double raw = w.Aty.norm() / dobj * scale;
      if (raw < cert_best) {
        // a certificate in the making (already within 1e-2) is progress
        if (raw < 0.9 * cert_best && raw <= 1e-2) last_progress = it;
        cert_best = raw;
      }
      if (raw <= polish_below) {
        // (a failed polish, e.g. on a feasible problem whose Y grows, is retried only after raw
        // has dropped tenfold: each pass costs one Schur matrix)
        polish_below = 0.1 * raw;
        BlockMatrix Yc = w.Y;
        for (auto& B : Yc.blocks) B /= dobj;
        const double pr = raw <= st.eps_infeas ? raw / scale : w.polish_primal_certificate(Yc);
        if (pr * scale <= st.eps_infeas) {
          stop = Status::PrimalInfeasible;
          why = "primal infeasible: Farkas certificate Y with <F_0,Y> = 1, ||(<F_i,Y>)|| = " +
                fmt("%.2e", pr) + " (no feasible x with ||x|| < " + fmt("%.1e", 1.0 / pr) + ")";
          res.certificate_Y = std::move(Yc);
          break;
        }
      }
    }
    // (D) infeasible: sum x_i F_i = X + F_0 + Rp ⪰ F_0 + Rp with c^T x -> -inf.
    if (pobj < 0.0 && (w.norm_F0 + std::sqrt(rp2)) / (-pobj) <= st.eps_infeas) {
      stop = Status::DualInfeasible;
      why = "dual infeasible: certificate x with c^T x = -1, lambda_min(sum x_i F_i) >= " +
            fmt("%.2e", -(w.norm_F0 + std::sqrt(rp2)) / (-pobj));
      res.certificate_x = w.x / (-pobj);
      break;
    }
    if (it - last_progress >= kStallIterations) {
      finish_with_best(Status::Stalled, "no 10% progress of the worst relative error in " +
                                            std::to_string(kStallIterations) + " iterations");
      break;
    }
    if (it >= st.max_iter) {
      finish_with_best(Status::MaxIterations, "iteration limit " + std::to_string(st.max_iter) + " reached");
      break;
    }
    if (timer.seconds() > st.time_limit_s) {
      finish_with_best(Status::TimeLimit, "time limit " + fmt("%g", st.time_limit_s) + " s reached");
      break;
    }

    // Beyond kExtendedCheapFlops one extended iteration costs ~0.4-1.2 s (control-type LMIs with
    // blocks of 40-50): there the extended matrix gets kExtendedCostlyIterations iterations to
    // finish, then the solve returns to double for good.
    if (w.extended && w.extended_build_flops() > Impl::kExtendedCheapFlops &&
        it - w.extended_since >= Impl::kExtendedCostlyIterations) {
      // (the double direction had already stopped reducing the dual residual when the extended
      // matrix was switched on, so the run ends here with its best iterate)
      finish_with_best(Status::Stalled, "the extended-precision Schur complement did not finish within " +
                                            std::to_string(Impl::kExtendedCostlyIterations) +
                                            " iterations (each costs ~1 s here) and double precision had stopped");
      break;
    }
    // Schur complement and its factorisation.
    bool factored = false;
    if (w.extended) {
      w.schur_extended();
      factored = w.factor_schur_extended();
    } else {
      w.schur();
      factored = w.factor_schur();
      if (!factored && !w.classic_only && w.fast_kernels_in_use()) {
        // Checkpoint: the products of V'YV and V'X^{-1}V (or of the eigen-factors) round
        // differently from the entry-wise kernels; on an ill-conditioned M retry with those, and
        // keep them for the rest of the solve.
        w.classic_only = true;
        w.schur();
        factored = w.factor_schur();
      }
      if (!factored && w.extended_affordable()) {
        // Last remedy: the extended-precision Schur matrix (kept for the rest of the solve).
        w.extended = true;
        w.extended_since = it;
        w.schur_extended();
        factored = w.factor_schur_extended();
      }
    }
    if (!factored) {
      finish_with_best(Status::NumericalError,
                       "Schur complement not positive definite after 5 diagonal shifts");
      break;
    }
    // Predictor (affine scaling, sigma = 0).
    w.direction(0.0, false, w.dxa, w.dXa, w.dYa);
    if (!w.extended && !w.extended_failed && w.extended_affordable() && w.last_refine_error > w.refine_tol &&
        (ii.rel_gap <= st.reduced_factor * st.eps_gap ||
         (ii.dual_infeasibility > st.eps_feas && w.last_refine_error > 0.1 * w.rd.norm() &&
          w.extended_flops() <= Impl::kExtendedEarlyFlops))) {
      // The double Schur solve no longer meets <F_i, dY> = rd_i to the tolerance even after
      // refinement against the true residual: switch to the extended-precision Schur matrix for
      // the rest of the solve and redo this predictor with it. Either in the endgame (gap within
      // reduced_factor x eps_gap) or, at any gap, once the error is a tenth of a dual residual
      // that still exceeds its tolerance: the direction then no longer reduces the dual residual
      // and the steps collapse (hinf2 from iteration 16: error 1e-3 against ||rd|| = 5e-6,
      // rcond(M) 2e-18, step lengths 4e-3).
      w.extended = true;
      w.extended_since = it;
      if (st.verbose)
        coevo::log_stream(st.log) << "    (iteration " << it << ": ||<F_i,dY> - rd|| = " << fmt("%.2e", w.last_refine_error)
                << " after refinement; Schur complement in extended precision from now on)\n";
      w.schur_extended();
      if (!w.factor_schur_extended()) {
        finish_with_best(Status::NumericalError,
                         "extended-precision Schur complement not positive definite after 6 shifts");
        break;
      }
      const double e_double = w.last_refine_error;
      w.direction(0.0, false, w.dxa, w.dXa, w.dYa);
      if (!(w.last_refine_error < 0.1 * e_double)) {
        // Extended precision did not help (M is singular beyond it, e.g. ill-posed gpp100): back
        // to double for the rest of the solve (the double M of this iteration is still factored).
        w.extended = false;
        w.extended_failed = true;
        if (st.verbose) coevo::log_stream(st.log) << "    (extended precision did not reduce it: back to double)\n";
        w.direction(0.0, false, w.dxa, w.dXa, w.dYa);
      }
    }
    const double ap_a = std::min(1.0, w.max_step(w.lltX, w.X, w.dXa));
    const double ad_a = std::min(1.0, w.max_step(w.lltY, w.Y, w.dYa));
    double xy_a = 0.0;
    for (std::size_t k = 0; k < w.spec.size(); ++k)
      xy_a += (w.X.blocks[k] + ap_a * w.dXa.blocks[k]).cwiseProduct(w.Y.blocks[k] + ad_a * w.dYa.blocks[k]).sum();
    const double mu_a = std::max(0.0, xy_a / n);
    sigma = std::clamp(std::pow(mu_a / mu, 3.0), 0.0, 1.0);
    // Balance: once the gap is ahead of the infeasibilities, do not shrink mu further (the Schur
    // matrix's conditioning grows like 1/mu and would stall the residuals); keep mu and let the
    // Newton step reduce the residuals by (1 - alpha).
    {
      const double feas = std::max(ii.primal_infeasibility, ii.dual_infeasibility) / st.eps_feas;
      const double gap = ii.rel_gap / st.eps_gap;
      if (feas > 1.0 && gap < 1.0) sigma = 1.0;
      // Infeasible-IPM neighbourhood (Kojima-Megiddo-Mizuno): keep the residuals shrinking at
      // least as fast as mu, ||r|| / ||r_0|| <= mu / mu_0; when they lag, centre more.
      const double lag = std::max(ii.primal_infeasibility / pinf0, ii.dual_infeasibility / dinf0) /
                         (mu / mu0);
      if (lag > 1.0 && feas > 1.0) sigma = std::max(sigma, std::min(1.0, kLagSigma * lag));
    }
    // Corrector.
    w.direction(sigma * mu, true, w.dx, w.dX, w.dY);
    const double ap_max = w.max_step(w.lltX, w.X, w.dX);
    const double ad_max = w.max_step(w.lltY, w.Y, w.dY);
    // Fraction to the boundary: step_to_boundary, raised towards 1 when the predictor could go
    // far (tau = s + 0.9 (1 - s) min(alpha_p_aff, alpha_d_aff), after SDPT3's rule).
    const double tau = st.step_to_boundary + 0.9 * (1.0 - st.step_to_boundary) * std::min(ap_a, ad_a);
    step_p = std::min(1.0, tau * ap_max);
    step_d = std::min(1.0, tau * ad_max);
    if (!std::isfinite(step_p + step_d) || (step_p < 1e-8 && step_d < 1e-8)) {
      if (++small_steps >= 3) {
        finish_with_best(Status::Stalled, "step lengths below 1e-8: no progress");
        break;
      }
    } else {
      small_steps = 0;
    }
    // Take the step; if rounding makes the new X or Y fail its Cholesky factorisation, shorten
    // the step (x0.7, at most 10 times) before giving up.
    w.tmp = w.X;
    w.tmp2 = w.Y;
    bool accepted = false;
    for (int tries = 0; tries < 10; ++tries) {
      for (std::size_t k = 0; k < w.spec.size(); ++k) {
        w.X.blocks[k] = w.tmp.blocks[k] + step_p * w.dX.blocks[k];
        w.Y.blocks[k] = w.tmp2.blocks[k] + step_d * w.dY.blocks[k];
      }
      if (w.factor_iterates()) {
        accepted = true;
        break;
      }
      step_p *= 0.7;
      step_d *= 0.7;
    }
    if (!accepted) {
      w.X = w.tmp;
      w.Y = w.tmp2;
      finish_with_best(Status::NumericalError,
                       "the step keeps X and Y positive definite only at length < 0.03 of the "
                       "fraction-to-boundary step");
      break;
    }
    w.x += step_p * w.dx;
  }

  res.status = stop;
  res.message = why;
  res.x = w.x;
  res.X = w.X;
  res.Y = w.Y;
  res.info.schur_regularisations = w.regularisations;
  res.info.solve_time_s = timer.seconds();
  // How far the iterates outgrew the initial point (for the restart in Solver::solve()): the
  // returned iterate, and the last one when the best was restored (finish_with_best).
  measure_growth();
}

namespace {

// Diagonal scaling of a badly scaled problem (the fallback of Solver::solve): per block a
// congruence F_i -> D F_i D with D_jj = 1/sqrt(max_{i>=1,s} |(F_i)_js|) (diagonal blocks:
// D_jj^2 = 1/max_i |(F_i)_jj|), then variables x_i = s_i x'_i with s_i = 1/||D F_i D||_F. The
// scaled pair maps back by x = s .* x', X = D^{-1} X' D^{-1}, Y = D Y' D (so <F_i, Y> and every
// objective are unchanged).
struct Scaling {
  std::vector<Vec> d;  // per block
  Vec s;
  Problem scaled;
  double spread = 1.0;  // max / min of the factors d_j^2 and s_i: ~1 means already well scaled
};

// Largest eigenvalue over the blocks of M (0 if M does not have the structure of `blocks`).
double max_eigenvalue(const std::vector<BlockSpec>& blocks, const BlockMatrix& M) {
  if (M.blocks.size() != blocks.size()) return 0.0;
  double v = 0.0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (M.blocks[k].size() == 0 || !M.blocks[k].allFinite()) return 0.0;
    if (blocks[k].kind == BlockKind::Diagonal) {
      v = std::max(v, M.blocks[k].maxCoeff());
    } else {
      Eigen::SelfAdjointEigenSolver<Mat> es(M.blocks[k], Eigen::EigenvaluesOnly);
      if (es.info() == Eigen::Success) v = std::max(v, es.eigenvalues().maxCoeff());
    }
  }
  return v;
}

Scaling make_scaling(const Problem& p) {
  Scaling sc;
  const Index m = p.num_variables();
  sc.d.resize(p.blocks.size());
  for (std::size_t k = 0; k < p.blocks.size(); ++k) sc.d[k] = Vec::Zero(p.blocks[k].size);
  for (std::size_t i = 1; i < p.F.size(); ++i)
    for (const Entry& e : p.F[i]) {
      Vec& dk = sc.d[static_cast<std::size_t>(e.block)];
      dk(e.row) = std::max(dk(e.row), std::abs(e.value));
      dk(e.col) = std::max(dk(e.col), std::abs(e.value));
    }
  for (auto& dk : sc.d)
    for (Index j = 0; j < dk.size(); ++j) dk(j) = dk(j) > 0.0 ? 1.0 / std::sqrt(dk(j)) : 1.0;
  sc.scaled = p;
  for (auto& list : sc.scaled.F)
    for (Entry& e : list) {
      const Vec& dk = sc.d[static_cast<std::size_t>(e.block)];
      e.value *= dk(e.row) * dk(e.col);
    }
  sc.s = Vec::Ones(m);
  for (Index i = 0; i < m; ++i) {
    double f2 = 0.0;
    for (const Entry& e : sc.scaled.F[static_cast<std::size_t>(i + 1)]) f2 += (e.row == e.col ? 1.0 : 2.0) * e.value * e.value;
    if (f2 > 0.0) sc.s(i) = 1.0 / std::sqrt(f2);
    for (Entry& e : sc.scaled.F[static_cast<std::size_t>(i + 1)]) e.value *= sc.s(i);
    sc.scaled.c(i) *= sc.s(i);
  }
  sc.scaled.factors.clear();  // a description of the unscaled F_i
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& dk : sc.d)
    for (Index j = 0; j < dk.size(); ++j) {
      lo = std::min(lo, dk(j) * dk(j));
      hi = std::max(hi, dk(j) * dk(j));
    }
  for (Index i = 0; i < m; ++i) {
    lo = std::min(lo, sc.s(i));
    hi = std::max(hi, sc.s(i));
  }
  sc.spread = hi > 0.0 && lo > 0.0 ? hi / lo : 1.0;
  return sc;
}

// B -> diag(f(d)) B diag(f(d)) blockwise (f(d) = d or 1/d).
void congruence(const std::vector<BlockSpec>& blocks, const Scaling& sc, bool inverse, BlockMatrix& B) {
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const Vec f = inverse ? Vec(sc.d[k].cwiseInverse()) : sc.d[k];
    if (blocks[k].kind == BlockKind::Dense)
      B.blocks[k] = f.asDiagonal() * B.blocks[k] * f.asDiagonal();
    else
      B.blocks[k].col(0) = B.blocks[k].col(0).cwiseProduct(f).cwiseProduct(f);
  }
}


// Worst of the independently recomputed relative errors of a returned pair (certificate.hpp: slack
// residual, cone violations of X and Y, dual equations, objective gap), +inf when the pair is
// missing or not finite. Used to pick the better of two failed runs (Solver::solve()).
double checked_merit(const Problem& p, const Result& r) {
  if (r.x.size() != p.num_variables() || r.X.blocks.size() != p.blocks.size() || r.Y.blocks.size() != p.blocks.size())
    return std::numeric_limits<double>::infinity();
  if (!r.x.allFinite()) return std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.blocks.size(); ++k)
    if (!r.X.blocks[k].allFinite() || !r.Y.blocks[k].allFinite()) return std::numeric_limits<double>::infinity();
  const SolutionCheck c = check_solution(p, r.x, r.Y, &r.X);
  const double worst = std::max({c.slack_residual, c.primal_cone_violation, c.dual_cone_violation,
                                 c.dual_equation_residual, c.rel_gap});
  return std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
}

// An answer a caller can use as it stands: optimal, optimal at reduced accuracy, or a certificate.
bool is_answer(Status s) {
  return s == Status::Solved || s == Status::AlmostSolved || s == Status::PrimalInfeasible ||
         s == Status::DualInfeasible;
}

}  // namespace

const Result& Solver::solve() {
  if (auto bad = m_settings.validate()) throw invalid_input("sdp::Solver settings: " + *bad);
  if (!m_impl) throw invalid_input("sdp::Solver::solve: setup() was not called");
  const Settings& st = m_settings;
  Timer timer;
  m_impl->start_X = 1.0;
  m_impl->start_Y = 1.0;
  m_impl->first_iteration = 0;
  m_impl->run(st, m_result);
  // Every run is counted (Info::iterations) and named in the message, whichever one is returned.
  struct Run {
    std::string what;
    std::string outcome;
    int iterations;
  };
  auto outcome = [](const Result& r) { return std::string(coevo::to_string(r.status)); };
  std::vector<Run> runs{{"double run from CSDP's start", outcome(m_result), m_result.info.iterations}};
  std::size_t returned = 0;  // index into runs of the run whose pair is returned
  auto total_iterations = [&] {
    int n = 0;
    for (const Run& r : runs) n += r.iterations;
    return n;
  };
  // The message ends with the list of runs when there was more than one.
  auto runs_note = [&] {
    if (runs.size() < 2) return std::string();
    std::string s = " [runs:";
    for (std::size_t i = 0; i < runs.size(); ++i)
      s += std::string(i ? ";" : "") + " (" + std::to_string(i + 1) + ") " + runs[i].what + ": " +
           runs[i].outcome + ", " + std::to_string(runs[i].iterations) + " iterations";
    return s + "; returned: run (" + std::to_string(returned + 1) + ")]";
  };
  // Restart from a larger initial point when the run failed after its iterates outgrew the start
  // tenfold. The infeasible-start method needs X0, Y0 that dominate a solution (Kojima-Megiddo-
  // Mizuno; SDPA's manual asks for lambda* with X*, Y* below lambda* I): CSDP's start is scaled
  // by the data only, and when the solution is much larger (hinf2: X0 = 9 I, lambda_max(X) of the
  // stalled iterate 6e2 and growing) the iterates must grow at small mu, where the Schur matrix is
  // singular, and they stall (SDPA 7.3 stalls the same way on hinf2 with lambda* = 10 instead of
  // its default 100). The restart starts at the observed size, X0 = lambda_max(X) I and
  // Y0 = lambda_max(Y) I of the returned iterate (the old start times its growth, never smaller
  // than the old start). Its answer replaces the first one when it is an answer (optimal, almost
  // optimal or a certificate) or, when both runs failed, when its pair is better by the
  // independent check (checked_merit): the best checked iterate over both runs is returned.
  // A restart that fails again after outgrowing its own start tenfold is restarted in turn from
  // the size it reached (at most kMaxRestarts in all: planted pairs 1e8 times the data scale
  // outgrow CSDP's start only ~30x before the first run stalls).
  constexpr double kRestartGrowth = 10.0;
  constexpr int kMaxRestarts = 3;
  double merit_best = std::numeric_limits<double>::quiet_NaN();  // checked merit of m_result, once needed
  Status latest = m_result.status;
  for (int k = 0; k < kMaxRestarts && st.restart_on_growth &&
                  (latest == Status::Stalled || latest == Status::NumericalError) &&
                  std::max(m_impl->growth_X, m_impl->growth_Y) >= kRestartGrowth && timer.seconds() < st.time_limit_s;
       ++k) {
    // growth_* is relative to the start of the latest run: the new start is that start times it.
    m_impl->start_X = std::max(m_impl->start_X, m_impl->start_X * m_impl->growth_X);
    m_impl->start_Y = std::max(m_impl->start_Y, m_impl->start_Y * m_impl->growth_Y);
    if (!std::isfinite(m_impl->start_X) || !std::isfinite(m_impl->start_Y)) break;
    Settings st2 = st;
    st2.time_limit_s = st.time_limit_s - timer.seconds();
    Result r2;
    r2.info.setup_time_s = m_result.info.setup_time_s;
    m_impl->first_iteration = total_iterations();
    m_impl->run(st2, r2);
    latest = r2.status;
    const bool interrupted = r2.status == Status::Interrupted;
    runs.push_back({"restart from a " + fmt("%.3g", m_impl->start_X) + " x / " + fmt("%.3g", m_impl->start_Y) +
                        " x larger initial X / Y",
                    outcome(r2), r2.info.iterations});
    if (std::isnan(merit_best)) merit_best = checked_merit(m_impl->original, m_result);
    const double merit2 = checked_merit(m_impl->original, r2);
    if (interrupted) {
      // Checkpoint: the callback stopped the restart; its iterate is the one being worked on.
      r2.message += " (in restart " + std::to_string(k + 1) + "; the earlier run stopped: " + m_result.message + ")";
      m_result = std::move(r2);
      returned = runs.size() - 1;
      m_result.info.solve_time_s = timer.seconds();
      break;
    }
    if (is_answer(r2.status) || merit2 < merit_best) {
      r2.message += " (restarted, restart " + std::to_string(k + 1) + ", after runs that outgrew their start and stopped: " +
                    m_result.message + "; checked worst relative error " + fmt("%.2g", merit_best) + " there, " +
                    fmt("%.2g", merit2) + " here)";
      m_result = std::move(r2);
      merit_best = merit2;
      returned = runs.size() - 1;
    } else {
      m_result.message += " (restart " + std::to_string(k + 1) + " also stopped, with a worse checked pair: " +
                          fmt("%.2g", merit2) + " against " + fmt("%.2g", merit_best) + " here: " + r2.message + ")";
    }
    m_result.info.solve_time_s = timer.seconds();
  }
  m_result.info.iterations = total_iterations();
  // Quad-precision re-solve of tiny problems that double precision could not finish
  // (docs/sdp.md, "Quad precision re-solve"): kept only if its pair, rounded to double, passes
  // check_solution at the requested tolerances.
  {
    const Status s = m_result.status;
    // (not after MaxIterations or TimeLimit: those are the caller's limits)
    const bool unfinished = s == Status::AlmostSolved || s == Status::Stalled || s == Status::NumericalError;
    if (st.quad_precision_on_failure && unfinished && detail::quad_mantissa_bits() > 53 &&
        timer.seconds() < st.time_limit_s &&
        detail::quad_iteration_flops(m_impl->original) <= detail::kQuadMaxIterationFlops) {
      // Start at ten times the size the double run reached (SDPA's rule: X0, Y0 >= the solution).
      // (an overflowing size falls back to the unit start, which the quad restarts then grow)
      auto start_of = [](double lam) { return std::isfinite(10.0 * lam) ? 10.0 * std::max(1.0, lam) : 10.0; };
      const double sx = start_of(max_eigenvalue(m_impl->original.blocks, m_result.X));
      const double sy = start_of(max_eigenvalue(m_impl->original.blocks, m_result.Y));
      Settings st2 = st;
      st2.time_limit_s = st.time_limit_s - timer.seconds();
      if (st.verbose)
        coevo::log_stream(st.log) << "    (double precision stopped: " << m_result.message << "; re-solving in "
                << detail::quad_mantissa_bits() << "-bit precision from X0 = " << fmt("%.3g", sx) << " I, Y0 = "
                << fmt("%.3g", sy) << " I)\n";
      detail::QuadOutcome q =
          detail::solve_in_quad_precision(m_impl->original, sx, sy, st2, m_result.info.iterations, timer.seconds());
      const std::string quad_name = std::to_string(detail::quad_mantissa_bits()) + "-bit re-solve";
      if (q.accepted) {
        // (q.iterations: every quad iteration made, also those after the returned one)
        runs.push_back({quad_name, "passed the check", q.iterations});
        returned = runs.size() - 1;
        q.result.info.iterations = total_iterations();
        q.result.info.setup_time_s = m_result.info.setup_time_s;
        q.result.info.solve_time_s = timer.seconds();
        q.result.message = "optimal (" + quad_name + ", its rounded pair checked at the tolerances: " + q.why +
                           "; double run: " + m_result.message + ")" + runs_note();
        m_result = std::move(q.result);
        return m_result;
      }
      runs.push_back({quad_name, q.interrupted ? "stopped by the callback" : "no rounded iterate passed the check",
                      q.iterations});
      m_result.info.iterations = total_iterations();
      m_result.info.solve_time_s = timer.seconds();
      m_result.message += " (" + quad_name + " did not pass: " + q.why + ")";
      if (q.interrupted) m_result.status = Status::Interrupted;  // checkpoint: the caller stopped it
    }
  }
  // The counts and the list of runs go into every answer returned from here on.
  auto finish = [&]() -> const Result& {
    m_result.info.iterations = total_iterations();
    m_result.message += runs_note();
    return m_result;
  };
  const Status first = m_result.status;
  // (not after AlmostSolved: that answer is usually what the caller needs, and a second solve of
  // the many near-boundary LMIs of the certificate searches would double their time)
  const bool failed = first == Status::Stalled || first == Status::NumericalError;
  // Not for large problems (m > kRescaleMaxM): there a second solve would double a long run and the
  // first result stands.
  constexpr Index kRescaleMaxM = 500;
  if (!failed || !st.rescale_on_failure || m_impl->m > kRescaleMaxM || timer.seconds() > st.time_limit_s)
    return finish();
  // Fallback: solve the diagonally scaled problem and keep its pair only if the unscaled pair,
  // checked from the original data (certificate.hpp), meets the tolerances, or its certificate of
  // infeasibility checks out on the original data.
  const Problem& p = m_impl->original;
  const Scaling sc = make_scaling(p);
  if (sc.spread < 10.0) return finish();  // nothing to gain from rescaling
  Impl scaled;
  scaled.build(sc.scaled);
  Settings st2 = st;
  st2.rescale_on_failure = false;
  st2.time_limit_s = st.time_limit_s - timer.seconds();
  Result r2;
  scaled.first_iteration = total_iterations();
  scaled.run(st2, r2);
  runs.push_back({"diagonally rescaled run", outcome(r2), r2.info.iterations});
  if (r2.status == Status::Interrupted) {
    // Checkpoint: the callback stopped the rescaled run; the unscaled pair is returned.
    m_result.status = Status::Interrupted;
    m_result.message += " (the diagonally rescaled run was stopped by the callback)";
    return finish();
  }
  auto note = [&](Result& r, const std::string& what) {
    returned = runs.size() - 1;
    r.info.setup_time_s = m_result.info.setup_time_s;
    r.info.solve_time_s = timer.seconds();
    r.message = what + " after diagonal rescaling (unscaled run: " + m_result.message + ")";
    m_result = std::move(r);
  };
  if (r2.status == Status::Solved || r2.status == Status::AlmostSolved) {
    Vec x = sc.s.cwiseProduct(r2.x);
    BlockMatrix X = r2.X, Y = r2.Y;
    congruence(p.blocks, sc, true, X);
    congruence(p.blocks, sc, false, Y);
    const auto chk = check_solution(p, x, Y, &X);
    const bool ok = chk.slack_residual <= st.eps_feas && chk.dual_equation_residual <= st.eps_feas &&
                    chk.rel_gap <= st.eps_gap && chk.min_lambda_Y >= 0.0;
    if (ok) {
      r2.x = std::move(x);
      r2.X = std::move(X);
      r2.Y = std::move(Y);
      r2.info.primal_objective = chk.primal_objective;
      r2.info.dual_objective = chk.dual_objective;
      r2.info.rel_gap = chk.rel_gap;
      r2.info.primal_infeasibility = chk.slack_residual;
      r2.info.dual_infeasibility = chk.dual_equation_residual;
      r2.status = Status::Solved;
      note(r2, "optimal (tolerances checked on the original data)");
    }
  } else if (r2.status == Status::PrimalInfeasible) {
    BlockMatrix Yc = r2.certificate_Y;
    congruence(p.blocks, sc, false, Yc);
    const auto chk = check_primal_infeasibility(p, Yc);
    const double radius_scale = 1.0 + sc.s.cwiseProduct(r2.x).norm();
    if (chk.f0_dot_y > 0.0 && chk.lambda_min >= 0.0 && chk.equation_residual * radius_scale <= st.eps_infeas) {
      r2.certificate_Y = std::move(Yc);
      note(r2, "primal infeasible (certificate checked on the original data)");
    }
  } else if (r2.status == Status::DualInfeasible) {
    Vec xc = sc.s.cwiseProduct(r2.certificate_x);
    const auto chk = check_dual_infeasibility(p, xc);
    if (chk.valid(st.eps_infeas)) {
      r2.certificate_x = std::move(xc);
      note(r2, "dual infeasible (certificate checked on the original data)");
    }
  }
  return finish();
}

Result solve(const Problem& problem, const Settings& settings) {
  Solver s(settings);
  s.setup(problem);
  return s.solve();
}

}  // namespace coevo::sdp
