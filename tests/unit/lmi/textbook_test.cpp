// Textbook LMIs with known answers, solved by our SDP solver through the LMI layer:
//  - the Lyapunov LMI A'XA - X ≺ 0, X ≻ 0 is feasible exactly when A is Schur (random A scaled to
//    spectral radius 0.98 / 1.02, i.e. near the boundary, on both sides);
//  - the discrete bounded-real LMI is feasible exactly when ||C (zI - A)^{-1} B||_inf < gamma,
//    with the norm from an independent dense frequency sweep refined by golden section, on both
//    sides of the boundary (gamma = norm (1 -+ 1e-3)).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <complex>
#include <random>

#include "coevo/lmi/model.hpp"
#include "generators.hpp"

namespace {

using coevo::test::random_matrix;
using coevo::test::spectral_radius;

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace lmi = coevo::lmi;

/// lambda_max of the symmetric part, by Eigen's dense solver.
double max_eigenvalue(const Mat& M) {
  return Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

bool lyapunov_feasible(const Mat& A) {
  const Index n = A.rows();
  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  m.add_lmi(A.transpose() * lmi::Expr(X) * A - lmi::Expr(X), lmi::Sense::NegativeDefinite, "lyapunov");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  m.add_equality(lmi::trace(X), static_cast<double>(n));
  m.maximize_margin();
  const auto s = lmi::solve(m, lmi::default_backend());
  if (s.verification.verified) {
    // the library's check, redone here with Eigen alone from the returned X
    const Mat Xv = s.values[X];
    const Mat L = A.transpose() * Xv * A - Xv;
    EXPECT_LT(max_eigenvalue(L), 0.0) << "verified, but A'XA - X is not negative definite";
    EXPECT_GT(-max_eigenvalue(-Xv), 0.0) << "verified, but X is not positive definite";
    EXPECT_NEAR(Xv.trace(), static_cast<double>(n), 1e-8 * n);
  }
  return s.verification.verified;
}

TEST(Textbook, LyapunovFeasibleExactlyWhenSchur) {
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const Index n = 3 + seed % 4;
    Mat A = random_matrix(n, n, seed);
    const double sr = spectral_radius(A);
    EXPECT_TRUE(lyapunov_feasible(A * (0.98 / sr))) << "seed " << seed << ": Schur A not certified";
    EXPECT_FALSE(lyapunov_feasible(A * (1.02 / sr))) << "seed " << seed << ": unstable A certified";
  }
}

double sigma_max_at(const Mat& A, const Mat& B, const Mat& C, double theta) {
  using Cd = std::complex<double>;
  const Index n = A.rows();
  Eigen::MatrixXcd Z = std::exp(Cd(0.0, theta)) * Eigen::MatrixXcd::Identity(n, n) - A.cast<Cd>();
  const Eigen::MatrixXcd G = C.cast<Cd>() * Z.partialPivLu().solve(B.cast<Cd>());
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}

/// H-infinity norm of C (zI - A)^{-1} B over |z| = 1 (real data: theta in [0, pi]): a dense
/// sweep, then golden-section refinement around every local maximum of the sweep.
double hinf_norm(const Mat& A, const Mat& B, const Mat& C) {
  const int K = 4000;
  const double pi = std::acos(-1.0);
  std::vector<double> v(K + 1);
  for (int k = 0; k <= K; ++k) v[static_cast<std::size_t>(k)] = sigma_max_at(A, B, C, pi * k / K);
  double best = *std::max_element(v.begin(), v.end());
  for (int k = 0; k <= K; ++k) {
    const double left = k > 0 ? v[static_cast<std::size_t>(k - 1)] : -1.0;
    const double right = k < K ? v[static_cast<std::size_t>(k + 1)] : -1.0;
    if (v[static_cast<std::size_t>(k)] < left || v[static_cast<std::size_t>(k)] < right) continue;
    double a = pi * std::max(0, k - 1) / K, b = pi * std::min(K, k + 1) / K;
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 80; ++it) {
      const double x1 = b - g * (b - a), x2 = a + g * (b - a);
      if (sigma_max_at(A, B, C, x1) > sigma_max_at(A, B, C, x2)) b = x2; else a = x1;
    }
    best = std::max(best, sigma_max_at(A, B, C, 0.5 * (a + b)));
  }
  return best;
}

bool bounded_real_feasible(const Mat& A, const Mat& B, const Mat& C, double gamma) {
  const Index n = A.rows(), m = B.cols();
  lmi::Model mod;
  const auto X = mod.symmetric(n, "X");
  const lmi::Expr Xe(X);
  lmi::SymmetricBlocks M({n, m});  // [A'XA - X + C'C, A'XB; B'XA, B'XB - gamma^2 I] < 0
  M.set(0, 0, A.transpose() * Xe * A - Xe + lmi::Expr::constant(Mat(C.transpose() * C)));
  M.set(1, 0, B.transpose() * Xe * A);
  M.set(1, 1, B.transpose() * Xe * B - lmi::Expr::constant(Mat(gamma * gamma * Mat::Identity(m, m))));
  mod.add_lmi(M, lmi::Sense::NegativeDefinite, "bounded real");
  mod.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  mod.maximize_margin(1.0);
  const auto s = lmi::solve(mod, lmi::default_backend());
  if (s.verification.verified) {
    const Mat Xv = s.values[X];
    Mat Mv(n + m, n + m);
    Mv.topLeftCorner(n, n) = A.transpose() * Xv * A - Xv + C.transpose() * C;
    Mv.bottomLeftCorner(m, n) = B.transpose() * Xv * A;
    Mv.topRightCorner(n, m) = Mv.bottomLeftCorner(m, n).transpose();
    Mv.bottomRightCorner(m, m) = B.transpose() * Xv * B - gamma * gamma * Mat::Identity(m, m);
    EXPECT_LT(max_eigenvalue(Mv), 0.0) << "verified, but the bounded-real matrix is not negative definite";
    EXPECT_GT(-max_eigenvalue(-Xv), 0.0) << "verified, but X is not positive definite";
  }
  return s.verification.verified;
}

TEST(Textbook, BoundedRealFeasibleExactlyBelowTheHinfNorm) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Index n = 3 + seed % 3, m = 1 + seed % 2, p = 2;
    Mat A = random_matrix(n, n, 100 + seed);
    A *= 0.85 / spectral_radius(A);
    const Mat B = random_matrix(n, m, 200 + seed), C = random_matrix(p, n, 300 + seed);
    const double g = hinf_norm(A, B, C);
    EXPECT_TRUE(bounded_real_feasible(A, B, C, g * (1.0 + 1e-3))) << "seed " << seed << ", norm " << g;
    EXPECT_FALSE(bounded_real_feasible(A, B, C, g * (1.0 - 1e-3))) << "seed " << seed << ", norm " << g;
  }
}

}  // namespace
