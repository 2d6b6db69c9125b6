// The orthogonal NT polish of Solver::solve() (docs/sdp.md, "control: the orthogonal NT polish
// (session 14)"): interior-point iterations in double from a pair with X, Y positive definite,
// whose Newton system is solved in the square-root (least-squares) form of the Nesterov-Todd Schur
// system by a QR factorisation, never by forming M = B B'.
//
// With the NT scaling G of each block (X = L L', Y = R R', R'L = U S V', G = L V S^{-1/2}: the scaled
// pair G^{-1} X G^{-T} = G' Y G = S is diagonal), the Schur matrix of the NT direction is M = B B',
// B_i = svec(G^{-1} F_i G^{-T}) (m x D, D = sum of the blocks' svec sizes). The direction solves
//   v + B' dx = r~,   B v = rd,     dY = G^{-T} smat(v) G^{-1},  dX = sum dx_i F_i,
// which is the least-squares problem min ||r~ - B' dx|| with the dual equations as constraints; by
// a thin QR of B' = Q R: y = R^{-T} rd, v = r~ - Q Q' r~ + Q y, dx = R^{-1} (Q' r~ - y). Householder QR
// is backward stable, so the direction's dual error <F_i, dY> - rd is ~eps ||B|| ||v||, where the
// Cholesky factor of M (shifted once M is numerically singular, control-type LMIs from mu ~ 1e-6)
// leaves ~eps cond(M) ||rhs||. X is recomputed from x, so (P)'s equation holds exactly.
#pragma once
#include <limits>
#include <string>

#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

struct PolishOutcome {
  /// False when the polish could not start: X = sum x_i F_i - F_0 or Y not positive definite
  /// (Cholesky), or the size caps (Settings::orthogonal_polish_max_entries, _cost); `why` says which.
  bool started = false;
  /// True when an iterate passed check_solution at the tolerances of st (checked_tolerance_merit
  /// <= 1): then `result` holds it, Status::Solved, its Info the checked numbers.
  bool accepted = false;
  bool interrupted = false;  ///< Settings::callback returned false (then never accepted)
  Result result;
  /// The best checked iterate (lowest checked_tolerance_merit) after the start, classed by
  /// class_by_check; empty x when no iterate was made.
  Result best;
  double best_merit = std::numeric_limits<double>::infinity();
  double start_merit = std::numeric_limits<double>::infinity();  ///< of the starting pair
  int iterations = 0;
  std::string why;  ///< why it stopped (or did not start)
  double work = 0.0;  ///< flops of the iterations made (orthogonal_polish_iteration_flops each)
};

/// Flops of one polish iteration on p (the QR of B', 2 m^2 D - 2 m^3 / 3, B's build from the
/// entries, the two solves, ~40 n^3 per dense block of size n for the factors, SVD and steps).
double orthogonal_polish_iteration_flops(const Problem& p);

/// D, the number of rows of B' (sum of n (n + 1) / 2 over dense blocks, of n over diagonal ones).
Index orthogonal_polish_rows(const Problem& p);

/// Why the polish would not start on p (the size caps Settings::orthogonal_polish_max_entries and
/// orthogonal_polish_cost against double_iteration_work, m > D, m = 0); empty when it may.
std::string orthogonal_polish_refusal(const Problem& p, const Settings& st, double double_iteration_work);

/// The polish from (x0, Y0) (X recomputed from x0): at most st.orthogonal_polish_max_iter
/// iterations of the NT direction with Mehrotra's predictor-corrector (both solves reuse the QR),
/// separate primal and dual steps of st.step_to_boundary x the largest keeping X, Y positive
/// definite. Every iterate is checked by check_solution (checked_tolerance_merit); it stops at the
/// first that passes, when the checked merit did not fall below 0.9 x its reference within 3
/// iterations, at the iteration cap, or when a factorisation fails. double_iteration_work: the
/// flops of one iteration of the double run (Ipm::iteration_work), for the cost cap
/// st.orthogonal_polish_cost. The log and the callback number the iterations from first_iteration
/// and time them from elapsed_s. work_limit: no iteration starts that would take the counted work
/// (PolishOutcome::work) above it (Solver::solve: twice the double run's counted work).
PolishOutcome orthogonal_polish(const Problem& p, const Vec& x0, const BlockMatrix& Y0, const Settings& st,
                                double double_iteration_work, int first_iteration = 0, double elapsed_s = 0.0,
                                double work_limit = std::numeric_limits<double>::infinity());

/// The dual error max_i |<F_i, dY> - rd_i| (rd_i = c_i - <F_i, Y>, dY back from the scaled space,
/// <F_i, dY> from the data) of the NT direction at (x, Y) (X = sum x_i F_i - F_0, both positive
/// definite) with centring sigma, solved two ways: by the polish's QR of B', and by the normal
/// equations, the Cholesky factor of M = B B' (shifted by 1e-14 (1 + max M_ii), times 10 until it
/// factors, as the double run's Schur matrix). For tests (polish_test.cpp) and measurements.
struct DirectionErrors {
  double rd = 0.0;                ///< max_i |rd_i|
  double qr = 0.0;                ///< dual error of the QR direction
  double normal_equations = 0.0;  ///< dual error of the Cholesky direction
  double shift = 0.0;             ///< the diagonal shift the Cholesky factor needed (0: none)
};
DirectionErrors nt_direction_dual_errors(const Problem& p, const Vec& x, const BlockMatrix& Y, double sigma);

}  // namespace coevo::sdp::detail
