// The explicit instantiations of the interior-point method (detail/ipm.hpp): Ipm<double>, the one
// Solver runs, and Ipm<long double> (tested on its own, tests/unit/sdp/solver_test.cpp). The only TU
// that compiles the steps (detail/ipm_*.hpp); the header declares both extern for every other.
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/detail/ipm_checks.hpp"
#include "coevo/sdp/detail/ipm_direction.hpp"
#include "coevo/sdp/detail/ipm_operators.hpp"
#include "coevo/sdp/detail/ipm_run.hpp"
#include "coevo/sdp/detail/ipm_schur.hpp"
#include "coevo/sdp/detail/ipm_setup.hpp"
#include "coevo/sdp/detail/ipm_start.hpp"
#include "coevo/sdp/detail/ipm_step.hpp"

namespace coevo::sdp::detail {

template struct Ipm<double>;
template struct Ipm<long double>;

}  // namespace coevo::sdp::detail
