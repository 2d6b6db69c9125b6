// Ill-posed H-infinity synthesis SDPs (issue 17 item 3): the generator of hinf_generator.hpp has
// SDPLIB's hinf structure, and on its ill-posed instances (no strictly feasible Y: the primal
// optimum is approached only as R, S grow without bound) coevo returns the value within a bracket
// computed from bounded versions of the same problem, "optimal" through the binary128 self-dual
// embedding (detail/hsd.hpp) where the other runs fail, and only when the independent check passes
// (docs/sdp.md, "Ill-posed hinf: generator, measurements, the self-dual embedding").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/hsd.hpp"
#include "coevo/sdp/detail/resolve.hpp"
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"
#include "hinf_generator.hpp"
#include "shared_data.hpp"

namespace {

using coevo::Status;
using coevo::sdp::BlockKind;
using coevo::sdp::Problem;
using coevo::test::HinfOptions;
using coevo::test::hinf_problem;

std::vector<coevo::Index> sizes(const Problem& p) {
  std::vector<coevo::Index> s;
  for (const auto& b : p.blocks) s.push_back(b.size);
  return s;
}

// A pair passes when the independently recomputed numbers meet the solver's tolerances.
bool passes(const Problem& p, const coevo::sdp::Result& r, double tol) {
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  return c.slack_residual <= tol && c.primal_cone_violation <= tol && c.dual_cone_violation <= tol &&
         c.dual_equation_residual <= tol && c.rel_gap <= tol;
}

// Solves at the default settings; last is the largest iteration number the callback saw.
coevo::sdp::Result solve_counting(const Problem& p, int& last) {
  last = -1;
  coevo::sdp::Settings st;
  st.callback = [&last](const coevo::sdp::IterationInfo& ii) {
    last = std::max(last, ii.iteration);
    return true;
  };
  return coevo::sdp::solve(p, st);
}

// The worst independently recomputed relative error of a returned pair (+inf without one).
double worst_error(const Problem& p, const coevo::sdp::Result& r) {
  if (r.x.size() != p.num_variables() || r.Y.blocks.size() != p.blocks.size()) return INFINITY;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  return std::max({c.slack_residual, c.primal_cone_violation, c.dual_cone_violation, c.dual_equation_residual,
                   c.rel_gap});
}

TEST(SdpHinf, GeneratorHasTheStructureOfSdplibHinf1AndHinf2) {
  // hinf1: m = 13, blocks 4 4 6 (n = 3 and one channel each); hinf2: 5 5 6 (two performance outputs).
  const Problem p1 = hinf_problem(1);
  EXPECT_EQ(p1.num_variables(), 13);
  EXPECT_EQ(sizes(p1), (std::vector<coevo::Index>{4, 4, 6}));
  HinfOptions two;
  two.p1 = 2;
  const Problem p2 = hinf_problem(1, two);
  EXPECT_EQ(p2.num_variables(), 13);
  EXPECT_EQ(sizes(p2), (std::vector<coevo::Index>{5, 5, 6}));
  // The sparsity of SDPLIB's files: F_1 (gamma) lives in blocks 1 and 2 only, the R entries in
  // blocks 1 and 3, the S entries in blocks 2 and 3; c = (-1, 0, ..., 0).
  COEVO_REQUIRE_SHARED("sdplib/hinf1.dat-s");
  const Problem h1 = coevo::sdp::read_sdpa(coevo::test::shared_path("sdplib/hinf1.dat-s"));
  ASSERT_EQ(h1.num_variables(), p1.num_variables());
  EXPECT_EQ(sizes(h1), sizes(p1));
  EXPECT_EQ(h1.c, p1.c);
  auto blocks_of = [](const Problem& p, std::size_t k) {
    std::vector<bool> in(p.blocks.size(), false);
    for (const auto& e : p.F[k]) in[static_cast<std::size_t>(e.block)] = true;
    return in;
  };
  for (std::size_t k = 0; k < h1.F.size(); ++k) EXPECT_EQ(blocks_of(h1, k), blocks_of(p1, k)) << "F_" << k;
  // Block 3 of F_0 is [0 -I; -I 0] with the signs of hinf1 ([R -I; -I S] after the congruence).
  for (const auto& e : h1.F[0]) {
    if (e.block == 2) {
      EXPECT_EQ(e.value, 1.0);
    }
  }
}

// The reference of an instance whose optimum is at infinity: the bounded versions (|x_i| <= M,
// an LP block) are well posed and their values U(M) decrease to the value p* of the unbounded
// problem; the x of a bounded version is feasible for the unbounded one, so its c'x is an upper
// bound of p* once its slack is checked PSD on the original blocks. Measured (docs/sdp.md)
// U(M) - p* falls >= 7x per decade of M, so p* lies in [U(1e6) - (U(1e5) - U(1e6)), U(1e6)]: the
// lower end assumes only that the decrease per decade at least halves.
struct Bracket {
  double lo, hi;
  coevo::Vec x_ref;  // the x of the bounded version M = 1e6 (feasible for the unbounded problem; c'x_ref = hi)
};
Bracket reference(const Problem& p, unsigned seed, const HinfOptions& o) {
  double U[2];
  coevo::Vec x_ref;
  for (int k = 0; k < 2; ++k) {
    const Problem b = hinf_problem(seed, o, k == 0 ? 1e5 : 1e6);
    const auto r = coevo::sdp::solve(b);
    // (optimal or reduced accuracy: a relative gap <= 1e-6 of the bounded version is far below
    // the bracket's width)
    EXPECT_TRUE(passes(b, r, 1e-6)) << "bounded version, M = 1e" << 5 + k << ": " << r.message;
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y.blocks.size() == p.blocks.size() ? r.Y
                                                  : coevo::sdp::BlockMatrix{std::vector<coevo::Mat>(
                                                        r.Y.blocks.begin(), r.Y.blocks.begin() + 3)});
    EXPECT_LE(c.primal_cone_violation, 1e-8) << "its x is feasible for the unbounded problem";
    U[k] = c.primal_objective;
    if (k == 1) x_ref = r.x;
  }
  EXPECT_LE(U[1], U[0] + 1e-9 * (1 + std::abs(U[0]))) << "U(M) decreases with M";
  return {U[1] - (U[0] - U[1]), U[1], x_ref};
}

