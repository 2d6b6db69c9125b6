// Light-touch design timings (by hand, never in ctest): for a generated case-study instance
// (N = 10, m = 10, |E| = 4 n_F), exports eq:LMI_test at one (omega, rho) in SDPA format (as
// printed and compressed) for the peer solvers (bench/lmi_peers.sh), and times with our solver:
// one full-LMI feasibility solve, the whole design (improved search + omega refinement) and the
// reduced design. Prints one JSON object per line; progress of the design on stderr.
//   lmi_design <n_F> <out_dir> [--skip-design] [--compressed-only] [--design-backend csdp]
// --design-backend csdp runs the same design with the csdp executable solving every LMI
// (cpu_s then includes the child processes).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <sys/resource.h>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/lmi/model.hpp"
#include "coevo/sdp/sdpa_io.hpp"

namespace cert = coevo::certificate;

namespace {
/// CPU seconds (user + system) of this process and its finished children (csdp): the machine is
/// shared, so wall time alone misleads.
double cpu_s() {
  double total = 0.0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    getrusage(who, &u);
    total += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
             1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return total;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cout << "usage: lmi_design <n_F> <out_dir> [--skip-design] [--compressed-only]\n";
    return 2;
  }
  const auto nF = static_cast<coevo::Index>(std::atol(argv[1]));
  const std::filesystem::path out = argv[2];
  bool skip_design = false, compressed_only = false, design_csdp = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--skip-design") skip_design = true;
    else if (a == "--compressed-only") compressed_only = true;
    else if (a == "--design-backend" && i + 1 < argc && std::string(argv[i + 1]) == "csdp") {
      design_csdp = true;
      ++i;
    }
    else {
      std::cout << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  coevo::dynamics::MarketSettings ms;
  ms.N = 10;
  ms.m = 10;
  ms.n_F = nF;
  ms.num_edges = 4 * nF;
  ms.seed = 7;
  const auto inst = coevo::dynamics::generate_market(ms);
  const auto lt = cert::LightTouchProblem::from(inst);
  const double rho = 0.5 * (coevo::dynamics::spectral_radius(inst.A_F) + 1.0), omega = 0.9;

  // Our solver with the Factored Schur kernel (opt-in: Settings::schur_kernel, docs/sdp.md).
  coevo::sdp::Settings fs;
  fs.schur_kernel = coevo::sdp::SchurKernel::Factored;
  const auto backend = coevo::lmi::sdp_backend(fs);
  cert::Settings design_settings;
  design_settings.backend = design_csdp ? coevo::lmi::csdp_backend() : backend;
  design_settings.callback = [](const cert::Certificate& c) {  // progress on stderr
    std::cerr << "  eq:LMI_test at omega " << c.omega << ", rho " << c.rho << ": "
              << (c.verified ? "verified" : "not verified") << " (" << c.time_s << " s)\n";
    return true;
  };
  // export: the exact problems the certificate solves, through a capturing backend
  for (auto form : {cert::Formulation::AsPrinted, cert::Formulation::Compressed}) {
    if (compressed_only && form == cert::Formulation::AsPrinted) continue;
    cert::Settings s;
    s.formulation = form;
    const std::string name = std::string(form == cert::Formulation::AsPrinted ? "printed" : "compressed");
    const auto file = out / ("lmi_test_n" + std::to_string(nF) + "_" + name + ".dat-s");
    auto ours = backend;
    s.backend = [&](const coevo::sdp::Problem& p) {
      coevo::sdp::write_sdpa(p, file);
      return ours(p);
    };
    coevo::Timer t;
    const double c0 = cpu_s();
    const auto c = cert::certify_light_touch(lt, omega, rho, s);
    std::cout << "{\"n_F\": " << nF << ", \"what\": \"one eq:LMI_test solve\", \"form\": \"" << name
              << "\", \"solver\": \"coevo\", \"time_s\": " << t.seconds() << ", \"cpu_s\": " << cpu_s() - c0
              << ", \"verified\": " << c.verified << ", \"solver_margin\": " << std::setprecision(10) << c.solver_margin << std::setprecision(6)
              << ", \"sdp_vars\": " << c.sdp_variables << ", \"sdp_dim\": " << c.sdp_dimension
              << ", \"file\": \"" << file.string() << "\"}" << std::endl;
  }
  if (skip_design) return 0;
  {
    coevo::Timer t;
    const double c0 = cpu_s();
    const auto im = cert::improved_search(lt, 0.01, 0.01, design_settings);
    std::cout << "{\"n_F\": " << nF << ", \"what\": \"full design (improved search)\", \"engine\": \""
              << (design_csdp ? "csdp" : "coevo") << "\", \"time_s\": " << t.seconds()
              << ", \"cpu_s\": " << cpu_s() - c0
              << ", \"omega\": " << im.omega << ", \"grid_omega\": " << im.grid_omega << ", \"rho\": " << im.grid_rho
              << ", \"lmi_solves\": " << im.lmi_solves << ", \"verified\": " << im.certificate.verified << "}"
              << std::endl;
  }
  {
    coevo::Timer t;
    const double c0 = cpu_s();
    const auto net = cert::NetworkProblem::from(inst);
    const auto rd = cert::reduced_design(net, 0.01, 0.01);
    std::cout << "{\"n_F\": " << nF << ", \"what\": \"reduced design\", \"time_s\": " << t.seconds()
              << ", \"cpu_s\": " << cpu_s() - c0
              << ", \"omega\": " << rd.omega << ", \"rho\": " << rd.rho << ", \"lmi_solves\": " << rd.lmi_solves
              << ", \"verified\": " << rd.certificate.verified << "}" << std::endl;
  }
  return 0;
}
