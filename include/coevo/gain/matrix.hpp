// The matrix gain of eq:control_opt (issue 20, docs/gains.md section 3):
//
//   min ||K - Kbar||_F  s.t.  sign(K_ij) = sign(Kbar_ij) (K >= 0 for Kbar >= 0), ||K_i||_2 <= C,
//                             and the certificate of Theorem th:stability at rho:
//                             theta(K) h_K(rho) <= eta(K)      (gain/certify.hpp).
//
// Method (sequential convex restriction, every iterate verified):
//  * start: the scalar design omega* Kbar (per-agent max-min = prop:controller-omega-BMI) or the
//    per-agent closest point Kbar diag(omega), both certified. MatrixStart::Auto (the default) runs
//    from the scalar start and, when that result is farther from Kbar than the per-agent closest
//    point, again from that point, and keeps the closer certified result: never farther from Kbar
//    than the scalar design, the per-agent closest point, or the scalar-start run;
//  * outer step k at a certified K_k: fix theta_bar = theta(K_k) and eta_k = eta(K_k), and let
//        C_k = { K : signs, ||K_i|| <= C, theta(K) <= theta_bar,
//                lambda_min(L_k(K)) >= eta_k,  h_K(rho) <= gamma_k },
//    gamma_k = max(h_{K_k}, (1 - margin) eta_k / theta_bar), L_k the linearization of
//    sym dF/dy at K_k (exact at K_k; a Loewner lower bound of dF/dy when all Q_i are equal,
//    since dF/dy(K) - L_k(K) = (B dK)' Q (B dK) >= 0). Every constraint is convex in K (norms of
//    linear maps, lambda_min of an affine map); K_k is in C_k, so the projection K_cp of Kbar onto
//    C_k is no farther from Kbar than K_k is;
//  * the projection is computed by Kelley's cutting planes: project Kbar onto the polyhedron of
//    the cuts so far (gne::PolyhedralProjector, exact QP), separate at the projection with the
//    peak frequency of h (two-point formula, or the level-set iteration of the exact design) and
//    the top singular vectors (a cut Re(u^H G(z) B K v) <= gamma is valid for C_k since
//    ||M|| >= Re(u^H M v) for unit u, v), the top singular pairs of K_i, dF/dx, and the bottom
//    eigenvector of L_k;
//  * acceptance: K(t) = K_k + t (K_cp - K_k), t = 1 or the largest t found by bisection on the
//    estimated ratio theta h / eta <= 1 - screen (h from the resolvent prepared once per rho,
//    m x m work), then the rigorous certificate (certify_gain: exact eta(K), theta(K), the exact
//    design's certificate) at that t, t shrunk if it fails: only certified points are accepted. ||K(t) - Kbar|| <= ||K_k - Kbar|| by convexity: the distance never increases, and the
//    scalar design is never beaten by a worse K. Stop when a step gains less than improvement_tol.
//    Each outer step also tries the splits theta_bar = f theta(K_k) (f = 1.25, 0.8) and keeps the
//    closest certified point of all.
//
//   coevo::gain::GainModel g(pb);
//   auto r = coevo::gain::design_matrix(g, 0.9);          // r.K, r.distance, r.certificate
#pragma once
#include <functional>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coevo/gain/per_agent.hpp"

namespace coevo::gain {

struct MatrixInfo {
  int outer = 0;
  int cuts = 0;
  double distance = 0.0;  ///< ||K_k - Kbar||_F after the step
  double step = 0.0;      ///< accepted t
};

/// Where the sequential restriction starts.
enum class MatrixStart {
  Scalar,           ///< omega* Kbar (the scalar design)
  PerAgentClosest,  ///< the per-agent closest point when certified and closer, else the scalar one
  Auto              ///< Scalar; then PerAgentClosest when the per-agent point is closer than that result
};
[[nodiscard]] std::string to_string(MatrixStart s);

struct MatrixSettings {
  MatrixStart start_from = MatrixStart::Auto;
  ThetaMode theta = ThetaMode::Exact;
  /// ||K_i||_2 <= C; 0 means max_i ||Kbar_i||_2 (the nominal gain satisfies it; 1 for Kbar_i = I).
  double C = 0.0;
  /// sign(K_ij) as sign(Kbar_ij) (K_ij >= 0 where Kbar_ij >= 0: eq:control_opt's [K_i]_hk >= 0).
  bool sign_constraints = true;
  int max_outer = 25;
  int max_cuts = 300;        ///< cutting-plane rounds per outer step
  double cut_tol = 1e-7;     ///< largest relative violation accepted at the projection
  double margin = 1e-5;      ///< gamma_k = (1 - margin) eta_k / theta_bar
  /// The line search accepts t when the estimated ratio is <= 1 - screen before it asks for the
  /// rigorous certificate (which needs slack: ExactSettings::certificate_margin = 1e-6).
  double screen = 3e-6;
  int certify_attempts = 4;  ///< rigorous certificates per outer step (t shrunk after a failure)
  double improvement_tol = 1e-7;  ///< relative decrease of the distance below which it stops
  int line_search_steps = 20;
  /// Splits of the budget per outer step: theta_bar = f theta(K_k), gamma = (1 - margin) eta_k /
  /// theta_bar. f = 1 is the step with K_k in C_k; the others trade theta against h.
  std::vector<double> theta_splits{1.0, 1.25, 0.8};
  PerAgentSettings start;    ///< the scalar start (its theta is overridden by `theta`)
  certificate::ExactSettings exact;
  bool verbose = false;
  std::ostream* log = nullptr;
  std::function<bool(const MatrixInfo&)> callback;  ///< per outer step; false: Status::Interrupted

  [[nodiscard]] std::optional<std::string> validate() const;
};

struct MatrixResult {
  Status status = Status::Unsolved;  ///< Solved when K is certified (the scalar start at worst)
  std::string message;
  Mat K;                   ///< m x p
  double distance = 0.0;   ///< ||K - Kbar||_F
  double distance_2 = 0.0; ///< ||K - Kbar||_2
  double omega_scalar = 0.0;    ///< the scalar start omega (per-agent max-min, certified)
  double distance_scalar = 0.0; ///< ||omega_scalar Kbar - Kbar||_F
  double C = 0.0;               ///< the norm bound used
  GainCertificate certificate;  ///< at K
  int outer_iterations = 0;
  int cuts = 0;
  int certify_calls = 0;
  std::vector<double> history;  ///< distance after each accepted outer step (start first)
  MatrixStart start = MatrixStart::Scalar;  ///< the start of the returned K (Scalar or PerAgentClosest)
  double distance_start = 0.0;              ///< ||K_0 - Kbar||_F of that start
  double distance_closest = std::numeric_limits<double>::quiet_NaN();  ///< per-agent closest point (when computed)
  int runs = 1;                             ///< restrictions run (Auto: 2 when the second start was tried)
  /// Where the time went: the starts (per-agent certifier set-up with the resolvent, max-min,
  /// closest), the cutting planes (separation + QP), the screened line searches, the rigorous
  /// certificates (certify_gain, start included).
  struct Timing {
    double resolvent_s = 0.0;
    double start_s = 0.0;
    double cuts_s = 0.0;
    double line_search_s = 0.0;
    double certify_s = 0.0;
  } timing;
  double seconds = 0.0;
};

/// Throws coevo::invalid_input for rho outside (0, 1], bad settings, R_i not positive definite.
[[nodiscard]] MatrixResult design_matrix(const GainModel& model, double rho, const MatrixSettings& settings = {});

}  // namespace coevo::gain