// The generated ill-posed plants of the tests below: kind 0 has D12 = 0, kind 1 D21 = 0, kind 2 is
// a generic square plant; `what` names it in the test messages.
struct IllPosedPlant {
  HinfOptions o;
  unsigned seed = 0;
  std::string what;
  Problem p;
};
// The first `kinds` kinds (at most 3), seeds 1, 2, 3 each.
std::vector<IllPosedPlant> ill_posed_plants(int kinds) {
  constexpr const char* kind_name[] = {"D12 = 0", "D21 = 0", "generic"};
  std::vector<IllPosedPlant> plants;
  for (int kind = 0; kind < kinds; ++kind)
    for (unsigned seed : {1u, 2u, 3u}) {
      IllPosedPlant c;
      c.o.singular12 = kind == 0;
      c.o.singular21 = kind == 1;
      c.seed = seed;
      c.what = std::string(kind_name[kind]) + ", seed " + std::to_string(seed);
      c.p = hinf_problem(seed, c.o);
      plants.push_back(std::move(c));
    }
  return plants;
}

// c'x and <F_0, Y> of a pair within the reference bracket of its plant, widened by slack each side.
void expect_in_bracket(const Bracket& br, double primal, double dual, double slack, const std::string& what) {
  for (const double v : {primal, dual}) {
    EXPECT_GE(v, br.lo - slack) << what;
    EXPECT_LE(v, br.hi + slack) << what;
  }
}

// Issue 17 item 3 on generated ill-posed instances (singular D12, singular D21, generic square
// plants, 3 seeds each): every one ends "optimal" with a pair that passes the independent check at
// 1e-8, its value in the reference bracket. Before the binary128 self-dual embedding (hsd_on_failure
// off, last part) the same instances ended 3 optimal, 3 reduced accuracy and 3 numerical error,
// 4 of 9 outside the bracket by 3e-6 .. 3e-5 (CSDP 6.2 misses such brackets by up to 2e-3,
// docs/sdp.md table).
TEST(SdpHinf, IllPosedInstancesEndOptimalInTheReferenceBracket) {
  int rescued = 0;
  for (const auto& [o, seed, what, p] : ill_posed_plants(3)) {
    int last = -1;
    const auto r = solve_counting(p, last);
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    EXPECT_EQ(r.status, Status::Solved) << what << ": " << r.message;
    EXPECT_TRUE(passes(p, r, 1e-8)) << what << ": " << r.message;
    EXPECT_EQ(r.info.iterations, last) << what << ": every run's iterations are counted";
    const Bracket br = reference(p, seed, o);
    expect_in_bracket(br, c.primal_objective, c.dual_objective, 1e-7 * (1 + std::abs(br.hi)),
                      what + ": " + r.message);
    const bool by_hsd = r.message.find("self-dual embedding") != std::string::npos;
    if (by_hsd) {
      ++rescued;
      EXPECT_GE(c.min_lambda_Y, 0.0) << what << ": the embedding's pair is accepted with Y ⪰ 0";
      EXPECT_NE(r.message.find("returned: run ("), std::string::npos) << what << ": " << r.message;
      // Without the embedding the same solve does not end optimal (what it fixes).
      coevo::sdp::Settings off;
      off.hsd_on_failure = false;
      const auto r0 = coevo::sdp::solve(p, off);
      EXPECT_NE(r0.status, Status::Solved) << what << ": " << r0.message;
      EXPECT_EQ(r0.message.find("self-dual embedding"), std::string::npos) << what;
    }
    std::cout << "[ info ] " << what << ": " << coevo::sdp::status_code(r.status)
              << (by_hsd ? " (embedding)" : "") << ", c'x = " << c.primal_objective << ", bracket [" << br.lo
              << ", " << br.hi << "], " << r.info.iterations << " iterations\n";
  }
  // 3 of the 9 need the embedding (generic seed 3 passes in the binary128 re-solve since its Y test
  // allows the eigensolver's rounding, SolutionCheck::Y_psd_within_rounding; facial reduction is refused
  // there: the face may miss an optimum at infinity; generic seed 2 since the re-solve's Y test is
  // that bound without Y's Cholesky, session 11, docs/sdp.md "Which iterate the re-solve returns").
  EXPECT_GE(rescued, 3) << "the class must exercise the embedding";
}

