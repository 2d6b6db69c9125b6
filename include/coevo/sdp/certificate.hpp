// Independent checks of SDP solutions and infeasibility certificates (docs/sdp.md §Checks).
//
// Everything here is recomputed from the Problem data and the returned variables only; no
// solver state is used. The certificate module relies on these functions: a certificate is
// valid because these numbers say so, never because a solver reported "optimal".
//
// Conventions (SDPA form, problem.hpp):
//   (P) min c^T x  s.t.  X = sum_i x_i F_i - F_0 ⪰ 0      (D) max <F_0, Y>  s.t. <F_i, Y> = c_i, Y ⪰ 0
#pragma once
#include <vector>

#include "coevo/sdp/problem.hpp"

namespace coevo::sdp {

/// Smallest eigenvalue of every block of M (symmetric eigensolver for dense blocks, the
/// minimum entry for diagonal ones); structure from `blocks`.
std::vector<double> block_lambda_min(const std::vector<BlockSpec>& blocks, const BlockMatrix& M);

/// min over blocks of block_lambda_min.
double lambda_min(const std::vector<BlockSpec>& blocks, const BlockMatrix& M);

/// The numbers of a primal-dual pair (x, Y), recomputed from the data.
struct SolutionCheck {
  double primal_objective = 0.0;      ///< c^T x
  double dual_objective = 0.0;        ///< <F_0, Y>
  double gap = 0.0;                   ///< c^T x - <F_0, Y>  (= <X, Y> for feasible pairs)
  double rel_gap = 0.0;               ///< |gap| / (1 + |c^T x| + |<F_0, Y>|)   (DIMACS err5 magnitude)
  double complementarity = 0.0;       ///< <X, Y> with X recomputed from x
  /// ||(<F_i, Y> - c_i)_i||_2 / (1 + ||c||_2): infeasibility of (D)'s equations (DIMACS err1 style).
  double dual_equation_residual = 0.0;
  /// max(0, -lambda_min(X)) / (1 + ||F_0||_F): infeasibility of (P) (DIMACS err4 style).
  double primal_cone_violation = 0.0;
  /// max(0, -lambda_min(Y)) / (1 + ||c||_2): infeasibility of (D)'s cone (DIMACS err2 style).
  double dual_cone_violation = 0.0;
  /// ||X_given - (sum x_i F_i - F_0)||_F / (1 + ||F_0||_F) when a slack was passed, else 0.
  double slack_residual = 0.0;
  std::vector<double> lambda_min_X;   ///< per block, X = sum x_i F_i - F_0 recomputed from x
  std::vector<double> lambda_min_Y;   ///< per block
  double min_lambda_X = 0.0;
  double min_lambda_Y = 0.0;
  /// Every block of Y is positive semidefinite as far as its computed eigenvalues can tell: a
  /// diagonal block has no negative entry, a dense block of size n has lambda_min >= -n u ||Y_k||_F
  /// (u = 2^-53; the symmetric eigensolver returns the eigenvalues of Y_k + E, ||E||_2 <= n u ||Y_k||,
  /// so a smaller negative value is rounding, not a direction of negative curvature).
  bool Y_psd_within_rounding = true;
};

/// Checks (x, Y). X is recomputed from x; pass `X_given` (e.g. the solver's slack) to also get
/// its distance to the recomputed one. Throws coevo::invalid_input on mismatched sizes.
SolutionCheck check_solution(const Problem& problem, const Vec& x, const BlockMatrix& Y,
                             const BlockMatrix* X_given = nullptr);

/// The worst error of a checked pair relative to its tolerance, the rule Solver::solve() classes
/// its own pairs by (detail::checked_tolerance_merit): the primal error max(slack residual,
/// primal cone violation), the dual cone violation and the dual equation residual over eps_feas,
/// the relative gap over eps_gap. <= 1: the pair meets the tolerances; <= Settings::reduced_factor:
/// reduced accuracy. +inf when a number is not finite.
double tolerance_merit(const SolutionCheck& check, double eps_feas, double eps_gap);

/// Farkas certificate that (P) is infeasible: Y ⪰ 0, <F_i, Y> = 0 (i >= 1), <F_0, Y> > 0.
/// Numbers are for Y / <F_0, Y> (so the normalised objective is 1).
struct PrimalInfeasibilityCheck {
  double f0_dot_y = 0.0;        ///< <F_0, Y> before normalisation (must be > 0)
  double equation_residual = 0.0;  ///< ||(<F_i, Y>)_i||_2 / <F_0, Y>
  double lambda_min = 0.0;      ///< lambda_min(Y) / <F_0, Y>
  /// f0_dot_y > 0, equation_residual <= tol * (1 + max_i ||F_i||_F), lambda_min >= -tol.
  [[nodiscard]] bool valid(double tol) const;
  double f_scale = 1.0;  ///< 1 + max_i ||F_i||_F (i >= 1)
};
PrimalInfeasibilityCheck check_primal_infeasibility(const Problem& problem, const BlockMatrix& Y);

/// Farkas certificate that (D) is infeasible: x with sum x_i F_i ⪰ 0 and c^T x < 0.
/// Numbers are for x / (-c^T x).
struct DualInfeasibilityCheck {
  double c_dot_x = 0.0;     ///< c^T x before normalisation (must be < 0)
  double lambda_min = 0.0;  ///< lambda_min(sum x_i F_i) / (-c^T x)
  /// c_dot_x < 0 and lambda_min >= -tol.
  [[nodiscard]] bool valid(double tol) const;
};
DualInfeasibilityCheck check_dual_infeasibility(const Problem& problem, const Vec& x);

}  // namespace coevo::sdp
