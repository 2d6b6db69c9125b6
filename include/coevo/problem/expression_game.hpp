// The game of a Problem whose agents may have expression-defined f_i (problem::ExpressionCost):
//   F(y, x) = F_track(y, x) + col(grad f_i(y_i)),
// F_track the tracking part of eq:costfun_new (gne::QuadraticGame's formulas, with R_i, r_i for
// the quadratic agents), grad f_i from the agents' gradient expressions (muparser, compiled once).
// Satisfies gne::GameWithCosts, gne::GameWithConstants and coevolution::DynamicGame, so the GNE
// solvers and the co-evolution loop run on it. Its constants() are those of problem/constants.hpp:
// eta and ell derived from the USER-SUPPLIED mu_i, L_i (exact = false); problem/bounds.hpp checks
// them.
//
//   auto game = coevo::problem::make_expression_game(pb, 0.5);   // K_i = 0.5 Kbar_i
//   coevo::gne::ProjectionSolver solver;  const auto& r = solver.solve(game, x);
#pragma once
#include <memory>

#include "coevo/core/types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

class ExpressionGame {
 public:
  /// Validates `problem` (throws coevo::invalid_input) and compiles the expressions; omega finite
  /// and >= 0. Works for a purely quadratic problem too (then it equals make_game's game).
  ExpressionGame(const Problem& problem, double omega);
  ~ExpressionGame();
  ExpressionGame(ExpressionGame&&) noexcept;
  ExpressionGame& operator=(ExpressionGame&&) noexcept;
  ExpressionGame(const ExpressionGame&) = delete;
  ExpressionGame& operator=(const ExpressionGame&) = delete;

  // gne::Game
  [[nodiscard]] Index num_agents() const { return m_track.num_agents(); }
  [[nodiscard]] Index block_offset(Index i) const { return m_track.block_offset(i); }
  [[nodiscard]] Index block_size(Index i) const { return m_track.block_size(i); }
  [[nodiscard]] Index dimension() const { return m_track.dimension(); }
  [[nodiscard]] Index state_dimension() const { return m_track.state_dimension(); }
  [[nodiscard]] const gne::ProductSet& local_set() const { return m_track.local_set(); }
  [[nodiscard]] const gne::SharedConstraints& shared_constraints() const { return m_track.shared_constraints(); }
  /// out = F_track(y, x) + col(grad f_i(y_i)) (paper eq:vGNE).
  void pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const;
  /// J_i(y, x) = tracking term + f_i(y_i) (eq:costfun_new).
  [[nodiscard]] double cost(Index i, const Vec& y, const Vec& x) const;
  /// eta, ell from the supplied bounds, theta exact (problem::Constants::at; exact = false when
  /// some f_i is an expression).
  /// Computed on the first call (p x p eigenproblems).
  [[nodiscard]] gne::MonotonicityConstants constants() const;

  // coevolution::LtiDynamics
  [[nodiscard]] Vec input(const Vec& y) const { return m_track.input(y); }
  [[nodiscard]] Vec next_state(const Vec& y, const Vec& x) const { return m_track.next_state(y, x); }
  [[nodiscard]] const SpMat& A() const { return m_track.A(); }
  [[nodiscard]] const SpMat& B() const { return m_track.B(); }

  /// The tracking part alone (the quadratic game without the expression f_i).
  [[nodiscard]] const gne::QuadraticGame& tracking() const { return m_track; }
  /// True when agent i's f_i is an expression.
  [[nodiscard]] bool is_expression(Index i) const;

  struct Impl;

 private:
  gne::QuadraticGame m_track;
  std::unique_ptr<Impl> m;
};

/// ExpressionGame(problem, omega).
[[nodiscard]] ExpressionGame make_expression_game(const Problem& problem, double omega);

}  // namespace coevo::problem
