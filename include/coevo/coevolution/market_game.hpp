// The influencer-market game of paper eq:single_prob_example_schematic on gne::QuadraticGame:
// N firms, y_i in R^m on the budget sets {y_i >= 0, 1'y_i <= budget_i}, u = omega sum_i y_i
// (K_i = omega I_m, the light-touch controller of prop:controller-omega-BMI),
// J_i = 1/2 ||A_F x + B_F u - xbar_i||^2_{q_i I} + 1/2 r_i ||y_i||^2, shared constraints
//   sum_i y_i^j <= iota^j                       (influencers' income limits, independent of x)
//   0 <= A_F x + B_F u <= xmax                  (state bounds on the next state, rem:state_constraints;
//                                                 linear in y, affine in x)
#pragma once
#include "coevo/dynamics/case_study.hpp"
#include "coevo/gne/quadratic_game.hpp"

namespace coevo::coevolution {

struct MarketGameOptions {
  bool income_limits = true;  ///< sum_i y_i^j <= iota^j
  bool state_bounds = true;   ///< 0 <= x_{k+1} <= xmax (rem:state_constraints)
};

/// Throws invalid_input if omega is not finite and >= 0 or the instance is invalid.
[[nodiscard]] gne::QuadraticGame make_market_game(const dynamics::MarketInstance& inst, double omega,
                                                  const MarketGameOptions& options = {});

/// The same game in the scalar Real (double or long double, compiled in libcoevo): with
/// Real = long double the co-evolution loop runs in extended precision on the same data.
template <typename Real>
[[nodiscard]] gne::BasicQuadraticGame<Real> make_market_game(const dynamics::MarketInstance& inst, double omega,
                                                             const MarketGameOptions& options = {});

/// The income-limit rows C (m x N m): row j has a 1 at column i m + j for every firm i.
[[nodiscard]] SpMat income_limit_rows(Index N, Index m);

}  // namespace coevo::coevolution
