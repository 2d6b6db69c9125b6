// The extended-precision re-solve of Solver::solve() (docs/sdp.md, "Quad precision re-solve"):
// detail::Ipm<binary128> (detail/ipm.hpp) run with IpmPolicy::resolve() from a given start, its
// iterate accepted only through its pair rounded to double and checked independently.
//
// resolve_in<S> is defined in detail/ipm_resolve.hpp and compiled once, in src/sdp/ipm.cpp, for
// double, long double and binary128 (extern below); solve_in_quad_precision is resolve_in<binary128>.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coevo/sdp/detail/scalar_traits.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

struct QuadOutcome {
  /// True when an iterate, rounded to double, passed check_solution at the tolerances of `st`:
  /// then `result` holds it (Status::Solved, residuals recomputed in double).
  bool accepted = false;
  Result result;
  int iterations = 0;
  std::string why;           ///< why it stopped (also when not accepted)
  bool interrupted = false;  ///< Settings::callback returned false (then never accepted)
  /// The best checked pair over the attempts (issue 17 item 3), also when none passed: each
  /// attempt's returned pair, rounded to double, checked by check_solution; the one with the
  /// smallest worst error / tolerance (best_merit) is kept, Status::AlmostSolved when that is
  /// <= st.reduced_factor, else Status::NumericalError, its Info numbers the checked ones. A
  /// restart never discards an earlier attempt's better pair. Empty x when no attempt gave a
  /// finite pair.
  Result best;
  double best_merit = 0.0;
  int best_attempt = -1;  ///< 0 = the run from the given start, 1, 2 = its restarts
};

/// The primal error of a checked pair: max(slack residual, primal cone violation). A pair whose X
/// is recomputed from x (the embedding's, primal_slack) has slack residual 0 and this is its cone
/// violation; a run's X may also be off the recomputed slack. Nothing of either is hidden.
inline double checked_primal_error(const SolutionCheck& c) {
  return std::max(c.slack_residual, c.primal_cone_violation);
}

/// The numbers of a checked pair in `info` (Info or IterationInfo, the same field names):
/// check_solution's objectives and relative gap, primal_infeasibility = checked_primal_error,
/// dual_infeasibility = its dual equation residual (class_by_check, the embedding's pairs in hsd.cpp).
template <class InfoT>
void info_from_check(const SolutionCheck& c, InfoT& info) {
  info.primal_objective = c.primal_objective;
  info.dual_objective = c.dual_objective;
  info.rel_gap = c.rel_gap;
  info.primal_infeasibility = checked_primal_error(c);
  info.dual_infeasibility = c.dual_equation_residual;
}

/// The worst independently checked error of the double pair (x, X, Y) of r relative to its
/// tolerance: check_solution's primal error (checked_primal_error), dual cone violation and dual
/// equations against st.eps_feas, its relative gap against st.eps_gap; +inf when the pair is
/// missing or not finite. (chk, if given, receives the check.)
inline double checked_tolerance_merit(const Problem& p, const Result& r, const Settings& st, SolutionCheck* chk = nullptr) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (r.x.size() != p.num_variables() || r.X.blocks.size() != p.blocks.size() || r.Y.blocks.size() != p.blocks.size() ||
      !r.x.allFinite())
    return inf;
  for (std::size_t k = 0; k < p.blocks.size(); ++k)
    if (!r.X.blocks[k].allFinite() || !r.Y.blocks[k].allFinite()) return inf;
  const SolutionCheck c = check_solution(p, r.x, r.Y, &r.X);
  if (chk) *chk = c;
  return tolerance_merit(c, st.eps_feas, st.eps_gap);
}

