// Primal-dual interior-point solver for SDPA-form SDPs (docs/sdp.md).
//
//   (P) min c^T x  s.t.  X = sum_i x_i F_i - F_0 ⪰ 0      (D) max <F_0, Y>  s.t. <F_i, Y> = c_i, Y ⪰ 0
//
// Infeasible path-following, Mehrotra predictor-corrector, HKM direction; Schur matrix
// M_ij = <F_i, Y F_j X^{-1}> assembled from the nonzeros of the F_i (three kernels chosen per
// constraint by cost, after Fujisawa-Kojima-Nakata), dense Cholesky (Eigen LLT); infeasibility
// detected by Farkas certificates of the diverging iterates.
//
//   coevo::sdp::Solver solver;
//   solver.setup(coevo::sdp::read_sdpa("theta1.dat-s"));
//   const auto& r = solver.solve();
//   if (!coevo::is_usable(r.status)) std::cout << r.message << '\n';
#pragma once
#include <memory>

#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/result.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::sdp {

class Solver {
 public:
  explicit Solver(Settings settings = {});
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;

  /// Validates (throws coevo::invalid_input naming the bad block or entry) and preprocesses the
  /// problem: duplicates merged, zeros dropped, per-block sparse structure and kernel choice.
  void setup(const Problem& problem);

  /// Runs the method from the default start. Throws coevo::invalid_input if the settings are
  /// invalid or setup() was not called; what the method found is result().status.
  const Result& solve();

  Settings& settings() noexcept { return m_settings; }
  [[nodiscard]] const Result& result() const noexcept { return m_result; }

 private:
  struct Impl;
  Settings m_settings;
  std::unique_ptr<Impl> m_impl;
  Result m_result;
};

/// One-shot helper: Solver(settings).setup(problem); solve().
Result solve(const Problem& problem, const Settings& settings = {});

/// The status strings of the CLI and JSON output (issues 3, 17): "optimal" (Solved),
/// "reduced_accuracy" (AlmostSolved: met only the reduced tolerances, not optimal at the
/// requested ones), "primal_infeasible", "dual_infeasible", "max_iterations", "time_limit",
/// and "numerical_error" for NumericalError, Stalled and Unsolved.
const char* status_code(Status s) noexcept;

}  // namespace coevo::sdp
