// coevo-market-mpi: the influencer market on the distributed follower network (coevo::petsc,
// docs/distributed.md). Run under mpiexec; every rank holds its rows of A_F and B_F, rank 0
// prints. The exact design omega*(rho) with its frequency-bound certificate, rho_min(1), the
// frontier, and the co-evolution (Algorithm alg:two_layer) from x_0 = 0.
//
//   mpiexec -n 2 coevo-market-mpi --followers 1000000 --edges 4000000 --firms 10
//           --influencers 10 --rho 0.8 --max-steps 100 --json      (one command line)
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli_common.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/distributed/coevolution.hpp"
#include "coevo/distributed/exact_design.hpp"
#include "coevo/dynamics/instance_io.hpp"

namespace cd = coevo::distributed;
using coevo::cli::market_exit_codes;
using nlohmann::json;

namespace {

struct Options {
  std::string instance;
  std::uint64_t seed = 2024;
  long long firms = 10, influencers = 5, followers = 100, edges = 582;
  double alpha = 0.75, tau_factor = 1.75;
  std::string tau_rule = "full";
  std::string generation = "replay";
  std::string generator = "stream";
  std::optional<double> rho;
  bool rho_min = false;
  int frontier = 0;
  std::optional<double> omega;
  bool no_simulate = false;
  std::string gne_method = "st";
  double tol = 1e-9;
  int max_steps = 1000;
  std::string pc = "jacobi";
  double cg_tol = 1e-12;
  std::string h_solver = "ksp", eigen = "lanczos";
  std::string save_matrices, save_instance, load_instance;
  std::string partition = "none";
  int time_products = 0;
  bool json_out = false, quiet = false;
};

// Peak resident set of this process in bytes (getrusage: kilobytes on Linux).
double peak_rss_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) * 1024.0;
}

json design_json(const coevo::certificate::ExactResult& r) {
  return {{"rho", r.rho},
          {"omega", r.omega},
          {"h", r.h},
          {"status", std::string(coevo::to_string(r.status))},
          {"omega_certified", r.omega_certified},
          {"backing", coevo::certificate::to_string(r.backing)},
          {"h_upper", r.h_upper},
          {"spectral_radius_upper", r.spectral_radius_upper},
          {"cg_iterations", r.h_eval.iterations},
          {"residual", r.h_eval.residual},
          {"seconds", r.info.total_s},
          {"message", r.message}};
}

