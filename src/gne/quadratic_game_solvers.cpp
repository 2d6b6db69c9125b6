// The explicit instantiations behind the extern templates at the end of gne/quadratic_game.hpp.
#include "coevo/gne/quadratic_game.hpp"

namespace coevo::gne {
template class ProjectionSolver<QuadraticGame, ProjectionMethod::Extragradient>;
template class ProjectionSolver<QuadraticGame, ProjectionMethod::SolodovTseng>;
template class ForwardBackward<QuadraticGame>;
template class ProjectionSolver<BasicQuadraticGame<long double>, ProjectionMethod::Extragradient>;
template class ProjectionSolver<BasicQuadraticGame<long double>, ProjectionMethod::SolodovTseng>;
template class ForwardBackward<BasicQuadraticGame<long double>>;
}  // namespace coevo::gne
