// The light-touch designs on the shared reference instances (computed outside this project with
// numpy/scipy/cvxopt), in the default suite:
//  - small_n20: omega_full(rho) at every row (exact-guided search, and plain bisection at the
//    first and last rows), the smallest certified rho at omega = 1, and h(rho) from the
//    bounded-real SDP alone (the medium instance's rows of these take minutes:
//    reference_slow_test.cpp, label slow);
//  - both instances: omega_reduced(rho) at every row, and the closed form of th:decomposition
//    (reduced_closed_form.hpp, dense Eigen only; its theta_hat and eta against the reference's)
//    against the same rows;
//  - rows the reference lacks, with omega_reduced strictly inside (0, 1): rho chosen where the
//    closed form puts the boundary at omega = 0.1 ... 0.95, and the reduced SDP design compared.
#include "reference.hpp"

#include "reduced_closed_form.hpp"

namespace {

namespace cert = coevo::certificate;

TEST(Reference, SmallFullDesignMatches) {
  COEVO_REQUIRE_SHARED("reference");
  coevo::test::check_full_rows("small_n20");
}

TEST(Reference, SmallBoundedRealSdpMatchesH) {
  COEVO_REQUIRE_SHARED("reference");
  coevo::test::check_bounded_real_rows("small_n20");
}

class ReferenceReduced : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceReduced, RowsMatchTheReferenceAndTheClosedForm) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = coevo::test::load_reference_instance(GetParam());
  const auto ref = coevo::test::load_reference(GetParam());
  const coevo::test::ReducedClosedForm cf(inst);
  // the closed form's ingredients against the reference's own values
  EXPECT_NEAR(cf.theta_hat, ref["theta_hat"].get<double>(), 1e-10 * ref["theta_hat"].get<double>());
  for (const auto& [w, e] : ref["eta"].items()) EXPECT_NEAR(cf.eta(std::stod(w)), e.get<double>(), 1e-10) << "omega " << w;
  const auto net = cert::NetworkProblem::from(inst);
  const auto d = cert::network_deltas(net);
  int rows = 0;
  for (const auto& row : ref["rows"]) {
    const double rho = row["rho"].get<double>(), expected = row["omega_reduced"].get<double>();
    EXPECT_NEAR(cf.largest_omega(rho), expected, 1e-4) << GetParam() << " closed form, rho " << rho;
    const auto red = cert::reduced_largest_omega(net, d, rho, cert::ReducedVariant::Derived, {}, 1e-6);
    EXPECT_NEAR(red.omega, expected, 1e-4) << GetParam() << " rho " << rho;
    if (red.certified) {
      EXPECT_TRUE(red.certificate.verified);
    }
    ++rows;
  }
  EXPECT_GE(rows, 2);
}

TEST_P(ReferenceReduced, InteriorRowsFromTheClosedForm) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = coevo::test::load_reference_instance(GetParam());
  const coevo::test::ReducedClosedForm cf(inst);
  if (!(cf.boundary_rho(1.0) < 1.0))
    GTEST_SKIP() << GetParam() << ": alpha + delta_1 + delta_2 theta_hat / eta(1) = " << cf.boundary_rho(1.0)
                 << " >= 1, so no rho <= 1 has omega_reduced strictly inside (0, 1)";
  const auto net = cert::NetworkProblem::from(inst);
  const auto d = cert::network_deltas(net);
  for (double w : {0.1, 0.4, 0.7, 0.95}) {
    const double rho = cf.boundary_rho(w);
    const auto red = cert::reduced_largest_omega(net, d, rho, cert::ReducedVariant::Derived, {}, 1e-6);
    ASSERT_TRUE(red.certified) << GetParam() << " rho " << rho;
    EXPECT_TRUE(red.certificate.verified);
    EXPECT_LE(red.omega, w + 1e-9) << GetParam() << " rho " << rho;
    EXPECT_NEAR(red.omega, w, 1e-4) << GetParam() << " rho " << rho;
    EXPECT_TRUE(cert::check_lifted(net, red.certificate).holds) << GetParam() << " rho " << rho;
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, ReferenceReduced, ::testing::Values("small_n20", "medium_n50"));

}  // namespace
