// SDPs the solver answers exactly, without interior-point iterations (docs/sdp.md, "Extreme data").
#pragma once
#include <optional>

#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

/// m = 0, a pure eigenvalue question: (P) asks for X = -F_0 ⪰ 0 (no x), (D) is max <F_0, Y> over
/// Y ⪰ 0. When -F_0 ⪰ 0 (every diagonal entry of an LP block >= 0; lambda_min of a dense block
/// >= -n u ||F_0|block||_F, the rounding of the symmetric eigensolver), x = () is optimal with
/// value 0, and so is Y = 0 (<F_0, Y> <= 0 for every Y ⪰ 0): Status::Solved. Otherwise a unit
/// vector v of a block with v'F_0 v > 0 (a positive diagonal entry, or the eigenvector of the
/// largest eigenvalue) gives the Farkas certificate Y = v v' / (v'F_0 v), <F_0, Y> = 1:
/// Status::PrimalInfeasible ((D) is unbounded along Y). Returns nullopt when m >= 1. Exact at any
/// magnitude of F_0 (the limit max_abs_value does not apply to m = 0).
std::optional<Result> solve_without_variables(const Problem& p, const Settings& settings);

}  // namespace coevo::sdp::detail
