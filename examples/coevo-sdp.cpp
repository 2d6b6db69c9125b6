// coevo-sdp: solve an SDPA sparse (.dat-s) file with coevo's interior-point SDP solver.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "cli_common.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"

namespace {

namespace cli = coevo::cli;
constexpr std::string_view kTool = "coevo-sdp";

std::string_view status_word(coevo::Status s) { return cli::sdp_status(s); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "coevo-sdp: primal-dual interior-point SDP solver (HKM direction, Mehrotra\n"
      "predictor-corrector) for SDPA sparse files.\n\n"
      "Sign convention (SDPA, the same as the SDPLIB table in shared/sdplib):\n"
      "  (P) min c^T x      s.t.  X = sum_i x_i F_i - F_0 >= 0\n"
      "  (D) max <F_0, Y>   s.t.  <F_i, Y> = c_i,  Y >= 0\n"
      "primal_objective = c^T x, dual_objective = <F_0, Y>; 'primal/dual infeasible' refer to\n"
      "(P)/(D)."};
  app.footer(cli::exit_code_footer(cli::sdp_exit_codes));
  std::string file, solution_out;
  double tol = 1e-8;
  int max_iter = 100;
  double time_limit = 0.0;
  bool quiet = false, json = false, no_self_dual = false;
  std::string facial_reduction = "auto";
  app.add_option("FILE", file, "problem in SDPA sparse format (.dat-s)")->required();
  app.add_option("--tol", tol, "relative gap, feasibility and certificate tolerance (default 1e-8)");
  app.add_option("--max-iter", max_iter, "iteration limit (default 100)");
  app.add_option("--time-limit", time_limit, "wall-clock limit in seconds, > 0 (default none)");
  app.add_flag("--quiet", quiet, "no iteration log");
  app.add_flag("--json", json, "print exactly one JSON object on stdout (implies --quiet)");
  app.add_option("--facial-reduction", facial_reduction,
                 "auto (default): reduce to a face when the runs end without an answer and an exposing\n"
                 "vector is found; off: never (sdp::Settings::facial_reduction)")
      ->check(CLI::IsMember({"auto", "off"}));
  app.add_flag("--no-self-dual-embedding", no_self_dual,
               "do not fall back to the binary128 homogeneous self-dual embedding when every other run\n"
               "failed (sdp::Settings::hsd_on_failure = false)");
  app.add_option("--write-solution", solution_out,
                 "write x, X and Y in CSDP's solution layout to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return cli::report(kTool, cli::sdp_exit_codes, "bad_input", std::string(e.what()) + " (see --help)",
                       cli::has_flag(argc, argv, "--json"));
  }
  auto fail = [&](std::string_view status, const std::string& message) {
    return cli::report(kTool, cli::sdp_exit_codes, status, message, json);
  };

  coevo::sdp::Settings settings;
  settings.eps_feas = settings.eps_gap = settings.eps_infeas = tol;
  settings.max_iter = max_iter;
  if (app.count("--time-limit") > 0) {
    if (!(time_limit > 0.0) || !std::isfinite(time_limit))
      return fail("bad_input", "--time-limit: expected a finite number of seconds > 0, found " + std::to_string(time_limit));
    settings.time_limit_s = time_limit;
  }
  settings.facial_reduction =
      facial_reduction == "off" ? coevo::sdp::FacialReduction::Off : coevo::sdp::FacialReduction::Auto;
  settings.hsd_on_failure = !no_self_dual;
  settings.verbose = !quiet && !json;
  settings.log = &std::cout;
  if (auto bad = settings.validate()) return fail("bad_input", "invalid option: " + *bad);

  coevo::sdp::Problem problem;
  coevo::sdp::Result r;
  try {
    cli::check_input_file(file, "FILE");
    problem = coevo::sdp::read_sdpa(file);
    r = coevo::sdp::solve(problem, settings);
  } catch (const coevo::invalid_input& e) {
    return fail("bad_input", e.what());
  } catch (const std::exception& e) {
    return fail("internal_error", std::string("internal error: ") + e.what());
  }

  if (!solution_out.empty()) {
    std::ofstream out(solution_out);
    if (!out) return fail("io_error", "--write-solution: cannot write '" + solution_out + "': " + std::strerror(errno));
    const auto& xs = r.status == coevo::Status::DualInfeasible ? r.certificate_x : r.x;
    const auto& Ys = r.status == coevo::Status::PrimalInfeasible ? r.certificate_Y : r.Y;
    coevo::sdp::write_solution(problem, xs, r.X, Ys, out);
    out.flush();
    if (!out) return fail("io_error", "--write-solution: writing '" + solution_out + "' failed");
  }

  const double time_s = r.info.setup_time_s + r.info.solve_time_s;
  if (json) {
    nlohmann::json j;
    j["status"] = status_word(r.status);
    j["detail"] = std::string(coevo::to_string(r.status));
    j["message"] = r.message;
    j["primal_objective"] = r.info.primal_objective;
    j["dual_objective"] = r.info.dual_objective;
    j["iterations"] = r.info.iterations;  // the library's total over every run (restarts included)
    j["time_s"] = time_s;
    j["rel_gap"] = r.info.rel_gap;
    j["primal_infeasibility"] = r.info.primal_infeasibility;
    j["dual_infeasibility"] = r.info.dual_infeasibility;
    if (r.facial_reduction.reductions > 0) {  // (library: sdp::FacialReductionRecord)
      const auto& fr = r.facial_reduction;
      j["facial_reduction"] = {{"reductions", fr.reductions},
                               {"original_dims", fr.original_dims},
                               {"face_dims", fr.face_dims},
                               {"constraints_kept", fr.constraints_kept},
                               {"certificate_lambda_min", fr.certificate_lambda_min},
                               {"certificate_c_dot_y", fr.certificate_c_dot_y},
                               {"face_residual_bound", fr.face_residual_bound},
                               {"implied_residual", fr.implied_residual},
                               {"reduced_primal_cone_violation", fr.reduced_primal_cone_violation},
                               {"x", fr.x_lifted ? "lifted along the exposing vectors: X >= 0 (within the tolerance)"
                                                      : "solves the reduced (P): V'XV >= 0 on the face, X itself is not >= 0"}};
    }
    j["m"] = problem.num_variables();
    j["blocks"] = problem.num_blocks();
    std::cout << cli::dump(j) << "\n";
  } else {
    // the message can be long (restarts): printed on its own, the fixed-format numbers after it
    std::cout << "status: " << status_word(r.status) << " (" << coevo::to_string(r.status) << ")\n"
              << cli::escape_bytes(r.message) << "\n";
    char buf[384];
    std::snprintf(buf, sizeof buf,
                  "primal objective c^T x   = %.10e\n"
                  "dual objective <F_0, Y>  = %.10e\nrelative gap %.2e, primal infeasibility %.2e, "
                  "dual infeasibility %.2e\niterations %d, time %.3f s\n",
                  r.info.primal_objective, r.info.dual_objective, r.info.rel_gap, r.info.primal_infeasibility,
                  r.info.dual_infeasibility, r.info.iterations, time_s);
    std::cout << buf;
  }
  return cli::exit_code_of(cli::sdp_exit_codes, status_word(r.status));
}
