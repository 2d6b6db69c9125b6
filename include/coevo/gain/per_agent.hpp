// Per-agent light-touch gains K_i = omega_i Kbar_i, omega in [0, 1]^N (issue 20, docs/gains.md
// section 2): the certified set of omega vectors at a rate rho, its boundary along rays, and three
// designs on it.
//
// With D = diag(omega_i I_{p_i}) and K = Kbar D (gain/certify.hpp):
//   h(D) = sup_z ||(rho z I - A)^{-1} B Kbar D||,  theta(D) = ||D T0|| (T0 = dF/dx(Kbar)),
//   eta(D) = lambda_min(sym(D Phi0 D) + blkdiag(R_i)),  Phi0 = [Kbar_i' P_i Kbar_j],
// and omega is certified iff rho > sr(A) and r(omega) = theta(D) h(D) / eta(D) <= 1. Along a ray
// omega = t d, theta and h are linear in t and eta(t) = lambda_min(t^2 S + R) is concave in
// s = t^2 with eta(0) > 0, so r(t d) = t^2 c(d) / eta(s) is strictly increasing: the certified set
// is star-shaped about 0 and each ray crosses the boundary once (t*(d), found by Illinois regula falsi).
// For tied omegas (d = 1) r is the scalar design's condition theta_hat omega^2 h <= eta(omega)
// (prop:controller-omega-BMI with exact theta_hat), so max_min equals it (tested to 1e-8).
//
//   coevo::gain::GainModel g(pb);
//   coevo::gain::PerAgentCertifier c(g, 0.9);
//   auto a = coevo::gain::design_max_min(c);               // the scalar design, a.omega
//   auto b = coevo::gain::design_closest(c);               // min ||K - Kbar||_F
//   auto region = coevo::gain::certified_region(c, 64);    // N = 2 or 3: boundary points
#pragma once
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/gain/certify.hpp"

namespace coevo::gain {

/// One step of a design (callback / verbose line).
struct PerAgentInfo {
  int iteration = 0;
  double objective = 0.0;
  double step = 0.0;
  Vec omega;
};

struct PerAgentSettings {
  ThetaMode theta = ThetaMode::Exact;
  /// The ray search stops when its bracket on t is below ray_tol * t (relative).
  double ray_tol = 1e-14;
  /// The returned omega is (1 - certificate_margin) times the boundary point, so that the
  /// rigorous certificate (which needs slack) holds; retried with 10x the margin up to 3 times.
  double certificate_margin = 1e-5;
  /// Compass search over ray directions (max_weighted, closest): initial and final step.
  double initial_step = 0.25;
  double step_tol = 1e-5;
  int max_ray_searches = 4000;
  certificate::ExactSettings exact;
  /// House conventions (core/log.hpp): one line per improving step; callback returning false
  /// stops with Status::Interrupted (the best point so far is returned, certified).
  bool verbose = false;
  std::ostream* log = nullptr;
  std::function<bool(const PerAgentInfo&)> callback;

  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The certificate test for omega vectors at a fixed rho. Everything except the level-set
/// evaluations of a non-symmetric A is p x p work per test: (rho I -+ A)^{-1} B is computed once
/// (symmetric A; gain::Resolvent) and h(D) = max_+- sqrt(lambda_max(R_+- Kbar D^2 Kbar' R_+-')) is
/// m x m work.
class PerAgentCertifier {
 public:
  /// Throws coevo::invalid_input for rho outside (0, 1], invalid settings, eta(Kbar D) <= 0 at
  /// omega = 0 (every R_i must be positive definite).
  PerAgentCertifier(const GainModel& model, double rho, PerAgentSettings settings = {});

  /// r(omega) = theta h / eta at K = Kbar diag(omega) (+inf when rho <= sr(A) or eta <= 0).
  [[nodiscard]] double ratio(const Vec& omega) const;
  /// t*(d) = sup{t in [0, 1 / max_i d_i] : r(t d) <= 1} (d >= 0, not zero).
  [[nodiscard]] double ray(const Vec& d) const;
  /// The rigorous certificate at K = Kbar diag(omega).
  [[nodiscard]] GainCertificate certify(const Vec& omega) const;