// The embedding on its own (detail::hsd_in), on problems with a closed-form answer: min x s.t.
// [x 1; 1 x] ⪰ 0 (x* = 1, well posed: tau stays away from 0), in double and binary128; and on an
// ill-posed instance in double, where it stops without a passing pair (tau -> 0 needs the binary128
// digits) and says so.
// min x s.t. [[x, 1], [1, x]] ⪰ 0: well posed, x* = 1.
Problem closed_form_problem() {
  Problem q;
  const auto b = q.add_block(BlockKind::Dense, 2);
  const auto i = q.add_variable(1.0);
  q.add_entry(i, b, 0, 0, 1.0);
  q.add_entry(i, b, 1, 1, 1.0);
  q.add_entry(0, b, 0, 1, -1.0);
  return q;
}

TEST(SdpHinf, SelfDualEmbeddingAloneAcceptsOnlyCheckedPairs) {
  const Problem q = closed_form_problem();
  coevo::sdp::Settings st;
  const auto hd = coevo::sdp::detail::hsd_in<double>(q, st);
  ASSERT_TRUE(hd.accepted) << hd.why;
  EXPECT_NEAR(hd.result.x(0), 1.0, 1e-7);
  EXPECT_GT(hd.last_tau, 1e-3) << "a well-posed problem: tau does not vanish";
  const auto hq = coevo::sdp::detail::hsd_in<coevo::sdp::detail::binary128>(q, st);
  ASSERT_TRUE(hq.accepted) << hq.why;
  EXPECT_NEAR(hq.result.x(0), 1.0, 1e-7);
  EXPECT_TRUE(passes(q, hq.result, 1e-8));
  HinfOptions o;
  o.singular12 = true;
  const Problem p = hinf_problem(1, o);
  const auto hp = coevo::sdp::detail::hsd_in<double>(p, st);
  EXPECT_FALSE(hp.accepted) << hp.why;
  EXPECT_LT(hp.last_tau, 1e-4) << hp.why;
  EXPECT_FALSE(hp.why.empty());
  const auto hp128 = coevo::sdp::detail::hsd_in<coevo::sdp::detail::binary128>(p, st);
  ASSERT_TRUE(hp128.accepted) << hp128.why;
  EXPECT_TRUE(passes(p, hp128.result, 1e-8));
}

// The diagnosis of an embedding that stopped with tau and kappa both near 0 (detail::ill_posed_note):
// said only when both are at or below kIllPosedTauKappa; never on the closed form above, whose tau
// stays near 1 / (1 + |x*| + |Y*|). Solver-level: ctest SdpHinf.IllPosedDiagnosisInTheMessage.
TEST(SdpHinf, IllPosedNoteOnlyWhenTauAndKappaBothVanish) {
  using coevo::sdp::detail::ill_posed_note;
  using coevo::sdp::detail::kIllPosedTauKappa;
  coevo::sdp::detail::HsdOutcome h;
  h.last_tau = 2.9e-15;
  h.last_kappa = 1.1e-14;
  const std::string note = ill_posed_note(h);
  EXPECT_NE(note.find("looks ill-posed"), std::string::npos) << note;
  EXPECT_NE(note.find("tau = 2.9e-15, kappa = 1.1e-14"), std::string::npos) << note;
  h.last_kappa = 10 * kIllPosedTauKappa;  // kappa bounded away from 0: not this diagnosis
  EXPECT_TRUE(ill_posed_note(h).empty());
  h.last_kappa = kIllPosedTauKappa;
  h.last_tau = 10 * kIllPosedTauKappa;  // tau bounded away from 0: an optimal pair may exist
  EXPECT_TRUE(ill_posed_note(h).empty());
  h.last_tau = 0.0;  // never ran
  EXPECT_TRUE(ill_posed_note(h).empty());
  const auto hd = coevo::sdp::detail::hsd_in<double>(closed_form_problem(), coevo::sdp::Settings{});
  EXPECT_TRUE(ill_posed_note(hd).empty()) << "tau " << hd.last_tau << ", kappa " << hd.last_kappa;
}

