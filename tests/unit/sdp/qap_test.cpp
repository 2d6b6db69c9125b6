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
#include "qap_check.hpp"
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
  ASSERT_EQ(g.num_variables(), q5.num_variables());  // n^3 + 2n + 1 = 136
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

// Generated instances of qap6's size (n = 6, m = 229, block 37) at the default settings, against
// the facially reduced problem (qap_relaxation_reduced: well posed, same optimal value; coevo ends
// it optimal in double and CSDP, when installed, agrees to 1e-7). The full relaxation has no
// strictly feasible Y and ends AlmostSolved at the defaults, 5e-7 .. 1.7e-5 off the reference
// (docs/sdp.md, "QAP above qap5"; the gap of an ill-posed problem does not bound the error of its
// value): asserted are the checked pair, the bound on the QAP minimum, and for an optimal answer
// SDPLIB's test band (1e-6) around the reference. Seed 3 also runs with a larger endgame budget,
// where it ends optimal (3 s); qap_slow_test.cpp runs every seed so (label slow, ~30 s).
// Since facial reduction (Settings::facial_reduction = Auto, the default) every seed ends optimal
// within SDPLIB's band (facial_reduction_test.cpp asserts 1e-7 on the same instances).
TEST(SdpQap, GeneratedInstancesOfQap6SizeAgainstTheReducedProblem) {
  for (unsigned seed : {1u, 2u, 3u}) EXPECT_EQ(coevo::test::qap_check_instance(6, seed, false), Status::Solved);
  EXPECT_EQ(coevo::test::qap_check_instance(6, 3, true), Status::Solved);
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
  off.facial_reduction = coevo::sdp::FacialReduction::Off;  // (which answers it optimal first)
  const auto r0 = coevo::sdp::solve(p, off);
  ASSERT_EQ(r0.status, Status::AlmostSolved) << r0.message;  // the instance this test is about
  Settings capped;
  capped.facial_reduction = coevo::sdp::FacialReduction::Off;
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

// A binary128 endgame that stops short of the tolerances returns its last pair when the
// independent check finds it better than the double run's (the best checked iterate over all runs):
// qap6 size, seed 2, facial reduction off, a cap of 100 x the double runs' work and at most 12
// iterations: the double run ends at a relative gap of ~1e-6, the endgame at ~5e-8 when its
// iteration limit stops it. (Until session 13 the cap alone stopped it, at 17 iterations and
// 1.7e-8; since the endgame goes on past its cap while its checked merit progresses, that
// configuration ends optimal after 21: SdpQapSlow.GeneratedInstancesOfQap6SizeEnd...Budget.)
TEST(SdpQap, CappedEndgameReturnsItsLastPairWhenTheCheckFindsItBetter) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(6, 2, A, B);
  const Problem p = coevo::test::qap_relaxation(A, B);
  const double ref = coevo::sdp::solve(coevo::test::qap_relaxation_reduced(p, 6)).info.dual_objective;
  Settings off;
  off.extended_endgame = false;
  off.facial_reduction = coevo::sdp::FacialReduction::Off;
  const auto r0 = coevo::sdp::solve(p, off);
  ASSERT_EQ(r0.status, Status::AlmostSolved) << r0.message;  // the instance this test is about
  Settings capped;
  capped.facial_reduction = coevo::sdp::FacialReduction::Off;
  capped.extended_endgame_cost = 100.0;
  capped.extended_endgame_max_iter = 12;
  const auto r1 = coevo::sdp::solve(p, capped);
  ASSERT_EQ(r1.status, Status::AlmostSolved) << r1.message;
  EXPECT_NE(r1.message.find("binary128 endgame, its last pair"), std::string::npos) << r1.message;
  EXPECT_NE(r1.message.find("iteration limit 12"), std::string::npos) << r1.message;
  // the claimed numbers are the check's, and the pair is better than the double run's by the check
  const auto c0 = coevo::sdp::check_solution(p, r0.x, r0.Y, &r0.X);
  const auto c1 = coevo::sdp::check_solution(p, r1.x, r1.Y, &r1.X);
  EXPECT_EQ(r1.info.rel_gap, c1.rel_gap);
  EXPECT_EQ(r1.info.dual_objective, c1.dual_objective);
  EXPECT_LT(c1.rel_gap, 0.1 * c0.rel_gap);
  EXPECT_LE(c1.rel_gap, capped.reduced_factor * capped.eps_gap);
  EXPECT_LE(c1.dual_equation_residual, capped.eps_feas);
  EXPECT_GE(c1.min_lambda_Y, 0.0);
  // and closer to the facially reduced problem's value (an independent reference)
  EXPECT_LT(std::abs(c1.dual_objective - ref), std::abs(c0.dual_objective - ref));
  EXPECT_GT(r1.info.iterations, r0.info.iterations);
}

}  // namespace
