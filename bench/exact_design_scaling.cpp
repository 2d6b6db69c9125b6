// Scaling of the exact (KYP / two-point) light-touch design on case-study networks
// (issue 7): n_F followers, |E| = 4 n_F, m = 10 influencers, N = 10 firms.
//
// By hand, one size per run, sequentially (the machine is shared):
//   build/bench/exact_design_scaling --nF 1000000 [--frontier 50] [--rho-gap 0.05]
//                                    [--solve cg|cholmod] [--own-generator] [--theta-gershgorin]
// prints generation / spectral / solves / certificate times and the peak RSS after each stage,
// and (issue 18's one-machine goals; the machine is shared) the CPU time (user + sys) and wall
// time of one omega*(rho) after the instance is in memory (game constants, set-up, the Lanczos
// run for ||A_F||, the solve and its certificate) and of the frontier, each also as a ratio to
// one sparse product y = A_F x timed in the same run (median of 9, before and after), and the
// load average at the start and the end.
// Without --nF it runs the Google Benchmark cases below (two-point formula vs the dense
// level-set baseline at n_F = 100 and the sparse path at n_F = 1000, 10000).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <random>

#include "bench_clock.hpp"
#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

using coevo::bench::Clock;

std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

coevo::dynamics::MarketInstance make_instance(coevo::Index nF, std::uint64_t seed) {
  coevo::dynamics::MarketSettings s;
  s.N = 10;
  s.m = 10;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = seed;
  return coevo::dynamics::generate_market(s);
}

/// A case-study-shaped instance built here (fast at 10^6): |E| = 4 n_F random follower edges
/// (uniform pairs, no connectivity repair), influencer h followed by n_F/10, n_F/5, n_F/2, n_F
/// uniformly drawn followers with weights 1.2, 2.5, 7.5, 12 (h mod 4), alpha = 0.75,
/// tau = 1.75 / (2 max weighted degree) (Gershgorin bound of the whole-graph Laplacian, so tau
/// is a little smaller than the market's 1.75 / lambda_max), game data as the market generator.
coevo::dynamics::MarketInstance own_instance(coevo::Index nF, std::uint64_t seed) {
  using coevo::Index;
  std::mt19937_64 gen(seed);
  coevo::dynamics::MarketInstance inst;
  inst.N = 10;
  inst.m = 10;
  inst.n_F = nF;
  inst.alpha = 0.75;
  std::uniform_int_distribution<Index> pick(0, nF - 1);
  for (Index e = 0; e < 4 * nF; ++e) {
    const Index i = pick(gen), j = pick(gen);
    if (i != j) inst.edges.emplace_back(i, j);
  }
  const double frac[4] = {0.1, 0.2, 0.5, 1.0}, wt[4] = {1.2, 2.5, 7.5, 12.0};
  std::vector<coevo::Triplet> tw;
  for (Index h = 0; h < inst.m; ++h) {
    const Index cnt = static_cast<Index>(frac[h % 4] * static_cast<double>(nF));
    if (cnt == nF) {
      for (Index i = 0; i < nF; ++i) tw.emplace_back(static_cast<int>(i), static_cast<int>(h), wt[h % 4]);
    } else {
      std::vector<char> used(static_cast<std::size_t>(nF), 0);
      for (Index c = 0; c < cnt;) {
        const Index i = pick(gen);
        if (used[static_cast<std::size_t>(i)]) continue;
        used[static_cast<std::size_t>(i)] = 1;
        tw.emplace_back(static_cast<int>(i), static_cast<int>(h), wt[h % 4]);
        ++c;
      }
    }
  }
  inst.W_FI.resize(nF, inst.m);
  inst.W_FI.setFromTriplets(tw.begin(), tw.end());
  coevo::Vec deg = coevo::Vec::Zero(nF), winf = coevo::Vec::Zero(nF);
  for (auto [i, j] : inst.edges) { deg(i) += 1; deg(j) += 1; }
  for (int k = 0; k < inst.W_FI.outerSize(); ++k)
    for (coevo::SpMat::InnerIterator it(inst.W_FI, k); it; ++it) winf(it.row()) += it.value();
  const coevo::Vec colsum = coevo::Mat(inst.W_FI).colwise().sum().transpose();
  const double dmax = std::max((deg + winf).maxCoeff(), colsum.maxCoeff());
  inst.tau = 1.75 / (2.0 * dmax);
  std::vector<coevo::Triplet> ta;
  for (auto [i, j] : inst.edges) {
    ta.emplace_back(static_cast<int>(i), static_cast<int>(j), inst.tau);
    ta.emplace_back(static_cast<int>(j), static_cast<int>(i), inst.tau);
  }
  for (Index i = 0; i < nF; ++i)
    ta.emplace_back(static_cast<int>(i), static_cast<int>(i), inst.alpha - inst.tau * (deg(i) + winf(i)));
  inst.A_F.resize(nF, nF);
  inst.A_F.setFromTriplets(ta.begin(), ta.end());
  inst.B_F = inst.tau * inst.W_FI;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  inst.r.resize(inst.N);
  inst.q.resize(inst.N);
  for (Index i = 0; i < inst.N; ++i) {
    inst.r(i) = 1.0 + u01(gen);
    inst.q(i) = 0.001 + 0.099 * u01(gen);
  }
  return inst;
}

