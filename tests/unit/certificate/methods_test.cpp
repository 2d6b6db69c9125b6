// The design-method registry (coevo/certificate/methods.hpp) on the general light-touch data:
// the market written as a LightTouchProblem gives the market path's designs, the reduced method
// refuses a general problem by name, and the old coevolution names still compile and agree.
#include "coevo/certificate/methods.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>
#include <vector>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "instances.hpp"

namespace {

namespace cert = coevo::certificate;

TEST(Methods, GeneralDataGivesTheMarketDesigns) {
  const auto inst = coevo::test::tiny_market(3, 12, 2, 3);
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto reg = cert::builtin_methods();
  ASSERT_EQ(reg.names(), (std::vector<std::string>{"exact", "reduced", "full"}));
  for (const char* name : {"exact", "full"}) {
    const auto* m = reg.find(name);
    ASSERT_NE(m, nullptr);
    ASSERT_TRUE(m->applies_to_general());
    const auto market = cert::design(*m, inst);
    const auto general = cert::design(*m, lt);
    ASSERT_TRUE(market.found) << name << ": " << market.message;
    ASSERT_TRUE(general.found) << name << ": " << general.message;
    EXPECT_TRUE(general.verified);
    EXPECT_DOUBLE_EQ(general.rho, market.rho) << name;
    // exact: the market path takes theta_hat from the designer's Lanczos norm, the general one
    // from LightTouchProblem::from's; full: the same LightTouchProblem
    EXPECT_NEAR(general.omega, market.omega, 1e-8) << name;
    // at a given rho
    const auto at = cert::design(*m, lt, {}, market.rho);
    EXPECT_TRUE(at.found);
    EXPECT_NEAR(at.omega, market.omega, 1e-8) << name;
  }
}

TEST(Methods, FrontierOnGeneralDataIsMonotone) {
  const auto inst = coevo::test::tiny_market(5, 10, 2, 2);
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto reg = cert::builtin_methods();
  const std::vector<double> rhos{0.85, 0.9, 0.95, 1.0};
  const auto f = cert::frontier(*reg.find("exact"), lt, rhos);
  ASSERT_EQ(f.size(), rhos.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    EXPECT_EQ(f[k].rho, rhos[k]);
    if (k > 0) {
      EXPECT_GE(f[k].omega, f[k - 1].omega - 1e-12);
    }
  }
}

TEST(Methods, ReducedIsNotApplicableToAGeneralProblem) {
  const auto inst = coevo::test::tiny_market(3, 8, 2, 2);
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto reg = cert::builtin_methods();
  const auto* reduced = reg.find("reduced");
  ASSERT_NE(reduced, nullptr);
  EXPECT_FALSE(reduced->applies_to_general());
  try {
    (void)cert::design(*reduced, lt);
    FAIL() << "expected invalid_input";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("alpha I - tau L"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reduced"), std::string::npos) << e.what();
  }
}

TEST(Methods, OldNamesAreAliases) {
  static_assert(std::is_same_v<coevo::coevolution::CertificateMethod, cert::Method>);
  static_assert(std::is_same_v<coevo::coevolution::CertificateRegistry, cert::MethodRegistry>);
  static_assert(std::is_same_v<coevo::coevolution::CertifiedGain, cert::CertifiedGain>);
  static_assert(std::is_same_v<cert::Certificate, cert::LmiTestResult>);
  const auto inst = coevo::test::tiny_market(3, 8, 2, 2);
  const auto old = coevo::coevolution::builtin_certificate_methods();
  const auto d_old = coevo::coevolution::design(*old.find("exact"), inst);
  const auto d_new = cert::design(*cert::builtin_methods().find("exact"), inst);
  EXPECT_EQ(d_old.rho, d_new.rho);
  EXPECT_EQ(d_old.omega, d_new.omega);
}

}  // namespace
