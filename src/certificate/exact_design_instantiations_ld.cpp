// The exact design in long double (the dense path; the sparse one is double only): the explicit
// instantiations behind the extern templates of certificate/exact_design.hpp and
// certificate/detail/exact_kernels.hpp.
#include "coevo/certificate/detail/exact_design_impl.hpp"

namespace coevo::certificate {
namespace detail {
COEVO_EXACT_KERNELS(, long double)
template struct ExactEngine<long double>;
}  // namespace detail
template class BasicExactDesigner<long double>;
}  // namespace coevo::certificate
