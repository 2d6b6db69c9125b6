// An independent check of paper eq:LMI_test for the exact-design tests, written with plain Eigen
// only (it calls nothing of coevo::certificate): the matrix is assembled here from
// (A, B, N, X, lambda, c, omega, rho) as printed in the paper, and "M < 0" is decided by
// Eigen's SelfAdjointEigenSolver against an allowance for the rounding of forming M here and
// of the eigensolver; "X > 0" by Eigen's LLT and the smallest eigenvalue.
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "coevo/core/types.hpp"

namespace coevo::test {

/// [[-rho^2 X + lambda c^2 w^2 I, 0, A' X], [0, -lambda I, w Bbar' X], [X A, w X Bbar, -X]],
/// Bbar = [B ... B] (N copies); with magnitudes = true every term in absolute value.
inline Mat eq_lmi_test_matrix(const Mat& A, const Mat& B, Index N, const Mat& X, double lambda, double c,
                              double omega, double rho, bool magnitudes = false) {
  const Index n = A.rows(), m = B.cols(), p = N * m;
  const Mat Aa = magnitudes ? Mat(A.cwiseAbs()) : A;
  const Mat Xa = magnitudes ? Mat(X.cwiseAbs()) : X;
  Mat Bbar(n, p);
  for (Index i = 0; i < N; ++i) Bbar.middleCols(i * m, m) = magnitudes ? Mat(B.cwiseAbs()) : B;
  const double sg = magnitudes ? 1.0 : -1.0;
  Mat M = Mat::Zero(2 * n + p, 2 * n + p);
  M.topLeftCorner(n, n) = sg * rho * rho * Xa + lambda * c * c * omega * omega * Mat::Identity(n, n);
  M.block(n, n, p, p) = sg * lambda * Mat::Identity(p, p);
  M.block(0, n + p, n, n) = Aa.transpose() * Xa;
  M.block(n + p, 0, n, n) = Xa * Aa;
  M.block(n, n + p, p, n) = omega * Bbar.transpose() * Xa;
  M.block(n + p, n, n, p) = omega * Xa * Bbar;
  M.bottomRightCorner(n, n) = sg * Xa;
  return M;
}

/// M < 0 beyond rounding is decided twice: on M itself and on the Jacobi-scaled S = D M D,
/// D = diag(|M_ii|)^(-1/2) (same inertia by Sylvester's law; needed when X has a wide spectrum,
/// as near the spectral radius of a non-normal A), each against its own allowance.
struct IndependentLmiCheck {
  double lambda_max_M = 0.0;  ///< largest eigenvalue of the matrix assembled here
  double allowance = 0.0;     ///< rounding of forming it (Frobenius norm of the entrywise bound) + eigensolver
  double lambda_max_S = 0.0;  ///< the same for the scaled matrix
  double allowance_S = 0.0;
  double lambda_min_X = 0.0;
  bool x_llt = false;         ///< Eigen's LLT of X succeeded
  /// eq:LMI_test strictly, beyond the rounding allowance, and X > 0
  [[nodiscard]] bool holds() const {
    return (lambda_max_M < -allowance || lambda_max_S < -allowance_S) && x_llt && lambda_min_X > 0.0;
  }
};

inline IndependentLmiCheck independent_lmi_test_check(const Mat& A, const Mat& B, Index N, const Mat& X,
                                                      double lambda, double c, double omega, double rho) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const Mat Xs = 0.5 * (X + X.transpose());
  const Mat M = eq_lmi_test_matrix(A, B, N, Xs, lambda, c, omega, rho);
  const Mat Mabs = eq_lmi_test_matrix(A, B, N, Xs, lambda, c, omega, rho, true);
  const double k = static_cast<double>(A.rows()) + 8.0;  // longest product here, plus the scalar factors
  IndependentLmiCheck out;
  Eigen::SelfAdjointEigenSolver<Mat> es(M, Eigen::EigenvaluesOnly);
  out.lambda_max_M = es.eigenvalues().maxCoeff();
  out.allowance = k * eps * Mabs.norm() + 64.0 * static_cast<double>(M.rows()) * eps * M.norm();
  const Vec d = M.diagonal().cwiseAbs().cwiseMax(std::numeric_limits<double>::min()).cwiseSqrt().cwiseInverse();
  const Mat S = d.asDiagonal() * M * d.asDiagonal();
  const Mat Sabs = d.asDiagonal() * Mabs * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Mat> ess(S, Eigen::EigenvaluesOnly);
  out.lambda_max_S = ess.eigenvalues().maxCoeff();
  out.allowance_S = (k + 4.0) * eps * Sabs.norm() + 64.0 * static_cast<double>(S.rows()) * eps * S.norm();
  Eigen::SelfAdjointEigenSolver<Mat> ex(Xs, Eigen::EigenvaluesOnly);
  out.lambda_min_X = ex.eigenvalues().minCoeff();
  out.x_llt = Eigen::LLT<Mat>(Xs).info() == Eigen::Success;
  return out;
}

}  // namespace coevo::test
