// The reduced design (Theorem th:decomposition, start.lmi2 + eq:lmi2_controller as derived from
// end.lmi2) against its closed form alpha + delta_1 + delta_2 theta_hat omega^2 / eta(omega) < rho
// (reduced_closed_form.hpp: derived there and computed with dense Eigen only), on a grid of rho
// for several generated instances:
//  - omega_reduced(rho) equals the closed form at every rho of the grid (never above it: each
//    certificate is sound; never "none certified" where the closed form certifies: the class of
//    issue 17 item 6, where the probe at omega = tol failed on multipliers of size 1e6-1e13);
//  - at a tiny omega the certificate verifies with every entry of order one, re-checked here in
//    the scaled coordinates with Eigen;
//  - a design at a given rho reports the certified omega however small (issue 17 item 7);
//  - every reduced certificate (chi, lambda) also satisfies eq:LMI_test with X = chi I, rebuilt
//    here with Eigen alone (tests/support/lmi_test_check.hpp): th:decomposition bounds the true
//    (tau L_F, Bbar_F) by the S-procedure, so its certificate is one of eq:LMI_test at the same
//    (omega, rho), with theta_hat and eta from the closed form's own dense computation.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <vector>

#include "coevo/certificate/network.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "instances.hpp"
#include "lmi_test_check.hpp"
#include "reduced_closed_form.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
namespace cert = coevo::certificate;
namespace co = coevo::coevolution;

/// Generated instances (macro influencers make tau small) where alpha + delta_1 < 0.97, so the
/// reduced condition certifies something below rho = 1.
std::vector<coevo::dynamics::MarketInstance> reduced_instances(std::size_t count) {
  std::vector<coevo::dynamics::MarketInstance> out;
  for (std::uint64_t seed = 11; seed < 200 && out.size() < count; ++seed) {
    auto inst = coevo::test::tiny_market(seed, 24, 2, 4);
    const coevo::test::ReducedClosedForm cf(inst);
    if (cf.alpha + cf.delta1 < 0.97 && cf.boundary_rho(1.0) < 0.99) out.push_back(std::move(inst));
  }
  return out;
}

/// The SDP's resolution in rho: double precision resolves the reduced condition to ~1e-9 in rho
/// (measured: 3e-10 to 3e-9 on these instances); at a rho within it of alpha + delta_1 nothing
/// need be certified.
constexpr double kRhoResolution = 1e-8;

/// omega within the omega search's tolerance of the closed form's answer, or at least the closed
/// form's answer at rho - kRhoResolution.
bool close_to_closed_form(const coevo::test::ReducedClosedForm& cf, double rho, double omega) {
  const double expected = cf.largest_omega(rho);
  return std::abs(omega - expected) <= 1e-5 + 1e-3 * expected || omega >= cf.largest_omega(rho - kRhoResolution);
}

