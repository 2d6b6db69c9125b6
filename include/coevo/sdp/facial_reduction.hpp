// Facial reduction for SDPA-form SDPs whose (D) has no strictly feasible Y (issue 17 item 4,
// docs/sdp.md "QAP above qap5" and "Facial reduction").
//
//   (P) min c^T x  s.t.  X = sum_i x_i F_i - F_0 ⪰ 0      (D) max <F_0, Y>  s.t. <F_i, Y> = c_i, Y ⪰ 0
//
// An exposing vector is y with Z = sum_{i>=1} y_i F_i ⪰ 0, Z != 0 and c^T y = 0: every feasible Y
// then has <Z, Y> = c^T y = 0, so Z Y = 0 and Y = V W V' with V a basis of null(Z) (Borwein and
// Wolkowicz 1981; Permenter and Parrilo). The reduced problem, F_i -> V' F_i V with a linearly
// independent subset of its constraints, has the same feasible Y and value.
//
//   const Vec y = *coevo::sdp::find_exposing_vector(p);       // the auxiliary problem
//   const auto chk = coevo::sdp::verify_exposing_vector(p, y);  // independent: never use y unverified
//   if (chk.valid) { const auto face = coevo::sdp::reduce_to_face(p, chk.V); ... }
//
// Solver::solve() does this itself (Settings::facial_reduction, solve_on_face): see
// Result::facial_reduction. The steps live in src/sdp/facial_reduction_{search,verify,reduce,solve}.cpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp {

/// The independent check of one exposing vector y, recomputed from the data only: Z = sum y_i F_i
/// is assembled and its symmetric eigenvalues computed per block.
struct ExposingCheck {
  bool valid = false;
  std::string why;               ///< why it was refused (empty when valid)
  double norm_Z = 0.0;           ///< ||Z||_F
  double lambda_max = 0.0;       ///< largest eigenvalue of Z over the blocks
  double lambda_min = 0.0;       ///< smallest eigenvalue of Z (>= -allowance * lambda_max when valid)
  /// Largest |eigenvalue| among those of the face (the eigenvalues below the clear gap).
  double null_spread = 0.0;
  double lambda_min_range = 0.0;  ///< smallest eigenvalue above the gap (the range of Z)
  double c_dot_y = 0.0;           ///< c^T y
  double c_dot_y_rel = 0.0;       ///< |c^T y| / (||c||_2 ||y||_2)
  Index rank = 0;                 ///< number of eigenvalues treated as nonzero (the face loses this many)
  std::vector<Mat> V;             ///< per block: orthonormal basis of the null space of Z (n_k x r_k)
};

/// Tolerances of verify_exposing_vector: no eigenvalue of Z below -allowance * lambda_max(Z);
/// the face is the eigenspace below the largest ratio mu_{j+1} / max(mu_j, allowance lambda_max)
/// of consecutive eigenvalues with mu_{j+1} > gap * lambda_max, a ratio that must be >= 1e3 (a clear
/// gap); |c^T y| <= c_rounding * ||c||_2 ||y||_2. Every feasible Y then has
/// <P, Y> <= (|c^T y| + max(0, -lambda_min) tr Y) / lambda_min_range off the face (P its complement
/// projector), since Z ⪰ lambda_min I and <Z, Y> = c^T y.
struct ExposingTolerances {
  double allowance = 1e-9;
  double gap = 1e-6;
  double c_rounding = 1e-12;  ///< |c^T y| <= c_rounding * ||c|| ||y|| (rounding level)
};

/// Checks y (size m) as an exposing vector of p: Z != 0, Z ⪰ 0 up to the allowance, a clear gap
/// between the zero and the positive eigenvalues, c^T y ≈ 0. Throws coevo::invalid_input on a
/// wrong size of y or a non-finite entry.
ExposingCheck verify_exposing_vector(const Problem& p, const Vec& y, const ExposingTolerances& tol = {});

/// A bound on the trace of every feasible Y of (D), proved from the data: x_hat with
/// S = sum x_hat_i F_i ⪰ lambda_min I, lambda_min > 0 (recomputed from the data, lowered by a rounding
/// allowance u (m + n_max) sum |x_hat_i| ||F_i||_F), gives lambda_min tr Y <= <S, Y> = c'x_hat for
/// every feasible Y. x_hat is the least-squares fit sum x_i F_i ~ I (dense up to 1e6 svec
/// entries, above that the normal equations of the sparse svec matrix, m up to ~4400). `valid` is
/// false when no positive definite combination was found: (D)'s feasible set may then be unbounded
/// (an optimum at infinity cannot be excluded).
struct TraceBound {
  bool valid = false;
  std::string why;          ///< why there is no bound (empty when valid)
  double bound = 0.0;       ///< max(0, c'x_hat) / lambda_min
  double lambda_min = 0.0;  ///< of S, after the rounding allowance
  double c_dot_x = 0.0;     ///< c'x_hat
  Vec x;                    ///< x_hat
};
TraceBound dual_trace_bound(const Problem& p);

