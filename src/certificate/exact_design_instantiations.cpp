// The exact design in double: the explicit instantiations behind the extern templates of
// certificate/exact_design.hpp and certificate/detail/exact_kernels.hpp (long double:
// exact_design_instantiations_ld.cpp, a separate translation unit so the two compile in parallel).
#include "coevo/certificate/detail/exact_design_impl.hpp"

namespace coevo::certificate {
namespace detail {
COEVO_EXACT_KERNELS(, double)
template struct ExactEngine<double>;
}  // namespace detail
template class BasicExactDesigner<double>;
}  // namespace coevo::certificate
