// The interior-point loop (detail/ipm.hpp): start, residuals, termination checks, predictor,
// centring, corrector, step; named checkpoints where it retries or stops.
#pragma once
#include "coevo/sdp/detail/ipm.hpp"

namespace coevo::sdp::detail {

template <class Scalar>
void Ipm<Scalar>::run(const Settings& st, Result& res) {
  Ipm& w = *this;
  Timer timer;
  const double setup_time = res.info.setup_time_s;
  res = Result{};
  res.info.setup_time_s = setup_time;
  w.regularisations = 0;
  w.classic_only = false;
  w.extended = false;
  w.extended_failed = false;
  w.extended_since = -1;
  w.handed_over = -1;
  w.refine_tol = 0.1 * st.eps_feas * (1.0 + w.norm_c);
  w.forced = st.schur_kernel;
  w.work_capped = false;

  // Start: x = 0, Y = 10 alpha start_Y I, X = 10 beta start_X I (detail/ipm_start.hpp).
  const Scalar n = static_cast<Scalar>(std::max<Index>(w.ntot, 1));
  Scalar alpha = 0.0, beta = 0.0;
  w.initial_point(alpha, beta);

  // best iterate (by the largest of the three relative errors)
  double best_merit = std::numeric_limits<double>::infinity();
  double progress_merit = best_merit;  // the merit 10% progress is measured against (stall window)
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
  const int kStallIterations = w.policy.stall_window;
  // IpmPolicy::accept_rounded: the last iterate whose rounded pair passed the check.
  Result candidate;
  bool have_candidate = false;
  bool have_strict = false;  // IpmPolicy::strict_pass_first: a candidate passed the old sign test
  auto met_with_margin = [&w] {
    return "tolerances met in " + std::string(ScalarTraits<Scalar>::name) + " with " +
           fmt("%g", 1.0 / w.policy.accept_margin) + "x margin and by the rounded pair";
  };
  int candidate_it = 0;
  Status stop = Status::Unsolved;
  std::string why;

  // lambda_max(X) / lambda(X0) and lambda_max(Y) / lambda(Y0) of the current iterate, over all
  // blocks; growth_X / growth_Y keep the largest value seen at the points where it is measured.
  w.growth_X = 0.0;
  w.growth_Y = 0.0;
  auto measure_growth = [&] {
    const Scalar x0 = 10.0 * beta * w.start_X, y0 = 10.0 * alpha * w.start_Y;
    for (std::size_t k = 0; k < w.spec.size(); ++k) {
      Scalar lx = 0.0, ly = 0.0;
      if (w.spec[k].kind == BlockKind::Diagonal) {
        lx = w.X.blocks[k].maxCoeff();
        ly = w.Y.blocks[k].maxCoeff();
      } else if (w.X.blocks[k].size() > 0) {
        w.eig.compute(w.X.blocks[k].template cast<EigScalar>(), Eigen::EigenvaluesOnly);
        lx = static_cast<Scalar>(w.eig.eigenvalues().maxCoeff());
        w.eig.compute(w.Y.blocks[k].template cast<EigScalar>(), Eigen::EigenvaluesOnly);
        ly = static_cast<Scalar>(w.eig.eigenvalues().maxCoeff());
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

  // IpmPolicy::progress_past_limit: the checked merit at its last 10% progress and that iteration
  double checked_ref = std::numeric_limits<double>::quiet_NaN();  // merit at the last progress (first: the start's)
  int checked_last_progress = std::numeric_limits<int>::min() / 2;  // (none yet)
  constexpr int kPastLimitWindow = 3;
  int past_limit = 0;  // iterations started past IpmPolicy::work_limit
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
      const bool project = st.dual_projection && w.policy.dual_projection && dinf > 0.1 * st.eps_feas && dinf < 1e-4 &&
                           w.work + w.projection_work() <= w.policy.work_limit;
      if (project) w.work += w.projection_work();
      if (project && w.project_dual()) {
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
    // IpmPolicy::centring_in_scalar: mu = <X, Y> / n in Scalar, for sigma and the target sigma mu.
    Scalar mu_s = 0.0;
    if (w.policy.centring_in_scalar) {
      for (std::size_t k = 0; k < w.spec.size(); ++k) mu_s += w.X.blocks[k].cwiseProduct(w.Y.blocks[k]).sum();
      mu_s /= n;
    }
    IterationInfo ii;
    ii.iteration = w.first_iteration + it;
    if (it == 0) {
      mu0 = mu;
      pinf0 = std::max(static_cast<double>(std::sqrt(rp2) / (1.0 + w.norm_F0)), 1e-300);
      dinf0 = std::max(static_cast<double>(w.rd.norm() / (1.0 + w.norm_c)), 1e-300);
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
    ii.time_s = w.time_offset + timer.seconds();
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
    if (merit < 0.9 * progress_merit) {
      last_progress = it;
      progress_merit = merit;
    }
    if (w.policy.progress_against_best) progress_merit = std::min(progress_merit, merit);
    if (merit < best_merit) {
      best_merit = merit;
      best_x = w.x;
      best_X = w.X;
      best_Y = w.Y;
      best_info = res.info;
    }
    if (w.policy.accept_rounded) {
      // Checkpoint (re-solve): the iterate counts only through its pair rounded to double. The
      // first passing one with margin (accept_margin: 100x) here ends the run; an iterate that rounds to an
      // indefinite X or Y after a passing one ends it with that one.
      if (merit <= 1.0 && w.policy.strict_pass_first) {
        // IpmPolicy::strict_pass_first: once a pair passed the old re-solve's sign test too
        // (computed lambda_min(Y) >= 0, Cholesky of X and Y), the old rule: only such pairs are kept,
        // and the first later iterate failing the sign test ends the run. Before that a pair that
        // passes with Y's rounding allowance only is kept, and the rule above applies to it.
        bool indefinite = false, sign_indefinite = false;
        Result trial;
        const bool passes = w.rounded_pair_passes(st, trial, &indefinite, &sign_indefinite);
        const bool strict = passes && !sign_indefinite;
        if (strict || (passes && !have_strict)) {
          candidate = std::move(trial);
          have_candidate = true;
          have_strict = have_strict || strict;
          candidate_it = it;
          if (merit <= w.policy.accept_margin) {
            stop = Status::Solved;
            why = met_with_margin();
            break;
          }
        } else if (have_strict ? sign_indefinite : (have_candidate && indefinite)) {
          stop = Status::Solved;
          why = have_strict ? "the next iterate rounds to an X or Y that fails its Cholesky or has a negative computed eigenvalue"
                            : "the next iterate rounds to an indefinite X or Y";
          break;
        }
      } else if (merit <= 1.0) {
        bool indefinite = false;
        if (w.rounded_pair_passes(st, candidate, &indefinite)) {
          have_candidate = true;
          candidate_it = it;
          if (merit <= w.policy.accept_margin) {
            stop = Status::Solved;
            why = met_with_margin();
            break;
          }
        } else if (have_candidate && indefinite) {
          stop = Status::Solved;
          why = "the next iterate rounds to an indefinite X or Y";
          break;
        }
      }
    } else if (merit <= 1.0) {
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
          to_double_blocks(std::move(Yc), res.certificate_Y);
          break;
        }
      }
    }
    // (D) infeasible: sum x_i F_i = X + F_0 + Rp ⪰ F_0 + Rp with c^T x -> -inf.
    if (pobj < 0.0 && (w.norm_F0 + std::sqrt(rp2)) / (-pobj) <= st.eps_infeas) {
      stop = Status::DualInfeasible;
      why = "dual infeasible: certificate x with c^T x = -1, lambda_min(sum x_i F_i) >= " +
            fmt("%.2e", -(w.norm_F0 + std::sqrt(rp2)) / (-pobj));
      res.certificate_x = (w.x / static_cast<Scalar>(-pobj)).template cast<double>();
      break;
    }
    const int stall_window = w.policy.stall_window_almost > 0 && best_merit <= st.reduced_factor
                                 ? std::min(kStallIterations, w.policy.stall_window_almost)
                                 : kStallIterations;
    if (it - last_progress >= stall_window) {
      finish_with_best(Status::Stalled, "no 10% progress of the worst relative error in " +
                                            std::to_string(stall_window) + " iterations");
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
    // (IpmPolicy::progress_past_limit: the stall rule on the checked merit, progress = a merit
    // below f x the one of the last progress, within the last kPastLimitWindow iterations)
    const double f = w.policy.progress_past_limit;
    if (f > 0.0) {
      // (the start's merit is the reference, not a progress: a run that never gains stops at the limit)
      const double checked = w.rounded_checked_merit(st);
      if (it > 0 && checked < f * checked_ref) {
        checked_ref = checked;
        checked_last_progress = it;
      }
      if (it == 0) checked_ref = checked;
    }
    const bool progressing = f > 0.0 && it - checked_last_progress < kPastLimitWindow;
    if (w.work + w.iteration_work() > w.policy.work_limit && !progressing) {
      // Checkpoint: the counted work of the next iteration would exceed IpmPolicy::work_limit (and,
      // with progress_past_limit, the last iteration did not cut the checked merit by that factor).
      w.work_capped = true;
      finish_with_best(Status::MaxIterations, "work cap of " + fmt("%.3g", w.policy.work_limit) +
                                                  " flops reached (counted, double-flop equivalents)" +
                                                  (past_limit > 0 ? "; went on past it for " + std::to_string(past_limit) +
                                                                        " iterations while the checked merit fell by >= " +
                                                                        fmt("%g", 100.0 * (1.0 - f)) + "% within every " +
                                                                        std::to_string(kPastLimitWindow) + " iterations"
                                                                  : std::string()));
      break;
    }
    if (w.work + w.iteration_work() > w.policy.work_limit) {
      ++past_limit;
      if (st.verbose)
        coevo::log_stream(st.log) << "    (past the work cap: the checked merit fell to " << fmt("%.3g", checked_ref)
                                  << " x the tolerances at iteration " << w.first_iteration + checked_last_progress
                                  << ", going on)\n";
    }

    // Beyond kExtendedCheapFlops one extended iteration costs ~0.4-1.2 s (control-type LMIs with
    // blocks of 40-50): there the extended matrix gets kExtendedCostlyIterations iterations to
    // finish, then the solve returns to double for good.
    if (w.extended && w.extended_build_flops() > Ipm::kExtendedCheapFlops &&
        it - w.extended_since >= Ipm::kExtendedCostlyIterations) {
      // (the double direction had already stopped reducing the dual residual when the extended
      // matrix was switched on, so the run ends here with its best iterate)
      finish_with_best(Status::Stalled, "the extended-precision Schur complement did not finish within " +
                                            std::to_string(Ipm::kExtendedCostlyIterations) +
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
          w.extended_flops() <= Ipm::kExtendedEarlyFlops))) {
      // The double Schur solve no longer meets <F_i, dY> = rd_i to the tolerance even after
      // refinement against the true residual: switch to the extended-precision Schur matrix for
      // the rest of the solve and redo this predictor with it. Either in the endgame (gap within
      // reduced_factor x eps_gap) or, at any gap, once the error is a tenth of a dual residual
      // that still exceeds its tolerance: the direction then no longer reduces the dual residual
      // and the steps collapse (hinf2 from iteration 16: error 1e-3 against ||rd|| = 5e-6,
      // rcond(M) 2e-18, step lengths 4e-3).
      if (w.policy.stall_window_almost > 0 && best_merit <= st.reduced_factor &&
          ii.rel_gap <= st.reduced_factor * st.eps_gap && w.work >= w.policy.handover_min_work) {
        // With an AlmostSolved pair in hand and the orthogonal NT polish able to start, hand the
        // best pair over to it: it keeps the dual equations at a fraction of the long double Schur
        // matrix's cost (docs/sdp.md "control: the orthogonal NT polish"). Where it fails,
        // Solver::solve() resumes this run from that pair (Ipm::run_from), then the binary128
        // endgame runs as after a long double run (docs/sdp.md, session 15).
        w.handed_over = it;
        finish_with_best(Status::Stalled, "stopped to hand its best pair to the orthogonal NT polish: the double Schur "
                                          "solve no longer meets the dual equations (" +
                                              fmt("%.2e", w.last_refine_error) + " after refinement)");
        break;
      }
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
    const double ap_a = std::min(1.0, static_cast<double>(w.max_step(w.lltX, w.X, w.dXa)));
    const double ad_a = std::min(1.0, static_cast<double>(w.max_step(w.lltY, w.Y, w.dYa)));
    double xy_a = 0.0;
    Scalar xy_a_s = 0.0;
    for (std::size_t k = 0; k < w.spec.size(); ++k) {
      const Scalar t = (w.X.blocks[k] + static_cast<Scalar>(ap_a) * w.dXa.blocks[k]).cwiseProduct(w.Y.blocks[k] + static_cast<Scalar>(ad_a) * w.dYa.blocks[k]).sum();
      xy_a += t;
      xy_a_s += t;
    }
    if (w.policy.centring_in_scalar) {
      // Mehrotra's sigma = (mu_aff / mu)^3 with the ratio taken in Scalar (as the old binary128 loop)
      const double r = mu_s > 0.0 ? static_cast<double>(xy_a_s / n / mu_s) : 0.0;
      sigma = std::clamp(r * r * r, 0.0, 1.0);
    } else {
      const double mu_a = std::max(0.0, static_cast<double>(xy_a / n));
      sigma = std::clamp(std::pow(mu_a / mu, 3.0), 0.0, 1.0);
    }
    // Balance: once the gap is ahead of the infeasibilities, do not shrink mu further (the Schur
    // matrix's conditioning grows like 1/mu and would stall the residuals); keep mu and let the
    // Newton step reduce the residuals by (1 - alpha).
    {
      const double feas = std::max(ii.primal_infeasibility, ii.dual_infeasibility) / st.eps_feas;
      const double gap = ii.rel_gap / st.eps_gap;
      if (w.policy.centre_when_gap_ahead && feas > 1.0 && gap < 1.0) sigma = 1.0;
      // Infeasible-IPM neighbourhood (Kojima-Megiddo-Mizuno): keep the residuals shrinking at
      // least as fast as mu, ||r|| / ||r_0|| <= mu / mu_0; when they lag, centre more.
      const double lag = std::max(ii.primal_infeasibility / pinf0, ii.dual_infeasibility / dinf0) /
                         (mu / mu0);
      if (w.policy.centre_on_residual_lag && lag > 1.0 && feas > 1.0) sigma = std::max(sigma, std::min(1.0, kLagSigma * lag));
      // IpmPolicy::sigma_floor (re-solve): near the tolerances reduce mu by about 3x per step
      // instead of Mehrotra's 10-100x: the window of mu in which the rounded pair meets the gap
      // tolerance and still rounds to positive definite X and Y can be narrower than one full step
      // (hinf2: mu 5.8e-9 passes, the next iterate at 3.2e-10 does not).
      if (merit <= w.policy.sigma_floor_merit) sigma = std::max(sigma, w.policy.sigma_floor);
    }
    // Corrector.
    w.direction(w.policy.centring_in_scalar ? static_cast<Scalar>(sigma) * mu_s : static_cast<Scalar>(sigma * mu), true,
                w.dx, w.dX, w.dY);
    const double ap_max = w.max_step(w.lltX, w.X, w.dX);
    const double ad_max = w.max_step(w.lltY, w.Y, w.dY);
    // Fraction to the boundary: step_to_boundary, raised towards 1 when the predictor could go
    // far (tau = s + 0.9 (1 - s) min(alpha_p_aff, alpha_d_aff), after SDPT3's rule).
    const double tau = w.policy.adaptive_step_fraction
                           ? st.step_to_boundary + 0.9 * (1.0 - st.step_to_boundary) * std::min(ap_a, ad_a)
                           : st.step_to_boundary;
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
    // the step (IpmPolicy: x0.7, at most 10 times; halving 30 times in the re-solve) before giving up.
    w.tmp = w.X;
    w.tmp2 = w.Y;
    bool accepted = false;
    for (int tries = 0; tries < w.policy.step_tries; ++tries) {
      for (std::size_t k = 0; k < w.spec.size(); ++k) {
        w.X.blocks[k] = w.tmp.blocks[k] + step_p * w.dX.blocks[k];
        w.Y.blocks[k] = w.tmp2.blocks[k] + step_d * w.dY.blocks[k];
      }
      if (w.factor_iterates()) {
        accepted = true;
        break;
      }
      step_p *= w.policy.step_shrink;
      step_d *= w.policy.step_shrink;
    }
    if (!accepted) {
      w.X = w.tmp;
      w.Y = w.tmp2;
      finish_with_best(Status::NumericalError,
                       "the step keeps X and Y positive definite only at length < " +
                           fmt("%.2g", std::pow(w.policy.step_shrink, w.policy.step_tries - 1)) +
                           " of the fraction-to-boundary step");
      break;
    }
    w.x += step_p * w.dx;
    w.work += w.iteration_work();
  }

  if (w.policy.accept_rounded && stop != Status::Interrupted) {
    // Re-solve: Solved only with a rounded pair that passed (returned as checked); any other end
    // is no answer (its iterate in Scalar met the tolerances at most unrounded).
    if (have_candidate) {
      const int performed = res.info.iterations;
      const double setup = res.info.setup_time_s;
      why = "tolerances met by the rounded pair of " + std::string(ScalarTraits<Scalar>::name) + " iteration " +
            std::to_string(w.first_iteration + candidate_it) + (stop == Status::Solved ? "; " : ", then: ") + why;
      res = std::move(candidate);
      res.info.iterations = performed;
      res.info.setup_time_s = setup;
      res.status = Status::Solved;
      res.message = why;
      res.info.schur_regularisations = w.regularisations;
      res.info.solve_time_s = timer.seconds();
      measure_growth();
      return;
    }
    if (stop == Status::Solved || stop == Status::AlmostSolved) stop = Status::Stalled;
  }
  res.status = stop;
  res.message = why;
  res.x = w.x.template cast<double>();
  to_double_blocks(w.X, res.X);
  to_double_blocks(w.Y, res.Y);
  res.info.schur_regularisations = w.regularisations;
  res.info.solve_time_s = timer.seconds();
  // How far the iterates outgrew the initial point (for the restart in Solver::solve()): the
  // returned iterate, and the last one when the best was restored (finish_with_best).
  measure_growth();
}

}  // namespace coevo::sdp::detail
