// Kernels of the exact (KYP / bounded-real) design: the resolvent norm, level sets of the
// symplectic pencil and the bracketing frequency sweep. Derivations: docs/exact-design.md.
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

}  // namespace coevo::certificate::detail
