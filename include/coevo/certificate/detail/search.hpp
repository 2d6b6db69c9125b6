// The definitions of coevo/certificate/search.hpp (read that first).
#pragma once
#include <limits>

#include "coevo/linalg/brent.hpp"

namespace coevo::certificate::search {

namespace detail {

/// First index in [0, n) where the monotone predicate (false ... false true ... true) holds,
/// given that it holds at n - 1 (not asked again); binary search.
template <class P>
std::size_t first_true(std::size_t n, P&& pred) {
  std::size_t lo = 0, hi = n - 1;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (pred(mid)) hi = mid; else lo = mid + 1;
  }
  return lo;
}

inline void check_grid_parameters(double epsilon, double varsigma) {
  if (!(epsilon > 0.0 && epsilon < 1.0))
    throw invalid_input("algorithm2: epsilon must lie in (0, 1), got " + std::to_string(epsilon));
  if (!(varsigma > 0.0 && varsigma < 1.0))
    throw invalid_input("algorithm2: varsigma must lie in (0, 1), got " + std::to_string(varsigma));
}

}  // namespace detail

template <Oracle F>
Outcome largest_omega(F&& certified, double rho, double tol, Scale scale, Bracket b) {
  Outcome out;
  if (!b.hi_checked) {
    ++out.solves;
    if (certified(b.hi, rho)) return {b.hi, true, out.solves};
  }
  double lo = b.lo, hi = b.hi;
  out.found = b.lo > 0.0;  // a known certified lower end
  out.value = b.lo;
  if (!out.found && tol < hi) {  // nothing known certified: omega = tol decides "none" at once
    ++out.solves;
    if (!certified(tol, rho)) return out;
    lo = tol;
    out.value = tol;
    out.found = true;
  }
  while (hi - lo > tol) {
    const double mid = scale == Scale::OmegaSquared ? std::sqrt(0.5 * (lo * lo + hi * hi)) : 0.5 * (lo + hi);
    ++out.solves;
    if (certified(mid, rho)) {
      lo = mid;
      out.value = mid;
      out.found = true;
    } else {
      hi = mid;
    }
  }
  return out;
}

template <Oracle F>
Outcome smallest_rho(F&& certified, double omega, double rho_lo, double tol) {
  Outcome out;
  ++out.solves;
  if (!certified(omega, 1.0)) return out;
  double lo = rho_lo, hi = 1.0;
  out.found = true;
  out.value = 1.0;
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    ++out.solves;
    if (certified(omega, mid)) {
      hi = mid;
      out.value = mid;
    } else {
      lo = mid;
    }
  }
  return out;
}

template <Oracle F>
Outcome largest_omega_below(F&& certified, double rho, double level, double tol, Bracket b) {
  Outcome out;
  auto counted = [&](double w, double r) {
    ++out.solves;
    const bool ok = certified(w, r);
    if (ok) out.value = w;
    return ok;
  };
  auto bisect = [&](Bracket inner) {
    const auto o = largest_omega(counted, rho, tol, Scale::Omega, inner);
    out.found = o.found;
    if (o.found) out.value = o.value;
    return out;
  };
  const double ws = std::min(level, b.hi);
  if (ws >= 1.0 && !b.hi_checked && counted(1.0, rho)) {
    out.found = true;
    return out;
  }
  double failed_at = b.hi;
  bool failed = false;
  for (double delta = tol; delta <= 1e-2; delta *= 10.0) {
    const double wc = ws * (1.0 - delta);
    if (wc <= b.lo) break;
    if (counted(wc, rho)) {
      if (failed && failed_at - wc > tol) (void)bisect({wc, failed_at, true});
      out.found = true;
      return out;
    }
    failed_at = wc;
    failed = true;
  }
  return bisect({b.lo, failed_at, true});
}

template <Oracle F>
Outcome smallest_rho_above(F&& certified, double omega, double guess, double rho_floor, double tol,
                           double* rho_lo) {
  Outcome out;
  for (double delta = 0.5 * tol; delta <= 1e-2; delta *= 10.0) {
    const double rc = std::min(std::max(guess, rho_floor) + delta, 1.0);
    ++out.solves;
    if (certified(omega, rc)) {
      out.found = true;
      out.value = rc;
      return out;
    }
    if (rho_lo != nullptr) *rho_lo = std::max(*rho_lo, rc);
    if (rc >= 1.0) break;
  }
  return out;
}

