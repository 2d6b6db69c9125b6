// Projection methods for VI(K(x), F(., x)) (paper eq:vGNE), templates over the game type.
//
// Extragradient (Korpelevich 1976), fixed step tau < 1/ell:
//   z = P_K(y - tau F(y)),   y+ = P_K(y - tau F(z)).
// Solodov-Tseng modified projection method (SIAM J. Control Optim. 34, 1996) — the paper's
// choice for GNE(x) (sec:case_study) — needs no ell: Armijo-type backtracking on tau until
//   tau ||F(y) - F(z)|| <= nu ||y - z||,   z = P_K(y - tau F(y)),
// then, with d = (y - z) - tau (F(y) - F(z)) and rho = <y - z, d> / ||d||^2,
//   y+ = P_K(y - gamma rho d),   gamma in (0, 2)   (Fejér monotone towards the solution set).
// Both stop when the certified bound ||y - P_K(y - F(y))|| <= ||y - z|| / min(tau, 1) meets the
// tolerance (the natural residual is nondecreasing in the step and its ratio to the step is
// nonincreasing; Gafni-Bertsekas 1984), then report the exact natural residual.
//
//   coevo::gne::SolodovTseng<coevo::gne::QuadraticGame> solver;   // Settings{} defaults
//   for (k = 0; ...; ++k) {
//     const auto& r = solver.solve(game, x);   // warm start from the previous call
//     if (!coevo::is_usable(r.status)) throw std::runtime_error(r.message);
//     x = game.next_state(r.y, x);              // paper alg:two_layer
//   }
#pragma once
#include <cmath>

#include "coevo/gne/detail/solver_common.hpp"

namespace coevo::gne {

enum class ProjectionMethod { Extragradient, SolodovTseng };

/// Iterates in the game's scalar Real = scalar_t<G> (double, long double).
template <Game G, ProjectionMethod Method>
class ProjectionSolver {
 public:
  using Real = scalar_t<G>;
  using Vec = VecX<Real>;
  using Settings = BasicSettings<Real>;
  using Result = BasicResult<Real>;

  explicit ProjectionSolver(Settings settings = {}) : m_settings(std::move(settings)) {}

  /// Solves from the previous solution (Settings::warm_start) or from P_K(0).
  const Result& solve(const G& game, const Vec& x) { return solve_impl(game, x, nullptr); }
  /// Solves from y0 (projected onto K(x) first).
  const Result& solve(const G& game, const Vec& x, const Vec& y0) { return solve_impl(game, x, &y0); }

  Settings& settings() noexcept { return m_settings; }
  [[nodiscard]] const Result& result() const noexcept { return m_result; }

 private:
  const Result& solve_impl(const G& game, const Vec& x, const Vec* y0);

  Settings m_settings;
  Result m_result;
  BasicFeasibleSetProjector<Real> m_proj;
  Vec m_F, m_Fz, m_z, m_w, m_d;
};

template <Game G>
using Extragradient = ProjectionSolver<G, ProjectionMethod::Extragradient>;
template <Game G>
using SolodovTseng = ProjectionSolver<G, ProjectionMethod::SolodovTseng>;

}  // namespace coevo::gne

#include "coevo/gne/detail/extragradient_impl.hpp"
