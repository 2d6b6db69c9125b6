// The matrix gain of eq:control_opt (coevo/gain/matrix.hpp): on random small instances the
// returned K is feasible (signs, ||K_i|| <= C, the rigorous certificate, an independent SDP solve
// of eq:LMI at K with X checked by eigenvalues and Cholesky, csdp on the exported SDPA file), no
// farther from Kbar than the scalar design, and the simulated co-evolution at K converges at an
// observed rate <= rho.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "coevo/gain/gain.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "gain_fixtures.hpp"

using namespace coevo;

namespace {

problem::Problem hard_problem(Index n, Index m, const std::vector<Index>& sizes, unsigned seed, bool sym, double rho) {
  for (unsigned sd = seed; sd < seed + 2000; sd += 100)
    for (double scale = 1.0; scale < 1e4; scale *= 3.0) {
      auto pb = test::gain_problem(n, m, sizes, sd, sym, 0.7, scale);
      gain::GainModel g(pb);
      if (!(g.eta(g.Kbar()) > 0.0)) break;
      gain::PerAgentCertifier c(g, rho);
      if (c.ratio(Vec::Ones(g.N())) > 2.0) return pb;
    }
  ADD_FAILURE() << "no hard instance";
  return test::gain_problem(n, m, sizes, seed, sym);
}

double norm2(const Mat& M) {
  Eigen::JacobiSVD<Mat> svd(M);
  return svd.singularValues()(0);
}

bool have_csdp() { return std::system("command -v csdp > /dev/null 2>&1") == 0; }

}  // namespace

TEST(MatrixGain, RandomInstancesAreFeasibleAndNoWorseThanTheScalarDesign) {
  const double rho = 0.85;
  int strictly_better = 0;
  for (bool sym : {true, false})
    for (unsigned seed : {31U, 32U, 33U}) {
      const auto pb = hard_problem(5, 2, {2, 1, 2}, seed, sym, rho);
      const gain::GainModel g(pb);
      for (auto mode : {gain::ThetaMode::Exact, gain::ThetaMode::PaperBound}) {
        gain::MatrixSettings s;
        s.theta = mode;
        const auto r = gain::design_matrix(g, rho, s);
        SCOPED_TRACE(r.message);
        ASSERT_EQ(r.status, Status::Solved);
        ASSERT_TRUE(r.certificate.certified);
        EXPECT_LE(r.distance, r.distance_scalar * (1 + 1e-12));
        if (r.distance < r.distance_scalar * (1 - 1e-3)) ++strictly_better;
        for (Index b = 0; b < g.p(); ++b)
          for (Index a = 0; a < g.m(); ++a) EXPECT_GE(r.K(a, b) * (g.Kbar()(a, b) >= 0 ? 1.0 : -1.0), 0.0);
        for (Index i = 0; i < g.N(); ++i) EXPECT_LE(norm2(r.K.middleCols(g.offset(i), g.size(i))), r.C);
        // independent: exact constants recomputed, the certificate's ratio, the SDP, the loop
        gain::CertifySettings cs;
        cs.theta = mode;
        const auto c = gain::certify_gain(g, r.K, rho, cs);
        EXPECT_TRUE(c.certified) << c.message;
        EXPECT_LE(c.ratio, 1.0);
        // eq:control_opt as printed at the returned K, solved by the in-house SDP and, where it is
        // installed, by csdp on the same SDP (each of the 12 instances, not one)
        gain::VerifySettings vs;
        vs.csdp = have_csdp();
        const auto v = gain::verify_gain(g, r.K, rho, r.certificate, vs);
        EXPECT_TRUE(v.sdp_verified) << v.message;
        if (vs.csdp) {
          EXPECT_TRUE(v.csdp_run) << v.message;
          EXPECT_TRUE(v.csdp_verified) << v.csdp_message;
        }
        EXPECT_LT(v.mi_lambda_max, 0.0) << v.message;
        EXPECT_GT(v.X_lambda_min, 0.0);
        EXPECT_TRUE(v.X_cholesky);
        if (r.certificate.X.size() > 0) {
          EXPECT_TRUE(v.kyp_check) << v.message;
        }
        EXPECT_TRUE(v.converged) << v.message;
        EXPECT_FALSE(v.state_constraint_active);
        EXPECT_LE(v.observed_rate, rho) << v.message;
        EXPECT_TRUE(v.bound_holds) << v.message;
      }
    }
  EXPECT_GE(strictly_better, 6) << "the matrix design should beat the scalar design on most instances";
}

