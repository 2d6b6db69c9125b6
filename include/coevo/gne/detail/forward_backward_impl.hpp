// Definitions for gne/forward_backward.hpp.
#pragma once
#include <algorithm>
#include <cmath>

namespace coevo::gne {

template <Game G>
auto ForwardBackward<G>::solve_impl(const G& game, const Vec& x, const Vec* y0, const Vec* lambda0) -> const Result& {
  detail::check_settings(m_settings);
  detail::check_game(game, x, y0, "ForwardBackward::solve");
  const Settings& s = m_settings;
  const SharedConstraints& S = game.shared_constraints();
  if (!S.nonlinear.empty())
    throw invalid_input("ForwardBackward::solve: pFB handles linear shared constraints only; the game has " +
                        std::to_string(S.nonlinear.size()) + " nonlinear ones (use SolodovTseng, which projects through Ipopt)");
  Timer timer;
  const Index p = game.dimension(), l = S.rows(), le = S.rows_eq();
  const ProductSet& Y = game.local_set();
  Result r;
  m_proj.setup(Y, S, game.state_dimension(), s.projection_tol);
  m_proj.set_state(x);

  Vec y(p), lam = Vec::Zero(l), mu = Vec::Zero(le);
  Vec start = Vec::Zero(p);
  if (y0 && y0->size() == p) start = *y0;
  else if (s.warm_start && m_result.y.size() == p && m_result.y.allFinite()) start = m_result.y;
  if (lambda0 && lambda0->size() != 0) {
    if (lambda0->size() != l + le)
      throw invalid_input("ForwardBackward::solve: lambda0 must have " + std::to_string(l + le) +
                          " entries (inequality then equality rows), got " + std::to_string(lambda0->size()));
    lam = lambda0->head(l).cwiseMax(Real(0));
    mu = lambda0->tail(le);
  } else if (s.warm_start && m_result.multipliers.size() == l && m_result.multipliers_eq.size() == le &&
             m_result.y.size() == p) {
    lam = m_result.multipliers;
    mu = m_result.multipliers_eq;
  }
  gne::project(Y, start, y);
  // pFB never projects onto K(x) while it iterates; one projection here finds an empty K(x)
  // at once (with the rows that conflict) instead of after max_iter diverging dual steps
  if ((l + le) > 0 && m_proj.route() != ProjectionRoute::Ipopt) {
    Vec yk(p);
    if (m_proj.project(y, yk) == Status::PrimalInfeasible && !m_proj.conflicting().empty()) {
      ++r.info.projections;
      r.y = y;
      r.multipliers = lam;
      r.multipliers_eq = mu;
      detail::report_infeasible(r, m_proj);
      r.info.time_s = timer.seconds();
      m_result = std::move(r);
      return m_result;
    }
    ++r.info.projections;
  }

  // steps from the theory (file comment)
  const auto consts = detail::constants_of(game);
  std::string note;
  double alpha = s.step, beta = s.dual_step;
  const double cnorm = (l + le) > 0 ? shared_constraint_norm(S) : 0.0;
  if (alpha <= 0 || beta <= 0) {
    if (!consts) {
      throw invalid_input("ForwardBackward::solve: the game has no constants() (eta, ell), so the theory gives no "
                          "step sizes; set Settings::step (coevo-gne: --step) and Settings::dual_step explicitly");
    }
    if (!(consts->ell > 0) && alpha <= 0) {
      throw invalid_input("ForwardBackward::solve: F(., x) is constant (ell = " + std::to_string(consts->ell) +
                          "), so the theory gives no primal step (any alpha > 0 converges); set Settings::step "
                          "(coevo-gne: --step), e.g. to the scale of y divided by the scale of F");
    }
    const double eta = consts->eta, ell = consts->ell;
    double c, a;
    if (eta > 0 && ell > 0) {
      c = ell * ell / (2 * eta);
      if (alpha <= 0) alpha = s.step_factor * eta / (ell * ell);
      a = 1 / alpha - c;
    } else if (ell > 0) {
      note = std::string(eta < 0 ? " (F is not monotone: eta = lambda_min(sym dF/dy) = " : " (F is not strongly monotone: eta = ") +
             std::to_string(eta) +
             " <= 0, so pFB has no convergence guarantee; steps chosen as for a 1/ell-Lipschitz map)";
      c = 0;
      if (alpha <= 0) alpha = s.step_factor / ell;
      a = 1 / alpha;
    } else {
      // F constant: cocoercive with every modulus, so c = 0 and only Phi > 0 is needed
      c = 0;
      a = 1 / alpha;
    }
    if (!(a > 0)) {
      throw invalid_input("ForwardBackward::solve: the primal step alpha = " + std::to_string(alpha) +
                          " violates 1/alpha > ell^2/(2 eta) = " + std::to_string(c));
    }
    if (beta <= 0) beta = cnorm > 0 ? 1.0 / (c + cnorm * cnorm / (a * s.dual_factor)) : 1.0;
  }

  // with estimated constants (not exact), keep alpha <= step_factor * eta / L^2 for the largest
  // local Lipschitz ratio L seen along the iterates (a safeguard, not a guarantee)
  const bool adapt = s.step <= 0 && !(consts && consts->exact);
  detail::Watchdog<Real> watchdog;
  double L_seen = consts ? consts->ell : 0.0, eta0 = consts ? consts->eta : 0.0;
  Vec Fprev, yprev;
  Vec rhs, rhs_eq, F, ynew(p), g, ext;
  S.rhs(x, rhs);
  S.rhs_eq(x, rhs_eq);
  bool ok = false;
  std::string why = "iteration limit reached";
  double tol_kkt = static_cast<double>(detail::tolerance(s, y));
  int it = 0;
  for (; it < s.max_iter; ++it) {
    game.pseudo_gradient(y, x, F);
    ++r.info.pseudo_gradient_evaluations;
    if (!F.allFinite()) {
      r.status = Status::NumericalError;
      why = it == 0 ? "F(y, x) is not finite at the starting point (outside the domain of F?)" : "F(y, x) is not finite at an iterate";
      break;
    }
    if (adapt && Fprev.size() == p) {
      const double dy = static_cast<double>((y - yprev).norm());
      if (dy > 0) {
        const double Lk = static_cast<double>((F - Fprev).norm()) / dy;
        if (Lk > L_seen && eta0 > 0) {
          L_seen = Lk;
          const double c = L_seen * L_seen / (2 * eta0);
          alpha = s.step_factor * eta0 / (L_seen * L_seen);
          beta = cnorm > 0 ? 1.0 / (c + cnorm * cnorm / ((1 / alpha - c) * s.dual_factor)) : 1.0;
        }
      }
    }
    if (Fprev.size() == p) watchdog.probe(y, F, yprev, Fprev);
    Fprev = F, yprev = y;
    g = F;
    if (l > 0) g.noalias() += S.C.template cast<Real>().transpose() * lam;
    if (le > 0) g.noalias() += S.C_eq.template cast<Real>().transpose() * mu;
    gne::project(Y, Vec(y - static_cast<Real>(alpha) * g), ynew);
    ext = 2 * ynew - y;
    if (l > 0) lam = (lam + static_cast<Real>(beta) * (S.C.template cast<Real>() * ext - rhs)).cwiseMax(Real(0));
    if (le > 0) mu += static_cast<Real>(beta) * (S.C_eq.template cast<Real>() * ext - rhs_eq);
    const double move = static_cast<double>((ynew - y).norm()) / alpha;
    y.swap(ynew);
    if (!y.allFinite() || !lam.allFinite()) {
      r.status = Status::NumericalError;
      why = "the iterates diverged (non-finite values)";
      break;
    }
    double kkt = std::numeric_limits<double>::quiet_NaN();
    if ((it + 1) % s.check_every == 0 || it + 1 == s.max_iter) {
      kkt = kkt_residual(game, y, lam, mu, x);
      if (kkt <= tol_kkt) {
        const double nat = natural_residual(game, y, x, m_proj);
        if (nat <= static_cast<double>(detail::tolerance(s, y))) {
          ok = true;
          why = "converged";
        } else {
          tol_kkt *= 0.1;  // KKT and natural residuals differ by problem-dependent factors
        }
      }
    }
    if (!ok && watchdog.diverging(kkt, it, y)) {
      r.status = Status::NumericalError;
      why = watchdog.diverging_message();
      ++it;
      break;
    }
    if (s.callback) {
      BasicIterationInfo<Real> info{it, kkt, alpha, &y, &lam};
      if (!s.callback(info)) {
        r.status = Status::Interrupted;
        why = "stopped by the callback";
        ++it;
        break;
      }
    }
    if (ok) {
      ++it;
      break;
    }
    if (s.verbose && it % 1000 == 0)
      detail::log_stream(s) << "it " << it << "  kkt " << kkt << "  step " << move << '\n';
    if (timer.seconds() > s.time_limit_s) {
      r.status = Status::TimeLimit;
      why = "time limit reached";
      break;
    }
  }
  r.info.iterations = it;
  r.info.step = alpha;
  r.y = y;
  note += watchdog.note();
  if (r.status == Status::NumericalError) {
    r.multipliers = lam;
    r.multipliers_eq = mu;
    r.message = why + note;
    r.info.time_s = timer.seconds();
    m_result = std::move(r);
    return m_result;
  }
  r.multipliers = lam;
  r.multipliers_eq = mu;
  detail::finish(game, x, m_proj, s, r, ok, why, timer, note);
  m_result = std::move(r);
  return m_result;
}

}  // namespace coevo::gne
