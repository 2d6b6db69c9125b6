// The explicit instantiation of the interior-point method Ipm<double> (detail/ipm.hpp): the only
// TU that compiles its steps (detail/ipm_*.hpp); the header declares it extern for every other.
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

}  // namespace coevo::sdp::detail
