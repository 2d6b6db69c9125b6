// The co-evolution loop of Algorithm alg:two_layer (paper eq:closed_loop_dynamics):
//   y_k = GNE(x_k)   (warm-started at y_{k-1}),   x_{k+1} = A x_k + B K y_k,
// stopped when ||x_{k+1} - x_k|| <= eps or after max_iter steps. At the end it checks Definition
// def:e_GNEP at x* = (I - A)^{-1} B K y_K (CHOLMOD / sparse LU): (i) B u* = (I - A) x* with
// u* = K y*(x*), and (ii) y*(x*) is a GNE at x* (natural residual and best-response decrease).
// It reports the observed contraction rate (least-squares fit of log ||x_k - x_K||) and whether a
// state-dependent shared constraint (rows with E != 0, e.g. the next-state bounds of
// rem:state_constraints) was active along the run: then Lemma lemma:properties(ii) and every
// certificate resting on it do not cover the run.
//
// What it needs: a game satisfying coevolution::DynamicGame (coevolution/dynamic_game.hpp) and a
// solver satisfying gne::SolverFor<Solver, Game> (gne/solver_concept.hpp); anything else fails at
// the declaration with the concept that is not met.
//
// Scalar: the loop runs in the game's scalar Real = gne::scalar_t<Game> (double, long double):
// x_k, y_k and x* are VecX<Real>; for Real other than double, x* comes from a dense LU of I - A
// in Real and the best-response check (a double QP) is not run (best_response_decrease NaN).
//
// Ownership: the loop holds its game and its solver BY VALUE. Passing an lvalue copies it (the
// caller's object is left alone; a QuadraticGame copy costs one copy of its sparse data, once per
// loop), passing an rvalue moves it, so `CoEvolution loop(make_market_game(inst, w), Solver{})`
// is safe: nothing the loop refers to can be destroyed before it. game() and solver() give access
// to the loop's own copies (e.g. to change a gain between runs).
//
//   coevo::coevolution::CoEvolution loop(coevo::coevolution::make_market_game(inst, omega),
//                                        coevo::gne::SolodovTseng<coevo::gne::QuadraticGame>{});
//   const auto& r = loop.run(x0);
#pragma once
#include <functional>
#include <limits>
#include <cmath>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "coevo/coevolution/dynamic_game.hpp"
#include "coevo/core/status.hpp"
#include "coevo/core/scalar_types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/result.hpp"
#include "coevo/gne/solver_concept.hpp"