TEST(MatrixGain, ExportedSdpaIsSolvedByCsdp) {
  if (!have_csdp()) GTEST_SKIP() << "csdp is not installed (apt-get install coinor-csdp): the independent solver is absent";
  const double rho = 0.85;
  const auto pb = hard_problem(5, 2, {2, 2}, 41, true, rho);
  const gain::GainModel g(pb);
  const auto r = gain::design_matrix(g, rho);
  ASSERT_TRUE(r.certificate.certified) << r.message;
  const auto dir = std::filesystem::temp_directory_path() / ("coevo_gain_sdpa_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  gain::VerifySettings vs;
  vs.sdpa_path = (dir / "matrix_gain.dat-s").string();
  vs.csdp = true;
  vs.simulate = false;
  const auto v = gain::verify_gain(g, r.K, rho, r.certificate, vs);
  EXPECT_TRUE(v.sdp_verified) << v.message;
  EXPECT_TRUE(v.csdp_run) << v.message;
  EXPECT_TRUE(v.csdp_verified) << v.message;
  // the file itself: it parses back, and csdp solves it (exit code 0: "Success: SDP solved")
  ASSERT_TRUE(std::filesystem::exists(vs.sdpa_path));
  const auto P = sdp::read_sdpa(vs.sdpa_path);
  EXPECT_GT(P.num_variables(), 0);
  const std::string cmd = "csdp '" + vs.sdpa_path + "' '" + (dir / "sol.txt").string() + "' > '" + (dir / "log.txt").string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream log(dir / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Success"), std::string::npos) << text;
  std::filesystem::remove_all(dir);
}

// issue 20's "checked by an independent SDP solve with coevo-sdp": the SDP of eq:LMI at the
// returned K, exported as SDPA, solved by the coevo-sdp tool (a separate process reading the file:
// exit 0, "optimal"); with csdp present, both report the same primal objective (1e-6 relative).
TEST(MatrixGain, ExportedSdpaIsSolvedByTheCoevoSdpTool) {
#ifndef COEVO_SDP_TOOL
  GTEST_SKIP() << "built without the examples (COEVO_BUILD_EXAMPLES=OFF): no coevo-sdp tool";
#else
  const double rho = 0.85;
  const auto pb = hard_problem(5, 2, {2, 2}, 41, true, rho);
  const gain::GainModel g(pb);
  const auto r = gain::design_matrix(g, rho);
  ASSERT_TRUE(r.certificate.certified) << r.message;
  const auto dir = std::filesystem::temp_directory_path() / ("coevo_gain_sdp_tool_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  gain::VerifySettings vs;
  vs.sdpa_path = (dir / "matrix_gain.dat-s").string();
  vs.simulate = false;
  const auto v = gain::verify_gain(g, r.K, rho, r.certificate, vs);
  ASSERT_TRUE(v.sdp_verified) << v.message;
  const std::string out = (dir / "coevo_sdp.json").string();
  const std::string cmd = std::string("'") + COEVO_SDP_TOOL + "' '" + vs.sdpa_path + "' --json > '" + out + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"optimal\""), std::string::npos) << text;
  if (have_csdp()) {
    const std::string c2 = "csdp '" + vs.sdpa_path + "' '" + (dir / "sol.txt").string() + "' > '" + (dir / "log.txt").string() + "' 2>&1";
    ASSERT_EQ(std::system(c2.c_str()), 0);
    std::ifstream log(dir / "log.txt");
    const std::string lt((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    const auto pc = lt.find("Primal objective value:");
    const auto pj = text.find("\"primal_objective\":");
    ASSERT_NE(pc, std::string::npos) << lt;
    ASSERT_NE(pj, std::string::npos) << text;
    const double obj_csdp = std::strtod(lt.c_str() + pc + 23, nullptr);
    const double obj_tool = std::strtod(text.c_str() + pj + 19, nullptr);
    EXPECT_NEAR(obj_tool, obj_csdp, 1e-6 * std::max(1.0, std::abs(obj_csdp))) << text << "\n" << lt;
  }
  std::filesystem::remove_all(dir);
#endif
}

TEST(MatrixGain, NormBoundBelowTheNominalIsHonoured) {
  const double rho = 0.85;
  const auto pb = hard_problem(5, 2, {2, 1}, 51, true, rho);
  const gain::GainModel g(pb);
  gain::MatrixSettings s;
  s.C = 0.2;
  const auto r = gain::design_matrix(g, rho, s);
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  for (Index i = 0; i < g.N(); ++i) EXPECT_LE(norm2(r.K.middleCols(g.offset(i), g.size(i))), 0.2);
  EXPECT_TRUE(gain::certify_gain(g, r.K, rho).certified);
  gain::MatrixSettings bad;
  bad.C = -1;
  EXPECT_THROW((void)gain::design_matrix(g, rho, bad), invalid_input);
  EXPECT_THROW((void)gain::design_matrix(g, 0.0), invalid_input);
}
