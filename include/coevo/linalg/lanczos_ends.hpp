// Both extreme eigenvalues of a sparse symmetric matrix from ONE Lanczos run (three-term
// recurrence, no reorthogonalization: one product with A and two passes over two vectors per step,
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
/// spectrum, where the tridiagonal LDL^T is definite). Each end is converged from the check at
/// which its residual estimate is <= its tolerance (tol_min, tol_max, absolute); the run stops
/// when both are, or when the Krylov space became invariant. Without reorthogonalization,
/// converged Ritz values reappear as copies (ghosts); the extreme values are unaffected (Paige),
/// and an end already converged is not re-tested (a ghost blurs its s_k estimate). One step is
/// one product and two passes over two vectors (detail::lanczos_fused_step): ~1.1 products of
/// Eigen's y = A x at n = 10^6. A is read by rows through its CSC columns, so it must be
/// symmetric (a non-compressed A is copied once). At most min(max_iter, n) steps.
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

/// One step of the three-term recurrence in two passes over the vectors (Paige's modified form
/// u = A v - b_prev v_prev, a = v^T u, w = u - a v), with the vectors kept unscaled: v = sx x,
/// v_prev = sy y. Pass 1 reads row i of A (column i of the CSC storage: A symmetric) and
/// overwrites y with u while accumulating a; pass 2 overwrites it with w and sums ||w||^2. The
/// normalization w / b is left to the next step's scale factor (no third pass, no copy). Returns
/// (a, ||w||^2) through the references.
inline void lanczos_fused_step(const SpMat& A, const double* __restrict x, double* __restrict y, double sx,
                               double sy_b, double& a_out, double& ss_out) {
  const Index n = A.rows();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  double a = 0.0;
  for (Index i = 0; i < n; ++i) {
    double s = 0.0;
    const int pe = outer[i + 1];
    for (int p = outer[i]; p < pe; ++p) s += val[p] * x[inner[p]];
    const double u = sx * s - sy_b * y[i];
    y[i] = u;
    a += (sx * x[i]) * u;
  }
  const double ca = a * sx;
  double ss = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double w = y[i] - ca * x[i];
    y[i] = w;
    ss += w * w;
  }
  a_out = a;
  ss_out = ss;
}

}  // namespace detail

inline LanczosEnds lanczos_ends(const SpMat& A_in, double tol_min, double tol_max, int max_iter) {
  LanczosEnds out;
  SpMat copy;
  if (!A_in.isCompressed()) {
    copy = A_in;
    copy.makeCompressed();
  }
  const SpMat& A = A_in.isCompressed() ? A_in : copy;
  const Index n = A.rows();
  const int kmax = static_cast<int>(std::min<Index>(std::max(max_iter, 1), n));
  std::vector<double> alpha, beta;
  alpha.reserve(static_cast<std::size_t>(std::min(kmax, 4096)));
  beta.reserve(alpha.capacity());
  // v = sx x (the current unit Lanczos vector), v_prev = sy y; the step overwrites y with the
  // unnormalized next vector w, then the two swap roles (v_prev <- v, v <- w / b)
  Vec x = detail::lanczos_start(n), y = Vec::Zero(n);
  double sx = 1.0, sy = 0.0, bprev = 0.0;
  double lmin_old = std::numeric_limits<double>::quiet_NaN(), lmax_old = lmin_old;
  bool done_min = false, done_max = false;
  for (int k = 0; k < kmax; ++k) {
    double a = 0.0, ss = 0.0;
    detail::lanczos_fused_step(A, x.data(), y.data(), sx, bprev * sy, a, ss);
    ++out.iterations;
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
      // each end on its own: once its Ritz pair met the tolerance it is not tested again (its
      // Ritz value only moves outward, towards the eigenvalue: Cauchy interlacing), so a later
      // ghost copy of it, which blurs the estimate of s_k, cannot undo its convergence
      const bool last = kk == kmax;
      if (!done_min && (std::abs(lmin - lmin_old) <= tol_min || last)) {
        out.residual_min = b * detail::tridiagonal_last_component(alpha, beta, kk, lmin, -1.0, scale);
        done_min = out.residual_min <= tol_min;
      }
      if (!done_max && (std::abs(lmax - lmax_old) <= tol_max || last)) {
        out.residual_max = b * detail::tridiagonal_last_component(alpha, beta, kk, lmax, 1.0, scale);
        done_max = out.residual_max <= tol_max;
      }
      lmin_old = lmin;
      lmax_old = lmax;
      if (done_min && done_max) {
        out.converged = true;
        return out;
      }
    }
    beta.push_back(b);
    x.swap(y);  // v_prev <- v (scale sx), v <- w / b
    sy = sx;
    sx = 1.0 / b;
    bprev = b;
  }
  return out;
}

}  // namespace coevo::linalg
