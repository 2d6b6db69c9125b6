// The interior-point SDP method behind sdp::Solver (solver.hpp, docs/sdp.md), Ipm<Scalar>: its
// data, workspace and steps, one class template on the scalar of the iterates (issue 16 item 1).
// The steps are defined in the detail/ipm_*.hpp headers, one per step, included (with this one)
// only by src/sdp/ipm.cpp, which holds the explicit instantiations; every other TU sees the
// `extern template` at the end of this header and does not compile the method.
// The problem data (Term, DenseBlock, LpBlock) is converted to Scalar at setup; the loop's control
// quantities (mu, steps, residual norms reported in Info) are in double. Instantiated for double
// (Solver), long double, and binary128: the re-solve of Solver::solve() is Ipm<binary128> run with
// IpmPolicy::resolve() (detail/resolve.hpp, docs/sdp.md "Quad precision re-solve").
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
#pragma once
// (first: the binary128 std:: overloads must precede <Eigen/Core>, see scalar_traits.hpp)
#include "coevo/sdp/detail/scalar_traits.hpp"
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
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/format.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

enum class Kernel { F1, F2, F3, LowRank, Factored };

// The problem data below is held in the scalar S of the Ipm<S> that uses it (converted once from
// the double Problem at setup), so that every kernel runs in one type.
template <class S>
struct Term {  // one constraint matrix restricted to one dense block
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  Index con = 0;  // matrix index: 0 = F_0, i >= 1 = F_i
  std::vector<int> r, s;
  std::vector<S> v;   // entry value
  std::vector<S> vh;  // v/2 on the diagonal, v off it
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

template <class S>
struct DenseBlock {
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  using SpMat = Eigen::SparseMatrix<S, Eigen::ColMajor, int>;
  Index n = 0;
  std::vector<Term<S>> terms;  // F_1..F_m present here, sorted by nnz descending
  Term<S> f0;
  Mat W, Z;  // LowRank kernel workspace: columns Y u_t and X^{-1} u_t of the terms using it
  bool factored = false;  // Problem::factors describe this block's F_i but its unfactored ones (checked at setup)
  SpMat V;                // their pool of vectors (n x r)
  Mat WV, GY, GX;         // Y V (or X^{-1} V), V'YV, V'X^{-1}V
};

template <class S>
struct LpBlock {
  Index n = 0;
  std::vector<std::vector<std::pair<int, S>>> at;  // per position: (i - 1, (F_i)_kk)
  Eigen::Matrix<S, Eigen::Dynamic, 1> f0;
};

template <class S>
S sq(S a) { return a * a; }

// F1 for one constraint j = terms[a]: M_ij += <F_i, G> (G = Y F_j X^{-1}) for every term i >= a,
// accumulated in the scalar type of Mout.
template <class T, class MatG, class MatT>
void add_f1_column(const std::vector<Term<T>>& terms, std::size_t a, const MatG& G, MatT& Mout) {
  using S = typename MatT::Scalar;
  const Index cj = terms[a].con - 1;
  for (std::size_t b = a; b < terms.size(); ++b) {
    const Term<T>& ti = terms[b];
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
template <class T, class MatT>
void add_lp_schur(const LpBlock<T>& L, const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& Yb,
                  const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>& Xi, MatT& Mout) {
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

// The scalar-typed block-diagonal matrix of Ipm<S>: sdp::BlockMatrix for double (the type the
// Problem and Result use), the same layout in S otherwise.
template <class S>
struct BlocksOf {
  std::vector<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>> blocks;
  static BlocksOf zeros(const std::vector<BlockSpec>& spec) {
    BlocksOf M;
    for (const auto& b : spec) M.blocks.emplace_back(b.size, b.kind == BlockKind::Dense ? b.size : 1);
    for (auto& B : M.blocks) B.setZero();
    return M;
  }
};
template <class S>
using IpmBlockMatrix = std::conditional_t<std::is_same_v<S, double>, BlockMatrix, BlocksOf<S>>;

// out = B in double: a copy (or move) for double, a rounding of every entry otherwise.
template <class B>
void to_double_blocks(B&& in, BlockMatrix& out) {
  if constexpr (std::is_same_v<std::decay_t<B>, BlockMatrix>) {
    out = std::forward<B>(in);
  } else {
    out.blocks.clear();
    for (const auto& b : in.blocks) out.blocks.push_back(b.template cast<double>());
  }
}

// What differs between the run of Solver (the default) and the extended-precision re-solve
// (resolve()): the start, a floor on sigma near the tolerances, acceptance of the iterate only
// through its pair rounded to double, the stall window, the step shortening, the Schur shifts and
// the long double Schur remedy (pointless when Scalar is wider than long double).
struct IpmPolicy {
  enum class Start { Csdp, Given, Warm };
  Start start = Start::Csdp;         ///< Given: X0 = start_X I, Y0 = start_Y I, x0 = 0 (no data scale);
                                     ///< Warm: Ipm::warm_x, warm_X, warm_Y
  double sigma_floor = 0.0;          ///< sigma >= sigma_floor once the merit is <= sigma_floor_merit
  double sigma_floor_merit = 0.0;
  bool accept_rounded = false;       ///< Solved only through a rounded pair that passes check_solution
  double accept_margin = 1e-2;       ///< accept_rounded: stop at the first passing iterate with merit <= this
  /// accept_rounded: Y's cone test also asks the Cholesky factorisation of the rounded Y to succeed
  /// (false: SolutionCheck::Y_psd_within_rounding alone; X's Cholesky is always asked).
  bool cholesky_of_rounded_Y = true;
  /// accept_rounded: once a pair has passed the old re-solve's test as well (computed lambda_min(Y)
  /// >= 0, Cholesky of the rounded X and Y), only such pairs are kept and the first later iterate
  /// that fails that sign test ends the run with the last one; before that, a pair that passes only
  /// with Y's rounding allowance is kept as without this flag. On the same rounded pairs this
  /// returns the old re-solve's iterate wherever the old one passed a pair before any pair passed
  /// only with the allowance (docs/sdp.md "Which iterate the re-solve returns").
  bool strict_pass_first = false;
  int stall_window = 10;             ///< stop after this many iterations without 10% progress
  /// > 0: the stall window once the best iterate is within reduced_factor x the tolerances (an
  /// AlmostSolved answer in hand). Solver sets 3 when the orthogonal NT polish can take over from
  /// the run's pair (detail/polish.hpp; docs/sdp.md "control: the orthogonal NT polish"). It also
  /// switches on the hand-over: where the run would switch to the long double Schur matrix with
  /// such a pair in hand, it stops (Ipm::handed_over) once its counted work (Ipm::work) reaches
  /// handover_min_work (Solver: what the polish's work cap needs for one polish iteration).
  int stall_window_almost = 0;
  double handover_min_work = 0.0;
  double step_shrink = 0.7;          ///< factor on a step whose iterate fails its Cholesky ...
  int step_tries = 10;               ///< ... at most this many times
  double schur_shift_first = 1e-14;  ///< diagonal shifts delta (1 + max M_ii), first ... last (x100)
  double schur_shift_last = 1e-6;
  bool extended_schur = true;        ///< the long double Schur remedy of schur_extended()
  int schur_refinement = 2;          ///< refinement steps of each Schur solve against M (direction())
  // The rules below are Solver's; the re-solve switches them off, as the binary128 re-solve did
  // before it became Ipm<binary128> (src/sdp/quad_precision.cpp until cf4a4bf; docs/sdp.md "hinf2
  // after the re-solve became Ipm<binary128>").
  bool adaptive_step_fraction = true;  ///< tau = s + 0.9 (1 - s) min(alpha_p_aff, alpha_d_aff) (SDPT3); false: tau = s
  bool dual_projection = true;         ///< Settings::dual_projection applies (false: never project)
  bool centre_when_gap_ahead = true;   ///< sigma = 1 while the gap meets its tolerance and a residual does not
  bool centre_on_residual_lag = true;  ///< sigma >= 0.3 lag when the residuals shrink slower than mu
  bool refine_direction = true;        ///< refine dx against the true residual <F_i, dY> - rd (direction())
  bool progress_against_best = true;   ///< stall window: progress = 10% below the best merit so far;
                                       ///< false: 10% below the merit of the last progress
  /// false: sigma = (mu_aff / mu)^3 from mu and mu_aff rounded to double, target sigma mu in double;
  /// true: the ratio in Scalar, the target Scalar(sigma) mu in Scalar (the old binary128 loop). In
  /// double the target's rounding moves a binary128 iterate by ~1e-16 relative in one step, so the
  /// re-solve's iterates agreed with the old ones only to double precision (docs/sdp.md "Which
  /// iterate the re-solve returns").
  bool centring_in_scalar = false;
  /// run() stops (with its best iterate, work_capped set) before an iteration that would take the
  /// counted work (Ipm::work) above this: the endgame's cost cap, Settings::extended_endgame_cost.
  double work_limit = std::numeric_limits<double>::infinity();
  /// Past work_limit the run goes on while the checked merit of its iterate rounded to double
  /// (Ipm::rounded_checked_merit, checked_tolerance_merit) still progresses: it fell below
  /// progress_past_limit x its value at the last such progress (at first: the start's) within the
  /// last 3 iterations (the stall rule of the run on the checked merit, window 3); 0: never past
  /// the limit. The endgame's rule (0.9: the 10% of the stall window): how far it may go depends on
  /// its own progress, not on a multiple of the double runs' work alone (docs/sdp.md, session 13).
  double progress_past_limit = 0.0;
  /// The re-solve of Solver::solve() (detail/resolve.hpp): from the given start, sigma >= 0.3 within
  /// 100x of the tolerances (the window of mu in which the rounded pair passes can be narrower than
  /// one Mehrotra step: hinf2), the rounded-pair acceptance, 15 iterations to stall, step halving
  /// (30 times), shifts from 1e-28, no long double Schur matrix and no refinement of the Schur solve
  /// against M (the whole-system refinement of direction() still runs when its error is significant).
  static IpmPolicy resolve() {
    IpmPolicy p;
    p.start = Start::Given;
    p.sigma_floor = 0.3;
    p.sigma_floor_merit = 100.0;
    p.accept_rounded = true;
    p.cholesky_of_rounded_Y = false;
    p.strict_pass_first = true;
    p.stall_window = 15;
    p.step_shrink = 0.5;
    p.step_tries = 30;
    p.schur_shift_first = 1e-28;
    p.extended_schur = false;
    p.schur_refinement = 0;
    p.adaptive_step_fraction = false;
    p.dual_projection = false;
    p.centre_when_gap_ahead = false;
    p.centre_on_residual_lag = false;
    p.refine_direction = false;
    p.progress_against_best = false;
    p.centring_in_scalar = true;
    return p;
  }
  /// The extended-precision endgame of Solver::solve() (Settings::extended_endgame, Ipm<binary128>):
  /// from the pair of the double run, the first rounded pair that passes ends it, no long double
  /// Schur remedy.
  static IpmPolicy endgame() {
    IpmPolicy p;
    p.start = Start::Warm;
    p.accept_rounded = true;
    p.accept_margin = 1.0;
    p.extended_schur = false;
    p.progress_past_limit = 0.9;
    return p;
  }
};

template <class Scalar>
struct Ipm {
  // ---- types: the iterates in Scalar, the extended Schur matrix in Extended ----
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vec = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using BlockMatrix = IpmBlockMatrix<Scalar>;
  using Term = detail::Term<Scalar>;
  using DenseBlock = detail::DenseBlock<Scalar>;
  using LpBlock = detail::LpBlock<Scalar>;
  using Extended = long double;

  // ---- data (setup) ----
  Index m = 0;
  Index ntot = 0;
  std::vector<BlockSpec> spec;
  std::vector<int> where;  // block k -> index into dense or lp
  std::vector<DenseBlock> dense;
  std::vector<LpBlock> lp;
  Vec c;
  Scalar norm_c = 0.0, norm_F0 = 0.0, max_norm_F = 0.0;

  // ---- iterates and workspace (sized at setup) ----
  Vec x, dx, dxa, rd, rhs, Aty, err;
  Scalar refine_tol = 0.0;  // absolute size of <F_i,dY> - rd worth a refinement step
  Scalar last_refine_error = 0.0;  // ||<F_i,dY> - rd|| after the last direction's refinement
  BlockMatrix X, Y, Xinv, Rp, dX, dY, dXa, dYa, tmp, tmp2;
  std::vector<Eigen::LLT<Mat>> lltX, lltY;
  Mat M;
  Eigen::LLT<Mat> lltM;
  // Extended precision (long double) Schur matrix, switched on for the rest of the solve once the
  // double one is too inaccurate to keep <F_i, dY> = rd_i (see schur_extended()).
  using MatE = Eigen::Matrix<Extended, Eigen::Dynamic, Eigen::Dynamic>;
  using VecE = Eigen::Matrix<Extended, Eigen::Dynamic, 1>;
  bool extended = false;
  bool extended_failed = false;  // tried once and it did not reduce the error: not again
  int extended_since = -1;  // iteration at which `extended` was switched on
  // iteration at which the run stopped to hand its best pair to the orthogonal NT polish instead
  // of switching to the long double Schur matrix (IpmPolicy::stall_window_almost > 0); -1: it did not
  int handed_over = -1;
  MatE ME;
  Eigen::LLT<MatE> lltME;
  Vec solve_schur(const Vec& r) const {
    if (!extended) return lltM.solve(r);
    return lltME.solve(r.template cast<Extended>()).template cast<Scalar>();
  }
  // The eigenvalues that only size a step or measure growth (max_step, run()): in Scalar up to long
  // double, in double for binary128 (software eigenproblems would cost more than the rest of an
  // iteration; definiteness of the new iterate is then checked by its Cholesky factor in Scalar).
  using EigScalar = std::conditional_t<(ScalarTraits<Scalar>::digits > 64), double, Scalar>;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<EigScalar, Eigen::Dynamic, Eigen::Dynamic>> eig;
  int regularisations = 0;

  void build(const Problem& p);
  void attach_factors(const Problem& p);
  void apply_A(const Vec& y, BlockMatrix& out) const;          // out = sum y_i F_i
  void adjoint(const BlockMatrix& G, Vec& out) const;          // out_i = <F_i, sym(G)>
  Scalar f0_dot(const BlockMatrix& G) const;                   // <F_0, G>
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
  void direction(Scalar sigma_mu, bool corrector, Vec& dxo, BlockMatrix& dXo, BlockMatrix& dYo);
  Scalar max_step(const std::vector<Eigen::LLT<Mat>>& llt, const BlockMatrix& V,
                  const BlockMatrix& dV);
  bool factor_iterates();
  void build_gram();
  bool project_dual();
  Scalar polish_primal_certificate(BlockMatrix& Yc);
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
  // ---- counted work (the deterministic cost cap of the endgame, Settings::extended_endgame_cost) ----
  // Flops of the iterations made, by the model below, in double-flop equivalents (a flop in Scalar
  // counts ScalarTraits<Scalar>::flop_cost, a long double flop of the extended Schur matrix
  // ScalarTraits<long double>::flop_cost); summed over every run() of this object, never reset by it.
  double work = 0.0;
  bool work_capped = false;  // the last run() stopped at IpmPolicy::work_limit
  // One iteration with the current kernels: the Schur matrix (the setup's per-term flop estimate,
  // or the extended F1 build), its Cholesky (m^3 / 3), and per dense block of size n ~14 n^3 for
  // the factors and inverse of X and Y, the two directions and the step lengths (the same model
  // as quad_iteration_flops); LP blocks ~(2 + pairs) per position.
  [[nodiscard]] double iteration_work() const {
    const auto mm = static_cast<double>(m);
    double f = 0.0, schur = 0.0;
    for (const auto& D : dense) {
      const auto nn = static_cast<double>(D.n);
      f += 14.0 * nn * nn * nn;
      for (const auto& t : D.terms) schur += t.cost;
    }
    for (const auto& L : lp)
      for (const auto& list : L.at) {
        const auto k = static_cast<double>(list.size());
        schur += k * (k + 1.0) / 2.0;
        f += 14.0;
      }
    const double s = ScalarTraits<Scalar>::flop_cost;
    if (extended) return s * f + ScalarTraits<Extended>::flop_cost * (extended_build_flops() + mm * mm * mm / 3.0);
    return s * (f + schur + mm * mm * mm / 3.0);
  }
  // The dual projection (project_dual): one Gram-type Schur pass and its Cholesky.
  [[nodiscard]] double projection_work() const {
    double schur = 0.0;
    for (const auto& D : dense)
      for (const auto& t : D.terms) schur += t.cost;
    const auto mm = static_cast<double>(m);
    return ScalarTraits<Scalar>::flop_cost * (schur + mm * mm * mm / 3.0);
  }
  [[nodiscard]] bool extended_affordable() const {
    return policy.extended_schur && extended_build_flops() <= kExtendedFlops;
  }
  void run(const Settings& st, Result& res);  // the method from the default start
  // run() from the pair (x, X, Y) of `from` (IpmPolicy::Start::Warm), the policy otherwise kept:
  // Solver::solve()'s resume of a run that handed over to the polish, its iterations numbered from
  // first_iter and timed from elapsed_s (the time limit of st counts from the solve's start).
  // growth_X / growth_Y stay those of the earlier run (a warm start has no start scale to grow from).
  void run_from(const Result& from, const Settings& st, int first_iter, double elapsed_s, Result& res) {
    const IpmPolicy kept = policy;
    const Scalar gX = growth_X, gY = growth_Y;
    policy.start = IpmPolicy::Start::Warm;
    warm_x = from.x;
    warm_X = from.X;
    warm_Y = from.Y;
    first_iteration = first_iter;
    time_offset = elapsed_s;
    Settings st2 = st;
    st2.time_limit_s = st.time_limit_s - elapsed_s;
    run(st2, res);
    time_offset = 0.0;
    policy = kept;
    growth_X = gX;
    growth_Y = gY;
    warm_x = coevo::Vec();
    warm_X = warm_Y = sdp::BlockMatrix();
  }
  void initial_point(Scalar& alpha, Scalar& beta);  // sets x, X, Y; returns CSDP's alpha, beta
  // IpmPolicy::accept_rounded: the current iterate rounded to double and checked on `original`
  // (check_solution at the tolerances of st, SolutionCheck::Y_psd_within_rounding, Cholesky of the
  // rounded X, and of the rounded Y unless IpmPolicy::cholesky_of_rounded_Y is off).
  // Returns whether it passed (then `out` holds it, Solved, residuals from the check); *indefinite
  // tells whether the rounded X or Y failed its cone test.
  // *sign_indefinite (if given): the rounded X or Y fails its Cholesky or the computed lambda_min(Y)
  // is negative (the old re-solve's test).
  bool rounded_pair_passes(const Settings& st, Result& out, bool* indefinite, bool* sign_indefinite = nullptr) const;
  // The current iterate rounded to double, checked on `original`: checked_tolerance_merit (resolve.hpp).
  [[nodiscard]] double rounded_checked_merit(const Settings& st) const;
  // Initial point X0 = start_X * 10 beta I, Y0 = start_Y * 10 alpha I (1 = CSDP's start; the
  // restart of Solver::solve() raises them, see there). After run(): how far the returned iterate
  // outgrew that start, lambda_max(X) / lambda(X0) and lambda_max(Y) / lambda(Y0) over all blocks.
  Scalar start_X = 1.0, start_Y = 1.0;
  Scalar growth_X = 0.0, growth_Y = 0.0;
  // Number given to the first iterate of run() in the log and the callback: a later run of the
  // same solve() continues the numbering of the earlier ones.
  int first_iteration = 0;
  double time_offset = 0.0;  // added to IterationInfo::time_s (the time of the earlier runs)
  coevo::Vec warm_x;             // IpmPolicy::Start::Warm: the start (x, X, Y), in double
  sdp::BlockMatrix warm_X, warm_Y;
  IpmPolicy policy;          // the default: Solver's run
  Problem original;                           // kept for the rescaling fallback
  Eigen::LLT<Mat> lltG;  // Gram matrix G_ij = <F_i, F_j> (for the dual projection)
  bool gram_built = false, gram_ok = false;
};

// Compiled once, in src/sdp/ipm.cpp.
extern template struct Ipm<double>;
extern template struct Ipm<long double>;
#if defined(__SIZEOF_FLOAT128__)
extern template struct Ipm<binary128>;
#endif

}  // namespace coevo::sdp::detail
