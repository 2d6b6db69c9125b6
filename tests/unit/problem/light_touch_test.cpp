// problem::to_light_touch: the market written as a Problem gives the market path's exact design
// (omega to 1e-10) on the shared reference instances; a general Kbar (p_i != m, non-symmetric
// A) designs with the exact (KYP level set) method and the full eq:LMI_test search agreeing; the
// refusals (A not Schur, eta <= 0).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/light_touch.hpp"
#include "coevo/problem/market.hpp"
#include "problem_fixtures.hpp"
#include "shared_data.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Vec;
namespace pr = coevo::problem;
namespace cert = coevo::certificate;
using ::testing::HasSubstr;

class MarketAsProblem : public ::testing::TestWithParam<std::string> {};

TEST_P(MarketAsProblem, ExactDesignEqualsTheMarketPath) {
  COEVO_REQUIRE_SHARED("reference");
  const auto dir = coevo::test::shared_path("reference");
  const auto inst = coevo::dynamics::read_instance_json((dir / (GetParam() + ".instance.json")).string());
  std::ifstream in(dir / (GetParam() + ".reference.json"));
  const auto ref = nlohmann::json::parse(in);
  const auto market = cert::LightTouchProblem::from(inst);
  const auto general = pr::to_light_touch(pr::from_market(inst));
  EXPECT_EQ(general.N, market.N);
  EXPECT_EQ(general.B, market.B);
  EXPECT_EQ(general.A, market.A);
  EXPECT_NEAR(general.theta_hat, market.theta_hat, 1e-14 * market.theta_hat);
  for (double w : {0.0, 0.3, 0.7, 1.0}) EXPECT_NEAR(general.eta(w), market.eta(w), 1e-12 * market.eta(w));
  cert::ExactDesigner dm, dg;
  dm.setup(market.A, market.B, static_cast<int>(market.N), market.theta_hat, market.eta);
  dg.setup(general.A, general.B, static_cast<int>(general.N), general.theta_hat, general.eta);
  int rows = 0;
  for (const auto& row : ref["rows"]) {
    const double rho = row["rho"].get<double>();
    const auto a = dm.solve(rho), b = dg.solve(rho);
    EXPECT_EQ(a.status, b.status) << GetParam() << " rho " << rho;
    EXPECT_NEAR(b.omega, a.omega, 1e-10) << GetParam() << " rho " << rho;
    EXPECT_EQ(a.verified, b.verified) << GetParam() << " rho " << rho;
    // and both against the reference's own full-LMI value (SDP accuracy)
    if (row.contains("omega_full")) {
      EXPECT_NEAR(b.omega, row["omega_full"].get<double>(), 1e-4) << GetParam() << " rho " << rho;
    }
    ++rows;
  }
  EXPECT_GE(rows, 2);
  // the full design (eq:LMI_test solved and checked, the exact level as the guide) at the first
  // row on the small instance (the medium one's LMI solves take minutes: not in the default suite)
  if (GetParam() == "small_n20") {
    const double rho = ref["rows"][0]["rho"].get<double>();
    const auto fm = cert::largest_omega(market, rho), fg = cert::largest_omega(general, rho);
    ASSERT_TRUE(fm.certified);
    ASSERT_TRUE(fg.certified);
    EXPECT_TRUE(fg.certificate.verified);
    EXPECT_NEAR(fg.omega, fm.omega, 1e-10) << "rho " << rho;
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, MarketAsProblem, ::testing::Values("small_n20", "medium_n50"));

TEST(ToLightTouch, GeneralKbarFoldsToOneBlockAndDesigns) {
  // p_i != m, non-symmetric A, mixed weights: Bbar = B Kbar, N = 1
  const auto pb = coevo::test::random_problem(4, 2, {3, 1}, 21, false);
  const auto lt = pr::to_light_touch(pb);
  EXPECT_EQ(lt.N, 1);
  EXPECT_LE((lt.Bbar() - Mat(pb.B) * pb.Kbar()).norm(), 1e-14 * (1 + lt.Bbar().norm()));
  const pr::Constants c(pb);
  EXPECT_EQ(lt.theta_hat, c.theta_hat_bound());
  EXPECT_EQ(pr::to_light_touch(pb, {.theta_hat = pr::ThetaHat::Exact}).theta_hat, c.theta_hat());
  // exact (level set, A non-symmetric) and the full eq:LMI_test search: the same omega
  cert::ExactDesigner d;
  d.setup(lt.A, lt.B, static_cast<int>(lt.N), lt.theta_hat, lt.eta);
  bool interior = false;
  for (double rho : {0.85, 0.9, 0.95, 0.99}) {
    const auto e = d.solve(rho);
    const auto f = cert::largest_omega(lt, rho, {}, 1e-6, cert::Search::Bisection);
    EXPECT_NEAR(e.omega, f.omega, 1e-4) << "rho " << rho;
    if (f.certified) {
      EXPECT_TRUE(f.certificate.verified);
    }
    interior = interior || (f.omega > 1e-3 && f.omega < 1 - 1e-3);
  }
  EXPECT_TRUE(interior) << "no rho with omega strictly inside (0, 1): the test does not probe the boundary";
}

TEST(ToLightTouch, UniformKbarKeepsTheNCopyForm) {
  auto pb = coevo::test::random_problem(5, 3, {2, 2, 2}, 8, true);
  // one Kbar_i and one scalar weight for all: M = q 11' (x) Kbar_1' B'B Kbar_1 is symmetric PSD,
  // so eta(omega) >= lambda_min(R_i) > 0 (with the fixture's mixed weights it need not be)
  for (auto& a : pb.agents) {
    a.Kbar = pb.agents.front().Kbar;
    a.Q = coevo::gne::Weight::scalar(1.0);
  }
  const auto lt = pr::to_light_touch(pb);
  EXPECT_EQ(lt.N, 3);
  EXPECT_EQ(lt.B.cols(), 2);
  EXPECT_LE((lt.Bbar() - Mat(pb.B) * pb.Kbar()).norm(), 1e-14 * (1 + lt.Bbar().norm()));
}

TEST(ToLightTouch, RefusesWhatNoDesignCovers) {
  auto pb = coevo::test::random_problem(4, 2, {2, 2}, 5, true);
  {
    auto bad = pb;
    bad.A = (1.2 * Mat::Identity(4, 4)).sparseView();
    try {
      (void)pr::to_light_touch(bad);
      ADD_FAILURE() << "no exception";
    } catch (const coevo::invalid_input& e) {
      EXPECT_THAT(e.what(), HasSubstr("to_light_touch: A: expected a Schur matrix"));
      EXPECT_THAT(e.what(), HasSubstr("pre-stabilizing"));
    }
  }
  {
    auto bad = pb;
    for (auto& a : bad.agents) std::get<pr::QuadraticCost>(a.cost).R = Mat::Zero(2, 2);
    try {
      (void)pr::to_light_touch(bad);
      ADD_FAILURE() << "no exception";
    } catch (const coevo::invalid_input& e) {
      EXPECT_THAT(e.what(), HasSubstr("eta(0) = 0"));
    }
  }
  EXPECT_THROW((void)pr::to_light_touch(pb, {.max_dense_n = 3}), coevo::invalid_input);
}

}  // namespace