int run(const Options& o, const MPI_Comm comm) {
  const int me = cd::rank(comm), P = cd::size(comm);
  auto progress = [&](const std::string& s) {
    if (me == 0 && !o.quiet) std::cerr << "coevo-market-mpi: " << s << std::endl;
  };
  json out;
  out["ranks"] = P;
  coevo::Timer total;
  // ---- the instance
  coevo::Timer tg;
  cd::DistributedMarket market;
  if (!o.load_instance.empty()) {
    market = cd::load_market(o.load_instance, comm);
  } else if (!o.instance.empty()) {
    std::optional<coevo::dynamics::MarketInstance> inst;
    if (me == 0) inst = coevo::dynamics::read_instance(o.instance);  // rank 0 reads, then scatters
    market = cd::scatter_market(inst ? &*inst : nullptr, comm);
  } else {
    coevo::dynamics::MarketSettings s;
    s.N = o.firms;
    s.m = o.influencers;
    s.n_F = o.followers;
    s.num_edges = o.edges;
    s.alpha = o.alpha;
    s.tau_factor = o.tau_factor;
    s.tau_rule = coevo::dynamics::tau_rule_from_string(o.tau_rule);
    s.seed = o.seed;
    s.generator = coevo::dynamics::generator_from_string(o.generator);
    if (o.generation == "replay") {
      market = cd::generate_market(s, comm);
    } else {  // root: rank 0 generates, the others receive their rows
      std::optional<coevo::dynamics::MarketInstance> inst;
      int ok = 1;
      std::string err;
      if (me == 0) {
        try {
          inst = coevo::dynamics::generate_market(s);
        } catch (const coevo::invalid_input& e) {
          ok = 0;
          err = e.what();
        }
      }
      MPI_Bcast(&ok, 1, MPI_INT, 0, comm);
      if (!ok) throw coevo::invalid_input(me == 0 ? err : "generation failed on rank 0");
      market = cd::scatter_market(inst ? &*inst : nullptr, comm);
    }
  }
  const double gen_s = tg.seconds();
  const bool from_file = !o.instance.empty() || !o.load_instance.empty();
  out["instance"] = {{"N", market.N}, {"m", market.m}, {"n_F", market.net.n()}, {"nnz_A", market.net.nnz_A()},
                     {"alpha", market.alpha}, {"tau", market.tau}, {"seed", market.seed},
                     {"generation", from_file ? "file" : o.generation},
                     {"generator", from_file ? "file" : o.generator}, {"seconds", gen_s}};
  progress("instance ready: n_F = " + std::to_string(market.net.n()) + ", nnz(A_F) = " +
           std::to_string(static_cast<long long>(market.net.nnz_A())) + " on " + std::to_string(P) + " ranks (" +
           std::to_string(gen_s) + " s)");
  if (!o.save_matrices.empty()) {
    try {
      market.net.save(o.save_matrices + ".A.petsc", o.save_matrices + ".B.petsc");
    } catch (const cd::petsc_error& e) {
      throw coevo::cli::io_error(std::string("--save-matrices: ") + e.what());
    }
  }
  if (!o.save_instance.empty()) {
    try {
      cd::save_market(market, o.save_instance);
    } catch (const cd::petsc_error& e) {
      throw coevo::cli::io_error(std::string("--save-instance: ") + e.what());
    }
    progress("instance written to " + o.save_instance + ".{market,A.petsc,B.petsc,x.petsc}");
  }
  // ---- the row partitioning (docs/distributed.md, "Partitioning")
  {
    const std::string type = cd::resolve_partition_type(o.partition, P);
    auto ghost_sum = [&] {
      long long g = market.net.ghost_entries(), sum = 0;
      MPI_Allreduce(&g, &sum, 1, MPI_LONG_LONG, MPI_SUM, comm);
      return sum;
    };
    const long long before = ghost_sum();
    coevo::Timer tp;
    market = cd::partition(std::move(market), type);
    const double part_s = tp.seconds();
    out["partition"] = {{"requested", o.partition}, {"type", type}, {"seconds", part_s},
                        {"ghost_entries_before", before}, {"ghost_entries_after", ghost_sum()}};
    if (type != "none")
      progress("rows partitioned by " + type + " (" + std::to_string(part_s) + " s): ghost entries " +
               std::to_string(before) + " -> " + out["partition"]["ghost_entries_after"].dump());
  }
  // ---- the kernels of the weak-scaling model (docs/distributed.md): K products with A_F, K
  // reductions (VecDot) and K VecAXPY, each timed between barriers
  if (o.time_products > 0) {
    const cd::VecHandle x = cd::state_vector(market.net, 1.0), y = cd::state_vector(market.net, 0.0);
    auto timed = [&](auto&& op) {
      MPI_Barrier(comm);
      coevo::Timer t;
      for (int k = 0; k < o.time_products; ++k) op();
      MPI_Barrier(comm);
      return t.seconds() / o.time_products;
    };
    PetscScalar dot = 0;
    const double t_mv = timed([&] { cd::check(MatMult(market.net.A(), x.get(), y.get()), "MatMult"); });
    const double t_dot = timed([&] { cd::check(VecDot(x.get(), y.get(), &dot), "VecDot"); });
    const double t_axpy = timed([&] { cd::check(VecAXPY(y.get(), 1e-3, x.get()), "VecAXPY"); });
    out["kernels"] = {{"count", o.time_products}, {"matmult_seconds", t_mv}, {"dot_seconds", t_dot},
                      {"axpy_seconds", t_axpy}};
    progress("kernels: MatMult " + std::to_string(t_mv * 1e3) + " ms, VecDot " + std::to_string(t_dot * 1e3) +
             " ms, VecAXPY " + std::to_string(t_axpy * 1e3) + " ms");
  }
  // ---- the design
  const bool design = o.rho || o.rho_min || o.frontier > 0;
  double omega_sim = o.omega.value_or(1.0);
  if (design) {
    cd::DistributedExactSettings ds;
    ds.pc = o.pc;
    ds.cg_tol = o.cg_tol;
    ds.h_solver = o.h_solver;
    ds.eigen = o.eigen;
    cd::DistributedDesigner d(ds);
    coevo::Timer ts;
    const auto red = cd::reduced_instance(market);
    d.setup(market.net, static_cast<int>(market.N), [red](double nA) { return coevo::dynamics::theta_hat(red, nA); },
            coevo::dynamics::eta_function(red));
    const auto& sp = d.spectral();
    out["spectral"] = {{"lambda_max", sp.lambda_max}, {"lambda_min", sp.lambda_min},
                       {"spectral_radius", sp.spectral_radius}, {"gershgorin", {sp.lambda_min_lower, sp.lambda_max_upper}},
                       {"eps_iterations", sp.lanczos_iterations}, {"eps_seconds", sp.lanczos_seconds},
                       {"theta_hat", d.theta_hat()}, {"setup_seconds", ts.seconds()}};
    progress("set-up done: spectral radius " + std::to_string(sp.spectral_radius) + " (" + std::to_string(ts.seconds()) + " s)");
    if (o.rho) {
      const auto r = d.solve(*o.rho);
      out["design"] = design_json(r);
      progress(r.message);
      if (!o.omega && r.omega_certified > 0) omega_sim = r.omega_certified;
    }
    if (o.rho_min) {
      const auto r = d.rho_min(1.0);
      out["rho_min"] = {{"omega", 1.0}, {"rho", r.rho}, {"h", r.h}, {"h_evaluations", r.iterations},
                        {"status", std::string(coevo::to_string(r.status))}, {"seconds", r.seconds}};
      progress(r.message);
    }
    if (o.frontier > 1) {
      const auto f = d.frontier(o.frontier);
      json pts = json::array();
      for (const auto& p : f.points) pts.push_back({{"rho", p.rho}, {"omega", p.omega}, {"h", p.h}});
      out["frontier"] = {{"points", pts}, {"h_evaluations", f.h_evaluations}, {"seconds", f.seconds},
                         {"status", std::string(coevo::to_string(f.status))}};
      progress(f.message);
    }
  }
  // ---- the co-evolution
  bool converged = true;
  if (!o.no_simulate) {
    cd::CoevolutionSettings cs;
    cs.eps = o.tol;
    cs.max_iter = o.max_steps;
    cs.record_trajectory = false;
    const auto method = coevo::gne::method_from_string(o.gne_method);
    if (!method) throw coevo::invalid_input("--gne: expected st, eg or pfb, got '" + o.gne_method + "'");
    cs.method = *method;
    cs.callback = [&](const cd::CoevolutionStep& s) {
      if (me == 0 && !o.quiet && (s.k % 10 == 0))
        std::cerr << "coevo-market-mpi: step " << s.k << "  ||x_{k+1} - x_k|| " << s.step_norm << std::endl;
      return true;
    };
    const cd::VecHandle x0 = cd::state_vector(market.net, 0.0);
    const auto r = cd::run_coevolution(market, omega_sim, x0.get(), cs);
    converged = r.converged;
    out["simulation"] = {{"omega", omega_sim}, {"steps", r.steps}, {"converged", r.converged},
                         {"status", std::string(coevo::to_string(r.status))}, {"message", r.message},
                         {"state_bounds_violated", r.state_bounds_violated},
                         {"first_violation_step", r.first_violation_step},
                         {"gne_iterations", r.total_gne_iterations}, {"products_seconds", r.products_s},
                         {"gne_seconds", r.gne_s}, {"seconds", r.time_s},
                         {"seconds_per_step", r.steps > 0 ? r.time_s / r.steps : 0.0}};
    progress(r.message);
  }
  // peak memory per rank
  const double rss = peak_rss_bytes();
  std::vector<double> all(static_cast<std::size_t>(P));
  MPI_Gather(&rss, 1, MPI_DOUBLE, all.data(), 1, MPI_DOUBLE, 0, comm);
  out["peak_rss_bytes_per_rank"] = all;
  const double ghosts = static_cast<double>(market.net.ghost_entries());
  std::vector<double> all_ghosts(static_cast<std::size_t>(P));
  MPI_Gather(&ghosts, 1, MPI_DOUBLE, all_ghosts.data(), 1, MPI_DOUBLE, 0, comm);
  out["ghost_entries_per_rank"] = all_ghosts;
  out["seconds"] = total.seconds();
  const std::string status = converged ? "ok" : "not_converged";
  out["status"] = status;
  out["message"] = converged ? "done" : "the co-evolution did not converge within --max-steps";
  if (me == 0) {
    if (o.json_out) std::cout << coevo::cli::dump(out) << "\n";
    else std::cout << coevo::cli::dump(out, 2) << "\n";
  }
  return coevo::cli::exit_code_of(market_exit_codes, status);
}

}  // namespace