// One meaning of Info::primal_infeasibility for a checked pair (detail::info_from_check): the larger
// of its slack residual and its primal cone violation. On min x s.t. x I - diag(1, 0) ⪰ 0 at
// x = 1/2 (1 + ||F_0||_F = 2): X = diag(-1/2, 1/2) has cone violation 1/4; a given X off it by
// 0.1 e1 e1' has slack residual 0.05 (the cone violation is reported), one off it by I has
// sqrt(2) / 2 (the slack residual is). The same rule on the embedding's pairs (X recomputed from
// x: slack residual 0), in its Info, in what its callback sees, and when classed again.
TEST(SdpCheckedInfo, PrimalInfeasibilityIsTheLargerOfSlackResidualAndConeViolation) {
  namespace d = coevo::sdp::detail;
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 2);
  const auto i = p.add_variable(1.0);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(i, b, 1, 1, 1.0);
  p.add_entry(0, b, 0, 0, 1.0);
  const coevo::sdp::Settings st;
  for (const bool slack_larger : {false, true}) {
    coevo::sdp::Result r;
    r.x = coevo::Vec::Constant(1, 0.5);
    r.X = coevo::sdp::BlockMatrix::zeros(p.blocks);
    r.X.blocks[0] << -0.5, 0.0, 0.0, 0.5;
    r.X.blocks[0](0, 0) += slack_larger ? 1.0 : 0.1;
    r.X.blocks[0](1, 1) += slack_larger ? 1.0 : 0.0;
    r.Y = coevo::sdp::BlockMatrix::zeros(p.blocks);
    r.Y.blocks[0] = 0.5 * Eigen::Matrix2d::Identity();
    const double slack = slack_larger ? std::sqrt(2.0) / 2.0 : 0.05;
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    ASSERT_NEAR(c.slack_residual, slack, 1e-15);
    ASSERT_NEAR(c.primal_cone_violation, 0.25, 1e-15);
    const double expected = std::max(slack, 0.25);
    const double merit = d::class_by_check(p, r, st);
    EXPECT_NEAR(r.info.primal_infeasibility, expected, 1e-15) << slack_larger;
    EXPECT_EQ(r.info.primal_infeasibility, d::checked_primal_error(c));
    EXPECT_EQ(merit, expected / st.eps_feas) << "the merit counts the same primal error";
    EXPECT_EQ(r.status, Status::NumericalError);
    coevo::sdp::IterationInfo ii;
    d::info_from_check(c, ii);
    EXPECT_EQ(ii.primal_infeasibility, r.info.primal_infeasibility);
    EXPECT_EQ(ii.dual_infeasibility, r.info.dual_infeasibility);
  }
  // The embedding, stopped after 2 iterations (no pair passes yet: its X has a cone violation).
  coevo::sdp::Settings two;
  two.max_iter = 2;
  std::vector<coevo::sdp::IterationInfo> seen;
  two.callback = [&seen](const coevo::sdp::IterationInfo& ii) {
    seen.push_back(ii);
    return true;
  };
  const auto h = d::hsd_in<double>(p, two);
  ASSERT_FALSE(h.accepted) << h.why;
  ASSERT_GE(h.best_iteration, 0) << h.why;
  ASSERT_LT(static_cast<std::size_t>(h.best_iteration), seen.size());
  const auto c = coevo::sdp::check_solution(p, h.best.x, h.best.Y, &h.best.X);
  EXPECT_EQ(c.slack_residual, 0.0) << "the embedding's X is recomputed from x";
  EXPECT_GT(c.primal_cone_violation, 0.0);
  EXPECT_EQ(h.best.info.primal_infeasibility, c.primal_cone_violation);
  EXPECT_EQ(seen[static_cast<std::size_t>(h.best_iteration)].primal_infeasibility,
            h.best.info.primal_infeasibility);
  coevo::sdp::Result again = h.best;
  d::class_by_check(p, again, st);
  EXPECT_EQ(again.info.primal_infeasibility, h.best.info.primal_infeasibility);
  EXPECT_EQ(again.status, h.best.status);
}

