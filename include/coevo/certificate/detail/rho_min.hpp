// The search behind ExactDesigner::rho_min and distributed::DistributedDesigner::rho_min: the
// smallest rho > sr(A) with h(rho) <= eta(omega) / (theta_hat omega^2) (docs/exact-design.md), by
// certificate::search::smallest_rho_continuous in t = log(rho - sr). Each designer supplies its
// own h(rho) and adds its own checks on the answer.
#pragma once
#include <cmath>
#include <limits>
#include <vector>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/search.hpp"

namespace coevo::certificate::detail {

/// Fills r (status, message, rho, h, at_spectral_radius, iterations; not seconds) for omega in
/// [0, 1]: Solved, MaxIterations (no rho found) or Interrupted (stopped() became true).
/// `limit` = eta(omega) / (theta_hat omega^2), unused at omega = 0; `h(rho)` counts as one
/// iteration per call.
template <typename H, typename Stopped>
void rho_min_search(RhoMinResult& r, double omega, double sr, double limit, H&& h, double root_tol,
                    int max_iter, Stopped&& stopped) {
  r.omega = omega;
  if (omega == 0.0) {
    r.rho = sr;
    r.at_spectral_radius = true;
    r.status = Status::Solved;
    r.message = "omega = 0: every rho > spectral radius is certified";
    return;
  }
  auto hval = [&](double rho) {
    ++r.iterations;
    return h(rho);
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto level = [&](double rho) {
    if (stopped()) return -1.0;  // ends the search at once
    const double hv = hval(rho);
    return hv < kInf ? std::log(hv / limit) : 1e300;
  };
  const auto found = search::smallest_rho_continuous(level, sr, root_tol, max_iter);
  if (stopped()) {
    r.status = Status::Interrupted;
    r.message = "stopped by the callback";
    return;
  }
  if (!found.found) {
    r.status = Status::MaxIterations;
    r.message = "no rho found with h(rho) <= eta/(theta_hat omega^2)";
    return;
  }
  r.rho = found.rho;
  r.h = hval(r.rho);
  r.at_spectral_radius = found.at_floor;
  r.status = Status::Solved;
  if (found.at_floor)
    r.message = "the condition holds down to the spectral radius (B has no component on the top eigenvector)";
}

/// The frontier's default rho samples: points - 1 values sr + 10^(-2 + 2k/(points-1)) (rho_min - sr),
/// k = 0 .. points-2 (log-spaced towards sr, where omega*(rho) changes fastest), then rho_min, the
/// smallest rho certified at omega = 1.
inline std::vector<double> frontier_rhos(double sr, double rho_min_at_1, int points) {
  const double span = rho_min_at_1 - sr;
  std::vector<double> rhos;
  for (int k = 0; k < points - 1; ++k) rhos.push_back(sr + std::pow(10.0, -2.0 + 2.0 * k / (points - 1)) * span);
  rhos.push_back(rho_min_at_1);
  return rhos;
}

}  // namespace coevo::certificate::detail
