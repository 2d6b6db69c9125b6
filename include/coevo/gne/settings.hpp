// Settings shared by every GNE solver (one aggregate; each solver reads the fields it needs).
// Table with defaults: docs/gne.md. BasicSettings<Real> is the aggregate of the solvers of a game
// in the scalar Real (gne::scalar_t); Settings = BasicSettings<double>. Only the callback's
// argument and the default projection_tol depend on Real.
#pragma once
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <string>

#include "coevo/gne/result.hpp"

namespace coevo::gne {

namespace detail {
/// epsilon(Real) / epsilon(double): 1 in double, ~5e-4 in x87 long double.
template <typename Real>
constexpr double eps_ratio() {
  return static_cast<double>(std::numeric_limits<Real>::epsilon() / static_cast<Real>(std::numeric_limits<double>::epsilon()));
}
}  // namespace detail

template <typename Real>
struct BasicSettings {
  /// Stop when the natural residual ||y - P_K(y - F(y, x))||_2 <= eps_abs + eps_rel * ||y||_2
  /// (and, for pFB, the KKT residual meets the same bound).
  double eps_abs = 1e-9;
  double eps_rel = 0.0;
  /// Tolerances times this give Status::AlmostSolved when the iteration limit is reached.
  double reduced_factor = 100.0;
  int max_iter = 100000;
  double time_limit_s = std::numeric_limits<double>::infinity();
  /// Extragradient: fixed step tau = step_factor / ell (needs ell: from the game's constants()
  /// or `step`). Solodov-Tseng: initial trial step. pFB: primal step alpha = step_factor * eta / ell^2.
  double step_factor = 0.9;
  /// Explicit step (> 0 overrides the theory-based default).
  double step = 0.0;
  /// pFB dual step beta = dual_factor / (2 alpha' ||C||^2) with alpha' the primal step (default 0.9;
  /// the theory needs (1/alpha - ell^2/(2 eta)) > beta ||C||^2, which holds for dual_factor < 1).
  double dual_factor = 0.9;
  /// Explicit pFB dual step (> 0 overrides).
  double dual_step = 0.0;
  /// Solodov-Tseng / Armijo: accept tau when tau ||F(y) - F(z)|| <= armijo_nu ||y - z||, nu in (0, 1).
  double armijo_nu = 0.9;
  /// Solodov-Tseng relaxation gamma in (0, 2) of the update y+ = P_K(y - gamma rho d).
  double relaxation = 1.0;
  /// Backtracking factor in (0, 1).
  double backtrack = 0.5;
  /// Step growth after an accepted step (>= 1) so that the step can recover.
  double step_growth = 1.2;
  /// Use the previous result as the starting point of the next solve() of the same solver object.
  bool warm_start = true;
  /// Evaluate the natural residual every `check_every` iterations (>= 1).
  int check_every = 1;
  /// Tolerance of the inner projections (QP / Ipopt): 1e-15 in double, scaled by the scalar's
  /// epsilon in a wider one.
  double projection_tol = 1e-15 * detail::eps_ratio<Real>();
  bool verbose = false;
  std::ostream* log = nullptr;  ///< where verbose output goes (standard output when null: coevo::log_stream)
  /// Called once per iteration (core/log.hpp); returning false stops the solve with
  /// Status::Interrupted (the result still carries the residuals at the last iterate).
  BasicCallback<Real> callback;

  /// Empty when valid; otherwise names the first bad field and its value.
  [[nodiscard]] std::optional<std::string> validate() const {
    auto bad = [](const char* f, const char* want, double v) {
      return std::string("gne::Settings::") + f + " must be " + want + ", got " + std::to_string(v);
    };
    if (!(eps_abs >= 0) || std::isnan(eps_abs)) return bad("eps_abs", ">= 0", eps_abs);
    if (!(eps_rel >= 0)) return bad("eps_rel", ">= 0", eps_rel);
    if (!(eps_abs > 0 || eps_rel > 0)) return std::string("gne::Settings: eps_abs or eps_rel must be > 0");
    if (!(reduced_factor >= 1)) return bad("reduced_factor", ">= 1", reduced_factor);
    if (max_iter < 1) return bad("max_iter", ">= 1", max_iter);
    if (!(time_limit_s > 0)) return bad("time_limit_s", "> 0", time_limit_s);
    if (!(step_factor > 0)) return bad("step_factor", "> 0", step_factor);
    if (!(step >= 0)) return bad("step", ">= 0 (0 = from the theory)", step);
    if (!(dual_factor > 0)) return bad("dual_factor", "> 0", dual_factor);
    if (!(dual_step >= 0)) return bad("dual_step", ">= 0 (0 = from the theory)", dual_step);
    if (!(armijo_nu > 0 && armijo_nu < 1)) return bad("armijo_nu", "in (0, 1)", armijo_nu);
    if (!(relaxation > 0 && relaxation < 2)) return bad("relaxation", "in (0, 2)", relaxation);
    if (!(backtrack > 0 && backtrack < 1)) return bad("backtrack", "in (0, 1)", backtrack);
    if (!(step_growth >= 1)) return bad("step_growth", ">= 1", step_growth);
    if (check_every < 1) return bad("check_every", ">= 1", check_every);
    if (!(projection_tol > 0)) return bad("projection_tol", "> 0", projection_tol);
    return std::nullopt;
  }
};

using Settings = BasicSettings<double>;

}  // namespace coevo::gne