// Issue 17 item 3, "return the best checked iterate over all runs": on generated plants with an
// imaginary-axis mode (both LMIs singular, the optimum at infinity) no run's rounded pair passes
// at 1e-8 and the embedding stalls near it (tau -> 0 faster than its gap closes). Its best
// rounded pair is returned as reduced_accuracy when the independent check puts every error within
// reduced_factor x the tolerances, the numbers in Info being the checked ones; it is better by that
// check than what the solve returns without the embedding (before: numerical_error or reduced
// accuracy 10-1e5 x worse), and its value lies in the bracket of the bounded versions up to the
// accuracy it claims.
TEST(SdpHinf, EmbeddingsBestCheckedPairIsReturnedAtTheAccuracyTheCheckProves) {
  // (axis seeds 1-20 of the C++ generator: 3, 9, 14 and 15 end here; 12, in the class until the
  // embedding took the Ipm's Schur kernels, now ends optimal through it)
  for (unsigned seed : {3u, 9u, 14u}) {
    HinfOptions o;
    o.axis = true;
    const std::string what = "axis, seed " + std::to_string(seed);
    const Problem p = hinf_problem(seed, o);
    int last = -1;
    const auto r = solve_counting(p, last);
    const coevo::sdp::Settings st;  // (the defaults the solve used)
    ASSERT_EQ(r.status, Status::AlmostSolved) << what << ": " << r.message;
    EXPECT_NE(r.message.find("self-dual embedding, its best rounded pair"), std::string::npos) << what << ": " << r.message;
    EXPECT_EQ(r.info.iterations, last) << what << ": every run's iterations are counted";
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    // the accuracy claimed is the one the check proves
    EXPECT_TRUE(passes(p, r, st.reduced_factor * st.eps_feas)) << what << ": " << r.message;
    EXPECT_FALSE(passes(p, r, st.eps_feas)) << what << ": it would have been accepted as optimal";
    EXPECT_EQ(r.info.rel_gap, c.rel_gap) << what;
    EXPECT_EQ(r.info.primal_objective, c.primal_objective) << what;
    EXPECT_EQ(r.info.dual_objective, c.dual_objective) << what;
    EXPECT_EQ(r.info.dual_infeasibility, c.dual_equation_residual) << what;
    EXPECT_EQ(r.info.primal_infeasibility, coevo::sdp::detail::checked_primal_error(c)) << what;
    // better by the independent check than the solve without the embedding
    coevo::sdp::Settings off;
    off.hsd_on_failure = false;
    const auto r0 = coevo::sdp::solve(p, off);
    EXPECT_NE(r0.status, Status::Solved) << what << ": " << r0.message;
    EXPECT_LT(worst_error(p, r), worst_error(p, r0)) << what << ": " << r0.message;
    std::cout << "[ info ] " << what << ": " << coevo::sdp::status_code(r.status) << ", c'x = " << c.primal_objective
              << ", <F_0, Y> = " << c.dual_objective << ", relative gap " << c.rel_gap << " (without the embedding: "
              << coevo::sdp::status_code(r0.status) << ", worst checked error " << worst_error(p, r0) << "), "
              << r.info.iterations << " iterations\n";
  }
}

// The same rule where the value has an independent reference: the plants of the optimal test above
// (bracket of the bounded versions, reference()) asked for 1e-11, which no run reaches on some. The best
// checked pair is then returned as reduced_accuracy with its checked numbers, and its c'x and
// <F_0, Y> lie in the bracket up to the absolute gap it claims (plus the slack of the optimal test).
TEST(SdpHinf, BestCheckedPairAtATighterToleranceLiesInTheReferenceBracket) {
  constexpr double kTol = 1e-11;
  int reduced = 0;
  for (const auto& [o, seed, name, p] : ill_posed_plants(3)) {
    const std::string what = name + ", tolerances 1e-11";
    coevo::sdp::Settings st;
    st.eps_feas = st.eps_gap = kTol;
    const auto r = coevo::sdp::solve(p, st);
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    // (beyond reduced_factor x the tolerances the best pair is returned with the failure status)
    ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved || r.status == Status::NumericalError ||
                r.status == Status::Stalled)
        << what << ": " << r.message;
    if (r.status == Status::Solved || r.status == Status::AlmostSolved) {
      const double claimed = r.status == Status::Solved ? 1.0 : st.reduced_factor;
      EXPECT_TRUE(passes(p, r, claimed * kTol)) << what << ": " << r.message;
    }
    EXPECT_EQ(r.info.rel_gap, c.rel_gap) << what;
    const bool best = r.message.find("its best rounded pair") != std::string::npos;
    if (r.status == Status::AlmostSolved) {
      EXPECT_FALSE(passes(p, r, kTol)) << what;
      if (best) ++reduced;
    }
    const Bracket br = reference(p, seed, o);
    expect_in_bracket(br, c.primal_objective, c.dual_objective,
                      std::abs(c.gap) + 1e-7 * (1 + std::abs(br.hi)), what + ": " + r.message);
    std::cout << "[ info ] " << what << ": " << coevo::sdp::status_code(r.status) << (best ? " (best checked pair)" : "")
              << ", c'x = " << c.primal_objective << ", relative gap " << c.rel_gap << ", bracket [" << br.lo << ", "
              << br.hi << "]\n";
  }
  EXPECT_GE(reduced, 1) << "the class must exercise the best-checked-pair rule";
}

}  // namespace

