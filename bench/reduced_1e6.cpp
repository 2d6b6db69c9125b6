// Issue 18's one-machine speed goals at n_F = 10^6 (|E| = 4 n_F, m = N = 10, market generator),
// each measured as a ratio to one sparse product y = A_F x timed in the same run (the machine is
// shared: ratios and CPU times are what compare between runs):
//   - the reduced design (th:decomposition): the method's set-up (`prepare`: theta_hat, eta,
//     delta_1, delta_2 and sr(A_F)) plus design() (alg:bisection's rho scan), goal <= 5 s;
//   - one co-evolution step (Algorithm alg:two_layer: the warm-started GNE and the state update),
//     goal <= 40 products with A_F.
// By hand, one part per run (the machine is shared):
//   build/bench/reduced_1e6 --part reduced [--nF 1000000] [--seed 2024] [--products 9]
//   build/bench/reduced_1e6 --part step    [--nF 1000000] [--seed 1] [--steps 7] [--products 9]
// (seeds as bench/exact_design_scaling.cpp and bench/coevolution_step.cpp use). Prints CPU
// (user + sys of the process) and wall seconds, the medians and the ratios, and the answers with
// 17 digits (omega, rho, sr(A_F); theta_hat, ||A_F||, delta_1, delta_2 from a second, separately
// timed set-up, with the split of its cost; the states' norms) to compare before/after.
// Without --part it runs the Google Benchmark cases below (the same at n_F = 10^3, 10^4).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "coevo/certificate/methods.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/gne/extragradient.hpp"

