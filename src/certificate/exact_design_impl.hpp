// Internal to the exact design (src/certificate/exact_design*.cpp): the implementation object of
// ExactDesigner and its helpers. The member functions are defined by topic:
//   exact_design.cpp               settings, setup and the public entry points;
//   exact_design_h.cpp             h(rho) (explicit solves, the block Lanczos quadrature), omega*;
//   exact_design_certificates.cpp  rigorous spectral bounds and the certificates;
//   exact_lmi_test.cpp             the LMI of eq:LMI_test and its floating-point check.
// Generic numerics (Lanczos, block CG, Riccati doubling, Brent) are in include/coevo/linalg/.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "coevo/linalg/rounding.hpp"
#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/block_cg.hpp"
#include "coevo/linalg/cholmod.hpp"
#include "coevo/linalg/lanczos.hpp"

namespace coevo::certificate {

namespace exact_detail {



inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kU = linalg::kUnitRoundoff;  // unit roundoff
using linalg::gamma_k;  // k u / (1 - k u), the rounding constant of a length-k dot product

/// Largest singular value of Y (n x m) through its m x m Gram matrix.
template <typename M>
double block_norm(const M& Y) {
  if (Y.cols() == 0) return 0.0;
  const Mat G = Y.transpose() * Y;
  Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

/// Rigorous upper bound on ||Y||_2 from the computed Gram eigenvalue plus rounding allowances.
template <typename M>
double block_norm_upper(const M& Y) {
  const Mat G = Y.transpose() * Y;
  Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
  const double lam = std::max(0.0, es.eigenvalues().maxCoeff());
  const double fro2 = Y.squaredNorm();
  const double m = static_cast<double>(Y.cols());
  // |fl(G) - G| <= gamma_n |Y|^T |Y| (||.||_2 <= gamma_n ||Y||_F^2); eigenvalue error <= c m u ||G||.
  const double slack = gamma_k(static_cast<double>(Y.rows())) * fro2 + 10.0 * m * kU * fro2;
  return std::sqrt(lam + slack) * (1.0 + 4.0 * kU);
}

inline bool is_symmetric(const Mat& A, double tol) {
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff());
  return (A - A.transpose()).cwiseAbs().maxCoeff() <= tol * scale;
}

inline bool is_symmetric(const SpMat& A, double tol) {
  const SpMat D = A - SpMat(A.transpose());
  double worst = 0.0, scale = 1.0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) scale = std::max(scale, std::abs(it.value()));
  for (int k = 0; k < D.outerSize(); ++k)
    for (SpMat::InnerIterator it(D, k); it; ++it) worst = std::max(worst, std::abs(it.value()));
  return worst <= tol * scale;
}

/// rho I + sign A as a sparse matrix with an explicit diagonal (same pattern for every rho).
inline SpMat shifted(const SpMat& A, double rho, double sign) {
  SpMat I(A.rows(), A.cols());
  I.setIdentity();
  SpMat P = sign * A + rho * I;
  P.makeCompressed();
  return P;
}

/// Sign pattern and Gershgorin interval of a symmetric sparse matrix in one pass over its columns
/// (column k holds row k: the radii are the off-diagonal column sums, in the same order as row
/// sums would take them).
struct SparseScan {
  bool nonnegative = true, metzler = true;
  double lo = 0.0, hi = 0.0;
};

inline SparseScan scan_symmetric(const SpMat& A) {
  SparseScan out;
  const Index n = A.cols();
  double lo = kInf, hi = -kInf;
  const double g = gamma_k(static_cast<double>(n) + 1.0);
  for (Index k = 0; k < n; ++k) {
    double d = 0.0, r = 0.0;
    for (SpMat::InnerIterator it(A, k); it; ++it) {
      const double v = it.value();
      if (it.row() == k) {
        d += v;
      } else {
        r += std::abs(v);
        if (v < 0) out.metzler = false;
      }
      if (v < 0) out.nonnegative = false;
    }
    lo = std::min(lo, d - r - g * (std::abs(d) + r));
    hi = std::max(hi, d + r + g * (std::abs(d) + r));
  }
  out.lo = lo;
  out.hi = hi;
  return out;
}

/// Gershgorin interval [lo, hi] containing the spectrum of a symmetric matrix.
template <typename M>
std::pair<double, double> gershgorin(const M& A) {
  const Index n = A.rows();
  Vec diag = Vec::Zero(n), rad = Vec::Zero(n);
  if constexpr (std::is_same_v<M, SpMat>) {
    for (int k = 0; k < A.outerSize(); ++k)
      for (SpMat::InnerIterator it(A, k); it; ++it) {
        if (it.row() == it.col()) diag(it.row()) += it.value();
        else rad(it.row()) += std::abs(it.value());
      }
  } else {
    for (Index i = 0; i < n; ++i) {
      diag(i) = A(i, i);
      rad(i) = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
    }
  }
  // Rounding of the sums: a relative allowance gamma_n.
  const double g = gamma_k(static_cast<double>(n) + 1.0);
  const Vec lo = diag - rad - g * (diag.cwiseAbs() + rad);
  const Vec hi = diag + rad + g * (diag.cwiseAbs() + rad);
  return {lo.minCoeff(), hi.maxCoeff()};
}

}  // namespace exact_detail

