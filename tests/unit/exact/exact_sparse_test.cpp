// The sparse path: CHOLMOD and block CG against the dense two-point formula, and the rigorous
// frequency-domain certificate (b) for n above the Riccati limit.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/dynamics/market_generator.hpp"

namespace {

using coevo::Mat;
using coevo::SpMat;
namespace cc = coevo::certificate;

coevo::dynamics::MarketInstance market(coevo::Index nF, unsigned seed) {
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = 4;
  s.n_F = nF;
  s.num_edges = 4 * nF;
  s.seed = seed;
  return coevo::dynamics::generate_market(s);
}

TEST(ExactSparse, CholmodAndBlockCgAgreeWithDense) {
  const auto inst = market(300, 7);
  const Mat B = inst.B_F_dense();
  auto eta = [](double w) { return 1.0 + 0.01 * w * w; };
  cc::ExactSettings cg, ch;
  cg.solve_method = cc::SolveMethod::BlockCg;
  ch.solve_method = cc::SolveMethod::Cholmod;
  cg.certify = ch.certify = false;
  cc::ExactDesigner dd, dc(ch), dg(cg);
  dd.setup(inst.A_F_dense(), B, 3, 0.05, eta);
  dc.setup(inst.A_F, B, 3, 0.05, eta);
  dg.setup(inst.A_F, B, 3, 0.05, eta);
  // Lanczos extremes vs the dense eigenvalues
  EXPECT_NEAR(dc.spectral().lambda_max, dd.spectral().lambda_max, 1e-10);
  EXPECT_NEAR(dc.spectral().lambda_min, dd.spectral().lambda_min, 1e-10);
  const double sr = dd.spectral().spectral_radius;
  for (double gap : {1e-3, 1e-2, 1e-1}) {
    const double rho = sr + gap;
    const auto e0 = dd.h(rho), e1 = dc.h(rho), e2 = dg.h(rho);
    EXPECT_EQ(e1.solve_method, cc::SolveMethod::Cholmod);
    EXPECT_EQ(e2.solve_method, cc::SolveMethod::BlockCg);
    EXPECT_NEAR(e1.h, e0.h, 1e-10 * e0.h) << "gap " << gap;
    EXPECT_NEAR(e2.h, e0.h, 1e-9 * e0.h) << "gap " << gap;
    EXPECT_LE(e2.residual, 1e-11);
  }
  // below the spectral radius the solves report it (CHOLMOD: not positive definite)
  EXPECT_FALSE(dc.h(sr * (1 - 1e-6)).stable);
}

TEST(ExactSparse, FrequencyBoundCertificateForLargeN) {
  const auto inst = market(2000, 11);
  const Mat B = inst.B_F_dense();
  auto eta = [](double w) { return 1.0 + 0.01 * w * w; };
  for (const auto method : {cc::SolveMethod::Cholmod, cc::SolveMethod::BlockCg}) {
    cc::ExactSettings s;
    s.solve_method = method;
    s.riccati_max_n = 100;  // force (b)
    cc::ExactDesigner d(s);
    d.setup(inst.A_F, B, 3, 0.2, eta);
    const double sr = d.spectral().spectral_radius;
    for (double gap : {2e-5, 2e-3, 5e-2}) {
      const auto r = d.solve(sr + gap);
      SCOPED_TRACE(cc::to_string(method) + " gap " + std::to_string(gap));
      ASSERT_EQ(r.status, coevo::Status::Solved) << r.message;
      EXPECT_TRUE(r.verified) << r.message;
      EXPECT_EQ(r.backing, cc::Backing::FrequencyBound);
      // A >= 0 (case study): the M-matrix test proves the spectral radius bound
      EXPECT_TRUE(d.spectral().nonnegative);
      // Gershgorin is rigorous and already tight to ~6e-5 here; closer to sr the M-matrix
      // test (x > 0, (s I - A) x > 0) is what proves the bound.
      if (gap < 1e-4) {
        EXPECT_NE(r.spectral_bound_method.find("M-matrix"), std::string::npos) << r.spectral_bound_method;
      }
      EXPECT_GT(r.spectral_radius_upper, sr);
      EXPECT_LT(r.spectral_radius_upper, sr + gap);
      EXPECT_GE(r.h_upper, r.h);
      EXPECT_LE(r.h_upper, r.h * (1 + 1e-8));
      EXPECT_LE(r.omega_certified, r.omega);
      // (b) keeps the same slack as (a): the root of theta_hat w^2 h_upper = (1 - margin) eta
      // (docs/exact-design.md section 6), so omega_c >= omega (1 - margin) up to h_upper / h.
      EXPECT_GE(r.omega_certified, r.omega * (1 - s.certificate_margin - 1e-8));
    }
  }
}

TEST(ExactSparse, AutoChoosesCholmodForALattice) {
  // 2-D lattice: modest fill, Auto takes CHOLMOD.
  const int k = 30, n = k * k;
  std::vector<coevo::Triplet> t;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const int v = i * k + j;
      t.emplace_back(v, v, 0.5);
      if (i + 1 < k) { t.emplace_back(v, v + k, 0.1); t.emplace_back(v + k, v, 0.1); }
      if (j + 1 < k) { t.emplace_back(v, v + 1, 0.1); t.emplace_back(v + 1, v, 0.1); }
    }
  SpMat A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  Mat B = Mat::Zero(n, 2);
  B(0, 0) = 1.0;
  B(n - 1, 1) = 1.0;
  cc::ExactDesigner d;
  d.setup(A, B, 2, 0.1, cc::constant_eta(1.0));
  const auto e = d.h(0.95);
  EXPECT_EQ(e.solve_method, cc::SolveMethod::Cholmod);
  EXPECT_GT(e.predicted_fill, 0.0);
  // dense reference
  Mat P = -Mat(A);
  P.diagonal().array() += 0.95;
  Mat Q = Mat(A);
  Q.diagonal().array() += 0.95;
  const double ref = std::sqrt(2.0) * std::max(Eigen::JacobiSVD<Mat>(P.llt().solve(B)).singularValues()(0),
                                               Eigen::JacobiSVD<Mat>(Q.llt().solve(B)).singularValues()(0));
  EXPECT_NEAR(e.h, ref, 1e-11 * ref);
}

}  // namespace
