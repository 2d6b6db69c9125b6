// The implementation object of BasicExactDesigner<S> (certificate/exact_design.hpp) and the
// small helpers it shares. Its member functions are defined by step:
//   exact_setup_impl.hpp         set-up: symmetry, spectrum, enclosure, method choice;
//   exact_h_impl.hpp             h(rho) (explicit solves, level sets, sweeps, the block Lanczos
//                                quadrature) and omega*(rho);
//   exact_certificates_impl.hpp  rigorous spectral bounds and the certificates (a), (b);
// the LMI of eq:LMI_test and its check are in exact_lmi_test_impl.hpp, the frequency-domain
// kernels in exact_kernels_impl.hpp. The sparse path (CHOLMOD, block CG, Lanczos, all in double
// with AVX2 row kernels, coevo/linalg/) is compiled for S = double only (kSparse below).
#pragma once
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/linalg/cholmod.hpp"
#include "coevo/linalg/lanczos.hpp"
#include "coevo/linalg/rounding.hpp"
#include "coevo/linalg/sparse_symmetric.hpp"

namespace coevo::certificate::detail {

template <typename S>
inline constexpr S kInfOf = std::numeric_limits<S>::infinity();
template <typename S>
inline constexpr S kNaNOf = std::numeric_limits<S>::quiet_NaN();

/// A row-major n x m block in S (linalg::Block for S = double).
template <typename S>
using BlockX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Largest singular value of Y (n x m) through its m x m Gram matrix.
template <typename S, typename M>
S block_norm(const M& Y) {
  if (Y.cols() == 0) return S(0);
  const MatX<S> G = Y.transpose() * Y;
  Eigen::SelfAdjointEigenSolver<MatX<S>> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(S(0), es.eigenvalues().maxCoeff()));
}

/// Rigorous upper bound on ||Y||_2 from the computed Gram eigenvalue plus rounding allowances.
template <typename S, typename M>
S block_norm_upper(const M& Y) {
  const S u = linalg::unit_roundoff<S>;
  const MatX<S> G = Y.transpose() * Y;
  Eigen::SelfAdjointEigenSolver<MatX<S>> es(G, Eigen::EigenvaluesOnly);
  const S lam = std::max(S(0), es.eigenvalues().maxCoeff());
  const S fro2 = Y.squaredNorm();
  const S m = static_cast<S>(Y.cols());
  // |fl(G) - G| <= gamma_n |Y|^T |Y| (||.||_2 <= gamma_n ||Y||_F^2); eigenvalue error <= c m u ||G||.
  const S slack = linalg::gamma_k_of<S>(static_cast<S>(Y.rows())) * fro2 + S(10) * m * u * fro2;
  return std::sqrt(lam + slack) * (S(1) + S(4) * u);
}

/// |A - A^T| <= tol max(1, max |A_ij|) for a sparse A.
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
  double lo = kInfOf<double>, hi = -kInfOf<double>;
  const double g = linalg::gamma_k(static_cast<double>(n) + 1.0);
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

/// Gershgorin interval [lo, hi] containing the spectrum of a symmetric dense matrix.
template <typename S>
std::pair<S, S> gershgorin(const MatX<S>& A) {
  const Index n = A.rows();
  VecX<S> diag = VecX<S>::Zero(n), rad = VecX<S>::Zero(n);
  for (Index i = 0; i < n; ++i) {
    diag(i) = A(i, i);
    rad(i) = A.row(i).cwiseAbs().sum() - std::abs(A(i, i));
  }
  // Rounding of the sums: a relative allowance gamma_n.
  const S g = linalg::gamma_k_of<S>(static_cast<S>(n) + S(1));
  const VecX<S> lo = diag - rad - g * (diag.cwiseAbs() + rad);
  const VecX<S> hi = diag + rad + g * (diag.cwiseAbs() + rad);
  return {lo.minCoeff(), hi.maxCoeff()};
}

template <typename S>
struct ExactEngine {
  using M = MatX<S>;
  using V = VecX<S>;
  /// The sparse path (CHOLMOD, block CG, Lanczos) exists in double only.
  static constexpr bool kSparse = std::is_same_v<S, double>;
  static constexpr S kInf = kInfOf<S>;
  static constexpr S kNaN = kNaNOf<S>;
  static constexpr S kU = linalg::unit_roundoff<S>;

