// Result of the interior-point SDP solver.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/sdp/problem.hpp"

namespace coevo::sdp {

struct Info {
  int iterations = 0;
  double primal_objective = std::numeric_limits<double>::quiet_NaN();  ///< c^T x
  double dual_objective = std::numeric_limits<double>::quiet_NaN();    ///< <F_0, Y>
  double rel_gap = std::numeric_limits<double>::quiet_NaN();
  double primal_infeasibility = std::numeric_limits<double>::quiet_NaN();  ///< see IterationInfo
  double dual_infeasibility = std::numeric_limits<double>::quiet_NaN();
  double mu = std::numeric_limits<double>::quiet_NaN();
  int schur_regularisations = 0;  ///< how often the Schur matrix needed a diagonal shift
  int facial_reductions = 0;      ///< verified exposing vectors used (Result::facial_reduction)
  double setup_time_s = 0.0;
  double solve_time_s = 0.0;
};

/// Set when Solver::solve() answered through facial reduction (Settings::facial_reduction, issue 17
/// item 4, docs/sdp.md "Facial reduction"): (D) had no strictly feasible Y, verified exposing
/// vectors y_k (Z_k = sum_i (y_k)_i F_i ⪰ 0, c^T y_k = 0) confined every feasible Y to the face
/// Y = V W V', and the reduced problem (F_i -> V'F_iV, independent constraints) was solved. Then:
///   * Result::Y = V W V' is ⪰ 0 and feasible for the original (D) (dual_equation_residual);
///   * Result::x solves the reduced (P): x_i = 0 for the dropped (implied) constraints, and
///     V' X V ⪰ 0 (reduced_primal_cone_violation) but X = sum x_i F_i - F_0 itself is in general
///     not ⪰ 0 ((P)'s optimum is not attained; X + t Z is, for t large enough, at the same c^T x);
///     solve_on_face then moves x along the y_k when a t gives X ⪰ 0 within eps_feas at c^T x
///     unchanged to eps_gap / 10 (x_lifted); Result::X is the original slack, recomputed from x;
///   * weak duality on the face: every feasible Y of (D) lies in the face (up to face_residual_bound)
///     and has <F_0, Y> <= c^T x, so [<F_0, Y>, c^T x] brackets the optimal value of (D);
///   * the acceptance rule (facial_reduction.hpp, solve_on_face): every feasible Y has
///     tr Y <= trace_bound (proved) and mass <= off_face_mass_bound off the face (proved); to first
///     order in the certificate's error the value can miss the optimum by value_miss_bound, which
///     was <= eps_gap (1 + |c'x| + |<F_0, Y>|).
struct FacialReductionRecord {
  int reductions = 0;                ///< number of verified exposing vectors used (0: not applied)
  std::vector<Index> original_dims;  ///< block sizes of the original problem
  std::vector<Index> face_dims;      ///< block sizes r_k of the face (0: block forced to zero)
  std::vector<Mat> V;                ///< per original block, orthonormal basis of the face (n_k x r_k)
  std::vector<Vec> exposing_y;       ///< the exposing vectors, each for the problem reduced before it
  double certificate_lambda_min = 0.0;  ///< worst lambda_min(Z_k) / lambda_max(Z_k) (>= -allowance)
  double certificate_c_dot_y = 0.0;     ///< worst |c^T y_k| / (||c|| ||y_k||) (rounding level)
  /// Bound on <P, Y> / tr Y for the returned Y and P the projector off the face: 0 for an exact face.
  double face_residual_bound = 0.0;
  Index constraints_kept = 0;        ///< m of the last reduced problem
  double implied_residual = 0.0;     ///< worst inconsistency of a dropped (implied) constraint
  double reduced_primal_cone_violation = 0.0;  ///< of V'XV, as in SolutionCheck
  double reduced_rel_gap = 0.0;                ///< of the reduced pair
  double reduced_slack_residual = 0.0;         ///< of the reduced pair
  double trace_bound = 0.0;          ///< proved bound on tr Y over (D)'s feasible set (dual_trace_bound)
  double off_face_mass_bound = 0.0;  ///< proved bound on <I - VV', Y> over (D)'s feasible set
  double face_angle_bound = 0.0;     ///< angle to the exact face, to first order in the certificate's error
  double value_miss_bound = 0.0;     ///< (a + 2 angle ||B|| + angle^2 ||X||) trace_bound, see the rule
  int auxiliary_iterations = 0;      ///< iterations of the auxiliary problems (counted in Info::iterations)
  int reduced_iterations = 0;        ///< iterations of the reduced runs (counted in Info::iterations)
  bool x_lifted = false;             ///< x moved along the y_k: X = sum x_i F_i - F_0 ⪰ 0 (within eps_feas)
};

/// Status::Solved is "optimal". Statuses used: Solved, AlmostSolved, PrimalInfeasible,
/// DualInfeasible, MaxIterations, TimeLimit, Stalled, NumericalError.
struct Result {
  Status status = Status::Unsolved;
  std::string message = "solve() was not called";  ///< one line: why it stopped
  Vec x;          ///< (P) variable
  BlockMatrix X;  ///< primal slack, ⪰ 0 (equals sum x_i F_i - F_0 up to the primal residual)
  BlockMatrix Y;  ///< (D) variable, ⪰ 0
  Info info;
  /// Status::PrimalInfeasible: Y ⪰ 0 with <F_0, Y> = 1 and <F_i, Y> ≈ 0 (Farkas: no x is feasible).
  BlockMatrix certificate_Y;
  /// Status::DualInfeasible: sum x_i F_i ⪰ 0 (approximately) with c^T x = -1 (no Y is feasible;
  /// (P) is unbounded along x if it is feasible).
  Vec certificate_x;
  /// Filled when the answer came through facial reduction (reductions > 0); see the record.
  FacialReductionRecord facial_reduction;
};

}  // namespace coevo::sdp
