// Definitions of the frequency-domain kernels of detail/exact_kernels.hpp: the resolvent norm,
// level sets of the symplectic pencil and the bracketing frequency sweep, in any real scalar S.
// Derivations: docs/exact-design.md. Included by src/certificate/exact_design_*.cpp (double,
// long double) and by users who want another scalar.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>

#include "coevo/certificate/detail/exact_kernels.hpp"

namespace coevo::certificate::detail {

template <typename S>
using CMatX = Eigen::Matrix<std::complex<S>, Eigen::Dynamic, Eigen::Dynamic>;

/// Largest singular value of a complex block through its Gram matrix.
template <typename S>
S complex_gram_norm(const CMatX<S>& Y) {
  const CMatX<S> G = Y.adjoint() * Y;
  Eigen::SelfAdjointEigenSolver<CMatX<S>> es(G, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(S(0), es.eigenvalues().maxCoeff()));
}

template <typename S>
S kyp_sigma_max(const MatX<S>& A, const MatX<S>& B, Same<S> rho, Same<S> theta) {
  using C = std::complex<S>;
  const Index n = A.rows();
  CMatX<S> P = -A.template cast<C>();
  P.diagonal().array() += rho * std::polar(S(1), theta);
  Eigen::PartialPivLU<CMatX<S>> lu(P);
  // A singular resolvent: rho e^{i theta} is an eigenvalue (to working precision).
  const S rc = lu.rcond();
  if (!(rc > S(1e3) * std::numeric_limits<S>::epsilon()) && n > 0) return std::numeric_limits<S>::infinity();
  const CMatX<S> Y = lu.solve(B.template cast<C>());
  if (!Y.allFinite()) return std::numeric_limits<S>::infinity();
  return complex_gram_norm<S>(Y);
}

/// Eigenvalues (alpha_k / beta_k) of the real pencil (F, E) from the quasi-triangular QZ form:
/// 1 x 1 and 2 x 2 diagonal blocks; nothing when QZ did not converge.
template <typename S>
bool pencil_eigenvalues(const MatX<S>& F, const MatX<S>& E, VecX<std::complex<S>>& alphas,
                        VecX<std::complex<S>>& betas) {
  using C = std::complex<S>;
  const Index d = F.rows();
  Eigen::RealQZ<MatX<S>> qz(d);
  qz.setMaxIterations(100 * d + 400);
  qz.compute(F, E, false);
  if (qz.info() != Eigen::Success) return false;
  const MatX<S>& Sq = qz.matrixS();
  const MatX<S>& T = qz.matrixT();
  alphas.resize(d);
  betas.resize(d);
  for (Index i = 0; i < d;) {
    if (i == d - 1 || Sq(i + 1, i) == S(0)) {
      alphas(i) = Sq(i, i);
      betas(i) = T(i, i);
      ++i;
      continue;
    }
    // det(S_b - z T_b) = a z^2 + b z + c on the 2 x 2 block
    const S a = T(i, i) * T(i + 1, i + 1) - T(i, i + 1) * T(i + 1, i);
    const S b = -(Sq(i, i) * T(i + 1, i + 1) + Sq(i + 1, i + 1) * T(i, i) - Sq(i, i + 1) * T(i + 1, i) -
                  Sq(i + 1, i) * T(i, i + 1));
    const S c = Sq(i, i) * Sq(i + 1, i + 1) - Sq(i, i + 1) * Sq(i + 1, i);
    if (a == S(0)) {
      alphas(i) = alphas(i + 1) = S(1);
      betas(i) = betas(i + 1) = S(0);
    } else {
      const C disc = std::sqrt(C(b * b - S(4) * a * c, S(0)));
      alphas(i) = (-b + disc) / (S(2) * a);
      alphas(i + 1) = (-b - disc) / (S(2) * a);
      betas(i) = betas(i + 1) = S(1);
    }
    i += 2;
  }
  return true;
}

template <typename S>
std::optional<std::vector<S>> kyp_unit_circle_angles(const MatX<S>& A, const MatX<S>& B, Same<S> rho,
                                                     Same<S> sigma, Same<S> circle_tol) {
  using C = std::complex<S>;
  const Index n = A.rows();
  const MatX<S> Ah = A / rho;
  const MatX<S> Sm = (B * B.transpose()) / (rho * rho * sigma);
  // Pencil z E w = F w, w = (x, p): z x = Ah x + S p, z (x / sigma + Ah^T p) = p.
  MatX<S> E = MatX<S>::Zero(2 * n, 2 * n);
  MatX<S> F = MatX<S>::Zero(2 * n, 2 * n);
  E.topLeftCorner(n, n).setIdentity();
  E.bottomLeftCorner(n, n).diagonal().setConstant(S(1) / sigma);
  E.bottomRightCorner(n, n) = Ah.transpose();
  F.topLeftCorner(n, n) = Ah;
  F.topRightCorner(n, n) = Sm;
  F.bottomRightCorner(n, n).setIdentity();
  VecX<C> alphas, betas;
  if (!pencil_eigenvalues<S>(F, E, alphas, betas)) {
    // QZ did not converge: the standard eigenproblem of E^{-1} F when E is invertible.
    Eigen::PartialPivLU<MatX<S>> lu(E);
    if (!(lu.rcond() > S(1e-12))) return std::nullopt;
    Eigen::EigenSolver<MatX<S>> es(lu.solve(F), false);
    if (es.info() != Eigen::Success) return std::nullopt;
    alphas = es.eigenvalues();
    betas = VecX<C>::Ones(alphas.size());
  }
  std::vector<S> angles;
  for (Index k = 0; k < alphas.size(); ++k) {
    const S ab = std::abs(betas(k));
    const S aa = std::abs(alphas(k));
    if (ab == S(0) || !std::isfinite(aa)) continue;
    if (std::abs(aa / ab - S(1)) <= circle_tol) angles.push_back(std::abs(std::arg(C(alphas(k) / betas(k)))));
  }
  std::sort(angles.begin(), angles.end());
  return angles;
}

template <typename S>
BasicLevelSetResult<S> kyp_level_set(const MatX<S>& A, const MatX<S>& B, Same<S> rho, Same<S> rel_tol,
                                     int max_iter, Same<S> circle_tol, const std::vector<S>& initial_thetas) {
  BasicLevelSetResult<S> r;
  auto consider = [&](S theta) {
    const S v = kyp_sigma_max<S>(A, B, rho, theta);
    if (v > r.h) {
      r.h = v;
      r.theta = theta;
    }
  };
  consider(S(0));
  consider(std::numbers::pi_v<S>);
  for (S t : initial_thetas) consider(std::abs(t));
  if (!std::isfinite(r.h)) {
    r.upper = std::numeric_limits<S>::infinity();
    r.converged = true;
    return r;
  }
  for (int it = 0; it < max_iter; ++it) {
    r.iterations = it + 1;
    const S level = r.h * (S(1) + S(2) * rel_tol);
    const auto angles = kyp_unit_circle_angles<S>(A, B, rho, level, circle_tol);
    r.upper = level;
    if (!angles) return r;  // eigenvalue failure: not converged, the caller falls back
    const std::vector<S>& ang = *angles;
    if (ang.empty()) {
      r.converged = true;
      return r;
    }
    const S before = r.h;
    if (ang.size() == 1) consider(ang.front());
    for (std::size_t k = 0; k + 1 < ang.size(); ++k) consider(S(0.5) * (ang[k] + ang[k + 1]));
    if (!(r.h > before * (S(1) + S(0.5) * rel_tol))) {
      // No midpoint rises above the level: the crossings are rounding artefacts of a
      // tangency at the maximum; the gap is at the tolerance.
      r.converged = true;
      return r;
    }
  }
  return r;
}

template <typename S>
BasicSweepResult<S> kyp_sweep(const MatX<S>& A, const MatX<S>& B, Same<S> rho, int points, int max_evaluations,
                              Same<S> rel_gap) {
  using C = std::complex<S>;
  constexpr S kInf = std::numeric_limits<S>::infinity();
  constexpr S kPi = std::numbers::pi_v<S>;
  BasicSweepResult<S> out;
  const Index n = A.rows();
  struct Arc {
    S center, half, g, r, ub;
    bool operator<(const Arc& o) const { return ub < o.ub; }
  };
  auto evaluate = [&](S c, S half) {
    CMatX<S> P = -A.template cast<C>();
    P.diagonal().array() += rho * std::polar(S(1), c);
    Arc a{c, half, kInf, kInf, kInf};
    ++out.evaluations;
    Eigen::JacobiSVD<CMatX<S>> svd(P, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const S smin = n > 0 ? svd.singularValues()(n - 1) : S(1);
    if (smin > S(0)) {
      a.r = S(1) / smin;
      a.g = complex_gram_norm<S>(svd.solve(B.template cast<C>()));
      // chord |z - z_c| <= 2 sin(half / 2) <= half
      const S eps = rho * S(2) * std::sin(S(0.5) * half) * a.r;
      a.ub = eps < S(1) ? a.g / (S(1) - eps) : kInf;
    }
    if (a.g > out.lower || out.evaluations == 1) {
      out.lower = std::max(out.lower, a.g);
      out.theta = c;
    }
    return a;
  };
  std::priority_queue<Arc> queue;
  const S h0 = kPi / points;
  for (int k = 0; k < points; ++k) queue.push(evaluate((k + S(0.5)) * h0, S(0.5) * h0));
  while (true) {
    const Arc top = queue.top();
    out.upper = top.ub;
    if (!std::isfinite(out.lower)) break;
    if (top.ub <= out.lower * (S(1) + rel_gap)) {
      out.converged = true;
      break;
    }
    if (out.evaluations + 2 > max_evaluations) break;
    queue.pop();
    const S q = S(0.5) * top.half;
    queue.push(evaluate(top.center - q, q));
    queue.push(evaluate(top.center + q, q));
  }
  // Refinement of the lower end: golden-section search around the best sample (the function is
  // smooth and locally unimodal there); every value is a value of the function, so a lower bound.
  if (std::isfinite(out.lower)) {
    const S width = S(2) * kPi / points;
    S a = std::max(S(0), out.theta - width), b = std::min(kPi, out.theta + width);
    const S gr = S(0.5) * (std::sqrt(S(5)) - S(1));
    S x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    S f1 = kyp_sigma_max<S>(A, B, rho, x1), f2 = kyp_sigma_max<S>(A, B, rho, x2);
    for (int it = 0; it < 80 && b - a > S(1e-14); ++it) {
      if (f1 > f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - gr * (b - a); f1 = kyp_sigma_max<S>(A, B, rho, x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + gr * (b - a); f2 = kyp_sigma_max<S>(A, B, rho, x2);
      }
      ++out.evaluations;
    }
    const S best = std::max(f1, f2);
    if (best > out.lower) {
      out.lower = best;
      out.theta = f1 > f2 ? x1 : x2;
    }
  }
  return out;
}

}  // namespace coevo::certificate::detail
