// Explicit instantiations of the scalar-generic dense interior-point method (detail/dense_ipm.hpp)
// for double, long double and binary128, and its flop estimate.
#include "coevo/sdp/detail/dense_ipm_impl.hpp"

namespace coevo::sdp::detail {

template DenseIpmOutcome solve_dense_ipm<double>(const Problem&, double, double, const Settings&, int, double);
template DenseIpmOutcome solve_dense_ipm<long double>(const Problem&, double, double, const Settings&, int, double);
#if defined(__SIZEOF_FLOAT128__)
template DenseIpmOutcome solve_dense_ipm<binary128>(const Problem&, double, double, const Settings&, int, double);
#endif

double quad_iteration_flops(const Problem& p) {
  const auto m = static_cast<double>(p.num_variables());
  double f = m * m * m / 3.0;
  for (const auto& b : p.blocks) {
    const auto n = static_cast<double>(b.size);
    // per constraint: X^{-1} F_j Y (at most 2 n^3 per block), then <F_i, G_j> for all i (at most
    // m n^2); per iteration: factors, inverses, the two directions and four step lengths (~14 n^3)
    // (and ~200 flops' worth of allocations and small eigenproblems per block: LP entries are 1 x 1 blocks)
    f += b.kind == BlockKind::Dense ? m * (2.0 * n * n * n + m * n * n) + 14.0 * n * n * n + 200.0
                                    : m * n * (2.0 + m) + 214.0 * n;
  }
  return f;
}

}  // namespace coevo::sdp::detail
