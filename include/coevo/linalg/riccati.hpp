// The discrete algebraic Riccati equation by the structure-preserving doubling algorithm (SDA).
// Header-only (dense, O(n^3) per doubling step).
#pragma once
#include <algorithm>

#include <Eigen/Dense>

#include "coevo/core/types.hpp"

namespace coevo::linalg {

struct DareResult {
  Mat Y;
  int iterations = 0;
  bool converged = false;
  double residual = 0.0;  ///< ||Riccati residual||_F / max(1, ||Y||_F)
};

/// Stabilizing solution of the DARE Y = Ad^T Y (I + G Y)^{-1} Ad + H by structure-preserving
/// doubling, G and H symmetric. For the bounded-real case G = -Bd Bd^T, H = Cd^T Cd. Stops when
/// the change of H_k is below tol max(1, ||H_k||_F) and A_k has vanished, or after max_iter
/// doublings; the residual is that of the original equation at the returned Y.
[[nodiscard]] inline DareResult dare_doubling(const Mat& Ad, const Mat& G, const Mat& H, int max_iter, double tol);

// ---------------------------------------------------------------------------------------------

inline DareResult dare_doubling(const Mat& Ad, const Mat& G0, const Mat& H0, int max_iter, double tol) {
  DareResult out;
  const Index n = Ad.rows();
  Mat Ak = Ad, Gk = G0, Hk = H0;
  const Mat I = Mat::Identity(n, n);
  for (int k = 0; k < max_iter; ++k) {
    out.iterations = k + 1;
    Eigen::PartialPivLU<Mat> W(I + Gk * Hk);
    const Mat WA = W.solve(Ak);  // (I + G H)^{-1} A
    const Mat WG = W.solve(Gk);  // (I + G H)^{-1} G
    const Mat Hn = Hk + Ak.transpose() * Hk * WA;
    const Mat Gn = Gk + Ak * WG * Ak.transpose();
    const Mat An = Ak * WA;
    const double change = (Hn - Hk).norm();
    Hk = 0.5 * (Hn + Hn.transpose());
    Gk = 0.5 * (Gn + Gn.transpose());
    Ak = An;
    if (!Hk.allFinite()) break;
    if (change <= tol * std::max(1.0, Hk.norm()) && Ak.norm() <= 1e-8) {
      out.converged = true;
      break;
    }
  }
  out.Y = Hk;
  // Residual of Y = Ad^T Y (I + G0 Y)^{-1} Ad + H0.
  Eigen::PartialPivLU<Mat> W(I + G0 * Hk);
  const Mat R = Ad.transpose() * Hk * W.solve(Ad) + H0 - Hk;
  out.residual = R.norm() / std::max(1.0, Hk.norm());
  return out;
}

}  // namespace coevo::linalg
