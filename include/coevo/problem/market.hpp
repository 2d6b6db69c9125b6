// The influencer market of paper sec:case_study as one producer of a general Problem: A = A_F,
// B = B_F, N firms with Kbar_i = I_m (K_i = omega I_m), Q_i = q_i I, xbar_i, R_i = r_i I_m, budget
// sets Y_i = {y_i >= 0, 1'y_i <= budget_i}, the income limits sum_i y_i^j <= iota^j (shared) and the
// next-state bounds 0 <= x+ <= xmax (rem:state_constraints); the same game as
// coevolution::make_market_game(inst, omega).
#pragma once
#include "coevo/dynamics/case_study.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

struct MarketOptions {
  bool income_limits = true;  ///< sum_i y_i^j <= iota^j
  bool state_bounds = true;   ///< 0 <= x_{k+1} <= xmax
};

/// Validates the instance (throws coevo::invalid_input) and writes it as a Problem; x0 = 0.
[[nodiscard]] Problem from_market(const dynamics::MarketInstance& inst, const MarketOptions& options = {});

}  // namespace coevo::problem
