// Homogeneous self-dual embedding of the SDPA pair (issue 17 item 3; docs/sdp.md, "Ill-posed hinf"):
// an interior-point method (dense iterates, the Schur kernels of detail::Ipm) on
//
//   A*(x) - tau F_0 - X = 0,   A(Y) - tau c = 0,   <F_0, Y> - c'x - kappa = 0,
//   X, Y ⪰ 0,  tau, kappa >= 0,        (A*(x) = sum_i x_i F_i,  A(Y)_i = <F_i, Y>)
//
// from x = 0, X = Y = I, tau = kappa = 1, infeasible path-following on the homogeneous system
// (residuals shrink with mu, Xu-Hung-Ye's simplified embedding: no extra variable theta), HKM
// direction, Mehrotra predictor-corrector, one step length for all variables. (x, Y) / tau is the
// candidate pair of the original problem; it is accepted only when, rounded to double, it passes
// check_solution at the tolerances (X recomputed from x: its and Y's cone violations, the dual
// equations and the objective gap within them).
// The iterates stay bounded even when the primal optimum is at infinity (tau -> 0 instead), which
// is why it is tried, in binary128, after the other runs of Solver::solve() failed on tiny problems
// (and under a cost cap on larger ones); its first iterations run in double and long double
// (staged, hsd_in), where they follow binary128's to 3-4 digits.
//
// hsd_in<S> is defined in src/sdp/hsd.cpp for double, long double and binary128.
#pragma once
#include <cstdio>
#include <limits>
#include <string>

#include "coevo/sdp/detail/scalar_traits.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

struct HsdOutcome {
  /// True when an iterate's (x, Y) / tau, rounded to double, passed check_solution at the
  /// tolerances of `st`: then `result` holds it (Status::Solved, numbers recomputed in double).
  bool accepted = false;
  Result result;
  int iterations = 0;
  double last_tau = 0.0;       ///< tau of the last iterate (-> 0: no optimal pair is attained)
  double last_kappa = 0.0;     ///< kappa of the last iterate (-> 0 too: no infeasibility certificate either)
  double best_merit = 0.0;     ///< worst checked error / its tolerance of the best rounded pair seen
  /// The rounded pair with the smallest checked merit seen, also when none passed (the best
  /// checked iterate of issue 17 item 3; Solver::solve() returns it when it beats the other runs'):
  /// Status::AlmostSolved when every checked error is within st.reduced_factor times its tolerance,
  /// else Status::NumericalError; numbers recomputed in double. Empty x before the first finite check.
  Result best;
  int best_iteration = -1;     ///< the embedding iteration of `best`
  double best_tau = 0.0;       ///< tau there
  std::string why;             ///< why it stopped
  bool interrupted = false;    ///< Settings::callback returned false (then never accepted)
  double work = 0.0;           ///< counted work of its iterations (Ipm<S>::iteration_work each)
  bool work_capped = false;    ///< it stopped at its cost cap (see hsd_in)
  bool beyond_cap = false;     ///< it made iterations beyond work_limit because it was still progressing
  std::string stages;          ///< the arithmetic of its iterations, e.g. "double 17, long double 8, binary128 26"
};

/// The embedding solved in arithmetic S (double, long double or binary128); at most st.max_iter
/// iterations. Stops on a passing pair; after 15 iterations without a 10% better checked pair, or
/// after a collapse of its pairs (kHsdCollapseIterations); on a failed factorisation; at
/// st.time_limit_s (from elapsed_s); or at its cost cap: before an iteration that would take its
/// counted work above work_limit (double-flop equivalents, the model of Ipm<S>::iteration_work:
/// deterministic) unless its best checked merit fell by kHsdProgressFactor over the last
/// kHsdProgressWindow iterations, and in any case before kHsdHardCap x work_limit (a
/// progress-based cap: docs/sdp.md, "hinf: the last instances").
/// staged (S wider than double): the first iterations run in double and then long double, each
/// while the relative residual of its Newton direction in the linearised dual equations stays
/// within kHsdStageSwitchError (and it does not fail), the iterate then widened and continued in S;
/// one sequence of iterations, one check per iteration. The log and callback number its
/// iterations from first_iteration. The Schur matrix and A, A* come from the kernels of Ipm<S>;
/// the iterates are dense per block.
template <class S>
HsdOutcome hsd_in(const Problem& p, const Settings& st, int first_iteration = 0, double elapsed_s = 0.0,
                  double work_limit = std::numeric_limits<double>::infinity(), bool staged = true);

