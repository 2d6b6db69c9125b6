// Result of a GNE solve (house style §3.4), in the game's scalar Real (gne::scalar_t):
// Result = BasicResult<double>. The diagnostics in Info are double in every scalar.
#pragma once
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/core/scalar_types.hpp"

namespace coevo::gne {

struct Info {
  int iterations = 0;
  int pseudo_gradient_evaluations = 0;
  int projections = 0;
  double natural_residual = std::numeric_limits<double>::quiet_NaN();  ///< ||y - P_K(y - F(y, x))||_2
  double kkt_residual = std::numeric_limits<double>::quiet_NaN();      ///< see gne/residuals.hpp
  double step = std::numeric_limits<double>::quiet_NaN();              ///< last primal step
  double time_s = 0.0;
};

template <typename Real>
struct BasicResult {
  Status status = Status::Unsolved;
  std::string message = "solve() was not called";  ///< one line: why it stopped
  VecX<Real> y;            ///< the collective decision (the v-GNE when is_usable(status))
  VecX<Real> multipliers;  ///< shared inequality multipliers lambda >= 0 (one per row of C; the same for all agents)
  VecX<Real> multipliers_eq;  ///< shared equality multipliers
  Info info;
  /// Rows of the constraints found inconsistent (Status::PrimalInfeasible).
  std::vector<std::string> infeasible_constraints;
};

using Result = BasicResult<double>;

/// What Settings::callback sees once per iteration; return false from it to stop the solve with
/// Status::Interrupted.
template <typename Real>
struct BasicIterationInfo {
  int iteration = 0;
  double natural_residual = 0.0;  ///< at the current iterate (NaN on iterations without a check)
  double step = 0.0;
  const VecX<Real>* y = nullptr;
  const VecX<Real>* multipliers = nullptr;  ///< pFB only
};
template <typename Real>
using BasicCallback = std::function<bool(const BasicIterationInfo<Real>&)>;
using IterationInfo = BasicIterationInfo<double>;
using Callback = BasicCallback<double>;

}  // namespace coevo::gne
