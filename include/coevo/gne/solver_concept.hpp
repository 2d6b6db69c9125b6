// What a GNE solver is, for the code that drives one (the co-evolution loop,
// coevolution/coevolution.hpp): an object that solves VI(K(x), F(., x)) (paper eq:vGNE) for a
// game at a state x, from its own warm start or from a given y0, and returns a gne::Result it
// keeps until the next solve. gne::Extragradient<G>, gne::SolodovTseng<G> and
// gne::ForwardBackward<G> are solvers for G. x, y0 and the result are in the game's scalar
// (gne::scalar_t<G>).
#pragma once
#include <concepts>

#include "coevo/core/scalar_types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/result.hpp"

namespace coevo::gne {

template <typename S, typename G>
concept SolverFor = Game<G> && requires(S& s, const G& g, const VecX<scalar_t<G>>& x, const VecX<scalar_t<G>>& y0) {
  { s.solve(g, x) } -> std::convertible_to<const BasicResult<scalar_t<G>>&>;      // warm start (or P_K(0))
  { s.solve(g, x, y0) } -> std::convertible_to<const BasicResult<scalar_t<G>>&>;  // from y0
};

}  // namespace coevo::gne
