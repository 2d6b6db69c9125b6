// Definitions for gne/extragradient.hpp.
#pragma once
#include <algorithm>
#include <cmath>

namespace coevo::gne {

template <Game G, ProjectionMethod Method>
auto ProjectionSolver<G, Method>::solve_impl(const G& game, const Vec& x, const Vec* y0) -> const Result& {
  constexpr const char* who = Method == ProjectionMethod::Extragradient ? "Extragradient::solve" : "SolodovTseng::solve";
  detail::check_settings(m_settings);
  detail::check_game(game, x, y0, who);
  const Settings& s = m_settings;
  Timer timer;
  const Index p = game.dimension();
  Vec start;
  if (y0 && y0->size() == p) start = *y0;
  else if (s.warm_start && m_result.y.size() == p && m_result.y.allFinite()) start = m_result.y;
  else start = Vec::Zero(p);

  Result r;
  m_proj.setup(game.local_set(), game.shared_constraints(), game.state_dimension(), s.projection_tol);
  m_proj.set_state(x);
  r.y.resize(p);
  if (m_proj.project(start, r.y) != Status::Solved) {
    if (m_proj.conflicting().empty()) {
      r.status = Status::NumericalError;
      r.message = "the projection onto K(x) failed: " + m_proj.message();
    } else {
      detail::report_infeasible(r, m_proj);
    }
    r.y = start;
    r.info.time_s = timer.seconds();
    m_result = r;
    return m_result;
  }
  r.info.projections = 1;

  // step: fixed 1/ell-based for extragradient; initial trial step for Solodov-Tseng
  Real tau = static_cast<Real>(s.step);
  const auto consts = detail::constants_of(game);
  if (tau <= 0) {
    if (consts && consts->ell > 0) tau = static_cast<Real>(s.step_factor) / static_cast<Real>(consts->ell);
    else tau = Method == ProjectionMethod::Extragradient ? Real(0) : Real(1);
  }
  // extragradient without an exact ell (none, or a local estimate): halve the step whenever
  // tau ||F(y) - F(z)|| <= nu ||y - z|| fails, which is what the 1/ell bound guarantees globally
  bool safeguard = s.step <= 0 && !(consts && consts->exact);
  if (tau <= 0) tau = 1;
  std::string note;
  if (consts && consts->exact && consts->eta <= 0)
    note = consts->eta < 0 ? " (F is not monotone: eta = lambda_min(sym dF/dy) = " + std::to_string(consts->eta) +
                                 " < 0; the solution may not be unique and the method has no guarantee)"
                           : " (F is not strongly monotone: eta = " + std::to_string(consts->eta) +
                                 " <= 0; the solution may not be unique)";

  Vec& y = r.y;
  detail::Watchdog<Real> watchdog;
  // The solver's bound is checked against stop_factor x tolerance; when it passes, the natural
  // residual is recomputed at y and must meet the tolerance itself, else the bound is tightened
  // (at most three times: beyond that the projections limit the accuracy, and finish() says so).
  Real stop_factor = 1;
  int tightenings = 0;
  bool ok = false;
  std::string why = "iteration limit reached";
  int it = 0;
  for (; it < s.max_iter; ++it) {
    game.pseudo_gradient(y, x, m_F);
    ++r.info.pseudo_gradient_evaluations;
    if (!m_F.allFinite()) {
      r.status = Status::NumericalError;
      why = it == 0 ? "F(y, x) is not finite at the starting point (outside the domain of F?)"
                    : "F(y, x) is not finite at an iterate";
      break;
    }
    Real bound = 0;
    // trial point z = P_K(y - tau F(y)) with backtracking where needed
    for (int bt = 0;; ++bt) {
      m_w = y - tau * m_F;
      const Status ps = m_proj.project(m_w, m_z);
      ++r.info.projections;
      if (ps != Status::Solved) {
        r.status = ps == Status::PrimalInfeasible ? Status::PrimalInfeasible : Status::NumericalError;
        why = "the projection onto K(x) failed: " + m_proj.message();
        break;
      }
      const Real dyz = (y - m_z).norm();
      bound = dyz / std::min(tau, Real(1));
      if (bound <= stop_factor * detail::tolerance(s, y)) break;
      game.pseudo_gradient(m_z, x, m_Fz);
      ++r.info.pseudo_gradient_evaluations;
      if (!m_Fz.allFinite()) m_Fz.setConstant(std::numeric_limits<Real>::infinity());  // forces a backtrack
      else watchdog.probe(y, m_F, m_z, m_Fz);
      const bool armijo = tau * (m_F - m_Fz).norm() <= static_cast<Real>(s.armijo_nu) * dyz;
      if (Method == ProjectionMethod::Extragradient && !safeguard) break;
      if (armijo) break;
      tau *= static_cast<Real>(s.backtrack);
      if (bt > 200 || tau < 1e-300) {
        r.status = Status::NumericalError;
        why = "step size underflow in the backtracking";
        break;
      }
    }
    if (r.status == Status::PrimalInfeasible || r.status == Status::NumericalError) break;
    if (s.callback) {
      BasicIterationInfo<Real> info{it, static_cast<double>(bound), static_cast<double>(tau), &y, nullptr};
      if (!s.callback(info)) {
        r.status = Status::Interrupted;
        why = "stopped by the callback";
        break;
      }
    }
    if (bound <= stop_factor * detail::tolerance(s, y)) {
      const double nat = natural_residual(game, y, x, m_proj);
      r.info.projections += 1;
      r.info.pseudo_gradient_evaluations += 1;
      // a failed projection (NaN) is not retried here: finish() reports it
      if (!(nat > static_cast<double>(detail::tolerance(s, y))) || tightenings == 3) {
        ok = true;
        why = "converged";
        break;
      }
      stop_factor *= Real(0.1);
      ++tightenings;
    }
    if (watchdog.diverging(static_cast<double>(bound), it, y)) {
      r.status = Status::NumericalError;
      why = watchdog.diverging_message();
      break;
    }
    if (s.verbose && (it < 2000 || it % 100 == 0))
      detail::log_stream(s) << "it " << it << "  residual bound " << bound << "  tau " << tau << '\n';
    if constexpr (Method == ProjectionMethod::Extragradient) {
      m_w = y - tau * m_Fz;  // paper's extragradient, Korpelevich update
      if (m_proj.project(m_w, y) != Status::Solved) {
        r.status = Status::NumericalError;
        why = "the projection onto K(x) failed: " + m_proj.message();
        break;
      }
      ++r.info.projections;
    } else {
      m_d = (y - m_z) - tau * (m_F - m_Fz);
      const Real dd = m_d.squaredNorm();
      const Real rho = dd > 0 ? (y - m_z).dot(m_d) / dd : Real(1);
      m_w = y - static_cast<Real>(s.relaxation) * rho * m_d;
      if (m_proj.project(m_w, y) != Status::Solved) {
        r.status = Status::NumericalError;
        why = "the projection onto K(x) failed: " + m_proj.message();
        break;
      }
      ++r.info.projections;
      tau *= static_cast<Real>(s.step_growth);
    }
    if (timer.seconds() > s.time_limit_s) {
      r.status = Status::TimeLimit;
      why = "time limit reached";
      break;
    }
  }
  r.info.iterations = it;
  r.info.step = static_cast<double>(tau);
  note += watchdog.note();
  if (r.status == Status::PrimalInfeasible) {
    detail::report_infeasible(r, m_proj);
    r.info.time_s = timer.seconds();
  } else if (r.status == Status::NumericalError) {
    r.message = why + note;
    r.info.time_s = timer.seconds();
  } else {
    detail::finish(game, x, m_proj, s, r, ok, why, timer, note);
  }
  m_result = std::move(r);
  return m_result;
}

}  // namespace coevo::gne
