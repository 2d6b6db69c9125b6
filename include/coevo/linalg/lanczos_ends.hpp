// Both extreme eigenvalues of a sparse symmetric matrix from ONE Lanczos run (three-term
// recurrence, no reorthogonalization: one product with A and a few vector operations per step,
// instead of two thick-restart runs with full reorthogonalization), each end stopped at its own
// absolute tolerance on the residual of its Ritz pair. Used where both ends are needed at once
// (certificate::NetworkProblem: lambda_min and lambda_max of tau L_F give ||A_F||, sr(A_F) and
// delta_1 of th:decomposition). Header-only.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "coevo/core/types.hpp"
#include "coevo/linalg/lanczos.hpp"

namespace coevo::linalg {

struct LanczosEnds {
  double lambda_min = 0.0;    ///< smallest Ritz value (>= lambda_min(A) up to rounding)
  double lambda_max = 0.0;    ///< largest Ritz value (<= lambda_max(A) up to rounding)
  double residual_min = 0.0;  ///< beta_k |s_k| of the smallest Ritz pair: its distance to an eigenvalue
  double residual_max = 0.0;  ///< the same for the largest Ritz pair
  int iterations = 0;         ///< products with A
  bool converged = false;
};

/// lambda_min and lambda_max of A (sparse symmetric, both triangles stored, compressed) by one
/// Lanczos run from the deterministic start of lanczos_extremes. Every 10 steps the extreme
/// eigenvalues of the tridiagonal T_k are computed and, once both stopped moving by more than
/// their tolerances, the residual estimates beta_k |s_k| of the two extreme Ritz pairs (s the
/// unit eigenvector of T_k, by two steps of inverse iteration at a shift just outside T_k's
/// spectrum, where the tridiagonal LDL^T is definite). Converged when residual_min <= tol_min
/// and residual_max <= tol_max (absolute), or the Krylov space became invariant. Without
/// reorthogonalization, converged Ritz values reappear as copies (ghosts); the extreme values and
/// their residual estimates are unaffected (Paige). At most min(max_iter, n) steps.
[[nodiscard]] inline LanczosEnds lanczos_ends(const SpMat& A, double tol_min, double tol_max, int max_iter);

namespace detail {

/// Last component of the unit eigenvector of the symmetric tridiagonal T (diagonal a, off-diagonal
/// b) for its extreme eigenvalue theta, by inverse iteration with (sign (T - sigma I)) positive
/// definite: sigma = theta + sign * delta (sign = +1 at the top end: sigma I - T; -1 at the
/// bottom: T - sigma I), LDL^T without pivoting (definite, hence stable).
inline double tridiagonal_last_component(const std::vector<double>& a, const std::vector<double>& b, int k,
                                         double theta, double sign, double scale) {
  const double delta = std::max(1e-10 * scale, 64 * std::numeric_limits<double>::epsilon() * scale);
  const double sigma = theta + sign * delta;
  std::vector<double> d(static_cast<std::size_t>(k)), l(static_cast<std::size_t>(k), 0.0), x(static_cast<std::size_t>(k), 1.0);
  // M = sign (sigma I - T) (positive definite): diagonal sign (sigma - a_i), off-diagonal -sign b_i
  for (int i = 0; i < k; ++i) {
    const double mi = sign * (sigma - a[static_cast<std::size_t>(i)]);
    if (i == 0) {
      d[0] = mi;
    } else {
      const double off = -sign * b[static_cast<std::size_t>(i - 1)];
      l[static_cast<std::size_t>(i)] = off / d[static_cast<std::size_t>(i - 1)];
      d[static_cast<std::size_t>(i)] = mi - l[static_cast<std::size_t>(i)] * off;
    }
    if (!(d[static_cast<std::size_t>(i)] > 0.0)) return std::numeric_limits<double>::infinity();  // not definite
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 1; i < k; ++i) x[static_cast<std::size_t>(i)] -= l[static_cast<std::size_t>(i)] * x[static_cast<std::size_t>(i - 1)];
    for (int i = 0; i < k; ++i) x[static_cast<std::size_t>(i)] /= d[static_cast<std::size_t>(i)];
    for (int i = k - 2; i >= 0; --i) x[static_cast<std::size_t>(i)] -= l[static_cast<std::size_t>(i + 1)] * x[static_cast<std::size_t>(i + 1)];
    double nrm = 0.0;
    for (double v : x) nrm = std::max(nrm, std::abs(v));
    if (!(nrm > 0.0) || !std::isfinite(nrm)) return std::numeric_limits<double>::infinity();
    for (double& v : x) v /= nrm;
  }
  double nrm2 = 0.0;
  for (double v : x) nrm2 += v * v;
  return std::abs(x[static_cast<std::size_t>(k - 1)]) / std::sqrt(nrm2);
}

}  // namespace detail

