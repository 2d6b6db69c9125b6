// Kernels of the exact (KYP / bounded-real) design: level sets of the symplectic pencil, the
// bracketing frequency sweep, the doubling algorithm for the bounded-real DARE, Lanczos extremes,
// block CG and Brent's method. Derivations: docs/exact-design.md.
#include "coevo/certificate/detail/exact_kernels.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>
#include <type_traits>
#include <random>

namespace coevo::certificate::detail {

namespace {

using Cplx = std::complex<double>;
using CMat = Eigen::MatrixXcd;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

double gram_norm(const CMat& Y) {
  const CMat G = Y.adjoint() * Y;
  Eigen::SelfAdjointEigenSolver<CMat> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

}  // namespace

double kyp_sigma_max(const Mat& A, const Mat& B, double rho, double theta) {
  const Index n = A.rows();
  CMat P = -A.cast<Cplx>();
  P.diagonal().array() += rho * std::polar(1.0, theta);
  Eigen::PartialPivLU<CMat> lu(P);
  // A singular resolvent: rho e^{i theta} is an eigenvalue (to working precision).
  const double rc = lu.rcond();
  if (!(rc > 1e3 * std::numeric_limits<double>::epsilon()) && n > 0) return kInf;
  const CMat Y = lu.solve(B.cast<Cplx>());
  if (!Y.allFinite()) return kInf;
  return gram_norm(Y);
}

std::optional<std::vector<double>> kyp_unit_circle_angles(const Mat& A, const Mat& B, double rho,
                                                          double sigma, double circle_tol) {
  const Index n = A.rows();
  const Mat Ah = A / rho;
  const Mat S = (B * B.transpose()) / (rho * rho * sigma);
  // Pencil z E w = F w, w = (x, p): z x = Ah x + S p, z (x / sigma + Ah^T p) = p.
  Mat E = Mat::Zero(2 * n, 2 * n);
  Mat F = Mat::Zero(2 * n, 2 * n);
  E.topLeftCorner(n, n).setIdentity();
  E.bottomLeftCorner(n, n).diagonal().setConstant(1.0 / sigma);
  E.bottomRightCorner(n, n) = Ah.transpose();
  F.topLeftCorner(n, n) = Ah;
  F.topRightCorner(n, n) = S;
  F.bottomRightCorner(n, n).setIdentity();
  Eigen::VectorXcd alphas, betas;
  Eigen::RealQZ<Mat> qz(2 * n);
  qz.setMaxIterations(100 * 2 * n + 400);
  qz.compute(F, E, false);
  if (qz.info() == Eigen::Success) {
    // Eigenvalues of the quasi-triangular pencil (S, T): 1 x 1 and 2 x 2 diagonal blocks.
    const Mat& S = qz.matrixS();
    const Mat& T = qz.matrixT();
    const Index d = 2 * n;
    alphas.resize(d);
    betas.resize(d);
    for (Index i = 0; i < d;) {
      if (i == d - 1 || S(i + 1, i) == 0.0) {
        alphas(i) = S(i, i);
        betas(i) = T(i, i);
        ++i;
      } else {
        // det(S_b - z T_b) = a z^2 + b z + c on the 2 x 2 block
        const double a = T(i, i) * T(i + 1, i + 1) - T(i, i + 1) * T(i + 1, i);
        const double b = -(S(i, i) * T(i + 1, i + 1) + S(i + 1, i + 1) * T(i, i) -
                           S(i, i + 1) * T(i + 1, i) - S(i + 1, i) * T(i, i + 1));
        const double c = S(i, i) * S(i + 1, i + 1) - S(i, i + 1) * S(i + 1, i);
        if (a == 0.0) {
          alphas(i) = alphas(i + 1) = 1.0;
          betas(i) = betas(i + 1) = 0.0;
        } else {
          const Cplx disc = std::sqrt(Cplx(b * b - 4.0 * a * c, 0.0));
          alphas(i) = (-b + disc) / (2.0 * a);
          alphas(i + 1) = (-b - disc) / (2.0 * a);
          betas(i) = betas(i + 1) = 1.0;
        }
        i += 2;
      }
    }
  } else {
    // QZ did not converge: the standard eigenproblem of E^{-1} F when E is invertible.
    Eigen::PartialPivLU<Mat> lu(E);
    if (!(lu.rcond() > 1e-12)) return std::nullopt;
    Eigen::EigenSolver<Mat> es(lu.solve(F), false);
    if (es.info() != Eigen::Success) return std::nullopt;
    alphas = es.eigenvalues();
    betas = Eigen::VectorXcd::Ones(alphas.size());
  }
  std::vector<double> angles;
  for (Index k = 0; k < alphas.size(); ++k) {
    const double ab = std::abs(betas(k));
    const double aa = std::abs(alphas(k));
    if (ab == 0.0 || !std::isfinite(aa)) continue;
    if (std::abs(aa / ab - 1.0) <= circle_tol) {
      const Cplx z = alphas(k) / betas(k);
      angles.push_back(std::abs(std::arg(z)));
    }
  }
  std::sort(angles.begin(), angles.end());
  return angles;
}

LevelSetResult kyp_level_set(const Mat& A, const Mat& B, double rho, double rel_tol, int max_iter,
                             double circle_tol, const std::vector<double>& initial_thetas) {
  LevelSetResult r;
  auto consider = [&](double theta) {
    const double v = kyp_sigma_max(A, B, rho, theta);
    if (v > r.h) {
      r.h = v;
      r.theta = theta;
    }
  };
  consider(0.0);
  consider(kPi);
  for (double t : initial_thetas) consider(std::abs(t));
  if (!std::isfinite(r.h)) {
    r.upper = kInf;
    r.converged = true;
    return r;
  }
  for (int it = 0; it < max_iter; ++it) {
    r.iterations = it + 1;
    const double level = r.h * (1.0 + 2.0 * rel_tol);
    const auto angles = kyp_unit_circle_angles(A, B, rho, level, circle_tol);
    r.upper = level;
    if (!angles) return r;  // eigenvalue failure: not converged, the caller falls back
    const std::vector<double>& ang = *angles;
    if (ang.empty()) {
      r.converged = true;
      return r;
    }
    const double before = r.h;
    if (ang.size() == 1) consider(ang.front());
    for (std::size_t k = 0; k + 1 < ang.size(); ++k) consider(0.5 * (ang[k] + ang[k + 1]));
    if (!(r.h > before * (1.0 + 0.5 * rel_tol))) {
      // No midpoint rises above the level: the crossings are rounding artefacts of a
      // tangency at the maximum; the gap is at the tolerance.
      r.converged = true;
      return r;
    }
  }
  return r;
}

SweepResult kyp_sweep(const Mat& A, const Mat& B, double rho, int points, int max_evaluations,
                      double rel_gap) {
  SweepResult out;
  const Index n = A.rows();
  struct Arc {
    double center, half, g, r, ub;
    bool operator<(const Arc& o) const { return ub < o.ub; }
  };
  auto evaluate = [&](double c, double half) {
    CMat P = -A.cast<Cplx>();
    P.diagonal().array() += rho * std::polar(1.0, c);
    Arc a{c, half, kInf, kInf, kInf};
    ++out.evaluations;
    Eigen::JacobiSVD<CMat> svd(P, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const double smin = n > 0 ? svd.singularValues()(n - 1) : 1.0;
    if (smin > 0.0) {
      a.r = 1.0 / smin;
      a.g = gram_norm(svd.solve(B.cast<Cplx>()));
      // chord |z - z_c| <= 2 sin(half / 2) <= half
      const double eps = rho * 2.0 * std::sin(0.5 * half) * a.r;
      a.ub = eps < 1.0 ? a.g / (1.0 - eps) : kInf;
    }
    if (a.g > out.lower || out.evaluations == 1) {
      out.lower = std::max(out.lower, a.g);
      out.theta = c;
    }
    return a;
  };
  std::priority_queue<Arc> queue;
  const double h0 = kPi / points;
  for (int k = 0; k < points; ++k) queue.push(evaluate((k + 0.5) * h0, 0.5 * h0));
  while (true) {
    const Arc top = queue.top();
    out.upper = top.ub;
    if (!std::isfinite(out.lower)) break;
    if (top.ub <= out.lower * (1.0 + rel_gap)) {
      out.converged = true;
      break;
    }
    if (out.evaluations + 2 > max_evaluations) break;
    queue.pop();
    const double q = 0.5 * top.half;
    queue.push(evaluate(top.center - q, q));
    queue.push(evaluate(top.center + q, q));
  }
  // Refinement of the lower end: golden-section search around the best sample (the function is
  // smooth and locally unimodal there); every value is a value of the function, so a lower bound.
  if (std::isfinite(out.lower)) {
    const double width = 2.0 * kPi / points;
    double a = std::max(0.0, out.theta - width), b = std::min(kPi, out.theta + width);
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    double f1 = kyp_sigma_max(A, B, rho, x1), f2 = kyp_sigma_max(A, B, rho, x2);
    for (int it = 0; it < 80 && b - a > 1e-14; ++it) {
      if (f1 > f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - gr * (b - a); f1 = kyp_sigma_max(A, B, rho, x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + gr * (b - a); f2 = kyp_sigma_max(A, B, rho, x2);
      }
      ++out.evaluations;
    }
    const double best = std::max(f1, f2);
    if (best > out.lower) {
      out.lower = best;
      out.theta = f1 > f2 ? x1 : x2;
    }
  }
  return out;
}

DareResult kyp_sda_dare(const Mat& Ad, const Mat& G0, const Mat& H0, int max_iter, double tol) {
  DareResult out;
  const Index n = Ad.rows();
  Mat Ak = Ad, Gk = G0, Hk = H0;
  const Mat I = Mat::Identity(n, n);
  for (int k = 0; k < max_iter; ++k) {
    out.iterations = k + 1;
    Eigen::PartialPivLU<Mat> W(I + Gk * Hk);
    const Mat WA = W.solve(Ak);            // (I + G H)^{-1} A
    const Mat WG = W.solve(Gk);            // (I + G H)^{-1} G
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

LanczosResult kyp_lanczos_extremes(const SpMat& A, int max_iter, double tol, bool want_vector) {
  LanczosResult out;
  const Index n = A.rows();
  const int kmax = static_cast<int>(std::min<Index>(max_iter, n));
  // Deterministic start: ones plus a fixed pseudo-random perturbation (the ones vector alone
  // could be orthogonal to an extreme eigenvector of a structured matrix).
  Vec v0(n);
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  for (Index i = 0; i < n; ++i) v0(i) = 1.0 + uni(gen);
  v0.normalize();
  std::vector<double> alpha, beta;
  Vec v = v0, vprev = Vec::Zero(n), w(n);
  double bprev = 0.0, lmax_old = 0.0, lmin_old = 0.0;
  auto ritz = [&](int k, Eigen::SelfAdjointEigenSolver<Mat>& es, bool vectors) {
    Vec d = Eigen::Map<const Vec>(alpha.data(), k);
    Vec e = k > 1 ? Vec(Eigen::Map<const Vec>(beta.data(), k - 1)) : Vec();
    es.computeFromTridiagonal(d, e, vectors ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  };
  const ShiftedSymmetric op(A, 0.0, 1.0);  // the row-wise product (A symmetric)
  int k = 0;
  for (; k < kmax; ++k) {
    op.apply_raw(v.data(), w.data(), 1, nullptr);
    const double a = v.dot(w);
    w -= a * v + bprev * vprev;
    alpha.push_back(a);
    const double b = w.norm();
    const int kk = k + 1;
    if (kk % 10 == 0 || b <= 1e-14 * std::abs(a) || kk == kmax) {
      Eigen::SelfAdjointEigenSolver<Mat> es;
      ritz(kk, es, false);
      const double lmax = es.eigenvalues()(kk - 1), lmin = es.eigenvalues()(0);
      const double scale = std::max(std::abs(lmax), std::abs(lmin));
      const bool conv = kk > 10 && std::abs(lmax - lmax_old) <= tol * scale &&
                        std::abs(lmin - lmin_old) <= tol * scale;
      lmax_old = lmax;
      lmin_old = lmin;
      if (conv || b <= 1e-14 * scale) {
        out.converged = true;
        k = kk;
        break;
      }
    }
    beta.push_back(b);
    vprev = v;
    v = w / b;
    bprev = b;
  }
  const int m = static_cast<int>(alpha.size());
  out.iterations = m;
  Eigen::SelfAdjointEigenSolver<Mat> es;
  ritz(m, es, want_vector);
  out.lambda_max = es.eigenvalues()(m - 1);
  out.lambda_min = es.eigenvalues()(0);
  if (want_vector) {
    // Second pass: regenerate the Lanczos vectors and accumulate the Ritz vector.
    const Vec s = es.eigenvectors().col(m - 1);
    out.v_max = Vec::Zero(n);
    v = v0;
    vprev.setZero();
    bprev = 0.0;
    for (int j = 0; j < m; ++j) {
      out.v_max += s(j) * v;
      if (j + 1 == m) break;
      op.apply_raw(v.data(), w.data(), 1, nullptr);
      w -= alpha[static_cast<std::size_t>(j)] * v + bprev * vprev;
      const double b = beta[static_cast<std::size_t>(j)];
      vprev = v;
      v = w / b;
      bprev = b;
    }
    out.v_max.normalize();
  }
  return out;
}

CgResult kyp_block_cg(const SpMat& A, double shift, double sign, const Mat& B, Mat& Y, double tol,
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

// A == A^T exactly (pattern and values), proven in one pass over the entries: for a compressed
// CSC matrix with sorted row indices, the partners (j, i) of the entries (i, j) of the columns
// j = 0, 1, ... are met in column i in increasing row order, so one cursor per column finds each
// in O(1). Every entry is matched with a distinct partner of equal value (the cursors only move
// forward), so the entries of A and of A^T are the same multiset. False means "not proven"
// (unsorted or uncompressed storage, an explicit zero on one side only, or not exactly
// symmetric): the caller then falls back to a tolerance check.
bool exactly_symmetric(const SpMat& A) {
  if (!A.isCompressed() || A.rows() != A.cols()) return false;
  const Index n = A.cols();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  std::vector<int> cursor(outer, outer + n);
  for (Index j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int i = inner[p];
      const int q = cursor[static_cast<std::size_t>(i)];
      if (q >= outer[i + 1] || inner[q] != j || !(val[q] == val[p])) return false;
      cursor[static_cast<std::size_t>(i)] = q + 1;
    }
  return true;
}

ShiftedSymmetric::ShiftedSymmetric(const SpMat& A, double shift, double sign)
    : m_A(&A), m_shift(shift), m_sign(sign), m_diag(Vec::Constant(A.rows(), shift)) {
  const Index n = A.rows();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (Index i = 0; i < n; ++i) {
    int terms = 1;
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      if (inner[p] == i) m_diag(i) = shift + sign * val[p];
      else ++terms;
    }
    m_max_terms = std::max(m_max_terms, terms);
  }
}

void ShiftedSymmetric::apply(const Block& X, Block& Y, Vec* pdot) const {
  Y.resize(rows(), X.cols());
  if (pdot != nullptr) pdot->setZero(X.cols());
  apply_raw(X.data(), Y.data(), X.cols(), pdot != nullptr ? pdot->data() : nullptr);
}

namespace {

// Y = P X on row-major n x m storage, the width M fixed at compile time (0: runtime m) so that the
// inner loops over the m right-hand sides are unrolled and vectorized.
template <int M>
void shifted_apply(const SpMat& A, const Vec& diag, double sign, const double* x, double* y, Index m_rt,
                   double* pdot, Index i0, Index i1) {
  const Index m = M > 0 ? M : m_rt;
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  double acc[M > 0 ? M : 1];
  std::vector<double> acc_rt(M > 0 ? 0 : static_cast<std::size_t>(m));
  double* a = M > 0 ? acc : acc_rt.data();
  // The rows x_k are gathered at random (a random graph has no locality): the product is bound by
  // memory latency, so the row needed kPrefetch entries ahead is prefetched (both cache lines of
  // a row of m doubles; 2x faster at n = 1e6, m = 9; no change to the arithmetic). Not for
  // m = 1 (the vector stays in cache; no gain measured).
  constexpr int kPrefetch = 16;
  const int p_end = (M != 1 && i1 > i0) ? outer[i1] : 0;
  for (Index i = i0; i < i1; ++i) {
    const double* xi = x + i * m;
    const double d = diag(i);
    for (Index j = 0; j < m; ++j) a[j] = d * xi[j];
    const int pe = outer[i + 1];
    for (int p = outer[i]; p < pe; ++p) {
      if (p + kPrefetch < p_end) {
        const double* xf = x + static_cast<Index>(inner[p + kPrefetch]) * m;
        __builtin_prefetch(xf);
        __builtin_prefetch(xf + (m - 1));
      }
      const Index k = inner[p];
      const double v = k == i ? 0.0 : sign * val[p];
      const double* xk = x + k * m;
      for (Index j = 0; j < m; ++j) a[j] += v * xk[j];
    }
    double* yi = y + i * m;
    for (Index j = 0; j < m; ++j) yi[j] = a[j];
    if (pdot != nullptr)
      for (Index j = 0; j < m; ++j) pdot[j] += xi[j] * a[j];
  }
}

}  // namespace

void ShiftedSymmetric::apply_raw(const double* x, double* y, Index m, double* pdot) const {
  apply_rows(x, y, m, pdot, 0, rows());
}

void ShiftedSymmetric::apply_rows(const double* x, double* y, Index m, double* pdot, Index i0, Index i1) const {
  switch (m) {
    case 1: shifted_apply<1>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 2: shifted_apply<2>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 4: shifted_apply<4>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 5: shifted_apply<5>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 8: shifted_apply<8>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 9: shifted_apply<9>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 10: shifted_apply<10>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    case 16: shifted_apply<16>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
    default: shifted_apply<0>(*m_A, m_diag, m_sign, x, y, m, pdot, i0, i1); break;
  }
}

double ShiftedSymmetric::residual(const Block& B, const Block& Y, Block& R) const {
  const Index n = rows(), m = Y.cols();
  R.resize(n, m);
  const int* outer = m_A->outerIndexPtr();
  const int* inner = m_A->innerIndexPtr();
  const double* val = m_A->valuePtr();
  const double* yv = Y.data();
  std::vector<double> acc(static_cast<std::size_t>(m)), ab(static_cast<std::size_t>(m));
  double abs2 = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double d = m_diag(i);
    const double* yi = yv + i * m;
    for (Index j = 0; j < m; ++j) {
      acc[static_cast<std::size_t>(j)] = d * yi[j];
      ab[static_cast<std::size_t>(j)] = std::abs(d * yi[j]);
    }
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      const Index k = inner[p];
      if (k == i) continue;
      const double v = m_sign * val[p];
      const double* yk = yv + k * m;
      for (Index j = 0; j < m; ++j) {
        acc[static_cast<std::size_t>(j)] += v * yk[j];
        ab[static_cast<std::size_t>(j)] += std::abs(v * yk[j]);
      }
    }
    for (Index j = 0; j < m; ++j) {
      const double b = B(i, j);
      R(i, j) = b - acc[static_cast<std::size_t>(j)];
      const double t = std::abs(b) + ab[static_cast<std::size_t>(j)];
      abs2 += t * t;
    }
  }
  return std::sqrt(abs2);
}

bool ShiftedSymmetric::m_matrix_test(const Vec& x, double g) const {
  const Index n = rows();
  const int* outer = m_A->outerIndexPtr();
  const int* inner = m_A->innerIndexPtr();
  const double* val = m_A->valuePtr();
  for (Index i = 0; i < n; ++i) {
    if (!(x(i) > 0.0)) return false;
    double y = m_diag(i) * x(i), e = std::abs(m_diag(i) * x(i));
    for (int p = outer[i]; p < outer[i + 1]; ++p) {
      const Index k = inner[p];
      if (k == i) continue;
      const double v = m_sign * val[p];
      if (v > 0.0) return false;  // not a Z-matrix
      y += v * x(k);
      e += std::abs(v * x(k));
    }
    if (!(y - g * e > 0.0)) return false;
  }
  return true;
}

namespace {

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

void cg_update(Index n, Index m, const double* dinv, const double* a, double* y, double* r, const double* d,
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

void cg_direction(Index n, Index m, const double* dinv, const double* beta, const double* r, double* p) {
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

}  // namespace

CgResult kyp_block_cg_rows(const ShiftedSymmetric& P, const Block& B, Block& Y, double tol, int max_iter) {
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
    cg_update(n, m, dinv.data(), a.data(), Y.data(), R.data(), D.data(), Q.data(), rz_new.data(), rr.data());
    for (Index j = 0; j < m; ++j) beta(j) = rz(j) > 0.0 ? rz_new(j) / rz(j) : 0.0;
    rz = rz_new;
    cg_direction(n, m, dinv.data(), beta.data(), R.data(), D.data());
    out.relative_residual = worst();
  }
  out.converged = out.relative_residual <= tol;
  return out;
}

namespace {

/// A diagonal value c of A with c/2 <= a_ii <= 2c for every i (so fl(a_ii - c) = a_ii - c,
/// Sterbenz), or 0.
double exact_split(const SpMat& A) {
  const Vec d = A.diagonal();
  if (d.size() == 0) return 0.0;
  const double c = d.maxCoeff();
  if (!(c > 0.0)) return 0.0;
  for (Index i = 0; i < d.size(); ++i)
    if (!(d(i) >= 0.5 * c && d(i) <= 2.0 * c)) return 0.0;
  return c;
}

/// Rows are processed in chunks that stay in cache, so that the small dense operations fused
/// into one pass (Eigen kernels on each chunk) read and write each n x r block once.
constexpr Index kChunk = 512;

template <typename F>
void for_chunks(Index n, F&& f) {
  for (Index i0 = 0; i0 < n; i0 += kChunk) f(i0, std::min(kChunk, n - i0));
}

/// Row kernels of the block Lanczos step for a block width R fixed at compile time (row-major
/// n x R blocks, R x R matrices row-major). Compiled twice: with AVX2 + FMA (chosen at run time
/// when the CPU has them) and for the baseline ISA. These passes do ~650 flops per row at R = 9
/// and were compute-bound in the portable build (4 GFlop/s, 0.29 s of a 0.4 s step at n = 1e6).
/// Rounding differs from the Eigen path only in the order of the sums (and FMA contraction).
template <int R>
[[gnu::always_inline]] inline void rows_prev_ak(double* w, const double* prev, const double* q, const double* bt,
                                                double* ak, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R];
    for (int b = 0; b < R; ++b) t[b] = w[i * R + b];
    if (prev != nullptr)
      for (int c = 0; c < R; ++c) {
        const double pc = prev[i * R + c];
        for (int b = 0; b < R; ++b) t[b] -= pc * bt[c * R + b];
      }
    for (int b = 0; b < R; ++b) w[i * R + b] = t[b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c];
      for (int b = 0; b < R; ++b) ak[c * R + b] += qc * t[b];
    }
  }
}

template <int R>
[[gnu::always_inline]] inline void rows_project(double* w, const double* q, const double* a, double* cacc,
                                                double* gacc, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R];
    for (int b = 0; b < R; ++b) t[b] = w[i * R + b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c];
      for (int b = 0; b < R; ++b) t[b] -= qc * a[c * R + b];
    }
    for (int b = 0; b < R; ++b) w[i * R + b] = t[b];
    for (int c = 0; c < R; ++c) {
      const double qc = q[i * R + c], tc = t[c];
      for (int b = 0; b < R; ++b) {
        cacc[c * R + b] += qc * t[b];
        gacc[c * R + b] += tc * t[b];
      }
    }
  }
}

/// x <- (x - q C) T, G += x^T x (q may be null: x <- x T).
template <int R>
[[gnu::always_inline]] inline void rows_update(double* x, const double* q, const double* cm, const double* tm,
                                               double* gacc, Index len) {
  for (Index i = 0; i < len; ++i) {
    double t[R], u[R];
    for (int b = 0; b < R; ++b) t[b] = x[i * R + b];
    if (q != nullptr)
      for (int c = 0; c < R; ++c) {
        const double qc = q[i * R + c];
        for (int b = 0; b < R; ++b) t[b] -= qc * cm[c * R + b];
      }
    for (int b = 0; b < R; ++b) u[b] = 0.0;
    for (int c = 0; c < R; ++c) {
      const double tc = t[c];
      for (int b = 0; b < R; ++b) u[b] += tc * tm[c * R + b];
    }
    for (int b = 0; b < R; ++b) x[i * R + b] = u[b];
    if (gacc != nullptr)
      for (int c = 0; c < R; ++c) {
        const double uc = u[c];
        for (int b = 0; b < R; ++b) gacc[c * R + b] += uc * u[b];
      }
  }
}

template <int R>
[[gnu::target("avx2,fma")]] void rows_prev_ak_avx2(double* w, const double* prev, const double* q, const double* bt,
                                                   double* ak, Index len) {
  rows_prev_ak<R>(w, prev, q, bt, ak, len);
}
template <int R>
void rows_prev_ak_base(double* w, const double* prev, const double* q, const double* bt, double* ak, Index len) {
  rows_prev_ak<R>(w, prev, q, bt, ak, len);
}
template <int R>
[[gnu::target("avx2,fma")]] void rows_project_avx2(double* w, const double* q, const double* a, double* cacc,
                                                   double* gacc, Index len) {
  rows_project<R>(w, q, a, cacc, gacc, len);
}
template <int R>
void rows_project_base(double* w, const double* q, const double* a, double* cacc, double* gacc, Index len) {
  rows_project<R>(w, q, a, cacc, gacc, len);
}
template <int R>
[[gnu::target("avx2,fma")]] void rows_update_avx2(double* x, const double* q, const double* cm, const double* tm,
                                                  double* gacc, Index len) {
  rows_update<R>(x, q, cm, tm, gacc, len);
}
template <int R>
void rows_update_base(double* x, const double* q, const double* cm, const double* tm, double* gacc, Index len) {
  rows_update<R>(x, q, cm, tm, gacc, len);
}

bool cpu_has_avx2_fma() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

/// Calls f(std::integral_constant<int, R>) for the block widths with compiled row kernels.
template <typename F>
bool with_width(Index r, F&& f) {
  switch (r) {
    case 2: f(std::integral_constant<int, 2>{}); return true;
    case 3: f(std::integral_constant<int, 3>{}); return true;
    case 4: f(std::integral_constant<int, 4>{}); return true;
    case 5: f(std::integral_constant<int, 5>{}); return true;
    case 6: f(std::integral_constant<int, 6>{}); return true;
    case 7: f(std::integral_constant<int, 7>{}); return true;
    case 8: f(std::integral_constant<int, 8>{}); return true;
    case 9: f(std::integral_constant<int, 9>{}); return true;
    case 10: f(std::integral_constant<int, 10>{}); return true;
    case 11: f(std::integral_constant<int, 11>{}); return true;
    case 12: f(std::integral_constant<int, 12>{}); return true;
    case 16: f(std::integral_constant<int, 16>{}); return true;
    default: return false;
  }
}

/// Row-major copy of a small matrix.
std::vector<double> row_major(const Mat& M) {
  std::vector<double> out(static_cast<std::size_t>(M.size()));
  for (Index i = 0; i < M.rows(); ++i)
    for (Index j = 0; j < M.cols(); ++j) out[static_cast<std::size_t>(i * M.cols() + j)] = M(i, j);
  return out;
}

Mat from_row_major(const std::vector<double>& v, Index r, Index c) {
  Mat M(r, c);
  for (Index i = 0; i < r; ++i)
    for (Index j = 0; j < c; ++j) M(i, j) = v[static_cast<std::size_t>(i * c + j)];
  return M;
}

/// X <- (X - Q C) T in place, row chunk by row chunk (Q, C optional; T r x r; no second n x r
/// block), and, if G is given, G = X^T X of the result in the same pass.
void update_in_place(Block& X, const Block* Q, const Mat* C, const Mat& T, Mat* G) {
  if (T.rows() == X.cols() && T.cols() == X.cols() && (Q == nullptr || Q->cols() == X.cols())) {
    const bool done = with_width(X.cols(), [&](auto rc) {
      constexpr int R = decltype(rc)::value;
      const std::vector<double> tv = row_major(T);
      const std::vector<double> cv = Q != nullptr ? row_major(*C) : std::vector<double>();
      std::vector<double> g(static_cast<std::size_t>(R * R), 0.0);
      const bool avx = cpu_has_avx2_fma();
      for_chunks(X.rows(), [&](Index i0, Index len) {
        double* x = X.data() + i0 * R;
        const double* q = Q != nullptr ? Q->data() + i0 * R : nullptr;
        double* ga = G != nullptr ? g.data() : nullptr;
        if (avx) rows_update_avx2<R>(x, q, cv.data(), tv.data(), ga, len);
        else rows_update_base<R>(x, q, cv.data(), tv.data(), ga, len);
      });
      if (G != nullptr) *G = from_row_major(g, R, R);
    });
    if (done) return;
  }
  Block tmp(std::min<Index>(kChunk, X.rows()), T.cols());
  if (G != nullptr) G->setZero(T.cols(), T.cols());
  for_chunks(X.rows(), [&](Index i0, Index len) {
    auto Xc = X.middleRows(i0, len);
    if (Q != nullptr) Xc.noalias() -= Q->middleRows(i0, len) * (*C);
    auto Tc = tmp.topRows(len);
    Tc.noalias() = Xc * T;
    Xc = Tc;
    if (G != nullptr) G->noalias() += Xc.transpose() * Xc;
  });
}

/// Qn R = W - Q C with Qn n x r orthonormal, r the number of directions above `floor`
/// (deflation: a Krylov block may lose rank, e.g. when E 1 lies in the span of B); W is
/// overwritten and becomes Qn (swapped). G is the Gram matrix of W - Q C, computed by the caller
/// in an earlier fused pass (for the Lanczos step, G = W^T W - C^T C with C = Q^T W, exact up to
/// rounding since Q^T Q = I).
///
/// Well-conditioned blocks (the usual case) take CholQR: Q1 = (W - Q C) L1^{-T}, L1 L1^T = G, in
/// one pass that also forms Q1^T Q1; if Q1 is orthonormal to rounding (max |Q1^T Q1 - I| <=
/// 4 r eps, as the second pass of CholQR2 would leave it) it is kept, else the second
/// CholQR pass is made (CholQR2). When the Gram matrix cannot resolve the smallest singular value
/// (sigma_min / sigma_max below ~sqrt(eps), where the Gram eigenvalues are rounding), Householder
/// QR with column pivoting decides the rank (it resolves singular values down to eps sigma_max):
/// keeping a rounding-level direction would inject noise into the Krylov basis. r = 0 (Qn empty)
/// when every direction is below the floor.
bool orthonormalize(Block& W, const Block* Q, const Mat* C, const Mat& G, double floor, Block& Qn, Mat& R) {
  const Index n = W.rows(), m = W.cols();
  bool subtracted = false;  // W already holds W - Q C
  {
    Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
    const Vec ev = es.eigenvalues();
    Eigen::LLT<Mat> l1(G);
    if (es.info() == Eigen::Success && ev.size() > 0 && ev(0) > 1e-16 * ev(ev.size() - 1) && ev(0) > floor * floor &&
        l1.info() == Eigen::Success) {
      const Mat L1 = l1.matrixL();
      if (L1.diagonal().minCoeff() > 1e-13 * L1.diagonal().maxCoeff()) {
        const Mat T1 = L1.transpose().triangularView<Eigen::Upper>().solve(Mat::Identity(m, m));
        Mat G2;
        update_in_place(W, Q, C, T1, &G2);
        subtracted = true;
        const double eps = std::numeric_limits<double>::epsilon();
        if ((G2 - Mat::Identity(m, m)).cwiseAbs().maxCoeff() <= 4.0 * static_cast<double>(m) * eps) {
          R = L1.transpose();
          Qn.swap(W);
          return true;
        }
        Eigen::LLT<Mat> l2(G2);
        if (l2.info() == Eigen::Success) {
          const Mat L2 = l2.matrixL();
          const Mat T2 = L2.transpose().triangularView<Eigen::Upper>().solve(Mat::Identity(m, m));
          update_in_place(W, nullptr, nullptr, T2, nullptr);
          R = L2.transpose() * L1.transpose();
          Qn.swap(W);
          return true;
        }
        // Not seen (Q1 is orthonormal to O(eps kappa^2) after the test above): back to W - Q C
        // up to rounding, for Householder.
        update_in_place(W, nullptr, nullptr, L1.transpose(), nullptr);
      }
    }
  }
  if (Q != nullptr && !subtracted) {
    for_chunks(n, [&](Index i0, Index len) { W.middleRows(i0, len).noalias() -= Q->middleRows(i0, len) * (*C); });
  }
  const Mat Wc = W;
  Eigen::ColPivHouseholderQR<Mat> qr(Wc);
  const Mat Rf = qr.matrixR().topRows(std::min(n, m)).triangularView<Eigen::Upper>();
  const double r00 = Rf.rows() > 0 ? std::abs(Rf(0, 0)) : 0.0;
  Index r = 0;
  while (r < Rf.rows() && std::abs(Rf(r, r)) > std::max(floor, 1e-10 * r00)) ++r;
  if (r == 0) {
    Qn.resize(n, 0);
    R.resize(0, m);
    return true;
  }
  Mat Qt = qr.householderQ() * Mat::Identity(n, r);
  Qn = Qt;
  R = Rf.topRows(r) * qr.colsPermutation().transpose();  // W P = Q R_f, so W = Q R_f P^T
  return true;
}

}  // namespace

