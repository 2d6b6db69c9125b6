// The gain designs of issue 20 (coevo/gain, docs/gains.md) as CLI methods, shared by coevo-design
// and coevo-market --methods:
//   per_agent  per-agent omegas K_i = omega_i Kbar_i: max-min (= the scalar design), closest to
//              the nominal gain, max sum omega_i; the certified region for N = 2, 3 (CSV + gnuplot);
//   matrix     the matrix gain of eq:control_opt (min ||K - Kbar||_F, signs, ||K_i|| <= C); with
//              --out the entries of K, Kbar and K - Kbar (CSV i,j,value) and a heat-map gnuplot.
// Each returns one JSON object; a non-Schur A gets the LQR pre-stabilizer H first (reported).
// Kept out of the method registry on purpose (it is being moved; these need the general problem).
#pragma once
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <ostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/gain/gain.hpp"
#include "coevo/problem/problem.hpp"

namespace gain_cli {

using gjson = nlohmann::json;

inline bool is_gain_method(const std::string& name) { return name == "per_agent" || name == "matrix"; }
inline constexpr const char* kHelp =
    "per_agent (per-agent omegas: max-min, closest, max-sum; region plot for N = 2, 3), matrix (the matrix gain "
    "K of eq:control_opt)";

struct Options {
  double rho = 0.0;       ///< 0: the first rho of the 0.01 grid where the diagonal certifies omega >= 0.01
  std::string out;        ///< region / matrix CSV, gnuplot, PNG here (empty: none)
  bool plots = true;      ///< run gnuplot when present
  bool simulate = true;   ///< verify_gain's co-evolution run (state-dependent rows void th:stability's cover)
  bool sdp = true;        ///< verify_gain's SDP (n <= 80)
  std::function<void(const std::string&)> log = [](const std::string&) {};
};

namespace detail {

inline gjson num(double v) { return std::isfinite(v) ? gjson(v) : gjson(nullptr); }
inline gjson vec(const coevo::Vec& v) {
  gjson a = gjson::array();
  for (coevo::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}
inline gjson rows(const coevo::Mat& M) {
  gjson r = gjson::array();
  for (coevo::Index i = 0; i < M.rows(); ++i) r.push_back(vec(M.row(i).transpose()));
  return r;
}
inline gjson certificate(const coevo::gain::GainCertificate& c) {
  return {{"certified", c.certified}, {"ratio", num(c.ratio)}, {"eta", c.eta}, {"theta", c.theta}, {"h", num(c.h)},
          {"backing", coevo::certificate::to_string(c.backing)}, {"message", c.message}};
}
inline gjson verification(const coevo::gain::GainVerification& v) {
  return {{"kyp_check", v.kyp_check},         {"sdp_run", v.sdp_run},
          {"sdp_verified", v.sdp_verified},   {"sdp_margin", num(v.sdp_margin)},
          {"mi_lambda_max", num(v.mi_lambda_max)}, {"X_lambda_min", num(v.X_lambda_min)},
          {"simulated", v.simulated},         {"converged", v.converged},
          {"observed_rate", num(v.observed_rate)}, {"stability_bound_holds", v.bound_holds},
          {"state_constraint_active", v.state_constraint_active}, {"steps", v.steps},
          {"message", v.message}};
}

// the rho of the exact method's grid rule (first k 0.01 > sr with omega* >= 0.01)
inline double grid_rho(const coevo::gain::GainModel& g, double sr) {
  for (int k = std::max(1, static_cast<int>(std::floor(sr / 0.01)) + 1); k <= 100; ++k) {
    const double rho = k * 0.01;
    if (rho <= sr) continue;
    const coevo::gain::PerAgentCertifier c(g, rho);
    if (c.ray(coevo::Vec::Ones(g.N())) >= 0.01) return rho;
  }
  return 0.0;
}

// the entries of M as CSV "i,j,value" (1-based, row-major: one scan line per row of M)
inline void write_entries_csv(const coevo::Mat& M, std::ostream& out) {
  out << "i,j,value\n";
  out.precision(17);
  for (coevo::Index i = 0; i < M.rows(); ++i)
    for (coevo::Index j = 0; j < M.cols(); ++j) out << i + 1 << ',' << j + 1 << ',' << M(i, j) << '\n';
}

// K, Kbar and K - Kbar side by side as heat maps (x = column j, y = row i, row 1 on top), each on a
// colour range symmetric about 0 (white) at its largest |entry|
inline std::string matrix_gnuplot_script(const coevo::Mat& K, const coevo::Mat& Kbar, double rho) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1500,520\nset output 'gain_matrix.png'\nset datafile separator ','\n"
    << "set xrange [0.5:" << K.cols() + 0.5 << "]\nset yrange [" << K.rows() + 0.5 << ":0.5]\n"
    << "set xlabel 'j'\nset ylabel 'i'\nset palette defined (-1 'blue', 0 'white', 1 'red')\n"
    << "set multiplot layout 1,3 title 'matrix gain at rho = " << rho << "'\n";
  g.precision(17);
  const char* files[] = {"gain_matrix_K.csv", "gain_matrix_K_nominal.csv", "gain_matrix_K_minus_K_nominal.csv"};
  const char* titles[] = {"K", "K_{nominal}", "K - K_{nominal}"};
  const double amax[] = {K.cwiseAbs().maxCoeff(), Kbar.cwiseAbs().maxCoeff(), (K - Kbar).cwiseAbs().maxCoeff()};
  for (int k = 0; k < 3; ++k) {
    const double a = amax[k] > 0 ? amax[k] : 1.0;
    g << "set cbrange [" << -a << ":" << a << "]\nset title '" << titles[k] << "'\n"
      << "plot '" << files[k] << "' using 2:1:3 skip 1 with image notitle\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

inline void run_gnuplot(const std::filesystem::path& dir, const std::string& stem, const Options& o) {
  if (!o.plots || std::system("command -v gnuplot > /dev/null 2>&1") != 0) return;
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot " + stem + ".gp > " + stem + ".log 2>&1";
  if (std::system(cmd.c_str()) != 0) o.log("gnuplot failed on " + stem + ".gp (see " + stem + ".log)");
}

}  // namespace detail

/// Runs one gain method on the problem. Throws coevo::invalid_input for an unknown name or bad data.
inline gjson run(const std::string& name, coevo::problem::Problem pb, const Options& o) {
  namespace gn = coevo::gain;
  coevo::Timer timer;
  gjson j{{"method", name}};
  auto props = pb.validate();
  if (!props.schur && !pb.H) {
    const auto s = gn::prestabilize(pb.A, pb.B);
    o.log(name + ": " + s.message);
    j["prestabilizer"] = {{"status", std::string(coevo::to_string(s.status))}, {"message", s.message},
                          {"spectral_radius_before", s.spectral_radius_before},
                          {"spectral_radius_after", s.spectral_radius_after}};
    if (s.status != coevo::Status::Solved) {
      j["status"] = "not_applicable";
      j["message"] = "A is not Schur and no pre-stabilizing H was found: " + s.message;
      return j;
    }
    pb.H = s.H;
    props = pb.validate();
  }
  const gn::GainModel g(pb);
  const double rho = o.rho > 0 ? o.rho : detail::grid_rho(g, props.spectral_radius);
  if (!(rho > 0)) {
    j["status"] = "no_design";
    j["message"] = "no rho < 1 on the grid certifies omega >= 0.01 on the diagonal";
    j["time_s"] = timer.seconds();
    return j;
  }
  j["rho"] = rho;
  gn::VerifySettings vs;
  vs.simulate = o.simulate;
  vs.max_steps = 5000;  // rho near 1 (thermal network: 0.98) needs ~700 steps to eps = 1e-11
  vs.sdp = o.sdp;
  if (name == "per_agent") {
    const gn::PerAgentCertifier c(g, rho);
    const auto mm = gn::design_max_min(c);
    const auto cl = gn::design_closest(c);
    const auto ws = gn::design_max_weighted(c, coevo::Vec::Ones(g.N()));
    gjson d = gjson::object();
    for (const auto* r : {&mm, &cl, &ws})
      d[coevo::gain::to_string(r->objective)] = {{"omega", detail::vec(r->omega)},
                                                 {"distance", r->distance},
                                                 {"status", std::string(coevo::to_string(r->status))},
                                                 {"ray_searches", r->ray_searches},
                                                 {"time_s", r->seconds},
                                                 {"certificate", detail::certificate(r->certificate)}};
    j["designs"] = d;
    j["distance_scalar"] = mm.distance;
    j["distance"] = cl.distance;
    j["found"] = cl.certificate.certified;
    const auto v = gn::verify_gain(g, g.per_agent_gain(cl.omega), rho, cl.certificate, vs);
    j["verification_closest"] = detail::verification(v);
    if (!o.out.empty() && (g.N() == 2 || g.N() == 3)) {
      const int pts = g.N() == 2 ? 181 : 31;
      const auto reg = gn::certified_region(c, pts);
      const std::filesystem::path dir(o.out);
      auto f = coevo::cli::open_output(dir / "gain_region.csv");
      gn::write_region_csv(reg, g.N(), pts, f);
      f.close();
      coevo::cli::open_output(dir / "gain_region.gp") << gn::region_gnuplot_script(g.N(), "gain_region.csv", "gain_region.png", rho);
      detail::run_gnuplot(dir, "gain_region", o);
      j["region_csv"] = (dir / "gain_region.csv").string();
    }
    std::ostringstream os;
    os << "per_agent at rho " << rho << ": closest ||K - Kbar||_F = " << cl.distance << " (scalar " << mm.distance << ")";
    j["summary"] = os.str();
  } else if (name == "matrix") {
    const auto r = gn::design_matrix(g, rho);
    j["K"] = detail::rows(r.K);
    j["distance"] = r.distance;
    j["distance_2"] = r.distance_2;
    j["distance_scalar"] = r.distance_scalar;
    j["omega_scalar"] = r.omega_scalar;
    j["C"] = r.C;
    j["found"] = r.certificate.certified;
    j["outer_iterations"] = r.outer_iterations;
    j["cuts"] = r.cuts;
    j["history"] = r.history;
    j["start"] = coevo::gain::to_string(r.start);
    j["distance_start"] = r.distance_start;
    j["distance_closest"] = detail::num(r.distance_closest);
    j["runs"] = r.runs;
    j["certify_calls"] = r.certify_calls;
    j["timing"] = {{"resolvent_s", r.timing.resolvent_s}, {"start_s", r.timing.start_s}, {"cuts_s", r.timing.cuts_s},
                   {"line_search_s", r.timing.line_search_s}, {"certify_s", r.timing.certify_s}};
    j["certificate"] = detail::certificate(r.certificate);
    j["message"] = r.message;
    j["verification"] = detail::verification(gn::verify_gain(g, r.K, rho, r.certificate, vs));
    if (!o.out.empty()) {
      const std::filesystem::path dir(o.out);
      const coevo::Mat* mats[] = {&r.K, &g.Kbar()};
      const char* names[] = {"gain_matrix_K.csv", "gain_matrix_K_nominal.csv"};
      for (int k = 0; k < 2; ++k) {
        auto f = coevo::cli::open_output(dir / names[k]);
        detail::write_entries_csv(*mats[k], f);
      }
      {
        auto f = coevo::cli::open_output(dir / "gain_matrix_K_minus_K_nominal.csv");
        detail::write_entries_csv(r.K - g.Kbar(), f);
      }
      {
        auto f = coevo::cli::open_output(dir / "gain_matrix.gp");
        f << detail::matrix_gnuplot_script(r.K, g.Kbar(), rho);
      }
      detail::run_gnuplot(dir, "gain_matrix", o);
      j["matrix_csv"] = {{"K", (dir / names[0]).string()}, {"K_nominal", (dir / names[1]).string()},
                         {"difference", (dir / "gain_matrix_K_minus_K_nominal.csv").string()}};
      j["matrix_gnuplot"] = (dir / "gain_matrix.gp").string();
    }
    std::ostringstream os;
    os << "matrix at rho " << rho << ": ||K - Kbar||_F = " << r.distance << " (scalar " << r.distance_scalar << ")";
    j["summary"] = os.str();
  } else {
    throw coevo::invalid_input("gain method '" + name + "' (available: per_agent, matrix)");
  }
  j["status"] = j.value("found", false) ? "ok" : "no_design";
  j["time_s"] = timer.seconds();
  o.log(j["summary"].get<std::string>() + " [" + std::to_string(timer.seconds()) + " s]");
  return j;
}

}  // namespace gain_cli