using namespace exact_detail;  // internal header: the helpers above read as local ones

struct ExactDesigner::Impl {
  ExactSettings s;
  bool ready = false;
  bool dense = true;
  Mat Ad;      // dense A (dense input, or sparse input converted for small n)
  SpMat As;    // sparse A (sparse input)
  Mat B;
  int N = 1;
  double theta_hat = 0.0;
  EtaFunction eta;
  SpectralInfo spec;
  Vec v_max;                        // top Ritz vector of a sparse symmetric A (CG deflation)
  std::vector<double> pole_angles;  // general A: arguments of the eigenvalues (test frequencies)
  HMethod h_method = HMethod::TwoPoint;
  SolveMethod solve_method = SolveMethod::Dense;
  double predicted_fill = 0.0;
  std::unique_ptr<linalg::CholmodLLT> chol;
  bool monotone = true;
  // Last two-point solves (for the rigorous bound (b)), side 0: rho I - A, side 1: rho I + A.
  struct SideSolve {
    linalg::Block Y;          // computed (rho I -+ A)^{-1} B (also the next CG initial guess)
    double res_fro = kNaN;    // ||fl(B - P Y)||_F
    double res_err = kNaN;    // rounding allowance of fl(B - P Y) (Frobenius)
    bool valid = false;
  };
  double last_rho = kNaN;
  SideSolve side[2];
  linalg::Block B_rows;       // B row by row (sparse path)
  // The distinct columns of B (exact copies removed): B_unique = B(:, unique_cols), and column j
  // of B is column copy_of[j] of B_unique (block CG solves for B_unique only).
  linalg::Block B_unique;
  std::vector<Index> unique_cols, copy_of;

  void find_unique_columns() {
    const Index m = B.cols();
    unique_cols.clear();
    copy_of.assign(static_cast<std::size_t>(m), 0);
    for (Index j = 0; j < m; ++j) {
      Index found = -1;
      for (std::size_t u = 0; u < unique_cols.size() && found < 0; ++u)
        if (B.col(j) == B.col(unique_cols[u])) found = static_cast<Index>(u);
      if (found < 0) {
        found = static_cast<Index>(unique_cols.size());
        unique_cols.push_back(j);
      }
      copy_of[static_cast<std::size_t>(j)] = found;
    }
    B_unique.resize(B.rows(), static_cast<Index>(unique_cols.size()));
    for (std::size_t u = 0; u < unique_cols.size(); ++u) B_unique.col(static_cast<Index>(u)) = B.col(unique_cols[u]);
  }
  // Gershgorin interval of A (with rounding allowance), computed in setup. If lambda_min(A) >= 0
  // is proven, (rho - l)^{-2} >= (rho + l)^{-2} on the spectrum gives
  // B^T (rho I - A)^{-2} B >= B^T (rho I + A)^{-2} B: the z = -1 solve cannot attain h.
  double gersh_lo = -kInf, gersh_hi = kInf;
  bool plus_dominated = false;
  // Time spent so far in the Lanczos run, the block Lanczos quadrature and explicit solves
  // (FrontierResult::timing), and the last explicit h evaluation (reused by the frontier's check).
  double t_spectral = 0.0, t_krylov = 0.0, t_solves = 0.0;
  double explicit_rho = kNaN, explicit_h = kNaN;
  bool as_exactly_symmetric = false;  // setup proved As == As^T (linalg::exactly_symmetric)

