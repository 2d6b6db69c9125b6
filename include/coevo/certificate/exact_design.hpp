// Exact frequency-domain (KYP / bounded-real) light-touch design.
//
// For fixed (omega, rho) the LMI eq:LMI_test is homogeneous in (X, lambda), so lambda = 1, and it
// is the discrete-time bounded-real lemma for (A / rho, omega Bbar / rho, c omega I) with
// c = theta_hat / eta(omega). It is feasible iff rho > spectral radius(A) and
//
//     theta_hat * omega^2 * h(rho) <= eta(omega),   h(rho) = sup_{|z|=1} ||(rho z I - A)^{-1} Bbar||,
//
// with Bbar = [B ... B] (N copies), so h = sqrt(N) sup ||(rho z I - A)^{-1} B||. The derivation is
// in docs/exact-design.md. Symmetric A: h is attained at z = +1 or z = -1 (two solves with
// rho I -+ A). General A: level-set iteration on the discrete-time symplectic pencil.
//
//   coevo::certificate::ExactDesigner d;                 // settings optional
//   d.setup(A_F, B_F, N, theta_hat, eta);                // A_F dense or sparse, eta(omega)
//   auto r = d.solve(0.9);                               // omega*(0.9), certificate, timings
//   auto f = d.frontier(50);                             // the (omega, rho) frontier
//   auto m = d.rho_min(1.0);                             // smallest rho with omega = 1
//
// The designer is a template on its scalar S: ExactDesigner = BasicExactDesigner<double>, and
// BasicExactDesigner<long double> runs the dense path (dense A: two-point Cholesky solves, level
// sets, sweeps, omega*, the Riccati/LMI certificate (a) and the frequency bound (b), with the
// rounding allowances of S) in extended precision. The sparse path (CHOLMOD, block CG and the
// Lanczos runs with their AVX2 row kernels, coevo/linalg/) is double only by nature: the sparse
// setup() exists for S = double only. rho_min and frontier bracket rho in double
// (certificate/search.hpp) with h(rho) evaluated in S. Both scalars are compiled in libcoevo
// (src/certificate/exact_design_*.cpp); the definitions are in detail/exact_design_impl.hpp, for
// users who want another scalar.
#pragma once
#include <concepts>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/scalar_types.hpp"
#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"

