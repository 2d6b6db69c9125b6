// Definitions for linalg/block_cg.hpp (included at its bottom).
#pragma once
#include <algorithm>
#include <cmath>

namespace coevo::linalg {

inline CgResult block_cg(const SpMat& A, double shift, double sign, const Mat& B, Mat& Y, double tol,
                         int max_iter, const Vec& w) {
  CgResult out;
  const Index n = A.rows(), m = B.cols();
  const bool deflate = w.size() == n && n > 0;
  Vec dinv = Vec::Ones(n);
  if (!deflate) dinv = (shift + sign * A.diagonal().array()).inverse().matrix();
  auto apply = [&](const Mat& X, Mat& out_m) {
    out_m.noalias() = A * X;
    out_m *= sign;
    out_m += shift * X;
  };
  if ((dinv.array() <= 0).any()) {
    out.indefinite = true;
    return out;
  }
  if (Y.rows() != n || Y.cols() != m) Y = Mat::Zero(n, m);
  Vec Pw;
  double E = 1.0;
  if (deflate) {
    Mat wm = w, Pwm(n, 1);
    apply(wm, Pwm);
    Pw = Pwm.col(0);
    E = w.dot(Pw);
    if (!(E > 0.0)) {
      out.indefinite = true;
      return out;
    }
  }
  Mat R(n, m), Q(n, m);
  apply(Y, Q);
  R = B - Q;
  if (deflate) {
    // x0 += w (w^T r0) / E, so that w^T r = 0 from now on.
    const Eigen::RowVectorXd c = (w.transpose() * R) / E;
    Y.noalias() += w * c;
    R.noalias() -= Pw * c;
  }
  auto project = [&](Mat& D) {  // D <- D - w E^{-1} (P w)^T D  (P-orthogonal to w)
    if (!deflate) return;
    const Eigen::RowVectorXd c = (Pw.transpose() * D) / E;
    D.noalias() -= w * c;
  };
  Mat Z = dinv.asDiagonal() * R;
  Mat P = Z;
  project(P);
  Vec rz = (R.array() * Z.array()).colwise().sum().transpose();
  const Vec bnorm = B.colwise().norm().transpose();
  auto rel = [&]() {
    double worst = 0.0;
    for (Index j = 0; j < m; ++j) {
      const double bn = bnorm(j) > 0 ? bnorm(j) : 1.0;
      worst = std::max(worst, R.col(j).norm() / bn);
    }
    return worst;
  };
  out.relative_residual = rel();
  for (int it = 0; it < max_iter && out.relative_residual > tol; ++it) {
    out.iterations = it + 1;
    apply(P, Q);
    const Vec pq = (P.array() * Q.array()).colwise().sum().transpose();
    Vec a(m);
    for (Index j = 0; j < m; ++j) {
      if (rz(j) == 0.0) {
        a(j) = 0.0;
        continue;
      }
      if (!(pq(j) > 0.0)) {
        out.indefinite = true;
        return out;
      }
      a(j) = rz(j) / pq(j);
    }
    Y.noalias() += P * a.asDiagonal();
    R.noalias() -= Q * a.asDiagonal();
    Z = dinv.asDiagonal() * R;
    const Vec rz_new = (R.array() * Z.array()).colwise().sum().transpose();
    Vec bcoef(m);
    for (Index j = 0; j < m; ++j) bcoef(j) = rz(j) > 0.0 ? rz_new(j) / rz(j) : 0.0;
    rz = rz_new;
    Mat Zp = Z;
    project(Zp);
    P = Zp + P * bcoef.asDiagonal();
    out.relative_residual = rel();
  }
  // True residual (the recursive one drifts).
  apply(Y, Q);
  R = B - Q;
  out.relative_residual = rel();
  out.converged = out.relative_residual <= std::max(tol, 1e-14) * 10.0;
  return out;
}

namespace detail {

template <int M>
void cg_update_m(Index n, Index m_rt, const double* __restrict dinv, const double* __restrict a_in, double* __restrict yv,
                 double* __restrict rv, const double* __restrict dv, const double* __restrict qv, double* rz_out,
                 double* rr_out) {
  constexpr int kMax = 64;
  const Index m = M > 0 ? M : m_rt;
  double a[kMax], rz[kMax], rr[kMax];
  for (Index j = 0; j < m; ++j) {
    a[j] = a_in[j];
    rz[j] = 0.0;
    rr[j] = 0.0;
  }
  for (Index i = 0; i < n; ++i) {
    const double di = dinv[i];
    for (Index j = 0; j < m; ++j) {
      const Index k = i * m + j;
      yv[k] += a[j] * dv[k];
      rv[k] -= a[j] * qv[k];
      rz[j] += di * rv[k] * rv[k];
      rr[j] += rv[k] * rv[k];
    }
  }
  for (Index j = 0; j < m; ++j) {
    rz_out[j] += rz[j];
    rr_out[j] += rr[j];
  }
}

template <int M>
void cg_direction_m(Index n, Index m_rt, const double* __restrict dinv, const double* __restrict beta_in,
                    const double* __restrict rv, double* __restrict pv) {
  constexpr int kMax = 64;
  const Index m = M > 0 ? M : m_rt;
  double beta[kMax];
  for (Index j = 0; j < m; ++j) beta[j] = beta_in[j];
  for (Index i = 0; i < n; ++i) {
    const double di = dinv[i];
    for (Index j = 0; j < m; ++j) {
      const Index k = i * m + j;
      pv[k] = di * rv[k] + beta[j] * pv[k];
    }
  }
}

inline void cg_update(Index n, Index m, const double* dinv, const double* a, double* y, double* r, const double* d,
               const double* q, double* rz, double* rr) {
  switch (m) {
    case 9: cg_update_m<9>(n, m, dinv, a, y, r, d, q, rz, rr); return;
    case 10: cg_update_m<10>(n, m, dinv, a, y, r, d, q, rz, rr); return;
    default: break;
  }
  if (m <= 64) {
    cg_update_m<0>(n, m, dinv, a, y, r, d, q, rz, rr);
    return;
  }
  for (Index i = 0; i < n; ++i)  // wide blocks: the plain loop
    for (Index j = 0; j < m; ++j) {
      const Index k = i * m + j;
      y[k] += a[j] * d[k];
      r[k] -= a[j] * q[k];
      rz[j] += dinv[i] * r[k] * r[k];
      rr[j] += r[k] * r[k];
    }
}

inline void cg_direction(Index n, Index m, const double* dinv, const double* beta, const double* r, double* p) {
  switch (m) {
    case 9: cg_direction_m<9>(n, m, dinv, beta, r, p); return;
    case 10: cg_direction_m<10>(n, m, dinv, beta, r, p); return;
    default: break;
  }
  if (m <= 64) {
    cg_direction_m<0>(n, m, dinv, beta, r, p);
    return;
  }
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m; ++j) p[i * m + j] = dinv[i] * r[i * m + j] + beta[j] * p[i * m + j];
}

}  // namespace detail

