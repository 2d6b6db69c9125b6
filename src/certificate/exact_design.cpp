// Exact frequency-domain light-touch design (paper eq:LMI_test via the KYP lemma).
// Derivation and the choice of algorithms: docs/exact-design.md.
#include "coevo/certificate/exact_design.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/cholmod.hpp"

namespace coevo::certificate {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kU = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff

/// gamma_k = k u / (1 - k u) (Higham), the rounding constant of a length-k dot product.
double gamma_k(double k) { return k * kU / (1.0 - k * kU); }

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

bool is_symmetric(const Mat& A, double tol) {
  const double scale = std::max(1.0, A.cwiseAbs().maxCoeff());
  return (A - A.transpose()).cwiseAbs().maxCoeff() <= tol * scale;
}

bool is_symmetric(const SpMat& A, double tol) {
  const SpMat D = A - SpMat(A.transpose());
  double worst = 0.0, scale = 1.0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) scale = std::max(scale, std::abs(it.value()));
  for (int k = 0; k < D.outerSize(); ++k)
    for (SpMat::InnerIterator it(D, k); it; ++it) worst = std::max(worst, std::abs(it.value()));
  return worst <= tol * scale;
}

/// rho I + sign A as a sparse matrix with an explicit diagonal (same pattern for every rho).
SpMat shifted(const SpMat& A, double rho, double sign) {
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

SparseScan scan_symmetric(const SpMat& A) {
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

}  // namespace

std::string to_string(HMethod m) {
  switch (m) {
    case HMethod::Auto: return "auto";
    case HMethod::TwoPoint: return "two-point";
    case HMethod::LevelSet: return "level-set";
    case HMethod::Sweep: return "sweep";
  }
  return "?";
}

std::string to_string(SolveMethod m) {
  switch (m) {
    case SolveMethod::Auto: return "auto";
    case SolveMethod::Dense: return "dense";
    case SolveMethod::Cholmod: return "cholmod";
    case SolveMethod::BlockCg: return "block-cg";
  }
  return "?";
}

std::string to_string(Backing b) {
  switch (b) {
    case Backing::None: return "none";
    case Backing::RiccatiLmi: return "riccati-lmi";
    case Backing::FrequencyBound: return "frequency-bound";
  }
  return "?";
}

std::optional<std::string> ExactSettings::validate() const {
  auto bad = [](const char* field, double v, const char* expect) {
    std::ostringstream os;
    os << field << " must be " << expect << ", got " << v;
    return std::optional<std::string>(os.str());
  };
  if (!(fill_ratio_max > 0)) return bad("fill_ratio_max", fill_ratio_max, "> 0");
  if (!(cg_tol > 0 && cg_tol < 1)) return bad("cg_tol", cg_tol, "in (0, 1)");
  if (cg_max_iter < 1) return bad("cg_max_iter", cg_max_iter, ">= 1");
  if (!(level_set_tol > 0 && level_set_tol < 1)) return bad("level_set_tol", level_set_tol, "in (0, 1)");
  if (level_set_max_iter < 1) return bad("level_set_max_iter", level_set_max_iter, ">= 1");
  if (!(unit_circle_tol > 0 && unit_circle_tol < 1)) return bad("unit_circle_tol", unit_circle_tol, "in (0, 1)");
  if (sweep_points < 2) return bad("sweep_points", sweep_points, ">= 2");
  if (sweep_max_evaluations < sweep_points) return bad("sweep_max_evaluations", sweep_max_evaluations, ">= sweep_points");
  if (!(sweep_rel_gap > 0)) return bad("sweep_rel_gap", sweep_rel_gap, "> 0");
  if (!(root_tol > 0 && root_tol < 1)) return bad("root_tol", root_tol, "in (0, 1)");
  if (root_max_iter < 1) return bad("root_max_iter", root_max_iter, ">= 1");
  if (monotonicity_checks < 0) return bad("monotonicity_checks", monotonicity_checks, ">= 0");
  if (cholmod_analyze_max_n < 0) return bad("cholmod_analyze_max_n", static_cast<double>(cholmod_analyze_max_n), ">= 0");
  if (riccati_max_n < 0) return bad("riccati_max_n", static_cast<double>(riccati_max_n), ">= 0");
  if (!(certificate_margin > 0 && certificate_margin < 0.5)) return bad("certificate_margin", certificate_margin, "in (0, 0.5)");
  if (!(riccati_lmi_margin >= 0 && riccati_lmi_margin < 1e-3)) return bad("riccati_lmi_margin", riccati_lmi_margin, "in [0, 1e-3)");
  if (!(riccati_safety >= 1 && riccati_safety <= 1e8)) return bad("riccati_safety", riccati_safety, "in [1, 1e8]");
  if (lanczos_max_iter < 2) return bad("lanczos_max_iter", lanczos_max_iter, ">= 2");
  if (!(lanczos_tol > 0)) return bad("lanczos_tol", lanczos_tol, "> 0");
  if (!(symmetry_tol >= 0)) return bad("symmetry_tol", symmetry_tol, ">= 0");
  if (!(krylov_tol > 0 && krylov_tol < 1e-2)) return bad("krylov_tol", krylov_tol, "in (0, 1e-2)");
  if (krylov_max_steps < 5) return bad("krylov_max_steps", krylov_max_steps, ">= 5");
  if (!(krylov_check_tol > 0)) return bad("krylov_check_tol", krylov_check_tol, "> 0");
  return std::nullopt;
}

// ------------------------------------------------------------------------------------------
// The LMI of eq:LMI_test and its independent check.

Mat kyp_lmi_test_matrix(const Mat& A, const Mat& B, int N, const Mat& X, double lambda, double c,
                        double omega, double rho) {
  const Index n = A.rows(), m = B.cols();
  const Index p = static_cast<Index>(N) * m;
  Mat Bbar(n, p);
  for (int i = 0; i < N; ++i) Bbar.middleCols(static_cast<Index>(i) * m, m) = B;  // firm-major
  const Index dim = 2 * n + p;
  Mat M = Mat::Zero(dim, dim);
  // paper eq:LMI_test
  M.topLeftCorner(n, n) = -rho * rho * X;
  M.topLeftCorner(n, n).diagonal().array() += lambda * c * c * omega * omega;
  M.block(n, n, p, p).diagonal().setConstant(-lambda);
  M.block(0, n + p, n, n) = A.transpose() * X;
  M.block(n, n + p, p, n) = omega * Bbar.transpose() * X;
  M.block(n + p, 0, n, n) = X * A;
  M.block(n + p, n, n, p) = omega * X * Bbar;
  M.block(n + p, n + p, n, n) = -X;
  return M;
}

namespace detail {

Mat kyp_lmi_test_formation_error(const Mat& A, const Mat& B, int N, const Mat& X, double lambda,
                                  double c, double omega, double rho) {
  const Index n = A.rows(), m = B.cols();
  const Index p = static_cast<Index>(N) * m;
  const Mat Xa = X.cwiseAbs();
  const Mat AtX = A.cwiseAbs().transpose() * Xa;  // |A|^T |X|
  const Mat BtX = B.cwiseAbs().transpose() * Xa;  // |B|^T |X| (each firm's block of |Bbar|^T |X|)
  // Per entry of kyp_lmi_test_matrix: products of length <= n + 1 (omega Bbar^T times X), the
  // scalar rho^2 (1 rounding), the scalar lambda c^2 omega^2 (4 roundings, plus 3 for c =
  // theta_hat / eta itself, so the proof holds for the exact quotient) and one sum on the
  // diagonal: every entry is within gamma_{n+8} of its magnitude term. The factor 2 covers the
  // rounding of computing the magnitudes |A|^T |X| here (sums of nonnegative terms, relative
  // error <= gamma_n) and of the scaling.
  const double g = 2.0 * gamma_k(static_cast<double>(n) + 8.0);
  Mat E = Mat::Zero(2 * n + p, 2 * n + p);
  E.topLeftCorner(n, n) = (g * rho * rho) * Xa;
  E.topLeftCorner(n, n).diagonal().array() += g * lambda * c * c * omega * omega;
  for (int i = 0; i < N; ++i) {
    const Index o = n + static_cast<Index>(i) * m;
    E.block(o, n + p, m, n) = (g * omega) * BtX;
    E.block(n + p, o, n, m) = (g * omega) * BtX.transpose();
  }
  E.block(0, n + p, n, n) = g * AtX;
  E.block(n + p, 0, n, n) = g * AtX.transpose();
  // the (2,2) block -lambda I and the (3,3) block -X are formed exactly (negation)
  return E;
}

bool proven_positive_definite(const Mat& S, const Mat& E, double safety) {
  const Index d = S.rows();
  if (d == 0) return true;
  if (!(safety >= 1.0)) return false;
  if (E.rows() != d || E.cols() != d) return false;
  if (!S.allFinite() || !E.allFinite()) return false;
  // Any symmetric F with |F| <= E satisfies F >= -diag(E 1) (Gershgorin: diag(E 1) + F is
  // diagonally dominant with a nonnegative diagonal), so S + F >= P := S - diag(E 1). The factor
  // 1 + gamma_{d+1} covers the rounding of the row sums (nonnegative terms).
  const Vec r = (safety * (1.0 + gamma_k(static_cast<double>(d) + 1.0))) * E.cwiseAbs().rowwise().sum();
  Mat P = 0.5 * (S + S.transpose());
  P.diagonal() -= r;
  const Vec diag = P.diagonal();
  if (!(diag.array() > 0).all()) return false;
  // Jacobi scaling T = D P D (a congruence: same inertia). fl(T) is within 4 u |T| entrywise of
  // D fl(P) D (two products, and the rounding u |P_ii| of the diagonal subtraction above), so by
  // Gershgorin again T >= fl(T) - diag(gamma_4 |fl(T)| 1).
  const Vec dinv = diag.array().rsqrt().matrix();
  Mat T = dinv.asDiagonal() * P * dinv.asDiagonal();
  const Vec g = (safety * gamma_k(4.0)) * T.cwiseAbs().rowwise().sum();
  // Demmel: a floating-point Cholesky of C that runs to the end gives C + dC = L L^T with
  // |dC| <= gamma_{d+1} |L| |L^T|, so ||dC||_2 <= gamma_{d+1} ||L||_F^2 <= gamma_{d+1} trace(C) /
  // (1 - gamma_{d+1}). With C = fl(T) - diag(g) - delta I and delta = 2 gamma_{d+1} trace(fl(T))
  // (which also covers the rounding of forming C), C >= -||dC|| I gives fl(T) - diag(g) > 0.
  const double delta = safety * 2.0 * gamma_k(static_cast<double>(d) + 1.0) * T.diagonal().cwiseAbs().sum();
  T.diagonal() -= g;
  T.diagonal().array() -= delta;
  Eigen::LLT<Mat> llt(T);
  return llt.info() == Eigen::Success;
}

}  // namespace detail

bool kyp_check_lmi_test(const Mat& A, const Mat& B, int N, const Mat& X, double lambda, double c,
                        double omega, double rho, double* max_eig, double tol, double safety) {
  validate::square(A, "A");
  if (!(safety >= 1.0)) throw invalid_input("safety: expected >= 1, found " + std::to_string(safety));
  validate::dimensions(B, A.rows(), B.cols(), "B");
  validate::dimensions(X, A.rows(), A.rows(), "X");
  if (max_eig != nullptr) *max_eig = kNaN;
  if (!X.allFinite() || !(lambda >= 0)) return false;
  if (!is_symmetric(X, 1e-12)) return false;
  const Mat Xs = 0.5 * (X + X.transpose());
  // The proof is for Xs (X itself when X is exactly symmetric, as the Riccati X returned is).
  const Mat M = kyp_lmi_test_matrix(A, B, N, Xs, lambda, c, omega, rho);
  if (max_eig != nullptr && M.rows() <= 1200) {
    Eigen::SelfAdjointEigenSolver<Mat> es(M, Eigen::EigenvaluesOnly);
    *max_eig = es.eigenvalues().maxCoeff();
  }
  // -M_exact = -fl(M) - F with |F| <= E (the formation error): proven positive definite when
  // -fl(M) - diag(E 1) is (paper eq:LMI_test, strictly).
  Mat E = detail::kyp_lmi_test_formation_error(A, B, N, Xs, lambda, c, omega, rho);
  E.diagonal().array() += tol * std::max(1.0, M.cwiseAbs().maxCoeff());
  return detail::proven_positive_definite(Xs, Mat::Zero(Xs.rows(), Xs.cols()), safety) &&
         detail::proven_positive_definite(-M, E, safety);
}

// ------------------------------------------------------------------------------------------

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
    detail::Block Y;          // computed (rho I -+ A)^{-1} B (also the next CG initial guess)
    double res_fro = kNaN;    // ||fl(B - P Y)||_F
    double res_err = kNaN;    // rounding allowance of fl(B - P Y) (Frobenius)
    bool valid = false;
  };
  double last_rho = kNaN;
  SideSolve side[2];
  detail::Block B_rows;       // B row by row (sparse path)
  // The distinct columns of B (exact copies removed): B_unique = B(:, unique_cols), and column j
  // of B is column copy_of[j] of B_unique (block CG solves for B_unique only).
  detail::Block B_unique;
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
  bool as_exactly_symmetric = false;  // setup proved As == As^T (detail::exactly_symmetric)

  void reset_solves() {
    last_rho = kNaN;
    explicit_rho = explicit_h = kNaN;
    for (auto& sd : side) sd = SideSolve{};
    krylov.reset();
    krylov_failed = false;
  }

  // ---- h(rho) from one block Lanczos run (rho_min, frontier) ------------------------------

  std::unique_ptr<detail::BlockLanczosQuadrature> krylov;

  bool krylov_failed = false;  // the quadrature disagreed with an explicit check: not used again

  bool use_krylov() const {
    return s.krylov_frontier && !krylov_failed && !dense && h_method == HMethod::TwoPoint && solve_method == SolveMethod::BlockCg;
  }

  double krylov_value(double rho, int k) const {
    double g = krylov->gram_lambda_max(rho, -1.0, k);
    if (!plus_dominated) g = std::max(g, krylov->gram_lambda_max(rho, 1.0, k));
    return std::sqrt(static_cast<double>(N) * g);
  }

  /// h(rho) by the quadrature, NaN when it did not settle within krylov_max_steps.
  double krylov_h(double rho) {
    Timer t;
    const double v = krylov_h_untimed(rho);
    t_krylov += t.seconds();
    return v;
  }

  double krylov_h_untimed(double rho) {
    if (!krylov) {
      krylov = std::make_unique<detail::BlockLanczosQuadrature>(As, B_rows);
      krylov->extend(10);
    }
    while (true) {
      const int K = krylov->steps();
      if (K < 1) return kNaN;
      const double v = krylov_value(rho, K);
      if (!(v < kInf)) return kInf;  // rho I - T_K not positive definite: rho <= lambda_max(A)
      if (krylov->broken_down()) return v;
      const double vp = krylov_value(rho, std::max(1, K - 5));
      if (vp < kInf && std::abs(v - vp) <= s.krylov_tol * v) return v;
      if (K >= s.krylov_max_steps) return kNaN;
      krylov->extend(5);
    }
  }

  /// h for rho_min and the frontier: the quadrature when available, explicit solves otherwise.
  double h_value(double rho) {
    if (use_krylov() && rho > 0 && std::isfinite(rho)) {
      const double v = krylov_h(rho);
      if (!std::isnan(v)) return v;
    }
    return h(rho).h;
  }

  Index n() const { return B.rows(); }

  void finish_setup(bool have_dense) {
    Timer t;
    const Index nn = n();
    if (have_dense) {
      spec.symmetric = is_symmetric(Ad, s.symmetry_tol);
      spec.nonnegative = (Ad.array() >= 0).all();
      Mat off = Ad;
      off.diagonal().setZero();
      spec.metzler = (off.array() >= 0).all();
      if (spec.symmetric) {
        Ad = 0.5 * (Ad + Ad.transpose());
        Eigen::SelfAdjointEigenSolver<Mat> es(Ad, Eigen::EigenvaluesOnly);
        spec.lambda_min = es.eigenvalues()(0);
        spec.lambda_max = es.eigenvalues()(nn - 1);
        spec.spectral_radius = std::max(std::abs(spec.lambda_min), std::abs(spec.lambda_max));
      } else {
        Eigen::EigenSolver<Mat> es(Ad, false);
        const Eigen::VectorXcd ev = es.eigenvalues();
        std::vector<std::pair<double, double>> mod_arg;
        for (Index k = 0; k < ev.size(); ++k) mod_arg.emplace_back(std::abs(ev(k)), std::abs(std::arg(ev(k))));
        std::sort(mod_arg.begin(), mod_arg.end(), [](auto a, auto b) { return a.first > b.first; });
        spec.spectral_radius = mod_arg.empty() ? 0.0 : mod_arg.front().first;
        for (std::size_t k = 0; k < mod_arg.size() && k < 40; ++k) pole_angles.push_back(mod_arg[k].second);
      }
      spec.estimated = true;
    } else {
      // The caller (setup) has made As compressed. Exact symmetry is proven in one pass; a matrix
      // symmetric only to symmetry_tol is replaced by (A + A^T)/2 (as the dense path), since the
      // kernels read row i of A from column i.
      spec.symmetric = as_exactly_symmetric;
      if (!spec.symmetric && is_symmetric(As, s.symmetry_tol)) {
        spec.symmetric = true;
        const SpMat At = As.transpose();
        As = SpMat(0.5 * (As + At));
        As.makeCompressed();
      }
      if (!spec.symmetric)
        throw invalid_input("A (sparse) must be symmetric for the sparse exact design (n = " +
                            std::to_string(nn) + "); pass a dense A for the level-set method");
      B_rows = B;
      find_unique_columns();
      const SparseScan sc = scan_symmetric(As);
      spec.nonnegative = sc.nonnegative;
      spec.metzler = sc.metzler;
      gersh_lo = sc.lo;
      gersh_hi = sc.hi;
      // The Lanczos estimates are computed on demand (ensure_spectrum): solve(rho) above the
      // Gershgorin bound never needs them; deflated CG does.
      if (s.cg_deflation) ensure_spectrum();
    }
    if (spec.symmetric) {
      if (have_dense) {
        const auto [glo, ghi] = gershgorin(Ad);
        gersh_lo = glo;
        gersh_hi = ghi;
      }
      plus_dominated = gersh_lo >= 0.0;
      spec.lambda_min_lower = gersh_lo;
      spec.lambda_max_upper = gersh_hi;
    }
    // Theorem th:stability: Lambda(A) in B_1. Gershgorin proves it when its interval lies in
    // (-1, 1); otherwise the estimate decides (as it always did).
    if (!(spec.symmetric && !have_dense && std::max(std::abs(gersh_lo), std::abs(gersh_hi)) < 1.0)) {
      ensure_spectrum();
      validate::schur_radius(spec.spectral_radius, "A");
    }
    // Method choice.
    h_method = s.h_method;
    if (h_method == HMethod::Auto) h_method = spec.symmetric ? HMethod::TwoPoint : HMethod::LevelSet;
    if (h_method == HMethod::TwoPoint && !spec.symmetric)
      throw invalid_input("settings.h_method = two-point needs a symmetric A, but A is not symmetric");
    if (h_method != HMethod::TwoPoint && !have_dense)
      throw invalid_input("settings.h_method = " + to_string(h_method) + " needs a dense A");
    solve_method = s.solve_method;
    if (have_dense) {
      if (solve_method == SolveMethod::Auto) solve_method = SolveMethod::Dense;
      if (solve_method != SolveMethod::Dense)
        throw invalid_input("settings.solve_method = " + to_string(solve_method) + " needs a sparse A");
    } else {
      if (solve_method == SolveMethod::Dense)
        throw invalid_input("settings.solve_method = dense needs a dense A");
      if (solve_method == SolveMethod::Auto && nn > s.cholmod_analyze_max_n) solve_method = SolveMethod::BlockCg;
      if (solve_method == SolveMethod::Auto || solve_method == SolveMethod::Cholmod) {
        chol = std::make_unique<linalg::CholmodLLT>();
        const SpMat P = shifted(As, 1.0, -1.0);
        chol->analyze(P);
        predicted_fill = chol->predicted_factor_nonzeros();
        const double lower_nnz = 0.5 * (static_cast<double>(P.nonZeros()) + static_cast<double>(nn));
        const bool modest = predicted_fill <= s.fill_ratio_max * lower_nnz || predicted_fill <= 2e6;
        if (solve_method == SolveMethod::Auto) solve_method = modest ? SolveMethod::Cholmod : SolveMethod::BlockCg;
        if (solve_method == SolveMethod::BlockCg) chol.reset();
      }
    }
    check_monotone();
    spec.seconds = t.seconds();
    ready = true;
  }

  /// Monotonicity of omega^2 / eta(omega) on a grid (then omega* is the unique crossing).
  void check_monotone() {
    monotone = true;
    if (s.monotonicity_checks > 0) {
      double prev = 0.0;
      for (int k = 1; k <= s.monotonicity_checks; ++k) {
        const double w = static_cast<double>(k) / s.monotonicity_checks;
        const double v = w * w / eta(w);
        if (!(v > prev)) monotone = false;
        prev = v;
      }
    }
  }

  /// The Lanczos estimates of a sparse symmetric A (dense A: computed in setup).
  void ensure_spectrum() {
    if (spec.estimated) return;
    Timer t;
    const detail::LanczosResult lz =
        detail::kyp_lanczos_extremes(As, s.lanczos_max_iter, s.lanczos_tol, s.cg_deflation);
    v_max = lz.v_max;
    spec.lambda_max = lz.lambda_max;
    spec.lambda_min = lz.lambda_min;
    spec.lanczos_iterations = lz.iterations;
    spec.spectral_radius = std::max(std::abs(lz.lambda_max), std::abs(lz.lambda_min));
    spec.estimated = true;
    spec.lanczos_seconds = t.seconds();
    t_spectral += spec.lanczos_seconds;
  }

  // ---- h(rho) ----------------------------------------------------------------------------

  void two_point(double rho, HEvaluation& e) {
    const Index nn = n();
    e.method = HMethod::TwoPoint;
    e.solve_method = solve_method;
    e.predicted_fill = predicted_fill;
    double worst = 0.0;
    double rel = 0.0, absr = 0.0;
    bool ok = true;
    const double bn = std::max(B.norm(), 1e-300);
    const int sides = plus_dominated ? 1 : 2;
    for (int k = 0; k < sides && ok; ++k) {
      const double sign = k == 0 ? -1.0 : 1.0;  // rho I - A, rho I + A
      SideSolve& sd = side[k];
      sd.valid = false;
      if (solve_method == SolveMethod::Dense) {
        Mat P = sign * Ad;
        P.diagonal().array() += rho;
        Eigen::LLT<Mat> llt(P);
        if (llt.info() != Eigen::Success) { ok = false; break; }
        const Mat Y = llt.solve(B);
        sd.Y = Y;
        // |fl(R) - (B - P Y)| <= gamma_{n+2} (|B| + |P||Y|)
        sd.res_fro = (B - P * Y).norm();
        sd.res_err = gamma_k(static_cast<double>(nn) + 2.0) * (B.cwiseAbs() + P.cwiseAbs() * Y.cwiseAbs()).norm();
      } else if (solve_method == SolveMethod::Cholmod) {
        const SpMat P = shifted(As, rho, sign);
        if (chol->factorize(P) != linalg::FactorStatus::Ok) { ok = false; break; }
        Mat Y(nn, B.cols());
        Vec y;
        for (Index j = 0; j < B.cols(); ++j) {
          const Vec b = B.col(j);
          chol->solve(b, y);
          Y.col(j) = y;
        }
        sd.Y = Y;
        const detail::ShiftedSymmetric op(As, rho, sign);
        detail::Block R;
        const double absn = op.residual(B_rows, sd.Y, R);
        sd.res_fro = R.norm();
        sd.res_err = gamma_k(op.max_row_terms() + 2.0) * absn;
      } else {
        const detail::ShiftedSymmetric op(As, rho, sign);
        const bool defl = s.cg_deflation && sign < 0 && v_max.size() == nn;
        if (defl && (sd.Y.rows() != nn || sd.Y.cols() != B.cols())) sd.Y = detail::Block::Zero(nn, B.cols());
        if (defl) {
          // Deflated CG of the top Ritz vector (the column-major kernel).
          Mat Y = sd.Y;
          const detail::CgResult cg = detail::kyp_block_cg(As, rho, sign, B, Y, s.cg_tol, s.cg_max_iter, v_max);
          e.iterations += cg.iterations;
          if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
          sd.Y = Y;
        } else if (!unique_cols.empty() && B_unique.cols() < B.cols()) {
          // Columns of B that repeat exactly (influencers with the same followers and weights)
          // have identical CG iterates (the m recurrences do not mix): solve for one copy each.
          detail::Block Yu;
          if (sd.Y.rows() == nn && sd.Y.cols() == B.cols()) {
            Yu.resize(nn, B_unique.cols());
            for (Index j = 0; j < B_unique.cols(); ++j) Yu.col(j) = sd.Y.col(unique_cols[static_cast<std::size_t>(j)]);
          }
          const detail::CgResult cg = detail::kyp_block_cg_rows(op, B_unique, Yu, s.cg_tol, s.cg_max_iter);
          e.iterations += cg.iterations;
          if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
          sd.Y.resize(nn, B.cols());
          for (Index j = 0; j < B.cols(); ++j) sd.Y.col(j) = Yu.col(copy_of[static_cast<std::size_t>(j)]);
        } else {
          const detail::CgResult cg = detail::kyp_block_cg_rows(op, B_rows, sd.Y, s.cg_tol, s.cg_max_iter);
          e.iterations += cg.iterations;
          if (cg.indefinite) { ok = false; sd.Y.resize(0, 0); break; }
        }
        detail::Block R;  // the true residual (the recursive one drifts)
        const double absn = op.residual(B_rows, sd.Y, R);
        sd.res_fro = R.norm();
        sd.res_err = gamma_k(op.max_row_terms() + 2.0) * absn;
      }
      sd.valid = true;
      rel = std::max(rel, sd.res_fro / bn);
      absr = std::max(absr, sd.res_fro);
      worst = std::max(worst, block_norm(sd.Y));
    }
    e.residual = rel;
    e.residual_abs = absr;
    if (!ok) {
      e.stable = false;
      e.h = e.h_lower = e.h_upper = kInf;
      last_rho = kNaN;
      return;
    }
    e.stable = true;
    e.h = std::sqrt(static_cast<double>(N)) * worst;  // ||M Bbar|| = sqrt(N) ||M B||
    e.h_lower = e.h_upper = e.h;
    last_rho = rho;
  }

  /// h(rho) by explicit solves, remembered for the frontier's check (explicit_rho, explicit_h).
  HEvaluation h(double rho) {
    HEvaluation e = h_untimed(rho);
    t_solves += e.seconds;
    explicit_rho = rho;
    explicit_h = e.h;
    return e;
  }

  HEvaluation h_untimed(double rho) {
    Timer t;
    HEvaluation e;
    e.rho = rho;
    if (!(rho > 0) || !std::isfinite(rho)) {
      e.h = e.h_lower = e.h_upper = kInf;
      e.seconds = t.seconds();
      return e;
    }
    const double sqN = std::sqrt(static_cast<double>(N));
    if (h_method == HMethod::TwoPoint) {
      two_point(rho, e);
    } else if (!(rho > spec.spectral_radius)) {
      e.method = h_method;
      e.h = e.h_lower = e.h_upper = kInf;
    } else if (h_method == HMethod::LevelSet) {
      const auto ls = detail::kyp_level_set(Ad, B, rho, s.level_set_tol, s.level_set_max_iter,
                                            s.unit_circle_tol, pole_angles);
      e.method = HMethod::LevelSet;
      e.iterations = ls.iterations;
      e.stable = true;
      e.h = sqN * ls.h;
      e.h_lower = sqN * ls.h;
      e.h_upper = sqN * ls.upper;
      if (!ls.converged) {
        // Fallback: the sweep brackets the supremum.
        const auto sw = detail::kyp_sweep(Ad, B, rho, s.sweep_points, s.sweep_max_evaluations, s.sweep_rel_gap);
        e.method = HMethod::Sweep;
        e.iterations += sw.evaluations;
        e.h_lower = sqN * std::max(sw.lower, ls.h);
        e.h_upper = sqN * sw.upper;
        e.h = e.h_lower;
      }
    } else {
      const auto sw = detail::kyp_sweep(Ad, B, rho, s.sweep_points, s.sweep_max_evaluations, s.sweep_rel_gap);
      e.method = HMethod::Sweep;
      e.iterations = sw.evaluations;
      e.stable = true;
      e.h = e.h_lower = sqN * sw.lower;
      e.h_upper = sqN * sw.upper;
    }
    e.seconds = t.seconds();
    return e;
  }

  // ---- omega*(rho) -------------------------------------------------------------------------

  /// Largest omega in [0, 1] with theta_hat omega^2 hval <= scale * eta(omega).
  double omega_star(double hval, double scale, int* iterations) const {
    if (iterations != nullptr) *iterations = 0;
    if (!(hval < kInf)) return 0.0;
    auto f = [&](double w) { return theta_hat * w * w * hval - scale * eta(w); };
    const double f1 = f(1.0);
    if (f1 <= 0.0) return 1.0;
    double lo = 0.0, flo = f(0.0);
    double hi = 1.0, fhi = f1;
    if (!monotone) {
      // Largest grid point where the condition holds; the root is in the next grid cell.
      const int K = std::max(64, 4 * s.monotonicity_checks);
      for (int k = K - 1; k >= 0; --k) {
        const double w = static_cast<double>(k) / K;
        const double fw = f(w);
        if (fw <= 0.0) {
          lo = w;
          flo = fw;
          hi = static_cast<double>(k + 1) / K;
          fhi = f(hi);
          break;
        }
      }
    } else {
      // Constant-eta guess brackets the root quickly.
      const double g = std::sqrt(scale * eta(1.0) / (theta_hat * hval));
      if (g > 0 && g < 1) {
        const double fg = f(g);
        if (fg <= 0) { lo = g; flo = fg; } else { hi = g; fhi = fg; }
      }
    }
    double other = lo;
    int its = 0;
    const double b = detail::kyp_brent(f, lo, hi, flo, fhi, s.root_tol * 1e-3, s.root_max_iter, &its, &other);
    if (iterations != nullptr) *iterations = its;
    // Return the end of the final bracket on the feasible side.
    const double fb = f(b);
    if (fb <= 0.0) return b;
    const double fo = f(other);
    if (fo <= 0.0) return other;
    return lo;
  }

  // ---- rigorous spectral bounds (b) --------------------------------------------------------

  struct SpectralBound {
    double lmax_upper = kInf;  // lambda_max(A) < lmax_upper (symmetric A)
    double lmin_lower = -kInf; // lambda_min(A) > lmin_lower
    std::string method;
  };

  /// Proves s > lambda_max(A) for symmetric A. Metzler A: M-matrix test (x > 0, (sI - A) x > 0
  /// componentwise with rounding allowances); otherwise a Cholesky of (s - delta) I - A.
  bool prove_upper(double s_try, double sign, std::string& how) {
    // sign = -1: prove s > lambda_max(A) using s I - A; sign = +1: s > lambda_max(-A).
    const Index nn = n();
    if (sign < 0 && spec.metzler && !dense) {
      const detail::ShiftedSymmetric op(As, s_try, -1.0);
      detail::Block x = detail::Block::Zero(nn, 1);
      const detail::Block ones = detail::Block::Ones(nn, 1);
      const auto cg = detail::kyp_block_cg_rows(op, ones, x, 1e-8, s.cg_max_iter);
      if (cg.indefinite) return false;
      // |fl(Px) - Px| <= gamma_{k+1} |P| |x| (k terms per row); one more for the diagonal's rounding.
      const bool ok = op.m_matrix_test(Vec(x.col(0)), gamma_k(op.max_row_terms() + 2.0));
      if (ok) how = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)";
      return ok;
    }
    if (sign < 0 && spec.metzler && dense) {
      Mat P = -Ad;
      P.diagonal().array() += s_try;
      const Vec x = P.llt().solve(Vec::Ones(nn));
      const Vec y = P * x;
      const Vec err = P.cwiseAbs() * x.cwiseAbs();
      const double g = gamma_k(nn + 1.0);
      const bool ok = (x.array() > 0).all() && ((y - g * err).array() > 0).all();
      if (ok) { how = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)"; return true; }
    }
    // Cholesky of (s I + sign A), shifted down by the rounding allowance.
    if (dense) {
      Mat P = sign * Ad;
      P.diagonal().array() += s_try;
      // one rounding per diagonal entry in forming s I -+ A (the negation is exact)
      const Mat E = Mat(P.diagonal().cwiseAbs().asDiagonal()) * (2.0 * kU);
      if (detail::proven_positive_definite(P, E)) {
        how = "Cholesky of s I -+ A (Jacobi-scaled, rounding allowance)";
        return true;
      }
      return false;
    }
    if (solve_method != SolveMethod::Cholmod) return false;
    SpMat P = shifted(As, s_try, sign);
    double trace = 0.0;
    for (Index i = 0; i < nn; ++i) trace += std::abs(P.coeff(i, i));
    const double delta = gamma_k(static_cast<double>(nn) + 1.0) * trace * 2.0;
    P = shifted(As, s_try - delta, sign);
    const bool ok = chol->factorize(P) == linalg::FactorStatus::Ok;
    if (ok) how = "CHOLMOD Cholesky of s I -+ A (shifted by the rounding allowance)";
    last_rho = kNaN;  // the factor now belongs to another matrix
    return ok;
  }

  SpectralBound spectral_bound(double rho) {
    SpectralBound out;
    const double glo = gersh_lo, ghi = gersh_hi;
    out.lmax_upper = ghi;
    out.lmin_lower = glo;
    std::string how_max = "Gershgorin", how_min = "Gershgorin";
    const double fr[] = {0.25, 0.5, 0.75, 0.9, 0.99};
    // The Lanczos estimates are needed only where Gershgorin does not reach below rho.
    if (ghi >= rho || (!spec.nonnegative && -glo >= rho)) ensure_spectrum();
    if (ghi >= rho && spec.lambda_max < rho) {
      for (double f : fr) {
        const double s_try = spec.lambda_max + f * (rho - spec.lambda_max);
        std::string how;
        if (prove_upper(s_try, -1.0, how)) {
          out.lmax_upper = std::min(out.lmax_upper, s_try);
          how_max = how;
          break;
        }
      }
    }
    if (spec.nonnegative) {
      // Perron-Frobenius: |lambda| <= lambda_max for a symmetric nonnegative matrix.
      out.lmin_lower = std::max(out.lmin_lower, -out.lmax_upper);
      how_min = "Perron-Frobenius (A >= 0)";
    } else if (-glo >= rho && -spec.lambda_min < rho) {
      for (double f : fr) {
        const double s_try = -spec.lambda_min + f * (rho + spec.lambda_min);
        std::string how;
        if (prove_upper(s_try, 1.0, how)) {
          out.lmin_lower = std::max(out.lmin_lower, -s_try);
          how_min = how;
          break;
        }
      }
    }
    out.method = "lambda_max: " + how_max + "; lambda_min: " + how_min;
    return out;
  }

  // ---- certificates ------------------------------------------------------------------------

  /// X of eq:LMI_test at rate rho_dare from the bounded-real DARE of (A/rho_dare, wc Bbar/rho_dare,
  /// c wc I) at level beta^2 = sqrt(gam), gam = c wc^2 h(rho_dare) < 1 its H-infinity level.
  /// Exactly symmetric (the matrix the check proves is the one returned); empty on failure.
  Mat riccati_x(const Mat& A, double rho_dare, double c, double wc, double gam) const {
    const Index nn = A.rows();
    if (!(gam > 0 && gam < 1.0)) return {};
    const double beta2 = std::sqrt(gam);  // beta^2 in (gam, 1): strict margins in both blocks
    const Mat Adisc = A / rho_dare;
    const Mat Bh = (std::sqrt(static_cast<double>(N)) * wc / rho_dare) * B;
    const Mat G0 = -(Bh * Bh.transpose()) / beta2;
    const Mat H0 = Mat::Identity(nn, nn) * (c * c * wc * wc / beta2);
    const detail::DareResult dr = detail::kyp_sda_dare(Adisc, G0, H0, 100, 1e-15);
    if (!dr.converged || !dr.Y.allFinite()) return {};
    const Mat X = dr.Y / (rho_dare * rho_dare);
    return 0.5 * (X + X.transpose());
  }

  /// (a): X from the bounded-real DARE and the rigorous check of eq:LMI_test at rho.
  /// First the DARE at rho itself. Its X satisfies the LMI with slack (1/beta^2 - 1) c^2 wc^2 I in
  /// the state block only, which for a tiny c wc (rho near the spectral radius of a non-normal A)
  /// is below the rounding of forming M from (A, X): the check cannot prove it (tests/soundness,
  /// random instances 1009 and 1033). Then a better-centred X: the DARE at rho' < rho, where
  /// the level c wc^2 h(rho') is still <= sqrt(gam) (half the slack). Its X holds at rho' and so at
  /// rho with the extra state-block slack (rho^2 - rho'^2) X, a fixed fraction of X.
  bool riccati_certificate(double rho, double hval, ExactResult& r) {
    const Mat A = dense ? Ad : Mat(As);
    const double margin = s.certificate_margin;
    const double wc = omega_star(hval, 1.0 - margin, nullptr);
    if (!(wc > 0)) return false;
    const double c = theta_hat / eta(wc);
    const double gam = c * wc * wc * hval;  // H-infinity level of (A/rho, wc Bbar/rho, c wc I)
    if (!(gam < 1.0)) return false;
    auto attempt = [&](double rho_dare, double gam_dare) {
      const Mat X = riccati_x(A, rho_dare, c, wc, gam_dare);
      if (X.size() == 0) return false;
      double me = kNaN;
      const bool ok = kyp_check_lmi_test(A, B, N, X, 1.0, c, wc, rho, &me, s.riccati_lmi_margin, s.riccati_safety);
      r.X = X;
      r.lambda = 1.0;
      r.lmi_max_eigenvalue = me;
      r.riccati_rho = rho_dare;
      if (ok) r.omega_certified = wc;
      return ok;
    };
    if (attempt(rho, gam)) return true;
    if (!dense) ensure_spectrum();
    const double sr = spec.spectral_radius;
    if (!(rho > sr)) return false;
    const double gam_target = std::sqrt(gam);  // in (gam, 1)
    // largest shift t (rho - sr), t = 10^-1 ... 10^-10, whose level stays below gam_target
    // (h decreasing in rho: the first t that fits is the largest)
    for (double t = 1e-1; t >= 1e-10; t *= 0.1) {
      const double rho_dare = rho - t * (rho - sr);
      if (!(rho_dare > sr && rho_dare < rho)) continue;
      const HEvaluation e = h_untimed(rho_dare);
      const double hd = e.h_upper;
      if (!(hd < kInf)) continue;
      const double gam_dare = std::max(gam, c * wc * wc * hd);
      if (!(gam_dare <= gam_target)) continue;
      return attempt(rho_dare, gam_dare);
    }
    return false;
  }

  /// (b): rigorous upper bound on h(rho) from the last solves and their residuals.
  bool frequency_certificate(double rho, ExactResult& r) {
    if (!spec.symmetric) return false;
    if (!(last_rho == rho)) {
      HEvaluation e;
      two_point(rho, e);
      if (!e.stable) return false;
    }
    // The solves and their residual norms are kept before the spectral proofs (which may reuse
    // the CHOLMOD factor).
    const SideSolve sm = side[0];
    const SideSolve sp = plus_dominated ? SideSolve{} : side[1];
    const SpectralBound sb = spectral_bound(rho);
    r.spectral_bound_method = sb.method;
    r.spectral_radius_upper = std::max(sb.lmax_upper, -sb.lmin_lower);
    if (!(rho > r.spectral_radius_upper)) return false;
    const double gap_minus = rho - sb.lmax_upper;  // <= lambda_min(rho I - A)
    const double gap_plus = rho + sb.lmin_lower;   // <= lambda_min(rho I + A)
    auto side_bound = [&](const SideSolve& sd, double gap) {
      // The true solution is Y_hat + P^{-1} R, ||P^{-1}|| <= 1 / gap; ||R|| <= ||fl(R)|| + allowance.
      const double rnorm = (sd.res_fro + sd.res_err) * (1.0 + 4.0 * kU);
      return block_norm_upper(sd.Y) + rnorm / gap;
    };
    if (!sm.valid || (!plus_dominated && !sp.valid)) return false;
    double worst = side_bound(sm, gap_minus);
    if (!plus_dominated) worst = std::max(worst, side_bound(sp, gap_plus));
    const double ub = std::sqrt(static_cast<double>(N)) * (1.0 + 4.0 * kU) * worst;
    r.h_upper = ub;
    if (plus_dominated) r.spectral_bound_method += "; z = -1 dominated (lambda_min(A) >= 0, Gershgorin)";
    // The same slack as the Riccati certificate (docs/exact-design.md section 6): the root of
    // theta_hat w^2 h_upper = (1 - certificate_margin) eta(w). The bound on h is rigorous but
    // theta_hat and eta(w) are floating-point values (SVD / eigenvalues); at the bare root (scale 1)
    // the condition held with a relative margin of ~1e-14, below their accuracy, so the certificate
    // rested on rounding (found by tests/soundness, regression test
    // Soundness.ExactFrequencyBoundKeepsCertificateMargin).
    const double wc = omega_star(ub, 1.0 - s.certificate_margin, nullptr);
    r.omega_certified = wc;
    return wc > 0;
  }
};

