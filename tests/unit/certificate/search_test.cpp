// coevo/certificate/search.hpp on synthetic oracles with known thresholds: monotone step
// functions certified iff omega < w*(rho), an oracle that records every call (solve bounds of
// the header, brackets respected), and Algorithm alg:bisection's walk compared point by point with
// the printed loop written out here over hand-computed grids.
#include "coevo/certificate/search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"

namespace {

namespace search = coevo::certificate::search;

/// Certified iff rho >= rho_min and omega < w*(rho) = min(1, slope (rho - rho_min) + w0): monotone
/// (decreasing in omega, increasing in rho). Records every call.
struct StepOracle {
  double rho_min = 0.5;
  double slope = 2.0;
  double w0 = 0.1;
  std::vector<std::pair<double, double>> calls;
  [[nodiscard]] double wstar(double rho) const {
    return rho < rho_min ? 0.0 : std::min(1.0, slope * (rho - rho_min) + w0);
  }
  /// omega* = 1 certifies every omega (the convention of a Level)
  [[nodiscard]] bool holds(double omega, double rho) const {
    const double w = wstar(rho);
    return w >= 1.0 || omega < w;
  }
  bool operator()(double omega, double rho) {
    calls.emplace_back(omega, rho);
    return holds(omega, rho);
  }
};

int log2_ceil(double x) { return x <= 1.0 ? 0 : static_cast<int>(std::ceil(std::log2(x))); }

static_assert(search::Oracle<StepOracle>);
static_assert(search::Oracle<std::function<bool(double, double)>>);
static_assert(!search::Oracle<int>);
static_assert(search::Level<decltype(search::no_level)>);

TEST(Search, LargestOmegaFindsThresholdWithinBound) {
  const double tol = 1e-6;
  for (double w0 : {0.013, 0.2, 0.5, 0.77, 0.999}) {
    for (auto scale : {search::Scale::Omega, search::Scale::OmegaSquared}) {
      StepOracle o;
      o.w0 = w0;
      const double rho = o.rho_min;  // w* = w0
      const auto r = search::largest_omega(o, rho, tol, scale);
      ASSERT_TRUE(r.found);
      EXPECT_LT(r.value, w0);  // certified
      EXPECT_GT(r.value, w0 - tol);
      EXPECT_EQ(r.solves, static_cast<int>(o.calls.size()));
      const int bound = scale == search::Scale::Omega ? 2 + log2_ceil(1.0 / tol) : 2 + log2_ceil(1.0 / (tol * tol));
      EXPECT_LE(r.solves, bound) << "w0 = " << w0;
      for (const auto& [w, rh] : o.calls) {
        EXPECT_EQ(rh, rho);
        EXPECT_GE(w, 0.0);
        EXPECT_LE(w, 1.0);
      }
    }
  }
}

TEST(Search, LargestOmegaEndsAndNothing) {
  StepOracle all;
  all.w0 = 2.0;  // everything certified: omega = 1 at once
  const auto a = search::largest_omega(all, 0.6, 1e-6);
  EXPECT_TRUE(a.found);
  EXPECT_EQ(a.value, 1.0);
  EXPECT_EQ(a.solves, 1);
  StepOracle none;
  const auto n = search::largest_omega(none, 0.1, 1e-6);  // rho < rho_min: nothing certified
  EXPECT_FALSE(n.found);
  EXPECT_EQ(n.value, 0.0);
  EXPECT_EQ(n.solves, 2);  // omega = 1, then omega = tol decides
}

TEST(Search, LargestOmegaRespectsBracket) {
  StepOracle o;
  o.w0 = 0.42;
  const search::Bracket b{0.3, 0.6, true};  // 0.3 certified, 0.6 known not
  const auto r = search::largest_omega(o, o.rho_min, 1e-8, search::Scale::Omega, b);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.value, 0.42, 1e-8);
  EXPECT_LE(r.solves, 1 + log2_ceil(0.3 / 1e-8));
  for (const auto& c : o.calls) {
    EXPECT_GT(c.first, 0.3);
    EXPECT_LT(c.first, 0.6);
  }
  // a bracket that holds nothing better: the known lower end is the answer
  StepOracle low;
  low.w0 = 0.31;
  const auto l = search::largest_omega(low, low.rho_min, 1e-3, search::Scale::Omega, {0.5, 0.6, true});
  EXPECT_TRUE(l.found);
  EXPECT_EQ(l.value, 0.5);
}

