// coevo-gne: the variational GNE of a problem in the gnep-anchor/1 JSON format.
//   coevo-gne FILE.json [--solver NAME] [--tol T] [--max-iter K] [--json]
// Solvers: solodov-tseng (default), extragradient, pfb. Classes jointly_convex_gnep, nep and vi
// are solved; gnep_player_convex has no variational reformulation and is reported as
// not_applicable. Exit codes: cli::gne_exit_codes (examples/cli_common.hpp), printed by --help.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string_view>
#include <utility>

#include "cli_common.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/gne/best_response.hpp"
#include "coevo/gne/file_game.hpp"
#include "coevo/gne/solve.hpp"
#include "coevo/gne/standing.hpp"

namespace {

namespace cli = coevo::cli;
constexpr std::string_view kTool = "coevo-gne";

std::string status_word(coevo::Status s) { return std::string(cli::gne_status(s)); }

std::vector<double> to_std(const coevo::Vec& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Computes the variational generalized Nash equilibrium of a gnep-anchor/1 problem file."};
  std::string file, solver_name = "solodov-tseng";
  double tol = 1e-10;
  int max_iter = 100000;
  double step = 0.0, dual_step = 0.0;
  bool as_json = false, verbose = false;
  app.add_option("FILE", file, "problem file (gnep-anchor/1 JSON)")->required();
  app.add_option("--solver", solver_name, "solodov-tseng | extragradient | pfb");
  app.add_option("--tol", tol, "stop when the natural residual ||x - P_K(x - F(x))||_2 <= T");
  app.add_option("--max-iter", max_iter, "iteration limit");
  app.add_option("--step", step,
                 "explicit primal step, > 0 (gne::Settings::step; default: from the game's constants, "
                 "needed when they cannot be estimated, e.g. pfb on a constant F)");
  app.add_option("--dual-step", dual_step, "explicit pfb dual step, > 0 (gne::Settings::dual_step)");
  app.add_flag("--json", as_json, "print one JSON object");
  app.add_flag("--verbose", verbose, "print the solver's progress");
  app.footer(cli::exit_code_footer(cli::gne_exit_codes));
  try {
    cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return cli::report(kTool, cli::gne_exit_codes, "bad_input", std::string(e.what()) + " (see --help)",
                       cli::has_flag(argc, argv, "--json"));
  }

  nlohmann::json out{{"file", file}, {"solver", solver_name}};
  // every exit goes through emit: the exit code is the status's row of cli::gne_exit_codes
  auto emit = [&]() {
    const int code = cli::exit_code_of(cli::gne_exit_codes, out.value("status", "internal_error"));
    if (as_json) {
      std::cout << cli::dump(out) << "\n";
    } else {
      std::cout << "status: " << out.value("status", "") << "\n" << cli::escape_bytes(out.value("message", "")) << "\n";
      if (out.contains("x")) {
        std::cout << std::setprecision(15) << "x = [";
        bool first = true;
        for (double v : out["x"]) std::cout << (first ? "" : ", ") << v, first = false;
        std::cout << "]\nshared multipliers = [";
        first = true;
        for (double v : out["multipliers"]) std::cout << (first ? "" : ", ") << v, first = false;
        std::cout << "]\nnatural residual " << out.value("natural_residual", 0.0) << ", iterations "
                  << out.value("iterations", 0) << ", time " << out.value("time_s", 0.0) << " s\n";
        if (out.contains("best_response_max_decrease"))
          std::cout << "largest cost decrease by a unilateral deviation: " << out.value("best_response_max_decrease", 0.0) << "\n";
      }
    }
    return code;
  };
  const auto method = coevo::gne::method_from_string(solver_name);
  if (!method) {
    out["status"] = "bad_input";
    out["message"] = "--solver: expected solodov-tseng, extragradient or pfb, found '" + solver_name + "'";
    return emit();
  }
  for (const auto& [flag, value] : {std::pair{"--step", step}, std::pair{"--dual-step", dual_step}})
    if (app.count(flag) > 0 && !(value > 0 && std::isfinite(value))) {
      out["status"] = "bad_input";
      out["message"] = std::string(flag) + ": expected a finite number > 0, found " + std::to_string(value);
      return emit();
    }
  out["solver"] = std::string(coevo::gne::to_string(*method));
  try {
    cli::check_input_file(file, "FILE");
    coevo::gne::FileProblem prob = coevo::gne::read_gnep_file(file);
    out["id"] = prob.id;
    out["class"] = coevo::gne::to_string(prob.problem_class);
    if (!prob.variational_reformulation()) {
      out["status"] = "not_applicable";
      out["message"] =
          "class gnep_player_convex: the coupling constraints differ across players, so the problem has no "
          "variational (VI) reformulation; coevo-gne computes variational GNEs only";
      return emit();
    }
    coevo::gne::Settings s;
    s.eps_abs = tol;
    s.max_iter = max_iter;
    s.step = step;
    s.dual_step = dual_step;
    s.verbose = verbose;
    const coevo::gne::FileGame& game = *prob.game;
    if (*method == coevo::gne::Method::ForwardBackward && !game.is_affine()) {
      // local constants at the Solodov-Tseng-free start: P_Y(1); documented in docs/gne.md
      out["note"] = "F is not affine: pFB steps use eta, ell estimated at the starting point";
    }
    // start: P_Y(1) (inside the domain of every F in ../shared/gnep; 0 is not, for Cournot games)
    // paper standing:basic (ii): report a feasible set without a Slater point (the solvers report
    // an empty one as "infeasible")
    const auto fs = coevo::gne::check_feasible_set(game, coevo::Vec());
    if (fs.verdict == coevo::gne::FeasibleSetCheck::Verdict::NoInterior) out["standing_basic"] = fs.message;
    coevo::Vec y0(game.dimension());
    game.local_set().project(coevo::Vec::Ones(game.dimension()), y0);
    const coevo::gne::Result r = coevo::gne::solve(game, coevo::Vec(), *method, s, y0);
    out["status"] = status_word(r.status);
    out["message"] = r.message;
    out["x"] = to_std(r.y);
    out["multipliers"] = to_std(r.multipliers);
    out["multipliers_eq"] = to_std(r.multipliers_eq);
    out["natural_residual"] = r.info.natural_residual;
    out["kkt_residual"] = r.info.kkt_residual;
    out["iterations"] = r.info.iterations;
    out["time_s"] = r.info.time_s;
    if (r.status == coevo::Status::PrimalInfeasible) out["infeasible_constraints"] = r.infeasible_constraints;
    if (game.has_costs() && coevo::is_usable(r.status)) {
      const auto br = coevo::gne::best_response_check(game, r.y, coevo::Vec());
      if (coevo::is_usable(br.status)) {
        out["best_response_max_decrease"] = br.max_decrease;
        out["best_response_max_relative_decrease"] = br.max_relative_decrease;
      }
    }
    return emit();
  } catch (const coevo::invalid_input& e) {
    out["status"] = "bad_input";
    out["message"] = e.what();
    return emit();
  } catch (const std::exception& e) {
    out["status"] = "internal_error";
    out["message"] = std::string("internal error: ") + e.what();
    return emit();
  }
}
