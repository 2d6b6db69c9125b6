// Checks of the constants eta(omega), ell(omega) that problem/constants.hpp derives from the
// user-supplied bounds mu_i, L_i of expression-defined f_i (problem::ExpressionCost). The supplied
// bounds cannot be proved from expressions; they are tested, and a violation is REPORTED (verdict
// false, the worst pair, the observed ratio, a message saying the certificate does not hold):
//   monotonicity ratio  <F(y) - F(z), y - z> / ||y - z||^2   must be >= eta(omega),
//   Lipschitz ratio     ||F(y) - F(z)|| / ||y - z||           must be <= ell(omega),
// with F = F(., x) the pseudo-gradient of the game at gain omega (its y-differences do not depend
// on x: F(y, x) - F(z, x) is evaluated at x = 0). The supplied mu_i, L_i are bounds on Y (the
// local sets, docs/problem-format.md): check_bounds samples pairs in Y; check_trajectory_bounds
// takes the points y_0, ..., y_K of a co-evolution run and checks each consecutive pair (a pair
// closer than 1e-6 (1 + ||y_k||) is skipped: its ratios are rounding).
//
//   auto bc = coevo::problem::check_bounds(pb, 0.5, 2000, 1);
//   if (!bc.ok) std::cerr << bc.message << "\n";     // "supplied eta bound violated ..."
//   std::vector<coevo::Vec> ys; for (const auto& s : run.trajectory) ys.push_back(s.y);
//   auto bt = coevo::problem::check_trajectory_bounds(pb, 0.5, ys);
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

struct BoundCheck {
  bool ok = true;                 ///< verdict: neither supplied bound is violated by a checked pair
  bool eta_violated = false, ell_violated = false;
  double supplied_eta = 0.0;      ///< Constants(problem).eta(omega)
  double supplied_ell = 0.0;      ///< Constants(problem).ell(omega)
  double observed_eta = 0.0;      ///< min monotonicity ratio over the pairs (+inf when none)
  double observed_ell = 0.0;      ///< max Lipschitz ratio over the pairs
  Vec eta_y, eta_z;               ///< the pair of observed_eta
  Vec ell_y, ell_z;               ///< the pair of observed_ell
  int eta_step = -1, ell_step = -1;  ///< trajectory: k of the pair (y_k, y_{k+1}); sampled: -1
  Index pairs = 0;                ///< pairs checked
  bool exact = true;              ///< the constants are exact (no expression f_i)
  std::string message;            ///< one line; names the violated bound, its pair and the ratio
};

/// Samples `samples` pairs y, z in Y (projections of Gaussian points of standard deviation
/// `radius`; z at distance radius 10^-u, u uniform in [0, 3], from y) with a fixed `seed`.
/// Validates the problem; throws coevo::invalid_input for omega < 0 or not finite, samples < 1,
/// radius not finite or <= 0.
[[nodiscard]] BoundCheck check_bounds(const Problem& problem, double omega, int samples = 1000,
                                      std::uint64_t seed = 1, double radius = 1.0);

/// The consecutive pairs (y_k, y_{k+1}) of a trajectory (each of size p).
[[nodiscard]] BoundCheck check_trajectory_bounds(const Problem& problem, double omega, const std::vector<Vec>& ys);

}  // namespace coevo::problem
