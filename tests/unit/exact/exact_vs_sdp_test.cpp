// The exact (KYP / two-point / level-set) design against the SDP route of the certificate module,
// on small random instances: case-study markets (symmetric A_F) and random non-symmetric stable A.
//  - eq:LMI_test solved by our SDP solver and checked independently (certify_light_touch) holds
//    just below omega*(rho) and fails just above it, on both sides of the boundary;
//  - the SDP-based largest omega (plain bisection, one verified eq:LMI_test per step) agrees with
//    omega*(rho) to the SDP search's tolerance and never exceeds it (no SDP certificate may lie
//    beyond the exact supremum);
//  - the reduced certificate (th:decomposition + eq:lmi2_controller) never beats the exact one:
//    omega_reduced(rho) <= omega_exact(rho).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "generators.hpp"
#include "lmi_test_check.hpp"
#include "../certificate/instances.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
namespace cert = coevo::certificate;

// Relative step across the boundary. The SDP route's omega is accurate to ~1e-5 (its search
// tolerance and the solver's 1e-8 feasibility tolerances), so 1e-3 is well outside it.
constexpr double kAcross = 1e-3;
// SDP bisection tolerance in omega and the agreement we ask for.
constexpr double kSearchTol = 1e-6;
constexpr double kAgree = 1e-4;

struct Case {
  std::string name;
  cert::LightTouchProblem p;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  // Case-study markets: A_F symmetric (two-point formula), eta from the game at each omega.
  for (std::uint64_t seed : {3u, 8u}) {
    const auto inst = coevo::test::tiny_market(seed, seed == 3 ? 10 : 16, 2, 4);
    out.push_back({"market seed " + std::to_string(seed), cert::LightTouchProblem::from(inst)});
  }
  // Random non-symmetric stable A (level-set algorithm), eta increasing and concave in omega^2.
  for (unsigned seed : {5u, 6u}) {
    cert::LightTouchProblem p;
    const Index n = 6 + seed % 3;
    p.A = coevo::test::random_stable(n, seed, 0.8);
    p.B = 0.3 * coevo::test::random_matrix(n, 2, seed + 1000);
    p.N = 2;
    p.theta_hat = 3.0;
    p.eta = [](double w) { return 1.0 + 0.2 * w * w; };
    out.push_back({"random non-symmetric seed " + std::to_string(seed), p});
  }
  return out;
}

double exact_omega(const cert::LightTouchProblem& p, double rho) {
  cert::ExactDesigner d;
  d.setup(p.A, p.B, static_cast<int>(p.N), p.theta_hat, p.eta);
  const auto r = d.solve(rho);
  EXPECT_TRUE(coevo::is_usable(r.status)) << r.message;
  return r.omega;
}

TEST(ExactVsSdp, BoundaryOfTheSdpCertificateIsOmegaStar) {
  int interior = 0;  // (case, rho) pairs with omega* < 1, where both sides are tested
  for (const auto& c : cases()) {
    const double sr = coevo::test::spectral_radius(c.p.A);
    for (double f : {0.05, 0.3, 0.7}) {
      const double rho = sr + f * (1.0 - sr);
      const double w = exact_omega(c.p, rho);
      const std::string where = c.name + ", rho " + std::to_string(rho) + ", omega* " + std::to_string(w);
      ASSERT_GT(w, 0.0) << where;
      if (w < 1.0 - kAcross) {
        ++interior;
        const auto below = cert::certify_light_touch(c.p, w * (1.0 - kAcross), rho);
        EXPECT_TRUE(below.verified) << where << ": just below omega*: " << below.message;
        const auto above = cert::certify_light_touch(c.p, std::min(1.0, w * (1.0 + kAcross)), rho);
        EXPECT_FALSE(above.verified) << where << ": just above omega*: " << above.message;
      } else {
        const auto one = cert::certify_light_touch(c.p, 1.0, rho);
        EXPECT_TRUE(one.verified) << where << ": omega = 1: " << one.message;
      }
    }
  }
  EXPECT_GE(interior, 4) << "too few cases with omega* < 1: the boundary was not exercised";
}

TEST(ExactVsSdp, SdpLargestOmegaAgreesAndNeverExceedsOmegaStar) {
  for (const auto& c : cases()) {
    const double sr = coevo::test::spectral_radius(c.p.A);
    for (double f : {0.1, 0.5}) {
      const double rho = sr + f * (1.0 - sr);
      const double w = std::min(1.0, exact_omega(c.p, rho));
      const auto s = cert::largest_omega(c.p, rho, {}, kSearchTol, cert::Search::Bisection);
      const std::string where = c.name + ", rho " + std::to_string(rho);
      ASSERT_TRUE(s.certified) << where;
      EXPECT_TRUE(s.certificate.verified) << where;
      // the SDP's certificate holds in eq:LMI_test assembled here with Eigen alone
      const auto chk = coevo::test::independent_lmi_test_check(c.p.A, c.p.B, c.p.N, s.certificate.X, s.certificate.lambda,
                                                                c.p.theta_hat / c.p.eta(s.omega), s.omega, rho);
      EXPECT_TRUE(chk.holds()) << where << ": lambda_max " << chk.lambda_max_M << " / " << chk.allowance;
      EXPECT_NEAR(s.omega, w, kAgree) << where;
      // one-sided: an independently verified eq:LMI_test certificate beyond the exact supremum
      // would contradict the KYP equivalence (allow the certificate's own rounding only)
      EXPECT_LE(s.omega, w * (1.0 + 1e-7)) << where;
    }
  }
}

TEST(ExactVsSdp, ReducedNeverExceedsExact) {
  int reduced_certified = 0;
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const auto inst = coevo::test::tiny_market(seed, 24, 2, 4);
    const auto lt = cert::LightTouchProblem::from(inst);
    const auto net = cert::NetworkProblem::from(inst);
    const auto deltas = cert::network_deltas(net);
    const double sr = coevo::dynamics::spectral_radius(inst.A_F);
    for (double f : {0.02, 0.2, 0.5, 0.9}) {
      const double rho = sr + f * (1.0 - sr);
      const double w = std::min(1.0, exact_omega(lt, rho));
      const auto red = cert::reduced_largest_omega(net, deltas, rho, cert::ReducedVariant::Derived, {}, kSearchTol);
      if (red.certified) ++reduced_certified;
      EXPECT_LE(red.omega, w + kSearchTol) << "seed " << seed << ", rho " << rho;
    }
  }
  EXPECT_GT(reduced_certified, 0) << "no reduced certificate was produced: the comparison is empty";
}

}  // namespace
