// The lazy set-up of the sparse exact design (issue 7 at n_F = 1e6): the one-pass symmetry proof
// against Eigen's transpose, solve(rho) above the Gershgorin bound without any Lanczos run
// against the same designer with the Lanczos run forced and against the dense two-point formula,
// the Lanczos run on demand when a certificate needs more than Gershgorin, the Schur check, the
// game constants replaced after set-up, and dynamics::eta_function against dynamics::eta.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/sparse_symmetric.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace cc = coevo::certificate;

coevo::dynamics::MarketInstance market(Index nF, Index m, unsigned seed) {
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = m;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = seed;
  return coevo::dynamics::generate_market(s);
}

/// Reference: same pattern and values as the transpose formed by Eigen.
bool symmetric_by_transpose(const SpMat& A) {
  SpMat At = A.transpose();
  At.makeCompressed();
  SpMat Ac = A;
  Ac.makeCompressed();
  if (At.nonZeros() != Ac.nonZeros()) return false;
  return std::equal(At.outerIndexPtr(), At.outerIndexPtr() + At.outerSize() + 1, Ac.outerIndexPtr()) &&
         std::equal(At.innerIndexPtr(), At.innerIndexPtr() + At.nonZeros(), Ac.innerIndexPtr()) &&
         std::equal(At.valuePtr(), At.valuePtr() + At.nonZeros(), Ac.valuePtr());
}

TEST(ExactLazy, OnePassSymmetryProofAgreesWithTheTranspose) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 59);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<coevo::Triplet> t;
    for (int e = 0; e < 150; ++e) {
      const int i = pick(g), j = pick(g);
      const double v = u(g);
      t.emplace_back(i, j, v);
      if (i != j) t.emplace_back(j, i, v);
    }
    SpMat A(60, 60);
    A.setFromTriplets(t.begin(), t.end());
    A.makeCompressed();
    // setFromTriplets sums duplicates in an order that may differ between (i, j) and (j, i): the
    // reference decides.
    EXPECT_EQ(coevo::linalg::exactly_symmetric(A), symmetric_by_transpose(A)) << trial;
    SpMat P = A;  // one value perturbed by one ulp
    if (P.nonZeros() > 0) {
      const Index k = trial % P.nonZeros();
      P.valuePtr()[k] = std::nextafter(P.valuePtr()[k], 2.0);
      EXPECT_EQ(coevo::linalg::exactly_symmetric(P), symmetric_by_transpose(P)) << trial;
    }
    SpMat Z = A;  // an explicit zero on one side only: the pattern differs
    Z.coeffRef(0, 59) += 0.0;
    Z.makeCompressed();
    EXPECT_EQ(coevo::linalg::exactly_symmetric(Z), symmetric_by_transpose(Z)) << trial;
  }
  // An exactly symmetric matrix is proven; a missing partner or a non-square matrix is not.
  const auto inst = market(500, 4, 2);
  EXPECT_TRUE(symmetric_by_transpose(inst.A_F));
  EXPECT_TRUE(coevo::linalg::exactly_symmetric(inst.A_F));
  SpMat L = SpMat(inst.A_F.triangularView<Eigen::Lower>());
  L.makeCompressed();
  EXPECT_FALSE(coevo::linalg::exactly_symmetric(L));
  EXPECT_FALSE(coevo::linalg::exactly_symmetric(SpMat(inst.B_F)));
  SpMat U = inst.A_F;
  U.uncompress();  // not proven on uncompressed storage (the designer compresses first)
  EXPECT_FALSE(coevo::linalg::exactly_symmetric(U));
}

