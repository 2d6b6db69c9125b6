// The dual active-set projection onto a polyhedron (gne/polyhedral_projection.hpp), compiled
// once for double and long double.
#include "coevo/gne/polyhedral_projection.hpp"

namespace coevo::gne {
template class BasicPolyhedralProjector<double>;
template class BasicPolyhedralProjector<long double>;
}  // namespace coevo::gne