// ------------------------------------------------------------------------------------------

ExactDesigner::ExactDesigner(ExactSettings settings) : m_impl(std::make_unique<Impl>()) {
  if (auto msg = settings.validate()) throw invalid_input("ExactSettings: " + *msg);
  m_impl->s = settings;
}
ExactDesigner::~ExactDesigner() = default;
ExactDesigner::ExactDesigner(ExactDesigner&&) noexcept = default;
ExactDesigner& ExactDesigner::operator=(ExactDesigner&&) noexcept = default;

namespace {

void validate_common(Index n, const Mat& B, int N, double theta_hat, const EtaFunction& eta) {
  if (n < 1) throw invalid_input("A must be at least 1 x 1, got 0 x 0");
  validate::dimensions(B, n, B.cols(), "B");
  if (B.cols() < 1) throw invalid_input("B must have at least one column, got 0");
  validate::finite(B, "B");
  if (N < 1) throw invalid_input("N (number of firms) must be >= 1, got " + std::to_string(N));
  if (!(theta_hat > 0) || !std::isfinite(theta_hat))
    throw invalid_input("theta_hat must be finite and > 0, got " + std::to_string(theta_hat));
  if (!eta) throw invalid_input("eta must be a callable eta(omega), got an empty function");
  for (double w : {0.0, 0.5, 1.0}) {
    const double v = eta(w);
    if (!(v > 0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "eta(omega) must be finite and > 0 on [0, 1], got eta(" << w << ") = " << v;
      throw invalid_input(os.str());
    }
  }
}

}  // namespace

void ExactDesigner::setup(const Mat& A, const Mat& B, int N, double theta_hat, EtaFunction eta) {
  validate::square(A, "A");
  validate::finite(A, "A");
  validate_common(A.rows(), B, N, theta_hat, eta);
  auto& d = *m_impl;
  d.dense = true;
  d.Ad = A;
  d.As = SpMat();
  d.B = B;
  d.N = N;
  d.theta_hat = theta_hat;
  d.eta = std::move(eta);
  d.spec = SpectralInfo{};
  d.pole_angles.clear();
  d.chol.reset();
  d.predicted_fill = 0.0;
  d.reset_solves();
  d.gersh_lo = -kInf;
  d.gersh_hi = kInf;
  d.plus_dominated = false;
  d.finish_setup(true);
}

void ExactDesigner::setup(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta) {
  validate::square(A, "A");
  validate::finite(A, "A");
  validate_common(A.rows(), B, N, theta_hat, eta);
  auto& d = *m_impl;
  d.B = B;
  d.N = N;
  d.theta_hat = theta_hat;
  d.eta = std::move(eta);
  d.spec = SpectralInfo{};
  d.pole_angles.clear();
  d.chol.reset();
  d.predicted_fill = 0.0;
  d.reset_solves();
  d.gersh_lo = -kInf;
  d.gersh_hi = kInf;
  d.plus_dominated = false;
  d.B_rows.resize(0, 0);
  d.B_unique.resize(0, 0);
  d.unique_cols.clear();
  d.v_max.resize(0);
  d.As = A;
  d.As.makeCompressed();
  // One pass proves exact symmetry (the usual case); the tolerance check only when it fails.
  d.as_exactly_symmetric = detail::exactly_symmetric(d.As);
  const bool symmetric = d.as_exactly_symmetric || is_symmetric(d.As, d.s.symmetry_tol);
  if (!symmetric && A.rows() <= 3000) {
    d.dense = true;  // general A: the dense level-set method
    d.Ad = Mat(A);
    d.As = SpMat();
    d.finish_setup(true);
    return;
  }
  d.dense = false;
  d.Ad = Mat();
  d.finish_setup(false);
}

namespace {

double theta_of_norm(const std::function<double(double)>& f, double norm_A) {
  if (!f) throw invalid_input("theta_hat_of_norm_A must be a callable theta_hat(||A||), got an empty function");
  const double t = f(norm_A);
  if (!(t > 0) || !std::isfinite(t)) {
    std::ostringstream os;
    os << "theta_hat_of_norm_A(||A|| = " << norm_A << ") must be finite and > 0, got " << t;
    throw invalid_input(os.str());
  }
  return t;
}

}  // namespace

void ExactDesigner::setup(const Mat& A, const Mat& B, int N, const std::function<double(double)>& theta_hat_of_norm_A,
                          EtaFunction eta) {
  setup(A, B, N, 1.0, std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = theta_of_norm(theta_hat_of_norm_A, norm_A());
}

void ExactDesigner::setup(const SpMat& A, const Mat& B, int N,
                          const std::function<double(double)>& theta_hat_of_norm_A, EtaFunction eta) {
  setup(A, B, N, 1.0, std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = theta_of_norm(theta_hat_of_norm_A, norm_A());
}

double ExactDesigner::theta_hat() const { return m_impl->theta_hat; }

double ExactDesigner::norm_A() const {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::norm_A called before setup()");
  if (d.spec.symmetric) {
    d.ensure_spectrum();
    return std::max(std::abs(d.spec.lambda_max), std::abs(d.spec.lambda_min));
  }
  Eigen::JacobiSVD<Mat> svd(d.Ad);  // general A is dense here
  return svd.singularValues().size() > 0 ? svd.singularValues()(0) : 0.0;
}

void ExactDesigner::set_game(double theta_hat, EtaFunction eta) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::set_game called before setup()");
  validate_common(d.n(), d.B, d.N, theta_hat, eta);
  d.theta_hat = theta_hat;
  d.eta = std::move(eta);
  d.check_monotone();
}

HEvaluation ExactDesigner::h(double rho) {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::h called before setup()");
  return m_impl->h(rho);
}

double ExactDesigner::omega_star_from_h(double h_value, int* iterations) const {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::omega_star_from_h called before setup()");
  return m_impl->omega_star(h_value, 1.0, iterations);
}

ExactResult ExactDesigner::solve(double rho) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::solve called before setup()");
  if (!(rho > 0) || !std::isfinite(rho))
    throw invalid_input("rho must be finite and > 0, got " + std::to_string(rho));
  Timer total;
  ExactResult r;
  r.rho = rho;
  r.spectral = d.spec;
  r.info.spectral_s = d.spec.seconds;
  r.h_eval = d.h(rho);
  r.info.solves_s = r.h_eval.seconds;
  r.h = r.h_eval.h;
  if (!(r.h < kInf)) {
    r.status = Status::PrimalInfeasible;
    r.omega = 0.0;
    r.message = "rho = " + std::to_string(rho) +
                " is not above the spectral radius of A: eq:LMI_test is infeasible for every omega";
    r.info.total_s = total.seconds();
    return r;
  }
  Timer tw;
  r.omega = d.omega_star(r.h, 1.0, &r.info.omega_iterations);
  r.info.omega_s = tw.seconds();
  r.status = Status::Solved;
  std::ostringstream msg;
  msg << "omega*(" << rho << ") = " << r.omega << " (h = " << r.h << ", "
      << to_string(r.h_eval.method);
  if (r.h_eval.method == HMethod::TwoPoint) msg << ", " << to_string(r.h_eval.solve_method);
  msg << ")";
  if (r.h_eval.method == HMethod::Sweep) {
    r.status = Status::AlmostSolved;
    msg << "; level set did not converge, sweep bracket [" << r.h_eval.h_lower << ", "
        << r.h_eval.h_upper << "]";
  }
  if (!d.monotone) msg << "; omega^2/eta(omega) not increasing on the grid";
  if (d.s.certify) {
    Timer tc;
    bool ok = false;
    if (d.n() <= d.s.riccati_max_n) {
      ok = d.riccati_certificate(rho, r.h_eval.h_upper, r);
      if (ok) r.backing = Backing::RiccatiLmi;
    }
    if (!ok && d.spec.symmetric) {
      ExactResult tmp = r;
      ok = d.frequency_certificate(rho, tmp);
      if (ok) {
        r.backing = Backing::FrequencyBound;
        r.omega_certified = tmp.omega_certified;
        r.h_upper = tmp.h_upper;
        r.spectral_radius_upper = tmp.spectral_radius_upper;
        r.spectral_bound_method = tmp.spectral_bound_method;
      } else {
        r.spectral_radius_upper = tmp.spectral_radius_upper;
        r.spectral_bound_method = tmp.spectral_bound_method;
      }
    }
    r.verified = ok;
    r.info.certificate_s = tc.seconds();
    if (ok) msg << "; certified (" << to_string(r.backing) << ") for omega <= " << r.omega_certified;
    if (ok && r.backing == Backing::RiccatiLmi && r.riccati_rho < rho)
      msg << " (X from the DARE at rho' = " << r.riccati_rho << ": the X of rho holds only within rounding)";
    else msg << "; not certified";
  }
  r.message = msg.str();
  r.info.total_s = total.seconds() + r.info.spectral_s;
  return r;
}

RhoMinResult ExactDesigner::rho_min(double omega) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::rho_min called before setup()");
  validate::in_range(omega, 0.0, 1.0, "omega");
  Timer t;
  RhoMinResult r;
  r.omega = omega;
  d.ensure_spectrum();
  const double sr = d.spec.spectral_radius;
  if (omega == 0.0) {
    r.rho = sr;
    r.at_spectral_radius = true;
    r.status = Status::Solved;
    r.message = "omega = 0: every rho > spectral radius is certified";
    r.seconds = t.seconds();
    return r;
  }
  const double L = d.eta(omega) / (d.theta_hat * omega * omega);  // need h(rho) <= L
  auto hval = [&](double rho) {
    ++r.iterations;
    return d.h_value(rho);
  };
  // In t = log(rho - sr), log h is close to linear (h ~ C / (rho - sr) near sr).
  // The smallest t at which an evaluation found the condition satisfied: the answer. (Taking the
  // feasible end of Brent's final bracket by re-evaluating could fail when h is re-evaluated
  // with a different CG initial guess and the sign flips at the 1e-12 level; the old fallback to
  // the far end of the initial bracket then returned a rho well above rho_min.)
  double t_feasible = kInf;
  auto g = [&](double tt) {
    const double hv = hval(sr + std::exp(tt));
    const double v = hv < kInf ? std::log(hv / L) : 1e300;
    if (v <= 0 && tt < t_feasible) t_feasible = tt;
    return v;
  };
  const double scale = std::max(sr, 1e-3);
  double thi = std::log(scale * 1e-2);
  double ghi = g(thi);
  int guard = 0;
  while (ghi > 0 && guard++ < 60) {
    thi += std::log(4.0);
    ghi = g(thi);
  }
  if (ghi > 0) {
    r.status = Status::MaxIterations;
    r.message = "no rho found with h(rho) <= eta/(theta_hat omega^2)";
    r.seconds = t.seconds();
    return r;
  }
  double tlo = thi - std::log(4.0);
  double glo = g(tlo);
  const double tmin = std::log(std::max(sr, 1e-300) * 1e-15 + 1e-300);
  while (glo <= 0 && tlo > tmin) {
    thi = tlo;
    ghi = glo;
    tlo -= std::log(10.0);
    glo = g(tlo);
  }
  if (glo <= 0) {
    r.rho = sr + std::exp(tlo);
    r.h = hval(r.rho);
    r.at_spectral_radius = true;
    r.status = Status::Solved;
    r.message = "the condition holds down to the spectral radius (B has no component on the top eigenvector)";
    r.seconds = t.seconds();
    return r;
  }
  // Brent in t; the width tolerance maps to a relative tolerance on rho.
  const double width = d.s.root_tol * (sr + std::exp(thi)) / std::exp(thi);
  double other = tlo;
  int its = 0;
  const double tb = detail::kyp_brent(g, tlo, thi, glo, ghi, width, d.s.root_max_iter, &its, &other);
  (void)tb;
  (void)other;
  const double tf = std::min(t_feasible, thi);  // ghi <= 0 was evaluated: thi is feasible
  r.rho = sr + std::exp(tf);
  r.h = hval(r.rho);
  if (d.use_krylov() && d.krylov) {
    // Check the quadrature at the answer against explicit solves; on disagreement, redo rho_min
    // with explicit solves only (correct first, fast when the quadrature is accurate).
    const double he = d.h(r.rho).h;
    const double diff = std::abs(he - r.h) / std::max(std::abs(he), 1e-300);
    if (!(diff <= d.s.krylov_check_tol)) {
      d.krylov_failed = true;
      RhoMinResult again = rho_min(omega);
      again.iterations += r.iterations;
      again.message += "; block Lanczos quadrature rejected (differs from explicit solves by " + std::to_string(diff) + ")";
      again.seconds = t.seconds();
      return again;
    }
    r.h = he;
  }
  r.status = Status::Solved;
  std::ostringstream os;
  os << "rho_min(" << omega << ") = " << r.rho << " (h = " << r.h << ", " << r.iterations
     << " h evaluations";
  if (d.use_krylov() && d.krylov) os << ", block Lanczos quadrature, " << d.krylov->steps() << " block steps";
  os << ")";
  r.message = os.str();
  r.seconds = t.seconds();
  return r;
}

