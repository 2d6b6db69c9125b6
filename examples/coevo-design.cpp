// coevo-design: the light-touch design of any co-evolution problem (a coevo-problem/1 file,
// docs/problem-format.md), the general counterpart of coevo-market. For each method (exact KYP,
// full SDP eq:LMI_test, Algorithm alg:bisection) it certifies, at the smallest rate rho of the grid
// 0.01, 0.02, ... (from the spectral radius of A) where a gain omega >= 0.01 is certified, the
// largest certified omega; simulates Algorithm alg:two_layer at the chosen omega from x0; checks
// that the observed rate does not exceed the certified rho; and checks Definition def:e_GNEP.
//
//   coevo-design examples/problems/thermal_network.json
//   coevo-design FILE --methods exact,full --json
//   coevo-design FILE --out run/           # CSV, plots.gp, PNG plots (trajectory, frontier)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "gain_methods.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/light_touch.hpp"
#include "coevo/problem/problem.hpp"

namespace {

namespace fs = std::filesystem;
namespace cert = coevo::certificate;
namespace co = coevo::coevolution;
namespace gne = coevo::gne;
namespace pr = coevo::problem;
namespace cli = coevo::cli;
using coevo::Index;
using coevo::Vec;
using json = nlohmann::json;

constexpr std::string_view kTool = "coevo-design";
constexpr double kRhoStep = 0.01;   // the rho grid of Algorithm alg:bisection (paper: varsigma)
constexpr double kOmegaMin = 0.01;  // the smallest omega that counts as a design (paper: epsilon)

struct Options {
  std::string file, methods = "exact,full,alg2", out, max_memory;
  double omega = -1.0, rho = -1.0, tol = 1e-10;
  int max_steps = 1000;
  bool json_out = false, no_simulate = false, quiet = false, no_plots = false;
};

/// One method's answer: the largest certified omega at rho (found = omega > 0 verified).
struct MethodDesign {
  std::string method;
  std::string status = "ok";  ///< "ok", "no_design" or "not_applicable"
  std::string message;
  double rho = std::numeric_limits<double>::quiet_NaN();
  double omega = 0.0;
  bool found = false;
  bool verified = false;
  json extra = json::object();
  coevo::Mat X;  ///< the Lyapunov matrix of eq:LMI_test at (omega, rho), when the method returns one
  double time_s = 0.0;
};

/// The rate of a run in the certificate's own norm ||e||_X = sqrt(e' X e), e_k = x_k - x*: the
/// largest ratio ||e_{k+1}||_X / ||e_k||_X over the steps with ||e_{k+1}|| >= floor. eq:LMI_test
/// at (omega, rho) says exactly that this ratio is < rho at every step (Theorem th:stability), so
/// it must never exceed rho. (A least-squares fit of log ||e_k|| in the Euclidean norm may exceed
/// rho during a transient: that bound carries the factor sqrt(cond X).)
struct LyapunovRate {
  double max_ratio = std::numeric_limits<double>::quiet_NaN();
  int worst_step = -1;
  int steps = 0;
  double tail_ratio = std::numeric_limits<double>::quiet_NaN();  ///< Euclidean e_{k+1}/e_k, last step above floor
};

LyapunovRate lyapunov_rate(const co::Result& sim, const coevo::Mat& X, double floor_abs) {
  LyapunovRate r;
  if (sim.trajectory.size() < 2) return r;
  const Vec xref = sim.equilibrium.done ? sim.equilibrium.x_star : sim.x_final;
  const coevo::Mat Xs = 0.5 * (X + X.transpose());
  const double e0 = (sim.trajectory.front().x - xref).norm();
  const double floor = std::max(floor_abs, 1e-12 * e0);
  for (std::size_t k = 0; k + 1 < sim.trajectory.size(); ++k) {
    const Vec a = sim.trajectory[k].x - xref, b = sim.trajectory[k + 1].x - xref;
    if (b.norm() < floor || a.size() == 0) break;
    r.tail_ratio = b.norm() / a.norm();
    if (X.size() == 0) continue;
    const double ratio = std::sqrt(b.dot(Xs * b) / a.dot(Xs * a));
    ++r.steps;
    if (!(ratio <= r.max_ratio)) {
      r.max_ratio = ratio;
      r.worst_step = static_cast<int>(k);
    }
  }
  return r;
}

struct FrontierRow {
  std::string method;
  double rho, omega;
  bool verified;
};

std::vector<std::string> split(const std::string& s) { return cli::split_list(s, "--methods"); }

/// rho grid: ceil(sr / step) step, ..., 1 (no rho <= sr can be certified).
std::vector<double> rho_grid(double spectral_radius) {
  std::vector<double> g;
  const int k0 = std::max(1, static_cast<int>(std::floor(spectral_radius / kRhoStep)) + 1);
  for (int k = k0; k <= 100; ++k) g.push_back(k * kRhoStep);
  return g;
}

using cli::open_output;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The exact (KYP) design: omega*(rho) from the frequency condition on the rho grid, the first
/// grid rho with omega* >= kOmegaMin, and there the certificate of ExactDesigner::solve.
MethodDesign design_exact(cert::ExactDesigner& d, const std::vector<double>& grid, double given,
                          std::vector<FrontierRow>* frontier) {
  MethodDesign m;
  m.method = "exact";
  coevo::Timer t;
  const bool rho = given > 0;  // a given rho (else: the grid design)
  double r = rho ? given : std::numeric_limits<double>::quiet_NaN();
  if (!rho || frontier) {
    const auto f = d.frontier(grid);
    for (const auto& p : f.points) {
      if (frontier) frontier->push_back({"exact", p.rho, p.omega, false});
      if (!rho && std::isnan(r) && p.omega >= kOmegaMin) r = p.rho;
    }
  }
  if (std::isnan(r)) {
    m.status = "no_design";
    m.message = "no rho < 1 on the grid certifies omega >= 0.01";
    m.time_s = t.seconds();
    return m;
  }
  const auto res = d.solve(r);
  m.rho = r;
  m.omega = res.omega_certified;
  m.verified = res.verified;
  m.found = res.verified && res.omega_certified > 0;
  m.message = res.message;
  if (!m.found) m.status = "no_design";
  if (res.backing == cert::Backing::RiccatiLmi) m.X = res.X;
  m.extra = {{"omega_star", res.omega}, {"h", num(res.h)}, {"backing", cert::to_string(res.backing)},
             {"h_method", cert::to_string(res.h_eval.method)}};
  m.time_s = t.seconds();
  return m;
}

/// The full SDP design (eq:LMI_test): at the chosen rho the largest verified omega by plain
/// bisection on eq:LMI_test (Search::Bisection: no KYP guide, so that it is independent of the
/// exact method). The rho is the first grid rho where the guided search certifies omega >= 0.01.
MethodDesign design_full(const cert::LightTouchProblem& lt, const std::vector<double>& grid,
                         double given, std::vector<FrontierRow>* frontier) {
  MethodDesign m;
  m.method = "full";
  coevo::Timer t;
  const bool rho = given > 0;  // a given rho (else: the grid design)
  double r = rho ? given : std::numeric_limits<double>::quiet_NaN();
  int solves = 0;
  if (frontier) {
    for (const auto& p : cert::frontier(lt, grid, {}, 1e-6, cert::Search::Exact)) {
      frontier->push_back({"full", p.rho, p.omega, p.certified});
      solves += p.lmi_solves;
      if (!rho && std::isnan(r) && p.certified && p.omega >= kOmegaMin) r = p.rho;
    }
  } else if (!rho) {
    // feasibility is increasing in rho: the first grid rho with omega >= 0.01 (certificate/search.hpp)
    auto lmi = [&](double w, double rr) {
      ++solves;
      return cert::certify_light_touch(lt, w, rr).verified;
    };
    if (const auto k = cert::search::first_certified_rho(lmi, kOmegaMin, grid)) r = grid[*k];
  }
  if (std::isnan(r)) {
    m.status = "no_design";
    m.message = "no rho < 1 on the grid certifies omega >= 0.01";
    m.time_s = t.seconds();
    return m;
  }
  const auto w = cert::largest_omega(lt, r, {}, 1e-7, cert::Search::Bisection);
  solves += w.lmi_solves;
  m.rho = r;
  m.omega = w.omega;
  m.found = w.certified;
  m.verified = w.certified && w.certificate.verified;
  m.message = w.certified ? w.certificate.message : "eq:LMI_test not verified at any omega > 0";
  if (!m.found) m.status = "no_design";
  if (m.verified) m.X = w.certificate.X;
  m.extra = {{"lmi_solves", solves}, {"margin", w.certified ? num(w.certificate.margin) : json(nullptr)}};
  m.time_s = t.seconds();
  return m;
}

/// Algorithm alg:bisection (epsilon = varsigma = 0.01): its grid answer (grid_rho, grid_omega)
/// exactly, found by improved_search in O(log) eq:LMI_test solves, and omega refined at that rho.
MethodDesign design_alg2(const cert::LightTouchProblem& lt, double given) {
  MethodDesign m;
  m.method = "alg2";
  coevo::Timer t;
  if (given > 0) {
    const auto w = cert::largest_omega(lt, given);
    m.rho = given;
    m.omega = w.omega;
    m.found = w.certified;
    m.verified = w.certified && w.certificate.verified;
    if (m.verified) m.X = w.certificate.X;
    m.extra = {{"lmi_solves", w.lmi_solves}, {"note", "--rho given: largest omega at rho, no grid search"}};
  } else {
    const auto a = cert::improved_search(lt, kOmegaMin, kRhoStep);
    m.rho = a.grid_rho;
    m.omega = a.grid_omega;  // Algorithm 2's answer as printed
    m.found = a.certified;
    m.verified = a.certified && a.certificate.verified;
    m.extra = {{"omega_refined", a.omega}, {"lmi_solves", a.lmi_solves}};
  }
  if (!m.found) {
    m.status = "no_design";
    m.message = "Algorithm 2 found no certified (omega, rho)";
  }
  m.time_s = t.seconds();
  return m;
}

void write_outputs(const fs::path& dir, const co::Result* sim, double certified_rho, const std::string& certified_by,
                   const std::vector<FrontierRow>& front, bool render, bool quiet) {
  std::string plots;
  if (sim && !sim->trajectory.empty()) {
    const Vec xref = sim->equilibrium.done ? sim->equilibrium.x_star : sim->x_final;
    const double e0 = (sim->trajectory.front().x - xref).norm();
    {
      std::ofstream f = open_output(dir / "trajectory.csv");
      f << std::setprecision(17) << "k,distance,certified_bound,gne_iterations,gne_residual\n";
      for (const auto& r : sim->trajectory) {
        if (r.x.size() == 0) continue;
        f << r.k << "," << (r.x - xref).norm() << ","
          << (std::isfinite(certified_rho) ? e0 * std::pow(certified_rho, r.k) : std::nan("")) << ","
          << r.gne_iterations << "," << r.gne_residual << "\n";
      }
    }
    std::ostringstream p;
    p << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
      << "set terminal pngcairo size 900,600 noenhanced\n"
      << "# ||x_k - x*|| of Algorithm alg:two_layer against the certified rho^k\n"
      << "set output 'trajectory.png'\nset logscale y\nset format y '%.0e'\nset key top right\n"
      << "set title 'distance to the co-evolutionary equilibrium'\nset xlabel 'k'\nset ylabel '||x_k - x*||'\n"
      << "plot 'trajectory.csv' using 1:2 with linespoints pt 7 ps 0.5 title '||x_k - x*||'";
    if (std::isfinite(certified_rho)) {
      std::string by = certified_by;  // a gnuplot string in single quotes: no quote inside
      std::erase(by, '\'');
      p << ", '' using 1:3 with lines dt 2 title '" << by << ": ||x_0 - x*|| rho^k, rho = " << certified_rho << "'";
    }
    p << "\nunset logscale y\nset format y '%g'\n";
    plots += p.str();
  }
  {
    std::ofstream f = open_output(dir / "frontier.csv");
    f << std::setprecision(17) << "method,rho,omega,verified\n";
    for (const auto& r : front) f << r.method << "," << r.rho << "," << r.omega << "," << (r.verified ? 1 : 0) << "\n";
  }
  if (!front.empty()) {
    std::vector<std::string> names;
    for (const auto& r : front)
      if (std::find(names.begin(), names.end(), r.method) == names.end()) names.push_back(r.method);
    std::ostringstream p;
    p << "# the (omega, rho) frontier: largest certified omega at each rho\n"
      << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
      << "set terminal pngcairo size 900,600 noenhanced\n"
      << "set output 'frontier.png'\nset key bottom right\nset title '(omega, rho) frontier'\n"
      << "set xlabel 'rho'\nset ylabel 'largest certified omega'\nset yrange [0:1.05]\nplot ";
    for (std::size_t k = 0; k < names.size(); ++k)
      p << (k ? ", " : "") << "'frontier.csv' using (strcol(1) eq '" << names[k] << "' ? $2 : NaN):3 with linespoints"
        << (k ? " dt 2" : "") << " title '" << names[k] << "'";
    p << "\n";
    plots += p.str();
  }
  cli::write_plot_script(dir, kTool, plots, render, quiet);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coevo-design: certified light-touch design and simulation of a co-evolution problem\n"
               "(a coevo-problem/1 file, docs/problem-format.md)."};
  Options o;
  app.add_option("FILE", o.file, "the problem file (coevo-problem/1)")->required();
  app.add_option("--methods", o.methods,
                 "design methods, comma separated: exact (KYP), full (SDP eq:LMI_test), alg2 (Algorithm 2), "
                 "reduced (not applicable to a general problem), " + std::string(gain_cli::kHelp) + ", or 'all' / 'none'")
      ->capture_default_str();
  app.add_option("--rho", o.rho, "design at this contraction rate only (largest certified omega at rho)");
  app.add_option("--omega", o.omega, "simulate with this omega in [0, 1] (default: the first design found)");
  app.add_flag("--no-simulate", o.no_simulate, "designs only");
  app.add_option("--tol", o.tol, "stop the simulation when ||x_{k+1} - x_k|| <= tol")->capture_default_str();
  app.add_option("--max-steps", o.max_steps, "maximum co-evolution steps")->capture_default_str();
  app.add_option("--out", o.out, "write CSV data, plots.gp and PNG plots (trajectory, frontier) into DIR");
  app.add_flag("--no-plots", o.no_plots, "with --out: do not run gnuplot (CSV and plots.gp are still written)");
  app.add_flag("--json", o.json_out, "print one JSON object on stdout");
  app.add_flag("--quiet", o.quiet, "no progress on stderr");
  app.add_option("--max-memory", o.max_memory,
                 "refuse a problem whose estimated memory exceeds this (e.g. 8G, 512M; default: "
                 "$COEVO_MAX_MEMORY, else the machine's physical memory)");
  app.footer(cli::exit_code_footer(cli::design_exit_codes));
  try {
    cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return cli::report(kTool, cli::design_exit_codes, "bad_input", std::string(e.what()) + " (see --help)",
                       cli::has_flag(argc, argv, "--json"));
  }
  try {
    if (app.count("--omega") > 0) coevo::validate::in_range(o.omega, 0.0, 1.0, "--omega");
    if (app.count("--rho") > 0 && !(o.rho > 0.0 && o.rho <= 1.0))
      coevo::validate::fail("--rho", "a value in (0, 1]", std::to_string(o.rho));
    if (o.max_steps < 1) coevo::validate::fail("--max-steps", "an integer >= 1", std::to_string(o.max_steps));
    if (!(o.tol > 0) || !std::isfinite(o.tol)) coevo::validate::fail("--tol", "a finite value > 0", std::to_string(o.tol));
    std::vector<std::string> methods, gain_methods;  // gain_methods: coevo/gain (gain_methods.hpp)
    if (o.methods == "all") {
      methods = {"exact", "full", "reduced", "alg2"};
    } else if (o.methods != "none") {
      for (const auto& name : split(o.methods)) {
        if (gain_cli::is_gain_method(name)) {
          gain_methods.push_back(name);
          continue;
        }
        if (name != "exact" && name != "full" && name != "reduced" && name != "alg2")
          throw coevo::invalid_input("--methods: unknown design method '" + name +
                                     "' (available: exact, full, reduced, alg2, per_agent, matrix)");
        methods.push_back(name);
      }
    }
    const double memory_limit = cli::memory_limit(o.max_memory);
    cli::check_input_file(o.file, "FILE");
    if (!o.out.empty()) cli::prepare_output_directory(o.out, "--out");
    coevo::Timer total;
    auto log = [&](const std::string& s) {
      if (!o.quiet) std::cerr << "[coevo-design] " << cli::escape_bytes(s) << "\n";
    };

    pr::ReadOptions ro;
    if (memory_limit > 0) ro.max_dense_entries = std::max<Index>(1, static_cast<Index>(memory_limit / 8.0 / 4.0));
    const pr::Problem pb = pr::read_problem(o.file, ro);  // parse_error is an invalid_input
    const pr::Properties props = pb.validate();
    const double n = static_cast<double>(pb.n()), p = static_cast<double>(pb.p());
    // dense A and Bbar of the designs (a few n x n copies) and the recorded trajectory
    cli::check_memory(8.0 * (6.0 * n * n + 4.0 * n * p) +
                          (o.no_simulate ? 0.0 : 8.0 * (o.max_steps + 1.0) * (n + p)),
                      memory_limit, "the design and simulation of '" + o.file + "'");
    {
      std::ostringstream os;
      os << "problem '" << pb.name << "': n = " << props.n << ", m = " << props.m << ", N = " << props.N
         << ", p = " << props.p << ", A " << (props.symmetric_A ? "symmetric" : "non-symmetric")
         << ", spectral radius " << props.spectral_radius << ", Kbar "
         << (props.kbar_identity ? "= I" : props.kbar_uniform ? "uniform" : "general");
      log(os.str());
    }
    const double given_rho = o.rho > 0 ? o.rho : 0.0;  // 0: design on the rho grid
    std::vector<MethodDesign> designs;
    std::vector<FrontierRow> front;
    std::optional<cert::LightTouchProblem> lt;
    if (!methods.empty()) {
      if (!props.design_ready) throw coevo::invalid_input(o.file + ": no design: " + props.message);
      lt = pr::to_light_touch(pb);  // throws invalid_input with the reason when no design covers it
    } else if (!o.no_simulate && props.design_ready) {
      try {  // --methods none: only to certify the simulated omega's rate, when some design covers it
        lt = pr::to_light_touch(pb);
      } catch (const coevo::invalid_input& e) {
        log(std::string("no certificate for the simulation: ") + e.what());
      }
    }
    const std::vector<double> grid = rho_grid(props.spectral_radius);
    std::vector<FrontierRow>* fr = o.out.empty() ? nullptr : &front;
    for (const auto& name : methods) {
      log("designing with method '" + name + "'");
      MethodDesign d;
      if (name == "exact") {
        cert::ExactDesigner ed;
        ed.setup(lt->A, lt->B, static_cast<int>(lt->N), lt->theta_hat, lt->eta);
        d = design_exact(ed, grid, given_rho, fr);
      } else if (name == "full") {
        d = design_full(*lt, grid, given_rho, fr);
      } else if (name == "alg2") {
        d = design_alg2(*lt, given_rho);
      } else {
        d.method = "reduced";
        d.status = "not_applicable";
        d.message = "not applicable: the reduced design (Theorem 3) needs A = alpha I - tau L and Kbar_i = I";
      }
      std::ostringstream os;
      os << "method '" << name << "': "
         << (d.found ? "omega = " + std::to_string(d.omega) + " at rho = " + std::to_string(d.rho) : d.status)
         << " [" << std::fixed << std::setprecision(2) << d.time_s << " s]";
      log(os.str());
      designs.push_back(std::move(d));
    }

    json gain_designs = json::array();
    for (const auto& name : gain_methods) {
      log("designing with method '" + name + "'");
      gain_designs.push_back(gain_cli::run(name, pb, {.rho = given_rho, .out = o.out, .plots = !o.no_plots,
                                                      .simulate = !o.no_simulate, .sdp = true, .log = log}));
    }

    // ---- the (omega, rho) pair to simulate and the rho that certifies it
    double omega = o.omega, certified_rho = std::numeric_limits<double>::quiet_NaN();
    std::string omega_from = "--omega", certified_by;
    coevo::Mat X;  // eq:LMI_test's Lyapunov matrix at (omega, certified_rho)
    if (omega < 0) {
      omega = 1.0;
      omega_from = "no design (omega = 1)";
      for (const auto& d : designs)
        if (d.found && d.verified) {
          omega = d.omega;
          certified_rho = d.rho;
          X = d.X;
          omega_from = certified_by = "design of '" + d.method + "'";
          break;
        }
    }
    if (std::isnan(certified_rho) && lt) {
      // --omega (or no design): the smallest rho eq:LMI_test certifies at this omega
      const auto s = cert::smallest_rho(*lt, omega);
      if (s.certified) {
        certified_rho = s.rho;
        certified_by = "smallest_rho at omega";
        X = s.certificate.X;
      }
    }
    if (X.size() == 0 && lt && std::isfinite(certified_rho) && !o.no_simulate) {
      const auto c = cert::certify_light_touch(*lt, omega, certified_rho);
      if (c.verified) X = c.X;
    }
    co::Result sim;
    bool simulated = false;
    if (!o.no_simulate) {
      log("simulating Algorithm 1 with omega = " + std::to_string(omega) + " (" + omega_from + ")");
      gne::Settings gs;
      gs.eps_abs = 1e-12;
      co::Settings cs;
      cs.eps = o.tol;
      cs.max_iter = o.max_steps;
      cs.callback = [&](const co::StepRecord& r) {
        if (!o.quiet && (r.k < 5 || r.k % 20 == 0)) {
          std::ostringstream os;
          os << "step " << std::setw(4) << r.k << "  ||x_{k+1} - x_k|| = " << std::scientific << std::setprecision(3)
             << r.step_norm << "  GNE: " << r.gne_iterations << " it";
          log(os.str());
        }
        return true;
      };
      sim = co::CoEvolution(pr::make_game(pb, omega), gne::SolodovTseng<gne::QuadraticGame>(gs), cs)
                .run(pb.initial_state());
      simulated = true;
    }
    // the observed rate must never exceed the certified rho (Theorem th:stability): measured in the
    // certificate's norm at every step; relative slack kRateSlack for the inexact GNE solves
    constexpr double kRateSlack = 1e-6;
    const bool covered = simulated && !sim.state_constraint_active && std::isfinite(certified_rho);
    const LyapunovRate lr = simulated ? lyapunov_rate(sim, X, 1e4 * o.tol) : LyapunovRate{};
    const bool rate_violation = covered && std::isfinite(lr.max_ratio) && lr.max_ratio > certified_rho * (1 + kRateSlack);
    if (rate_violation)
      std::cerr << "[coevo-design] ERROR: the observed rate " << lr.max_ratio << " (step " << lr.worst_step
                << ", in the certificate's norm) EXCEEDS the certified rho " << certified_rho << " (" << certified_by
                << "): a certificate is wrong, please report it\n";

    if (!o.out.empty()) {
      write_outputs(o.out, simulated ? &sim : nullptr, certified_rho, certified_by, front, !o.no_plots, o.quiet);
      log("wrote CSV, plots.gp" + std::string(o.no_plots ? "" : " and PNGs") + " into " + o.out);
    }
    json certs = json::array();
    for (const auto& d : designs)
      certs.push_back({{"method", d.method}, {"status", d.status}, {"found", d.found}, {"verified", d.verified},
                       {"omega", d.omega}, {"rho", num(d.rho)}, {"time_s", d.time_s}, {"message", d.message},
                       {"details", d.extra}});
    json j;
    j["problem"] = {{"file", o.file}, {"name", pb.name}, {"n", props.n}, {"m", props.m}, {"N", props.N},
                    {"p", props.p}, {"symmetric_A", props.symmetric_A}, {"spectral_radius_A", props.spectral_radius},
                    {"kbar_identity", props.kbar_identity}, {"kbar_uniform", props.kbar_uniform}};
    if (lt) j["problem"]["theta_hat"] = lt->theta_hat;
    j["designs"] = certs;
    j["gain_designs"] = gain_designs;
    if (simulated) {
      const auto& eq = sim.equilibrium;
      j["simulation"] = {{"omega", omega},
                         {"omega_from", omega_from},
                         {"certified_rho", num(certified_rho)},
                         {"certified_by", certified_by},
                         {"converged", sim.converged},
                         {"status", std::string(coevo::to_string(sim.status))},
                         {"message", sim.message},
                         {"steps", sim.steps},
                         {"observed_rate", num(lr.max_ratio)},
                         {"observed_rate_steps", lr.steps},
                         {"observed_rate_fit", num(sim.observed_rate)},
                         {"tail_step_ratio", num(lr.tail_ratio)},
                         {"max_step_ratio", num(sim.max_step_ratio)},
                         {"rate_within_certificate", !rate_violation},
                         {"certificate_covers_run", covered},
                         {"state_constraint_active", sim.state_constraint_active},
                         {"equilibrium_checked", eq.done},
                         {"equilibrium_residual", num(eq.residual)},
                         {"steady_state_residual", num(eq.steady_state_residual)},
                         {"gne_residual", num(eq.gne_residual)},
                         {"best_response_decrease", num(eq.best_response_decrease)},
                         {"total_gne_iterations", sim.total_gne_iterations},
                         {"time_s", sim.time_s}};
    } else {
      j["simulation"] = nullptr;
    }
    j["time_s"] = total.seconds();
    const std::string status = rate_violation ? "rate_violation" : simulated && !sim.converged ? "not_converged" : "ok";
    j["status"] = status;
    if (o.json_out) {
      std::cout << cli::dump(j, 1) << "\n";
    } else {
      std::cout << "coevo-design: " << cli::escape_bytes(pb.name.empty() ? o.file : pb.name) << ": n = " << props.n
                << ", m = " << props.m << ", N = " << props.N << ", p = " << props.p << ", spectral radius of A = "
                << props.spectral_radius << "\n\ndesigns\n  " << std::left << std::setw(10) << "method" << std::setw(14)
                << "omega" << std::setw(10) << "rho" << std::setw(10) << "verified" << "time [s]\n";
      if (designs.empty() && gain_designs.empty()) std::cout << "  (none: --methods none)\n";
      for (const auto& d : designs) {
        std::cout << "  " << std::setw(10) << d.method;
        if (d.status == "not_applicable") {
          std::cout << cli::escape_bytes(d.message) << "\n";
          continue;
        }
        std::ostringstream w;
        w << std::setprecision(8) << d.omega;
        std::cout << std::setw(14) << w.str() << std::setw(10) << (d.found ? std::to_string(d.rho) : std::string("-"))
                  << std::setw(10) << (d.verified ? "yes" : "no") << d.time_s << "\n";
      }
      for (const auto& g : gain_designs)
        std::cout << "  " << std::setw(10) << g["method"].get<std::string>()
                  << cli::escape_bytes(g.value("summary", g.value("message", std::string()))) << "\n";
      if (simulated) {
        std::cout << "\nsimulation (omega = " << omega << ", " << omega_from << ")\n"
                  << "  " << cli::escape_bytes(sim.message) << "\n"
                  << "  steps                 " << sim.steps << "\n"
                  << "  observed rate         " << lr.max_ratio << " (largest step ratio in the certificate's norm)";
        if (std::isfinite(certified_rho) && std::isfinite(lr.max_ratio))
          std::cout << (rate_violation ? "  ABOVE" : "  <=") << " certified rho " << certified_rho << " ("
                    << certified_by << ")";
        std::cout << "\n  Euclidean rate        fit " << sim.observed_rate << ", last step ratio " << lr.tail_ratio;
        std::cout << "\n  equilibrium residual  " << sim.equilibrium.residual << "  (def:e_GNEP: steady state "
                  << sim.equilibrium.steady_state_residual << ", GNE " << sim.equilibrium.gne_residual
                  << ", best response " << sim.equilibrium.best_response_decrease << ")\n"
                  << "  state constraints     "
                  << (sim.state_constraint_active ? "ACTIVE: the certificates (lemma:properties(ii)) do not cover this run"
                                                  : "never active: the certificates cover this run")
                  << "\n";
      }
    }
    return cli::exit_code_of(cli::design_exit_codes, status);
  } catch (const coevo::invalid_input& e) {
    return cli::report(kTool, cli::design_exit_codes, "bad_input", e.what(), o.json_out);
  } catch (const cli::io_error& e) {
    return cli::report(kTool, cli::design_exit_codes, "io_error", e.what(), o.json_out);
  } catch (const std::exception& e) {
    return cli::report(kTool, cli::design_exit_codes, "internal_error", std::string("internal error: ") + e.what(),
                       o.json_out);
  }
}