/// Looks for an exposing vector of p from the data alone: Permenter and Parrilo's auxiliary problem
/// {y : Z(y) = sum y_i F_i ⪰ 0, c^T y = 0, tr Z(y) = 1} (c^T y = 0 and tr Z = 1 eliminated through
/// two pivots of few entries, so its F_j stay sparse) solved by Solver with `settings` (facial
/// reduction, restarts, re-solves and the endgame off; at most 60 iterations; Solver::solve() gives
/// it at most three times the wall time of the runs before it, >= 0.2 s). An interior-point iterate
/// lies near the relative interior of that set, so its Z has the largest rank. Nothing when the
/// auxiliary problem is infeasible (a strictly feasible Y exists) or its answer does not pass
/// verify_exposing_vector.
/// find_exposing_vector ignores settings.callback; search_exposing_vector passes it to the auxiliary
/// run and says how many iterations that run made (Solver::solve() counts them in Info::iterations).
std::optional<Vec> find_exposing_vector(const Problem& p, const Settings& settings = {});
struct ExposingSearch {
  std::optional<Vec> y;              ///< a verified exposing vector, or nothing
  int iterations = 0;                ///< iterations of the auxiliary run (0 when none was needed)
  Status status = Status::Unsolved;  ///< the auxiliary run's status (Unsolved when none ran)
};
ExposingSearch search_exposing_vector(const Problem& p, const Settings& settings = {});

/// The problem restricted to the face {Y = V W V'} (V per block, from ExposingCheck::V: a block
/// with r_k = n_k is copied unchanged, one with r_k = 0 dropped; a diagonal block's V must select
/// entries), with a linearly independent subset of the constraints (column-pivoted QR of the
/// isometric svec of V'F_iV); every dropped constraint is checked to be implied.
struct ReducedProblem {
  bool valid = false;
  std::string why;                 ///< why the reduction was refused (a dropped constraint not implied)
  Problem problem;                 ///< blocks of size r_k (dropped where r_k = 0)
  std::vector<Mat> V;              ///< per original block
  std::vector<int> block_of;       ///< per original block: its index in problem.blocks, or -1
  std::vector<Index> kept;         ///< 0-based original constraint index of each reduced variable
  double implied_residual = 0.0;   ///< worst relative inconsistency of a dropped constraint's c_i
  /// sin of the angle between span(V) and the verified face: 0 for reduce_to_face (V is the
  /// eigenbasis); for detail::fr::reduce_to_sparse_face (V sparse, not orthonormal) a bound
  /// ||Z Q||_F / lambda_min_range with Q an orthonormal basis of span(V), added to the face's angle.
  double basis_angle = 0.0;
  /// Y = V W V' (blockwise) of a W of the reduced problem.
  [[nodiscard]] BlockMatrix lift(const std::vector<BlockSpec>& original_blocks, const BlockMatrix& W) const;
  /// x of the reduced problem as an x of the original: zero for the dropped constraints.
  [[nodiscard]] Vec lift_x(Index m, const Vec& x_reduced) const;
};
ReducedProblem reduce_to_face(const Problem& p, const std::vector<Mat>& V);

/// What Solver::solve() does when Settings::facial_reduction is Auto and its runs ended without an
/// optimal pair (AlmostSolved, Stalled, NumericalError): up to Settings::facial_reduction_max rounds
/// of (search_exposing_vector on the problem reduced so far, verify_exposing_vector, reduce_to_face,
/// solve the reduced problem); an answer is returned only when the reduced run is optimal and the
/// lifted answer passes the acceptance rule on the original data (FacialReductionRecord, docs/sdp.md
/// "Acceptance of the face's answer"): a proved trace bound (dual_trace_bound), value_miss_bound <=
/// eps_gap (1 + |c'x| + |<F_0, Y>|), face_residual_bound <= eps_feas, and the checks of the lifted Y
/// and of the reduced pair. `failed` supplies the status returned when nothing is found. The
/// callback sees the auxiliary and the reduced runs' iterations numbered on from first_iteration.
/// `attempted` is false when no reduced problem was solved. With `data_only` no auxiliary problem
/// runs: only a face the data expose exactly (detail::fr::data_exposing_vector with the sparse
/// basis of detail/facial_reduction_sparse.hpp) is used (Solver::solve()'s step before its runs).
struct FacialReductionOutcome {
  struct Run {
    std::string what, outcome;
    int iterations = 0;
  };
  bool attempted = false;  ///< a verified exposing vector was found and a reduced problem solved
  /// Status::Solved with the record filled, or the failure's status (NumericalError, the reduced
  /// run's pair and the refused face's record when the acceptance rule refused the lifted answer)
  Result result;
  std::string why;         ///< one line on what happened
  int iterations = 0;      ///< iterations of every run below (auxiliary and reduced)
  std::vector<Run> runs;   ///< the auxiliary and reduced runs, in order
};
FacialReductionOutcome solve_on_face(const Problem& p, const Result& failed, const Settings& settings,
                                     double elapsed_s, int first_iteration = 0, bool data_only = false);

}  // namespace coevo::sdp