  ExactSettings s;
  bool ready = false;
  bool dense = true;
  M Ad;        // dense A (dense input, or sparse input converted for small n)
  SpMat As;    // sparse A (sparse input; S = double)
  M B;
  int N = 1;
  S theta_hat = 0;
  BasicEtaFunction<S> eta;
  BasicSpectralInfo<S> spec;
  Vec v_max;                   // top Ritz vector of a sparse symmetric A (CG deflation)
  std::vector<S> pole_angles;  // general A: arguments of the eigenvalues (test frequencies)
  HMethod h_method = HMethod::TwoPoint;
  SolveMethod solve_method = SolveMethod::Dense;
  double predicted_fill = 0.0;
  std::unique_ptr<linalg::CholmodLLT> chol;
  bool monotone = true;
  // Last two-point solves (for the rigorous bound (b)), side 0: rho I - A, side 1: rho I + A.
  struct SideSolve {
    BlockX<S> Y;            // computed (rho I -+ A)^{-1} B (also the next CG initial guess)
    S res_fro = kNaN;       // ||fl(B - P Y)||_F
    S res_err = kNaN;       // rounding allowance of fl(B - P Y) (Frobenius)
    bool valid = false;
  };
  S last_rho = kNaN;
  SideSolve side[2];
  linalg::Block B_rows;  // B row by row (sparse path)
  // The distinct columns of B (exact copies removed): B_unique = B(:, unique_cols), and column j
  // of B is column copy_of[j] of B_unique (block CG solves for B_unique only).
  linalg::Block B_unique;
  std::vector<Index> unique_cols, copy_of;
  // Gershgorin interval of A (with rounding allowance), computed in setup. If lambda_min(A) >= 0
  // is proven, (rho - l)^{-2} >= (rho + l)^{-2} on the spectrum gives
  // B^T (rho I - A)^{-2} B >= B^T (rho I + A)^{-2} B: the z = -1 solve cannot attain h.
  S gersh_lo = -kInf, gersh_hi = kInf;
  bool plus_dominated = false;
  // Time spent so far in the Lanczos run, the block Lanczos quadrature and explicit solves
  // (FrontierResult::timing), and the last explicit h evaluation (reused by the frontier's check).
  double t_spectral = 0.0, t_krylov = 0.0, t_solves = 0.0;
  S explicit_rho = kNaN, explicit_h = kNaN;
  bool as_exactly_symmetric = false;  // setup proved As == As^T (linalg::exactly_symmetric)
  std::unique_ptr<linalg::BlockLanczosQuadrature> krylov;
  bool krylov_failed = false;  // the quadrature disagreed with an explicit check: not used again

  Index n() const { return B.rows(); }

  // ---- set-up (exact_setup_impl.hpp) ------------------------------------------------------

  /// The part of setup() common to dense and sparse A: the problem data and every cache reset.
  void reset_problem(const M& B_in, int N_in, S theta_hat_in, BasicEtaFunction<S> eta_in);
  void reset_solves();
  void find_unique_columns();
  void finish_setup(bool have_dense);
  /// Monotonicity of omega^2 / eta(omega) on a grid (then omega* is the unique crossing).
  void check_monotone();
  /// The Lanczos estimates of a sparse symmetric A (dense A: computed in setup).
  void ensure_spectrum();

  // ---- h(rho) and omega*(rho) (exact_h_impl.hpp) -------------------------------------------

  bool use_krylov() const {
    return kSparse && s.krylov_frontier && !krylov_failed && !dense && h_method == HMethod::TwoPoint &&
           solve_method == SolveMethod::BlockCg;
  }
  double krylov_value(double rho, int k) const;
  /// h(rho) by the quadrature, NaN when it did not settle within krylov_max_steps.
  double krylov_h(double rho);
  double krylov_h_untimed(double rho);
  /// h for rho_min and the frontier: the quadrature when available, explicit solves otherwise.
  S h_value(S rho);
  void two_point(S rho, BasicHEvaluation<S>& e);
  /// The sparse solves of two_point for one side (S = double): false when P is not SPD.
  bool sparse_side(double rho, double sign, SideSolve& sd, BasicHEvaluation<S>& e);
  /// h(rho) by explicit solves, remembered for the frontier's check (explicit_rho, explicit_h).
  BasicHEvaluation<S> h(S rho);
  BasicHEvaluation<S> h_untimed(S rho);
  /// Largest omega in [0, 1] with theta_hat omega^2 hval <= scale * eta(omega).
  S omega_star(S hval, S scale, int* iterations) const;

  // ---- rigorous spectral bounds (b) and certificates (exact_certificates_impl.hpp) ----------

  struct SpectralBound {
    S lmax_upper = kInf;   // lambda_max(A) < lmax_upper (symmetric A)
    S lmin_lower = -kInf;  // lambda_min(A) > lmin_lower
    std::string method;
  };
  /// Proves s > lambda_max(A) for symmetric A. Metzler A: M-matrix test (x > 0, (sI - A) x > 0
  /// componentwise with rounding allowances); otherwise a Cholesky of (s - delta) I - A.
  bool prove_upper(S s_try, S sign, std::string& how);
  SpectralBound spectral_bound(S rho);
  /// X of eq:LMI_test at rate rho_dare from the bounded-real DARE of (A/rho_dare, wc Bbar/rho_dare,
  /// c wc I) at level beta^2 = sqrt(gam), gam = c wc^2 h(rho_dare) < 1 its H-infinity level.
  /// Exactly symmetric (the matrix the check proves is the one returned); empty on failure.
  M riccati_x(const M& A, S rho_dare, S c, S wc, S gam) const;
  /// (a): X from the bounded-real DARE and the rigorous check of eq:LMI_test at rho.
  /// First the DARE at rho itself. Its X satisfies the LMI with slack (1/beta^2 - 1) c^2 wc^2 I in
  /// the state block only, which for a tiny c wc (rho near the spectral radius of a non-normal A)
  /// is below the rounding of forming M from (A, X): the check cannot prove it (tests/soundness,
  /// random instances 1009 and 1033). Then a better-centred X: the DARE at rho' < rho, where
  /// the level c wc^2 h(rho') is still <= sqrt(gam) (half the slack). Its X holds at rho' and so at
  /// rho with the extra state-block slack (rho^2 - rho'^2) X, a fixed fraction of X.
  bool riccati_certificate(S rho, S hval, BasicExactResult<S>& r);
  /// (b): rigorous upper bound on h(rho) from the last solves and their residuals.
  bool frequency_certificate(S rho, BasicExactResult<S>& r);
};

}  // namespace coevo::certificate::detail