TEST(ReducedClosedForm, LargestOmegaMatchesOnARhoGrid) {
  const auto insts = reduced_instances(3);
  ASSERT_EQ(insts.size(), 3u) << "the generator no longer gives instances the reduced condition certifies";
  int compared = 0, interior = 0, tiny = 0;
  for (const auto& inst : insts) {
    const coevo::test::ReducedClosedForm cf(inst);
    const auto net = cert::NetworkProblem::from(inst);
    const auto d = cert::network_deltas(net);
    EXPECT_NEAR(d.delta1, cf.delta1, 1e-10);
    EXPECT_NEAR(d.delta2, cf.delta2, 1e-10);
    // rho where the closed form puts omega at a chosen value, plus a uniform grid across the
    // whole transition and beyond (below alpha + delta_1 nothing holds; above the omega = 1 rho
    // everything does)
    std::vector<double> rhos;
    for (double w : {3e-4, 2e-3, 0.05, 0.3, 0.6, 0.9, 0.99}) rhos.push_back(cf.boundary_rho(w));
    const double lo = cf.alpha + cf.delta1, hi = cf.boundary_rho(1.0);
    for (int k = -2; k <= 22; ++k) rhos.push_back(lo + (hi - lo) * k / 20.0);
    for (double rho : rhos) {
      if (!(rho > 0.0 && rho <= 1.0)) continue;
      const double expected = cf.largest_omega(rho);
      const auto red = cert::reduced_largest_omega(net, d, rho, cert::ReducedVariant::Derived, {}, 1e-6);
      ++compared;
      if (expected > 0.0 && expected < 1.0) ++interior;
      // never above the closed form (soundness), and below it by at most the search's resolution
      // in omega or the SDP's in rho: omega is at least the closed form's answer at rho - 1e-8
      EXPECT_LE(red.omega, expected + 1e-9) << "seed " << inst.seed << " rho " << rho;
      EXPECT_TRUE(close_to_closed_form(cf, rho, red.omega))
          << "seed " << inst.seed << " rho " << rho << ": omega " << red.omega << ", closed form " << expected
          << " (at rho - 1e-8: " << cf.largest_omega(rho - kRhoResolution) << ")";
      if (expected > 0.0 && expected < 0.01 && red.omega > 0.0) ++tiny;
      EXPECT_EQ(red.certified, red.omega > 0.0);
      if (red.certified) {
        EXPECT_TRUE(red.certificate.verified) << "seed " << inst.seed << " rho " << rho;
      }
    }
  }
  EXPECT_GE(compared, 60);
  EXPECT_GE(interior, 30) << "too few rho with omega_reduced strictly inside (0, 1)";
  EXPECT_GE(tiny, 3) << "too few rho with a certified omega below 0.01";
}

TEST(ReducedClosedForm, TinyOmegaCertificateIsWellScaled) {
  // omega = 1e-6, the search's probe: the theorem's multipliers t2, r2 grow like 1 / omega^2, but
  // in the coordinates diag(1, 1, omega, 1) (sigma^2 t2, sigma^2 r2) every entry is of order one
  const auto insts = reduced_instances(2);
  ASSERT_EQ(insts.size(), 2u);
  for (const auto& inst : insts) {
    const coevo::test::ReducedClosedForm cf(inst);
    const auto net = cert::NetworkProblem::from(inst);
    const auto d = cert::network_deltas(net);
    for (double gap : {5e-3, 5e-4}) {
      const double omega = 1e-6, rho = cf.alpha + cf.delta1 + gap;
      const auto c = cert::certify_reduced(net, d, omega, rho);
      ASSERT_TRUE(c.verified) << "seed " << inst.seed << " gap " << gap << ": " << c.message << ", margin " << c.margin;
      // re-check here: M = S M0 S, S = diag(1, 1, s, 1), M0 the matrix of docs/certificates.md
      const double s = c.gamma2_scale, a = cf.alpha, cc = cf.theta_hat / cf.eta(omega);
      ASSERT_GT(s, 0.0);
      const double r2s = s * s * c.r2, t2s = s * s * c.t2;
      Mat G(3, 3);
      G << (a * a - rho * rho) * c.chi + c.r1 + c.lambda * cc * cc * omega * omega, a * c.chi, s * a * c.chi,
          a * c.chi, c.chi + c.t1, s * c.chi,
          s * a * c.chi, s * c.chi, s * s * c.chi + t2s;
      // -G positive definite: Cholesky (its backward error ~ 1e-16 max|G| is far below the margin)
      const Eigen::LLT<Mat> llt(-G);
      EXPECT_EQ(llt.info(), Eigen::Success) << "seed " << inst.seed;
      EXPECT_LT(Eigen::SelfAdjointEigenSolver<Mat>(G, Eigen::EigenvaluesOnly).eigenvalues()(2), 0.0);
      EXPECT_LT(omega * omega * c.r2, c.lambda);                    // the u entry
      EXPECT_GT(c.r1 + c.t1 * cf.delta1 * cf.delta1, 0.0);           // start.lmi2, j = 1
      EXPECT_GT(r2s + t2s * cf.delta2 * cf.delta2, 0.0);             // start.lmi2, j = 2 (times s^2)
      EXPECT_GT(c.r1, 0.0);
      EXPECT_GT(c.r2, 0.0);
      EXPECT_GE(c.lambda, 0.0);
      EXPECT_GT(c.chi, 0.0);
      // well scaled: no entry of the checked coordinates beyond the caps
      const cert::Settings defaults;
      EXPECT_LE(std::max({std::abs(c.lambda), std::abs(r2s), std::abs(t2s), std::abs(c.t1), std::abs(c.r1)}),
                defaults.lambda_cap * (1.0 + 1e-9))
          << "seed " << inst.seed;
    }
    // and just below alpha + delta_1 nothing holds, at any omega
    EXPECT_FALSE(cert::certify_reduced(net, d, 1e-6, cf.alpha + cf.delta1 - 1e-3).verified);
  }
}

