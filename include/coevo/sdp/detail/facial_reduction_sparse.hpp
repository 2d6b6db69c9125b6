// A sparse reduction to a face the data expose exactly (src/sdp/facial_reduction_sparse.cpp;
// docs/sdp.md "Facial reduction at scale (session 13)").
//
// When Z = sum y_i F_i has, in every dense block, exact low rank r (a pivoted Cholesky Z = L L' leaves
// a remainder at rounding level, e.g. gpp's F_1 = J = 1 1'), the face null(Z) has the basis
//   V = (columns j outside the pivot rows P):  e_j - sum_t ((L_P')^{-1} L_j')_t e_{P_t}
// (gpp: V = [I; -1'] up to a permutation), so V'E_abV stays one entry for a, b outside P and only
// the F_i touching the r pivot rows become dense. The reduced matrices are accumulated entry by
// entry (no dense n^2 x m matrix), the independent constraints found by peeling columns with a
// private entry (such a column is at distance >= that entry from the span of the others) and a dense
// QR of the rest; no size refusal for gpp500. Not orthonormal: ReducedProblem::V is this basis, the
// lift is Y = V W V' as before, and basis_angle bounds the angle between span(V) and the verified
// face (sin <= ||Z Q||_F / lambda_min_range, Q an orthonormal basis of span(V)).
#pragma once
#include <optional>

#include "coevo/sdp/facial_reduction.hpp"

namespace coevo::sdp::detail::fr {

/// The reduced problem on the face of the verified exposing vector y (chk = its check) through the
/// sparse basis above; nothing when it does not apply (a dense block of Z is not of exact low rank,
/// or its rank exceeds a quarter of the block), in which case reduce_to_face(p, chk.V) is the route.
/// A returned problem may be invalid with a reason (a dropped constraint not implied, too large).
std::optional<ReducedProblem> reduce_to_sparse_face(const Problem& p, const Vec& y, const ExposingCheck& chk);

}  // namespace coevo::sdp::detail::fr

namespace coevo::sdp::detail::fr {

/// Solver::solve()'s step before its runs: solve_without_variables (m = 0), else, with
/// Settings::facial_reduction Auto, a face the data expose exactly (a constraint with c_i = 0 and
/// F_i psd of exact low rank: gpp's <J, Y> = 0) solved on its sparse basis before any run on the
/// full problem (solve_on_face with data_only: the same acceptance rule on the original data).
/// Nothing when neither applies. When the face's answer is refused, the full solve runs here (its
/// result carries every iteration of both; the callback's numbering restarts with it).
std::optional<Result> solve_before_the_run(const Problem& p, const Settings& settings);

}  // namespace coevo::sdp::detail::fr