namespace coevo::certificate {

/// eta(omega): the game's strong-monotonicity constant at gain omega (Standing Assumption
/// standing:strong_monotonicity). Must be positive on [0, 1]. The design assumes
/// omega^2 / eta(omega) is increasing on [0, 1] (true when eta is concave in omega^2, as
/// lambda_min of omega^2 S + D is; checked on a grid, see ExactSettings::monotonicity_checks).
template <typename S>
using BasicEtaFunction = std::function<S(S)>;
using EtaFunction = BasicEtaFunction<double>;

/// A constant eta (c = theta_hat / eta does not depend on omega).
inline EtaFunction constant_eta(double eta) {
  return [eta](double) { return eta; };
}

/// How h(rho) is evaluated.
enum class HMethod {
  Auto,      ///< TwoPoint for symmetric A, LevelSet for general dense A
  TwoPoint,  ///< symmetric A only: h = sqrt(N) max(||(rho I - A)^{-1} B||, ||(rho I + A)^{-1} B||)
  LevelSet,  ///< general dense A: level sets of the symplectic pencil (Bruinsma-Steinbuch)
  Sweep      ///< general dense A: adaptive frequency sweep with a rigorous bracket
};

/// How the solves with rho I -+ A are done (two-point formula).
enum class SolveMethod {
  Auto,     ///< Dense for dense A; Cholmod when predicted fill is modest, BlockCg otherwise
  Dense,    ///< dense Cholesky (LLT)
  Cholmod,  ///< sparse Cholesky, coevo::linalg::CholmodLLT
  BlockCg   ///< conjugate gradients on the n x m block (one sparse product per iteration)
};

/// What backs a reported omega.
enum class Backing {
  None,           ///< nothing certified (see the message)
  RiccatiLmi,     ///< (a) X from the bounded-real Riccati equation; eq:LMI_test checked by Cholesky
  FrequencyBound  ///< (b) rigorous upper bounds on h(rho) and the spectral radius
};

[[nodiscard]] std::string to_string(HMethod m);
[[nodiscard]] std::string to_string(SolveMethod m);
[[nodiscard]] std::string to_string(Backing b);

struct ExactSettings {
  HMethod h_method = HMethod::Auto;
  SolveMethod solve_method = SolveMethod::Auto;
  /// Auto picks CHOLMOD when predicted nnz(L) <= fill_ratio_max * nnz(lower triangle of A).
  double fill_ratio_max = 30.0;
  /// Auto skips the CHOLMOD symbolic analysis (and takes block CG) above this n: the analysis
  /// of a 10^6-node random graph alone costs minutes.
  Index cholmod_analyze_max_n = 200000;
  /// Block CG deflates the top Ritz vector of A (second Lanczos pass) for rho I - A; off by
  /// default: on the case-study graphs it was slower than Jacobi-preconditioned CG.
  bool cg_deflation = false;
  /// Relative residual target of block CG, ||R||_F / ||B||_F.
  double cg_tol = 1e-12;
  int cg_max_iter = 20000;
  /// Relative gap of the level-set iteration (stops when upper/lower - 1 <= level_set_tol).
  double level_set_tol = 1e-13;
  int level_set_max_iter = 60;
  /// Tolerance on | |z| - 1 | for a pencil eigenvalue to count as lying on the unit circle.
  double unit_circle_tol = 1e-6;
  /// Frequency sweep: initial grid on [0, pi], evaluation budget, target relative bracket.
  int sweep_points = 64;
  int sweep_max_evaluations = 20000;
  double sweep_rel_gap = 1e-6;
  /// Root finding for omega*(rho) and rho_min(omega): relative tolerance on the argument.
  double root_tol = 1e-15;
  int root_max_iter = 200;
  /// Grid points on which omega^2 / eta(omega) is checked to be increasing (0: no check).
  int monotonicity_checks = 16;
  /// Build and check a certificate in solve().
  bool certify = true;
  /// Largest n for the Riccati/LMI certificate (a); above it the frequency bound (b) is used.
  Index riccati_max_n = 400;
  /// Certificates are built at omega_c < omega* with theta_hat omega_c^2 h = (1 - margin) eta.
  double certificate_margin = 1e-6;
  /// Extra margin of the Riccati certificate (a): -M(X) - riccati_lmi_margin * max|M_ij| I must
  /// be proven positive definite. The proof already covers the rounding of forming M from
  /// (A, X) (rigorous entrywise bound) and of the Cholesky, so 0 (the default) is rigorous.
  double riccati_lmi_margin = 0.0;
  /// The Riccati certificate (a) must hold with riccati_safety (>= 1) times the rigorous rounding
  /// allowances (formation error and Cholesky), so that a claim never sits within a few roundings
  /// of failing: an independent re-check (another order of operations, another build, the
  /// Frobenius-norm allowances of an eigenvalue test) then proves it too. Otherwise the
  /// better-centred X is tried (docs/exact-design.md section 6).
  double riccati_safety = 1e3;
  /// rho_min and the frontier on the block-CG path (large sparse symmetric A) evaluate h(rho) from
  /// one block Lanczos run shared by all rho (block Gauss quadrature of B^T (rho I -+ A)^{-2} B,
  /// docs/exact-design.md section 5), extended until the estimate at each rho changes by at most
  /// krylov_tol (relative) over 5 block steps; then checked against explicit block-CG solves at
  /// the smallest and the largest rho (relative difference <= krylov_check_tol, else every point
  /// is recomputed by explicit solves). solve(rho) and its certificates always use explicit solves.
  bool krylov_frontier = true;
  double krylov_tol = 1e-11;
  int krylov_max_steps = 400;
  double krylov_check_tol = 1e-8;
  /// Lanczos iterations for the extreme eigenvalues of a sparse symmetric A.
  int lanczos_max_iter = 3000;
  double lanczos_tol = 1e-13;
  /// Tolerance for treating A as symmetric (relative to max |A_ij|).
  double symmetry_tol = 1e-13;

