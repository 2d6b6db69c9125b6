// MUST NOT COMPILE (ctest CoEvolution.CompileFail.GameWithoutDynamics): gne::AffineGame is a GNE
// game but has no dynamics (no next_state, input, A, B), so it does not satisfy
// coevolution::DynamicGame and the loop must reject it at the declaration with that concept.
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/quadratic_game.hpp"

int main() {
  coevo::gne::AffineGame game(coevo::Mat::Identity(1, 1), coevo::Vec::Zero(1), {1});
  coevo::gne::SolodovTseng<coevo::gne::AffineGame> solver;
  coevo::coevolution::CoEvolution loop(game, solver);
  return loop.run(coevo::Vec(0)).steps;
}
