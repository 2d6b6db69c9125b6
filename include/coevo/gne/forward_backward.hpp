// Projected preconditioned forward-backward (pFB) for the v-GNE with linear shared constraints,
// primal-dual with ONE multiplier shared by all agents (Belgioioso-Grammatico, IEEE L-CSS 2017;
// Yi-Pavel, Automatica 2019; here in its centralised form):
//   y+      = P_Y(y - alpha (F(y, x) + C' lambda + C_eq' mu))
//   lambda+ = max(0, lambda + beta (C (2 y+ - y) - d - E x))
//   mu+     = mu + beta (C_eq (2 y+ - y) - d_eq - E_eq x)
// Only P_Y (closed forms, block by block) and the orthant are projected onto; no QP is solved.
// It is forward-backward splitting of [F(y) + C'lambda + N_Y(y); d + Ex - Cy + N_{>=0}(lambda)]
// in the metric Phi = [[I/alpha, -C'], [-C, I/beta]]. With F eta-strongly monotone and
// ell-Lipschitz, F is (eta/ell^2)-cocoercive and the iteration converges when
// lambda_min(Phi) > c = ell^2 / (2 eta). Default steps (documented in docs/gne.md):
//   alpha = step_factor * eta / ell^2                (step_factor in (0, 2), default 0.9)
//   a     = 1/alpha - c > 0
//   beta  = 1 / (c + ||[C; C_eq]||^2 / (a * dual_factor))   (dual_factor in (0, 1), default 0.9)
// which gives (1/alpha - c)(1/beta - c) > ||C||^2, i.e. Phi - c I > 0 (Schur complement).
// Stops when the KKT residual (gne/residuals.hpp) and then the natural residual meet the tolerance.
#pragma once
#include <cmath>

#include "coevo/gne/detail/solver_common.hpp"

namespace coevo::gne {

/// Iterates in the game's scalar Real = scalar_t<G> (double, long double); the steps alpha, beta
/// are computed in double from the game's constants.
template <Game G>
class ForwardBackward {
 public:
  using Real = scalar_t<G>;
  using Vec = VecX<Real>;
  using Settings = BasicSettings<Real>;
  using Result = BasicResult<Real>;

  explicit ForwardBackward(Settings settings = {}) : m_settings(std::move(settings)) {}

  /// Solves from the previous (y, lambda) (Settings::warm_start) or from (P_Y(0), 0).
  const Result& solve(const G& game, const Vec& x) { return solve_impl(game, x, nullptr, nullptr); }
  const Result& solve(const G& game, const Vec& x, const Vec& y0) { return solve_impl(game, x, &y0, nullptr); }
  /// Warm start of both the primal and the shared multipliers (inequalities then equalities).
  const Result& solve(const G& game, const Vec& x, const Vec& y0, const Vec& lambda0) {
    return solve_impl(game, x, &y0, &lambda0);
  }

  Settings& settings() noexcept { return m_settings; }
  [[nodiscard]] const Result& result() const noexcept { return m_result; }

 private:
  const Result& solve_impl(const G& game, const Vec& x, const Vec* y0, const Vec* lambda0);

  Settings m_settings;
  Result m_result;
  BasicFeasibleSetProjector<Real> m_proj;
};

/// ||[C; C_eq]||_2 by power iteration on C'C (relative accuracy ~1e-6, inflated by 1%).
double shared_constraint_norm(const SharedConstraints& S);

}  // namespace coevo::gne

#include "coevo/gne/detail/forward_backward_impl.hpp"
