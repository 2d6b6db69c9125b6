// The (omega, rho) searches of eq:LMI_test (include/coevo/certificate/light_touch.hpp): the
// oracle is certify_light_touch, the guides the exact KYP level and the bounded-real gain, the
// searches those of coevo/certificate/search.hpp.
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/search.hpp"
#include "coevo/core/timer.hpp"
#include "common.hpp"

namespace coevo::certificate {

namespace {

/// Runs eq:LMI_test at (omega, rho) once per point (a search may ask twice) and keeps the last
/// verified certificate.
struct Tracker {
  const LightTouchProblem& p;
  const Settings& s;
  std::optional<LmiTestResult> best;  // the last verified one
  int solves = 0;
  std::map<std::pair<double, double>, bool> seen;
  bool stopped = false;  // Settings::callback returned false: solve nothing more
  bool operator()(double omega, double rho) {
    const auto key = std::make_pair(omega, rho);
    if (const auto it = seen.find(key); it != seen.end()) return it->second;
    if (stopped) return false;
    ++solves;
    auto c = certify_light_touch(p, omega, rho, s);
    seen.emplace(key, c.verified);
    if (s.callback && !s.callback(c)) stopped = true;
    if (!c.verified) return false;
    best = std::move(c);
    return true;
  }
};

/// The exact KYP level as a guide (Search::Exact, docs/exact-design.md): omega*(rho) and
/// rho_min(omega) of ExactDesigner on the same (A, B, N, theta_hat, eta). Never a certificate.
/// Empty answers when the exact method cannot be set up or fails (the search then bisects).
class ExactGuide {
 public:
  explicit ExactGuide(const LightTouchProblem& p) : m_zero_theta(p.theta_hat == 0.0) {
    if (m_zero_theta) return;  // c = 0: every omega is feasible for rho > sr
    ExactSettings s;
    s.certify = false;
    try {
      m_designer = std::make_unique<ExactDesigner>(s);
      m_designer->setup(p.A, p.B, static_cast<int>(p.N), p.theta_hat, p.eta);
    } catch (const std::exception&) {
      m_designer.reset();
    }
  }
  /// omega*(rho) in [0, 1] (0 for rho at or below the spectral radius).
  std::optional<double> omega_star(double rho) {
    if (m_zero_theta) return 1.0;
    return ask([&] {
      const auto r = m_designer->solve(rho);
      if (!(r.h < std::numeric_limits<double>::infinity())) return std::optional<double>(0.0);
      return is_usable(r.status) ? std::optional<double>(r.omega) : std::nullopt;
    });
  }
  /// rho_min(omega) (may exceed 1: nothing to certify).
  std::optional<double> rho_min(double omega, double sr) {
    if (m_zero_theta) return sr;
    return ask([&] {
      const auto r = m_designer->rho_min(omega);
      return is_usable(r.status) ? std::optional<double>(r.rho) : std::nullopt;
    });
  }

 private:
  /// A finite answer of the designer, or nothing when it is not set up, throws or fails.
  template <class Query>
  std::optional<double> ask(const Query& query) {
    if (!m_designer) return std::nullopt;
    try {
      const auto v = query();
      if (v && std::isfinite(*v)) return v;
    } catch (const std::exception&) {
    }
    return std::nullopt;
  }

