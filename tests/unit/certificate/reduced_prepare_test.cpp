// The reduced method's set-up (NetworkProblem::from + network_deltas, issue 18): one Lanczos run
// of tau_L for ||A_F||, sr(A_F) and delta_1, checked against dense eigensolvers and against the
// separate spectral computations it replaces.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "coevo/certificate/network.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "instances.hpp"

namespace {

using coevo::Mat;
namespace cert = coevo::certificate;
namespace dyn = coevo::dynamics;

// n_F = 400 is above the dense threshold (300): from() takes the Lanczos route
const auto& instance() {
  static const auto inst = coevo::test::tiny_market(5, 400, 3, 4);
  return inst;
}

TEST(ReducedPrepare, TauLIsAlphaIMinusAFBitForBit) {
  const auto& inst = instance();
  const auto p = cert::NetworkProblem::from(inst);
  const Mat expected = inst.alpha * Mat::Identity(inst.n_F, inst.n_F) - inst.A_F_dense();
  EXPECT_EQ((Mat(p.tau_L) - expected).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(p.tau_L.nonZeros(), inst.A_F.nonZeros());
}

TEST(ReducedPrepare, OneRunGivesTheDenseSpectrumOfTauLAndTheNormOfAF) {
  const auto& inst = instance();
  const auto p = cert::NetworkProblem::from(inst);
  const Mat tauL = inst.alpha * Mat::Identity(inst.n_F, inst.n_F) - inst.A_F_dense();
  const auto ev = Eigen::SelfAdjointEigenSolver<Mat>(tauL, Eigen::EigenvaluesOnly).eigenvalues();
  // the run's guarantees (Weyl: each Ritz value within its allowance = residual + rounding of an
  // eigenvalue), and the allowances within the tolerances the set-up asks for: lambda_max to
  // 1e-12 c, lambda_min to 1e-10 (alpha + c) (c = the Gershgorin bound of tau_L), plus rounding
  const double c = tauL.cwiseAbs().rowwise().sum().maxCoeff();
  const double rounding = p.lanczos_products * std::numeric_limits<double>::epsilon() * c;
  ASSERT_GT(p.lanczos_products, 0);  // the instance is above the dense threshold: Lanczos ran
  EXPECT_LE(p.tau_L_allowance_min, 1e-10 * (inst.alpha + c) + rounding);
  EXPECT_LE(p.tau_L_allowance_max, 1e-12 * c + rounding);
  EXPECT_NEAR(p.tau_L_lambda_min, ev(0), p.tau_L_allowance_min + 1e-15);
  EXPECT_NEAR(p.tau_L_lambda_max, ev(ev.size() - 1), p.tau_L_allowance_max + 1e-15);
  // ||A_F|| = max |alpha - lambda(tau_L)|: within lambda_min's allowance of the dense SVD
  const double normA = Eigen::JacobiSVD<Mat>(inst.A_F_dense()).singularValues()(0);
  const double tolA = std::max(p.tau_L_allowance_min, p.tau_L_allowance_max) + 1e-15;
  EXPECT_NEAR(p.norm_A_F, normA, tolA);
  const double normB = Eigen::JacobiSVD<Mat>(inst.B_F_dense()).singularValues()(0);
  EXPECT_NEAR(p.norm_B_F, normB, 1e-13 * normB);
  // prop:controller-omega-BMI with the dense norms: theta_hat takes ||A_F|| with its allowance,
  // so it is an upper bound (up to the rounding of the product) and at most 2 tolA above; the same
  // against dynamics::theta_hat (its own Lanczos run)
  const double theta = inst.q.norm() * normA * normB;
  EXPECT_GE(p.theta_hat, theta * (1.0 - 1e-13));
  EXPECT_LE(p.theta_hat, theta * (1.0 + 2.0 * tolA / normA + 1e-13));
  EXPECT_NEAR(p.theta_hat, dyn::theta_hat(inst), (2.0 * tolA / normA + 1e-11) * theta);
  // delta_1 = sigma_max(tau L_F) (tau_L >= 0: its largest eigenvalue) with its allowance: an upper
  // bound of the dense value (up to the dense solver's rounding, 64 eps c), close to it
  const auto d = cert::network_deltas(p);
  const double dense_rounding = 64.0 * std::numeric_limits<double>::epsilon() * c;
  EXPECT_GE(d.delta1, ev(ev.size() - 1) - dense_rounding);
  EXPECT_LE(d.delta1, ev(ev.size() - 1) + p.tau_L_allowance_max + dense_rounding);
}

TEST(ReducedPrepare, DeltasFromTheSetUpMatchTheSeparateComputations) {
  const auto& inst = instance();
  const auto p = cert::NetworkProblem::from(inst);
  auto q = p;  // the same problem without what from() computed along: network_deltas recomputes
  q.tau_L_lambda_min = q.tau_L_lambda_max = q.norm_B_F = std::numeric_limits<double>::quiet_NaN();
  const auto d = cert::network_deltas(p), e = cert::network_deltas(q);
  EXPECT_NEAR(d.delta1, e.delta1, 1e-11 * e.delta1);
  EXPECT_NEAR(d.delta2, e.delta2, 1e-12 * e.delta2);
  EXPECT_NEAR(d.delta1, dyn::spectral_radius_symmetric(p.tau_L), 1e-11 * e.delta1);
  // the same certified omega, at a rho inside the reduced condition's reach
  const double rho = std::min(1.0, p.alpha + d.delta1 + 0.05);
  const auto a = cert::reduced_largest_omega(p, d, rho), b = cert::reduced_largest_omega(q, e, rho);
  EXPECT_EQ(a.certified, b.certified);
  EXPECT_NEAR(a.omega, b.omega, 1e-10);
}

TEST(ReducedPrepare, HandBuiltProblemsStillComputeTheirDeltas) {
  cert::NetworkProblem p;  // no cached spectrum: network_deltas computes delta_1 itself
  p.alpha = 0.75;
  p.tau_L = (0.5 * Mat::Identity(3, 3)).sparseView();
  p.B_F = Mat::Ones(3, 1).sparseView();
  p.N = 2;
  p.theta_hat = 0.1;
  p.eta = [](double) { return 1.0; };
  const auto d = cert::network_deltas(p);
  EXPECT_NEAR(d.delta1, 0.5, 1e-14);
  EXPECT_NEAR(d.delta2, std::sqrt(2.0) * std::sqrt(3.0), 1e-14);
}

}  // namespace
