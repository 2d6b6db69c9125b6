// The deterministic cost cap of the binary128 endgame (issue 17: Settings::extended_endgame_cost
// counts flops, Ipm::work, instead of comparing wall times) and the re-solve policy of issue 16
// (IpmPolicy::resolve() switches off the rules the old binary128 loop did not have).
#include <gtest/gtest.h>

#include <iostream>
#include <limits>
#include <string>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/solver.hpp"
#include "qap_relaxation.hpp"

namespace {

using coevo::Status;
using coevo::sdp::Problem;
using coevo::sdp::Settings;
namespace detail = coevo::sdp::detail;

Problem qap(int n, unsigned seed) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(n, seed, A, B);
  return coevo::test::qap_relaxation(A, B);
}

// The mechanism: a run with IpmPolicy::work_limit between k and k + 1 iterations' counted work
// makes exactly k iterations, stops naming the cap, and its count is k times the per-iteration
// model; the same limit gives the same iterate bit for bit (nothing depends on time).
template <class S>
void expect_cap_stops_after(int k) {
  const Problem p = qap(4, 2);  // m = 73, one block of 17: no iterate of the first few is optimal
  detail::Ipm<S> w;
  w.build(p);
  w.original = p;
  const double per_iteration = w.iteration_work();
  ASSERT_GT(per_iteration, 0.0);
  Settings st;
  st.dual_projection = false;  // (the count is then exactly k iterations)
  coevo::sdp::Result r[2];
  for (auto& ri : r) {
    w.work = 0.0;
    w.policy.work_limit = (k + 0.5) * per_iteration;
    w.run(st, ri);
    EXPECT_TRUE(w.work_capped) << ri.message;
    EXPECT_EQ(ri.status, Status::MaxIterations) << ri.message;
    EXPECT_NE(ri.message.find("work cap"), std::string::npos) << ri.message;
    EXPECT_EQ(ri.info.iterations, k) << ri.message;
    EXPECT_DOUBLE_EQ(w.work, k * per_iteration);
  }
  EXPECT_EQ(r[0].x, r[1].x);
  EXPECT_EQ(r[0].info.primal_objective, r[1].info.primal_objective);
}

TEST(SdpEndgameCap, WorkLimitStopsAfterACountedNumberOfIterations) {
  expect_cap_stops_after<double>(3);
  if (detail::kHasBinary128) expect_cap_stops_after<detail::binary128>(2);
}

// Session 13 (issue 17 item 4): past the work limit the endgame's rule
// (IpmPolicy::progress_past_limit, IpmPolicy::endgame()) goes on while the checked merit of the
// rounded iterate still progresses (10 % below its value at the last progress, within 3
// iterations). From CSDP's start every early iteration cuts that merit far more, so a limit of 2.5
// iterations (where the run above stops after 2) no longer stops it there: it ends with a pair that
// passes the independent check, or at the cap saying it went on past it. A limit below one
// iteration still stops it before its first (no progress is measured before an iteration).
TEST(SdpEndgameCap, PastTheWorkLimitOnlyWhileTheCheckedMeritProgresses) {
  const Problem p = qap(4, 2);
  detail::Ipm<double> w;
  w.build(p);
  w.original = p;
  const double per_iteration = w.iteration_work();
  Settings st;
  st.dual_projection = false;
  EXPECT_EQ(detail::IpmPolicy::endgame().progress_past_limit, 0.9);
  EXPECT_EQ(detail::IpmPolicy{}.progress_past_limit, 0.0);  // (Solver's run and the re-solve: never past)
  w.policy.progress_past_limit = 0.9;
  w.policy.work_limit = 2.5 * per_iteration;
  coevo::sdp::Result r;
  w.run(st, r);
  std::cout << "[ info ] qap n = 4 seed 2, limit 2.5 iterations, progress rule: " << coevo::to_string(r.status) << ", "
            << r.info.iterations << " iterations: " << r.message << "\n";
  EXPECT_GT(r.info.iterations, 2) << r.message;
  EXPECT_GT(w.work, w.policy.work_limit);
  if (r.status == Status::Solved) {
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    EXPECT_LE(c.rel_gap, st.eps_gap);
    EXPECT_LE(c.dual_equation_residual, st.eps_feas);
    EXPECT_LE(c.slack_residual, st.eps_feas);
    EXPECT_LE(c.primal_cone_violation, st.eps_feas);
    EXPECT_TRUE(c.Y_psd_within_rounding);
  } else {
    EXPECT_TRUE(w.work_capped) << r.message;
    EXPECT_NE(r.message.find("went on past it"), std::string::npos) << r.message;
  }
  coevo::sdp::Result r0;
  w.work = 0.0;
  w.policy.work_limit = 0.5 * per_iteration;
  w.run(st, r0);
  EXPECT_TRUE(w.work_capped) << r0.message;
  EXPECT_EQ(r0.info.iterations, 0) << r0.message;
  EXPECT_EQ(w.work, 0.0);
}

// Solver level: the instance of SdpQap.EndgameCostCapReturnsTheDoubleAnswer (AlmostSolved in
// double, the endgame fires) solved twice gives the same status, iterations, pair and message
// (the old wall-time cap could end the endgame at a different iteration under a different load).
TEST(SdpEndgameCap, SameProblemSameOutcome) {
  const Problem p = qap(6, 1);
  Settings st;
  st.extended_endgame_max_iter = 2;  // (two binary128 iterations of this size: ~10 s under load)
  st.facial_reduction = coevo::sdp::FacialReduction::Off;  // it would answer first: the endgame alone
  const auto a = coevo::sdp::solve(p, st);
  const auto b = coevo::sdp::solve(p, st);
  std::cout << "[ info ] qap n = 6 seed 1: " << coevo::to_string(a.status) << ", " << a.info.iterations
            << " iterations: " << a.message << "\n";
  EXPECT_NE(a.message.find("binary128 endgame"), std::string::npos) << a.message;
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.info.iterations, b.info.iterations);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.message, b.message);
}

// Issue 16: the re-solve runs without the rules of Solver's double loop that the old binary128
// loop (src/sdp/quad_precision.cpp until cf4a4bf) did not have; Solver's own policy keeps them.
TEST(SdpEndgameCap, ResolvePolicyIsTheOldLoopsMethod) {
  const auto r = detail::IpmPolicy::resolve();
  EXPECT_FALSE(r.adaptive_step_fraction);
  EXPECT_FALSE(r.dual_projection);
  EXPECT_FALSE(r.centre_when_gap_ahead);
  EXPECT_FALSE(r.centre_on_residual_lag);
  EXPECT_FALSE(r.refine_direction);
  EXPECT_FALSE(r.progress_against_best);
  const detail::IpmPolicy d{};
  EXPECT_TRUE(d.adaptive_step_fraction && d.dual_projection && d.centre_when_gap_ahead &&
              d.centre_on_residual_lag && d.refine_direction && d.progress_against_best);
  EXPECT_EQ(d.work_limit, std::numeric_limits<double>::infinity());
}

}  // namespace