  bool operator==(const ExactSettings&) const = default;
  /// The first bad field and its value, or nothing.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// Spectral information of A. setup() computes the cheap parts (symmetry, sign pattern, the
/// certified Gershgorin enclosure); for a sparse A the Lanczos estimates (spectral_radius,
/// lambda_max, lambda_min) are computed on demand: by spectral(), rho_min(), frontier(), or when a
/// certificate or the Schur check needs more than Gershgorin proves (docs/exact-design.md section 5).
template <typename S>
struct BasicSpectralInfo {
  S spectral_radius = std::numeric_limits<S>::quiet_NaN();  ///< estimate (dense: eig)
  S lambda_max = std::numeric_limits<S>::quiet_NaN();       ///< symmetric A only
  S lambda_min = std::numeric_limits<S>::quiet_NaN();       ///< symmetric A only
  /// The estimates above are set (dense A: always; sparse A: once the Lanczos run was needed).
  bool estimated = false;
  /// Certified enclosure of the spectrum of a symmetric A: lambda_min_lower <= lambda_min(A) and
  /// lambda_max(A) <= lambda_max_upper (Gershgorin discs with the rounding allowance of their
  /// sums). ||A||_2 <= max(|lambda_min_lower|, |lambda_max_upper|). NaN for non-symmetric A.
  S lambda_min_lower = std::numeric_limits<S>::quiet_NaN();
  S lambda_max_upper = std::numeric_limits<S>::quiet_NaN();
  bool symmetric = false;
  bool nonnegative = false;  ///< A >= 0 entrywise (then sr = lambda_max for symmetric A)
  bool metzler = false;      ///< off-diagonal of A >= 0
  int lanczos_iterations = 0;
  double seconds = 0.0;          ///< setup (symmetry, enclosure, method choice, eta checks)
  double lanczos_seconds = 0.0;  ///< the on-demand Lanczos run (sparse A), 0 if not run
};
using SpectralInfo = BasicSpectralInfo<double>;

/// One evaluation of h(rho).
template <typename S>
struct BasicHEvaluation {
  S rho = 0;
  S h = std::numeric_limits<S>::quiet_NaN();        ///< +inf when rho <= spectral radius
  S h_lower = std::numeric_limits<S>::quiet_NaN();  ///< bracket (level set / sweep)
  S h_upper = std::numeric_limits<S>::quiet_NaN();
  HMethod method = HMethod::Auto;
  SolveMethod solve_method = SolveMethod::Auto;
  bool stable = false;         ///< rho > spectral radius was established by the solves
  int iterations = 0;          ///< level-set iterations, sweep evaluations or CG iterations
  S residual = 0;              ///< largest relative residual of the solves (two-point)
  S residual_abs = 0;          ///< largest ||B - (rho I -+ A) Y||_F (two-point)
  double predicted_fill = 0.0; ///< CHOLMOD predicted nnz(L) (0 if not analyzed)
  double seconds = 0.0;
};
using HEvaluation = BasicHEvaluation<double>;

template <typename S>
struct BasicExactResult {
  Status status = Status::Unsolved;
  std::string message;
  S rho = 0;
  S omega = 0;  ///< omega*(rho): largest omega in [0, 1] with the frequency condition
  S h = std::numeric_limits<S>::quiet_NaN();
  /// omega backed by the certificate (<= omega; omega itself when omega* = 1 with slack).
  S omega_certified = 0;
  Backing backing = Backing::None;
  bool verified = false;
  /// (a): X of eq:LMI_test (lambda = 1) and the largest eigenvalue of the assembled LMI matrix.
  MatX<S> X;
  S lambda = 1;
  S lmi_max_eigenvalue = std::numeric_limits<S>::quiet_NaN();
  /// (a): the rate at which the DARE was solved: rho itself, or rho' < rho when the X of rho
  /// could not be proven and a better-centred X (extra state-block slack (rho^2 - rho'^2) X) was.
  S riccati_rho = std::numeric_limits<S>::quiet_NaN();
  /// (b): certified upper bounds.
  S spectral_radius_upper = std::numeric_limits<S>::quiet_NaN();
  S h_upper = std::numeric_limits<S>::quiet_NaN();
  std::string spectral_bound_method;
  BasicHEvaluation<S> h_eval;
  BasicSpectralInfo<S> spectral;
  struct Info {
    int omega_iterations = 0;
    double spectral_s = 0.0;     ///< setup: symmetry, extreme eigenvalues
    double solves_s = 0.0;       ///< evaluation of h(rho)
    double omega_s = 0.0;        ///< root finding in omega
    double certificate_s = 0.0;  ///< Riccati + LMI check, or the rigorous bounds
    double total_s = 0.0;
  } info;
};
using ExactResult = BasicExactResult<double>;

template <typename S>
struct BasicRhoMinResult {
  Status status = Status::Unsolved;
  std::string message;
  S omega = 1;
  S rho = std::numeric_limits<S>::quiet_NaN();  ///< smallest rho with the condition
  S h = std::numeric_limits<S>::quiet_NaN();    ///< h(rho) at the returned rho
  bool at_spectral_radius = false;  ///< condition holds for all rho > sr (infimum, not attained)
  int iterations = 0;               ///< h evaluations
  double seconds = 0.0;
};
using RhoMinResult = BasicRhoMinResult<double>;

template <typename S>
struct BasicFrontierPoint {
  S rho = 0;
  S omega = 0;
  S h = 0;
};
using FrontierPoint = BasicFrontierPoint<double>;

template <typename S>
struct BasicFrontierResult {
  Status status = Status::Unsolved;
  std::string message;
  std::vector<BasicFrontierPoint<S>> points;  ///< increasing rho; omega*(rho) nondecreasing
  S rho_min_at_omega_1 = std::numeric_limits<S>::quiet_NaN();
  int h_evaluations = 0;
  /// Block Lanczos quadrature (ExactSettings::krylov_frontier): block steps taken (0 if not
  /// used) and the largest relative difference to the explicit solves at the checked points.
  int krylov_steps = 0;
  double krylov_check = std::numeric_limits<double>::quiet_NaN();
  /// Where the time went (rho_min(1) included for frontier(points)): the Lanczos run for the
  /// spectral radius (if it was not done before), the block Lanczos steps and quadrature
  /// evaluations, the explicit solves (checks, or every h without the quadrature), the omega
  /// root finding (eta evaluations).
  struct Timing {
    double spectral_s = 0.0;
    double krylov_s = 0.0;
    double solves_s = 0.0;
    double omega_s = 0.0;
  } timing;
  double seconds = 0.0;
};
using FrontierResult = BasicFrontierResult<double>;

namespace detail {
template <typename S>
struct ExactEngine;  // the implementation object (detail/exact_engine.hpp)
}  // namespace detail

/// The exact design for one network (A, B, N) and one game (theta_hat, eta), in scalar S.
template <typename S>
class BasicExactDesigner {
 public:
  using Scalar = S;
  using Matrix = MatX<S>;
  using Eta = BasicEtaFunction<S>;