  [[nodiscard]] const GainModel& model() const { return *m_model; }
  [[nodiscard]] double rho() const { return m_rho; }
  /// The resolvent at rho prepared once (W_+- = (rho I -+ A)^{-1} B), shared with design_matrix.
  [[nodiscard]] const Resolvent& resolvent() const { return m_res; }
  /// Set-up time (the resolvent's solves dominate).
  [[nodiscard]] double setup_seconds() const { return m_setup_seconds; }
  [[nodiscard]] const PerAgentSettings& settings() const { return m_settings; }
  [[nodiscard]] long ratio_evaluations() const { return m_evaluations; }
  /// ||Kbar diag(omega) - Kbar||_F = sqrt(sum_i (1 - omega_i)^2 ||Kbar_i||_F^2).
  [[nodiscard]] double distance(const Vec& omega) const;

 private:
  [[nodiscard]] double h_of(const Vec& omega) const;
  const GainModel* m_model;
  double m_rho;
  PerAgentSettings m_settings;
  bool m_stable = true;
  Resolvent m_res;
  std::vector<Mat> m_KKt;   // Kbar_i Kbar_i' (m x m): Kbar D^2 Kbar' = sum_i omega_i^2 Kbar_i Kbar_i'
  Mat m_A_dense, m_BKbar;   // general A
  Mat m_TT, m_Phi0;         // T0 T0', dF/dy(Kbar) - R
  Vec m_BK_norm;            // ||B Kbar_i|| (paper bound)
  Vec m_Kbar_norm2;         // ||Kbar_i||_F^2
  mutable long m_evaluations = 0;
  double m_setup_seconds = 0.0;
};

enum class PerAgentObjective {
  MaxMin,           ///< max min_i omega_i (the diagonal: the scalar design)
  MaxWeighted,      ///< max sum_i w_i omega_i
  ClosestToNominal  ///< min ||K - Kbar||_F (omega = 1 when certified)
};
[[nodiscard]] std::string to_string(PerAgentObjective o);

struct PerAgentResult {
  Status status = Status::Unsolved;  ///< Solved when the returned omega is certified
  std::string message;
  PerAgentObjective objective = PerAgentObjective::MaxMin;
  Vec omega_boundary;  ///< the design's point on the (estimated) boundary
  Vec omega;           ///< returned, certified: (1 - margin) omega_boundary
  double value = 0.0;  ///< objective at omega_boundary (min_i omega_i, w' omega, or the distance)
  double distance = 0.0;  ///< ||K - Kbar||_F at omega
  GainCertificate certificate;
  int ray_searches = 0;
  long ratio_evaluations = 0;
  double seconds = 0.0;
};

[[nodiscard]] PerAgentResult design_max_min(const PerAgentCertifier& c);
/// w >= 0, not zero, size N. Compass search over ray directions from the diagonal, w and the
/// coordinate directions: a local maximum of a nonconvex problem (docs/gains.md).
[[nodiscard]] PerAgentResult design_max_weighted(const PerAgentCertifier& c, const Vec& w);
[[nodiscard]] PerAgentResult design_closest(const PerAgentCertifier& c);

/// Boundary points t*(d) d of the certified set: N = 2: `points` rays, angles 0..pi/2; N = 3: a
/// points x points grid of directions on the unit sphere's positive octant (rows of the grid in
/// order, for gnuplot's splot). Throws invalid_input for other N or points < 2.
struct RegionPoint {
  Vec direction;
  double t = 0.0;
  Vec omega;
};
[[nodiscard]] std::vector<RegionPoint> certified_region(const PerAgentCertifier& c, int points);
/// CSV (header omega_1,...,omega_N) with a blank line after each grid row for N = 3.
void write_region_csv(const std::vector<RegionPoint>& region, Index N, int points, std::ostream& out);
/// A gnuplot script that draws `csv` into `png` (N = 2: the boundary curve and the diagonal;
/// N = 3: the boundary surface).
[[nodiscard]] std::string region_gnuplot_script(Index N, const std::string& csv, const std::string& png, double rho);

}  // namespace coevo::gain