  /// The part of setup() common to dense and sparse A: the problem data and every cache reset.
  void reset_problem(const Mat& B_in, int N_in, double theta_hat_in, EtaFunction eta_in) {
    B = B_in;
    N = N_in;
    theta_hat = theta_hat_in;
    eta = std::move(eta_in);
    spec = SpectralInfo{};
    pole_angles.clear();
    chol.reset();
    predicted_fill = 0.0;
    reset_solves();
    gersh_lo = -kInf;
    gersh_hi = kInf;
    plus_dominated = false;
  }

  void reset_solves() {
    last_rho = kNaN;
    explicit_rho = explicit_h = kNaN;
    for (auto& sd : side) sd = SideSolve{};
    krylov.reset();
    krylov_failed = false;
  }

  // ---- h(rho) from one block Lanczos run (rho_min, frontier) ------------------------------

  std::unique_ptr<linalg::BlockLanczosQuadrature> krylov;

  bool krylov_failed = false;  // the quadrature disagreed with an explicit check: not used again

  bool use_krylov() const {
    return s.krylov_frontier && !krylov_failed && !dense && h_method == HMethod::TwoPoint && solve_method == SolveMethod::BlockCg;
  }

  double krylov_value(double rho, int k) const;

  /// h(rho) by the quadrature, NaN when it did not settle within krylov_max_steps.
  double krylov_h(double rho);

  double krylov_h_untimed(double rho);

  /// h for rho_min and the frontier: the quadrature when available, explicit solves otherwise.
  double h_value(double rho);

  Index n() const { return B.rows(); }

  void finish_setup(bool have_dense);

  /// Monotonicity of omega^2 / eta(omega) on a grid (then omega* is the unique crossing).
  void check_monotone();

  /// The Lanczos estimates of a sparse symmetric A (dense A: computed in setup).
  void ensure_spectrum();

  // ---- h(rho) ----------------------------------------------------------------------------

  void two_point(double rho, HEvaluation& e);

  /// h(rho) by explicit solves, remembered for the frontier's check (explicit_rho, explicit_h).
  HEvaluation h(double rho);

  HEvaluation h_untimed(double rho);

  // ---- omega*(rho) -------------------------------------------------------------------------

  /// Largest omega in [0, 1] with theta_hat omega^2 hval <= scale * eta(omega).
  double omega_star(double hval, double scale, int* iterations) const;

  // ---- rigorous spectral bounds (b) --------------------------------------------------------

  struct SpectralBound {
    double lmax_upper = kInf;  // lambda_max(A) < lmax_upper (symmetric A)
    double lmin_lower = -kInf; // lambda_min(A) > lmin_lower
    std::string method;
  };

  /// Proves s > lambda_max(A) for symmetric A. Metzler A: M-matrix test (x > 0, (sI - A) x > 0
  /// componentwise with rounding allowances); otherwise a Cholesky of (s - delta) I - A.
  bool prove_upper(double s_try, double sign, std::string& how);

  SpectralBound spectral_bound(double rho);

  // ---- certificates ------------------------------------------------------------------------

  /// X of eq:LMI_test at rate rho_dare from the bounded-real DARE of (A/rho_dare, wc Bbar/rho_dare,
  /// c wc I) at level beta^2 = sqrt(gam), gam = c wc^2 h(rho_dare) < 1 its H-infinity level.
  /// Exactly symmetric (the matrix the check proves is the one returned); empty on failure.
  Mat riccati_x(const Mat& A, double rho_dare, double c, double wc, double gam) const;

  /// (a): X from the bounded-real DARE and the rigorous check of eq:LMI_test at rho.
  /// First the DARE at rho itself. Its X satisfies the LMI with slack (1/beta^2 - 1) c^2 wc^2 I in
  /// the state block only, which for a tiny c wc (rho near the spectral radius of a non-normal A)
  /// is below the rounding of forming M from (A, X): the check cannot prove it (tests/soundness,
  /// random instances 1009 and 1033). Then a better-centred X: the DARE at rho' < rho, where
  /// the level c wc^2 h(rho') is still <= sqrt(gam) (half the slack). Its X holds at rho' and so at
  /// rho with the extra state-block slack (rho^2 - rho'^2) X, a fixed fraction of X.
  bool riccati_certificate(double rho, double hval, ExactResult& r);

  /// (b): rigorous upper bound on h(rho) from the last solves and their residuals.
  bool frequency_certificate(double rho, ExactResult& r);
};

}  // namespace coevo::certificate