BlockLanczosQuadrature::BlockLanczosQuadrature(const SpMat& A, const Block& B)
    : m_A(&A), m_c(exact_split(A)), m_E(A, -m_c, 1.0) {
  // B = Q1 R0 with Q1 n x r orthonormal, r = numerical rank of B (columns of B may repeat: two
  // influencers followed by everybody with the same weight). Only B B^T = Q1 R0 R0^T Q1^T enters.
  const double bnorm = B.norm();
  Block W = B;
  const Mat G = B.transpose() * B;
  if (!(bnorm > 0.0) || !orthonormalize(W, nullptr, nullptr, G, 1e-13 * bnorm, m_cur, m_R0) || m_cur.cols() == 0) {
    m_breakdown = true;
    return;
  }
  m_prev = Block::Zero(B.rows(), m_cur.cols());
  // Scale of E for the deflation floor: Gershgorin.
  Vec rows = Vec::Zero(A.rows());
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it)
      rows(it.row()) += std::abs(it.row() == it.col() ? it.value() - m_c : it.value());
  m_E_norm = rows.size() > 0 ? rows.maxCoeff() : 0.0;
}

bool BlockLanczosQuadrature::extend(int steps) {
  Block& W = m_work;
  const Index n = m_cur.rows();
  for (int s = 0; s < steps && !m_breakdown; ++s) {
    // One block step in two passes over the rows (chunks kept in cache) and the QR:
    //   1. W = E Q_k - Q_{k-1} B_{k-1}^T and A_k = Q_k^T W;
    //   2. W -= Q_k A_k, C = Q_k^T W (local re-orthogonalization) and G = W^T W;
    //   3. (orthonormalize) W - Q_k C = Q_{k+1} B_k, whose Gram matrix is G - C^T C (Q_k^T Q_k = I),
    //      in one pass when the block is well conditioned (CholQR), two otherwise (CholQR2).
    const Index r = m_cur.cols();
    W.resize(n, r);
    const bool has_prev = !m_sub_blocks.empty();
    const Mat BprevT = has_prev ? Mat(m_sub_blocks.back().transpose()) : Mat();
    Mat Ak = Mat::Zero(r, r), C = Mat::Zero(r, r), G = Mat::Zero(r, r);
    const bool fast = (!has_prev || m_prev.cols() == r) && with_width(r, [&](auto rc) {
      constexpr int R = decltype(rc)::value;
      const bool avx = cpu_has_avx2_fma();
      const std::vector<double> bt = has_prev ? row_major(BprevT) : std::vector<double>();
      std::vector<double> ak(static_cast<std::size_t>(R * R), 0.0), cacc = ak, gacc = ak;
      for_chunks(n, [&](Index i0, Index len) {
        m_E.apply_rows(m_cur.data(), W.data(), r, nullptr, i0, i0 + len);
        double* w = W.data() + i0 * R;
        const double* q = m_cur.data() + i0 * R;
        const double* pv = has_prev ? m_prev.data() + i0 * R : nullptr;
        if (avx) rows_prev_ak_avx2<R>(w, pv, q, bt.data(), ak.data(), len);
        else rows_prev_ak_base<R>(w, pv, q, bt.data(), ak.data(), len);
      });
      const std::vector<double> av = ak;
      for_chunks(n, [&](Index i0, Index len) {
        double* w = W.data() + i0 * R;
        const double* q = m_cur.data() + i0 * R;
        if (avx) rows_project_avx2<R>(w, q, av.data(), cacc.data(), gacc.data(), len);
        else rows_project_base<R>(w, q, av.data(), cacc.data(), gacc.data(), len);
      });
      Ak = from_row_major(ak, R, R);
      C = from_row_major(cacc, R, R);
      G = from_row_major(gacc, R, R);
    });
    if (!fast) {
      for_chunks(n, [&](Index i0, Index len) {
        m_E.apply_rows(m_cur.data(), W.data(), r, nullptr, i0, i0 + len);
        auto Wc = W.middleRows(i0, len);
        const auto Qc = m_cur.middleRows(i0, len);
        if (has_prev) Wc.noalias() -= m_prev.middleRows(i0, len) * BprevT;
        Ak.noalias() += Qc.transpose() * Wc;
      });
      for_chunks(n, [&](Index i0, Index len) {
        auto Wc = W.middleRows(i0, len);
        const auto Qc = m_cur.middleRows(i0, len);
        Wc.noalias() -= Qc * Ak;
        C.noalias() += Qc.transpose() * Wc;
        G.noalias() += Wc.transpose() * Wc;
      });
    }
    G.noalias() -= C.transpose() * C;
    G = 0.5 * (G + G.transpose());
    Ak += C;
    Ak = 0.5 * (Ak + Ak.transpose());
    m_diag_blocks.push_back(Ak);
    Block& Qn = m_next;
    Mat Bk;
    if (!orthonormalize(W, &m_cur, &C, G, 64.0 * std::numeric_limits<double>::epsilon() * m_E_norm, Qn, Bk) ||
        Qn.cols() == 0) {
      m_breakdown = true;  // invariant Krylov space (or a failed factorization): stop here
      break;
    }
    m_sub_blocks.push_back(Bk);
    m_prev.swap(m_cur);  // the three blocks rotate: no n x m allocation per step
    m_cur.swap(Qn);
  }
  return !m_breakdown;
}