template <class L>
ContinuousOutcome smallest_rho_continuous(L&& level, double rho_floor, double root_tol, int max_iter) {
  const double sr = rho_floor;
  ContinuousOutcome out;
  // the smallest t at which an evaluation found the level <= 0: the answer (the feasible end of
  // Brent's final bracket, re-evaluated, could flip sign at the 1e-12 level)
  double t_feasible = std::numeric_limits<double>::infinity();
  auto g = [&](double tt) {
    const double v = level(sr + std::exp(tt));
    if (v <= 0 && tt < t_feasible) t_feasible = tt;
    return v;
  };
  const double scale = std::max(sr, 1e-3);
  double thi = std::log(scale * 1e-2);
  double ghi = g(thi);
  int guard = 0;
  while (ghi > 0 && guard++ < 60) {
    thi += std::log(4.0);
    ghi = g(thi);
  }
  if (ghi > 0) return out;
  double tlo = thi - std::log(4.0);
  double glo = g(tlo);
  const double tmin = std::log(std::max(sr, 1e-300) * 1e-15 + 1e-300);
  while (glo <= 0 && tlo > tmin) {
    thi = tlo;
    ghi = glo;
    tlo -= std::log(10.0);
    glo = g(tlo);
  }
  out.found = true;
  if (glo <= 0) {
    out.rho = sr + std::exp(tlo);
    out.at_floor = true;
    return out;
  }
  // Brent in t; the width tolerance maps to a relative tolerance on rho
  const double width = root_tol * (sr + std::exp(thi)) / std::exp(thi);
  double other = tlo;
  int its = 0;
  (void)linalg::brent(g, tlo, thi, glo, ghi, width, max_iter, &its, &other);
  out.rho = sr + std::exp(std::min(t_feasible, thi));  // ghi <= 0 was evaluated: thi is feasible
  return out;
}

inline std::vector<double> algorithm2_rho_grid(double epsilon, double varsigma) {
  detail::check_grid_parameters(epsilon, varsigma);
  std::vector<double> g{epsilon};
  while (g.back() < 1.0) g.push_back(std::min(g.back() + varsigma, 1.0));
  return g;
}

inline std::vector<double> algorithm2_omega_grid(double epsilon, double varsigma) {
  detail::check_grid_parameters(epsilon, varsigma);
  std::vector<double> g{1.0};
  while (g.back() > epsilon) g.push_back(std::max(g.back() - varsigma, epsilon));
  return g;
}

template <Oracle F>
Algorithm2Outcome algorithm2(F&& certified, double epsilon, double varsigma, int max_solves) {
  detail::check_grid_parameters(epsilon, varsigma);
  Algorithm2Outcome r;
  double rho = epsilon, omega = 1.0;  // alg:bisection initialization
  while (true) {
    if (r.solves >= max_solves) {
      r.hit_max_solves = true;
      break;
    }
    ++r.solves;
    if (certified(omega, rho)) {  // flag = 1
      r.certified = true;
      r.omega = omega;
      r.rho = rho;
      break;
    }
    if (omega <= epsilon) {
      if (rho >= 1.0) break;  // added stop: nothing certified at omega = epsilon, rho = 1
      omega = 1.0;
      rho = std::min(rho + varsigma, 1.0);
    } else {
      omega = std::max(omega - varsigma, epsilon);
    }
  }
  return r;
}

template <Oracle F>
GridAnswer algorithm2_grid(F&& certified, const std::vector<double>& rhos, const std::vector<double>& omegas) {
  GridAnswer g;
  const double w_min = omegas.back();
  auto f = [&](std::size_t k) { ++g.solves; return static_cast<bool>(certified(w_min, rhos[k])); };
  if (!f(rhos.size() - 1)) return g;
  const std::size_t k = detail::first_true(rhos.size(), f);
  auto h = [&](std::size_t j) { ++g.solves; return static_cast<bool>(certified(omegas[j], rhos[k])); };
  const std::size_t j = detail::first_true(omegas.size(), h);
  g.certified = true;
  g.rho = rhos[k];
  g.omega = omegas[j];
  g.rho_index = k;
  g.omega_index = j;
  return g;
}

