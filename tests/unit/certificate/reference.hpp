// The shared reference instances (/work/shared/reference, computed outside this project with
// numpy/scipy/cvxopt) and the checks run on them: reference_test.cpp (the default suite: the
// small instance everywhere, the reduced rows of both) and reference_slow_test.cpp (label slow:
// the medium instance's full-LMI and bounded-real rows, minutes).
#pragma once
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "shared_data.hpp"

namespace coevo::test {

inline nlohmann::json load_reference(const std::string& name) {
  std::ifstream in(shared_path("reference") / (name + ".reference.json"));
  return nlohmann::json::parse(in);
}

inline dynamics::MarketInstance load_reference_instance(const std::string& name) {
  return dynamics::read_instance_json((shared_path("reference") / (name + ".instance.json")).string());
}

/// omega_full(rho) at every row by the default exact-guided search and, independently of any
/// frequency-domain guide, by plain bisection on eq:LMI_test at the first and last rows; the
/// smallest certified rho at omega = 1. Within 1e-4 (SDP accuracy, the reference's README).
inline void check_full_rows(const std::string& name) {
  namespace cert = certificate;
  const auto inst = load_reference_instance(name);
  const auto ref = load_reference(name);
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto& rows = ref["rows"];
  ASSERT_GE(rows.size(), 2u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& row = rows[k];
    const double rho = row["rho"].get<double>();
    const auto full = cert::largest_omega(lt, rho, {}, 1e-6);
    EXPECT_NEAR(full.omega, row["omega_full"].get<double>(), 1e-4) << name << " rho " << rho;
    EXPECT_TRUE(full.certified) << name << " rho " << rho;  // every row's omega_full is > 0
    if (full.certified) {
      EXPECT_TRUE(full.certificate.verified);
    }
    if (k == 0 || k + 1 == rows.size()) {  // no guide at all: bisection on eq:LMI_test
      const auto bis = cert::largest_omega(lt, rho, {}, 1e-6, cert::Search::Bisection);
      EXPECT_NEAR(bis.omega, row["omega_full"].get<double>(), 1e-4) << name << " bisection, rho " << rho;
    }
  }
  const auto r1 = cert::smallest_rho(lt, 1.0, {}, 1e-6);
  ASSERT_TRUE(r1.certified);
  EXPECT_TRUE(r1.certificate.verified);
  EXPECT_NEAR(r1.rho, ref["rho_min_at_omega_1"].get<double>(), 1e-4) << name;
}

/// h(rho)^2 as the optimal value of the bounded-real SDP (bounded_real_gain), our SDP solver
/// alone, against the reference's frequency-domain h, to 1e-5 relative.
inline void check_bounded_real_rows(const std::string& name) {
  namespace cert = certificate;
  const auto inst = load_reference_instance(name);
  const auto ref = load_reference(name);
  const auto lt = cert::LightTouchProblem::from(inst);
  int compared = 0;
  for (const auto& row : ref["rows"]) {
    const double rho = row["rho"].get<double>();
    const auto gain = cert::bounded_real_gain(lt, rho);
    EXPECT_NEAR(gain.h, row["h"].get<double>(), 1e-5 * row["h"].get<double>())
        << name << " rho " << rho << ", SDP status " << to_string(gain.status);
    ++compared;
  }
  EXPECT_GE(compared, 2);
}

}  // namespace coevo::test