FrontierResult ExactDesigner::frontier(std::vector<double> rhos) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  Timer t;
  FrontierResult f;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  std::sort(rhos.begin(), rhos.end());
  for (double rho : rhos)
    if (!(rho > 0) || !std::isfinite(rho))
      throw invalid_input("frontier: every rho must be finite and > 0, got " + std::to_string(rho));
  for (double rho : rhos) {
    const double hv = d.h_value(rho);
    ++f.h_evaluations;
    Timer tw;
    f.points.push_back({rho, d.omega_star(hv, 1.0, nullptr), hv});
    f.timing.omega_s += tw.seconds();
  }
  std::string how = "explicit solves";
  if (d.use_krylov() && d.krylov && !f.points.empty()) {
    // Check the quadrature against explicit solves at the two ends (the smallest rho is the
    // hardest for both).
    f.krylov_steps = d.krylov->steps();
    double worst = 0.0;
    for (std::size_t k : {f.points.size() - 1, std::size_t{0}}) {
      // The largest rho is often rho_min(1), whose explicit value rho_min has just computed.
      const double rk = f.points[k].rho;
      double he = d.explicit_h;
      if (!(d.explicit_rho == rk)) {
        he = d.h(rk).h;
        ++f.h_evaluations;
      }
      const double q = f.points[k].h;
      const double diff = he == q ? 0.0 : std::abs(he - q) / std::max(std::abs(he), 1e-300);
      worst = std::max(worst, std::isfinite(diff) ? diff : kInf);
    }
    f.krylov_check = worst;
    std::ostringstream os;
    os << "block Lanczos quadrature (" << f.krylov_steps << " block steps; explicit solves at both ends differ by "
       << worst << ")";
    how = os.str();
    if (!(worst <= d.s.krylov_check_tol)) {
      for (auto& p : f.points) {
        const HEvaluation e = d.h(p.rho);
        ++f.h_evaluations;
        p.h = e.h;
        p.omega = d.omega_star(e.h, 1.0, nullptr);
      }
      how += " above krylov_check_tol: every point recomputed by explicit solves";
      d.krylov_failed = true;
    }
  }
  f.timing.spectral_s = d.t_spectral - t0_spectral;
  f.timing.krylov_s = d.t_krylov - t0_krylov;
  f.timing.solves_s = d.t_solves - t0_solves;
  f.status = Status::Solved;
  f.message = std::to_string(f.points.size()) + " frontier points, h by " + how;
  f.seconds = t.seconds();
  return f;
}