TEST(ReducedClosedForm, DesignAtAGivenRhoReportsASmallCertifiedOmega) {
  // a certified omega below the grid search's omega_min = 0.01 is what is certified at that rho
  const auto insts = reduced_instances(1);
  ASSERT_EQ(insts.size(), 1u);
  const auto& inst = insts[0];
  const coevo::test::ReducedClosedForm cf(inst);
  const auto registry = co::builtin_certificate_methods();
  const auto* method = registry.find("reduced");
  ASSERT_NE(method, nullptr);
  for (double w : {6e-3, 9e-3}) {  // rho - alpha - delta_1 above the SDP's resolution
    const double rho = cf.boundary_rho(w);
    ASSERT_GT(rho - cf.alpha - cf.delta1, 5.0 * kRhoResolution);
    const double expected = cf.largest_omega(rho);
    ASSERT_NEAR(expected, w, 1e-9);
    const auto d = co::design(*method, inst, {}, rho);
    EXPECT_TRUE(d.found) << "rho " << rho << ": " << d.message;
    EXPECT_TRUE(d.verified) << "rho " << rho;
    EXPECT_GT(d.omega, 0.0);
    EXPECT_LT(d.omega, 0.01);
    EXPECT_LE(d.omega, expected + 1e-9);
    EXPECT_TRUE(close_to_closed_form(cf, rho, d.omega)) << "rho " << rho << ": omega " << d.omega << ", closed form " << expected;
    EXPECT_DOUBLE_EQ(d.rho, rho);
  }
  // below alpha + delta_1: nothing, reported as such
  const auto none = co::design(*method, inst, {}, cf.alpha + cf.delta1 - 1e-3);
  EXPECT_FALSE(none.found);
  EXPECT_FALSE(none.verified);
  EXPECT_EQ(none.omega, 0.0);
}

}  // namespace

namespace {

TEST(ReducedClosedForm, CertificatesSatisfyEqLmiTestRebuiltWithEigen) {
  const auto insts = reduced_instances(3);
  ASSERT_EQ(insts.size(), 3u);
  int checked = 0;
  for (const auto& inst : insts) {
    const coevo::test::ReducedClosedForm cf(inst);
    const auto net = cert::NetworkProblem::from(inst);
    const auto d = cert::network_deltas(net);
    const Mat A = inst.A_F_dense(), B = inst.B_F_dense();
    for (double w : {2e-3, 0.05, 0.3, 0.9}) {
      const double rho = cf.boundary_rho(1.05 * w);  // omega_reduced(rho) = 1.05 w
      if (!(rho <= 1.0)) continue;
      const auto red = cert::reduced_largest_omega(net, d, rho, cert::ReducedVariant::Derived, {}, 1e-6);
      ASSERT_TRUE(red.certified) << "seed " << inst.seed << " rho " << rho;
      const auto& c = red.certificate;
      const double c_eta = cf.theta_hat / cf.eta(c.omega);
      const Mat X = c.chi * Mat::Identity(A.rows(), A.rows());
      const auto ck = coevo::test::independent_lmi_test_check(A, B, inst.N, X, c.lambda, c_eta, c.omega, c.rho);
      EXPECT_TRUE(ck.holds()) << "seed " << inst.seed << " rho " << rho << " omega " << c.omega
                              << ": lambda_max " << ck.lambda_max_M << " (allowance " << ck.allowance
                              << "), scaled " << ck.lambda_max_S << " (allowance " << ck.allowance_S << ")";
      ++checked;
    }
  }
  EXPECT_GE(checked, 9);
}

}  // namespace
