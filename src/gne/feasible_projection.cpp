// The projector onto K(x) (gne/feasible_projection.hpp), compiled once for double and long double.
#include "coevo/gne/feasible_projection.hpp"

namespace coevo::gne {
template class BasicFeasibleSetProjector<double>;
template class BasicFeasibleSetProjector<long double>;
}  // namespace coevo::gne