namespace {

// Issue 17 item 3, the re-solve: detail::resolve_in restarts a failed attempt from the size it
// reached and used to keep only the last attempt. On these ill-posed plants (D12 = 0) its first
// attempt ends with a better checked pair than its restarts; that pair is kept over the attempts
// (QuadOutcome::best) and Solver::solve() returns it when it beats the double runs' by the
// independent check, as reduced_accuracy only when every checked error is within reduced_factor x
// its tolerance. With the embedding off (to see the re-solve's pair; with it on the embedding
// answers these), the solve ends reduced_accuracy there; before, it returned the double runs'
// worse pair.
TEST(SdpHinf, ResolvesBestCheckedAttemptSurvivesItsRestarts) {
  int direct = 0, earlier = 0;
  for (unsigned seed : {1u, 8u, 12u}) {
    HinfOptions o;
    o.singular12 = true;
    const std::string what = "D12 = 0, seed " + std::to_string(seed);
    const Problem p = hinf_problem(seed, o);
    coevo::sdp::Settings st;
    st.hsd_on_failure = false;
    int last = -1;
    st.callback = [&last](const coevo::sdp::IterationInfo& ii) {
      last = std::max(last, ii.iteration);
      return true;
    };
    const auto r = coevo::sdp::solve(p, st);
    ASSERT_EQ(r.status, Status::AlmostSolved) << what << ": " << r.message;
    EXPECT_NE(r.message.find("re-solve, its best checked pair over its attempts (attempt 1"), std::string::npos)
        << what << ": " << r.message;
    EXPECT_NE(r.message.find("restarted from X0"), std::string::npos) << what << ": the re-solve restarted";
    EXPECT_EQ(r.info.iterations, last) << what << ": every run's iterations are counted";
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    EXPECT_TRUE(passes(p, r, st.reduced_factor * st.eps_feas)) << what << ": " << r.message;
    EXPECT_FALSE(passes(p, r, st.eps_feas)) << what;
    EXPECT_EQ(r.info.rel_gap, c.rel_gap) << what;
    EXPECT_EQ(r.info.primal_objective, c.primal_objective) << what;
    // better by the independent check than the solve without the re-solve
    coevo::sdp::Settings off = st;
    off.quad_precision_on_failure = false;
    off.callback = nullptr;
    const auto r0 = coevo::sdp::solve(p, off);
    EXPECT_LT(worst_error(p, r), worst_error(p, r0)) << what << ": " << r0.message;
    // the re-solve on its own: its kept pair is its best over the attempts, better than its last
    // attempt's, with the checked numbers
    // (from X0 = Y0 = 10 I, not the solver's start: where that accepts a pair there is no best to keep)
    auto q = coevo::sdp::detail::solve_in_quad_precision(p, 10.0, 10.0, st);
    double last_merit = NAN;
    if (!q.accepted) {
      ++direct;
      ASSERT_GE(q.best_attempt, 0) << what;
      last_merit = coevo::sdp::detail::checked_tolerance_merit(p, q.result, st);
      EXPECT_LE(q.best_merit, last_merit) << what;
      if (q.best_merit < last_merit) ++earlier;
      EXPECT_EQ(q.best_merit, coevo::sdp::detail::checked_tolerance_merit(p, q.best, st)) << what;
      EXPECT_EQ(q.best.status, q.best_merit <= st.reduced_factor ? Status::AlmostSolved : Status::NumericalError);
    }
    // the value: in the bracket of the bounded versions up to the gap it claims
    const Bracket br = reference(p, seed, o);
    const double slack = std::abs(c.gap) + 1e-7 * (1 + std::abs(br.hi));
    EXPECT_GE(c.primal_objective, br.lo - slack) << what << ": " << r.message;
    EXPECT_LE(c.primal_objective, br.hi + slack) << what << ": " << r.message;
    std::cout << "[ info ] " << what << ": " << coevo::sdp::status_code(r.status) << " through the re-solve's best attempt"
              << (q.accepted ? std::string(" (from 10 I it passes)")
                             : " (from 10 I: attempt " + std::to_string(q.best_attempt + 1) + ", " +
                                   std::to_string(q.best_merit) + " x the tolerances, its last attempt " +
                                   std::to_string(last_merit) + ")")
              << ", c'x = " << c.primal_objective << ", bracket [" << br.lo << ", " << br.hi << "]; without the re-solve "
              << coevo::sdp::status_code(r0.status) << ", worst checked error " << worst_error(p, r0) << "\n";
  }
  EXPECT_GE(direct, 1) << "the direct re-solve must fail somewhere for its best pair to be tested";
  EXPECT_GE(earlier, 1) << "the class: an earlier attempt better than the last";
}

// The hinf family beyond the tiny size (SDPLIB's hinf10..15 have state dimension 4..9; n = 6 gives
// m = 43, blocks 7 7 12, one binary128 iteration ~7e5 flops > kQuadMaxIterationFlops). There the
// double runs and their restarts end numerical_error (on 11 of 12 such plants: CSDP ends "partial"),
// and the binary128 self-dual embedding runs under its cost cap (Settings::hsd_cost x the double
// runs' counted work): each ends optimal or reduced_accuracy with a pair the independent check
// proves at the accuracy claimed, better by that check than without the embedding.
TEST(SdpHinf, StateDimensionSixEndsAtLeastReducedAccuracyThroughTheCappedEmbedding) {
  struct Case {
    int kind;  // 0: D12 = 0, 2: generic, 3: axis
    unsigned seed;
  };
  int optimal = 0;
  for (const Case& k : {Case{0, 1}, Case{0, 2}, Case{2, 1}, Case{3, 2}}) {
    HinfOptions o;
    o.n = 6;
    o.singular12 = k.kind == 0;
    o.axis = k.kind == 3;
    const std::string what = std::string(k.kind == 0 ? "D12 = 0" : k.kind == 2 ? "generic" : "axis") + ", n = 6, seed " +
                             std::to_string(k.seed);
    const Problem p = hinf_problem(k.seed, o);
    ASSERT_EQ(p.num_variables(), 43);
    ASSERT_GT(coevo::sdp::detail::quad_iteration_flops(p), coevo::sdp::detail::kQuadMaxIterationFlops);
    int last = -1;
    const auto r = solve_counting(p, last);
    const coevo::sdp::Settings st;
    ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved) << what << ": " << r.message;
    EXPECT_NE(r.message.find("self-dual embedding"), std::string::npos) << what << ": " << r.message;
    EXPECT_EQ(r.info.iterations, last) << what << ": every run's iterations are counted";
    EXPECT_TRUE(passes(p, r, (r.status == Status::Solved ? 1.0 : st.reduced_factor) * st.eps_feas))
        << what << ": " << r.message;
    if (r.status == Status::Solved) ++optimal;
    coevo::sdp::Settings off;
    off.hsd_on_failure = false;
    const auto r0 = coevo::sdp::solve(p, off);
    EXPECT_TRUE(r0.status == Status::NumericalError || r0.status == Status::Stalled) << what << ": " << r0.message;
    EXPECT_LT(worst_error(p, r), worst_error(p, r0)) << what << ": " << r0.message;
    // The cap: under a tiny hsd_cost the embedding is not started (it could not make the iterations
    // it needs) and the answer is the double runs'.
    coevo::sdp::Settings capped;
    capped.hsd_cost = 1e-6;
    const auto rc = coevo::sdp::solve(p, capped);
    EXPECT_EQ(rc.message.find("self-dual embedding"), std::string::npos) << what << ": " << rc.message;
    EXPECT_EQ(rc.status, r0.status) << what << ": " << rc.message;
    EXPECT_EQ(worst_error(p, rc), worst_error(p, r0)) << what;
    // and hsd_in (all in binary128, unstaged) stops at its cost cap: past it only while its best
    // checked pair improves (kHsdProgressFactor per kHsdProgressWindow iterations), never past
    // kHsdHardCap x it
    const double one = coevo::sdp::detail::hsd_iteration_work<coevo::sdp::detail::binary128>(p);
    const auto hc = coevo::sdp::detail::hsd_in<coevo::sdp::detail::binary128>(p, st, 0, 0.0, 10.5 * one, false);
    EXPECT_TRUE(hc.work_capped) << what << ": " << hc.why;
    EXPECT_GE(hc.iterations, 10) << what << ": " << hc.why;
    EXPECT_EQ(hc.beyond_cap, hc.iterations > 10) << what << ": " << hc.why;
    EXPECT_LE(hc.work, coevo::sdp::detail::kHsdHardCap * 10.5 * one) << what;
    EXPECT_NE(hc.why.find("cost cap"), std::string::npos) << what << ": " << hc.why;
    std::cout << "[ info ] " << what << ": " << coevo::sdp::status_code(r.status) << ", c'x = " << r.info.primal_objective
              << ", worst checked error " << worst_error(p, r) << " (without the embedding "
              << coevo::sdp::status_code(r0.status) << ", " << worst_error(p, r0) << "), " << r.info.iterations
              << " iterations\n";
  }
  EXPECT_GE(optimal, 2) << "the class must reach optimal, not only reduced accuracy";
}