namespace {

namespace cc = coevo::certificate;
namespace co = coevo::coevolution;
namespace dyn = coevo::dynamics;
namespace gne = coevo::gne;

using coevo::bench::Clock;
using coevo::bench::median;
using coevo::bench::product_time;
using coevo::bench::Times;

dyn::MarketInstance instance(coevo::Index nF, std::uint64_t seed) {
  dyn::MarketSettings s;
  s.N = 10;
  s.m = 10;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = seed;
  return dyn::generate_market(s);
}

int run_reduced(coevo::Index nF, std::uint64_t seed, int products) {
  Clock c;
  const auto inst = instance(nF, seed);
  std::printf("n_F %lld  |E| %lld  nnz(A_F) %lld  seed %llu  generation %.2f s CPU, %.2f s wall\n",
              static_cast<long long>(nF), static_cast<long long>(inst.num_edges()),
              static_cast<long long>(inst.A_F.nonZeros()), static_cast<unsigned long long>(seed), c.cpu(), c.wall());
  const coevo::Vec x = coevo::Vec::Ones(nF);
  const Times before = product_time(inst.A_F, x, products);
  const auto registry = cc::builtin_methods();
  const cc::Method* reduced = registry.find("reduced");
  c.reset();
  const cc::PreparedMethod prepared = reduced->for_instance(inst);  // theta_hat, eta, delta_1,2, sr(A_F)
  const Times prep{c.cpu(), c.wall()};
  c.reset();
  const cc::Design d = cc::design(prepared, "reduced", inst);  // alg:bisection's rho scan
  const Times design{c.cpu(), c.wall()};
  const Times after = product_time(inst.A_F, x, products);
  const double prod_cpu = 0.5 * (before.cpu + after.cpu), prod_wall = 0.5 * (before.wall + after.wall);
  std::printf("A_F x (median of %d, before / after)  %.3f / %.3f ms CPU, %.3f / %.3f ms wall\n", products,
              1e3 * before.cpu, 1e3 * after.cpu, 1e3 * before.wall, 1e3 * after.wall);
  std::printf("prepare            %8.3f s CPU  %8.3f s wall  = %8.1f products (CPU)\n", prep.cpu, prep.wall,
              prep.cpu / prod_cpu);
  std::printf("design (rho scan)  %8.3f s CPU  %8.3f s wall  (%d evaluations)\n", design.cpu, design.wall,
              d.evaluations);
  std::printf("reduced design     %8.3f s CPU  %8.3f s wall  = %8.1f products (CPU), %8.1f (wall); goal <= 5 s\n",
              prep.cpu + design.cpu, prep.wall + design.wall, (prep.cpu + design.cpu) / prod_cpu,
              (prep.wall + design.wall) / prod_wall);
  std::printf("answer: found %d verified %d omega %.17g rho %.17g sr(A_F) %.17g\n", d.found ? 1 : 0,
              d.verified ? 1 : 0, d.omega, d.rho, d.spectral_radius);
  std::printf("  %s\n", d.message.c_str());
  // The split (a second set-up, not in the times above): NetworkProblem::from (inst.validate, tau_L
  // = alpha I - A_F, its symmetry proof, ONE Lanczos run of tau_L for lambda_min and lambda_max,
  // ||B_F|| and eta's eigenvalues of B^T B), then network_deltas (validate + delta_1, delta_2).
  c.reset();
  const auto net = cc::NetworkProblem::from(inst);
  const double t_from = c.cpu();
  c.reset();
  const auto deltas = cc::network_deltas(net);
  const double t_deltas = c.cpu();
  std::printf("split: NetworkProblem::from %.1f products (Lanczos of tau_L: %d steps), network_deltas (with "
              "validate) %.1f products\n",
              t_from / prod_cpu, net.lanczos_products, t_deltas / prod_cpu);
  std::printf("answer: theta_hat %.17g ||A_F|| %.17g delta_1 %.17g delta_2 %.17g\n", net.theta_hat, net.norm_A_F,
              deltas.delta1, deltas.delta2);
  return 0;
}

int run_step(coevo::Index nF, std::uint64_t seed, int steps, int products) {
  Clock c;
  auto inst = instance(nF, seed);
  std::printf("n_F %lld  |E| %lld  nnz(A_F) %lld  nnz(B_F) %lld  seed %llu  generation %.2f s CPU, %.2f s wall\n",
              static_cast<long long>(nF), static_cast<long long>(inst.num_edges()),
              static_cast<long long>(inst.A_F.nonZeros()), static_cast<long long>(inst.B_F.nonZeros()),
              static_cast<unsigned long long>(seed), c.cpu(), c.wall());
  c.reset();
  co::MarketGameOptions opt;  // state bounds of rem:state_constraints on, as bench/coevolution_step
  gne::Settings gs;
  gs.eps_abs = 1e-9;
  co::Settings ls;
  ls.max_iter = 3 + steps;
  ls.check_equilibrium = false;
  ls.record_trajectory = false;
  // One loop; the callback stamps each step and times the products between steps: the first
  // three steps (the first assembles K(x)'s rows) are the warm-up.
  co::CoEvolution loop(co::make_market_game(inst, 1.0, opt), gne::SolodovTseng<gne::QuadraticGame>(gs), ls);
  std::printf("game set-up %.2f s CPU, %.2f s wall\n", c.cpu(), c.wall());
  std::vector<double> step_cpu, step_wall, prod_cpu, prod_wall;
  std::vector<int> its;
  std::vector<double> step_norms;
  const coevo::Vec xp = coevo::Vec::Ones(nF);
  Clock sc;
  loop.settings().callback = [&](const co::StepRecord& r) {
    const double cpu = sc.cpu(), wall = sc.wall();
    if (r.k >= 3) {
      step_cpu.push_back(cpu);
      step_wall.push_back(wall);
      its.push_back(r.gne_iterations);
    }
    step_norms.push_back(r.step_norm);
    const Times p = product_time(loop.game().A(), xp, products);
    prod_cpu.push_back(p.cpu);
    prod_wall.push_back(p.wall);
    sc.reset();
    return true;
  };
  const auto& R = loop.run(coevo::Vec::Zero(nF));
  const double pc = median(prod_cpu), pw = median(prod_wall), scpu = median(step_cpu), swall = median(step_wall);
  std::printf("A_F x (median over the run)  %.3f ms CPU, %.3f ms wall\n", 1e3 * pc, 1e3 * pw);
  std::printf("step (median of %zu, after 3 warm-up steps)  %.3f ms CPU, %.3f ms wall  -> %.1f products (CPU), "
              "%.1f (wall); goal <= 40\n",
              step_cpu.size(), 1e3 * scpu, 1e3 * swall, scpu / pc, swall / pw);
  std::printf("steps (CPU ms):");
  for (double t : step_cpu) std::printf(" %.1f", 1e3 * t);
  std::printf("\nGNE iterations:");
  for (int k : its) std::printf(" %d", k);
  std::printf("\nanswer: status %s, steps %d, ||x_final|| %.17g, ||y_final|| %.17g\n", std::string(coevo::to_string(R.status)).c_str(),
              R.steps, R.x_final.norm(), R.y_final.norm());
  std::printf("  step norms:");
  for (double s : step_norms) std::printf(" %.17g", s);
  std::printf("\n");
  return 0;
}

// ---- Google Benchmark cases (small sizes) ----

void BM_ReducedPrepare(benchmark::State& state) {
  const auto inst = instance(state.range(0), 2024);
  const auto registry = cc::builtin_methods();
  const cc::Method* reduced = registry.find("reduced");
  for (auto _ : state) {
    auto p = reduced->for_instance(inst);
    benchmark::DoNotOptimize(p.spectral_radius);
  }
}
BENCHMARK(BM_ReducedPrepare)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  const char* part = nullptr;
  coevo::Index nF = 1000000;
  long long seed = -1;
  int steps = 7, products = 9;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--part") part = next();
    else if (a == "--nF") nF = std::atoll(next());
    else if (a == "--seed") seed = std::atoll(next());
    else if (a == "--steps") steps = std::atoi(next());
    else if (a == "--products") products = std::atoi(next());
  }
  if (part && std::strcmp(part, "reduced") == 0)
    return run_reduced(nF, seed < 0 ? 2024 : static_cast<std::uint64_t>(seed), products);
  if (part && std::strcmp(part, "step") == 0)
    return run_step(nF, seed < 0 ? 1 : static_cast<std::uint64_t>(seed), steps, products);
  if (part) {
    std::fprintf(stderr, "--part must be 'reduced' or 'step', got '%s'\n", part);
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