int run_by_hand(coevo::Index nF, int frontier_points, double rho_gap, const char* solve, bool own,
                bool theta_gershgorin) {
  namespace cc = coevo::certificate;
  coevo::Timer t;
  const auto inst = own ? own_instance(nF, 2024) : make_instance(nF, 2024);
  const double t_gen = t.seconds();
  const double mem_gen = peak_rss_mb();
  const std::string load_start = loadavg();
  const auto prod_before = coevo::bench::product_time(inst.A_F, coevo::Vec::Ones(inst.A_F.cols()), 9);
  Clock one;  // one omega*(rho) from here: game constants, setup, ||A_F||, solve
  t.reset();
  // theta_hat = ||q|| ||A_F|| ||B_F||. A_F is symmetric and nonnegative, so ||A_F|| = lambda_max:
  // from the designer's Lanczos run (ExactDesigner::spectral(), run on demand, then set_game), or
  // with --theta-gershgorin from the certified Gershgorin bound of setup (an upper bound of
  // ||A_F||, so a slightly larger, conservative theta_hat; no Lanczos at all).
  const coevo::Mat BtB = coevo::Mat(inst.B_F.transpose() * inst.B_F);
  const double normB = std::sqrt(Eigen::SelfAdjointEigenSolver<coevo::Mat>(BtB).eigenvalues().maxCoeff());
  const auto eta = coevo::dynamics::eta_function(inst);  // B^T B's eigenvalues once
  const coevo::Mat B = inst.B_F_dense();
  const double t_const = t.seconds();
  cc::ExactSettings s;
  if (solve != nullptr && std::strcmp(solve, "cg") == 0) s.solve_method = cc::SolveMethod::BlockCg;
  if (solve != nullptr && std::strcmp(solve, "cholmod") == 0) s.solve_method = cc::SolveMethod::Cholmod;
  cc::ExactDesigner d(s);
  t.reset();
  d.setup(inst.A_F, B, static_cast<int>(inst.N), 1.0, eta);  // theta_hat set below
  const double t_setup = t.seconds();
  const double mem_setup = peak_rss_mb();
  t.reset();
  const cc::SpectralInfo& known = d.spectral_known();
  const double normA = theta_gershgorin ? std::max(std::abs(known.lambda_min_lower), std::abs(known.lambda_max_upper))
                                        : std::max(std::abs(d.spectral().lambda_max), std::abs(d.spectral().lambda_min));
  const double theta_hat = inst.q.norm() * normA * normB;
  d.set_game(theta_hat, eta);
  const double t_norm = t.seconds();
  const cc::SpectralInfo& sp = d.spectral_known();
  // rho = sr + gap: the Lanczos estimate when it was run, else the certified upper bound.
  const double rho = (sp.estimated ? sp.spectral_radius : sp.lambda_max_upper) + rho_gap;
  t.reset();
  const cc::ExactResult r = d.solve(rho);
  const double t_solve = t.seconds();
  const double one_cpu = one.cpu(), one_wall = one.wall();
  const double mem_solve = peak_rss_mb();
  std::printf("n_F %lld  |E| %lld  m %lld  N %lld  nnz(A_F) %lld\n", static_cast<long long>(nF),
              static_cast<long long>(inst.num_edges()), static_cast<long long>(inst.m),
              static_cast<long long>(inst.N), static_cast<long long>(inst.A_F.nonZeros()));
  std::printf("generation        %8.3f s   peak RSS %8.1f MB\n", t_gen, mem_gen);
  std::printf("game constants    %8.3f s   (theta_hat %.10g, ||A_F|| %s %.3f s, eta(1) %.6g)\n",
              t_const + t_norm, theta_hat, theta_gershgorin ? "by Gershgorin" : "by the designer's Lanczos", t_norm,
              eta(1.0));
  std::printf("setup             %8.3f s   peak RSS %8.1f MB  (symmetry, Gershgorin [%.12g, %.12g], eta checks; "
              "solver %s, predicted fill %.3g)\n",
              t_setup, mem_setup, sp.lambda_min_lower, sp.lambda_max_upper,
              cc::to_string(r.h_eval.solve_method).c_str(), r.h_eval.predicted_fill);
  std::printf("Lanczos (spectral radius estimate) %s: %d its, %.3f s, sr %.12g\n",
              sp.estimated ? "run" : "not run", sp.lanczos_iterations, sp.lanczos_seconds, sp.spectral_radius);
  std::printf("omega*(rho)       %8.3f s   peak RSS %8.1f MB  (rho %.12g: solves %.3f s [%d CG its, "
              "rel res %.2e], omega root %.4f s, certificate %.3f s)\n",
              t_solve, mem_solve, rho, r.info.solves_s, r.h_eval.iterations, r.h_eval.residual,
              r.info.omega_s, r.info.certificate_s);
  std::printf("  -> %s\n", r.message.c_str());
  std::printf("  -> backing %s, verified %d, h %.15g <= h_upper %.15g, sr_upper %.15g (%s)\n",
              cc::to_string(r.backing).c_str(), r.verified ? 1 : 0, r.h, r.h_upper,
              r.spectral_radius_upper, r.spectral_bound_method.c_str());
  std::printf("  -> full digits: omega* %.17g h %.17g omega_certified %.17g\n", r.omega, r.h, r.omega_certified);
  std::printf("one omega*(rho) total (setup + solve) %.3f s; with the ||A_F|| for theta_hat %.3f s\n",
              t_setup + t_solve, t_setup + t_norm + t_solve);
  double front_cpu = 0.0, front_wall = 0.0;
  if (frontier_points > 0) {
    t.reset();
    Clock fc;
    const cc::FrontierResult f = d.frontier(frontier_points);
    const double t_front = t.seconds();
    front_cpu = fc.cpu();
    front_wall = fc.wall();
    std::printf("frontier (%d pts) %8.3f s   peak RSS %8.1f MB  (%d h evaluations, rho_min(1) = %.12g)\n",
                frontier_points, t_front, peak_rss_mb(), f.h_evaluations, f.rho_min_at_omega_1);
    std::printf("  -> %s\n", f.message.c_str());
    std::printf("  -> full digits: rho_min(1) %.17g\n", f.rho_min_at_omega_1);
    std::printf("  time split: Lanczos (sr) %.3f s, block Lanczos quadrature %.3f s, explicit solves %.3f s, "
                "omega roots %.3f s, rest %.3f s\n",
                f.timing.spectral_s, f.timing.krylov_s, f.timing.solves_s, f.timing.omega_s,
                t_front - f.timing.spectral_s - f.timing.krylov_s - f.timing.solves_s - f.timing.omega_s);
    if (!f.points.empty())
      std::printf("  first (rho %.10g, omega %.10g)  last (rho %.10g, omega %.10g)\n", f.points.front().rho,
                  f.points.front().omega, f.points.back().rho, f.points.back().omega);
  }
  const auto prod_after = coevo::bench::product_time(inst.A_F, coevo::Vec::Ones(inst.A_F.cols()), 9);
  const double pc = 0.5 * (prod_before.cpu + prod_after.cpu), pw = 0.5 * (prod_before.wall + prod_after.wall);
  std::printf("A_F x (median of 9, before / after)  %.3f / %.3f ms CPU, %.3f / %.3f ms wall\n", 1e3 * prod_before.cpu,
              1e3 * prod_after.cpu, 1e3 * prod_before.wall, 1e3 * prod_after.wall);
  std::printf("GOAL one omega*(rho) after the instance is in memory: %.3f s CPU, %.3f s wall = %.1f products (CPU), "
              "%.1f (wall); goal <= 10 s wall\n",
              one_cpu, one_wall, one_cpu / pc, one_wall / pw);
  if (frontier_points > 0)
    std::printf("GOAL frontier (%d pts): %.3f s CPU, %.3f s wall = %.1f products (CPU), %.1f (wall); goal <= 60 s wall\n",
                frontier_points, front_cpu, front_wall, front_cpu / pc, front_wall / pw);
  std::printf("load average at the start %s, at the end %s\n", load_start.c_str(), loadavg().c_str());
  return 0;
}

