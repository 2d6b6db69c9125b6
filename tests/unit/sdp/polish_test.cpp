// The orthogonal NT polish (detail/polish.hpp; docs/sdp.md, "control: the orthogonal NT polish
// (session 14)"): its direction keeps the dual equations where the normal equations do not, it
// ends control-type LMIs of SDPLIB's control4..6 sizes optimal, and it leaves the old path alone
// where it cannot start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/polish.hpp"
#include "coevo/sdp/solver.hpp"
#include "control_generator.hpp"
#include "qap_relaxation.hpp"  // csdp_objectives

namespace {

using coevo::Status;
using coevo::sdp::Problem;
using coevo::sdp::Settings;
using coevo::test::control_type_lmi;

// The double run alone (no polish, no facial reduction, no extended-precision runs).
Settings double_run_only() {
  Settings st;
  st.orthogonal_polish = false;
  st.extended_endgame = false;
  st.facial_reduction = coevo::sdp::FacialReduction::Off;
  st.quad_precision_on_failure = false;
  st.hsd_on_failure = false;
  return st;
}

double max_abs_c(const Problem& p) { return p.c.cwiseAbs().maxCoeff(); }

void expect_passes_check(const Problem& p, const coevo::sdp::Result& r, double tol, const std::string& what) {
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(c.rel_gap, tol) << what;
  EXPECT_LE(c.dual_equation_residual, tol) << what;
  EXPECT_LE(c.slack_residual, tol) << what;
  EXPECT_LE(c.primal_cone_violation, tol) << what;
  EXPECT_LE(c.dual_cone_violation, tol) << what;
  EXPECT_GE(c.min_lambda_X, 0.0) << what;
  EXPECT_GE(c.min_lambda_Y, 0.0) << what;
}

// (a) At the near-optimal pair where the double run of a control-type LMI stops (control4's size),
// the QR direction's dual error <F_i, dY> - rd_i is at rounding level, the normal equations' (the
// Cholesky factor of M = B B', as the double run solves its Schur system) far above it.
TEST(SdpPolish, QrDirectionKeepsTheDualEquationsWhereTheNormalEquationsDoNot) {
  const Problem p = control_type_lmi(20, 1);
  const auto r = coevo::sdp::solve(p, double_run_only());
  ASSERT_TRUE(r.status == Status::AlmostSolved || r.status == Status::Solved) << r.message;
  const auto e = coevo::sdp::detail::nt_direction_dual_errors(p, r.x, r.Y, 0.1);
  const double scale = 1.0 + max_abs_c(p);
  std::cout << "[ info ] max|rd| " << e.rd << ", dual error of the QR direction " << e.qr << ", of the normal equations "
            << e.normal_equations << " (shift " << e.shift << ")\n";
  EXPECT_LE(e.qr / scale, 1e-12);
  EXPECT_GE(e.normal_equations, 1000.0 * e.qr);
}

// (b) Control-type LMIs that needed the binary128 endgame (control4's size, seed 4: 41 iterations,
// 3.1 s before) end optimal through the polish, their pair passing check_solution at 1e-8 and the
// value agreeing with the binary128 endgame's answer (the polish off) to 1e-7.
TEST(SdpPolish, ControlTypeLmiOfControl4SizeEndsOptimalAndAgreesWithTheEndgame) {
  const Problem p = control_type_lmi(20, 4);
  const auto r = coevo::sdp::solve(p, Settings{});
  std::cout << "[ info ] polish on: " << coevo::to_string(r.status) << ", " << r.info.iterations << " iterations: " << r.message
            << "\n";
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  expect_passes_check(p, r, 1e-8, "polish on");
  Settings off;
  off.orthogonal_polish = false;
  const auto r2 = coevo::sdp::solve(p, off);
  std::cout << "[ info ] polish off: " << coevo::to_string(r2.status) << ", " << r2.info.iterations << " iterations: " << r2.message
            << "\n";
  ASSERT_EQ(r2.status, Status::Solved) << r2.message;
  expect_passes_check(p, r2, 1e-8, "polish off (binary128 endgame)");
  const double v1 = p.c.dot(r.x), v2 = p.c.dot(r2.x);
  EXPECT_LE(std::abs(v1 - v2) / std::max(1.0, std::abs(v2)), 1e-7) << v1 << " vs " << v2;
}

// (b) control6's size (m = 496), where every route before ended reduced_accuracy (checked gap
// 1e-8 .. 1e-7): optimal through the polish, the value agreeing with CSDP's (read at test time;
// skipped without csdp) to 1e-7.
TEST(SdpPolish, ControlTypeLmiOfControl6SizeEndsOptimalAndAgreesWithCsdp) {
  const Problem p = control_type_lmi(30, 1);
  ASSERT_EQ(p.num_variables(), 496);
  const auto r = coevo::sdp::solve(p, Settings{});
  std::cout << "[ info ] " << coevo::to_string(r.status) << ", " << r.info.iterations << " iterations: " << r.message << "\n";
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_NE(r.message.find("orthogonal NT polish"), std::string::npos) << r.message;
  expect_passes_check(p, r, 1e-8, "control6 size");
  const auto csdp = coevo::test::csdp_objectives(p, "polish_c6");
  if (!csdp) GTEST_SKIP() << "csdp is not installed: the value was not compared";
  // CSDP's primal max <F_0, Y> is (D) here, its dual c'x is (P): compare c'x with its dual value.
  const double v = p.c.dot(r.x);
  EXPECT_LE(std::abs(v - csdp->second) / std::max(1.0, std::abs(v)), 1e-7) << v << " vs CSDP " << csdp->second;
  EXPECT_LE(std::abs(v - csdp->first) / std::max(1.0, std::abs(v)), 1e-7) << v << " vs CSDP " << csdp->first;
}

// (c) Where the polish cannot start it changes nothing: a pair that is not positive definite and
// the size cap are refused with a reason, and a solve under the cap is the solve without the polish.
TEST(SdpPolish, WhereItCannotStartTheOldPathIsUnchanged) {
  const Problem p = control_type_lmi(8, 2);
  Settings st;
  coevo::sdp::BlockMatrix Y0;
  for (const auto& b : p.blocks) Y0.blocks.push_back(coevo::Mat::Zero(b.size, b.kind == coevo::sdp::BlockKind::Dense ? b.size : 1));
  const coevo::Vec x0 = coevo::Vec::Zero(p.num_variables());
  const auto not_pd = coevo::sdp::detail::orthogonal_polish(p, x0, Y0, st, 0.0);
  EXPECT_FALSE(not_pd.started);
  EXPECT_FALSE(not_pd.accepted);
  EXPECT_NE(not_pd.why.find("not positive definite"), std::string::npos) << not_pd.why;
  st.orthogonal_polish_max_entries = 10.0;
  const auto capped = coevo::sdp::detail::orthogonal_polish(p, x0, Y0, st, 0.0);
  EXPECT_FALSE(capped.started);
  EXPECT_NE(capped.why.find("orthogonal_polish_max_entries"), std::string::npos) << capped.why;
  st.orthogonal_polish_max_entries = 2e7;
  st.orthogonal_polish_cost = 1e-3;
  const auto costly = coevo::sdp::detail::orthogonal_polish(p, x0, Y0, st, 1.0);
  EXPECT_FALSE(costly.started);
  EXPECT_NE(costly.why.find("orthogonal_polish_cost"), std::string::npos) << costly.why;

  // control4's size, seed 1, no extended-precision runs: the double run ends reduced_accuracy;
  // with the polish capped away the result is the one without the polish, bit for bit.
  const Problem q = control_type_lmi(20, 1);
  Settings a;
  a.extended_endgame = false;
  a.orthogonal_polish_max_entries = 1.0;
  Settings b = a;
  b.orthogonal_polish = false;
  const auto ra = coevo::sdp::solve(q, a), rb = coevo::sdp::solve(q, b);
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_EQ(ra.info.iterations, rb.info.iterations);
  EXPECT_EQ(ra.message, rb.message);
  ASSERT_EQ(ra.x.size(), rb.x.size());
  EXPECT_EQ((ra.x - rb.x).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(ra.message.find("polish"), std::string::npos) << ra.message;
}

// (d) Settings validation names the field and its value; solve() refuses them.
TEST(SdpPolish, SettingsValidation) {
  auto message = [](auto set) {
    Settings st;
    set(st);
    return st.validate().value_or("");
  };
  EXPECT_EQ(message([](Settings& s) { s.orthogonal_polish_max_iter = 0; }),
            "orthogonal_polish_max_iter must be >= 1, got 0");
  EXPECT_NE(message([](Settings& s) { s.orthogonal_polish_max_entries = 0.0; }).find("orthogonal_polish_max_entries must be > 0"),
            std::string::npos);
  EXPECT_NE(message([](Settings& s) { s.orthogonal_polish_max_entries = std::nan(""); }).find("orthogonal_polish_max_entries"),
            std::string::npos);
  EXPECT_NE(message([](Settings& s) { s.orthogonal_polish_cost = -1.0; }).find("orthogonal_polish_cost must be > 0, got -1"),
            std::string::npos);
  EXPECT_FALSE(Settings{}.validate().has_value());
  Settings bad;
  bad.orthogonal_polish_max_iter = -2;
  coevo::sdp::Solver s(bad);
  s.setup(control_type_lmi(4, 1));
  EXPECT_THROW(s.solve(), coevo::invalid_input);
}

}  // namespace
