// The re-solve driver (detail/resolve.hpp) and the rounded-pair check of IpmPolicy::accept_rounded
// (detail/ipm.hpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/detail/resolve.hpp"

namespace coevo::sdp::detail {

// Every block of a double BlockMatrix positive definite (Cholesky; diagonal blocks entry-wise).
inline bool blocks_positive_definite(const std::vector<BlockSpec>& spec, const BlockMatrix& M) {
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (spec[k].kind == BlockKind::Diagonal) {
      if (!(M.blocks[k].minCoeff() > 0.0)) return false;
    } else if (Eigen::LLT<coevo::Mat>(M.blocks[k]).info() != Eigen::Success) {
      return false;
    }
  }
  return true;
}

// Independent check of the double rounding (tests the rounded pair, not the loop that made it).
template <class Scalar>
bool Ipm<Scalar>::rounded_pair_passes(const Settings& st, Result& out, bool* indefinite, bool* sign_indefinite) const {
  coevo::Vec xd = x.template cast<double>();
  sdp::BlockMatrix Xd, Yd;
  to_double_blocks(X, Xd);
  to_double_blocks(Y, Yd);
  const SolutionCheck chk = check_solution(original, xd, Yd, &Xd);
  const bool pd_X = blocks_positive_definite(spec, Xd);
  // Y's Cholesky is computed also when the policy does not ask it (the log, *sign_indefinite).
  const bool ask_pd_Y = policy.cholesky_of_rounded_Y;
  const bool pd_Y = blocks_positive_definite(spec, Yd);
  *indefinite = !pd_X || (ask_pd_Y && !pd_Y) || !chk.Y_psd_within_rounding;
  if (sign_indefinite) *sign_indefinite = !pd_X || !pd_Y || !(chk.min_lambda_Y >= 0.0);
  auto meets_tolerances = [&](const SolutionCheck& c) {
    return c.slack_residual <= st.eps_feas && c.dual_equation_residual <= st.eps_feas && c.rel_gap <= st.eps_gap &&
           c.primal_cone_violation <= st.eps_feas;
  };
  // Y's cone test: every computed lambda_min is >= -n u ||Y_k||_F (the eigensolver's own error
  // bound: a smaller negative value is the rounding of a Y that is singular at the optimum, not a
  // negative direction; SolutionCheck::Y_psd_within_rounding) and, unless the policy says
  // otherwise, the Cholesky of the rounded Y succeeds. The re-solve does not ask the Cholesky: where
  // lambda_min(Y) / ||Y|| is below u its success is a coin toss of the rounding (near_dependent_8,
  // quad iteration 68: lambda_min +7.6e-11 at ||Y||_F = 2.4e6, allowance 2.1e-9, Cholesky fails;
  // docs/sdp.md "Which iterate the re-solve returns"). X's Cholesky is asked as in the old
  // re-solve (it ends hinf1's and scaled_1e3's re-solves, see there).
  const bool pass = meets_tolerances(chk) && !*indefinite;
  if (st.verbose) {
    char line[240];
    std::snprintf(line, sizeof line,
                  "    (rounded to double: rel-gap %.2e, p-infeas %.2e, d-infeas %.2e, X %s, Y %s%s, "
                  "lambda_min(Y) %.2e)\n",
                  chk.rel_gap, chk.slack_residual, chk.dual_equation_residual, pd_X ? "PD" : "not PD",
                  pd_Y ? "PD" : "not PD", ask_pd_Y ? "" : " (Cholesky not asked)", chk.min_lambda_Y);
    coevo::log_stream(st.log) << line;
  }
  if (!pass) return false;
  out = Result{};
  out.status = Status::Solved;
  out.x = std::move(xd);
  out.X = std::move(Xd);
  out.Y = std::move(Yd);
  info_from_check(chk, out.info);
  out.info.mu = chk.complementarity / static_cast<double>(std::max<Index>(ntot, 1));
  return true;
}

// IpmPolicy::progress_past_limit: checked_tolerance_merit of the current iterate rounded to double.
template <class Scalar>
double Ipm<Scalar>::rounded_checked_merit(const Settings& st) const {
  Result r;
  r.x = x.template cast<double>();
  to_double_blocks(X, r.X);
  to_double_blocks(Y, r.Y);
  return checked_tolerance_merit(original, r, st);
}

template <class S>
QuadOutcome resolve_in(const Problem& p, double start_X, double start_Y, const Settings& st, int first_iteration,
                       double elapsed_s) {
  p.validate();
  if (!(start_X > 0 && start_Y > 0) || !std::isfinite(start_X) || !std::isfinite(start_Y))
    throw invalid_input("solve_in_quad_precision: the start scales must be finite and > 0, got " +
                        fmt("%.3g", start_X) + " and " + fmt("%.3g", start_Y));
  Timer clock;
  Ipm<S> w;
  w.build(p);
  w.original = p;
  w.policy = IpmPolicy::resolve();
  // As in Solver::solve(): when a run fails after its iterates outgrew the start tenfold, start
  // again at ten times the size reached (at most twice). st.max_iter bounds all runs together.
  QuadOutcome out;
  int iterations = 0;
  std::string restarts;
  for (int attempt = 0; attempt < 3; ++attempt) {
    Settings sa = st;
    sa.time_limit_s = st.time_limit_s - clock.seconds();
    sa.max_iter = st.max_iter - iterations;
    w.start_X = start_X;
    w.start_Y = start_Y;
    w.first_iteration = first_iteration + iterations;
    w.time_offset = elapsed_s + clock.seconds();
    Result r;
    w.run(sa, r);
    out.interrupted = r.status == Status::Interrupted;
    out.accepted = r.status == Status::Solved;
    out.why = r.message;
    iterations += r.info.iterations;
    r.info.iterations = iterations;  // earlier attempts count too
    out.iterations = iterations;
    if (!out.accepted && !out.interrupted) {
      // the best checked pair over the attempts: a restart does not discard a better earlier pair
      Result classed = r;
      const double merit = class_by_check(p, classed, st);
      if (std::isfinite(merit) && (out.best_attempt < 0 || merit < out.best_merit)) {
        out.best = std::move(classed);
        out.best_merit = merit;
        out.best_attempt = attempt;
      }
    }
    out.result = std::move(r);
    // lambda_max of the last iterate (growth_* is relative to the start, X0 = start_X I)
    const double gx = static_cast<double>(w.growth_X) * start_X, gy = static_cast<double>(w.growth_Y) * start_Y;
    const bool grew = std::isfinite(gx) && std::isfinite(gy) && std::max(gx / start_X, gy / start_Y) >= 10.0;
    if (out.accepted || out.interrupted || !grew || attempt == 2 || iterations >= st.max_iter ||
        clock.seconds() >= st.time_limit_s)
      break;
    start_X = 10.0 * std::max(gx, start_X);
    start_Y = 10.0 * std::max(gy, start_Y);
    restarts += "; the run from the previous start stopped (" + out.why + ") after outgrowing it, restarted from X0 = " +
                fmt("%.3g", start_X) + " I, Y0 = " + fmt("%.3g", start_Y) + " I";
  }
  out.why += restarts;
  return out;
}

}  // namespace coevo::sdp::detail
