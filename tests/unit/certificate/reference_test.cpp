// The light-touch designs on the shared reference instances (computed outside this project with
// numpy/scipy/cvxopt): omega_full(rho) and omega_reduced(rho) within 1e-4 at every listed rho
// (the full design by the default exact-guided search and, independently of any
// frequency-domain guide, by plain bisection on eq:LMI_test at the first and last rows), the
// smallest certified rho at omega = 1 within 1e-4, and h(rho) from the bounded-real SDP alone
// against the reference's frequency-domain h. The n_F = 50 instance takes minutes: label slow.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "shared_data.hpp"

namespace {

namespace cert = coevo::certificate;

nlohmann::json load(const std::string& name) {
  std::ifstream in(coevo::test::shared_path("reference") / name);
  return nlohmann::json::parse(in);
}

class Reference : public ::testing::TestWithParam<std::string> {};

TEST_P(Reference, FullAndReducedDesignsMatch) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = coevo::dynamics::read_instance_json(
      (coevo::test::shared_path("reference") / (GetParam() + ".instance.json")).string());
  const auto ref = load(GetParam() + ".reference.json");
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto net = cert::NetworkProblem::from(inst);
  const auto d = cert::network_deltas(net);
  const auto& rows = ref["rows"];
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& row = rows[k];
    const double rho = row["rho"].get<double>();
    const auto full = cert::largest_omega(lt, rho, {}, 1e-6);
    EXPECT_NEAR(full.omega, row["omega_full"].get<double>(), 1e-4) << "rho " << rho;
    if (full.certified) {
      EXPECT_TRUE(full.certificate.verified);
    }
    if (k == 0 || k + 1 == rows.size()) {  // no guide at all: bisection on eq:LMI_test
      const auto bis = cert::largest_omega(lt, rho, {}, 1e-6, cert::Search::Bisection);
      EXPECT_NEAR(bis.omega, row["omega_full"].get<double>(), 1e-4) << "bisection, rho " << rho;
    }
    const auto red = cert::reduced_largest_omega(net, d, rho, cert::ReducedVariant::Derived, {}, 1e-6);
    EXPECT_NEAR(red.omega, row["omega_reduced"].get<double>(), 1e-4) << "rho " << rho;
  }
  const auto r1 = cert::smallest_rho(lt, 1.0, {}, 1e-6);
  ASSERT_TRUE(r1.certified);
  EXPECT_TRUE(r1.certificate.verified);
  EXPECT_NEAR(r1.rho, ref["rho_min_at_omega_1"].get<double>(), 1e-4);
}

TEST_P(Reference, BoundedRealSdpMatchesH) {
  // h(rho)^2 as the optimal value of the bounded-real SDP (bounded_real_gain), our SDP solver
  // alone, against the reference's frequency-domain h
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = coevo::dynamics::read_instance_json(
      (coevo::test::shared_path("reference") / (GetParam() + ".instance.json")).string());
  const auto ref = load(GetParam() + ".reference.json");
  const auto lt = cert::LightTouchProblem::from(inst);
  for (const auto& row : ref["rows"]) {
    const double rho = row["rho"].get<double>();
    const auto gain = cert::bounded_real_gain(lt, rho);
    EXPECT_NEAR(gain.h, row["h"].get<double>(), 1e-5 * row["h"].get<double>())
        << "rho " << rho << ", SDP status " << coevo::to_string(gain.status);
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, Reference, ::testing::Values("small_n20", "medium_n50"));

}  // namespace
