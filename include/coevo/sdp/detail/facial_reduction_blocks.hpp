// The block bookkeeping of a reduced problem, shared by reduce_to_face (src/sdp/
// facial_reduction_reduce.cpp) and detail::fr::reduce_to_sparse_face (facial_reduction_sparse.cpp):
// each original block's face basis, the reduced problem's blocks, and the refusal of the face {0}.
#pragma once
#include <cstddef>
#include <utility>

#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/problem.hpp"

namespace coevo::sdp::detail::fr {

/// Records V_k (n_k x r_k) as original block k's face basis, rp.V[k]; a block with r_k > 0 becomes
/// the next block of rp.problem (same kind, size r_k), rp.block_of[k] its index (else it stays -1:
/// the block is forced to zero). rp.V and rp.block_of must have one entry per original block.
inline void add_face_block(ReducedProblem& rp, std::size_t k, BlockKind kind, Mat V_k) {
  const Index r = V_k.cols();
  rp.V[k] = std::move(V_k);
  if (r > 0) {
    rp.block_of[k] = static_cast<int>(rp.problem.blocks.size());
    rp.problem.blocks.push_back({kind, r});
  }
}

/// True when no block was kept (the face is {0}); then rp.why says so and rp stays invalid.
inline bool face_is_zero(ReducedProblem& rp) {
  if (!rp.problem.blocks.empty()) return false;
  rp.why = "the face is {0}: every block is forced to zero";
  return true;
}

}  // namespace coevo::sdp::detail::fr
