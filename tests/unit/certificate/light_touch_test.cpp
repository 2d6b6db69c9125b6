// Prop. prop:controller-omega-BMI / eq:LMI_test on small random case-study instances:
// Algorithm alg:bisection as printed and the improved search agree on the same grid; the
// bounded-real search agrees with plain bisection; a perturbed certificate is not verified; the
// certificate records the game constants at its gain; the frontier is monotone.
#include "coevo/certificate/light_touch.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <complex>
#include <numbers>

#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "instances.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
namespace cert = coevo::certificate;

TEST(LightTouch, Algorithm2AndImprovedSearchAgree) {
  const auto inst = coevo::test::tiny_market(1, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const double eps = 0.1, step = 0.1;
  const auto a2 = cert::algorithm2(p, eps, step);
  ASSERT_TRUE(a2.certified);
  EXPECT_TRUE(a2.certificate.verified);
  for (const auto search : {cert::Search::Bisection, cert::Search::Exact}) {
    const auto im = cert::improved_search(p, eps, step, {}, 1e-6, search);
    const auto name = search == cert::Search::Exact ? "exact-guided" : "bisection";
    ASSERT_TRUE(im.certified) << name;
    EXPECT_DOUBLE_EQ(a2.rho, im.grid_rho) << name;
    EXPECT_NEAR(a2.omega, im.grid_omega, 1e-12) << name;
    EXPECT_GE(im.omega, im.grid_omega) << name;
    EXPECT_LT(im.omega, im.grid_omega + step + 1e-12) << name;  // within the scan's resolution
    EXPECT_TRUE(im.certificate.verified) << name;
    EXPECT_NEAR(im.certificate.omega, im.omega, 0.0) << name;
    EXPECT_LT(im.lmi_solves * 4, a2.lmi_solves) << name << " " << im.lmi_solves << " vs " << a2.lmi_solves;
    if (search == cert::Search::Exact) {
      // four solves confirm the predicted grid answer; the refinement's first candidate
      // omega*(1 - tol) is usually too close to the boundary to verify with
      // Settings::verify_rel_tol, the next one holds and a short bisection closes the gap
      EXPECT_LE(im.lmi_solves, 9) << name;
      const auto bis = cert::improved_search(p, eps, step, {}, 1e-6, cert::Search::Bisection);
      EXPECT_NEAR(im.omega, bis.omega, 2e-6);  // the same refined omega, to the bisection's tol
    }
  }
}

TEST(LightTouch, ExactGuidedImprovedSearchOnAFineGrid) {
  // Algorithm 2's 0.01 grids (100 x 100 points): the binary search needs about 2 log2(100) = 14
  // solves before refining; the guided search confirms the predicted answer with four
  const auto inst = coevo::test::tiny_market(1, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const auto bis = cert::improved_search(p, 0.01, 0.01, {}, 1e-6, cert::Search::Bisection);
  int reported = 0, reported_verified = 0;  // progress callback: one call per LMI solve
  cert::Settings s;
  s.callback = [&](const cert::Certificate& c) {
    ++reported;
    reported_verified += c.verified ? 1 : 0;
    return true;
  };
  const auto ex = cert::improved_search(p, 0.01, 0.01, s, 1e-6, cert::Search::Exact);
  EXPECT_EQ(reported, ex.lmi_solves);
  EXPECT_GE(reported_verified, 2);  // (omega_min, rho_k) and (omega_j, rho_k) at least
  ASSERT_TRUE(bis.certified && ex.certified);
  EXPECT_DOUBLE_EQ(bis.grid_rho, ex.grid_rho);
  EXPECT_DOUBLE_EQ(bis.grid_omega, ex.grid_omega);
  EXPECT_NEAR(bis.omega, ex.omega, 2e-6);
  EXPECT_TRUE(ex.certificate.verified);
  EXPECT_GE(bis.lmi_solves, 14);
  EXPECT_LE(ex.lmi_solves, 10) << "the guided grid fell back to the binary search?";
}

TEST(LightTouch, CallbackReturningFalseStopsTheSearch) {
  // plain bisection needs about 20 LMI solves at tol 1e-6; stopping after the third leaves the
  // search with at most the certificates verified so far, each still verified
  // (at a rho between the spectral radius and rho_min(1), where omega = 1 is not certified)
  const auto inst = coevo::test::tiny_market(1, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const double sr = coevo::dynamics::spectral_radius(inst.A_F);
  const double rho = sr + 0.5 * (cert::smallest_rho(p, 1.0, {}, 1e-5).rho - sr);
  cert::Settings s;
  int calls = 0;
  s.callback = [&](const cert::Certificate&) { return ++calls < 3; };
  const auto r = cert::largest_omega(p, rho, s, 1e-6, cert::Search::Bisection);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(r.lmi_solves, 3);
  EXPECT_TRUE(!r.certified || r.certificate.verified);
  const auto full = cert::largest_omega(p, rho, {}, 1e-6, cert::Search::Bisection);
  EXPECT_GT(full.lmi_solves, 10);
}

TEST(LightTouch, ExactGuidedSearchAgreesWithBisection) {
  // the KYP-guided search (default) against plain bisection on eq:LMI_test, which uses no
  // frequency-domain information: the same omega(rho) and rho_min(1) within the tolerances
  for (std::uint64_t seed : {5u, 9u}) {
    const auto inst = coevo::test::tiny_market(seed, 8, 2, 2);
    const auto p = cert::LightTouchProblem::from(inst);
    const double sr = coevo::dynamics::spectral_radius(inst.A_F);
    const auto rb = cert::smallest_rho(p, 1.0, {}, 1e-5, cert::Search::Bisection);
    const auto re = cert::smallest_rho(p, 1.0, {}, 1e-5, cert::Search::Exact);
    ASSERT_TRUE(rb.certified && re.certified) << "seed " << seed;
    EXPECT_TRUE(re.certificate.verified);
    EXPECT_NEAR(rb.rho, re.rho, 2e-5) << "seed " << seed;
    EXPECT_LT(re.lmi_solves, rb.lmi_solves);
    for (double rho : {sr + 0.3 * (re.rho - sr), sr + 0.7 * (re.rho - sr)}) {
      const auto b = cert::largest_omega(p, rho, {}, 1e-5, cert::Search::Bisection);
      const auto e = cert::largest_omega(p, rho, {}, 1e-5, cert::Search::Exact);
      ASSERT_TRUE(b.certified && e.certified) << "seed " << seed << " rho " << rho;
      EXPECT_TRUE(e.certificate.verified);
      EXPECT_LT(b.omega, 1.0);
      EXPECT_NEAR(b.omega, e.omega, 2e-5) << "seed " << seed << " rho " << rho;
      EXPECT_LE(e.lmi_solves, 5) << "seed " << seed << " rho " << rho;  // as in the refinement above
      EXPECT_LT(e.lmi_solves, b.lmi_solves);
    }
  }
}

TEST(LightTouch, BoundedRealSearchAgreesWithBisection) {
  const auto inst = coevo::test::tiny_market(5, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const double sr = coevo::dynamics::spectral_radius(inst.A_F);
  const double rho1 = cert::smallest_rho(p, 1.0, {}, 1e-5).rho;  // omega_full < 1 below rho1
  // Cost: fewer LMI solves in total. Not per rho: near the spectral radius the bounded-real
  // guide SDP can stall (an unbounded optimal face), and the search then falls back to
  // bisection after a few failed candidates (20 solves against 19 at 0.7 here).
  int solves_guided = 0, solves_bisection = 0;
  for (double rho : {sr + 0.3 * (rho1 - sr), sr + 0.7 * (rho1 - sr)}) {
    const auto b = cert::largest_omega(p, rho, {}, 1e-5, cert::Search::Bisection);
    const auto h = cert::largest_omega(p, rho, {}, 1e-5, cert::Search::BoundedReal);
    ASSERT_TRUE(b.certified);
    ASSERT_TRUE(h.certified);
    EXPECT_NEAR(b.omega, h.omega, 5e-5) << "rho " << rho;
    EXPECT_LT(b.omega, 1.0);
    solves_guided += h.lmi_solves;
    solves_bisection += b.lmi_solves;
  }
  EXPECT_LT(solves_guided, solves_bisection);
  const auto rb = cert::smallest_rho(p, 1.0, {}, 1e-5, cert::Search::Bisection);
  const auto rh = cert::smallest_rho(p, 1.0, {}, 1e-5, cert::Search::BoundedReal);
  ASSERT_TRUE(rb.certified && rh.certified);
  EXPECT_NEAR(rb.rho, rh.rho, 5e-5);
}

TEST(LightTouch, PerturbedCertificateIsNotVerified) {
  const auto inst = coevo::test::tiny_market(3, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const double rho = coevo::dynamics::spectral_radius(inst.A_F) + 0.05;
  const auto c = cert::certify_light_touch(p, 0.5, rho);
  ASSERT_TRUE(c.verified) << c.message;
  EXPECT_TRUE(cert::check_lmi_test(p, 0.5, rho, c.X, c.lambda).holds);
  // X made indefinite
  Mat X = c.X;
  X(0, 0) = -1.0;
  EXPECT_FALSE(cert::check_lmi_test(p, 0.5, rho, X, c.lambda).holds);
  // X positive definite but the inequality broken: a large multiple of 1 1' added
  Mat Y = c.X + 100.0 * Mat::Ones(c.X.rows(), c.X.cols());
  EXPECT_FALSE(cert::check_lmi_test(p, 0.5, rho, Y, c.lambda).holds);
  EXPECT_FALSE(cert::check_lmi_test(p, 0.5, rho, c.X, 0.0).holds);  // lambda = 0
}

TEST(LightTouch, CertificateRecordsTheConstantsAtItsGain) {
  const auto inst = coevo::test::tiny_market(4, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const auto c = cert::certify_light_touch(p, 0.7, 0.95);
  EXPECT_EQ(c.constants.eta, coevo::dynamics::eta(inst, 0.7));
  EXPECT_EQ(c.constants.theta, coevo::dynamics::theta_hat(inst) * 0.7);
  EXPECT_NEAR(c.constants.theta_over_eta, c.constants.theta / c.constants.eta, 1e-15);
  // both formulations verify the same printed inequality
  cert::Settings s;
  s.formulation = cert::Formulation::AsPrinted;
  const auto d = cert::certify_light_touch(p, 0.7, 0.95, s);
  // a certificate exists there (KYP: eq:LMI_test is feasible iff c(w) w^2 h(rho) < 1, h sampled
  // here on the unit circle with dense Eigen; a 2x margin covers the sampling), so both must find it
  const Mat A = inst.A_F_dense(), Bb = p.Bbar();
  double h = 0.0;
  for (int k = 0; k <= 4000; ++k) {
    const std::complex<double> z = std::polar(0.95, std::numbers::pi * k / 4000.0);
    const Eigen::MatrixXcd R = (z * Eigen::MatrixXcd::Identity(A.rows(), A.cols()) - A.cast<std::complex<double>>())
                                   .partialPivLu()
                                   .solve(Bb.cast<std::complex<double>>());
    h = std::max(h, Eigen::JacobiSVD<Eigen::MatrixXcd>(R).singularValues()(0));
  }
  ASSERT_LT(c.constants.theta_over_eta * 0.7 * h, 0.5) << "pick a point further inside the feasible set";
  EXPECT_TRUE(c.verified) << c.message;
  EXPECT_TRUE(d.verified) << d.message;
}

TEST(LightTouch, FrontierIsMonotoneInRho) {
  const auto inst = coevo::test::tiny_market(6, 8, 2, 2);
  const auto p = cert::LightTouchProblem::from(inst);
  const double sr = coevo::dynamics::spectral_radius(inst.A_F);
  const auto f = cert::frontier(p, {sr + 5e-4, sr + 2e-3, sr + 1e-2, 0.99}, {}, 1e-5);
  ASSERT_EQ(f.size(), 4u);
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_GE(f[i].omega, f[i - 1].omega - 1e-5);
  int certified = 0;
  for (const auto& pt : f)
    if (pt.certified) {
      ++certified;
      EXPECT_GT(pt.omega, 0.0);
      EXPECT_TRUE(pt.certificate.verified);
    }
  // every rho above the spectral radius certifies some omega > 0 (KYP: c(w) w^2 h(rho) < 1 for
  // small w), and at 0.99 the largest: a frontier of zeros is not monotone evidence
  EXPECT_EQ(certified, 4);
  EXPECT_GT(f.back().omega, f.front().omega);
  EXPECT_EQ(cert::largest_omega(p, sr).omega, 0.0);  // rho = spectral radius: nothing
}

}  // namespace