TEST(Search, SmallestRhoFindsThresholdWithinBound) {
  for (double rmin : {0.05, 0.5, 0.93}) {
    StepOracle o;
    o.rho_min = rmin;
    o.w0 = 0.4;
    const double tol = 1e-7, omega = 0.3;  // certified iff rho >= rmin
    const auto r = search::smallest_rho(o, omega, 0.0, tol);
    ASSERT_TRUE(r.found);
    EXPECT_GE(r.value, rmin);
    EXPECT_LT(r.value, rmin + tol);
    EXPECT_LE(r.solves, 1 + log2_ceil(1.0 / tol));
    for (const auto& c : o.calls) EXPECT_EQ(c.first, omega);
  }
  StepOracle never;
  never.w0 = 0.1;
  never.slope = 0.0;
  const auto n = search::smallest_rho(never, 0.5, 0.0, 1e-6);  // omega = 0.5 > w* everywhere
  EXPECT_FALSE(n.found);
  EXPECT_EQ(n.solves, 1);
}

TEST(Search, LargestOmegaBelowALevel) {
  const double tol = 1e-6;
  StepOracle o;
  o.w0 = 0.37;
  // the exact level: one call just inside it
  const auto exact = search::largest_omega_below(o, o.rho_min, 0.37, tol);
  ASSERT_TRUE(exact.found);
  EXPECT_EQ(exact.solves, 1);
  EXPECT_NEAR(exact.value, 0.37 * (1 - tol), 1e-15);
  // a level 0.5 % too high: candidates fail until delta = 1e-2, then the gap is bisected
  StepOracle o2;
  o2.w0 = 0.37;
  const auto high = search::largest_omega_below(o2, o2.rho_min, 0.37 * 1.005, tol);
  ASSERT_TRUE(high.found);
  EXPECT_LT(high.value, 0.37);
  EXPECT_GT(high.value, 0.37 - tol);
  EXPECT_EQ(high.solves, static_cast<int>(o2.calls.size()));
  // a level 10 % too high: every candidate fails, bisection below the last failure
  StepOracle o3;
  o3.w0 = 0.37;
  const auto far = search::largest_omega_below(o3, o3.rho_min, 0.37 * 1.1, tol);
  ASSERT_TRUE(far.found);
  EXPECT_GT(far.value, 0.37 - tol);
  // level >= 1: omega = 1 first
  StepOracle o4;
  o4.w0 = 5.0;
  const auto one = search::largest_omega_below(o4, o4.rho_min, 1.0, tol);
  EXPECT_TRUE(one.found);
  EXPECT_EQ(one.value, 1.0);
  EXPECT_EQ(one.solves, 1);
}

TEST(Search, SmallestRhoAboveALevel) {
  StepOracle o;
  o.rho_min = 0.6;
  o.w0 = 0.5;
  double rho_lo = 0.0;
  const auto r = search::smallest_rho_above(o, 0.2, 0.6, 0.1, 1e-6, &rho_lo);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.solves, 1);
  EXPECT_NEAR(r.value, 0.6 + 0.5e-6, 1e-15);
  EXPECT_EQ(rho_lo, 0.0);  // no failure
  StepOracle o2;
  o2.rho_min = 0.6;
  o2.w0 = 0.5;
  rho_lo = 0.1;
  const auto low = search::smallest_rho_above(o2, 0.2, 0.5, 0.1, 1e-6, &rho_lo);  // guess too low
  EXPECT_FALSE(low.found);
  EXPECT_LT(rho_lo, 0.6);  // the failures raised the fallback's lower end, never past the threshold
  EXPECT_GT(rho_lo, 0.5);
}

/// Algorithm alg:bisection as printed, written out as its two nested loops over hand-made grids.
std::vector<std::pair<double, double>> printed_walk(const std::vector<double>& rhos, const std::vector<double>& omegas,
                                                    StepOracle& o) {
  std::vector<std::pair<double, double>> visited;
  for (double rho : rhos)
    for (double omega : omegas) {
      visited.emplace_back(omega, rho);
      if (o.holds(omega, rho)) return visited;
    }
  return visited;
}

