// The explicit instantiations of the interior-point method (detail/ipm.hpp): Ipm<double>, the one
// Solver runs, Ipm<long double> (tested on its own, tests/unit/sdp/solver_test.cpp) and
// Ipm<binary128>, the re-solve of Solver::solve() (detail/resolve.hpp), with the re-solve driver
// resolve_in for the three. The only TU that compiles the steps (detail/ipm_*.hpp); the headers
// declare them extern for every other.
//
// detail/ipm.hpp must stay the first include: the binary128 std:: overloads of scalar_traits.hpp
// have to precede <Eigen/Core> (see there).
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/detail/ipm_checks.hpp"
#include "coevo/sdp/detail/ipm_direction.hpp"
#include "coevo/sdp/detail/ipm_operators.hpp"
#include "coevo/sdp/detail/ipm_resolve.hpp"
#include "coevo/sdp/detail/ipm_run.hpp"
#include "coevo/sdp/detail/ipm_schur.hpp"
#include "coevo/sdp/detail/ipm_setup.hpp"
#include "coevo/sdp/detail/ipm_start.hpp"
#include "coevo/sdp/detail/ipm_step.hpp"

namespace coevo::sdp::detail {

template struct Ipm<double>;
template struct Ipm<long double>;
#if defined(__SIZEOF_FLOAT128__)
template struct Ipm<binary128>;
#endif

template QuadOutcome resolve_in<double>(const Problem&, double, double, const Settings&, int, double);
template QuadOutcome resolve_in<long double>(const Problem&, double, double, const Settings&, int, double);
#if defined(__SIZEOF_FLOAT128__)
template QuadOutcome resolve_in<binary128>(const Problem&, double, double, const Settings&, int, double);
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