  bool m_zero_theta = false;
  std::unique_ptr<ExactDesigner> m_designer;
};

/// May a bounded-real solve steer the search? It is a guide, never a certificate (every candidate
/// it proposes is verified on the printed eq:LMI_test, with a bisection fallback), so a solve that
/// stalled or hit its iteration limit near the optimum still guides; only a missing or
/// non-finite level does not.
bool guide_usable(const GainResult& g) {
  const bool near_optimal = is_usable(g.status) || g.status == Status::Stalled ||
                            g.status == Status::MaxIterations;
  return near_optimal && std::isfinite(g.h) && g.h > 0.0;
}

/// omega* with theta_hat omega^2 h / eta(omega) = 1 (increasing in omega); 1 when below at 1.
double omega_star(const LightTouchProblem& p, double h) {
  auto f = [&](double w) { return p.theta_hat * w * w * h / p.eta(w) - 1.0; };
  if (f(1.0) < 0.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return lo;
}

OmegaResult largest_omega_impl(const LightTouchProblem& p, double rho, const Settings& settings, double tol,
                               Search how, ExactGuide* guide) {
  Timer timer;
  OmegaResult r;
  r.rho = rho;
  if (rho <= detail::spectral_radius_dense(p.A)) {  // X > 0 with A'XA < rho^2 X is impossible
    r.time_s = timer.seconds();
    return r;
  }
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  auto lmi = std::ref(t);
  bool done = false;
  bool guided = false;  // a guide ran, including its own bisection fallback
  if (how == Search::Exact && guide != nullptr) {
    if (const auto ws = guide->omega_star(rho)) {
      guided = true;
      done = *ws > 0.0 ? search::largest_omega_below(lmi, rho, *ws, tol).found : false;
      if (!done && *ws <= 0.0) guided = false;  // no level: let bisection try
    }
  } else if (how == Search::BoundedReal) {
    ++t.solves;
    const auto gain = bounded_real_gain(p, rho, settings);
    if (guide_usable(gain)) {
      guided = true;
      done = search::largest_omega_below(lmi, rho, omega_star(p, gain.h), tol).found;
    }
  }
  if (!done && !guided)  // plain bisection, also when no guide was usable
    done = search::largest_omega(lmi, rho, tol).found;
  r.lmi_solves = t.solves;
  if (done && t.best) {
    r.certified = true;
    r.omega = t.best->omega;
    r.certificate = *t.best;
  }
  r.time_s = timer.seconds();
  return r;
}

/// The bounded-real guide of smallest_rho: phi(rho) = 1 / h(rho) increases from 0 at rho = sr and
/// eq:LMI_test holds iff phi(rho) > c omega^2; Illinois regula falsi on phi, one bounded-real SDP
/// per step (counted in t.solves). Returns the feasible end of the final bracket, or nothing.
std::optional<double> bounded_real_rho(const LightTouchProblem& p, double omega, double sr, double tol,
                                       const Settings& settings, Tracker& t) {
  const double target = p.c(omega) * omega * omega;
  double a = sr, fa = -target;  // phi(sr) = 0
  double b = 1.0;
  ++t.solves;
  const auto gb = bounded_real_gain(p, b, settings);
  double fb = gb.h > 0.0 ? 1.0 / gb.h - target : -target;
  if (!(guide_usable(gb) && fb > 0.0)) return std::nullopt;
  int side = 0;
  for (int it = 0; it < 60 && b - a > 0.5 * tol; ++it) {
    const double x = (a * fb - b * fa) / (fb - fa);
    ++t.solves;
    const auto gx = bounded_real_gain(p, x, settings);
    if (!guide_usable(gx)) break;
    const double fx = 1.0 / gx.h - target;
    if (fx > 0.0) {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    } else {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    }
    if (std::abs(fx) < 1e-12 * target) break;
  }
  return b;
}

}  // namespace

OmegaResult largest_omega(const LightTouchProblem& p, double rho, const Settings& settings, double tol,
                          Search how) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("largest_omega: tol must be > 0, got " + std::to_string(tol));
  detail::check_light_touch_point(p, 1.0, rho, "largest_omega");
  std::optional<ExactGuide> guide;
  if (how == Search::Exact) guide.emplace(p);
  return largest_omega_impl(p, rho, settings, tol, how, guide ? &*guide : nullptr);
}

OmegaResult smallest_rho(const LightTouchProblem& p, double omega, const Settings& settings, double tol,
                         Search how) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("smallest_rho: tol must be > 0, got " + std::to_string(tol));
  detail::check_light_touch_point(p, omega, 1.0, "smallest_rho");
  Timer timer;
  OmegaResult r;
  r.omega = omega;
  r.rho = 1.0;
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  auto lmi = std::ref(t);
  const double sr = detail::spectral_radius_dense(p.A);
  bool done = false;
  // candidates just above a guide's rho_min; a failure raises the bisection's lower end
  double rho_lo = sr;
  if (sr < 1.0 && how == Search::Exact) {
    ExactGuide guide(p);
    if (const auto rm = guide.rho_min(omega, sr); rm && *rm < 1.0)
      done = search::smallest_rho_above(lmi, omega, *rm, sr, tol, &rho_lo).found;
  } else if (sr < 1.0 && how == Search::BoundedReal) {
    if (const auto b = bounded_real_rho(p, omega, sr, tol, settings, t))
      done = search::smallest_rho_above(lmi, omega, *b, sr, tol, &rho_lo).found;
  }
  if (!done && sr < 1.0)  // bisection: no guide, or the guide's candidates failed
    done = search::smallest_rho(lmi, omega, rho_lo, tol).found;
  if (done && t.best) {
    r.certified = true;
    r.rho = t.best->rho;
    r.certificate = *t.best;
  }
  r.lmi_solves = t.solves;
  r.time_s = timer.seconds();
  return r;
}