TEST(Search, GridsAreThePrintedOnes) {
  // epsilon = 0.3, varsigma = 0.25 by hand: rho 0.3, 0.55, 0.8, min(1.05, 1); omega 1, 0.75, 0.5,
  // max(0.25, 0.3)
  const auto rhos = search::algorithm2_rho_grid(0.3, 0.25);
  const auto omegas = search::algorithm2_omega_grid(0.3, 0.25);
  ASSERT_EQ(rhos.size(), 4u);
  EXPECT_DOUBLE_EQ(rhos[1], 0.55);
  EXPECT_DOUBLE_EQ(rhos[2], 0.8);
  EXPECT_EQ(rhos[3], 1.0);
  ASSERT_EQ(omegas.size(), 4u);
  EXPECT_EQ(omegas[1], 0.75);
  EXPECT_EQ(omegas[2], 0.5);
  EXPECT_EQ(omegas[3], 0.3);
  // the paper's epsilon = varsigma = 0.01: 100 rho values ending at 1, 100 omega values ending at 0.01
  const auto r = search::algorithm2_rho_grid(0.01, 0.01);
  const auto w = search::algorithm2_omega_grid(0.01, 0.01);
  EXPECT_EQ(r.front(), 0.01);
  EXPECT_EQ(r.back(), 1.0);
  EXPECT_EQ(w.front(), 1.0);
  EXPECT_LE(w.back(), 0.01 + 1e-15);
  EXPECT_NEAR(static_cast<double>(r.size()), 100.0, 1.0);
  EXPECT_NEAR(static_cast<double>(w.size()), 100.0, 1.0);
  for (std::size_t k = 1; k + 1 < r.size(); ++k) EXPECT_EQ(r[k], r[k - 1] + 0.01);  // its own arithmetic
  EXPECT_THROW((void)search::algorithm2_rho_grid(0.0, 0.1), coevo::invalid_input);
  EXPECT_THROW((void)search::algorithm2_omega_grid(0.1, 1.0), coevo::invalid_input);
}

TEST(Search, Algorithm2IsThePrintedWalk) {
  const auto rhos = search::algorithm2_rho_grid(0.3, 0.25);
  const auto omegas = search::algorithm2_omega_grid(0.3, 0.25);
  for (double rmin : {0.2, 0.5, 0.7, 0.95}) {
    for (double w0 : {0.05, 0.4, 0.9}) {
      StepOracle o, ref;
      o.rho_min = ref.rho_min = rmin;
      o.w0 = ref.w0 = w0;
      const auto a = search::algorithm2(o, 0.3, 0.25);
      const auto walk = printed_walk(rhos, omegas, ref);
      EXPECT_EQ(o.calls, walk) << "rho_min " << rmin << ", w0 " << w0;
      EXPECT_EQ(a.solves, static_cast<int>(walk.size()));
      const bool last_ok = ref.holds(walk.back().first, walk.back().second);
      EXPECT_EQ(a.certified, last_ok);
      if (a.certified) {
        EXPECT_EQ(a.omega, walk.back().first);
        EXPECT_EQ(a.rho, walk.back().second);
      }
    }
  }
  StepOracle o;
  const auto capped = search::algorithm2(o, 0.3, 0.25, 3);
  EXPECT_TRUE(capped.hit_max_solves);
  EXPECT_EQ(capped.solves, 3);
}

TEST(Search, GridBisectionEqualsAlgorithm2) {
  const double eps = 0.01, step = 0.01;
  const auto rhos = search::algorithm2_rho_grid(eps, step);
  const auto omegas = search::algorithm2_omega_grid(eps, step);
  const int bound = 1 + log2_ceil(static_cast<double>(rhos.size())) + log2_ceil(static_cast<double>(omegas.size()));
  for (double rmin : {0.005, 0.333, 0.72, 0.981}) {
    for (double w0 : {0.02, 0.123, 0.5, 0.999}) {
      StepOracle walk, bis, lev;
      walk.rho_min = bis.rho_min = lev.rho_min = rmin;
      walk.w0 = bis.w0 = lev.w0 = w0;
      const auto a = search::algorithm2(walk, eps, step);
      const auto g = search::algorithm2_grid(bis, rhos, omegas);
      ASSERT_EQ(a.certified, g.certified);
      if (!a.certified) continue;
      EXPECT_EQ(g.rho, a.rho);
      EXPECT_EQ(g.omega, a.omega);
      EXPECT_EQ(rhos[g.rho_index], g.rho);
      EXPECT_EQ(omegas[g.omega_index], g.omega);
      EXPECT_LE(g.solves, bound);
      EXPECT_EQ(g.solves, static_cast<int>(bis.calls.size()));
      // the same answer predicted by the exact level, confirmed by at most four calls
      auto level = [&](double rho) { return std::optional<double>(lev.wstar(rho)); };
      const auto p = search::algorithm2_grid_from_level(lev, level, rhos, omegas);
      ASSERT_TRUE(p.has_value());
      EXPECT_EQ(p->rho, a.rho);
      EXPECT_EQ(p->omega, a.omega);
      EXPECT_LE(p->solves, 4);
    }
  }
}