double dense_sr(const SpMat& A) {
  Eigen::SelfAdjointEigenSolver<Mat> es(Mat(A), Eigen::EigenvaluesOnly);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// The two-point formula by dense Cholesky solves.
double dense_h(const SpMat& A, const Mat& B, int N, double rho) {
  double worst = 0.0;
  for (double sign : {-1.0, 1.0}) {
    Mat P = sign * Mat(A);
    P.diagonal().array() += rho;
    const Mat Y = P.llt().solve(B);
    Eigen::SelfAdjointEigenSolver<Mat> eg(Y.transpose() * Y, Eigen::EigenvaluesOnly);
    worst = std::max(worst, eg.eigenvalues().maxCoeff());
  }
  return std::sqrt(static_cast<double>(N) * worst);
}

TEST(ExactLazy, SolveAboveGershgorinRunsNoLanczosAndEqualsTheFullPath) {
  const auto inst = market(600, 4, 17);
  const Mat B = inst.B_F_dense();
  const double sr = dense_sr(inst.A_F);
  const double theta_hat = 0.05;
  const auto eta = [](double w) { return 0.3 + 0.01 * w * w; };
  cc::ExactSettings s;
  s.solve_method = cc::SolveMethod::BlockCg;
  cc::ExactDesigner lazy(s), full(s);
  lazy.setup(inst.A_F, B, 3, theta_hat, eta);
  full.setup(inst.A_F, B, 3, theta_hat, eta);
  (void)full.spectral();  // the full path: Lanczos estimates before the solve
  ASSERT_FALSE(lazy.spectral_known().estimated);
  ASSERT_TRUE(full.spectral_known().estimated);
  const double ghi = lazy.spectral_known().lambda_max_upper;
  for (double gap : {1e-4, 1e-2, 0.1}) {
    const double rho = ghi + gap;
    const cc::ExactResult rl = lazy.solve(rho), rf = full.solve(rho);
    SCOPED_TRACE("rho = " + std::to_string(rho));
    EXPECT_FALSE(lazy.spectral_known().estimated) << "solve above Gershgorin ran the Lanczos estimate";
    ASSERT_EQ(rl.status, coevo::Status::Solved) << rl.message;
    EXPECT_TRUE(rl.verified) << rl.message;
    EXPECT_EQ(rl.backing, cc::Backing::FrequencyBound);
    EXPECT_DOUBLE_EQ(rl.h, rf.h);
    EXPECT_DOUBLE_EQ(rl.omega, rf.omega);
    EXPECT_DOUBLE_EQ(rl.omega_certified, rf.omega_certified);
    EXPECT_DOUBLE_EQ(rl.h_upper, rf.h_upper);
    // independent: dense eigenvalues and dense Cholesky solves
    const double href = dense_h(inst.A_F, B, 3, rho);
    EXPECT_GE(rl.spectral_radius_upper, sr);
    EXPECT_LT(rl.spectral_radius_upper, rho);
    EXPECT_NEAR(rl.h, href, 1e-9 * href);
    EXPECT_GE(rl.h_upper, href * (1 - 1e-12));
    // omega* solves theta_hat w^2 h = eta(w) (or is 1): check the defining condition directly
    if (rl.omega < 1.0) EXPECT_NEAR(theta_hat * rl.omega * rl.omega * href, eta(rl.omega), 1e-9);
    else EXPECT_LE(theta_hat * href, eta(1.0) * (1 + 1e-9));
  }
}

TEST(ExactLazy, CertificateBelowGershgorinRunsLanczosOnDemand) {
  const auto inst = market(600, 4, 17);
  const Mat B = inst.B_F_dense();
  cc::ExactSettings s;
  s.solve_method = cc::SolveMethod::BlockCg;
  cc::ExactDesigner d(s);
  d.setup(inst.A_F, B, 3, 0.05, cc::constant_eta(0.3));
  const double ghi = d.spectral_known().lambda_max_upper;
  const double sr = dense_sr(inst.A_F);
  ASSERT_LT(sr, ghi);
  ASSERT_FALSE(d.spectral_known().estimated);
  const double rho = sr + 0.5 * (ghi - sr);  // Gershgorin cannot prove rho > lambda_max here
  const cc::ExactResult r = d.solve(rho);
  ASSERT_EQ(r.status, coevo::Status::Solved) << r.message;
  EXPECT_TRUE(d.spectral_known().estimated);
  EXPECT_NEAR(d.spectral_known().spectral_radius, sr, 1e-10);
  EXPECT_TRUE(r.verified) << r.message;
  EXPECT_GT(r.spectral_radius_upper, sr);  // certified: above the true spectral radius
  EXPECT_LT(r.spectral_radius_upper, rho);
  EXPECT_NE(r.spectral_bound_method.find("M-matrix"), std::string::npos) << r.spectral_bound_method;
  const double href = dense_h(inst.A_F, B, 3, rho);
  EXPECT_NEAR(r.h, href, 1e-8 * href);
  EXPECT_GE(r.h_upper, href * (1 - 1e-12));
}

SpMat tridiagonal(Index n, double diag, double off) {
  std::vector<coevo::Triplet> t;
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(static_cast<int>(i), static_cast<int>(i), diag);
    if (i + 1 < n) {
      t.emplace_back(static_cast<int>(i), static_cast<int>(i + 1), off);
      t.emplace_back(static_cast<int>(i + 1), static_cast<int>(i), off);
    }
  }
  SpMat A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

TEST(ExactLazy, SchurCheckRunsLanczosOnlyWhenGershgorinCannotProveIt) {
  const Mat B = Mat::Ones(4, 1);
  cc::ExactDesigner a, b, c;
  // Gershgorin [0.1, 0.7] inside (-1, 1): no Lanczos in setup.
  a.setup(tridiagonal(4, 0.4, 0.15), B, 1, 0.1, cc::constant_eta(1.0));
  EXPECT_FALSE(a.spectral_known().estimated);
  // Gershgorin [-0.5, 1.1] but eigenvalues 0.3 + 0.8 cos(k pi / 5), spectral radius 0.947:
  // the estimate decides (Schur), as before the lazy set-up.
  b.setup(tridiagonal(4, 0.3, 0.4), B, 1, 0.1, cc::constant_eta(1.0));
  EXPECT_TRUE(b.spectral_known().estimated);
  EXPECT_NEAR(b.spectral_known().spectral_radius, 0.3 + 0.8 * std::cos(M_PI / 5), 1e-12);
  // Not Schur (0.6 + 0.8 cos(pi/5) = 1.247): rejected with the validate message.
  try {
    c.setup(tridiagonal(4, 0.6, 0.4), B, 1, 0.1, cc::constant_eta(1.0));
    ADD_FAILURE() << "a non-Schur A was accepted";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("Schur"), std::string::npos) << e.what();
  }
}

