// SDPLIB's QAP family above qap5 (issue 17 item 4): the relaxation rebuilt by qap_relaxation.hpp,
// checked against qap5's file, solved on generated instances of qap6 size and compared with the
// brute-force QAP minimum (a bound the relaxation must respect) and with CSDP when it is installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>

#include "coevo/core/errors.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"
#include "qap_relaxation.hpp"
#include "shared_data.hpp"

namespace {

using coevo::Status;
using coevo::sdp::Problem;
using coevo::sdp::Settings;

// Every entry of the problem, duplicates summed and zeros dropped: (matrix, block, row, col) -> value.
std::map<std::tuple<std::size_t, coevo::Index, coevo::Index, coevo::Index>, double> entries(const Problem& p) {
  std::map<std::tuple<std::size_t, coevo::Index, coevo::Index, coevo::Index>, double> out;
  for (std::size_t i = 0; i < p.F.size(); ++i)
    for (const auto& e : p.F[i]) out[{i, e.block, std::min(e.row, e.col), std::max(e.row, e.col)}] += e.value;
  std::erase_if(out, [](const auto& kv) { return kv.second == 0.0; });
  return out;
}

// CSDP's two objective values on p (its primal max <F_0, Y> is (D) here), or nothing when csdp is
// not on the PATH or printed no values.
std::optional<std::pair<double, double>> csdp_objectives(const Problem& p, const std::string& tag) {
  if (std::system("command -v csdp >/dev/null 2>&1") != 0) return std::nullopt;
  const auto dir = std::filesystem::temp_directory_path();
  const auto in = dir / ("coevo_qap_" + tag + ".dat-s"), sol = dir / ("coevo_qap_" + tag + ".sol"),
             log = dir / ("coevo_qap_" + tag + ".log");
  coevo::sdp::write_sdpa(p, in);
  const std::string cmd = "OMP_NUM_THREADS=1 csdp '" + in.string() + "' '" + sol.string() + "' > '" + log.string() + "' 2>&1";
  [[maybe_unused]] const int rc = std::system(cmd.c_str());
  std::ifstream f(log);
  std::string line;
  std::optional<double> pobj, dobj;
  while (std::getline(f, line)) {
    double v = 0.0;
    if (std::sscanf(line.c_str(), "Primal objective value: %lf", &v) == 1) pobj = v;
    if (std::sscanf(line.c_str(), "Dual objective value: %lf", &v) == 1) dobj = v;
  }
  std::filesystem::remove(in);
  std::filesystem::remove(sol);
  std::filesystem::remove(log);
  if (!pobj || !dobj) return std::nullopt;
  return std::make_pair(*pobj, *dobj);
}

// A and B from qap5's F_0 = -(A kron B) (up to a scalar moved between them): B the 5 x 5 block of
// largest norm, A_aa' = <block aa', B> / <B, B>.
void recover_flow_and_distance(const Problem& p, int n, coevo::Mat& A, coevo::Mat& B) {
  coevo::Mat L = coevo::Mat::Zero(n * n, n * n);
  for (const auto& e : p.F[0]) L(e.row - 1, e.col - 1) = L(e.col - 1, e.row - 1) = -e.value;
  double best = -1.0;
  for (int a = 0; a < n; ++a)
    for (int a2 = 0; a2 < n; ++a2)
      if (L.block(a * n, a2 * n, n, n).squaredNorm() > best) {
        best = L.block(a * n, a2 * n, n, n).squaredNorm();
        B = L.block(a * n, a2 * n, n, n);
      }
  A.resize(n, n);
  for (int a = 0; a < n; ++a)
    for (int a2 = 0; a2 < n; ++a2) A(a, a2) = L.block(a * n, a2 * n, n, n).cwiseProduct(B).sum() / best;
}

TEST(SdpQap, GeneratorRebuildsSdplibQap5) {
  COEVO_REQUIRE_SHARED("sdplib/qap5.dat-s");
  const Problem q5 = coevo::sdp::read_sdpa(coevo::test::shared_path("sdplib/qap5.dat-s"));
  ASSERT_EQ(q5.blocks.size(), 1u);
  ASSERT_EQ(q5.blocks[0].size, 26);
  coevo::Mat A, B;
  recover_flow_and_distance(q5, 5, A, B);
  const Problem g = coevo::test::qap_relaxation(A, B);
  ASSERT_EQ(g.num_variables(), q5.num_variables());  // n^3 + n + 1 = 136
  EXPECT_EQ(g.c, q5.c);
  const auto eg = entries(g), eq = entries(q5);
  ASSERT_EQ(eg.size(), eq.size());
  for (const auto& [key, v] : eq) {
    const auto it = eg.find(key);
    ASSERT_NE(it, eg.end()) << "matrix " << std::get<0>(key) << " entry (" << std::get<2>(key) << ", " << std::get<3>(key) << ")";
    EXPECT_NEAR(it->second, v, 1e-12 * std::max(1.0, std::abs(v))) << "matrix " << std::get<0>(key);
  }
  // qap5's relaxation is tight: its value is minus the brute-force QAP minimum of the recovered data.
  const double qap_min = coevo::test::qap_minimum(A, B);
  const auto r = coevo::sdp::solve(g, Settings{});
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_NEAR(-r.info.dual_objective, qap_min, 1e-7 * qap_min);
  EXPECT_NEAR(-r.info.primal_objective, qap_min, 1e-7 * qap_min);
}

// Generated instances of qap6's size (n = 6, m = 229, block 37). The relaxation has no strictly
// feasible Y, and with the default settings the double run stalls at a gap of 1e-7 .. 6e-7 (the
// Schur solve cannot keep the dual residual, which x'rd with a large x turns into the gap); the
// binary128 endgame needs more iterations than its default budget, and the answer is AlmostSolved
// with a checked pair. The reference value is that of the facially reduced problem
// (qap_relaxation_reduced, well posed): coevo ends it optimal in double and CSDP, when installed,
// agrees to 1e-7. Measured (2026-12-23): on the full problem the AlmostSolved values are 5e-7 ..
// 1.7e-5 off it (an ill-posed problem: the gap does not bound the error), CSDP's "Success" values
// 6e-6 .. 1.2e-5; with the endgame budget (extended_endgame_cost = 100, extended_endgame_max_iter
// = 60) seeds 2 and 3 end optimal (6e-8 and 1.4e-7 off, 14 s and 3 s), seed 1 stalls in binary128.
// Asserted: every answer is optimal or AlmostSolved with a pair that checks out from the data; an
// optimal one is within SDPLIB's test band (1e-6 relative) of the reference; at least two seeds
// end optimal with the budget; the reference respects the brute-force QAP minimum.
TEST(SdpQap, GeneratedInstancesOfQap6SizeEndOptimalWithTheEndgameBudget) {
  int optimal_with_budget = 0;
  for (unsigned seed : {1u, 2u, 3u}) {
    coevo::Mat A, B;
    coevo::test::qap_random_instance(6, seed, A, B);
    const Problem p = coevo::test::qap_relaxation(A, B);
    ASSERT_EQ(p.num_variables(), 229);
    const std::string what = "n = 6, seed " + std::to_string(seed);
    const double qap_min = coevo::test::qap_minimum(A, B);
    // the reference value: the facially reduced problem, solved by coevo and by CSDP
    const Problem reduced = coevo::test::qap_relaxation_reduced(p, 6);
    const auto rr = coevo::sdp::solve(reduced, Settings{});
    ASSERT_EQ(rr.status, Status::Solved) << what << " (reduced): " << rr.message;
    const double ref = rr.info.dual_objective;
    const auto csdp_reduced = csdp_objectives(reduced, std::to_string(seed) + "r");
    if (csdp_reduced) {
      EXPECT_NEAR(csdp_reduced->first, ref, 1e-7 * std::abs(ref)) << what << ": CSDP on the reduced problem";
      EXPECT_NEAR(csdp_reduced->second, ref, 1e-7 * std::abs(ref)) << what << ": CSDP on the reduced problem";
    }
    const auto csdp = csdp_objectives(p, std::to_string(seed));
    for (bool budget : {false, true}) {
      Settings st;
      if (budget) {
        st.extended_endgame_cost = 100.0;
        st.extended_endgame_max_iter = 60;
      }
      const auto r = coevo::sdp::solve(p, st);
      std::cout << std::setprecision(10) << "[ info ] QAP " << what << (budget ? " (endgame budget)" : " (defaults)")
                << ": " << coevo::to_string(r.status) << ", " << r.info.iterations << " iterations, "
                << r.info.solve_time_s << " s, <F_0,Y> = " << r.info.dual_objective << ", c'x = "
                << r.info.primal_objective << "; reduced problem " << ref << "; QAP minimum " << qap_min;
      if (csdp) std::cout << "; CSDP on the full problem " << csdp->first << " / " << csdp->second;
      if (csdp_reduced) std::cout << ", on the reduced one " << csdp_reduced->first << " / " << csdp_reduced->second;
      std::cout << "\n";
      ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved) << what << ": " << r.message;
      const double tol = r.status == Status::Solved ? 1e-8 : 1e-6;
      const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
      EXPECT_LE(c.rel_gap, tol) << what;
      EXPECT_LE(c.dual_equation_residual, tol) << what;
      EXPECT_LE(c.slack_residual, tol) << what;
      EXPECT_LE(c.primal_cone_violation, tol) << what;
      EXPECT_GE(c.min_lambda_Y, -1e-12) << what;
      // A relaxation: its value bounds the QAP minimum from below.
      EXPECT_LE(-ref, qap_min * (1.0 + 1e-9)) << what;
      if (budget && r.status == Status::Solved) ++optimal_with_budget;
      if (r.status == Status::Solved) {
        EXPECT_NEAR(r.info.dual_objective, ref, 1e-6 * std::abs(ref)) << what;
        EXPECT_NEAR(r.info.primal_objective, ref, 1e-6 * std::abs(ref)) << what;
      }
    }
  }
  EXPECT_GE(optimal_with_budget, 2);
}