int main(int argc, char** argv) {
  const bool json_out = coevo::cli::has_flag(argc, argv, "--json");
  cd::Session session(&argc, &argv);
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const bool root = cd::rank(comm) == 0;
  Options o;
  CLI::App app{"The influencer market on the distributed follower network (PETSc/SLEPc, MPI); run under mpiexec"};
  app.footer(coevo::cli::exit_code_footer(market_exit_codes));
  app.allow_extras();  // PETSc options (-ksp_view, -log_view, ...) pass through
  app.add_option("--instance", o.instance, "read the instance from DIR (or a .json file) on rank 0 and scatter it");
  app.add_option("--seed", o.seed, "generator seed, an integer >= 0")->capture_default_str();
  app.add_option("--firms", o.firms, "N, number of firms")->capture_default_str();
  app.add_option("--influencers", o.influencers, "m, number of influencers")->capture_default_str();
  app.add_option("--followers", o.followers, "n_F, number of followers")->capture_default_str();
  app.add_option("--edges", o.edges, "|E|, follower-follower edges")->capture_default_str();
  app.add_option("--alpha", o.alpha, "susceptibility to persuasion")->capture_default_str();
  app.add_option("--tau-rule", o.tau_rule, "full or follower")->capture_default_str();
  app.add_option("--tau-factor", o.tau_factor, "tau = factor / lambda_max")->capture_default_str();
  app.add_option("--generation", o.generation,
                 "replay (every rank generates, keeps its rows; with --generator counter only its rows) or root "
                 "(rank 0 draws, scatters)")
      ->capture_default_str();
  app.add_option("--generator", o.generator,
                 "stream (every rank replays the one-process stream) or counter (each rank draws its own rows: "
                 "the same instance as coevo-market --generator counter)")
      ->capture_default_str();
  app.add_option("--rho", o.rho, "omega*(rho) with its certificate");
  app.add_flag("--rho-min", o.rho_min, "rho_min(omega = 1)");
  app.add_option("--frontier", o.frontier, "the (omega, rho) frontier with this many points");
  app.add_option("--omega", o.omega, "simulate with this omega (default: the certified omega of --rho, else 1)");
  app.add_flag("--no-simulate", o.no_simulate, "design only");
  app.add_option("--gne", o.gne_method, "GNE solver: st (Solodov-Tseng), eg (extragradient), pfb")->capture_default_str();
  app.add_option("--tol", o.tol, "stop when ||x_{k+1} - x_k|| <= tol")->capture_default_str();
  app.add_option("--max-steps", o.max_steps, "maximum co-evolution steps")->capture_default_str();
  app.add_option("--pc", o.pc, "KSP preconditioner of the design's solves: jacobi, gamg, none")->capture_default_str();
  app.add_option("--cg-tol", o.cg_tol, "relative residual of the design's CG solves")->capture_default_str();
  app.add_option("--h-solver", o.h_solver, "the design's solves: ksp (per column) or block-cg")->capture_default_str();
  app.add_option("--eigen", o.eigen, "extreme eigenvalues of A_F: lanczos (one run, SLEPc fallback) or slepc")
      ->capture_default_str();
  app.add_option("--save-matrices", o.save_matrices, "write PREFIX.A.petsc and PREFIX.B.petsc (PETSc binary)");
  app.add_option("--save-instance", o.save_instance,
                 "write the whole market as PREFIX.market, PREFIX.{A,B,x}.petsc (readable with --load-instance, any P)");
  app.add_option("--load-instance", o.load_instance, "read a market written by --save-instance (in parallel)");
  app.add_option("--partition", o.partition,
                 "row order: none (contiguous blocks), auto (PT-Scotch where PETSc has it) or a PETSc "
                 "MatPartitioning type")
      ->capture_default_str();
  app.add_option("--time-products", o.time_products,
                 "time K products with A_F, K VecDot and K VecAXPY (the weak-scaling model's kernels)")
      ->capture_default_str();
  app.add_flag("--json", o.json_out, "print one JSON object on stdout (rank 0)");
  app.add_flag("--quiet", o.quiet, "no progress on stderr");
  try {
    coevo::cli::apply_number_rules(app);  // every numeric flag: a finite decimal number (cli_common.hpp)
    app.parse(argc, argv);
    if (o.seed > static_cast<std::uint64_t>(1) << 62) throw coevo::invalid_input("--seed: expected an integer >= 0");
    if (o.generation != "replay" && o.generation != "root")
      throw coevo::invalid_input("--generation: expected replay or root, got '" + o.generation + "'");
    return run(o, comm);
  } catch (const CLI::CallForHelp&) {
    if (root) std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    return root ? coevo::cli::report("coevo-market-mpi", market_exit_codes, "bad_input", e.what(), json_out)
                : coevo::cli::exit_code_of(market_exit_codes, "bad_input");
  } catch (const coevo::invalid_input& e) {
    return root ? coevo::cli::report("coevo-market-mpi", market_exit_codes, "bad_input", e.what(), json_out)
                : coevo::cli::exit_code_of(market_exit_codes, "bad_input");
  } catch (const coevo::cli::io_error& e) {
    return root ? coevo::cli::report("coevo-market-mpi", market_exit_codes, "io_error", e.what(), json_out)
                : coevo::cli::exit_code_of(market_exit_codes, "io_error");
  } catch (const std::exception& e) {
    if (root) (void)coevo::cli::report("coevo-market-mpi", market_exit_codes, "internal_error", e.what(), json_out);
    MPI_Abort(comm, coevo::cli::exit_code_of(market_exit_codes, "internal_error"));
    return coevo::cli::exit_code_of(market_exit_codes, "internal_error");
  }
}