double BlockLanczosQuadrature::gram_lambda_max(double rho, double sign, int k) const {
  // rho I + sign A = s0 I + sign E with s0 = rho + sign c.
  const double s0 = rho + sign * m_c;
  const Index m = m_R0.cols();
  k = std::min(k, steps());
  if (k < 1) return std::numeric_limits<double>::quiet_NaN();
  std::vector<Mat> Ld(static_cast<std::size_t>(k)), Ls(static_cast<std::size_t>(k));  // L_jj, L_{j+1,j}
  for (int j = 0; j < k; ++j) {
    Mat D = sign * m_diag_blocks[static_cast<std::size_t>(j)];
    D.diagonal().array() += s0;
    if (j > 0) D.noalias() -= Ls[static_cast<std::size_t>(j - 1)] * Ls[static_cast<std::size_t>(j - 1)].transpose();
    Eigen::LLT<Mat> llt(D);
    if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    Ld[static_cast<std::size_t>(j)] = llt.matrixL();
    if (j + 1 < k) {
      // L_{j+1,j} = M_{j+1,j} L_jj^{-T}, M_{j+1,j} = sign B_j
      const Mat Mjj = sign * m_sub_blocks[static_cast<std::size_t>(j)];
      Ls[static_cast<std::size_t>(j)] =
          Ld[static_cast<std::size_t>(j)].triangularView<Eigen::Lower>().solve(Mjj.transpose()).transpose();
    }
  }
  std::vector<Mat> Z(static_cast<std::size_t>(k));
  for (int j = 0; j < k; ++j) {
    const Mat rhs = j == 0 ? m_R0 : Mat(-Ls[static_cast<std::size_t>(j - 1)] * Z[static_cast<std::size_t>(j - 1)]);
    Z[static_cast<std::size_t>(j)] = Ld[static_cast<std::size_t>(j)].triangularView<Eigen::Lower>().solve(rhs);
  }
  Mat G = Mat::Zero(m, m);
  Mat X;
  for (int j = k - 1; j >= 0; --j) {
    Mat rhs = Z[static_cast<std::size_t>(j)];
    if (j + 1 < k) rhs.noalias() -= Ls[static_cast<std::size_t>(j)].transpose() * X;
    X = Ld[static_cast<std::size_t>(j)].transpose().triangularView<Eigen::Upper>().solve(rhs);
    G.noalias() += X.transpose() * X;
  }
  Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
  return std::max(0.0, es.eigenvalues().maxCoeff());
}

double kyp_brent(const std::function<double(double)>& f, double a, double b, double fa, double fb,
                 double width_tol, int max_iter, int* iterations, double* other_end) {
  // Brent's method (inverse quadratic interpolation / secant / bisection), written from the
  // description in Brent (1973), ch. 4.
  int it = 0;
  if (other_end != nullptr) *other_end = a;
  if (iterations != nullptr) *iterations = 0;
  if (fa == 0.0) {
    if (other_end != nullptr) *other_end = a;
    return a;
  }
  if (fb == 0.0) return b;
  double c = a, fc = fa, d = b - a, e = d;
  for (; it < max_iter; ++it) {
    if ((fb > 0) == (fc > 0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol1 = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * width_tol;
    const double xm = 0.5 * (c - b);
    if (std::abs(xm) <= tol1 || fb == 0.0) break;
    if (std::abs(e) >= tol1 && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * xm * s;
        q = 1.0 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = xm;
        e = d;
      }
    } else {
      d = xm;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol1 ? d : (xm > 0 ? tol1 : -tol1);
    fb = f(b);
  }
  if (iterations != nullptr) *iterations = it;
  if (other_end != nullptr) *other_end = c;
  return b;
}

}  // namespace coevo::certificate::detail