TEST(Search, GridFromAWrongLevelIsRefused) {
  const auto rhos = search::algorithm2_rho_grid(0.01, 0.01);
  const auto omegas = search::algorithm2_omega_grid(0.01, 0.01);
  StepOracle o;
  auto wrong = [&](double rho) { return std::optional<double>(o.wstar(rho + 0.05)); };  // predicts too early
  EXPECT_FALSE(search::algorithm2_grid_from_level(o, wrong, rhos, omegas).has_value());
  EXPECT_FALSE(search::algorithm2_grid_from_level(o, search::no_level, rhos, omegas).has_value());
  EXPECT_TRUE(o.calls.size() <= 4u);
}

TEST(Search, FirstCertifiedRhoOnAGrid) {
  std::vector<double> grid;
  for (int k = 1; k <= 100; ++k) grid.push_back(0.01 * k);
  for (double rmin : {0.0, 0.375, 0.999, 1.5}) {
    StepOracle o;
    o.rho_min = rmin;
    const auto k = search::first_certified_rho(o, 0.05, grid);
    std::optional<std::size_t> expected;  // by a linear scan
    for (std::size_t i = 0; i < grid.size() && !expected; ++i)
      if (o.holds(0.05, grid[i])) expected = i;
    EXPECT_EQ(k, expected) << "rho_min " << rmin;
    EXPECT_LE(static_cast<int>(o.calls.size()), log2_ceil(static_cast<double>(grid.size() + 1)));
  }
}

TEST(Search, ImprovedSearchRefinesTheGridAnswer) {
  const double tol = 1e-7;
  const auto rhos = search::algorithm2_rho_grid(0.01, 0.01);
  const auto omegas = search::algorithm2_omega_grid(0.01, 0.01);
  for (auto scale : {search::Scale::Omega, search::Scale::OmegaSquared}) {
    StepOracle walk, o;
    walk.rho_min = o.rho_min = 0.655;
    walk.w0 = o.w0 = 0.0123;
    const auto a = search::algorithm2(walk, 0.01, 0.01);
    const auto s = search::improved_search(o, rhos, omegas, tol, scale);
    ASSERT_TRUE(s.grid.certified);
    EXPECT_EQ(s.grid.rho, a.rho);
    EXPECT_EQ(s.grid.omega, a.omega);
    EXPECT_GE(s.omega, s.grid.omega);
    EXPECT_LT(s.omega, o.wstar(s.grid.rho));
    EXPECT_GT(s.omega, o.wstar(s.grid.rho) - tol);
    EXPECT_EQ(s.solves, static_cast<int>(o.calls.size()));
  }
}

TEST(Search, RhoScanAndStart) {
  // the demo's grid: spectral radius 0.7281 on the rho_start = rho_step = 0.01 grid starts at 0.73
  EXPECT_NEAR(search::scan_start(0.01, 0.01, 0.7281038891662291), 0.73, 1e-12);
  EXPECT_EQ(search::scan_start(0.5, 0.01, 0.2), 0.5);  // below the start: unchanged
  std::vector<double> seen;
  const auto r = search::first_rho_on_scan(0.25, 0.3, [&](double rho) {
    seen.push_back(rho);
    return rho > 0.8;
  });
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(*r, 0.25 + 0.3 + 0.3);  // the scan's own arithmetic
  EXPECT_EQ(seen.size(), 3u);
  seen.clear();
  EXPECT_FALSE(search::first_rho_on_scan(0.25, 0.3, [&](double rho) { seen.push_back(rho); return false; }));
  EXPECT_EQ(seen.size(), 3u);  // 1.15 is past 1 + 1e-12
  seen.clear();
  EXPECT_FALSE(search::first_rho_on_scan(0.5, 0.5 + 1e-13, [&](double rho) { seen.push_back(rho); return false; }));
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen.back(), 1.0);  // 1 + 1e-13 clamped to 1
}