std::vector<OmegaResult> frontier(const LightTouchProblem& p, const std::vector<double>& rhos,
                                  const Settings& settings, double tol, Search how) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("frontier: tol must be > 0, got " + std::to_string(tol));
  for (double rho : rhos) detail::check_light_touch_point(p, 1.0, rho, "frontier");
  std::optional<ExactGuide> guide;  // set up once for every rho
  if (how == Search::Exact) guide.emplace(p);
  return search::frontier(rhos, [&](double rho) {
    return largest_omega_impl(p, rho, settings, tol, how, guide ? &*guide : nullptr);
  });
}

Algorithm2Result algorithm2(const LightTouchProblem& p, double epsilon, double varsigma,
                            const Settings& settings, int max_solves) {
  p.validate();
  (void)algorithm2_rho_grid(epsilon, varsigma);
  Timer timer;
  Algorithm2Result r;
  auto lmi = [&](double omega, double rho) {  // eq:LMI_test; the walk stops at the first verified one
    auto c = certify_light_touch(p, omega, rho, settings);
    if (!c.verified) return false;
    r.certificate = std::move(c);
    return true;
  };
  const auto a = search::algorithm2(lmi, epsilon, varsigma, max_solves);
  r.certified = a.certified;
  r.omega = a.omega;
  r.rho = a.rho;
  r.lmi_solves = a.solves;
  r.hit_max_solves = a.hit_max_solves;
  r.time_s = timer.seconds();
  return r;
}

ImprovedResult improved_search(const LightTouchProblem& p, double epsilon, double varsigma,
                               const Settings& settings, double tol, Search how) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("improved_search: tol must be > 0, got " + std::to_string(tol));
  Timer timer;
  const auto rhos = algorithm2_rho_grid(epsilon, varsigma);
  const auto omegas = algorithm2_omega_grid(epsilon, varsigma);
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  std::optional<ExactGuide> guide;
  if (how == Search::Exact) guide.emplace(p);
  auto level = [&](double rho) { return guide ? guide->omega_star(rho) : std::nullopt; };
  const auto s = search::improved_search(std::ref(t), rhos, omegas, tol, search::Scale::Omega, level);
  ImprovedResult r;
  if (s.grid.certified) {
    r.certified = true;
    r.grid_rho = s.grid.rho;
    r.grid_omega = s.grid.omega;
    r.omega = s.grid.omega;
    // the certificate at the grid answer (t.best may be a later, smaller-omega solve)
    std::optional<LmiTestResult> at_grid;
    if (t.best && t.best->omega == s.grid.omega && t.best->rho == s.grid.rho) at_grid = t.best;
    // the refinement searched (grid omega, next grid omega above): a verified certificate there
    // is the refined answer
    if (s.grid.omega_index > 0 && t.best && t.best->rho == s.grid.rho && t.best->omega > s.grid.omega) {
      r.omega = t.best->omega;
      at_grid = t.best;
    }
    if (!at_grid) {
      ++t.solves;
      at_grid = certify_light_touch(p, r.omega, r.grid_rho, settings);
    }
    r.certificate = *at_grid;
  }
  r.lmi_solves = t.solves;
  r.time_s = timer.seconds();
  return r;
}

}  // namespace coevo::certificate
