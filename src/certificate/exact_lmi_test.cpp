// The matrix of eq:LMI_test, its rounding bound and the floating-point check of a certificate.
#include "exact_design_impl.hpp"

namespace coevo::certificate {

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
}  // namespace coevo::certificate