TEST(Search, RhoScanStops) {
  // the stoppable scan: the same grid as first_rho_on_scan, ended by Stop with nothing accepted
  std::vector<double> seen;
  const auto accept = search::scan_rho(0.25, 0.3, [&](double rho) {
    seen.push_back(rho);
    return rho > 0.8 ? search::Verdict::Accept : search::Verdict::Reject;
  });
  ASSERT_TRUE(accept.rho.has_value());
  EXPECT_EQ(*accept.rho, 0.25 + 0.3 + 0.3);
  EXPECT_FALSE(accept.stopped);
  EXPECT_EQ(accept.tests, 3);
  seen.clear();
  const auto stop = search::scan_rho(0.25, 0.3, [&](double rho) {
    seen.push_back(rho);
    return seen.size() == 2 ? search::Verdict::Stop : search::Verdict::Reject;
  });
  EXPECT_FALSE(stop.rho.has_value());
  EXPECT_TRUE(stop.stopped);
  EXPECT_EQ(stop.tests, 2);
  EXPECT_EQ(seen, (std::vector<double>{0.25, 0.25 + 0.3}));  // nothing after the stop
  const auto none = search::scan_rho(0.25, 0.3, [](double) { return search::Verdict::Reject; });
  EXPECT_FALSE(none.rho || none.stopped);
  EXPECT_EQ(none.tests, 3);
}

TEST(Search, FrontierUntilStopsAfterThePoint) {
  StepOracle o;
  const std::vector<double> rhos{0.9, 0.5, 0.7, 0.95};
  auto at = [&](double rho) { return search::largest_omega(o, rho, 1e-9).value; };
  int calls = 0;
  const auto f = search::frontier_until(rhos, at, [&](const double&) { return ++calls < 2; });
  ASSERT_EQ(f.size(), 2u);  // the point on which keep_going said stop is kept
  EXPECT_EQ(calls, 2);
  for (std::size_t k = 0; k < f.size(); ++k) EXPECT_NEAR(f[k], std::min(o.wstar(rhos[k]), 1.0), 1e-9);
  EXPECT_EQ(search::frontier_until(rhos, at, [](const double&) { return true; }), search::frontier(rhos, at));
}

TEST(Search, SmallestRhoContinuous) {
  // level = log(C / (rho - sr) / L): the root is rho* = sr + C / L
  const double sr = 0.7, C = 0.02, L = 0.5;
  int calls = 0;
  auto level = [&](double rho) {
    ++calls;
    return std::log(C / (rho - sr) / L);
  };
  const auto r = search::smallest_rho_continuous(level, sr, 1e-10, 200);
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.at_floor);
  EXPECT_GE(r.rho, sr + C / L);  // an evaluated feasible point
  EXPECT_NEAR(r.rho, sr + C / L, 1e-8);
  EXPECT_LT(calls, 100);
  const auto floor = search::smallest_rho_continuous([](double) { return -1.0; }, sr, 1e-10, 200);
  EXPECT_TRUE(floor.found && floor.at_floor);
  EXPECT_LT(floor.rho - sr, 1e-14);
  const auto none = search::smallest_rho_continuous([](double) { return 1.0; }, sr, 1e-10, 200);
  EXPECT_FALSE(none.found);
}

TEST(Search, FrontierKeepsOrder) {
  StepOracle o;
  const std::vector<double> rhos{0.9, 0.5, 0.7};
  const auto f = search::frontier(rhos, [&](double rho) { return search::largest_omega(o, rho, 1e-9).value; });
  ASSERT_EQ(f.size(), 3u);
  for (std::size_t k = 0; k < rhos.size(); ++k) EXPECT_NEAR(f[k], std::min(o.wstar(rhos[k]), 1.0), 1e-9);
}

}  // namespace
