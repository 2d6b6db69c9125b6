// The co-evolution loop of Algorithm alg:two_layer (paper eq:closed_loop_dynamics):
//   y_k = GNE(x_k)   (warm-started at y_{k-1}),   x_{k+1} = A x_k + B K y_k,
// stopped when ||x_{k+1} - x_k|| <= tol or after max_steps. At the end it checks Definition
// def:e_GNEP at x* = (I - A)^{-1} B K y_K (CHOLMOD / sparse LU): (i) B u* = (I - A) x* with
// u* = K y*(x*), and (ii) y*(x*) is a GNE at x* (natural residual and best-response decrease).
// It reports the observed contraction rate (least-squares fit of log ||x_k - x_K||) and whether a
// state-dependent shared constraint (rows with E != 0, e.g. the next-state bounds of
// rem:state_constraints) was active along the run: then Lemma lemma:properties(ii) and every
// certificate resting on it do not cover the run.
//
//   auto game = coevo::coevolution::make_market_game(inst, omega);
//   coevo::gne::SolodovTseng<coevo::gne::QuadraticGame> gne_solver;
//   coevo::coevolution::CoEvolution loop(game, gne_solver);
//   const auto& r = loop.run(x0);
#pragma once
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/result.hpp"

namespace coevo::coevolution {

struct StepRecord {
  int k = 0;
  Vec x;                   ///< x_k
  Vec y;                   ///< y_k = GNE(x_k)
  Status gne_status = Status::Unsolved;
  int gne_iterations = 0;
  double gne_residual = std::numeric_limits<double>::quiet_NaN();  ///< natural residual of y_k
  double step_norm = 0.0;  ///< ||x_{k+1} - x_k||
  bool state_constraint_active = false;  ///< a row with E != 0 had slack <= active_tol at y_k
};

struct Settings {
  double tol = 1e-9;          ///< stop when ||x_{k+1} - x_k|| <= tol
  int max_steps = 1000;
  /// A state-dependent row counts as active when its slack <= active_tol * (1 + |d + E x|).
  double active_tol = 1e-7;
  bool record_trajectory = true;  ///< keep x_k, y_k of every step (else only scalars)
  bool check_equilibrium = true;  ///< Definition def:e_GNEP check at the end
  /// Called after every step (progress on stderr in the CLI); return false to stop.
  std::function<bool(const StepRecord&)> progress;
  /// Empty when valid; otherwise names the first bad field.
  [[nodiscard]] std::optional<std::string> validate() const;
};

struct EquilibriumCheck {
  bool done = false;
  Vec x_star;                     ///< (I - A)^{-1} B K y_K
  Vec y_star;                     ///< GNE(x_star), warm-started at y_K
  double steady_state_residual = std::numeric_limits<double>::quiet_NaN();  ///< ||(I - A) x* - B K y*||
  double gne_residual = std::numeric_limits<double>::quiet_NaN();           ///< natural residual at x*
  double best_response_decrease = std::numeric_limits<double>::quiet_NaN(); ///< max_i J_i(y*) - J_i(BR_i)
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< max of the three
  std::string steady_state_method;  ///< "cholmod" or "sparse_lu"
};

struct Result {
  Status status = Status::Unsolved;
  std::string message = "run() was not called";
  bool converged = false;
  int steps = 0;                       ///< number of x-updates performed
  std::vector<StepRecord> trajectory;  ///< k = 0..steps (the last record is x_K, y_K)
  Vec x_final, y_final;
  double observed_rate = std::numeric_limits<double>::quiet_NaN();  ///< exp(slope of log ||x_k - x_K||)
  double max_step_ratio = std::numeric_limits<double>::quiet_NaN();  ///< max_k e_{k+1} / e_k on the fit window
  bool state_constraint_active = false;  ///< any step; the certificate does not cover the run then
  int first_active_step = -1;
  int total_gne_iterations = 0;
  EquilibriumCheck equilibrium;
  double time_s = 0.0;
};

/// Fit of the observed linear rate: least squares of log e_k against k over the steps with
/// e_k >= floor, e_k = ||x_k - x_ref||. Returns NaN with fewer than 2 points.
double observed_rate(const std::vector<double>& errors, double floor, double* max_ratio = nullptr);

/// The loop. Game: gne::Game with next_state(y, x) and input(y) (gne::QuadraticGame).
/// Solver: solve(game, x, y0) -> const gne::Result& (gne::SolodovTseng, gne::Extragradient, ...).
template <gne::Game Game, typename Solver>
class CoEvolution {
 public:
  CoEvolution(const Game& game, Solver& solver, Settings settings = {})
      : m_game(game), m_solver(solver), m_settings(std::move(settings)) {}

  /// Runs Algorithm alg:two_layer from x0 (y warm start: y0 if given). Throws invalid_input on
  /// bad sizes or settings; a GNE failure ends the run with that status. The result lives in the
  /// loop object (result()).
  const Result& run(const Vec& x0, const Vec& y0 = {}) &;

  /// The same on a temporary loop, `CoEvolution(game, solver).run(x0)`: the result is moved out,
  /// so `const auto& r = CoEvolution(...).run(x0);` binds to a value that lives as long as r
  /// instead of to a member of the destroyed loop.
  Result run(const Vec& x0, const Vec& y0 = {}) && {
    this->run(x0, y0);
    return std::move(m_result);
  }

  [[nodiscard]] const Result& result() const { return m_result; }
  Settings& settings() { return m_settings; }

 private:
  const Game& m_game;
  Solver& m_solver;
  Settings m_settings;
  Result m_result;
};

}  // namespace coevo::coevolution

#include "coevo/coevolution/detail/coevolution_impl.hpp"
