// What the co-evolution loop (coevolution/coevolution.hpp) needs from a game: a GNE game
// (gne::Game: the solvers' part) whose equilibrium drives an LTI system (paper
// eq:linear_dynamics, eq:controller, eq:closed_loop_dynamics):
//   input(y)         u = K y                          (paper eq:controller, kappa(x, y) = K y)
//   next_state(y, x) x+ = A x + B K y                 (paper eq:closed_loop_dynamics)
//   A(), B()         the system matrices (sparse): the Definition def:e_GNEP check at the end
//                    solves (I - A) x* = B K y*
// The state enters the game through F(y, x) and Omega(x) (gne/game.hpp). gne::QuadraticGame and
// the market game (coevolution/market_game.hpp) are dynamic games; gne::AffineGame (no dynamics)
// is not.
#pragma once
#include <concepts>

#include "coevo/core/scalar_types.hpp"
#include "coevo/gne/game.hpp"

namespace coevo::coevolution {

/// The dynamics part alone (see the file comment).
/// Vectors and matrices are in the game's scalar gne::scalar_t<G>.
template <typename G>
concept LtiDynamics = requires(const G& g, const VecX<gne::scalar_t<G>>& y, const VecX<gne::scalar_t<G>>& x) {
  { g.input(y) } -> std::convertible_to<VecX<gne::scalar_t<G>>>;          // u = K y, paper eq:controller
  { g.next_state(y, x) } -> std::convertible_to<VecX<gne::scalar_t<G>>>;  // A x + B K y, eq:closed_loop_dynamics
  { g.A() } -> std::convertible_to<const SpMatX<gne::scalar_t<G>>&>;      // n x n
  { g.B() } -> std::convertible_to<const SpMatX<gne::scalar_t<G>>&>;      // n x m
};

/// A game the co-evolution loop can run.
template <typename G>
concept DynamicGame = gne::Game<G> && LtiDynamics<G>;

}  // namespace coevo::coevolution
