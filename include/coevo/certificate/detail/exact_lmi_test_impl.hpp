// Definitions of the LMI of eq:LMI_test, its rounding bound and the floating-point check of a
// certificate (detail/exact_kernels.hpp), in any real scalar S: every allowance uses the unit
// roundoff of S (linalg/rounding.hpp), so the proof holds for the arithmetic it runs in.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/rounding.hpp"

namespace coevo::certificate::detail {

/// |A - A^T| <= tol max(1, max |A_ij|) entrywise.
template <typename S>
bool is_symmetric(const MatX<S>& A, S tol) {
  const S scale = std::max(S(1), A.cwiseAbs().maxCoeff());
  return (A - A.transpose()).cwiseAbs().maxCoeff() <= tol * scale;
}

template <typename S>
MatX<S> kyp_lmi_test_matrix(const MatX<S>& A, const MatX<S>& B, int N, const MatX<S>& X, Same<S> lambda,
                            Same<S> c, Same<S> omega, Same<S> rho) {
  const Index n = A.rows(), m = B.cols();
  const Index p = static_cast<Index>(N) * m;
  MatX<S> Bbar(n, p);
  for (int i = 0; i < N; ++i) Bbar.middleCols(static_cast<Index>(i) * m, m) = B;  // firm-major
  const Index dim = 2 * n + p;
  MatX<S> M = MatX<S>::Zero(dim, dim);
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

template <typename S>
MatX<S> kyp_lmi_test_formation_error(const MatX<S>& A, const MatX<S>& B, int N, const MatX<S>& X, Same<S> lambda,
                                     Same<S> c, Same<S> omega, Same<S> rho) {
  const Index n = A.rows(), m = B.cols();
  const Index p = static_cast<Index>(N) * m;
  const MatX<S> Xa = X.cwiseAbs();
  const MatX<S> AtX = A.cwiseAbs().transpose() * Xa;  // |A|^T |X|
  const MatX<S> BtX = B.cwiseAbs().transpose() * Xa;  // |B|^T |X| (each firm's block of |Bbar|^T |X|)
  // Per entry of kyp_lmi_test_matrix: products of length <= n + 1 (omega Bbar^T times X), the
  // scalar rho^2 (1 rounding), the scalar lambda c^2 omega^2 (4 roundings, plus 3 for c =
  // theta_hat / eta itself, so the proof holds for the exact quotient) and one sum on the
  // diagonal: every entry is within gamma_{n+8} of its magnitude term. The factor 2 covers the
  // rounding of computing the magnitudes |A|^T |X| here (sums of nonnegative terms, relative
  // error <= gamma_n) and of the scaling.
  const S g = S(2) * linalg::gamma_k_of<S>(static_cast<S>(n) + S(8));
  MatX<S> E = MatX<S>::Zero(2 * n + p, 2 * n + p);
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

template <typename S>
bool proven_positive_definite(const MatX<S>& M, const MatX<S>& E, Same<S> safety) {
  const Index d = M.rows();
  if (d == 0) return true;
  if (!(safety >= S(1))) return false;
  if (E.rows() != d || E.cols() != d) return false;
  if (!M.allFinite() || !E.allFinite()) return false;
  // Any symmetric F with |F| <= E satisfies F >= -diag(E 1) (Gershgorin: diag(E 1) + F is
  // diagonally dominant with a nonnegative diagonal), so M + F >= P := M - diag(E 1). The factor
  // 1 + gamma_{d+1} covers the rounding of the row sums (nonnegative terms).
  const VecX<S> r =
      (safety * (S(1) + linalg::gamma_k_of<S>(static_cast<S>(d) + S(1)))) * E.cwiseAbs().rowwise().sum();
  MatX<S> P = S(0.5) * (M + M.transpose());
  P.diagonal() -= r;
  const VecX<S> diag = P.diagonal();
  if (!(diag.array() > S(0)).all()) return false;
  // Jacobi scaling T = D P D (a congruence: same inertia). fl(T) is within 4 u |T| entrywise of
  // D fl(P) D (two products, and the rounding u |P_ii| of the diagonal subtraction above), so by
  // Gershgorin again T >= fl(T) - diag(gamma_4 |fl(T)| 1).
  const VecX<S> dinv = diag.array().rsqrt().matrix();
  MatX<S> T = dinv.asDiagonal() * P * dinv.asDiagonal();
  const VecX<S> g = (safety * linalg::gamma_k_of<S>(S(4))) * T.cwiseAbs().rowwise().sum();
  // Demmel: a floating-point Cholesky of C that runs to the end gives C + dC = L L^T with
  // |dC| <= gamma_{d+1} |L| |L^T|, so ||dC||_2 <= gamma_{d+1} ||L||_F^2 <= gamma_{d+1} trace(C) /
  // (1 - gamma_{d+1}). With C = fl(T) - diag(g) - delta I and delta = 2 gamma_{d+1} trace(fl(T))
  // (which also covers the rounding of forming C), C >= -||dC|| I gives fl(T) - diag(g) > 0.
  const S delta =
      safety * S(2) * linalg::gamma_k_of<S>(static_cast<S>(d) + S(1)) * T.diagonal().cwiseAbs().sum();
  T.diagonal() -= g;
  T.diagonal().array() -= delta;
  Eigen::LLT<MatX<S>> llt(T);
  return llt.info() == Eigen::Success;
}

template <typename S>
bool kyp_check_lmi_test(const MatX<S>& A, const MatX<S>& B, int N, const MatX<S>& X, Same<S> lambda, Same<S> c,
                        Same<S> omega, Same<S> rho, S* max_eig, Same<S> tol, Same<S> safety) {
  validate::square(A, "A");
  if (!(safety >= S(1)))
    throw invalid_input("safety: expected >= 1, found " + std::to_string(static_cast<double>(safety)));
  validate::dimensions(B, A.rows(), B.cols(), "B");
  validate::dimensions(X, A.rows(), A.rows(), "X");
  if (max_eig != nullptr) *max_eig = std::numeric_limits<S>::quiet_NaN();
  if (!X.allFinite() || !(lambda >= S(0))) return false;
  if (!is_symmetric<S>(X, S(1e-12))) return false;
  const MatX<S> Xs = S(0.5) * (X + X.transpose());
  // The proof is for Xs (X itself when X is exactly symmetric, as the Riccati X returned is).
  const MatX<S> M = kyp_lmi_test_matrix<S>(A, B, N, Xs, lambda, c, omega, rho);
  if (max_eig != nullptr && M.rows() <= 1200) {
    Eigen::SelfAdjointEigenSolver<MatX<S>> es(M, Eigen::EigenvaluesOnly);
    *max_eig = es.eigenvalues().maxCoeff();
  }
  // -M_exact = -fl(M) - F with |F| <= E (the formation error): proven positive definite when
  // -fl(M) - diag(E 1) is (paper eq:LMI_test, strictly).
  MatX<S> E = kyp_lmi_test_formation_error<S>(A, B, N, Xs, lambda, c, omega, rho);
  E.diagonal().array() += tol * std::max(S(1), M.cwiseAbs().maxCoeff());
  return proven_positive_definite<S>(Xs, MatX<S>::Zero(Xs.rows(), Xs.cols()), safety) &&
         proven_positive_definite<S>(-M, E, safety);
}

}  // namespace coevo::certificate::detail
