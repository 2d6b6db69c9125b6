// The pre-stabilizing feedback H (coevo/gain/prestabilize.hpp) and the problem's optional H.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "coevo/gain/gain.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/light_touch.hpp"
#include "gain_fixtures.hpp"

using namespace coevo;

namespace {
double sr(const Mat& A) {
  Eigen::EigenSolver<Mat> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}
}  // namespace

TEST(Prestabilize, NonSchurABecomesCertifiableWithH) {
  for (bool sym : {true, false}) {
    auto pb = test::gain_problem(6, 2, {2, 2}, 21, sym, /*sr=*/1.3);
    const auto props = pb.validate();
    EXPECT_FALSE(props.schur);
    EXPECT_THROW((void)problem::to_light_touch(pb), invalid_input);
    const auto s = gain::prestabilize(pb.A, pb.B, {.target_radius = 0.6});
    ASSERT_EQ(s.status, Status::Solved) << s.message;
    EXPECT_NEAR(s.spectral_radius_before, 1.3, 1e-9);
    // independent: eigenvalues of A + B H recomputed here
    EXPECT_LT(sr(Mat(pb.A) + Mat(pb.B) * s.H), 0.6);
    pb.H = s.H;
    const auto p2 = pb.validate();
    EXPECT_TRUE(p2.schur) << p2.message;
    EXPECT_NEAR(p2.spectral_radius, s.spectral_radius_after, 1e-8);
    // the light-touch certificate now applies to A + B H: certified at some rho < 1 and omega > 0
    const gain::GainModel g(pb);
    EXPECT_LT((Mat(g.A()) - (Mat(pb.A) + Mat(pb.B) * s.H)).norm(), 1e-12);
    const double rho = 0.5 * (1.0 + p2.spectral_radius);
    const gain::PerAgentCertifier c(g, rho);
    const auto r = gain::design_max_min(c);
    EXPECT_EQ(r.status, Status::Solved) << r.message;
    EXPECT_GT(r.omega.minCoeff(), 0.0);
    EXPECT_TRUE(r.certificate.certified);
    // and the simulated loop with u = H x + K y converges
    gain::VerifySettings vs;
    vs.sdp = false;
    const auto v = gain::verify_gain(g, g.per_agent_gain(r.omega), rho, r.certificate, vs);
    EXPECT_TRUE(v.converged) << v.message;
    EXPECT_LE(v.observed_rate, rho) << v.message;
  }
}

TEST(Prestabilize, HRoundTripsThroughTheProblemFileAndIsValidated) {
  auto pb = test::gain_problem(4, 2, {2}, 3, true, 1.2);
  const auto s = gain::prestabilize(pb.A, pb.B);
  ASSERT_EQ(s.status, Status::Solved) << s.message;
  pb.H = s.H;
  const auto back = problem::parse_problem(problem::format_problem(pb), "<test>", ".");
  ASSERT_TRUE(back.H.has_value());
  EXPECT_EQ(*back.H, *pb.H);
  auto bad = pb;
  bad.H = Mat::Zero(3, 4);
  try {
    bad.check();
    ADD_FAILURE();
  } catch (const invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("H"), std::string::npos) << e.what();
  }
  bad.H = Mat::Constant(2, 4, std::nan(""));
  EXPECT_THROW(bad.check(), invalid_input);
  EXPECT_THROW((void)gain::prestabilize(pb.A, pb.B, {.target_radius = 1.5}), invalid_input);
}