// The cost cap of the binary128 endgame (Settings::extended_endgame_cost): with a cap far below one
// binary128 iteration the endgame stops at once, the double answer is returned unchanged and the
// message names the cap.
TEST(SdpQap, EndgameCostCapReturnsTheDoubleAnswer) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(6, 1, A, B);
  const Problem p = coevo::test::qap_relaxation(A, B);
  Settings off;
  off.extended_endgame = false;
  const auto r0 = coevo::sdp::solve(p, off);
  ASSERT_EQ(r0.status, Status::AlmostSolved) << r0.message;  // the instance this test is about
  Settings capped;
  capped.extended_endgame_cost = 1e-9;
  const auto r1 = coevo::sdp::solve(p, capped);
  EXPECT_EQ(r1.status, Status::AlmostSolved) << r1.message;
  EXPECT_EQ(r1.x, r0.x);
  EXPECT_EQ(r1.info.primal_objective, r0.info.primal_objective);
  EXPECT_NE(r1.message.find("cost cap"), std::string::npos) << r1.message;
  EXPECT_LE(r1.info.iterations, r0.info.iterations + 1) << r1.message;
  Settings bad;
  bad.extended_endgame_cost = 0.0;
  EXPECT_THROW(coevo::sdp::solve(p, bad), coevo::invalid_input);
  bad = Settings{};
  bad.extended_endgame_max_iter = 0;
  EXPECT_THROW(coevo::sdp::solve(p, bad), coevo::invalid_input);
}

}  // namespace
