// The gain designs of issue 20 (coevo/gain, docs/gains.md section 6): scalar omega (the exact KYP
// design, baseline) against per-agent omegas (max-min, closest) and the matrix gain of
// eq:control_opt, on the case-study market as a general Problem.
//
// By hand, sequentially (the machine is shared):
//   build/bench/gain_scaling --table [--nF 100] [--firms 10] [--influencers 5]
//       distance to the nominal gain and certification of each design at several rho
//   build/bench/gain_scaling --time --nF 1000 [--firms 10] [--influencers 5]
//       the time of each design at the rho where the scalar omega* = 0.5
//   build/bench/gain_scaling --problem examples/problems/thermal_network.json --table
// Without these flags it runs the Google Benchmark cases (n_F = 100, 1000).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/gain/gain.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/light_touch.hpp"
#include "coevo/problem/market.hpp"

namespace {

coevo::problem::Problem market(coevo::Index nF, coevo::Index N, coevo::Index m) {
  coevo::dynamics::MarketSettings s;
  s.N = N;
  s.m = m;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = 2024;
  return coevo::problem::from_market(coevo::dynamics::generate_market(s));
}

// the rho at which the diagonal (scalar) omega* equals w (bisection on rho: omega* increases with rho)
double rho_at_scalar_omega(const coevo::gain::GainModel& g, double sr, double w) {
  double lo = sr + 1e-9, hi = 1.0;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    const coevo::gain::PerAgentCertifier c(g, mid);
    (c.ray(coevo::Vec::Ones(g.N())) < w ? lo : hi) = mid;
  }
  return hi;
}

double spectral_radius(const coevo::problem::Problem& pb) { return pb.validate().spectral_radius; }

void table(const coevo::problem::Problem& pb) {
  const coevo::gain::GainModel g(pb);
  const double sr = spectral_radius(pb);
  std::printf("problem '%s': n = %ld, m = %ld, N = %ld, p = %ld, sr(A) = %.6f, ||Kbar||_F = %.4f\n", pb.name.c_str(),
              static_cast<long>(g.n()), static_cast<long>(g.m()), static_cast<long>(g.N()), static_cast<long>(g.p()), sr,
              g.Kbar().norm());
  std::printf("| scalar omega* | rho | scalar: ||K-Kbar||_F | per-agent closest | per-agent max sum omega_i | matrix K | matrix vs scalar | all certified |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (double w : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double rho = rho_at_scalar_omega(g, sr, w);
    const coevo::gain::PerAgentCertifier c(g, rho);
    const auto mm = coevo::gain::design_max_min(c);
    const auto cl = coevo::gain::design_closest(c);
    const auto ws = coevo::gain::design_max_weighted(c, coevo::Vec::Ones(g.N()));
    const auto mx = coevo::gain::design_matrix(g, rho);
    const bool all = mm.certificate.certified && cl.certificate.certified && ws.certificate.certified && mx.certificate.certified;
    std::printf("| %.1f | %.6f | %.5f | %.5f | %.5f (sum %.4f vs %.4f) | %.5f | %.2f %% | %s |\n", w, rho, mm.distance,
                cl.distance, ws.distance, ws.omega.sum(), mm.omega.sum(), mx.distance,
                100.0 * (mx.distance - mm.distance) / mm.distance, all ? "yes" : "NO");
  }
}

void timing(const coevo::problem::Problem& pb) {
  const coevo::gain::GainModel g(pb);
  const double sr = spectral_radius(pb);
  const double rho = rho_at_scalar_omega(g, sr, 0.5);
  coevo::Timer t;
  const auto lt = coevo::problem::to_light_touch(pb, {.theta_hat = coevo::problem::ThetaHat::Exact, .max_dense_n = 20000});
  coevo::certificate::ExactDesigner d;
  d.setup(lt.A, lt.B, static_cast<int>(lt.N), lt.theta_hat, lt.eta);
  const auto ex = d.solve(rho);
  const double t_exact = t.seconds();
  t = coevo::Timer();
  const coevo::gain::PerAgentCertifier c(g, rho);
  const double t_setup = t.seconds();
  const auto mm = coevo::gain::design_max_min(c);
  const auto cl = coevo::gain::design_closest(c);
  const auto mx = coevo::gain::design_matrix(g, rho);
  std::printf("| %ld | %ld | %.6f | %.3f (%s) | %.3f | %.3f | %.3f (%d rays) | %.3f (%d outer, %d cuts, %d certificates) | %.5f / %.5f / %.5f |\n",
              static_cast<long>(g.n()), static_cast<long>(g.p()), rho, t_exact, ex.verified ? "verified" : "not verified",
              t_setup, mm.seconds, cl.seconds, cl.ray_searches, mx.seconds, mx.outer_iterations, mx.cuts, mx.certify_calls,
              mm.distance, cl.distance, mx.distance);
}

void BM_PerAgentClosest(benchmark::State& st) {
  const auto pb = market(st.range(0), 10, 5);
  const coevo::gain::GainModel g(pb);
  const double rho = rho_at_scalar_omega(g, spectral_radius(pb), 0.5);
  for (auto _ : st) {
    const coevo::gain::PerAgentCertifier c(g, rho);
    benchmark::DoNotOptimize(coevo::gain::design_closest(c).distance);
  }
}
BENCHMARK(BM_PerAgentClosest)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_MatrixGain(benchmark::State& st) {
  const auto pb = market(st.range(0), 10, 5);
  const coevo::gain::GainModel g(pb);
  const double rho = rho_at_scalar_omega(g, spectral_radius(pb), 0.5);
  for (auto _ : st) benchmark::DoNotOptimize(coevo::gain::design_matrix(g, rho).distance);
}
BENCHMARK(BM_MatrixGain)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  long nF = 100, N = 10, m = 5;
  bool do_table = false, do_time = false;
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--table") do_table = true;
    else if (a == "--time") do_time = true;
    else if (a == "--nF" && i + 1 < argc) nF = std::atol(argv[++i]);
    else if (a == "--firms" && i + 1 < argc) N = std::atol(argv[++i]);
    else if (a == "--influencers" && i + 1 < argc) m = std::atol(argv[++i]);
    else if (a == "--problem" && i + 1 < argc) file = argv[++i];
  }
  if (do_table || do_time) {
    const auto pb = file.empty() ? market(nF, N, m) : coevo::problem::read_problem(file);
    if (do_table) table(pb);
    if (do_time) {
      std::printf("| n | p | rho | scalar exact [s] | per-agent setup [s] | max-min [s] | closest [s] | matrix [s] | distance max-min / closest / matrix |\n");
      timing(pb);
    }
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