FrontierResult ExactDesigner::frontier(int points) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  if (points < 2) throw invalid_input("frontier: points must be >= 2, got " + std::to_string(points));
  Timer t;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  const RhoMinResult rm = rho_min(1.0);
  if (rm.status != Status::Solved) {
    FrontierResult f;
    f.status = rm.status;
    f.message = "rho_min(1) failed: " + rm.message;
    f.seconds = t.seconds();
    return f;
  }
  const double sr = d.spec.spectral_radius;
  const double span = rm.rho - sr;
  std::vector<double> rhos;
  for (int k = 0; k < points - 1; ++k) {
    const double frac = std::pow(10.0, -2.0 + 2.0 * k / (points - 1));
    rhos.push_back(sr + frac * span);
  }
  rhos.push_back(rm.rho);
  FrontierResult f = frontier(rhos);
  f.timing.spectral_s = d.t_spectral - t0_spectral;
  f.timing.krylov_s = d.t_krylov - t0_krylov;
  f.timing.solves_s = d.t_solves - t0_solves;
  f.rho_min_at_omega_1 = rm.rho;
  f.h_evaluations += rm.iterations;
  f.seconds = t.seconds();
  return f;
}

const SpectralInfo& ExactDesigner::spectral() const {
  if (m_impl->ready) m_impl->ensure_spectrum();
  return m_impl->spec;
}
const SpectralInfo& ExactDesigner::spectral_known() const { return m_impl->spec; }
const ExactSettings& ExactDesigner::settings() const { return m_impl->s; }

ExactResult exact_design(const Mat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

ExactResult exact_design(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

}  // namespace coevo::certificate
