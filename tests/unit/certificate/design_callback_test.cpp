// DesignSettings::callback (coevo/certificate/methods.hpp): called once per test with increasing
// counts; returning false after k tests stops the exact and reduced designs and the frontier after
// exactly k tests with Status::Interrupted, keeping only points certified before the stop.
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/methods.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "instances.hpp"

namespace {

namespace cert = coevo::certificate;
using coevo::Status;

/// Settings whose callback records what it sees and returns false at the k-th call.
struct Recorder {
  std::vector<cert::DesignInfo> seen;
  int stop_at = 0;
  cert::DesignSettings settings(cert::DesignSettings s = {}) {
    s.callback = [this](const cert::DesignInfo& info) {
      seen.push_back(info);
      return static_cast<int>(seen.size()) < stop_at;
    };
    return s;
  }
};

void expect_counts(const std::vector<cert::DesignInfo>& seen, const std::string& method) {
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].tests, static_cast<int>(k) + 1);
    EXPECT_EQ(seen[k].method, method);
    if (k > 0) {
      EXPECT_GE(seen[k].elapsed_s, seen[k - 1].elapsed_s);
    }
  }
}

/// A small market on which the reduced condition certifies a design (as in reduced_test.cpp,
/// the first generator seed from 11 that works).
coevo::dynamics::MarketInstance reduced_market() {
  const auto reg = cert::builtin_methods();
  for (std::uint64_t seed = 11; seed < 80; ++seed) {
    auto inst = coevo::test::tiny_market(seed, 24, 2, 4);
    if (cert::design(*reg.find("reduced"), inst).found) return inst;
  }
  ADD_FAILURE() << "no generator seed in [11, 80) gives a market the reduced condition certifies";
  return coevo::test::tiny_market(11, 24, 2, 4);
}

TEST(DesignCallback, StopsTheGridScanAfterKTests) {
  const auto inst = reduced_market();
  const auto reg = cert::builtin_methods();
  for (const char* name : {"exact", "reduced"}) {
    const auto* m = reg.find(name);
    ASSERT_NE(m, nullptr);
    // from rho = 0.01, not from the spectral radius: many uncertified tests come first
    cert::DesignSettings base;
    base.start_at_spectral_radius = false;
    const auto full = cert::design(*m, inst, base);
    ASSERT_TRUE(full.found) << name << ": " << full.message;
    ASSERT_GT(full.evaluations, 5) << name;
    EXPECT_EQ(full.status == Status::Interrupted, false);

    Recorder rec;
    rec.stop_at = 4;
    const auto d = cert::design(*m, inst, rec.settings(base));
    EXPECT_EQ(d.status, Status::Interrupted) << name;
    EXPECT_EQ(d.evaluations, 4) << name;
    ASSERT_EQ(rec.seen.size(), 4u) << name;
    EXPECT_FALSE(d.found) << name;  // the first 4 rhos lie below the spectral radius
    EXPECT_FALSE(d.verified) << name;
    EXPECT_EQ(d.omega, 0.0) << name;
    EXPECT_NE(d.message.find("after 4 tests"), std::string::npos) << d.message;
    expect_counts(rec.seen, name);
    EXPECT_NEAR(rec.seen[3].rho, 0.04, 1e-12);

    // stopped at the test that certifies: the point is kept (it was verified), status Interrupted
    Recorder last;
    last.stop_at = full.evaluations;
    const auto at_end = cert::design(*m, inst, last.settings(base));
    EXPECT_EQ(at_end.status, Status::Interrupted) << name;
    EXPECT_TRUE(at_end.found && at_end.verified) << name;
    EXPECT_EQ(at_end.rho, full.rho) << name;
    EXPECT_EQ(at_end.omega, full.omega) << name;
    EXPECT_TRUE(last.seen.back().verified);
    EXPECT_EQ(last.seen.back().omega, full.omega);
  }
}

TEST(DesignCallback, StopsAGivenRhoDesignAndTheGeneralData) {
  const auto inst = coevo::test::tiny_market(5, 10, 2, 2);
  const auto lt = cert::LightTouchProblem::from(inst);
  const auto reg = cert::builtin_methods();
  Recorder rec;
  rec.stop_at = 1;
  const auto d = cert::design(*reg.find("exact"), lt, rec.settings(), 0.99);
  ASSERT_EQ(rec.seen.size(), 1u);
  EXPECT_EQ(d.status, Status::Interrupted);
  EXPECT_EQ(rec.seen[0].rho, 0.99);
  EXPECT_EQ(d.found, rec.seen[0].verified && rec.seen[0].omega > 0);
  // a callback that always continues changes nothing
  Recorder go;
  go.stop_at = 1000;
  const auto a = cert::design(*reg.find("exact"), lt, go.settings());
  const auto b = cert::design(*reg.find("exact"), lt);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.rho, b.rho);
  EXPECT_EQ(static_cast<int>(go.seen.size()), b.evaluations);
  expect_counts(go.seen, "exact");
}

TEST(DesignCallback, StopsTheFrontierAfterKTests) {
  const auto inst = reduced_market();
  const auto reg = cert::builtin_methods();
  const std::vector<double> rhos{0.8, 0.85, 0.9, 0.95, 0.97, 1.0};
  for (const char* name : {"exact", "reduced"}) {
    const auto* m = reg.find(name);
    const auto full = cert::frontier(*m, inst, rhos);
    Recorder rec;
    rec.stop_at = 3;
    const auto f = cert::frontier(*m, inst, rhos, rec.settings());
    ASSERT_EQ(f.size(), rhos.size());
    ASSERT_EQ(rec.seen.size(), 3u) << name;
    expect_counts(rec.seen, name);
    for (std::size_t k = 0; k < rhos.size(); ++k) {
      EXPECT_EQ(f[k].rho, rhos[k]);
      if (k < 3) {
        EXPECT_EQ(f[k].omega, full[k].omega) << name << " " << k;
        EXPECT_EQ(f[k].verified, full[k].verified);
        EXPECT_EQ(rec.seen[k].rho, rhos[k]);
      } else {
        EXPECT_EQ(f[k].status, Status::Interrupted);
        EXPECT_FALSE(f[k].verified);
        EXPECT_EQ(f[k].omega, 0.0);
      }
    }
  }
}

TEST(DesignCallback, VerboseWritesOneLinePerTest) {
  const auto inst = coevo::test::tiny_market(5, 10, 2, 2);
  const auto reg = cert::builtin_methods();
  std::ostringstream os;
  cert::DesignSettings s;
  s.verbose = true;
  s.log = &os;
  const auto d = cert::design(*reg.find("exact"), inst, s);
  int lines = 0;
  for (char c : os.str()) lines += c == '\n';
  EXPECT_EQ(lines, d.evaluations);
  EXPECT_NE(os.str().find("design exact: test 1 rho = "), std::string::npos) << os.str();
}

}  // namespace
