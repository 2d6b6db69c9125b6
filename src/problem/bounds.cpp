// problem::check_bounds, check_trajectory_bounds: the supplied eta, ell tested on pairs of points.
#include "coevo/problem/bounds.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/expression_game.hpp"

namespace coevo::problem {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void check_omega(double omega, const char* where) {
  if (!std::isfinite(omega) || omega < 0) validate::fail(std::string(where) + ": omega", "a finite value >= 0", num(omega));
}

// Accumulates the ratios of pairs against the supplied constants.
class Checker {
 public:
  Checker(const Problem& pb, double omega) : m_game(pb, omega), m_x(Vec::Zero(pb.n())) {
    const Constants c(pb);
    r.supplied_eta = c.eta(omega);
    r.supplied_ell = c.ell(omega);
    r.exact = c.exact();
    r.observed_eta = std::numeric_limits<double>::infinity();
    // rounding allowance: the ratios of an exact (quadratic) F agree with eta, ell to ~1e-12
    // relative to ell; 1e-8 ell leaves room without hiding a wrong bound
    m_tol = 1e-8 * std::max(1.0, r.supplied_ell);
  }
  [[nodiscard]] Index p() const { return m_game.dimension(); }
  [[nodiscard]] const gne::ProductSet& Y() const { return m_game.local_set(); }

  void pair(const Vec& y, const Vec& z, int step) {
    const Vec d = y - z;
    const double dd = d.squaredNorm();
    if (!(dd > 0)) return;
    m_game.pseudo_gradient(y, m_x, m_Fy);
    m_game.pseudo_gradient(z, m_x, m_Fz);
    const Vec dF = m_Fy - m_Fz;
    const double mono = dF.dot(d) / dd, lip = dF.norm() / std::sqrt(dd);
    ++r.pairs;
    if (mono < r.observed_eta) {
      r.observed_eta = mono;
      r.eta_y = y;
      r.eta_z = z;
      r.eta_step = step;
    }
    if (lip > r.observed_ell) {
      r.observed_ell = lip;
      r.ell_y = y;
      r.ell_z = z;
      r.ell_step = step;
    }
  }

  BoundCheck finish(const std::string& what) {
    r.eta_violated = r.pairs > 0 && r.observed_eta < r.supplied_eta - m_tol;
    r.ell_violated = r.pairs > 0 && r.observed_ell > r.supplied_ell + m_tol;
    r.ok = !r.eta_violated && !r.ell_violated;
    const auto where = [&](int step) { return step >= 0 ? " at step " + std::to_string(step) : std::string(" on a sampled pair"); };
    std::string msg;
    if (r.eta_violated)
      msg = "supplied eta bound violated" + where(r.eta_step) + ": observed " + num(r.observed_eta) + " < supplied " + num(r.supplied_eta);
    if (r.ell_violated)
      msg += (msg.empty() ? "" : "; ") + std::string("supplied ell bound violated") + where(r.ell_step) + ": observed " +
             num(r.observed_ell) + " > supplied " + num(r.supplied_ell);
    if (!r.ok) {
      msg += "; the certificate does not hold";
      if (!r.exact) msg += " (check the supplied mu / L of the expression costs)";
    } else if (r.pairs == 0) {
      msg = what + ": no pair to check";
    } else {
      msg = what + ": " + std::to_string(r.pairs) + " pairs, observed eta " + num(r.observed_eta) + " >= supplied " +
            num(r.supplied_eta) + ", observed ell " + num(r.observed_ell) + " <= supplied " + num(r.supplied_ell) +
            (r.exact ? " (exact constants)" : " (supplied bounds not contradicted; this is a test, not a proof)");
    }
    r.message = msg;
    return r;
  }

 private:
  ExpressionGame m_game;
  Vec m_x, m_Fy, m_Fz;
  double m_tol = 0.0;
  BoundCheck r;
};

}  // namespace

BoundCheck check_bounds(const Problem& problem, double omega, int samples, std::uint64_t seed, double radius) {
  check_omega(omega, "check_bounds");
  if (samples < 1) validate::fail("check_bounds: samples", "at least 1", std::to_string(samples));
  if (!std::isfinite(radius) || !(radius > 0)) validate::fail("check_bounds: radius", "a finite value > 0", num(radius));
  Checker ch(problem, omega);
  const Index p = ch.p();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 3.0);
  Vec w(p), y(p), z(p);
  for (int s = 0; s < samples; ++s) {
    for (Index k = 0; k < p; ++k) w(k) = radius * gauss(rng);
    ch.Y().project(w, y);
    const double scale = radius * std::pow(10.0, -unit(rng));
    for (Index k = 0; k < p; ++k) w(k) = y(k) + scale * gauss(rng);
    ch.Y().project(w, z);
    ch.pair(y, z, -1);
  }
  return ch.finish("sampled check");
}

BoundCheck check_trajectory_bounds(const Problem& problem, double omega, const std::vector<Vec>& ys) {
  check_omega(omega, "check_trajectory_bounds");
  Checker ch(problem, omega);
  for (std::size_t k = 0; k < ys.size(); ++k)
    if (ys[k].size() != ch.p() || !ys[k].allFinite())
      validate::fail("check_trajectory_bounds: ys[" + std::to_string(k) + "]", std::to_string(ch.p()) + " finite entries",
                     std::to_string(ys[k].size()) + " entries" + (ys[k].allFinite() ? "" : " (not finite)"));
  for (std::size_t k = 0; k + 1 < ys.size(); ++k) {
    if ((ys[k] - ys[k + 1]).norm() <= 1e-6 * (1.0 + ys[k].norm())) continue;  // ratios would be rounding
    ch.pair(ys[k], ys[k + 1], static_cast<int>(k));
  }
  return ch.finish("trajectory check");
}

}  // namespace coevo::problem