TEST(ExactLazy, SetGameEqualsAFreshSetup) {
  const auto inst = market(800, 4, 5);
  const Mat B = inst.B_F_dense();
  cc::ExactSettings s;
  s.solve_method = cc::SolveMethod::BlockCg;
  const auto eta = [](double w) { return 0.2 + 0.05 * w * w; };
  cc::ExactDesigner moved(s), fresh(s);
  moved.setup(inst.A_F, B, 3, 1.0, cc::constant_eta(1.0));  // provisional game constants
  const double theta_hat = 0.1 * moved.spectral().spectral_radius;
  moved.set_game(theta_hat, eta);
  fresh.setup(inst.A_F, B, 3, theta_hat, eta);
  const double rho = fresh.spectral().spectral_radius + 1e-3;
  const auto rm = moved.solve(rho), rf = fresh.solve(rho);
  EXPECT_DOUBLE_EQ(rm.h, rf.h);
  EXPECT_DOUBLE_EQ(rm.omega, rf.omega);
  EXPECT_DOUBLE_EQ(rm.omega_certified, rf.omega_certified);
  EXPECT_EQ(rm.verified, rf.verified);
  EXPECT_LT(rm.omega, 1.0);  // the game constants matter at this rho
  EXPECT_NEAR(theta_hat * rm.omega * rm.omega * rm.h, eta(rm.omega), 1e-12);
  EXPECT_THROW(moved.set_game(-1.0, eta), coevo::invalid_input);
  cc::ExactDesigner unset;
  EXPECT_THROW(unset.set_game(1.0, eta), coevo::invalid_input);
}

