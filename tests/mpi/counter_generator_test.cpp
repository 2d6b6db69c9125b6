// The counter market generator: the same instance on P ranks as on one process (bit for bit),
// matrices as eq:LTI_network builds them, and the stream generator's statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include <Eigen/Dense>

#include "coevo/core/errors.hpp"
#include "coevo/distributed/network.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"

namespace cd = coevo::distributed;
namespace dyn = coevo::dynamics;
using coevo::Index;
using coevo::SpMat;

namespace {

dyn::MarketSettings counter_settings(Index n_F, Index m, std::uint64_t seed) {
  dyn::MarketSettings s;
  s.N = 4;
  s.m = m;
  s.n_F = n_F;
  s.num_edges = 4 * n_F;
  s.seed = seed;
  s.generator = dyn::Generator::Counter;
  return s;
}

// Largest |a - b| over the entries (sizes must agree).
double max_abs_diff(const SpMat& a, const SpMat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  const SpMat d = a - b;
  double w = 0.0;
  for (Index k = 0; k < d.nonZeros(); ++k) w = std::max(w, std::abs(d.valuePtr()[k]));
  return w;
}

struct Stats {
  double degree_variance = 0, max_degree = 0, leaf_fraction = 0, overlap01 = 0, tau_n = 0;
};

Stats stats_of(const dyn::MarketInstance& inst) {
  const Index n = inst.n_F;
  std::vector<double> deg(static_cast<std::size_t>(n), 0.0);
  for (const auto& [a, b] : inst.edges) {
    deg[static_cast<std::size_t>(a)] += 1;
    deg[static_cast<std::size_t>(b)] += 1;
  }
  Stats s;
  double mean = 0;
  for (double d : deg) mean += d / static_cast<double>(n);
  for (double d : deg) {
    s.degree_variance += (d - mean) * (d - mean) / static_cast<double>(n);
    s.max_degree = std::max(s.max_degree, d);
    s.leaf_fraction += d == 1 ? 1.0 / static_cast<double>(n) : 0.0;
  }
  const coevo::Mat W(inst.W_FI);
  for (Index f = 0; f < n; ++f) s.overlap01 += (W(f, 0) != 0 && W(f, 1) != 0) ? 1.0 : 0.0;
  s.tau_n = inst.tau * static_cast<double>(n);
  return s;
}

}  // namespace

TEST(MpiCounterGenerator, SameInstanceOnEveryRankCountAsOnOneProcess) {
  for (const auto rule : {dyn::TauRule::Full, dyn::TauRule::Follower})
    for (const Index n_F : {Index{40}, Index{700}}) {
      auto s = counter_settings(n_F, 5, 11);
      s.tau_rule = rule;
      if (rule == dyn::TauRule::Follower) s.tau_factor = 0.8;  // Gershgorin proves A_F Schur (1.75 sits on prop:stab's bound)
      const dyn::MarketInstance inst = dyn::generate_market(s);
      const cd::DistributedMarket dm = cd::generate_market(s);
      EXPECT_EQ(dm.tau, inst.tau) << "n_F " << n_F;  // bit for bit, whatever P
      EXPECT_EQ(max_abs_diff(dm.net.gather_A(), inst.A_F), 0.0);
      EXPECT_EQ(max_abs_diff(dm.net.gather_B(), inst.B_F), 0.0);
      EXPECT_EQ(dm.net.gather_A().nonZeros(), inst.A_F.nonZeros());
      EXPECT_EQ(dm.net.gather_B().nonZeros(), inst.B_F.nonZeros());
      EXPECT_TRUE(dm.q == inst.q && dm.r == inst.r && dm.budget == inst.budget && dm.iota == inst.iota);
      const cd::RowRange r = dm.net.rows();
      EXPECT_TRUE(dm.xbar_local == inst.xbar.middleCols(r.begin, r.size()));
      EXPECT_TRUE(dm.xmax_local == inst.xmax.segment(r.begin, r.size()));
    }
}

TEST(MpiCounterGenerator, OneProcessInstanceIsTheNetworkModelOfItsGraph) {
  // A_F and B_F rebuilt by the stream generator's eq:LTI_network code from the same edges, W_FI
  // and tau; tau against an unrounded lambda_max; a connected simple graph with |E| edges and
  // the influencers' follower counts.
  for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL}) {
    const auto s = counter_settings(500, 6, seed);
    const dyn::MarketInstance inst = dyn::generate_market(s);
    dyn::MarketInstance copy = inst;
    dyn::rebuild_dynamics(copy);
    EXPECT_LE(max_abs_diff(copy.A_F, inst.A_F), 1e-15);
    EXPECT_LE(max_abs_diff(copy.B_F, inst.B_F), 1e-15);
    const double lmax = dyn::symmetric_lambda_max(dyn::network_of(inst).laplacian());
    EXPECT_NEAR(inst.tau * lmax / s.tau_factor, 1.0, 1e-9);
    ASSERT_EQ(static_cast<Index>(inst.edges.size()), s.num_edges);
    std::set<std::pair<Index, Index>> unique(inst.edges.begin(), inst.edges.end());
    EXPECT_EQ(static_cast<Index>(unique.size()), s.num_edges);
    for (const auto& [a, b] : inst.edges) EXPECT_TRUE(a >= 0 && a < b && b < s.n_F);
    EXPECT_TRUE(dyn::network_of(inst).connected());
    const coevo::Mat W(inst.W_FI);
    const Index expected[6] = {50, 100, 250, 500, 50, 100};  // n_F / 10, / 5, / 2, / 1 (h mod 4)
    for (Index h = 0; h < 6; ++h) EXPECT_EQ((W.col(h).array() != 0).count(), expected[h]);
  }
}