// The staged embedding (session 13, docs/sdp.md "hinf: the last instances"): hsd_in<binary128>
// runs its first iterations in double and long double, switching where the direction's relative
// residual exceeds kHsdStageSwitchError, and then continues in binary128. On ill-posed n = 3 plants
// (D12 = 0, D21 = 0; every one passes unstaged) each still ends with a pair the independent check
// passes at 1e-8 whose value lies in the bracket of the bounded versions, at less counted work
// (measured 3x less CPU on 40 n = 3 plants, 1.7x on 43 n = 6 plants), with one check (and one
// callback) per iteration over the stages.
TEST(SdpHinf, StagedEmbeddingStartsInDoubleAndKeepsTheChecks) {
  int fewer = 0;
  for (const auto& [o, seed, what, p] : ill_posed_plants(2)) {
    coevo::sdp::Settings st;
    int calls = 0, last = -1;
    bool contiguous = true;
    st.callback = [&](const coevo::sdp::IterationInfo& ii) {
      contiguous = contiguous && ii.iteration == last + 1;
      last = ii.iteration;
      ++calls;
      return true;
    };
    const auto hs = coevo::sdp::detail::hsd_in<coevo::sdp::detail::binary128>(p, st);
    EXPECT_TRUE(contiguous) << what << ": one check per iteration, numbered on over the stages";
    EXPECT_EQ(calls, hs.iterations + 1) << what;
    EXPECT_EQ(hs.stages.rfind("double ", 0), 0u) << what << ": " << hs.stages;
    st.callback = nullptr;
    const auto hu = coevo::sdp::detail::hsd_in<coevo::sdp::detail::binary128>(
        p, st, 0, 0.0, std::numeric_limits<double>::infinity(), false);
    EXPECT_EQ(hu.stages, "binary128 " + std::to_string(hu.iterations)) << what;
    ASSERT_TRUE(hu.accepted) << what << ": " << hu.why;
    ASSERT_TRUE(hs.accepted) << what << ": " << hs.why;
    EXPECT_TRUE(passes(p, hs.result, 1e-8)) << what;
    const Bracket br = reference(p, seed, o);
    expect_in_bracket(br, hs.result.info.primal_objective, hs.result.info.dual_objective,
                      1e-8 * (1 + std::abs(br.hi)), what);
    EXPECT_LT(hs.work, hu.work) << what << ": " << hs.stages;
    if (hs.work < 0.5 * hu.work) ++fewer;
    std::cout << "[ info ] " << what << ": staged " << hs.stages << ", counted work " << hs.work
              << " against " << hu.work << " in binary128 alone; c'x " << hs.result.info.primal_objective
              << " / " << hu.result.info.primal_objective << "\n";
  }
  EXPECT_GE(fewer, 3) << "the staged start must save at least half the work on most";
}