// ---- Google Benchmark cases: the two-point formula against the dense level-set baseline ----

void BM_TwoPointDense(benchmark::State& state) {
  const auto inst = make_instance(state.range(0), 7);
  const double th = coevo::dynamics::theta_hat(inst);
  coevo::certificate::ExactSettings s;
  s.certify = false;
  coevo::certificate::ExactDesigner d(s);
  d.setup(inst.A_F_dense(), inst.B_F_dense(), 10, th, coevo::certificate::constant_eta(1.0));
  const double rho = d.spectral().spectral_radius + 0.01;
  for (auto _ : state) benchmark::DoNotOptimize(d.h(rho).h);
}
BENCHMARK(BM_TwoPointDense)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_LevelSetDense(benchmark::State& state) {
  const auto inst = make_instance(state.range(0), 7);
  const double th = coevo::dynamics::theta_hat(inst);
  coevo::certificate::ExactSettings s;
  s.certify = false;
  s.h_method = coevo::certificate::HMethod::LevelSet;
  coevo::certificate::ExactDesigner d(s);
  d.setup(inst.A_F_dense(), inst.B_F_dense(), 10, th, coevo::certificate::constant_eta(1.0));
  const double rho = d.spectral().spectral_radius + 0.01;
  for (auto _ : state) benchmark::DoNotOptimize(d.h(rho).h);
}
BENCHMARK(BM_LevelSetDense)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_TwoPointSparse(benchmark::State& state) {
  const auto inst = make_instance(state.range(0), 7);
  const double th = coevo::dynamics::theta_hat(inst);
  coevo::certificate::ExactSettings s;
  s.certify = false;
  coevo::certificate::ExactDesigner d(s);
  d.setup(inst.A_F, inst.B_F_dense(), 10, th, coevo::certificate::constant_eta(1.0));
  const double rho = d.spectral().spectral_radius + 0.01;
  for (auto _ : state) benchmark::DoNotOptimize(d.h(rho).h);
}
BENCHMARK(BM_TwoPointSparse)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  long long nF = 0;
  int frontier = 0;
  double gap = 0.05;
  const char* solve = nullptr;
  bool own = false, theta_gershgorin = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--own-generator") == 0) own = true;
    if (std::strcmp(argv[i], "--theta-gershgorin") == 0) theta_gershgorin = true;
  }
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--nF") == 0) nF = std::atoll(argv[i + 1]);
    if (std::strcmp(argv[i], "--frontier") == 0) frontier = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--rho-gap") == 0) gap = std::atof(argv[i + 1]);
    if (std::strcmp(argv[i], "--solve") == 0) solve = argv[i + 1];
  }
  if (nF > 0) return run_by_hand(static_cast<coevo::Index>(nF), frontier, gap, solve, own, theta_gershgorin);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