  explicit BasicExactDesigner(ExactSettings settings = {});
  ~BasicExactDesigner();
  BasicExactDesigner(BasicExactDesigner&&) noexcept;
  BasicExactDesigner& operator=(BasicExactDesigner&&) noexcept;
  BasicExactDesigner(const BasicExactDesigner&) = delete;
  BasicExactDesigner& operator=(const BasicExactDesigner&) = delete;

  /// Validates (throws coevo::invalid_input), computes spectral information, analyzes patterns.
  /// A: n x n, B: n x m (follower input matrix), N >= 1 copies in Bbar, theta_hat > 0.
  /// A sparse A is for S = double only (CHOLMOD, block CG, Lanczos).
  void setup(const Matrix& A, const Matrix& B, int N, S theta_hat, Eta eta);
  void setup(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta)
    requires std::same_as<S, double>;
  /// The same with theta_hat given as a function of ||A||_2 (e.g. ||q|| ||A|| ||B||,
  /// prop:controller-omega-BMI), evaluated once set-up knows ||A||_2: for symmetric A the Lanczos
  /// (sparse) or eigenvalue (dense) estimate max(|lambda_min|, |lambda_max|) of spectral(), so the
  /// caller needs no spectral-norm run of its own; for non-symmetric dense A a dense SVD.
  void setup(const Matrix& A, const Matrix& B, int N, const std::function<S(S)>& theta_hat_of_norm_A, Eta eta);
  void setup(const SpMat& A, const Mat& B, int N, const std::function<double(double)>& theta_hat_of_norm_A,
             EtaFunction eta)
    requires std::same_as<S, double>;
  /// theta_hat in use (given to setup / set_game, or computed from ||A||_2).
  [[nodiscard]] S theta_hat() const;
  /// ||A||_2 as used by the setup overload above (runs the Lanczos estimate on demand).
  [[nodiscard]] S norm_A() const;

