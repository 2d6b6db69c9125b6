// coevo-sdp: solve an SDPA sparse (.dat-s) file with coevo's interior-point SDP solver.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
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

/// A lower estimate of the bytes the solver takes for `p`: per dense block of size n 16 n x n
/// matrices (X, Y, their inverses and factors, the directions, the residuals), 20 scalars per LP
/// entry, the Schur matrix and its factor (3 m^2), and 64 bytes per stored entry (the copies of
/// the F_i). Measured peak RSS: 1.1x the estimate on one 10^6 LP block, 1.1x on one dense block of
/// size 1500 (m = 1). In doubles, so that no product of the sizes overflows.
double sdp_memory_bytes(const coevo::sdp::Problem& p) {
  double dense = 0.0, diagonal = 0.0, entries = 0.0;
  for (const auto& b : p.blocks)
    (b.kind == coevo::sdp::BlockKind::Dense ? dense : diagonal) +=
        b.kind == coevo::sdp::BlockKind::Dense ? static_cast<double>(b.size) * static_cast<double>(b.size)
                                               : static_cast<double>(b.size);
  for (const auto& Fi : p.F) entries += static_cast<double>(Fi.size());
  const double m = static_cast<double>(p.num_variables());
  return 8.0 * (16.0 * dense + 20.0 * diagonal + 3.0 * m * m) + 64.0 * entries;
}

/// When a run ends without an answer on data whose nonzero magnitudes span more than
/// kSpreadNote, a note naming the two extremes (docs/sdp.md, "Extreme data").
constexpr double kSpreadNote = 1e12;
std::string spread_note(const coevo::sdp::Problem& p, coevo::Status s) {
  using coevo::Status;
  if (s == Status::Solved || s == Status::PrimalInfeasible || s == Status::DualInfeasible) return {};
  const auto range = coevo::sdp::magnitude_range(p);
  if (!(range.spread() > kSpreadNote)) return {};
  char buf[160];
  std::snprintf(buf, sizeof buf, " (note: the nonzero data span a factor %.1e, from %.3g at %s to %.3g at ", range.spread(),
                range.largest, range.largest_at.c_str(), range.smallest);
  return std::string(buf) + range.smallest_at +
         "; double-precision iterations resolve about 1e16: rescale rows and columns of the blocks, constraints "
         "or the objective so that the magnitudes are comparable, see docs/sdp.md \"Extreme data\")";
}

