// Result of a GNE solve (house style §3.4).
#pragma once
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"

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

struct Result {
  Status status = Status::Unsolved;
  std::string message = "solve() was not called";  ///< one line: why it stopped
  Vec y;            ///< the collective decision (the v-GNE when is_usable(status))
  Vec multipliers;  ///< shared inequality multipliers lambda >= 0 (one per row of C; the same for all agents)
  Vec multipliers_eq;  ///< shared equality multipliers
  Info info;
  /// Rows of the constraints found inconsistent (Status::PrimalInfeasible).
  std::vector<std::string> infeasible_constraints;
};

/// What Settings::callback sees once per iteration; return false from it to stop the solve with
/// Status::Interrupted.
struct IterationInfo {
  int iteration = 0;
  double natural_residual = 0.0;  ///< at the current iterate (NaN on iterations without a check)
  double step = 0.0;
  const Vec* y = nullptr;
  const Vec* multipliers = nullptr;  ///< pFB only
};
using Callback = std::function<bool(const IterationInfo&)>;

}  // namespace coevo::gne