namespace coevo::coevolution {

template <typename Real>
struct BasicStepRecord {
  int k = 0;
  VecX<Real> x;            ///< x_k
  VecX<Real> y;            ///< y_k = GNE(x_k)
  Status gne_status = Status::Unsolved;
  int gne_iterations = 0;
  double gne_residual = std::numeric_limits<double>::quiet_NaN();  ///< natural residual of y_k
  double step_norm = 0.0;  ///< ||x_{k+1} - x_k||
  bool state_constraint_active = false;  ///< a row with E != 0 had slack <= active_tol at y_k
};

using StepRecord = BasicStepRecord<double>;

/// House names (core/log.hpp): eps, max_iter, time_limit_s, verbose, log, callback.
template <typename Real>
struct BasicSettings {
  double eps = 1e-9;   ///< stop when ||x_{k+1} - x_k|| <= eps (Status::Solved)
  int max_iter = 1000; ///< co-evolution steps (x-updates), then Status::MaxIterations
  /// Wall-clock limit of the whole run, GNE solves included, checked after every step
  /// (Status::TimeLimit); the end check of def:e_GNEP is skipped then.
  double time_limit_s = std::numeric_limits<double>::infinity();
  /// A state-dependent row counts as active when its slack <= active_tol * (1 + |d + E x|).
  double active_tol = 1e-7;
  bool record_trajectory = true;  ///< keep x_k, y_k of every step (else only scalars)
  bool check_equilibrium = true;  ///< Definition def:e_GNEP check at the end
  bool verbose = false;           ///< one line per step to *log
  std::ostream* log = nullptr;    ///< standard output when null (coevo::log_stream)
  /// Called once per step with its record (progress on stderr in the CLI); returning false stops
  /// the run with Status::Interrupted.
  std::function<bool(const BasicStepRecord<Real>&)> callback;
  /// Empty when valid; otherwise names the first bad field.
  [[nodiscard]] std::optional<std::string> validate() const {
    std::ostringstream os;
    if (!(eps > 0) || !std::isfinite(eps)) os << "eps must be finite and > 0, got " << eps;
    else if (max_iter < 1) os << "max_iter must be >= 1, got " << max_iter;
    else if (!(time_limit_s > 0)) os << "time_limit_s must be > 0, got " << time_limit_s;
    else if (!(active_tol >= 0) || !std::isfinite(active_tol)) os << "active_tol must be finite and >= 0, got " << active_tol;
    else return std::nullopt;
    return os.str();
  }
};

using Settings = BasicSettings<double>;

template <typename Real>
struct BasicEquilibriumCheck {
  bool done = false;
  VecX<Real> x_star;              ///< (I - A)^{-1} B K y_K
  VecX<Real> y_star;              ///< GNE(x_star), warm-started at y_K
  double steady_state_residual = std::numeric_limits<double>::quiet_NaN();  ///< ||(I - A) x* - B K y*||
  double gne_residual = std::numeric_limits<double>::quiet_NaN();           ///< natural residual at x*
  /// max_i J_i(y*) - J_i(BR_i); NaN when not checked (a scalar other than double)
  double best_response_decrease = std::numeric_limits<double>::quiet_NaN();
  double residual = std::numeric_limits<double>::quiet_NaN();  ///< max of the three (of those checked)
  std::string steady_state_method;  ///< "cholmod" or "sparse_lu" (double), "dense_lu" (other scalars)
};

using EquilibriumCheck = BasicEquilibriumCheck<double>;

template <typename Real>
struct BasicResult {
  Status status = Status::Unsolved;
  std::string message = "run() was not called";
  bool converged = false;
  int steps = 0;                       ///< number of x-updates performed
  std::vector<BasicStepRecord<Real>> trajectory;  ///< k = 0..steps (the last record is x_K, y_K)
  VecX<Real> x_final, y_final;
  double observed_rate = std::numeric_limits<double>::quiet_NaN();  ///< exp(slope of log ||x_k - x_K||)
  double max_step_ratio = std::numeric_limits<double>::quiet_NaN();  ///< max_k e_{k+1} / e_k on the fit window
  bool state_constraint_active = false;  ///< any step; the certificate does not cover the run then
  int first_active_step = -1;
  int total_gne_iterations = 0;
  BasicEquilibriumCheck<Real> equilibrium;
  double time_s = 0.0;
};

using Result = BasicResult<double>;

/// Fit of the observed linear rate: least squares of log e_k against k over the steps with
/// e_k >= floor, e_k = ||x_k - x_ref||. Returns NaN with fewer than 2 points.
double observed_rate(const std::vector<double>& errors, double floor, double* max_ratio = nullptr);

/// The loop (see the file comment for what Game and Solver must provide and for ownership).
template <DynamicGame Game, gne::SolverFor<Game> Solver>
class CoEvolution {
 public:
  using Real = gne::scalar_t<Game>;
  using Vec = VecX<Real>;
  using Settings = BasicSettings<Real>;
  using Result = BasicResult<Real>;

  /// Copies or moves `game` and `solver` into the loop.
  CoEvolution(Game game, Solver solver, Settings settings = {})
      : m_game(std::move(game)), m_solver(std::move(solver)), m_settings(std::move(settings)) {}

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

  [[nodiscard]] const Result& result() const noexcept { return m_result; }
  Settings& settings() noexcept { return m_settings; }
  /// The loop's own game and solver.
  [[nodiscard]] Game& game() noexcept { return m_game; }
  [[nodiscard]] const Game& game() const noexcept { return m_game; }
  [[nodiscard]] Solver& solver() noexcept { return m_solver; }
  [[nodiscard]] const Solver& solver() const noexcept { return m_solver; }

 private:
  Game m_game;
  Solver m_solver;
  Settings m_settings;
  Result m_result;
};

}  // namespace coevo::coevolution

#include "coevo/coevolution/detail/coevolution_impl.hpp"
