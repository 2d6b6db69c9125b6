// Definitions of detail/dense_ipm.hpp: the scalar-generic dense interior-point method.
//
// A plain dense implementation written for clarity rather than speed: the problems it is used on
// have a few dozen rows. The scalar S enters through DenseMat<S> (detail/dense_kernels.hpp) and
// ScalarTraits<S> (detail/scalar_traits.hpp); the step-length eigenvalues are taken in double
// (they only decide how far to step; definiteness of the new iterate is then verified by a
// Cholesky factorization in S).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/dense_ipm.hpp"
#include "coevo/sdp/detail/dense_kernels.hpp"
#include "coevo/sdp/detail/dense_problem.hpp"

namespace coevo::sdp::detail {

inline std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// One run from X0 = start_X I, Y0 = start_Y I, at most st.max_iter iterations; the log and the
// callback number its iterations from first_iteration and time them from elapsed_s plus `clock`.
// *grown_X / *grown_Y receive lambda_max of the last iterate.
template <class S>
DenseIpmOutcome dense_run(const Problem& p, double start_X, double start_Y, const Settings& st, int first_iteration,
                          double elapsed_s, const Timer& clock, double* grown_X, double* grown_Y);

template <class S>
DenseIpmOutcome solve_dense_ipm(const Problem& p, double start_X, double start_Y, const Settings& st,
                                int first_iteration, double elapsed_s) {
  p.validate();
  if (!(start_X > 0 && start_Y > 0) || !std::isfinite(start_X) || !std::isfinite(start_Y))
    throw invalid_input("solve_dense_ipm: the start scales must be finite and > 0, got " + fmt_g(start_X) +
                        " and " + fmt_g(start_Y));
  // As in Solver::solve(): when a run fails after its iterates outgrew the start tenfold, start
  // again at ten times the size reached (at most twice). st.max_iter bounds all runs together.
  Timer clock;
  DenseIpmOutcome out;
  int iterations = 0;
  std::string restarts;
  for (int attempt = 0; attempt < 3; ++attempt) {
    double gx = 0.0, gy = 0.0;
    Settings sa = st;
    sa.time_limit_s = st.time_limit_s - clock.seconds();
    sa.max_iter = st.max_iter - iterations;
    out = dense_run<S>(p, start_X, start_Y, sa, first_iteration + iterations, elapsed_s, clock, &gx, &gy);
    if (out.accepted) out.result.info.iterations += iterations;  // earlier attempts count too
    iterations += out.iterations;
    out.iterations = iterations;
    const bool grew = std::isfinite(gx) && std::isfinite(gy) && std::max(gx / start_X, gy / start_Y) >= 10.0;
    if (out.accepted || out.interrupted || !grew || attempt == 2 || iterations >= st.max_iter || clock.seconds() >= st.time_limit_s)
      break;
    start_X = 10.0 * std::max(gx, start_X);
    start_Y = 10.0 * std::max(gy, start_Y);
    restarts += "; the run from the previous start stopped (" + out.why + ") after outgrowing it, restarted from X0 = " +
                fmt_g(start_X) + " I, Y0 = " + fmt_g(start_Y) + " I";
  }
  out.why += restarts;
  return out;
}

template <class S>
DenseIpmOutcome dense_run(const Problem& p, double start_X, double start_Y, const Settings& st, int first_iteration,
                          double elapsed_s, const Timer& clock, double* grown_X, double* grown_Y) {
  DenseIpmOutcome out;
  Timer timer;
  const DenseProblem<S> q(p);
  const int m = q.m;
  const std::size_t nb = q.size.size();
  const S n = S(std::max(q.ntot, 1));

  S norm_F0 = 0, norm_c = 0;
  {
    DenseBlocks<S> F0 = q.zeros();
    q.scatter(0, 1, F0);
    norm_F0 = ScalarTraits<S>::sqrt(blocks_dot(F0, F0));
    for (const S ci : q.c) norm_c += ci * ci;
    norm_c = ScalarTraits<S>::sqrt(norm_c);
  }

  std::vector<S> x(static_cast<std::size_t>(m), S(0));
  DenseBlocks<S> X, Y;
  for (int s : q.size) {
    X.push_back(identity(s, S(start_X)));
    Y.push_back(identity(s, S(start_Y)));
  }

  const double gamma = st.step_to_boundary;
  const int max_iterations = st.max_iter;
  constexpr int kStallIterations = 15;
  constexpr double kEndgameScore = 100.0;
  constexpr double kEndgameSigma = 0.3;
  double best_score = std::numeric_limits<double>::infinity();
  int last_progress = 0;
  double step_p = 0, step_d = 0, sigma_used = 0;
  bool have_candidate = false;
  int candidate_it = 0;

  for (int it = 0;; ++it) {
    // ---- residuals at the current iterate ----
    DenseBlocks<S> Rp = q.zeros();  // sum x_i F_i - F_0 - X
    q.scatter(0, -1, Rp);
    for (int i = 0; i < m; ++i) q.scatter(static_cast<std::size_t>(i) + 1, x[static_cast<std::size_t>(i)], Rp);
    for (std::size_t k = 0; k < nb; ++k) axpy(-1, X[k], Rp[k]);
    std::vector<S> rd(static_cast<std::size_t>(m));  // c - <F_i, Y>
    S rd2 = 0;
    for (int i = 0; i < m; ++i) {
      rd[static_cast<std::size_t>(i)] = q.c[static_cast<std::size_t>(i)] - q.inner(static_cast<std::size_t>(i) + 1, Y);
      rd2 += rd[static_cast<std::size_t>(i)] * rd[static_cast<std::size_t>(i)];
    }
    S pobj = 0;
    for (int i = 0; i < m; ++i) pobj += q.c[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i)];
    const S dobj = q.inner(0, Y);
    const S mu = blocks_dot(X, Y) / n;
    const double rel_gap = static_cast<double>(ScalarTraits<S>::abs(pobj - dobj) / (1 + ScalarTraits<S>::abs(pobj) + ScalarTraits<S>::abs(dobj)));
    const double pinf = static_cast<double>(ScalarTraits<S>::sqrt(blocks_dot(Rp, Rp)) / (1 + norm_F0));
    const double dinf = static_cast<double>(ScalarTraits<S>::sqrt(rd2) / (1 + norm_c));
    const double score = std::max({rel_gap / st.eps_gap, pinf / st.eps_feas, dinf / st.eps_feas});

    IterationInfo ii;
    ii.iteration = first_iteration + it;
    ii.primal_objective = static_cast<double>(pobj);
    ii.dual_objective = static_cast<double>(dobj);
    ii.rel_gap = rel_gap;
    ii.primal_infeasibility = pinf;
    ii.dual_infeasibility = dinf;
    ii.mu = static_cast<double>(mu);
    ii.step_primal = step_p;
    ii.step_dual = step_d;
    ii.sigma = sigma_used;
    ii.time_s = elapsed_s + clock.seconds();
    if (st.verbose) {
      char line[200];
      std::snprintf(line, sizeof line, "%3d %+.7e %+.7e %9.2e %9.2e %9.2e %9.2e %8.2e %8.2e %7.2e\n", ii.iteration,
                    ii.primal_objective, ii.dual_objective, rel_gap, pinf, dinf, ii.mu, step_p, step_d, sigma_used);
      coevo::log_stream(st.log) << line;
    }
    out.iterations = it;
    if (st.callback && !st.callback(ii)) {
      out.why = "stopped by the callback at iteration " + std::to_string(ii.iteration);
      out.interrupted = true;
      break;
    }

    // ---- independent check of the double rounding (tests the rounded pair, not this loop) ----
    if (score <= 1.0) {
      Vec xd(m);
      for (int i = 0; i < m; ++i) xd(i) = static_cast<double>(x[static_cast<std::size_t>(i)]);
      BlockMatrix Xd = to_double(p, q, X), Yd = to_double(p, q, Y);
      const SolutionCheck chk = check_solution(p, xd, Yd, &Xd);
      const bool pd_X = positive_definite(p.blocks, Xd), pd_Y = positive_definite(p.blocks, Yd);
      const bool pass = chk.slack_residual <= st.eps_feas && chk.dual_equation_residual <= st.eps_feas &&
                        chk.rel_gap <= st.eps_gap && chk.primal_cone_violation <= st.eps_feas &&
                        chk.min_lambda_Y >= 0.0 && pd_X && pd_Y;
      if (st.verbose) {
        char line[200];
        std::snprintf(line, sizeof line, "    (rounded to double: rel-gap %.2e, p-infeas %.2e, d-infeas %.2e, X %s, Y %s, "
                      "lambda_min(Y) %.2e)\n",
                      chk.rel_gap, chk.slack_residual, chk.dual_equation_residual, pd_X ? "PD" : "not PD",
                      pd_Y ? "PD" : "not PD", chk.min_lambda_Y);
        coevo::log_stream(st.log) << line;
      }
      if (pass) {
        Result& r = out.result;
        r.status = Status::Solved;
        r.x = std::move(xd);
        r.X = std::move(Xd);
        r.Y = std::move(Yd);
        r.info.iterations = it;
        r.info.primal_objective = chk.primal_objective;
        r.info.dual_objective = chk.dual_objective;
        r.info.rel_gap = chk.rel_gap;
        r.info.primal_infeasibility = chk.slack_residual;
        r.info.dual_infeasibility = chk.dual_equation_residual;
        r.info.mu = chk.complementarity / static_cast<double>(n);
        have_candidate = true;
        candidate_it = it;
        if (score <= 1e-2) {
          out.why = "tolerances met in quad precision with 100x margin and by the rounded pair";
          break;
        }
      } else if (have_candidate && (!pd_X || !pd_Y || chk.min_lambda_Y < 0.0)) {
        // Smaller mu makes the rounded X or Y indefinite: an earlier iterate passed, keep it.
        out.why = "tolerances met by the rounded pair of quad iteration " + std::to_string(first_iteration + candidate_it) +
                  "; the next iterate rounds to an indefinite X or Y";
        break;
      }
    }
    if (score < 0.9 * best_score) {
      best_score = score;
      last_progress = it;
    }
    if (it - last_progress >= kStallIterations) {
      out.why = "no 10% progress of the worst relative error in " + std::to_string(kStallIterations) + " iterations";
      break;
    }
    if (it >= max_iterations) {
      out.why = "Settings::max_iter reached (it counts the iterations of all quad runs together)";
      break;
    }
    if (timer.seconds() > st.time_limit_s) {
      out.why = "time limit";
      break;
    }

    // ---- Schur matrix M_ij = <F_i, X^{-1} F_j Y> (HKM) ----
    // Cholesky factors of X and Y (inverse factors Li, reused by the step lengths) and X^{-1}
    DenseBlocks<S> Xinv, LiX, LiY;
    for (std::size_t k = 0; k < nb; ++k) {
      DenseMat<S> L, LY;
      if (!cholesky(X[k], L) || !cholesky(Y[k], LY)) {
        out.why = "lost positive definiteness of X or Y";
        goto done;
      }
      const DenseMat<S> Li = lower_inverse(L);
      DenseMat<S> Xi(L.n);  // Li' Li
      for (int i = 0; i < L.n; ++i)
        for (int j = 0; j < L.n; ++j) {
          S s = 0;
          for (int t = std::max(i, j); t < L.n; ++t) s += Li(t, i) * Li(t, j);
          Xi(i, j) = s;
        }
      Xinv.push_back(std::move(Xi));
      LiX.push_back(Li);
      LiY.push_back(lower_inverse(LY));
    }
    {
      // M_ij = <F_i, X^{-1} F_j Y>: W = X^{-1} F_j from the entries of F_j, then W Y only at the
      // positions that some F_i reads
      DenseMat<S> M(m);
      DenseBlocks<S> G = q.zeros(), W = q.zeros();
      std::vector<char> touched(nb);
      for (int j = 0; j < m; ++j) {
        std::fill(touched.begin(), touched.end(), 0);
        for (const auto& e : q.F[static_cast<std::size_t>(j) + 1]) touched[static_cast<std::size_t>(e.block)] = 1;
        for (std::size_t k = 0; k < nb; ++k)
          if (touched[k]) W[k].set_zero();
        for (const auto& e : q.F[static_cast<std::size_t>(j) + 1]) {
          const auto k = static_cast<std::size_t>(e.block);
          const DenseMat<S>& Xi = Xinv[k];
          DenseMat<S>& Wk = W[k];
          for (int a = 0; a < Xi.n; ++a) {
            Wk(a, e.c) += e.v * Xi(a, e.r);
            if (e.r != e.c) Wk(a, e.r) += e.v * Xi(a, e.c);
          }
        }
        for (std::size_t k = 0; k < nb; ++k) {
          DenseMat<S>& Gk = G[k];
          if (!touched[k]) {
            for (const auto& [a, b] : q.needed[k]) Gk(a, b) = 0;
            continue;
          }
          const DenseMat<S>& Wk = W[k];
          const DenseMat<S>& Yk = Y[k];
          for (const auto& [a, b] : q.needed[k]) {
            S t = 0;
            for (int u = 0; u < Wk.n; ++u) t += Wk(a, u) * Yk(u, b);
            Gk(a, b) = t;
          }
        }
        for (int i = 0; i < m; ++i) M(i, j) = q.inner(static_cast<std::size_t>(i) + 1, G);
      }
      M = sym(M);
      DenseMat<S> LM;
      S maxdiag = 0;
      for (int i = 0; i < m; ++i) maxdiag = std::max(maxdiag, M(i, i));
      S shift = 0;
      for (int attempt = 0; m > 0 && !cholesky(M, LM); ++attempt) {
        if (attempt >= 8) {
          out.why = "Schur matrix not positive definite after 8 shifts";
          goto done;
        }
        const S next = shift == 0 ? std::max(maxdiag, S(1)) * S(1e-28) : shift * 100;
        for (int i = 0; i < m; ++i) M(i, i) += next - shift;
        shift = next;
      }

      // One Newton direction for X^{-1} R, R = sigma mu I - X Y - dXa dYa (HKM linearisation).
      DenseBlocks<S> XiRpY(nb);  // X^{-1} Rp Y
      for (std::size_t k = 0; k < nb; ++k) XiRpY[k] = mul(mul(Xinv[k], Rp[k]), Y[k]);
      auto direction = [&](const DenseBlocks<S>& XiR, std::vector<S>& dx, DenseBlocks<S>& dX, DenseBlocks<S>& dY) {
        std::vector<S> r(static_cast<std::size_t>(m));
        DenseBlocks<S> T(nb);
        for (std::size_t k = 0; k < nb; ++k) {
          T[k] = XiR[k];
          axpy(-1, XiRpY[k], T[k]);
        }
        for (int i = 0; i < m; ++i)
          r[static_cast<std::size_t>(i)] = q.inner(static_cast<std::size_t>(i) + 1, T) - rd[static_cast<std::size_t>(i)];
        if (m > 0) cholesky_solve(LM, r);
        dx = r;
        dX = Rp;
        for (int i = 0; i < m; ++i) q.scatter(static_cast<std::size_t>(i) + 1, dx[static_cast<std::size_t>(i)], dX);
        dY.assign(nb, DenseMat<S>());
        for (std::size_t k = 0; k < nb; ++k) {
          DenseMat<S> W = XiR[k];
          axpy(-1, mul(mul(Xinv[k], dX[k]), Y[k]), W);
          dY[k] = sym(W);
        }
      };
      auto max_steps = [&](const DenseBlocks<S>& dX, const DenseBlocks<S>& dY, double& ap, double& ad) {
        ap = std::numeric_limits<double>::infinity();
        ad = ap;
        for (std::size_t k = 0; k < nb; ++k) {
          ap = std::min(ap, step_to_boundary(LiX[k], dX[k]));
          ad = std::min(ad, step_to_boundary(LiY[k], dY[k]));
        }
      };

      // predictor (sigma = 0)
      DenseBlocks<S> XiR(nb);
      for (std::size_t k = 0; k < nb; ++k) {
        XiR[k] = Y[k];
        for (auto& v : XiR[k].a) v = -v;
      }
      std::vector<S> dxa;
      DenseBlocks<S> dXa, dYa;
      direction(XiR, dxa, dXa, dYa);
      double ap = 0, ad = 0;
      max_steps(dXa, dYa, ap, ad);
      ap = std::min(1.0, ap);
      ad = std::min(1.0, ad);
      S mu_aff = 0;
      for (std::size_t k = 0; k < nb; ++k) {
        DenseMat<S> Xa = X[k], Ya = Y[k];
        axpy(S(ap), dXa[k], Xa);
        axpy(S(ad), dYa[k], Ya);
        mu_aff += dot(Xa, Ya);
      }
      mu_aff /= n;
      double sigma = mu > 0 ? static_cast<double>(mu_aff / mu) : 0.0;
      sigma = std::clamp(sigma * sigma * sigma, 0.0, 1.0);
      // Near the tolerances, reduce mu by about 3x per step instead of Mehrotra's 10-100x: the
      // window of mu in which the rounded pair meets the gap tolerance and still rounds to
      // positive definite X and Y can be narrower than one full step (hinf2: mu 5.8e-9 passes,
      // the next iterate at 3.2e-10 does not).
      if (score <= kEndgameScore) sigma = std::max(sigma, kEndgameSigma);

      // corrector: X^{-1} R = sigma mu X^{-1} - Y - X^{-1} dXa dYa
      for (std::size_t k = 0; k < nb; ++k) {
        DenseMat<S> W = Xinv[k];
        for (auto& v : W.a) v *= S(sigma) * mu;
        axpy(-1, Y[k], W);
        axpy(-1, mul(Xinv[k], mul(dXa[k], dYa[k])), W);
        XiR[k] = std::move(W);
      }
      std::vector<S> dx;
      DenseBlocks<S> dX, dY;
      direction(XiR, dx, dX, dY);
      max_steps(dX, dY, ap, ad);
      ap = std::min(1.0, gamma * ap);
      ad = std::min(1.0, gamma * ad);

      // take the step; the quad Cholesky of the new iterates is the test of definiteness
      for (int halve = 0;; ++halve) {
        DenseBlocks<S> Xn = X, Yn = Y;
        bool ok = true;
        for (std::size_t k = 0; k < nb && ok; ++k) {
          axpy(S(ap), dX[k], Xn[k]);
          axpy(S(ad), dY[k], Yn[k]);
          DenseMat<S> L;
          ok = cholesky(Xn[k], L) && cholesky(Yn[k], L);
        }
        if (ok) {
          X = std::move(Xn);
          Y = std::move(Yn);
          for (int i = 0; i < m; ++i) x[static_cast<std::size_t>(i)] += S(ap) * dx[static_cast<std::size_t>(i)];
          break;
        }
        if (halve >= 30) {
          out.why = "no step keeps the iterates positive definite";
          goto done;
        }
        ap *= 0.5;
        ad *= 0.5;
      }
      step_p = ap;
      step_d = ad;
      sigma_used = sigma;
    }
  }
done:
  if (have_candidate && out.why.rfind("tolerances", 0) != 0)
    out.why = "tolerances met by the rounded pair of quad iteration " + std::to_string(first_iteration + candidate_it) +
              ", then: " + out.why;
  *grown_X = lambda_max(X);
  *grown_Y = lambda_max(Y);
  out.accepted = have_candidate && !out.interrupted;
  if (have_candidate) {
    out.result.info.solve_time_s = timer.seconds();
  }
  return out;
}


}  // namespace coevo::sdp::detail
