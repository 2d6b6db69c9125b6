// The diagonal rescaling fallback of Solver::solve() (docs/sdp.md): the scaled problem and the
// maps of its pair back to the original data. (Moved out of src/sdp/solver.cpp, session 14.)
#pragma once
#include <vector>

#include "coevo/sdp/problem.hpp"

namespace coevo::sdp::detail {

// Diagonal scaling of a badly scaled problem (the fallback of Solver::solve): per block a
// congruence F_i -> D F_i D with D_jj = 1/sqrt(max_{i>=1,s} |(F_i)_js|) (diagonal blocks:
// D_jj^2 = 1/max_i |(F_i)_jj|), then variables x_i = s_i x'_i with s_i = 1/||D F_i D||_F. The
// scaled pair maps back by x = s .* x', X = D^{-1} X' D^{-1}, Y = D Y' D (so <F_i, Y> and every
// objective are unchanged).
struct Scaling {
  std::vector<Vec> d;  // per block
  Vec s;
  Problem scaled;
  double spread = 1.0;  // max / min of the factors d_j^2 and s_i: ~1 means already well scaled
};

Scaling make_scaling(const Problem& p);

// B -> diag(f(d)) B diag(f(d)) blockwise (f(d) = d or 1/d).
void congruence(const std::vector<BlockSpec>& blocks, const Scaling& sc, bool inverse, BlockMatrix& B);

}  // namespace coevo::sdp::detail