// The embedding's progress-based cost cap (session 13): past work_limit it continues only while
// its best checked merit falls kHsdProgressFactor-fold per kHsdProgressWindow iterations. On a plant
// where it never passes (axis, n = 3: it stalls near 40 x the tolerances, then its pairs collapse
// and it stops), a cap placed 5 iterations after the last improvement stops it there, "no longer
// progressing", with the same best pair; caps early in its fast phase let it continue (at most to
// kHsdHardCap x the cap), and each stop says why.
TEST(SdpHinf, EmbeddingsCostCapFollowsItsProgress) {
  HinfOptions o;
  o.axis = true;
  const Problem p = hinf_problem(3, o);
  const coevo::sdp::Settings st;
  namespace d = coevo::sdp::detail;
  const double one = d::hsd_iteration_work<d::binary128>(p);
  // (the callback's numbers give a lower bound of each iteration's merit: all but the dual cone violation)
  coevo::sdp::Settings sc = st;
  std::vector<double> merit_lb;
  sc.callback = [&](const coevo::sdp::IterationInfo& ii) {
    merit_lb.push_back(std::max({ii.rel_gap / st.eps_gap, ii.primal_infeasibility / st.eps_feas,
                                 ii.dual_infeasibility / st.eps_feas}));
    return true;
  };
  const auto hu = d::hsd_in<d::binary128>(p, sc, 0, 0.0, std::numeric_limits<double>::infinity(), false);
  ASSERT_FALSE(hu.accepted) << hu.why;
  ASSERT_FALSE(hu.work_capped) << hu.why;
  ASSERT_GE(hu.best_iteration, d::kHsdProgressWindow) << hu.why;
  const int b = hu.best_iteration;
  ASSERT_GE(hu.iterations, b + 6) << "the stop follows the best pair: " << hu.why;
  // It stopped on the collapse of its pairs: the last kHsdCollapseIterations above
  // kHsdCollapseFactor x the best.
  ASSERT_EQ(merit_lb.size(), static_cast<std::size_t>(hu.iterations + 1));
  EXPECT_NE(hu.why.find("left the best one"), std::string::npos) << hu.why;
  for (int k = 0; k < d::kHsdCollapseIterations; ++k)
    EXPECT_GT(merit_lb[merit_lb.size() - 1 - k], d::kHsdCollapseFactor * hu.best_merit) << hu.why;
  const auto hs = d::hsd_in<d::binary128>(p, st, 0, 0.0, (b + 5.5) * one, false);
  EXPECT_TRUE(hs.work_capped) << hs.why;
  EXPECT_EQ(hs.iterations, b + 5) << hs.why;
  EXPECT_NE(hs.why.find("no longer progressing"), std::string::npos) << hs.why;
  EXPECT_EQ(hs.best_merit, hu.best_merit) << "the same best pair";
  EXPECT_EQ(hs.best_iteration, b);
  int continued = 0;
  for (double k : {6.5, 10.5, 15.5}) {
    const auto hk = d::hsd_in<d::binary128>(p, st, 0, 0.0, k * one, false);
    EXPECT_TRUE(hk.work_capped) << k << ": " << hk.why;
    EXPECT_LE(hk.work, d::kHsdHardCap * k * one * (1 + 1e-12)) << k;
    EXPECT_EQ(hk.beyond_cap, hk.work > k * one) << k << ": " << hk.why;
    if (hk.beyond_cap) {
      ++continued;
      EXPECT_NE(hk.why.find("continued past its cost cap"), std::string::npos) << hk.why;
      EXPECT_LE(hk.best_merit, hu.best_merit * 1e6) << k;
    }
  }
  EXPECT_GE(continued, 1) << "the class: a cap that falls while the best pair is still improving";
}

TEST(SdpHinf, EmbeddingCostCapMustBePositive) {
  coevo::sdp::Settings st;
  st.hsd_cost = 0.0;
  ASSERT_TRUE(st.validate().has_value());
  EXPECT_NE(st.validate()->find("hsd_cost"), std::string::npos);
  EXPECT_THROW((void)coevo::sdp::solve(hinf_problem(1), st), coevo::invalid_input);
}

}  // namespace