/// A pair that did not pass, classed by its check (the accuracy claimed is the one the check
/// proves): Status::AlmostSolved when checked_tolerance_merit <= st.reduced_factor, else
/// Status::NumericalError; r's objectives, gap and infeasibilities become the checked ones
/// (info_from_check).
/// Returns the merit (+inf, r unchanged, when the pair is missing or not finite).
inline double class_by_check(const Problem& p, Result& r, const Settings& st) {
  SolutionCheck chk;
  const double merit = checked_tolerance_merit(p, r, st, &chk);
  if (!std::isfinite(merit)) return merit;
  r.status = merit <= st.reduced_factor ? Status::AlmostSolved : Status::NumericalError;
  info_from_check(chk, r.info);
  return merit;
}

/// Ipm<S> with IpmPolicy::resolve() on p from X0 = start_X I, Y0 = start_Y I, x0 = 0 (HKM,
/// Mehrotra predictor-corrector, the Schur kernels of Solver's run, all in S). Every iterate whose
/// residuals in S meet the tolerances is rounded to double and checked independently
/// (check_solution at the tolerances, Cholesky of the rounded X, Y positive semidefinite within
/// its eigenvalues' rounding, SolutionCheck::Y_psd_within_rounding). Among the passing pairs those
/// that also pass the old sign test (computed lambda_min(Y) >= 0, Cholesky of the rounded Y) come
/// first (IpmPolicy::strict_pass_first): the first of them with 100x margin in S ends the run, the
/// first later iterate that fails the sign test ends it with the last one; otherwise the last
/// passing pair is returned. A run that fails after its iterates outgrew the start tenfold is
/// repeated (at most twice) from ten times the size reached; the best checked pair over those
/// attempts is kept in QuadOutcome::best.
/// st.max_iter bounds the iterations of all runs together; the log and st.callback number them
/// from first_iteration and time them from elapsed_s (both: where an earlier run stopped).
/// Throws coevo::invalid_input for an invalid problem or a start scale that is not finite and > 0.
template <class S>
QuadOutcome resolve_in(const Problem& p, double start_X, double start_Y, const Settings& st,
                       int first_iteration = 0, double elapsed_s = 0.0);

extern template QuadOutcome resolve_in<double>(const Problem&, double, double, const Settings&, int, double);
extern template QuadOutcome resolve_in<long double>(const Problem&, double, double, const Settings&, int, double);
#if defined(__SIZEOF_FLOAT128__)
extern template QuadOutcome resolve_in<binary128>(const Problem&, double, double, const Settings&, int, double);
#endif

/// The re-solve of Solver::solve(): resolve_in<binary128> (long double where the compiler has no
/// binary128).
inline QuadOutcome solve_in_quad_precision(const Problem& p, double start_X, double start_Y, const Settings& st,
                                           int first_iteration = 0, double elapsed_s = 0.0) {
  return resolve_in<binary128>(p, start_X, start_Y, st, first_iteration, elapsed_s);
}

/// Number of mantissa bits of the re-solve's scalar (113 for binary128; 64 where only x87 long
/// double exists).
inline int quad_mantissa_bits() { return ScalarTraits<binary128>::digits; }

/// Floating-point operations of one re-solve iteration on `p`, every block treated as dense and
/// every LP entry as a 1 x 1 block (an upper estimate: the Schur kernels use the sparsity).
double quad_iteration_flops(const Problem& p);

/// Largest quad_iteration_flops that Solver::solve() re-solves in binary128: software binary128
/// runs at ~30-50 MFlop/s, so one iteration costs <= ~15 ms (hinf2: 3.4e4 flops).
inline constexpr double kQuadMaxIterationFlops = 5e5;

/// Largest quad_iteration_flops on which Solver::solve() still runs the binary128 self-dual
/// embedding (not the re-solve), under the cost cap Settings::hsd_cost x the double runs' counted
/// work: the hinf sizes of SDPLIB's hinf10..15 (state dimension 4..9, m = 21..91: <= 6.2e6; one
/// embedding iteration ~30 ms at m = 91), not the control-type LMIs of control3 and up (3e7).
inline constexpr double kQuadAffordableFlops = 1e7;

}  // namespace coevo::sdp::detail
