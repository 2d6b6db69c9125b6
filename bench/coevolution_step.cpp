// Time and memory of one co-evolution step (Algorithm alg:two_layer: a warm-started GNE solve
// plus x+ = A_F x + B_F omega sum_i y_i) against n_F, with |E| = 4 n_F, N = 10, m = 10, the
// state bounds of rem:state_constraints on. Baseline in the same run: one sparse product A_F x
// (linear in the edges). The step must scale like the baseline (linearly in |E|).
// Run: cmake -S . -B build-bench -DCOEVO_BUILD_BENCHMARKS=ON && cmake --build build-bench --target coevolution_step
//      ./build-bench/bench/coevolution_step --benchmark_filter='/1000$|/10000$|/100000$'
#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/gne/extragradient.hpp"

namespace {

namespace co = coevo::coevolution;
namespace dyn = coevo::dynamics;
namespace gne = coevo::gne;

/// Resident set size now (kB), from /proc/self/status (Linux); 0 elsewhere.
double rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb;
    }
    std::getline(in, key);
  }
  return 0.0;
}

struct Setup {
  dyn::MarketInstance inst;
  std::unique_ptr<gne::QuadraticGame> game;
  coevo::Vec x;       // x_k
  coevo::Vec y_prev;  // y_{k-1} = GNE(x_{k-1}), the warm start of step k
  double setup_rss_kb = 0.0;
};

const Setup& setup(coevo::Index n_F, bool state_bounds = true) {
  static std::map<std::pair<coevo::Index, bool>, std::unique_ptr<Setup>> cache;
  auto& s = cache[{n_F, state_bounds}];
  if (!s) {
    s = std::make_unique<Setup>();
    const double before = rss_kb();
    dyn::MarketSettings ms;
    ms.N = 10;
    ms.m = 10;
    ms.n_F = n_F;
    ms.num_edges = 4 * n_F;
    ms.seed = 1;
    s->inst = dyn::generate_market(ms);
    co::MarketGameOptions opt;
    opt.state_bounds = state_bounds;
    s->game = std::make_unique<gne::QuadraticGame>(co::make_market_game(s->inst, 1.0, opt));
    // a state a few steps into the run (transient, not at the equilibrium)
    gne::SolodovTseng<gne::QuadraticGame> solver;
    s->x = coevo::Vec::Zero(n_F);
    for (int k = 0; k < 3; ++k) {
      s->y_prev = solver.solve(*s->game, s->x).y;
      s->x = s->game->next_state(s->y_prev, s->x);
    }
    s->setup_rss_kb = rss_kb() - before;
  }
  return *s;
}

void step(benchmark::State& state, bool state_bounds) {
  const Setup& s = setup(state.range(0), state_bounds);
  gne::Settings gs;
  gs.eps_abs = 1e-9;
  gne::SolodovTseng<gne::QuadraticGame> solver(gs);
  const coevo::Vec& x = s.x;
  // The loop keeps one solver for the whole run: its first solve assembles the rows of K(x)
  // (O(nnz(C)), reported separately); later steps only update the right-hand side.
  const double before_first = rss_kb();
  coevo::Timer first;
  (void)solver.solve(*s.game, x, s.y_prev);
  state.counters["first_solve_ms"] = 1e3 * first.seconds();
  state.counters["first_solve_rss_MB"] = (rss_kb() - before_first) / 1024.0;
  const double before = rss_kb();
  int its = 0;
  for (auto _ : state) {
    // paper alg:two_layer: y_k = GNE(x_k), warm-started at y_{k-1} as in the loop
    const auto& r = solver.solve(*s.game, x, s.y_prev);
    its = r.info.iterations;
    coevo::Vec xn = s.game->next_state(r.y, x);   // x_{k+1} = A x_k + B K y_k
    benchmark::DoNotOptimize(xn.data());
  }
  state.counters["edges"] = static_cast<double>(s.inst.num_edges());
  state.counters["gne_iterations"] = its;
  state.counters["setup_rss_MB"] = s.setup_rss_kb / 1024.0;
  state.counters["step_rss_growth_MB"] = (rss_kb() - before) / 1024.0;
}

/// The step of the loop (state bounds of rem:state_constraints on: 2 n_F shared rows).
void BM_CoevolutionStep(benchmark::State& state) { step(state, true); }
/// The same without the state bounds (only budgets and income limits): isolates their cost.
void BM_CoevolutionStepNoStateBounds(benchmark::State& state) { step(state, false); }

void BM_BaselineSparseProduct(benchmark::State& state) {
  const Setup& s = setup(state.range(0));
  coevo::Vec out(s.x.size());
  for (auto _ : state) {
    out.noalias() = s.inst.A_F * s.x;
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["edges"] = static_cast<double>(s.inst.num_edges());
}

BENCHMARK(BM_BaselineSparseProduct)->RangeMultiplier(10)->Range(100, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CoevolutionStep)->RangeMultiplier(10)->Range(100, 1000000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoevolutionStepNoStateBounds)->RangeMultiplier(10)->Range(100, 1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