TEST(ExactLazy, RepeatedColumnsOfBAreSolvedOnceWithTheSameResult) {
  // Block CG solves one copy of each distinct column of B (two case-study influencers follow
  // everybody with the same weight). Reference: the dense two-point formula on the full B.
  const auto inst = market(600, 4, 23);
  const Mat B0 = inst.B_F_dense();
  Mat B(B0.rows(), 6);
  B << B0.col(0), B0.col(1), B0.col(0), B0.col(2), B0.col(1), B0.col(3);
  cc::ExactSettings s;
  s.solve_method = cc::SolveMethod::BlockCg;
  cc::ExactDesigner d(s);
  d.setup(inst.A_F, B, 2, 0.05, cc::constant_eta(0.3));
  const double sr = dense_sr(inst.A_F);
  for (double gap : {1e-3, 0.05}) {
    const double rho = std::max(sr + gap, d.spectral_known().lambda_max_upper + gap);
    const cc::ExactResult r = d.solve(rho);
    const double href = dense_h(inst.A_F, B, 2, rho);
    EXPECT_NEAR(r.h, href, 1e-9 * href) << gap;
    EXPECT_TRUE(r.verified) << r.message;
    EXPECT_GE(r.h_upper, href * (1 - 1e-12));
  }
}

TEST(ExactLazy, ThetaHatFromTheDesignersNormEqualsTheSpectralNormPath) {
  // setup(A, B, N, theta_hat(||A||), eta) against setup with theta_hat = ||q|| ||A_F|| ||B_F|| from
  // dynamics::spectral_norm (Spectra), sparse and dense A; and a non-symmetric dense A (SVD).
  const auto inst = market(300, 4, 31);
  const Mat B = inst.B_F_dense();
  const double nB = coevo::dynamics::spectral_norm(inst.B_F);
  const double theta_ref = inst.q.norm() * coevo::dynamics::spectral_norm(inst.A_F) * nB;
  const auto f = [&](double nA) { return inst.q.norm() * nA * nB; };
  const auto eta = coevo::dynamics::eta_function(inst);
  const int N = static_cast<int>(inst.N);
  const double sr = dense_sr(inst.A_F);
  // certificates by the frequency bound (b): the Riccati certificate (a) at n = 300, twelve times,
  // took 13 s (3 min under ASan) and is not what this test is about
  cc::ExactSettings es;
  es.riccati_max_n = 100;
  for (const bool sparse : {true, false}) {
    SCOPED_TRACE(sparse ? "sparse" : "dense");
    cc::ExactDesigner by_norm(es), by_ref(es);
    if (sparse) {
      by_norm.setup(inst.A_F, B, N, f, eta);
      by_ref.setup(inst.A_F, B, N, theta_ref, eta);
    } else {
      by_norm.setup(inst.A_F_dense(), B, N, f, eta);
      by_ref.setup(inst.A_F_dense(), B, N, theta_ref, eta);
    }
    EXPECT_NEAR(by_norm.theta_hat(), theta_ref, 1e-11 * theta_ref);
    EXPECT_EQ(by_ref.theta_hat(), theta_ref);
    for (double gap : {1e-6, 1e-4, 1e-2}) {
      const auto r1 = by_norm.solve(sr + gap), r2 = by_ref.solve(sr + gap);
      EXPECT_NEAR(r1.omega, r2.omega, 1e-10) << gap;
      EXPECT_NEAR(r1.omega_certified, r2.omega_certified, 1e-10) << gap;
      EXPECT_EQ(r1.verified, r2.verified) << gap;
    }
  }
  // Non-symmetric dense A: ||A||_2 by SVD.
  Mat An = inst.A_F_dense();
  An(0, 1) += 0.01;
  cc::ExactDesigner g(es);
  g.setup(An, B, N, f, eta);
  Eigen::BDCSVD<Mat> svd(An);
  EXPECT_NEAR(g.theta_hat(), f(svd.singularValues()(0)), 1e-12 * g.theta_hat());
  EXPECT_THROW(g.setup(An, B, N, [](double) { return -1.0; }, eta), coevo::invalid_input);
}

TEST(ExactLazy, EtaFunctionEqualsEtaBitForBit) {
  std::function<double(double)> f;
  std::vector<double> ref;
  const std::vector<double> omegas = {0.0, 0.1, 0.37, 0.5, 0.9, 1.0};
  {
    const auto inst = market(600, 6, 8);
    f = coevo::dynamics::eta_function(inst);
    for (double w : omegas) ref.push_back(coevo::dynamics::eta(inst, w));
  }  // inst destroyed: f keeps its own copies
  for (std::size_t k = 0; k < omegas.size(); ++k) EXPECT_EQ(f(omegas[k]), ref[k]) << omegas[k];
}

}  // namespace