inline LanczosEnds lanczos_ends(const SpMat& A, double tol_min, double tol_max, int max_iter) {
  LanczosEnds out;
  const Index n = A.rows();
  const int kmax = static_cast<int>(std::min<Index>(std::max(max_iter, 1), n));
  std::vector<double> alpha, beta;
  alpha.reserve(static_cast<std::size_t>(std::min(kmax, 4096)));
  beta.reserve(alpha.capacity());
  Vec v = detail::lanczos_start(n), vprev = Vec::Zero(n), w(n);
  double bprev = 0.0, lmin_old = std::numeric_limits<double>::quiet_NaN(), lmax_old = lmin_old;
  for (int k = 0; k < kmax; ++k) {
    w.noalias() = A * v;  // Eigen's column-wise product: faster for one vector than the row kernel
    const double a = v.dot(w);
    ++out.iterations;
    double ss = 0.0;  // w -= a v + bprev vprev and ||w||^2 in one pass
    for (Index i = 0; i < n; ++i) {
      const double wi = w(i) - (a * v(i) + bprev * vprev(i));
      w(i) = wi;
      ss += wi * wi;
    }
    alpha.push_back(a);
    const double b = std::sqrt(ss);
    const int kk = k + 1;
    const double scale_ab = std::max(std::abs(a), bprev);
    const bool invariant = b <= 1e-14 * std::max(scale_ab, std::numeric_limits<double>::min());
    if (kk % 10 == 0 || invariant || kk == kmax) {
      Eigen::SelfAdjointEigenSolver<Mat> es;
      const Vec d = Eigen::Map<const Vec>(alpha.data(), kk);
      const Vec e = kk > 1 ? Vec(Eigen::Map<const Vec>(beta.data(), kk - 1)) : Vec();
      es.computeFromTridiagonal(d, e, Eigen::EigenvaluesOnly);
      const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(kk - 1);
      out.lambda_min = lmin;
      out.lambda_max = lmax;
      const double scale = std::max(std::abs(lmin), std::abs(lmax));
      if (invariant) {  // T_k's eigenvalues are A's (restricted to the Krylov space)
        out.residual_min = out.residual_max = b;
        out.converged = true;
        return out;
      }
      const bool settled = std::abs(lmin - lmin_old) <= tol_min && std::abs(lmax - lmax_old) <= tol_max;
      lmin_old = lmin;
      lmax_old = lmax;
      if (settled || kk == kmax) {
        out.residual_min = b * detail::tridiagonal_last_component(alpha, beta, kk, lmin, -1.0, scale);
        out.residual_max = b * detail::tridiagonal_last_component(alpha, beta, kk, lmax, 1.0, scale);
        if (out.residual_min <= tol_min && out.residual_max <= tol_max) {
          out.converged = true;
          return out;
        }
      }
    }
    beta.push_back(b);
    const double binv = 1.0 / b;
    for (Index i = 0; i < n; ++i) {  // vprev = v, v = w / b in one pass
      vprev(i) = v(i);
      v(i) = w(i) * binv;
    }
    bprev = b;
  }
  return out;
}

}  // namespace coevo::linalg
