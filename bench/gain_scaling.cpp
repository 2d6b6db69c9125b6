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
//   build/bench/gain_scaling --warm [--problem FILE]
//       the matrix design from the scalar start and from the per-agent closest point
//   build/bench/gain_scaling --time --nF 100000 [--cold]
//       also with --cold: the matrix design from the scalar start
// Without these flags it runs the Google Benchmark cases (n_F = 100, 1000).
#include <benchmark/benchmark.h>

#include <sys/resource.h>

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

// the matrix design started at the scalar design and at the per-agent closest point (item 2)
void warm_start(const coevo::problem::Problem& pb) {
  const coevo::gain::GainModel g(pb);
  const double sr = spectral_radius(pb);
  std::printf("problem '%s': matrix design from the scalar start / from the per-agent closest point\n", pb.name.c_str());
  std::printf("| scalar omega* | rho | per-agent closest | scalar start: outer / certificates / ||K-Kbar||_F / s | "
              "closest start: outer / certificates / ||K-Kbar||_F / s | both certified |\n|---|---|---|---|---|---|\n");
  for (double w : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double rho = rho_at_scalar_omega(g, sr, w);
    coevo::gain::MatrixSettings cold;
    cold.start_from = coevo::gain::MatrixStart::Scalar;
    const auto a = coevo::gain::design_matrix(g, rho, cold);
    const auto b = coevo::gain::design_matrix(g, rho);
    std::printf("| %.1f | %.6f | %.5f | %d / %d / %.5f / %.2f | %d / %d / %.5f / %.2f | %s |\n", w, rho, b.distance_start,
                a.outer_iterations, a.certify_calls, a.distance, a.seconds, b.outer_iterations, b.certify_calls, b.distance,
                b.seconds, a.certificate.certified && b.certificate.certified ? "yes" : "NO");
  }
}

double cpu_seconds() {  // user + system time of the process (the machine is shared: wall time inflates)
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

// The scalar exact design on the sparse A: ExactDesigner on (A, B, N) when every Kbar_i = I (the
// market: B Kbar = [B ... B]), else on (A, B Kbar, 1); theta_hat exact, eta(omega) of the game.
void setup_scalar(coevo::certificate::ExactDesigner& d, const coevo::gain::GainModel& g) {
  bool identity = true;
  for (coevo::Index i = 0; i < g.N(); ++i) {
    const auto Ki = g.Kbar().middleCols(g.offset(i), g.size(i));
    identity = identity && Ki.rows() == Ki.cols() && Ki.isIdentity(0.0);
  }
  const double theta = g.theta(g.Kbar(), coevo::gain::ThetaMode::Exact);
  auto eta = [&g](double w) { return g.eta(w * g.Kbar()); };
  if (identity) d.setup(g.A(), g.B(), static_cast<int>(g.N()), theta, eta);
  else d.setup(g.A(), coevo::Mat(g.B() * g.Kbar()), 1, theta, eta);
}

// time of each design at the rho where the scalar omega* = 0.5 (ExactDesigner::rho_min(0.5)), as
// process CPU seconds (the machine is shared: wall time is inflated by the other processes)
void timing(const coevo::problem::Problem& pb, bool cold) {
  double c0 = cpu_seconds();
  auto lap = [&c0]() {
    const double c = cpu_seconds(), d = c - c0;
    c0 = c;
    return d;
  };
  const coevo::gain::GainModel g(pb);
  const double t_model = lap();
  coevo::certificate::ExactDesigner d0;
  setup_scalar(d0, g);
  const auto rm = d0.rho_min(0.5);
  const double rho = rm.rho, t_rho = lap();
  (void)g.spectral_radius_estimate();  // the model's one Lanczos run (shared by every resolvent)
  const double t_lanczos = lap();
  coevo::certificate::ExactDesigner d;
  setup_scalar(d, g);
  const auto ex = d.solve(rho);
  const double t_exact = lap();
  const coevo::gain::PerAgentCertifier c(g, rho);
  const double t_setup = lap();
  const auto mm = coevo::gain::design_max_min(c);
  const double t_mm = lap();
  const auto cl = coevo::gain::design_closest(c);
  const double t_cl = lap();
  const auto mx = coevo::gain::design_matrix(g, rho);
  const double t_mx = lap();
  coevo::gain::MatrixResult mc;
  double t_mc = 0.0;
  if (cold) {
    coevo::gain::MatrixSettings ms;
    ms.start_from = coevo::gain::MatrixStart::Scalar;
    mc = coevo::gain::design_matrix(g, rho, ms);
    t_mc = lap();
  }
  auto ratio = [&](double s) { return s / t_exact; };
  std::printf("| %ld | %ld | %.6f | %.2f | %.2f | %.2f | %.3f (omega %.4f, %s) | %.3f (x%.2f) | %.3f (x%.2f) | %.2f (x%.1f, %d rays) | "
              "%.2f (x%.1f; start %s, %d run(s), %d outer, %d cuts, %d certificates; wall: resolvent %.2f, starts %.2f, cuts %.2f, line %.2f, certify %.2f) | "
              "%.5f / %.5f / %.5f | %.0f |\n",
              static_cast<long>(g.n()), static_cast<long>(g.p()), rho, t_model, t_rho, t_lanczos, t_exact, ex.omega_certified,
              ex.verified ? ("verified, " + coevo::certificate::to_string(ex.backing)).c_str() : "not verified", t_setup,
              ratio(t_setup), t_mm, ratio(t_mm), t_cl, ratio(t_cl), cl.ray_searches, t_mx, ratio(t_mx),
              coevo::gain::to_string(mx.start).c_str(), mx.runs, mx.outer_iterations, mx.cuts, mx.certify_calls,
              mx.timing.resolvent_s, mx.timing.start_s, mx.timing.cuts_s, mx.timing.line_search_s, mx.timing.certify_s,
              mm.distance, cl.distance, mx.distance, peak_rss_mb());
  std::printf("certified: max-min %s, closest %s, matrix %s (%s)\n", mm.certificate.certified ? "yes" : "NO",
              cl.certificate.certified ? "yes" : "NO", mx.certificate.certified ? "yes" : "NO",
              mx.certificate.message.c_str());
  if (cold)
    std::printf("matrix from the scalar start: %.2f CPU s, %d outer, %d certificates, distance %.5f (%s)\n", t_mc,
                mc.outer_iterations, mc.certify_calls, mc.distance, mc.certificate.certified ? "certified" : "NOT certified");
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
  bool do_table = false, do_time = false, cold = false, warm = false;
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--table") do_table = true;
    else if (a == "--time") do_time = true;
    else if (a == "--cold") cold = true;
    else if (a == "--warm") warm = true;
    else if (a == "--nF" && i + 1 < argc) nF = std::atol(argv[++i]);
    else if (a == "--firms" && i + 1 < argc) N = std::atol(argv[++i]);
    else if (a == "--influencers" && i + 1 < argc) m = std::atol(argv[++i]);
    else if (a == "--problem" && i + 1 < argc) file = argv[++i];
  }
  if (do_table || do_time || warm) {
    const auto pb = file.empty() ? market(nF, N, m) : coevo::problem::read_problem(file);
    if (do_table) table(pb);
    if (warm) warm_start(pb);
    if (do_time) {
      std::printf("| n_F | p | rho | model [CPU s] | rho_min(0.5) | Lanczos sr(A) | scalar exact | per-agent set-up | max-min | closest | "
                  "matrix | distance max-min / closest / matrix | peak RSS [MB] |\n");
      timing(pb, cold);
    }
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
