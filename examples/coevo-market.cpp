// coevo-market: the influencer-market case study of the paper (sec:case_study) end to end.
// Designs the light-touch gain omega with every certificate method available, simulates the
// co-evolution (Algorithm alg:two_layer), checks Definition def:e_GNEP, and writes the data and
// plots of Figures fig:co_evol and fig:convergence plus the (omega, rho) frontier.
//
//   coevo-market                              # the embedded default instance (Fig. 3/4)
//   coevo-market --instance DIR --out run/    # a saved or user-made instance
//   coevo-market --followers 1000 --edges 4000 --seed 7 --json
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "gain_methods.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/market.hpp"

namespace {

namespace fs = std::filesystem;
namespace co = coevo::coevolution;
namespace dyn = coevo::dynamics;
namespace gne = coevo::gne;
using coevo::Index;
using coevo::Vec;
using json = nlohmann::json;

namespace cli = coevo::cli;
constexpr std::string_view kTool = "coevo-market";

struct Options {
  std::string max_memory;
  std::string instance, graph, methods = "exact,reduced", out, save_instance, save_problem, tau_rule = "full", gne_method = "st",
              generator = "stream";
  std::uint64_t seed = 2024;
  Index firms = 10, influencers = 5, followers = 100, edges = 582;
  double alpha = 0.75, tau_factor = 1.75, tol = 1e-10, omega = -1.0, rho = -1.0;
  int max_steps = 1000;
  bool json_out = false, no_simulate = false, quiet = false, no_plots = false, tables = false, quick = false;
  int table_instances = 10;
};

/// Tables tab:procedures_fol / tab:procedures_inf: per method, CPU time, omega and rho of the
/// design (alg:bisection) averaged over `instances` generated instances (seeds 1..instances).
json run_tables(const Options& o, const std::vector<const co::CertificateMethod*>& methods,
                const std::function<void(const std::string&)>& log) {
  struct Column {
    std::string table;
    Index n_F, m;
  };
  std::vector<Column> cols;
  const std::vector<Index> nFs = o.quick ? std::vector<Index>{50, 100} : std::vector<Index>{50, 100, 200, 1000};
  const std::vector<Index> ms = o.quick ? std::vector<Index>{1, 5} : std::vector<Index>{1, 5, 10, 20};
  for (Index n : nFs) cols.push_back({"tab:procedures_fol", n, 10});  // m = 10, N = 10, |E| = 4 n_F
  for (Index m : ms) cols.push_back({"tab:procedures_inf", 100, m});  // n_F = 100
  const int K = o.quick ? std::min(o.table_instances, 2) : o.table_instances;
  json rows = json::array();
  struct Sums {
    double t = 0, w = 0, r = 0;
    int found = 0, verified = 0;
  };
  for (const auto& c : cols) {
    // each instance is generated once and designed by every method
    std::vector<Sums> sums(methods.size());
    double sr = 0;
    for (int k = 1; k <= K; ++k) {
      dyn::MarketSettings s;
      s.N = 10;
      s.m = c.m;
      s.n_F = c.n_F;
      s.num_edges = 4 * c.n_F;
      s.seed = static_cast<std::uint64_t>(k);
      const auto inst = dyn::generate_market(s);
      sr += dyn::spectral_radius(inst.A_F);  // no rho <= sr(A_F) can be certified
      for (std::size_t j = 0; j < methods.size(); ++j) {
        log(c.table + ": n_F = " + std::to_string(c.n_F) + ", m = " + std::to_string(c.m) + ", instance " +
            std::to_string(k) + "/" + std::to_string(K) + ", method " + methods[j]->name);
        const auto d = co::design(*methods[j], inst);
        Sums& a = sums[j];
        a.t += d.time_s;
        if (d.found) {
          ++a.found;
          a.w += d.omega;
          a.r += d.rho;
          a.verified += d.verified ? 1 : 0;
        }
      }
    }
    for (std::size_t j = 0; j < methods.size(); ++j) {
      const Sums& a = sums[j];
      rows.push_back({{"table", c.table}, {"nF", c.n_F}, {"m", c.m}, {"N", 10}, {"E", 4 * c.n_F},
                      {"method", methods[j]->name}, {"instances", K}, {"designs_found", a.found},
                      {"verified", a.verified}, {"cpu_time_s", a.t / K}, {"spectral_radius_A_F", sr / K},
                      {"omega", a.found ? json(a.w / a.found) : json(nullptr)},
                      {"rho", a.found ? json(a.r / a.found) : json(nullptr)}});
    }
  }
  return rows;
}

std::vector<std::string> split(const std::string& s) { return cli::split_list(s, "--methods"); }

/// A lower estimate of the bytes a market of this size takes (the generator's edge list, A_F,
/// W_FI and B_F with their triplets, the dense N x n_F targets xbar, the per-follower vectors),
/// plus, when simulating, the recorded trajectory of up to max_steps steps (x_k and y_k). In
/// doubles, so that no product of the sizes overflows.
double market_memory_bytes(double N, double m, double n_F, double edges, double simulated_steps) {
  const double instance = 16 * edges + 3 * (24 * edges + 20 * n_F) + 40 * m * n_F + 8 * N * n_F + 80 * n_F;
  const double trajectory = simulated_steps > 0 ? (simulated_steps + 1) * 8 * (n_F + N * m) : 0.0;
  return instance + trajectory;
}

dyn::MarketInstance load(const Options& o) {
  if (!o.instance.empty()) return dyn::read_instance(o.instance);
  dyn::MarketSettings s;
  s.N = o.firms;
  s.m = o.influencers;
  s.n_F = o.followers;
  s.num_edges = o.edges;
  s.alpha = o.alpha;
  s.tau_factor = o.tau_factor;
  s.tau_rule = dyn::tau_rule_from_string(o.tau_rule);
  s.seed = o.seed;
  s.generator = dyn::generator_from_string(o.generator);
  if (!o.graph.empty()) {
    std::vector<std::pair<Index, Index>> e;
    for (const auto& x : dyn::read_edge_list(o.graph)) e.emplace_back(x.i, x.j);
    if (e.empty())
      throw coevo::parse_error(o.graph + ": no edges found (expected lines 'i j' or 'i j w', 0-based node ids)");
    s.n_F = 1;  // taken from the graph
    return dyn::generate_market(s, e);
  }
  return dyn::generate_market(s);
}

using cli::open_output;

// Flags that another flag makes meaningless: given together they are bad input, naming both, since
// one of them would be silently ignored (the instance file fixes the market; a graph fixes n_F and
// |E|; the tables generate their own instances and run no simulation; --quick and
// --table-instances act only with --tables).
void check_no_contradiction(const CLI::App& app) {
  struct Rule {
    const char* flag;
    std::vector<const char*> excludes;
    const char* why;
  };
  const std::vector<const char*> generator = {"--graph", "--seed", "--firms", "--influencers", "--followers", "--edges",
                                              "--alpha", "--generator", "--tau-rule", "--tau-factor"};
  std::vector<const char*> tables = generator;
  tables.insert(tables.end(), {"--instance", "--rho", "--omega", "--no-simulate", "--gne", "--tol", "--max-steps",
                               "--save-instance", "--save-problem"});
  const std::vector<Rule> rules = {
      {"--instance", generator, "the instance file fixes the market"},
      {"--graph", {"--followers", "--edges"}, "n_F and |E| are taken from the graph"},
      {"--tables", tables, "the tables generate their own instances and run no simulation"},
  };
  for (const auto& r : rules) {
    if (app.count(r.flag) == 0) continue;
    for (const char* other : r.excludes)
      if (app.count(other) > 0)
        throw coevo::invalid_input(std::string(r.flag) + " and " + other + " contradict each other: " + r.why + ", so " +
                                   other + " would be ignored; drop one of them");
  }
  for (const char* flag : {"--quick", "--table-instances"})
    if (app.count(flag) > 0 && app.count("--tables") == 0)
      throw coevo::invalid_input(std::string(flag) + " acts only with --tables, which was not given");
}

void write_csv_and_plots(const fs::path& dir, const dyn::MarketInstance& inst, const co::Result* sim,
                         const std::vector<co::Design>& designs,
                         const std::vector<std::pair<std::string, std::vector<co::CertifiedGain>>>& fronts,
                         bool render, bool quiet) {
  fs::create_directories(dir);
  std::string plots;
  if (sim && !sim->trajectory.empty()) {
    {
      std::ofstream f = open_output(dir / "states.csv");
      f << std::setprecision(17) << "k";
      for (Index i = 0; i < inst.n_F; ++i) f << ",x" << i;
      f << "\n";
      for (const auto& r : sim->trajectory) {
        f << r.k;
        for (Index i = 0; i < r.x.size(); ++i) f << "," << r.x(i);
        f << "\n";
      }
    }
    {
      std::ofstream f = open_output(dir / "decisions.csv");
      f << std::setprecision(17) << "k";
      for (Index i = 0; i < inst.N; ++i)
        for (Index j = 0; j < inst.m; ++j) f << ",y" << i << "_" << j;
      f << "\n";
      for (const auto& r : sim->trajectory) {
        if (r.y.size() == 0) continue;
        f << r.k;
        for (Index i = 0; i < r.y.size(); ++i) f << "," << r.y(i);
        f << "\n";
      }
    }
    const Vec xref = sim->equilibrium.done ? sim->equilibrium.x_star : sim->x_final;
    const double e0 = sim->trajectory.front().x.size() ? (sim->trajectory.front().x - xref).norm() : 0.0;
    {
      std::ofstream f = open_output(dir / "convergence.csv");
      f << std::setprecision(17) << "k,distance,gne_iterations,gne_residual,state_constraint_active";
      for (const auto& d : designs)
        if (d.found) f << ",bound_" << d.method;
      f << ",observed_rate_fit\n";
      for (const auto& r : sim->trajectory) {
        if (r.x.size() == 0) continue;
        f << r.k << "," << (r.x - xref).norm() << "," << r.gne_iterations << "," << r.gne_residual << ","
          << (r.state_constraint_active ? 1 : 0);
        for (const auto& d : designs)
          if (d.found) f << "," << e0 * std::pow(d.rho, r.k);
        f << "," << e0 * std::pow(sim->observed_rate, r.k) << "\n";
      }
    }
    const int nx = static_cast<int>(inst.n_F) + 1, ny = static_cast<int>(inst.N * inst.m) + 1;
    std::ostringstream p;
    p << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
      << "set terminal pngcairo size 1000,800 noenhanced\n"
      << "# Fig. fig:co_evol: followers' states x_{F,k} and firms' decisions y_k\n"
      << "set output 'co_evol.png'\nset multiplot layout 2,1\n"
      << "set title \"followers' states x_F,k (eq:LTI_network)\"\nset xlabel 'k'\nunset key\n"
      << "plot for [c=2:" << nx << "] 'states.csv' using 1:c with lines lw 1\n"
      << "set title \"firms' decisions y_k (eq:single_prob_example_schematic)\"\n"
      << "plot for [c=2:" << ny << "] 'decisions.csv' using 1:c with lines lw 1\n"
      << "unset multiplot\n"
      << "# Fig. fig:convergence: ||x_k - x*|| on a log scale against rho^k\n"
      << "set output 'convergence.png'\nset logscale y\nset key top right\nset format y '%.0e'\n"
      << "set title 'distance to the co-evolutionary equilibrium'\nset xlabel 'k'\nset ylabel '||x_k - x*||'\n"
      << "plot 'convergence.csv' using 1:2 with linespoints pt 7 ps 0.6 title '||x_k - x*||'";
    int col = 6;
    for (const auto& d : designs)
      if (d.found) {
        p << ", '' using 1:" << col << " with lines dt 2 title '" << d.method << ": rho^k, rho = " << d.rho << "'";
        ++col;
      }
    p << ", '' using 1:" << col << " with lines dt 3 title 'fit: observed rate " << sim->observed_rate << "'\n"
      << "unset logscale y\nset format y '%g'\n";
    plots += p.str();
  }
  {
    std::ofstream f = open_output(dir / "frontier.csv");
    f << std::setprecision(17) << "method,rho,omega,verified,time_s\n";
    for (const auto& [name, pts] : fronts)
      for (const auto& g : pts) f << name << "," << g.rho << "," << g.omega << "," << (g.verified ? 1 : 0) << "," << g.time_s << "\n";
  }
  if (!fronts.empty()) {
    std::ostringstream p;
    p << "# the (omega, rho) trade-off frontier: largest certified omega at each rho\n"
      << "set output 'frontier.png'\nset key bottom right\nset title '(omega, rho) frontier'\n"
      << "set xlabel 'rho'\nset ylabel 'largest certified omega'\nset yrange [0:1.05]\n"
      << "plot ";
    for (std::size_t k = 0; k < fronts.size(); ++k)
      p << (k ? ", " : "") << "'frontier.csv' using ($1 eq '" << fronts[k].first
        << "' ? $2 : NaN):3 with linespoints title '" << fronts[k].first << "'";
    p << "\n";
    // strings in column 1: gnuplot compares with strcol
    std::string s = p.str();
    for (std::size_t pos; (pos = s.find("($1 eq")) != std::string::npos;) s.replace(pos, 6, "(strcol(1) eq");
    plots += s;
  }
  cli::write_plot_script(dir, kTool, plots, render, quiet);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coevo-market: light-touch regulation of an influencer market (paper sec:case_study).\n"
               "Without arguments it runs the default instance of Figures fig:co_evol and fig:convergence."};
  Options o;
  app.add_option("--instance", o.instance, "read the instance from DIR (or a .json file); see docs/instance-format.md");
  app.add_option("--graph", o.graph, "generate firms and influencers on this follower edge list (i j per line)");
  app.add_option("--seed", o.seed, "generator seed, an integer >= 0")
      ->check([](const std::string& v) {  // CLI11 would wrap -1 to 2^64 - 1
        return v.find('-') == std::string::npos ? std::string() : "expected an integer >= 0, found " + v;
      })
      ->capture_default_str();
  app.add_option("--firms", o.firms, "N, number of firms")->capture_default_str();
  app.add_option("--influencers", o.influencers, "m, number of influencers")->capture_default_str();
  app.add_option("--followers", o.followers, "n_F, number of followers")->capture_default_str();
  app.add_option("--edges", o.edges, "|E|, follower-follower edges")->capture_default_str();
  app.add_option("--alpha", o.alpha, "susceptibility to persuasion")->capture_default_str();
  app.add_option("--generator", o.generator,
                 "stream (the reference instances) or counter (random numbers by index: the same instance as "
                 "coevo-market-mpi --generator counter on any number of ranks)")
      ->capture_default_str();
  app.add_option("--tau-rule", o.tau_rule, "full (lambda_max of the whole graph's Laplacian) or follower (L_F)")
      ->capture_default_str();
  app.add_option("--tau-factor", o.tau_factor, "tau = factor / lambda_max")->capture_default_str();
  app.add_option("--methods", o.methods, "certificate methods, comma separated (exact, reduced, full; gain designs: per_agent, matrix), or 'all' / 'none'; full is the paper's SDP design, slow beyond n_F ~ 50")->capture_default_str();
  app.add_option("--rho", o.rho, "design for this contraction rate only (largest certified omega at rho)");
  app.add_option("--omega", o.omega, "simulate with this omega (default: the first design found, else 1)");
  app.add_flag("--no-simulate", o.no_simulate, "certificates only");
  app.add_option("--gne", o.gne_method, "GNE solver: st (Solodov-Tseng, the paper's), eg (extragradient)")
      ->capture_default_str();
  app.add_option("--tol", o.tol, "stop when ||x_{k+1} - x_k|| <= tol")->capture_default_str();
  app.add_option("--max-steps", o.max_steps, "maximum co-evolution steps")->capture_default_str();
  app.add_option("--save-instance", o.save_instance, "write the instance to DIR (instance-file format)");
  app.add_option("--save-problem", o.save_problem,
                 "write the market as a general problem to FILE (coevo-problem/1, docs/problem-format.md; coevo-design reads it)");
  app.add_option("--out", o.out, "write CSV data, plots.gp and PNG plots into DIR");
  app.add_flag("--no-plots", o.no_plots, "do not run gnuplot (the CSV and plots.gp are still written)");
  app.add_flag("--json", o.json_out, "print one JSON object on stdout");
  app.add_flag("--quiet", o.quiet, "no progress on stderr");
  app.add_flag("--tables", o.tables, "reproduce Tables tab:procedures_fol and tab:procedures_inf with the selected methods");
  app.add_flag("--quick", o.quick, "with --tables: n_F in {50, 100}, m in {1, 5}, 2 instances (small enough for CI)");
  app.add_option("--table-instances", o.table_instances, "with --tables: instances per column")->capture_default_str();
  app.add_option("--max-memory", o.max_memory,
                 "refuse a request whose estimated memory exceeds this (e.g. 8G, 512M; default: "
                 "$COEVO_MAX_MEMORY, else the machine's physical memory)");
  app.footer(cli::exit_code_footer(cli::market_exit_codes));
  try {
    cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return cli::report(kTool, cli::market_exit_codes, "bad_input", std::string(e.what()) + " (see --help)",
                       cli::has_flag(argc, argv, "--json"));
  }

