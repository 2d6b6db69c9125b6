// SDPLIB's QAP family above qap5 (issue 17 item 4): the relaxation rebuilt by qap_relaxation.hpp,
// checked against qap5's file, solved on generated instances of qap6 size and compared with the
// brute-force QAP minimum (a bound the relaxation must respect) and with CSDP when it is installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// Generated instances of qap6's size (n = 6, m = 229, block 37). With the default settings the
// double run stalls at a gap of 1e-7 .. 6e-7 (the relaxation has no strictly feasible Y: the
// Schur solve cannot keep the dual residual, which x'rd turns into the gap) and the binary128
// endgame needs ~7-20 iterations, more than its default cost cap; the answer is then AlmostSolved with
// a checked pair. Given the budget (extended_endgame_cost, extended_endgame_max_iter), every seed
// ends optimal at 1e-8 with a pair that checks out from the data.
TEST(SdpQap, GeneratedInstancesOfQap6SizeEndOptimalWithTheEndgameBudget) {
  for (unsigned seed : {1u, 2u, 3u}) {
    coevo::Mat A, B;
    coevo::test::qap_random_instance(6, seed, A, B);
    const Problem p = coevo::test::qap_relaxation(A, B);
    ASSERT_EQ(p.num_variables(), 229);
    const std::string what = "n = 6, seed " + std::to_string(seed);
    const double qap_min = coevo::test::qap_minimum(A, B);
    const auto csdp = csdp_objectives(p, std::to_string(seed));
    for (bool budget : {false, true}) {
      Settings st;
      if (budget) {
        st.extended_endgame_cost = 100.0;
        st.extended_endgame_max_iter = 60;
      }
      const auto r = coevo::sdp::solve(p, st);
      std::cout << "[ info ] QAP " << what << (budget ? " (endgame budget)" : " (defaults)") << ": "
                << coevo::to_string(r.status) << ", " << r.info.iterations << " iterations, " << r.info.solve_time_s
                << " s, <F_0,Y> = " << r.info.dual_objective << ", c'x = " << r.info.primal_objective
                << "; QAP minimum " << qap_min;
      if (csdp) std::cout << "; CSDP " << csdp->first << " / " << csdp->second;
      std::cout << "\n";
      ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved) << what << ": " << r.message;
      if (budget) {
        EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
      }
      const double tol = r.status == Status::Solved ? 1e-8 : 1e-6;
      const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
      EXPECT_LE(c.rel_gap, tol) << what;
      EXPECT_LE(c.dual_equation_residual, tol) << what;
      EXPECT_LE(c.slack_residual, tol) << what;
      EXPECT_LE(c.primal_cone_violation, tol) << what;
      EXPECT_GE(c.min_lambda_Y, -1e-12) << what;
      // A relaxation: its value bounds the QAP minimum from below (up to the checked gap).
      EXPECT_LE(-r.info.dual_objective, qap_min * (1.0 + tol)) << what;
      if (csdp) {
        // CSDP's value is known to within its own pair's spread; agreement at 1e-6 beyond that.
        const double ref = 0.5 * (csdp->first + csdp->second);
        const double band = 1e-6 * std::max(1.0, std::abs(ref)) + 0.5 * std::abs(csdp->first - csdp->second);
        EXPECT_NEAR(r.info.dual_objective, ref, band) << what << " against CSDP";
        EXPECT_NEAR(r.info.primal_objective, ref, band) << what << " against CSDP";
      }
    }
  }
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
