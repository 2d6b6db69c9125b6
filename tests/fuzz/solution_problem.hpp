// The fixed problem whose solution files fuzz_solution reads (and the seed corpus test, and the
// solution tests of tests/unit/sdp/sdpa_io_test.cpp): m = 2, a dense block of size 3 and a
// diagonal block of size 2, so that every rule of parse_solution is reachable.
#pragma once
#include "coevo/sdp/problem.hpp"

namespace coevo::fuzz {

inline coevo::sdp::Problem solution_problem() {
  using coevo::sdp::BlockKind;
  coevo::sdp::Problem p;
  const auto b0 = p.add_block(BlockKind::Dense, 3);
  const auto b1 = p.add_block(BlockKind::Diagonal, 2);
  const auto i1 = p.add_variable(1.0);
  const auto i2 = p.add_variable(-0.5);
  p.add_entry(0, b0, 0, 1, 1.0);
  p.add_entry(i1, b0, 0, 0, 1.0);
  p.add_entry(i1, b0, 2, 2, 2.0);
  p.add_entry(i2, b1, 1, 1, -1.0);
  p.add_entry(i2, b0, 1, 2, 0.25);
  p.validate();
  return p;
}

}  // namespace coevo::fuzz
