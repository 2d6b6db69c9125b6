// Binary128 re-solve of tiny SDPs that double precision cannot finish (docs/sdp.md, "Quad
// precision re-solve"). Solver::solve() calls it after a failed run; tests call it directly.
#pragma once
#include <string>

#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp::detail {

/// Floating-point operations of one quad-precision iteration on `p` (Schur matrix, factor,
/// directions), every block treated as dense and every LP entry as a 1 x 1 block.
double quad_iteration_flops(const Problem& p);

/// Largest quad_iteration_flops that Solver::solve() re-solves in quad precision: software
/// binary128 runs at ~30-50 MFlop/s, so one iteration costs <= ~15 ms (hinf2: 3.4e4 flops).
inline constexpr double kQuadMaxIterationFlops = 5e5;

struct QuadOutcome {
  /// True when a quad iterate, rounded to double, passed check_solution at the tolerances of
  /// `st`: then `result` holds it (Status::Solved, residuals recomputed in double).
  bool accepted = false;
  Result result;
  int iterations = 0;
  std::string why;  ///< why it stopped (also when not accepted)
};

/// Infeasible primal-dual path-following in binary128 (__float128 where the compiler has it,
/// long double otherwise): HKM direction, Mehrotra predictor-corrector, dense Schur matrix,
/// start X0 = start_X I, Y0 = start_Y I, x0 = 0. Every iterate whose quad residuals meet the
/// tolerances is rounded to double and checked independently (check_solution at the tolerances
/// with lambda_min(Y) >= 0, Cholesky of the rounded X and Y); the first that also meets them
/// with 100x margin in quad ends the run, and otherwise the last one that passed is returned.
/// A run that fails after its iterates outgrew the start tenfold is repeated (at most twice) from
/// ten times the size reached.
/// st.max_iter bounds the quad iterations of all runs together; the log and st.callback number
/// them from first_iteration and time them from elapsed_s (both: where the double run stopped).
/// Throws coevo::invalid_input for an invalid problem or a start scale that is not finite and > 0.
QuadOutcome solve_in_quad_precision(const Problem& p, double start_X, double start_Y, const Settings& st,
                                    int first_iteration = 0, double elapsed_s = 0.0);

/// Number of mantissa bits of the quad type (113 for binary128; 64 where only x87 long double
/// exists).
int quad_mantissa_bits();

}  // namespace coevo::sdp::detail