inline CgResult block_cg_rows(const ShiftedSymmetric& P, const Block& B, Block& Y, double tol, int max_iter) {
  CgResult out;
  const Index n = P.rows(), m = B.cols();
  const Vec& diag = P.diagonal();
  if ((diag.array() <= 0).any()) {  // a non-positive diagonal entry: P is not positive definite
    out.indefinite = true;
    return out;
  }
  const Vec dinv = diag.cwiseInverse();
  Block R, Q, D(n, m);
  if (Y.rows() != n || Y.cols() != m) {
    Y = Block::Zero(n, m);  // zero initial guess: R = B, no product needed
    R = B;
  } else {
    P.apply(Y, Q);
    R = B - Q;
  }
  Vec bn = Vec::Zero(m), rz = Vec::Zero(m), rr = Vec::Zero(m);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m; ++j) {
      const double r = R(i, j), z = dinv(i) * r;
      D(i, j) = z;
      rz(j) += r * z;
      rr(j) += r * r;
      bn(j) += B(i, j) * B(i, j);
    }
  for (Index j = 0; j < m; ++j) bn(j) = bn(j) > 0.0 ? std::sqrt(bn(j)) : 1.0;
  auto worst = [&]() {
    double w = 0.0;
    for (Index j = 0; j < m; ++j) w = std::max(w, std::sqrt(rr(j)) / bn(j));
    return w;
  };
  out.relative_residual = worst();
  Vec pq(m), a(m), rz_new(m), beta(m);
  for (int it = 0; it < max_iter && out.relative_residual > tol; ++it) {
    out.iterations = it + 1;
    P.apply(D, Q, &pq);
    for (Index j = 0; j < m; ++j) {
      if (rz(j) == 0.0) { a(j) = 0.0; continue; }
      if (!(pq(j) > 0.0)) {
        out.indefinite = true;
        return out;
      }
      a(j) = rz(j) / pq(j);
    }
    rz_new.setZero();
    rr.setZero();
    // The two update passes with the m coefficients and sums in local arrays (restrict-qualified
    // pointers, no aliasing with the blocks): the same operations in the same order per column.
    detail::cg_update(n, m, dinv.data(), a.data(), Y.data(), R.data(), D.data(), Q.data(), rz_new.data(), rr.data());
    for (Index j = 0; j < m; ++j) beta(j) = rz(j) > 0.0 ? rz_new(j) / rz(j) : 0.0;
    rz = rz_new;
    detail::cg_direction(n, m, dinv.data(), beta.data(), R.data(), D.data());
    out.relative_residual = worst();
  }
  out.converged = out.relative_residual <= tol;
  return out;
}

}  // namespace coevo::linalg