/// --check-solution: the pair (x, X, Y) of a solution file in CSDP's layout (coevo-sdp
/// --write-solution, `csdp FILE SOL`) checked on the data of `file` by the check coevo classes its
/// own answers with (sdp::check_solution, sdp::tolerance_merit), no solve: "optimal" when every
/// checked error is within its tolerance, "reduced_accuracy" within reduced_factor times, else
/// "not_solved". Used to class another solver's answer as coevo's are classed (docs/sdp.md).
int check_solution_file(const coevo::sdp::Problem& p, const std::string& file, const std::string& sol_path,
                        const coevo::sdp::Settings& st, bool json) {
  const coevo::sdp::SolutionFile sol = coevo::sdp::read_solution(p, sol_path);
  // (a file without X, e.g. x and Y only: X is recomputed from x and no slack residual is measured)
  const coevo::sdp::SolutionCheck chk = coevo::sdp::check_solution(p, sol.x, sol.Y, sol.has_X ? &sol.X : nullptr);
  const double merit = coevo::sdp::tolerance_merit(chk, st.eps_feas, st.eps_gap);
  const std::string_view status = merit <= 1.0 ? "optimal" : merit <= st.reduced_factor ? "reduced_accuracy" : "not_solved";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                " (no solve): worst error %.2g x the tolerances "
                "(relative gap %.2e, primal cone violation %.2e, slack residual %.2e, dual cone violation %.2e, "
                "dual equations %.2e; --tol %g, reduced accuracy up to %g x%s)",
                merit, chk.rel_gap, chk.primal_cone_violation, chk.slack_residual, chk.dual_cone_violation,
                chk.dual_equation_residual, st.eps_gap, st.reduced_factor,
                sol.has_X ? "" : "; the file has no X: X recomputed from x");
  const std::string message = "the pair of '" + sol_path + "' checked on the data of '" + file + "'" + buf;
  if (json) {
    nlohmann::json j;
    j["status"] = status;
    j["message"] = message;
    j["merit"] = merit;
    j["primal_objective"] = chk.primal_objective;
    j["dual_objective"] = chk.dual_objective;
    j["rel_gap"] = chk.rel_gap;
    j["primal_cone_violation"] = chk.primal_cone_violation;
    j["slack_residual"] = chk.slack_residual;
    j["dual_cone_violation"] = chk.dual_cone_violation;
    j["dual_equation_residual"] = chk.dual_equation_residual;
    j["min_lambda_X"] = chk.min_lambda_X;
    j["min_lambda_Y"] = chk.min_lambda_Y;
    j["m"] = p.num_variables();
    j["blocks"] = p.num_blocks();
    std::cout << cli::dump(j) << "\n";
  } else {
    std::cout << "status: " << status << "\n" << cli::escape_bytes(message) << "\n";
    std::snprintf(buf, sizeof buf, "primal objective c^T x   = %.10e\ndual objective <F_0, Y>  = %.10e\n",
                  chk.primal_objective, chk.dual_objective);
    std::cout << buf;
  }
  return cli::exit_code_of(cli::sdp_exit_codes, status);
}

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
  app.add_option("--tol", tol, "relative gap, feasibility and certificate tolerance in (0, 1) (default 1e-8)");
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
  std::string max_memory;
  app.add_option("--max-memory", max_memory,
                 "refuse a problem whose estimated memory exceeds this (e.g. 8G, 512M; default: "
                 "$COEVO_MAX_MEMORY, else the machine's physical memory)");
  auto* write_opt = app.add_option("--write-solution", solution_out,
                                    "write x, X and Y in CSDP's solution layout to this file");
  std::string check_path;
  app.add_option("--check-solution", check_path,
                 "do not solve: check the pair (x, X, Y) of this file in CSDP's solution layout (--write-solution's,\n"
                 "or CSDP's own) on FILE's data with coevo's independent check at --tol, and class it")
      ->excludes(write_opt);
  try {
    cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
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

  // a relative tolerance >= 1 accepts every pair (the relative gap is <= 1 by its definition);
  // tol <= 0 is refused by Settings::validate below
  if (tol >= 1.0)
    return fail("bad_input", "--tol: expected a relative tolerance in (0, 1), found " + cli::format_number(tol));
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
  double memory_limit = 0.0;
  try {
    memory_limit = cli::memory_limit(max_memory);
  } catch (const coevo::invalid_input& e) {
    return fail("bad_input", e.what());
  }
  try {
    cli::check_input_file(file, "FILE");
    std::error_code ec;
    if (!solution_out.empty() && std::filesystem::equivalent(file, solution_out, ec))
      throw coevo::invalid_input("--write-solution '" + solution_out + "' is the input FILE: it would be overwritten");
    problem = coevo::sdp::read_sdpa(file);
    // sizes are checked against the memory limit before the solver allocates (the reader holds only
    // the entries present in the file)
    cli::check_memory(sdp_memory_bytes(problem), memory_limit,
                      "the SDP of '" + file + "' (m = " + std::to_string(problem.num_variables()) + ", " +
                          std::to_string(problem.num_blocks()) + " blocks, largest " +
                          std::to_string(std::max_element(problem.blocks.begin(), problem.blocks.end(),
                                                          [](const auto& a, const auto& b) { return a.size < b.size; })
                                             ->size) +
                          ")");
    if (!check_path.empty()) {
      cli::check_input_file(check_path, "--check-solution");
      return check_solution_file(problem, file, check_path, settings, json);
    }
    r = coevo::sdp::solve(problem, settings);
    r.message += spread_note(problem, r.status);
  } catch (const coevo::invalid_input& e) {
    return fail("bad_input", e.what());
  } catch (const std::bad_alloc&) {  // above what the machine has now, below the estimate's limit
    char gib[32];
    std::snprintf(gib, sizeof gib, "%.3g", sdp_memory_bytes(problem) / (1024.0 * 1024.0 * 1024.0));
    return fail("bad_input", "out of memory (std::bad_alloc) while reading or solving '" + file + "' (estimated " + gib +
                                 " GiB before solving): the problem is too large for the memory available");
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
