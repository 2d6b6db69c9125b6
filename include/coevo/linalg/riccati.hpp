// The discrete algebraic Riccati equation by the structure-preserving doubling algorithm (SDA).
// Header-only (dense, O(n^3) per doubling step), in any real scalar S (double by default).
#pragma once
#include <algorithm>
#include <type_traits>

#include <Eigen/Dense>

#include "coevo/core/scalar_types.hpp"
#include "coevo/core/types.hpp"

namespace coevo::linalg {

template <typename S>
struct BasicDareResult {
  MatX<S> Y;
  int iterations = 0;
  bool converged = false;
  S residual = 0;  ///< ||Riccati residual||_F / max(1, ||Y||_F)
};
using DareResult = BasicDareResult<double>;

/// Stabilizing solution of the DARE Y = Ad^T Y (I + G Y)^{-1} Ad + H by structure-preserving
/// doubling, G and H symmetric. For the bounded-real case G = -Bd Bd^T, H = Cd^T Cd. Stops when
/// the change of H_k is below tol max(1, ||H_k||_F) and A_k has vanished, or after max_iter
/// doublings; the residual is that of the original equation at the returned Y.
template <typename S>
[[nodiscard]] BasicDareResult<S> dare_doubling(const MatX<S>& Ad, const MatX<S>& G, const MatX<S>& H, int max_iter,
                                               std::type_identity_t<S> tol);
/// The same in double for any Eigen expression.
[[nodiscard]] inline DareResult dare_doubling(const Mat& Ad, const Mat& G, const Mat& H, int max_iter, double tol) {
  return dare_doubling<double>(Ad, G, H, max_iter, tol);
}

// ---------------------------------------------------------------------------------------------

template <typename S>
BasicDareResult<S> dare_doubling(const MatX<S>& Ad, const MatX<S>& G0, const MatX<S>& H0, int max_iter,
                                 std::type_identity_t<S> tol) {
  using M = MatX<S>;
  BasicDareResult<S> out;
  const Index n = Ad.rows();
  M Ak = Ad, Gk = G0, Hk = H0;
  const M I = M::Identity(n, n);
  for (int k = 0; k < max_iter; ++k) {
    out.iterations = k + 1;
    Eigen::PartialPivLU<M> W(I + Gk * Hk);
    const M WA = W.solve(Ak);  // (I + G H)^{-1} A
    const M WG = W.solve(Gk);  // (I + G H)^{-1} G
    const M Hn = Hk + Ak.transpose() * Hk * WA;
    const M Gn = Gk + Ak * WG * Ak.transpose();
    const M An = Ak * WA;
    const S change = (Hn - Hk).norm();
    Hk = S(0.5) * (Hn + Hn.transpose());
    Gk = S(0.5) * (Gn + Gn.transpose());
    Ak = An;
    if (!Hk.allFinite()) break;
    if (change <= tol * std::max(S(1), Hk.norm()) && Ak.norm() <= S(1e-8)) {
      out.converged = true;
      break;
    }
  }
  out.Y = Hk;
  // Residual of Y = Ad^T Y (I + G0 Y)^{-1} Ad + H0.
  Eigen::PartialPivLU<M> W(I + G0 * Hk);
  const M R = Ad.transpose() * Hk * W.solve(Ad) + H0 - Hk;
  out.residual = R.norm() / std::max(S(1), Hk.norm());
  return out;
}

}  // namespace coevo::linalg
