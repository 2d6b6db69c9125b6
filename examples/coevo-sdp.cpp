// coevo-sdp: solve an SDPA sparse (.dat-s) file with coevo's interior-point SDP solver.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"

namespace {

constexpr int kExitBadInput = 10;
constexpr int kExitInternal = 11;

int exit_code(coevo::Status s) {
  switch (s) {
    case coevo::Status::Solved: return 0;
    case coevo::Status::PrimalInfeasible: return 2;
    case coevo::Status::DualInfeasible: return 3;
    case coevo::Status::MaxIterations: return 4;
    case coevo::Status::TimeLimit: return 5;
    default: return 6;  // numerical_error (also stalled / reduced accuracy only)
  }
}

double json_number(double v) { return v; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "coevo-sdp: primal-dual interior-point SDP solver (HKM direction, Mehrotra\n"
      "predictor-corrector) for SDPA sparse files.\n\n"
      "Sign convention (SDPA, the same as the SDPLIB table in shared/sdplib):\n"
      "  (P) min c^T x      s.t.  X = sum_i x_i F_i - F_0 >= 0\n"
      "  (D) max <F_0, Y>   s.t.  <F_i, Y> = c_i,  Y >= 0\n"
      "primal_objective = c^T x, dual_objective = <F_0, Y>; 'primal/dual infeasible' refer to\n"
      "(P)/(D).\n\n"
      "Exit codes: 0 optimal, 2 primal_infeasible, 3 dual_infeasible, 4 max_iterations,\n"
      "5 time_limit, 6 numerical_error (includes 'only reduced accuracy reached'), 10 bad input,\n"
      "11 internal error."};
  std::string file, solution_out;
  double tol = 1e-8;
  int max_iter = 100;
  double time_limit = 0.0;
  bool quiet = false, json = false;
  app.add_option("FILE", file, "problem in SDPA sparse format (.dat-s)")->required();
  app.add_option("--tol", tol, "relative gap, feasibility and certificate tolerance (default 1e-8)");
  app.add_option("--max-iter", max_iter, "iteration limit (default 100)");
  app.add_option("--time-limit", time_limit, "wall-clock limit in seconds (default none)");
  app.add_flag("--quiet", quiet, "no iteration log");
  app.add_flag("--json", json, "print exactly one JSON object on stdout (implies --quiet)");
  app.add_option("--write-solution", solution_out,
                 "write x, X and Y in CSDP's solution layout to this file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "coevo-sdp: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }

  coevo::sdp::Settings settings;
  settings.eps_feas = settings.eps_gap = settings.eps_infeas = tol;
  settings.max_iter = max_iter;
  if (time_limit > 0.0) settings.time_limit_s = time_limit;
  settings.verbose = !quiet && !json;
  settings.log = &std::cout;
  if (auto bad = settings.validate()) {
    std::cerr << "coevo-sdp: invalid option: " << *bad << "\n";
    return kExitBadInput;
  }

  coevo::sdp::Problem problem;
  coevo::sdp::Result r;
  try {
    problem = coevo::sdp::read_sdpa(file);
    r = coevo::sdp::solve(problem, settings);
  } catch (const coevo::invalid_input& e) {
    if (json) {
      nlohmann::json j;
      j["status"] = "bad_input";
      j["message"] = e.what();
      std::cout << j.dump() << "\n";
    } else {
      std::cerr << "coevo-sdp: " << e.what() << "\n";
    }
    return kExitBadInput;
  } catch (const std::exception& e) {
    if (json) {
      nlohmann::json j;
      j["status"] = "internal_error";
      j["message"] = e.what();
      std::cout << j.dump() << "\n";
    } else {
      std::cerr << "coevo-sdp: internal error: " << e.what() << "\n";
    }
    return kExitInternal;
  }

  if (!solution_out.empty()) {
    std::ofstream out(solution_out);
    if (!out) {
      std::cerr << "coevo-sdp: cannot write '" << solution_out << "'\n";
      return kExitBadInput;
    }
    const auto& xs = r.status == coevo::Status::DualInfeasible ? r.certificate_x : r.x;
    const auto& Ys = r.status == coevo::Status::PrimalInfeasible ? r.certificate_Y : r.Y;
    coevo::sdp::write_solution(problem, xs, r.X, Ys, out);
  }

  const double time_s = r.info.setup_time_s + r.info.solve_time_s;
  if (json) {
    nlohmann::json j;
    j["status"] = coevo::sdp::status_code(r.status);
    j["detail"] = std::string(coevo::to_string(r.status));
    j["message"] = r.message;
    j["primal_objective"] = json_number(r.info.primal_objective);
    j["dual_objective"] = json_number(r.info.dual_objective);
    j["iterations"] = r.info.iterations;
    j["time_s"] = time_s;
    j["rel_gap"] = r.info.rel_gap;
    j["primal_infeasibility"] = r.info.primal_infeasibility;
    j["dual_infeasibility"] = r.info.dual_infeasibility;
    j["m"] = problem.num_variables();
    j["blocks"] = problem.num_blocks();
    std::cout << j.dump() << "\n";
  } else {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "status: %s (%s)\n%s\nprimal objective c^T x   = %.10e\n"
                  "dual objective <F_0, Y>  = %.10e\nrelative gap %.2e, primal infeasibility %.2e, "
                  "dual infeasibility %.2e\niterations %d, time %.3f s\n",
                  coevo::sdp::status_code(r.status), std::string(coevo::to_string(r.status)).c_str(),
                  r.message.c_str(), r.info.primal_objective, r.info.dual_objective, r.info.rel_gap,
                  r.info.primal_infeasibility, r.info.dual_infeasibility, r.info.iterations, time_s);
    std::cout << buf;
  }
  return exit_code(r.status);
}
