// The SDP backends of the LMI layer: our interior-point solver (the default) and CSDP run as
// an executable on SDPA files.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/lmi/model.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"

namespace coevo::lmi {

SdpBackend sdp_backend(const sdp::Settings& settings) {
  if (auto bad = settings.validate()) throw invalid_input("lmi::sdp_backend: " + *bad);
  return [settings](const sdp::Problem& p) -> SdpOutcome {
    Timer timer;
    sdp::Solver solver(settings);
    solver.setup(p);
    const auto& r = solver.solve();
    SdpOutcome o;
    o.status = r.status;
    o.message = r.message;
    o.x = r.x;
    o.iterations = r.info.iterations;
    o.time_s = timer.seconds();
    return o;
  };
}

SdpBackend default_backend() { return sdp_backend(sdp::Settings{}); }

SdpBackend csdp_backend(std::string executable) {
  return [exe = std::move(executable)](const sdp::Problem& p) -> SdpOutcome {
    static std::atomic<int> counter{0};
    const auto dir = std::filesystem::temp_directory_path();
    const std::string stem = "coevo_lmi_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
    const auto in = dir / (stem + ".dat-s");
    const auto sol = dir / (stem + ".sol");
    sdp::write_sdpa(p, in);
    Timer timer;
    const std::string cmd = exe + " '" + in.string() + "' '" + sol.string() + "' > /dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    SdpOutcome o;
    o.time_s = timer.seconds();
    const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    std::ifstream f(sol);
    std::filesystem::remove(in);
    if (code == 127 || code < 0) {
      std::filesystem::remove(sol);
      throw backend_unavailable("lmi::csdp_backend: cannot run '" + exe + "' (exit code " + std::to_string(code) + ")");
    }
    o.x = Vec::Zero(p.num_variables());
    bool ok = static_cast<bool>(f);
    for (Index i = 0; ok && i < p.num_variables(); ++i) ok = static_cast<bool>(f >> o.x(i));
    f.close();
    std::filesystem::remove(sol);
    switch (code) {
      case 0: o.status = Status::Solved; break;
      case 3: o.status = Status::AlmostSolved; break;
      case 1: o.status = Status::DualInfeasible; break;
      case 2: o.status = Status::PrimalInfeasible; break;
      case 4: o.status = Status::MaxIterations; break;
      case 5: case 6: o.status = Status::Stalled; break;
      default: o.status = Status::NumericalError; break;
    }
    if (!ok && is_usable(o.status)) o.status = Status::NumericalError;
    o.message = "csdp exit code " + std::to_string(code);
    return o;
  };
}

}  // namespace coevo::lmi