template <Oracle F, Level G>
std::optional<GridAnswer> algorithm2_grid_from_level(F&& certified, G&& level, const std::vector<double>& rhos,
                                                     const std::vector<double>& omegas) {
  const double w_min = omegas.back();
  bool level_failed = false;
  auto predicted = [&](double omega, double rho) {  // strict LMI: omega < omega*, or omega* = 1
    const std::optional<double> ws = level(rho);
    if (!ws) {
      level_failed = true;
      return false;
    }
    return *ws >= 1.0 || omega < *ws;
  };
  if (!predicted(w_min, rhos.back()) || level_failed) return std::nullopt;
  const std::size_t k = detail::first_true(rhos.size(), [&](std::size_t i) { return predicted(w_min, rhos[i]); });
  const std::size_t j = detail::first_true(omegas.size(), [&](std::size_t i) { return predicted(omegas[i], rhos[k]); });
  if (level_failed) return std::nullopt;
  GridAnswer g;
  auto call = [&](double w, double r) {
    ++g.solves;
    return static_cast<bool>(certified(w, r));
  };
  const bool confirmed = call(w_min, rhos[k]) && (k == 0 || !call(w_min, rhos[k - 1])) &&
                         call(omegas[j], rhos[k]) && (j == 0 || !call(omegas[j - 1], rhos[k]));
  if (!confirmed) return std::nullopt;
  g.certified = true;
  g.rho = rhos[k];
  g.omega = omegas[j];
  g.rho_index = k;
  g.omega_index = j;
  return g;
}

template <Oracle F>
std::optional<std::size_t> first_certified_rho(F&& certified, double omega, const std::vector<double>& rhos) {
  // rhos[hi] certified (hi = size: a sentinel, never asked), rhos[lo] not (lo = -1: a sentinel)
  std::ptrdiff_t lo = -1, hi = static_cast<std::ptrdiff_t>(rhos.size());
  while (hi - lo > 1) {
    const std::ptrdiff_t mid = (lo + hi) / 2;
    (certified(omega, rhos[static_cast<std::size_t>(mid)]) ? hi : lo) = mid;
  }
  if (hi == static_cast<std::ptrdiff_t>(rhos.size())) return std::nullopt;
  return static_cast<std::size_t>(hi);
}

template <Oracle F, Level G>
ImprovedOutcome improved_search(F&& certified, const std::vector<double>& rhos, const std::vector<double>& omegas,
                                double tol, Scale scale, G&& level) {
  ImprovedOutcome r;
  auto counted = [&](double w, double rh) {
    ++r.solves;
    return static_cast<bool>(certified(w, rh));
  };
  const auto guided = algorithm2_grid_from_level(counted, level, rhos, omegas);
  r.grid = guided ? *guided : algorithm2_grid(counted, rhos, omegas);
  r.omega = r.grid.omega;
  if (!r.grid.certified || r.grid.omega_index == 0) return r;
  // refine between the grid answer (certified) and the grid omega above it (not certified)
  const Bracket between{r.grid.omega, omegas[r.grid.omega_index - 1], true};
  const std::optional<double> ws = level(r.grid.rho);
  const Outcome o = ws && *ws > r.grid.omega ? largest_omega_below(counted, r.grid.rho, *ws, tol, between)
                                             : largest_omega(counted, r.grid.rho, tol, scale, between);
  if (o.found) r.omega = std::max(r.omega, o.value);
  return r;
}

template <class P>
  requires std::predicate<P&, double>
std::optional<double> first_rho_on_scan(double r0, double step, P&& accept) {
  for (double r = r0; r < 1.0 + 1e-12; r += step)
    if (accept(std::min(r, 1.0))) return std::min(r, 1.0);
  return std::nullopt;
}

template <class F>
  requires std::invocable<F&, double>
auto frontier(const std::vector<double>& rhos, F&& at) -> std::vector<std::invoke_result_t<F&, double>> {
  std::vector<std::invoke_result_t<F&, double>> out;
  out.reserve(rhos.size());
  for (double rho : rhos) out.push_back(at(rho));
  return out;
}

template <class P>
  requires std::invocable<P&, double> && std::same_as<std::invoke_result_t<P&, double>, Verdict>
ScanOutcome scan_rho(double r0, double step, P&& verdict) {
  ScanOutcome out;
  for (double r = r0; r < 1.0 + 1e-12; r += step) {
    const double rho = std::min(r, 1.0);
    ++out.tests;
    const Verdict v = verdict(rho);
    if (v == Verdict::Accept) {
      out.rho = rho;
      return out;
    }
    if (v == Verdict::Stop) {
      out.stopped = true;
      return out;
    }
  }
  return out;
}

template <class F, class K>
  requires std::invocable<F&, double> && std::predicate<K&, const std::invoke_result_t<F&, double>&>
auto frontier_until(const std::vector<double>& rhos, F&& at, K&& keep_going)
    -> std::vector<std::invoke_result_t<F&, double>> {
  std::vector<std::invoke_result_t<F&, double>> out;
  out.reserve(rhos.size());
  for (double rho : rhos) {
    out.push_back(at(rho));
    if (!keep_going(std::as_const(out.back()))) break;
  }
  return out;
}

}  // namespace coevo::certificate::search