/// Counted work of one iteration of hsd_in<S> on p (double-flop equivalents, the model its
/// work_limit is checked against). Defined for binary128.
template <class S>
double hsd_iteration_work(const Problem& p);

/// Iterations the binary128 embedding typically needs on the ill-posed hinf LMIs (measured 40-75,
/// docs/sdp.md): Solver::solve() does not start it under a cap that affords fewer.
inline constexpr int kHsdTypicalIterations = 40;

/// The progress-based cost cap of hsd_in (measured, docs/sdp.md "hinf: the last instances"): past
/// work_limit it continues while the best checked merit fell by kHsdProgressFactor over the last
/// kHsdProgressWindow iterations (the embedding's pace near the end: 2-4x per 5 iterations), up to
/// kHsdHardCap x work_limit.
inline constexpr int kHsdProgressWindow = 5;
inline constexpr double kHsdProgressFactor = 2.0;
inline constexpr double kHsdHardCap = 4.0;
/// The staged embedding's switch to the next wider arithmetic: where its direction's relative
/// residual |A(dY) - dtau c + eta Rd| / (|A(dY)| + |dtau c| + |eta Rd|) exceeds this (measured:
/// double's iterates leave binary128's by 1e-3 where it reaches 1e-4 .. 3e-4; docs/sdp.md).
inline constexpr double kHsdStageSwitchError = 1e-8;
/// The embedding stops when kHsdCollapseIterations iterations in a row have a checked merit above
/// kHsdCollapseFactor x the best so far (tau collapsing at fixed kappa near the end: measured, on
/// 185 staged runs of generated hinf LMIs no best pair came after such a run of iterations;
/// docs/sdp.md "hinf: the last instances"), else after 15 iterations without a 10% better pair.
inline constexpr int kHsdCollapseIterations = 3;
inline constexpr double kHsdCollapseFactor = 100.0;

/// The embedding starts at tau = kappa = 1. Where it stops with both at or below kIllPosedTauKappa,
/// the maximally complementary solution it tends to has tau = kappa = 0 (de Klerk, Roos and Terlaky
/// 1997): no optimal pair with zero gap is attained and no improving ray certifies infeasibility,
/// i.e. the optimum is approached only at infinity, or there is a positive duality gap, or the
/// problem is weakly infeasible. (Measured at the stop on the generated hinf instances that end
/// below optimal: tau 3e-14 .. 3e-15, kappa 2e-16 .. 1e-14; docs/sdp.md "Classes against CSDP's".)
inline constexpr double kIllPosedTauKappa = 1e-10;

/// The diagnosis Solver::solve() appends to its message when the embedding ran, did not pass and
/// stopped with tau and kappa both near 0; empty otherwise.
inline std::string ill_posed_note(const HsdOutcome& h) {
  if (!(h.last_tau > 0.0 && h.last_tau <= kIllPosedTauKappa && h.last_kappa >= 0.0 && h.last_kappa <= kIllPosedTauKappa))
    return {};
  char buf[96];
  std::snprintf(buf, sizeof buf, "tau = %.1e, kappa = %.1e", h.last_tau, h.last_kappa);
  return std::string(" (diagnosis: the problem looks ill-posed: the self-dual embedding's tau and kappa both fell from 1 "
                     "to ~0 (") +
         buf +
         " at its stop), so no optimal pair is attained at a finite size and no certificate of infeasibility "
         "exists: an optimum approached only as x or Y grows without bound, a positive duality gap or a weakly "
         "infeasible problem; the values returned are approximate (docs/sdp.md \"Ill-posed hinf\"))";
}

extern template HsdOutcome hsd_in<double>(const Problem&, const Settings&, int, double, double, bool);
extern template HsdOutcome hsd_in<long double>(const Problem&, const Settings&, int, double, double, bool);
#if defined(__SIZEOF_FLOAT128__)
extern template HsdOutcome hsd_in<binary128>(const Problem&, const Settings&, int, double, double, bool);
extern template double hsd_iteration_work<binary128>(const Problem&);
#endif

}  // namespace coevo::sdp::detail