TEST(MpiCounterGenerator, SameStatisticsAsTheStreamGenerator) {
  // 40 seeds of each: the means of the degree variance, the largest degree, the fraction of
  // leaves, the overlap of two influencers' followers (expected 100 * 200 / 1000 = 20) and
  // tau n_F agree within 4.5 standard errors of their difference.
  const int seeds = 40;
  std::vector<Stats> st, ct;
  for (int k = 0; k < seeds; ++k) {
    auto s = counter_settings(1000, 4, 100 + static_cast<std::uint64_t>(k));
    ct.push_back(stats_of(dyn::generate_market(s)));
    s.generator = dyn::Generator::Stream;
    st.push_back(stats_of(dyn::generate_market(s)));
  }
  // allowance: the counter's tau uses lambda_max rounded to 30 bits (counter::round_lambda)
  auto check = [&](const char* name, double Stats::*field, double rel_allowance = 0.0) {
    double ms = 0, mc = 0, vs = 0, vc = 0;
    for (int k = 0; k < seeds; ++k) {
      ms += st[k].*field / seeds;
      mc += ct[k].*field / seeds;
    }
    for (int k = 0; k < seeds; ++k) {
      vs += (st[k].*field - ms) * (st[k].*field - ms) / (seeds - 1);
      vc += (ct[k].*field - mc) * (ct[k].*field - mc) / (seeds - 1);
    }
    const double se = std::sqrt((vs + vc) / seeds);
    EXPECT_LE(std::abs(ms - mc), 4.5 * se + rel_allowance * std::abs(ms)) << name << ": stream " << ms << ", counter " << mc;
    EXPECT_GT(std::abs(ms), 0.0) << name;
    if (cd::rank() == 0) std::printf("  %s: stream %.6g, counter %.6g, standard error of the difference %.3g\n", name, ms, mc, se);
  };
  check("degree variance", &Stats::degree_variance);
  check("max degree", &Stats::max_degree);
  check("leaf fraction", &Stats::leaf_fraction);
  check("overlap", &Stats::overlap01);
  check("tau n_F", &Stats::tau_n, 0x1.0p-30);
}

TEST(MpiCounterGenerator, StreamStaysTheDefaultAndNamesParse) {
  EXPECT_EQ(dyn::MarketSettings{}.generator, dyn::Generator::Stream);
  EXPECT_EQ(dyn::generator_from_string("counter"), dyn::Generator::Counter);
  EXPECT_EQ(dyn::to_string(dyn::generator_from_string("stream")), "stream");
  EXPECT_THROW((void)dyn::generator_from_string("philox"), coevo::invalid_input);
  // another instance than the stream's for the same seed, from the same distributions
  auto s = counter_settings(200, 4, 2024);
  const auto c = dyn::generate_market(s);
  s.generator = dyn::Generator::Stream;
  EXPECT_NE(c.edges, dyn::generate_market(s).edges);
}

TEST(MpiCounterGenerator, PermutationIsABijection) {
  const dyn::CounterRng rng(5);
  for (const Index n : {Index{1}, Index{2}, Index{3}, Index{17}, Index{1000}, Index{4097}}) {
    const dyn::CounterPermutation perm(rng, 9, n);
    std::vector<char> seen(static_cast<std::size_t>(n), 0);
    for (Index x = 0; x < n; ++x) {
      const Index y = perm(x);
      ASSERT_TRUE(y >= 0 && y < n);
      EXPECT_EQ(seen[static_cast<std::size_t>(y)], 0);
      seen[static_cast<std::size_t>(y)] = 1;
    }
  }
}

TEST(MpiCounterGenerator, CollatzWielandtProvesSchurWhereGershgorinDoesNot) {
  // tau = tau_factor / lambda_max(L_F): Gershgorin's row sums of |A_F| pass 1 for tau_factor
  // near 1 + alpha, the spectrum does not; the generator then proves rho(A_F) < 1 by the
  // Collatz-Wielandt bound on |A_F|. Independent check: dense eigenvalues of A_F and |A_F|.
  auto s = counter_settings(300, 4, 7);
  s.tau_rule = dyn::TauRule::Follower;
  int accepted_past_gershgorin = 0;
  for (const double factor : {1.0, 1.2, 1.4}) {
    s.tau_factor = factor;
    const cd::DistributedMarket dm = cd::generate_market(s);
    const coevo::Mat A(dm.net.gather_A());
    const double gersh = A.cwiseAbs().rowwise().sum().maxCoeff();
    Eigen::SelfAdjointEigenSolver<coevo::Mat> es(A, Eigen::EigenvaluesOnly), ea(A.cwiseAbs(), Eigen::EigenvaluesOnly);
    const double rho = es.eigenvalues().cwiseAbs().maxCoeff(), rho_abs = ea.eigenvalues().maxCoeff();
    EXPECT_LT(rho, 1.0) << factor;
    EXPECT_LT(rho_abs, 1.0) << factor;
    const double cw = dm.net.perron_bound(0.0, 400);  // target 0: all 400 steps, the best bound
    EXPECT_GE(cw, rho_abs * (1 - 1e-14)) << factor;   // an upper bound on rho(|A_F|) ...
    EXPECT_LE(cw, gersh * (1 + 1e-12)) << factor;     // ... never above Gershgorin (x = 1)
    if (gersh > 1.0) ++accepted_past_gershgorin;
  }
  EXPECT_GE(accepted_past_gershgorin, 1);  // the fallback was needed at least once
  s.tau_factor = 1.9;  // lambda_min(A_F) ~ 0.75 - 1.9 < -1: not Schur, refused with both bounds named
  try {
    (void)cd::generate_market(s);
    ADD_FAILURE() << "tau_factor 1.9 accepted";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("Collatz-Wielandt"), std::string::npos) << e.what();
  }
}