  /// h(rho) = sup_{|z|=1} ||(rho z I - A)^{-1} Bbar||_2 (+inf when rho <= spectral radius).
  [[nodiscard]] BasicHEvaluation<S> h(S rho);
  /// omega*(rho) = largest omega in [0, 1] with theta_hat omega^2 h(rho) <= eta(omega), from a
  /// given h value (no solves).
  [[nodiscard]] S omega_star_from_h(S h_value, int* iterations = nullptr) const;
  /// omega*(rho) with its certificate (ExactSettings::certify).
  [[nodiscard]] BasicExactResult<S> solve(S rho);
  /// Smallest rho > spectral radius with theta_hat omega^2 h(rho) <= eta(omega).
  [[nodiscard]] BasicRhoMinResult<S> rho_min(S omega = 1);
  /// omega*(rho) at the given rho values (sorted on output).
  [[nodiscard]] BasicFrontierResult<S> frontier(std::vector<S> rhos);
  /// `points` rho values between the spectral radius and rho_min(1), denser near the spectral
  /// radius (rho - sr geometric), plus rho_min(1) itself.
  [[nodiscard]] BasicFrontierResult<S> frontier(int points);

  /// Spectral information; for a sparse A the first call runs the Lanczos estimates if nothing
  /// needed them yet (so this may take one Lanczos run; the object stays logically const).
  [[nodiscard]] const BasicSpectralInfo<S>& spectral() const;
  /// The spectral information known so far without running Lanczos: always the symmetry flags and
  /// the certified enclosure [lambda_min_lower, lambda_max_upper]; the estimates only if
  /// `estimated`.
  [[nodiscard]] const BasicSpectralInfo<S>& spectral_known() const;
  /// Replaces theta_hat and eta (game constants) keeping everything computed from (A, B, N):
  /// e.g. setup with a provisional theta_hat, read ||A|| from spectral(), then set the real one.
  /// Validates as setup() does; forgets nothing that depends on A only.
  void set_game(S theta_hat, Eta eta);
  [[nodiscard]] const ExactSettings& settings() const;

 private:
  std::unique_ptr<detail::ExactEngine<S>> m_impl;
};
using ExactDesigner = BasicExactDesigner<double>;

/// One-shot: omega*(rho) for (A, B, N, theta_hat, eta) with its certificate.
[[nodiscard]] ExactResult exact_design(const Mat& A, const Mat& B, int N, double theta_hat,
                                       EtaFunction eta, double rho, const ExactSettings& s = {});
[[nodiscard]] ExactResult exact_design(const SpMat& A, const Mat& B, int N, double theta_hat,
                                       EtaFunction eta, double rho, const ExactSettings& s = {});

/// The matrix of eq:LMI_test (lambda given) at (omega, rho) with c = theta_hat / eta:
/// [[-rho^2 X + lambda c^2 omega^2 I, 0, A^T X], [0, -lambda I, omega Bbar^T X],
///  [X A, omega X Bbar, -X]], Bbar = [B ... B] (N copies, firm-major).
[[nodiscard]] Mat kyp_lmi_test_matrix(const Mat& A, const Mat& B, int N, const Mat& X,
                                      double lambda, double c, double omega, double rho);

/// Rigorous check of eq:LMI_test (strict) for the symmetric part Xs of X: true only when
/// Xs > 0 and M(Xs) + tol * max(1, max|M_ij|) I < 0 are proven, M the exact matrix of the given
/// doubles (A, B, Xs, lambda, c, omega, rho). The proof bounds the rounding of forming fl(M)
/// (detail::kyp_lmi_test_formation_error) and of the Cholesky (detail::proven_positive_definite);
/// a margin below what double precision can resolve gives false. `safety` (>= 1) multiplies
/// those allowances. *max_eig (if given, and dim <= 1200) receives lambda_max(fl(M)) (informative).
[[nodiscard]] bool kyp_check_lmi_test(const Mat& A, const Mat& B, int N, const Mat& X,
                                      double lambda, double c, double omega, double rho,
                                      double* max_eig = nullptr, double tol = 0.0,
                                      double safety = 1.0);

extern template class BasicExactDesigner<double>;
extern template class BasicExactDesigner<long double>;

}  // namespace coevo::certificate