  try {
    // paper: omega in [0, 1] (prop:controller-omega-BMI), rho in (0, 1] (Theorem th:stability, with
    // rho = 1 the marginal check of Algorithm alg:bisection's last grid point)
    if (app.count("--omega") > 0) coevo::validate::in_range(o.omega, 0.0, 1.0, "--omega");
    if (app.count("--rho") > 0 && !(o.rho > 0.0 && o.rho <= 1.0))
      coevo::validate::fail("--rho", "a value in (0, 1]", std::to_string(o.rho));
    if (o.table_instances < 1) coevo::validate::fail("--table-instances", "an integer >= 1", std::to_string(o.table_instances));
    if (o.max_steps < 1) coevo::validate::fail("--max-steps", "an integer >= 1", std::to_string(o.max_steps));
    // checked whatever the mode (also with --no-simulate or --tables, where it is not used)
    if (!(o.tol > 0.0)) coevo::validate::fail("--tol", "a finite number > 0", cli::format_number(o.tol));
    check_no_contradiction(app);
    if (o.methods != "all" && o.methods != "none") (void)split(o.methods);  // (also for --tables)
    // item 8 of issue 17: sizes are checked against the memory limit before anything is allocated
    const double memory_limit = cli::memory_limit(o.max_memory);
    if (!o.graph.empty()) cli::check_input_file(o.graph, "--graph");
    if (o.instance.empty() && o.graph.empty() && !o.tables)
      cli::check_memory(market_memory_bytes(static_cast<double>(o.firms), static_cast<double>(o.influencers),
                                            static_cast<double>(o.followers), static_cast<double>(o.edges),
                                            o.no_simulate ? 0.0 : o.max_steps),
                        memory_limit,
                        "--firms " + std::to_string(o.firms) + " --influencers " + std::to_string(o.influencers) +
                            " --followers " + std::to_string(o.followers) + " --edges " + std::to_string(o.edges));
    // output directories: created and probed now, so that an unwritable path fails before any work
    if (!o.out.empty()) cli::prepare_output_directory(o.out, "--out");
    if (!o.save_instance.empty()) cli::prepare_output_directory(o.save_instance, "--save-instance");
    coevo::Timer total;
    auto log = [&](const std::string& s) {
      if (!o.quiet) std::cerr << "[coevo-market] " << cli::escape_bytes(s) << "\n";
    };
    if (o.tables) {
      const co::CertificateRegistry reg = co::builtin_certificate_methods();
      std::vector<const co::CertificateMethod*> ms;
      for (const auto& m : reg.methods())
        if (o.methods == "all" || ("," + o.methods + ",").find("," + m.name + ",") != std::string::npos) ms.push_back(&m);
      if (o.methods != "all" && o.methods != "none")
        for (const auto& name : split(o.methods))
          if (!reg.find(name))
            throw coevo::invalid_input("--methods: '" + cli::escape_bytes(name) + "' is not a certificate method of --tables (" +
                                       (gain_cli::is_gain_method(name) ? std::string("the gain designs have no table") : "unknown") +
                                       ")");
      if (ms.empty()) log("--tables: no certificate method available in this build: the tables are empty");
      const json rows = run_tables(o, ms, log);
      if (!o.out.empty()) {
        open_output(fs::path(o.out) / "tables.json") << cli::dump(rows, 1) << "\n";
      }
      if (o.json_out) {
        std::cout << cli::dump(json{{"status", "ok"}, {"tables", rows}}, 1) << "\n";
      } else {
        auto num = [](const json& v, int digits, bool fixed) {
          if (v.is_null()) return std::string("—");
          std::ostringstream os;
          if (fixed) os << std::fixed;
          os << std::setprecision(digits) << v.get<double>();
          return os.str();
        };
        std::cout << "| table | n_F | m | method | CPU time [s] | omega | rho | sr(A_F) | found / verified / instances |\n"
                     "|---|---|---|---|---|---|---|---|---|\n";
        for (const auto& r : rows)
          std::cout << "| " << r["table"].get<std::string>() << " | " << r["nF"] << " | " << r["m"] << " | "
                    << r["method"].get<std::string>() << " | " << num(r["cpu_time_s"], 3, false) << " | "
                    << num(r["omega"], 3, true) << " | " << num(r["rho"], 3, true) << " | "
                    << num(r["spectral_radius_A_F"], 3, true) << " | " << r["designs_found"]
                    << " / " << r["verified"] << " / " << r["instances"] << " |\n";
        if (rows.empty()) std::cout << "(no certificate method in this build)\n";
      }
      return 0;
    }
    const dyn::MarketInstance inst = load(o);
    if (!o.no_simulate)  // a read instance or graph: its simulation's trajectory, before it is recorded
      cli::check_memory(market_memory_bytes(static_cast<double>(inst.N), static_cast<double>(inst.m),
                                            static_cast<double>(inst.n_F), static_cast<double>(inst.num_edges()),
                                            o.max_steps),
                        memory_limit, "the simulation of " + std::to_string(o.max_steps) + " steps (--max-steps)");
    {
      std::ostringstream os;
      os << "instance: N = " << inst.N << ", m = " << inst.m << ", n_F = " << inst.n_F
         << ", |E| = " << inst.num_edges() << ", alpha = " << inst.alpha << ", tau = " << inst.tau << " ("
         << inst.tau_rule << ")" << " [" << std::fixed << std::setprecision(1) << total.seconds() << " s]";
      log(os.str());
    }
    // The spectral radius of A_F is taken from the first certificate method that computed it (the
    // exact method's set-up does; at 10^6 followers one Lanczos run costs tens of seconds), and
    // computed here only when none did.
    double sr = std::numeric_limits<double>::quiet_NaN();
    auto spectral_radius = [&]() {
      if (std::isnan(sr)) sr = dyn::spectral_radius(inst.A_F);
      return sr;
    };
    if (!o.save_instance.empty()) {
      try {
        dyn::write_instance(inst, o.save_instance);
      } catch (const coevo::invalid_input& e) {  // the instance was read or generated: only writing can fail
        throw cli::io_error(std::string("--save-instance: ") + e.what());
      }
      log("instance written to " + o.save_instance);
    }
    if (!o.save_problem.empty()) {
      try {
        // the market as one producer of the general model (eq:single_prob with K_i = omega I_m)
        coevo::problem::write_problem(coevo::problem::from_market(inst), o.save_problem,
                                      {.external_matrices = inst.n_F > 200});
      } catch (const std::exception& e) {  // the instance is valid: only writing can fail
        throw cli::io_error(std::string("--save-problem: ") + e.what());
      }
      log("problem written to " + o.save_problem + " (coevo-problem/1; coevo-design reads it)");
    }

    // ---- certificates
    const co::CertificateRegistry registry = co::builtin_certificate_methods();
    std::vector<const co::CertificateMethod*> methods;
    std::vector<std::string> gain_methods;
    if (o.methods == "all") {
      for (const auto& m : registry.methods()) methods.push_back(&m);
    } else if (o.methods != "none") {
      for (const auto& name : split(o.methods)) {
        if (gain_cli::is_gain_method(name)) {  // coevo/gain designs on the market as a Problem (gain_methods.hpp)
          gain_methods.push_back(name);
          continue;
        }
        const auto* m = registry.find(name);
        if (!m) {
          std::string avail;
          for (const auto& n : registry.names()) avail += (avail.empty() ? "" : ", ") + n;
          throw coevo::invalid_input("--methods: unknown certificate method '" + name + "' (available: " +
                                     (avail.empty() ? "none in this build" : avail) + ")");
        }
        methods.push_back(m);
      }
    }
    if (methods.empty()) log("no certificate method available in this build: simulating without a certificate");
    std::vector<co::Design> designs;
    std::vector<std::pair<std::string, std::vector<co::CertifiedGain>>> fronts;
    for (const auto* m : methods) {
      log("designing omega with method '" + m->name + "'");
      coevo::Timer design_timer;
      const co::PreparedMethod prepared = m->for_instance(inst);  // one set-up for the design and the frontier
      if (std::isnan(sr)) sr = prepared.spectral_radius;
      designs.push_back(co::design(prepared, m->name, inst, {}, o.rho > 0 ? std::optional<double>(o.rho) : std::nullopt));
      designs.back().time_s = design_timer.seconds();  // with the set-up
      if (std::isnan(sr)) sr = designs.back().spectral_radius;
      {
        std::ostringstream os;
        os << "method '" << m->name << "': " << (designs.back().found ? "omega = " + std::to_string(designs.back().omega) +
                                                                           " at rho = " + std::to_string(designs.back().rho)
                                                                     : std::string("no design"))
           << " [" << std::fixed << std::setprecision(1) << total.seconds() << " s]";
        log(os.str());
      }
      if (!o.out.empty()) {
        std::vector<double> rhos;
        const double r0 = std::ceil(spectral_radius() * 100.0) / 100.0;
        for (double r = r0; r < 0.995; r += 0.01) rhos.push_back(r);
        log("frontier of '" + m->name + "' on " + std::to_string(rhos.size()) + " values of rho");
        fronts.emplace_back(m->name, co::frontier(prepared, rhos));
      }
    }
    json gain_designs = json::array();
    for (const auto& name : gain_methods) {  // the market's state bounds void th:stability's cover: no run here
      log("designing with method '" + name + "'");
      gain_designs.push_back(gain_cli::run(name, coevo::problem::from_market(inst),
                                           {.rho = o.rho > 0 ? o.rho : 0.0, .out = o.out, .plots = !o.no_plots,
                                            .simulate = false, .sdp = true, .log = log}));
    }
    {
      std::ostringstream os;
      os << "spectral radius of A_F = " << spectral_radius();
      log(os.str());
    }

    // ---- simulation
    double omega = o.omega;
    std::string omega_from = "--omega";
    if (omega < 0) {
      omega = 1.0;
      omega_from = "no certificate (omega = 1, no intervention)";
      for (const auto& d : designs)
        if (d.found && d.verified) {
          omega = d.omega;
          omega_from = "design of '" + d.method + "'";
          break;
        }
    }
    co::Result sim;
    bool simulated = false;
    if (!o.no_simulate) {
      log("simulating the co-evolution with omega = " + std::to_string(omega) + " (" + omega_from + ")");
      gne::Settings gs;
      gs.eps_abs = 1e-11;
      co::Settings cs;
      cs.eps = o.tol;
      cs.max_iter = o.max_steps;
      cs.callback = [&](const co::StepRecord& r) {
        if (!o.quiet) {
          std::ostringstream os;
          os << "step " << std::setw(4) << r.k << "  ||x_{k+1} - x_k|| = " << std::scientific << std::setprecision(3)
             << r.step_norm << "  GNE: " << r.gne_iterations << " it, residual " << r.gne_residual
             << (r.state_constraint_active ? "  [state constraint active]" : "");
          log(os.str());
        }
        return true;
      };
      const Vec x0 = Vec::Zero(inst.n_F);
      // the loop owns its game and solver: built in place, nothing copied (the game holds A_F)
      if (o.gne_method == "eg") {
        sim = co::CoEvolution(co::make_market_game(inst, omega), gne::Extragradient<gne::QuadraticGame>(gs), cs).run(x0);
      } else if (o.gne_method == "st") {
        sim = co::CoEvolution(co::make_market_game(inst, omega), gne::SolodovTseng<gne::QuadraticGame>(gs), cs).run(x0);
      } else {
        throw coevo::invalid_input("--gne must be 'st' or 'eg', got '" + o.gne_method + "'");
      }
      simulated = true;
    }

    // ---- outputs
    if (!o.out.empty()) {
      write_csv_and_plots(o.out, inst, simulated ? &sim : nullptr, designs, fronts, !o.no_plots, o.quiet);
      log("wrote CSV, plots.gp" + std::string(o.no_plots ? "" : " and PNGs") + " into " + o.out);
    }
    json certs = json::array();
    for (const auto& d : designs)
      certs.push_back({{"method", d.method}, {"omega", d.omega}, {"rho", d.found ? json(d.rho) : json(nullptr)},
                       {"verified", d.verified}, {"found", d.found}, {"time_s", d.time_s},
                       {"status", std::string(coevo::to_string(d.status))}, {"message", d.message}});
    json j;
    j["instance"] = {{"N", inst.N}, {"m", inst.m}, {"nF", inst.n_F}, {"E", inst.num_edges()}, {"alpha", inst.alpha},
                     {"tau", inst.tau}, {"tau_rule", inst.tau_rule}, {"seed", inst.seed},
                     {"spectral_radius_A", sr}};
    j["certificates"] = certs;
    j["gain_designs"] = gain_designs;
    if (simulated) {
      const bool covered = !sim.state_constraint_active;
      j["simulation"] = {{"omega", omega},
                         {"converged", sim.converged},
                         {"status", std::string(coevo::to_string(sim.status))},
                         {"message", sim.message},
                         {"steps", sim.steps},
                         {"observed_rate", std::isfinite(sim.observed_rate) ? json(sim.observed_rate) : json(nullptr)},
                         {"equilibrium_residual", std::isfinite(sim.equilibrium.residual) ? json(sim.equilibrium.residual) : json(nullptr)},
                         {"steady_state_residual", std::isfinite(sim.equilibrium.steady_state_residual) ? json(sim.equilibrium.steady_state_residual) : json(nullptr)},
                         {"gne_residual", std::isfinite(sim.equilibrium.gne_residual) ? json(sim.equilibrium.gne_residual) : json(nullptr)},
                         {"best_response_decrease", std::isfinite(sim.equilibrium.best_response_decrease) ? json(sim.equilibrium.best_response_decrease) : json(nullptr)},
                         {"state_constraint_active", sim.state_constraint_active},
                         {"certificate_covers_run", covered},
                         {"total_gne_iterations", sim.total_gne_iterations},
                         {"time_s", sim.time_s}};
    } else {
      j["simulation"] = nullptr;
    }
    j["time_s"] = total.seconds();
    const std::string status = simulated && !sim.converged ? "not_converged" : "ok";
    j["status"] = status;
    if (o.json_out) {
      std::cout << cli::dump(j, 1) << "\n";
    } else {
      std::cout << "coevo-market: N = " << inst.N << " firms, m = " << inst.m << " influencers, n_F = " << inst.n_F
                << " followers, |E| = " << inst.num_edges() << ", alpha = " << inst.alpha << ", tau = " << inst.tau
                << " (" << inst.tau_rule << "), rho(A_F) = " << sr << "\n\n";
      std::cout << "certificates\n  " << std::left << std::setw(12) << "method" << std::setw(10) << "omega"
                << std::setw(10) << "rho" << std::setw(10) << "verified" << "time [s]\n";
      if (designs.empty()) std::cout << "  (no certificate method in this build)\n";
      for (const auto& d : designs) {
        std::cout << "  " << std::setw(12) << d.method << std::setw(9) << d.omega << " " << std::setw(10)
                  << (d.found ? std::to_string(d.rho) : std::string("-")) << std::setw(10)
                  << (d.verified ? "yes" : "no") << d.time_s << "\n";
      }
      for (const auto& g : gain_designs)
        std::cout << "  " << std::setw(12) << g["method"].get<std::string>()
                  << cli::escape_bytes(g.value("summary", g.value("message", std::string()))) << "\n";
      if (simulated) {
        std::cout << "\nsimulation (omega = " << omega << ", " << omega_from << ")\n"
                  << "  " << cli::escape_bytes(sim.message) << "\n"
                  << "  steps                 " << sim.steps << "\n"
                  << "  observed rate         " << sim.observed_rate << "\n"
                  << "  equilibrium residual  " << sim.equilibrium.residual
                  << "  (def:e_GNEP: steady state " << sim.equilibrium.steady_state_residual << ", GNE "
                  << sim.equilibrium.gne_residual << ", best response " << sim.equilibrium.best_response_decrease
                  << ")\n"
                  << "  state constraints     "
                  << (sim.state_constraint_active
                          ? "ACTIVE from step " + std::to_string(sim.first_active_step) +
                                ": the certificates (lemma:properties(ii)) do not cover this run"
                          : std::string("never active: the certificates cover this run"))
                  << "\n";
      }
    }
    return cli::exit_code_of(cli::market_exit_codes, status);
  } catch (const coevo::invalid_input& e) {
    return cli::report(kTool, cli::market_exit_codes, "bad_input", e.what(), o.json_out);
  } catch (const cli::io_error& e) {
    return cli::report(kTool, cli::market_exit_codes, "io_error", e.what(), o.json_out);
  } catch (const std::exception& e) {
    return cli::report(kTool, cli::market_exit_codes, "internal_error", std::string("internal error: ") + e.what(),
                       o.json_out);
  }
}
