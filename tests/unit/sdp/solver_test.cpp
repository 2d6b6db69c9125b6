// Interior-point solver on problems with an independently known answer: closed forms, problems
// built from a known complementary optimal pair, Farkas-infeasible problems; API behaviour.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <type_traits>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/resolve.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/solver.hpp"
#include "control_generator.hpp"
#include "tolerances.hpp"

namespace {

using coevo::Status;
using coevo::sdp::BlockKind;
using coevo::sdp::Problem;
using coevo::sdp::Settings;

// min x  s.t. [x 1; 1 x] ⪰ 0: x* = 1; (D) max -2 Y_12 s.t. tr Y = 1: Y* = [1 -1; -1 1] / 2.
Problem closed_form_2x2() {
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 2);
  const auto i = p.add_variable(1.0);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(i, b, 1, 1, 1.0);
  p.add_entry(0, b, 0, 1, -1.0);
  return p;
}

TEST(SdpSolver, ClosedForm2x2) {
  const auto r = coevo::sdp::solve(closed_form_2x2());
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_NEAR(r.x(0), 1.0, 1e-7);
  EXPECT_NEAR(r.Y.blocks[0](0, 0), 0.5, 1e-7);
  EXPECT_NEAR(r.Y.blocks[0](0, 1), -0.5, 1e-7);
  EXPECT_NEAR(r.info.primal_objective, 1.0, 1e-7);
  EXPECT_NEAR(r.info.dual_objective, 1.0, 1e-7);
}

TEST(SdpCheck, ClosedFormPairChecksOut) {
  const Problem p = closed_form_2x2();
  coevo::Vec x(1);
  x << 1.0;
  coevo::sdp::BlockMatrix Y = coevo::sdp::BlockMatrix::zeros(p.blocks);
  Y.blocks[0] << 0.5, -0.5, -0.5, 0.5;
  const auto c = coevo::sdp::check_solution(p, x, Y);
  EXPECT_NEAR(c.primal_objective, 1.0, coevo::test::exact_algebra);
  EXPECT_NEAR(c.dual_objective, 1.0, coevo::test::exact_algebra);
  EXPECT_NEAR(c.gap, 0.0, coevo::test::exact_algebra);
  EXPECT_NEAR(c.complementarity, 0.0, coevo::test::exact_algebra);
  EXPECT_NEAR(c.dual_equation_residual, 0.0, coevo::test::exact_algebra);
  EXPECT_NEAR(c.min_lambda_X, 0.0, coevo::test::exact_algebra);  // [1 1; 1 1] is singular
  EXPECT_NEAR(c.min_lambda_Y, 0.0, coevo::test::exact_algebra);
  x(0) = 0.5;  // [0.5 1; 1 0.5] has eigenvalue -0.5
  const auto bad = coevo::sdp::check_solution(p, x, Y);
  EXPECT_NEAR(bad.min_lambda_X, -0.5, coevo::test::exact_algebra);
  EXPECT_GT(bad.primal_cone_violation, 0.1);
  coevo::Vec wrong(2);
  EXPECT_THROW((void)coevo::sdp::check_solution(p, wrong, Y), coevo::invalid_input);
}

// Random SDP with a known strictly complementary optimal pair: per dense block X* = Q diag(l) Q',
// Y* = Q diag(w) Q' with l > 0 on the first r entries only and w > 0 on the rest; an LP block the
// same with disjoint supports. Sparse random F_1..F_m, random x*; then F_0 = sum x*_i F_i - X* and
// c_i = <F_i, Y*> make (x*, Y*) primal-dual optimal with value c'x* = <F_0, Y*>.
struct KnownPair {
  Problem p;
  coevo::Vec x;
  coevo::sdp::BlockMatrix X, Y;
};

KnownPair random_known_pair(unsigned seed, int m, std::vector<int> dense_sizes, int lp_size,
                            double density) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  KnownPair kp;
  for (int n : dense_sizes) kp.p.add_block(BlockKind::Dense, n);
  if (lp_size > 0) kp.p.add_block(BlockKind::Diagonal, lp_size);
  kp.p.resize_variables(m);
  kp.X = coevo::sdp::BlockMatrix::zeros(kp.p.blocks);
  kp.Y = kp.X;
  for (std::size_t k = 0; k < kp.p.blocks.size(); ++k) {
    const auto n = kp.p.blocks[k].size;
    const auto r = n / 2;
    coevo::Vec l = coevo::Vec::Zero(n), w = coevo::Vec::Zero(n);
    for (coevo::Index q = 0; q < n; ++q) (q < r ? l(q) : w(q)) = U(gen);
    if (kp.p.blocks[k].kind == BlockKind::Dense) {
      coevo::Mat G(n, n);
      for (coevo::Index a = 0; a < n; ++a)
        for (coevo::Index b = 0; b < n; ++b) G(a, b) = N(gen);
      const coevo::Mat Q = Eigen::HouseholderQR<coevo::Mat>(G).householderQ();
      kp.X.blocks[k] = Q * l.asDiagonal() * Q.transpose();
      kp.Y.blocks[k] = Q * w.asDiagonal() * Q.transpose();
    } else {
      kp.X.blocks[k] = l;
      kp.Y.blocks[k] = w;
    }
  }
  kp.x = coevo::Vec(m);
  for (int i = 0; i < m; ++i) kp.x(i) = N(gen);
  for (int i = 1; i <= m; ++i) {
    for (std::size_t k = 0; k < kp.p.blocks.size(); ++k) {
      const auto n = kp.p.blocks[k].size;
      for (coevo::Index a = 0; a < n; ++a)
        for (coevo::Index b = a; b < n; ++b) {
          if (kp.p.blocks[k].kind == BlockKind::Diagonal && a != b) continue;
          if (coin(gen) < density) kp.p.add_entry(i, static_cast<coevo::Index>(k), a, b, N(gen));
        }
    }
  }
  // F_0 = sum x*_i F_i - X*
  auto S = coevo::sdp::primal_slack(kp.p, kp.x, false);
  for (std::size_t k = 0; k < kp.p.blocks.size(); ++k) {
    const coevo::Mat F0 = S.blocks[k] - kp.X.blocks[k];
    const auto n = kp.p.blocks[k].size;
    for (coevo::Index a = 0; a < n; ++a)
      for (coevo::Index b = a; b < (kp.p.blocks[k].kind == BlockKind::Dense ? n : a + 1); ++b)
        kp.p.add_entry(0, static_cast<coevo::Index>(k), a, b,
                       kp.p.blocks[k].kind == BlockKind::Dense ? F0(a, b) : F0(a, 0));
  }
  for (int i = 1; i <= m; ++i) kp.p.c(i - 1) = coevo::sdp::inner(kp.p, i, kp.Y);
  return kp;
}

// check_x: compare x with x* (only where x* is unique: dense generic F_i; with very sparse F_i
// the optimal x can form a face, and only the optimal value and the certificate are unique).
void expect_solves_known_pair(const KnownPair& kp, const Settings& s, const std::string& what,
                              bool check_x = true) {
  const auto r = coevo::sdp::solve(kp.p, s);
  ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
  const double ref = kp.p.c.dot(kp.x);
  EXPECT_LE(std::abs(r.info.primal_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
  EXPECT_LE(std::abs(r.info.dual_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
  if (check_x) {
    EXPECT_LE((r.x - kp.x).norm(), 1e-5 * (1.0 + kp.x.norm())) << what;
  }
  const auto c = coevo::sdp::check_solution(kp.p, r.x, r.Y, &r.X);
  EXPECT_GE(c.min_lambda_Y, 0.0) << what;
  EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
  EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
  EXPECT_LE(c.rel_gap, 1e-7) << what;
  EXPECT_LE(c.slack_residual, 1e-8) << what;
}

TEST(SdpSolver, RandomKnownOptimalPairs) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto kp = random_known_pair(seed, 8 + static_cast<int>(seed), {4, 5, 3}, 4, 0.5);
    expect_solves_known_pair(kp, Settings{}, "seed " + std::to_string(seed));
  }
}

// The same interior-point method instantiated for long double (detail::Ipm<long double>, issue 16
// item 1), one run from CSDP's start without Solver's restart or re-solve: it must reach the known
// optimal pair to the same tolerances as the double Solver, with data, iterates, Schur matrix and
// factorisations all in long double.
TEST(SdpIpmTemplate, LongDoubleInstantiationReachesKnownOptimalPairs) {
  using LongIpm = coevo::sdp::detail::Ipm<long double>;
  static_assert(std::is_same_v<LongIpm::Mat::Scalar, long double>);
  static_assert(std::is_same_v<LongIpm::Term::Mat::Scalar, long double>);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto kp = random_known_pair(seed, 8 + static_cast<int>(seed), {4, 5, 3}, 4, 0.5);
    const std::string what = "seed " + std::to_string(seed);
    LongIpm w;
    w.build(kp.p);
    w.original = kp.p;
    coevo::sdp::Result r;
    w.run(Settings{}, r);
    ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
    const double ref = kp.p.c.dot(kp.x);
    EXPECT_LE(std::abs(r.info.primal_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
    EXPECT_LE(std::abs(r.info.dual_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
    EXPECT_LE((r.x - kp.x).norm(), 1e-5 * (1.0 + kp.x.norm())) << what;
    const auto c = coevo::sdp::check_solution(kp.p, r.x, r.Y, &r.X);  // from the double data
    EXPECT_GE(c.min_lambda_Y, 0.0) << what;
    EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
    EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
    EXPECT_LE(c.rel_gap, 1e-7) << what;
  }
  // and the closed form: x* = 1, Y* = [1 -1; -1 1] / 2
  LongIpm w;
  const Problem p = closed_form_2x2();
  w.build(p);
  w.original = p;
  coevo::sdp::Result r;
  w.run(Settings{}, r);
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_NEAR(r.x(0), 1.0, 1e-7);
  EXPECT_NEAR(r.Y.blocks[0](0, 1), -0.5, 1e-7);
}

// Ipm<binary128> with Solver's own policy (IpmPolicy{}: CSDP's start, no rounded-pair acceptance),
// one run: the planted optimal pairs again, with data, iterates, Schur matrix and factorisations in
// binary128 (the re-solve's scalar), the answer checked from the double data.
TEST(SdpIpmTemplate, Binary128InstantiationReachesKnownOptimalPairs) {
  if (!coevo::sdp::detail::kHasBinary128) GTEST_SKIP() << "no binary128 type on this compiler";
  using QuadIpm = coevo::sdp::detail::Ipm<coevo::sdp::detail::binary128>;
  static_assert(std::is_same_v<QuadIpm::Mat::Scalar, coevo::sdp::detail::binary128>);
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto kp = random_known_pair(seed, 8 + static_cast<int>(seed), {4, 5, 3}, 4, 0.5);
    const std::string what = "seed " + std::to_string(seed);
    QuadIpm w;
    w.build(kp.p);
    w.original = kp.p;
    coevo::sdp::Result r;
    w.run(Settings{}, r);
    ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
    const double ref = kp.p.c.dot(kp.x);
    EXPECT_LE(std::abs(r.info.primal_objective - ref), 1e-7 * std::max(1.0, std::abs(ref))) << what;
    EXPECT_LE((r.x - kp.x).norm(), 1e-5 * (1.0 + kp.x.norm())) << what;
    const auto c = coevo::sdp::check_solution(kp.p, r.x, r.Y, &r.X);  // from the double data
    EXPECT_GE(c.min_lambda_Y, 0.0) << what;
    EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
    EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
    EXPECT_LE(c.rel_gap, 1e-7) << what;
  }
}

// The re-solve's acceptance: with accept_rounded the returned pair is the rounded one that passed,
// so Info agrees with an independent check of that pair (not with the iterate in binary128), and
// a run that cannot get there (max_iter 3) is no answer (never Solved, nor AlmostSolved).
TEST(SdpResolvePolicy, AcceptsOnlyTheCheckedRoundedPair) {
  const auto kp = random_known_pair(2, 10, {4, 5, 3}, 4, 0.5);
  const auto q = coevo::sdp::detail::solve_in_quad_precision(kp.p, 10.0, 10.0, Settings{});
  ASSERT_TRUE(q.accepted) << q.why;
  EXPECT_EQ(q.result.status, Status::Solved);
  const auto c = coevo::sdp::check_solution(kp.p, q.result.x, q.result.Y, &q.result.X);
  EXPECT_EQ(q.result.info.rel_gap, c.rel_gap);
  EXPECT_EQ(q.result.info.primal_infeasibility, coevo::sdp::detail::checked_primal_error(c));
  EXPECT_EQ(q.result.info.dual_infeasibility, c.dual_equation_residual);
  EXPECT_NE(q.why.find("rounded pair"), std::string::npos) << q.why;
  Settings three;
  three.max_iter = 3;
  const auto s = coevo::sdp::detail::solve_in_quad_precision(kp.p, 10.0, 10.0, three);
  EXPECT_FALSE(s.accepted) << s.why;
  EXPECT_NE(s.result.status, Status::Solved) << s.why;
  EXPECT_NE(s.result.status, Status::AlmostSolved) << s.why;
}

// A known pair whose solution is `scale` times larger than the data suggest: x* and X* of
// random_known_pair are multiplied by `scale`, and F_m is rebuilt as
// (X* + F_0 - sum_{i<m} x*_i F_i) / x*_m with an O(1) random F_0. So every F_i stays O(1) and the
// pair stays optimal, but CSDP's start (scaled by the data) is ~`scale` times too small. That is
// the situation of SDPLIB hinf2 (docs/sdp.md).
KnownPair large_known_pair(unsigned seed, int m, std::vector<int> dense_sizes, double scale) {
  KnownPair kp = random_known_pair(seed, m, std::move(dense_sizes), 0, 1.0);
  std::mt19937 gen(seed + 1000);
  std::normal_distribution<double> N(0.0, 1.0);
  kp.x *= scale;
  for (auto& B : kp.X.blocks) B *= scale;
  auto& P = kp.p;
  P.F[0].clear();
  P.F[static_cast<std::size_t>(m)].clear();
  coevo::sdp::BlockMatrix F0 = coevo::sdp::BlockMatrix::zeros(P.blocks);
  for (auto& B : F0.blocks) {
    for (coevo::Index a = 0; a < B.rows(); ++a)
      for (coevo::Index b = a; b < B.cols(); ++b) B(a, b) = B(b, a) = N(gen);
  }
  coevo::Vec xm = kp.x;
  xm(m - 1) = 0.0;
  const auto S = coevo::sdp::primal_slack(P, xm, false);  // sum_{i<m} x*_i F_i (F_m and F_0 are empty)
  for (std::size_t k = 0; k < P.blocks.size(); ++k) {
    const coevo::Mat Fm = (kp.X.blocks[k] + F0.blocks[k] - S.blocks[k]) / kp.x(m - 1);
    const auto n = P.blocks[k].size;
    for (coevo::Index a = 0; a < n; ++a)
      for (coevo::Index b = a; b < n; ++b) {
        P.add_entry(m, static_cast<coevo::Index>(k), a, b, Fm(a, b));
        P.add_entry(0, static_cast<coevo::Index>(k), a, b, F0.blocks[k](a, b));
      }
  }
  P.c(m - 1) = coevo::sdp::inner(P, m, kp.Y);
  return kp;
}

TEST(SdpSolver, SolutionFarLargerThanTheStartIsReachedByTheRestart) {
  // Planted pairs 1e5 times larger than the data-scaled start (on 2026-12-13 these seeds stalled
  // from CSDP's start at values far from the planted one, docs/sdp.md). The restart from the
  // observed size must fire and reach the planted value, with a pair that the independent check
  // accepts.
  for (unsigned seed : {2u, 3u, 5u}) {
    const auto kp = large_known_pair(seed, 6, {4, 3}, 1e5);
    const std::string what = "seed " + std::to_string(seed);
    const auto r = coevo::sdp::solve(kp.p, Settings{});
    ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved) << what << ": " << r.message;
    EXPECT_NE(r.message.find("restarted"), std::string::npos) << what << ": " << r.message;
    const double ref = kp.p.c.dot(kp.x);
    const auto c = coevo::sdp::check_solution(kp.p, r.x, r.Y, &r.X);
    EXPECT_LE(std::abs(c.primal_objective - ref), 1e-6 * std::max(1.0, std::abs(ref))) << what;
    EXPECT_LE(std::abs(c.dual_objective - ref), 1e-6 * std::max(1.0, std::abs(ref))) << what;
    double y_norm = 0.0;  // Y passed the solver's Cholesky; its eigenvalues carry rounding ~eps ||Y||
    for (const auto& B : r.Y.blocks) y_norm += B.squaredNorm();
    EXPECT_GE(c.min_lambda_Y, -coevo::test::exact_algebra * (1.0 + std::sqrt(y_norm))) << what;
    EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
    EXPECT_LE(c.dual_equation_residual, 1e-6) << what;
    Settings off;  // the switch: no second solve
    off.restart_on_growth = false;
    EXPECT_EQ(coevo::sdp::solve(kp.p, off).message.find("restarted"), std::string::npos) << what;
  }
}

// Worst independently recomputed relative error of a returned pair (certificate.hpp).
double worst_checked_error(const Problem& p, const coevo::sdp::Result& r) {
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  return std::max({c.slack_residual, c.primal_cone_violation, c.dual_cone_violation, c.dual_equation_residual,
                   c.rel_gap});
}

// Issue 17 item 3: a restart whose pair is better than the first run's must not be thrown away
// because it, too, did not end optimal; every iteration of every run (double, restart, quad
// re-solve) is counted; the message lists the runs and says which one is returned. The class:
// planted pairs 1e5..1e8 times larger than CSDP's start (large_known_pair), where the first run
// stalls and the restart fires, ending optimal, almost optimal or stalled again.
TEST(SdpSolver, RestartKeepsTheBestCheckedPairAndCountsEveryRun) {
  int restarted = 0, both_failed = 0;
  for (double scale : {1e5, 1e6, 1e7, 1e8, 1e9})
    for (unsigned seed : {2u, 3u, 5u, 7u, 11u}) {
      const auto kp = large_known_pair(seed, 6, {4, 3}, scale);
      const std::string what = "scale " + std::to_string(scale) + " seed " + std::to_string(seed);
      Settings first_only;
      first_only.restart_on_growth = false;
      first_only.quad_precision_on_failure = false;
      first_only.hsd_on_failure = false;  // (the binary128 embedding is a run of its own, not a restart)
      const auto r1 = coevo::sdp::solve(kp.p, first_only);
      Settings no_quad = first_only;
      no_quad.restart_on_growth = true;
      int calls = 0, last = -1;
      no_quad.callback = [&](const coevo::sdp::IterationInfo& ii) {
        ++calls;
        EXPECT_GE(ii.iteration, last) << what << ": the numbering goes on over the runs";
        last = ii.iteration;
        return true;
      };
      const auto r = coevo::sdp::solve(kp.p, no_quad);
      EXPECT_EQ(r.info.iterations, last) << what << ": " << r.message;
      if (r.message.find(") restart from a") == std::string::npos) {  // (a run list may name facial reduction only)
        EXPECT_EQ(r.info.iterations, r1.info.iterations) << what;  // no restart: the same runs
        continue;
      }
      ++restarted;
      // (the restart follows the double run, or the facial reduction runs whose face was not found
      // or refused: docs/sdp.md, "QAP: the face before the restart")
      EXPECT_TRUE(r.message.find("(2) restart from a") != std::string::npos ||
                  r.message.find("(2) facial reduction 1: auxiliary problem") != std::string::npos)
          << what << ": " << r.message;
      EXPECT_NE(r.message.find("returned: run ("), std::string::npos) << what << ": " << r.message;
      EXPECT_GT(r.info.iterations, r1.info.iterations) << what << ": the restart's iterations are counted";
      int run_count = 1;
      for (auto at = r.message.find(" restart from a"); at != std::string::npos;
           at = r.message.find(" restart from a", at + 1))
        ++run_count;
      for (auto at = r.message.find(") facial reduction "); at != std::string::npos;
           at = r.message.find(") facial reduction ", at + 1))
        ++run_count;  // (its auxiliary and reduced runs)
      EXPECT_EQ(calls, r.info.iterations + run_count) << what << ": iterates 0..k of each run";
      // The returned pair is never worse, by the independent check, than the first run's alone.
      EXPECT_LE(worst_checked_error(kp.p, r), worst_checked_error(kp.p, r1)) << what << ": " << r.message;
      if (!coevo::is_usable(r.status) && !coevo::is_usable(r1.status)) ++both_failed;
      // With the quad re-solve on, its iterations are counted too: on top of the double runs'
      // (facial reduction off in both: on tiny problems it runs after the re-solve, so with the
      // re-solve on it may not run at all).
      Settings double_only = no_quad;
      double_only.facial_reduction = coevo::sdp::FacialReduction::Off;
      double_only.callback = nullptr;
      const auto rd = coevo::sdp::solve(kp.p, double_only);
      Settings all;
      all.facial_reduction = coevo::sdp::FacialReduction::Off;
      int last_all = -1;
      all.callback = [&](const coevo::sdp::IterationInfo& ii) {
        last_all = std::max(last_all, ii.iteration);
        return true;
      };
      const auto ra = coevo::sdp::solve(kp.p, all);
      EXPECT_EQ(ra.info.iterations, last_all) << what << ": " << ra.message;
      EXPECT_GE(ra.info.iterations, rd.info.iterations) << what;
    }
  EXPECT_GE(restarted, 5) << "the class must exercise the restart";
  std::cout << "[ info ] restarts: " << restarted << ", of which both runs failed: " << both_failed << "\n";
}

// Issue 17 item 2 (the API side of an SDPA file with an empty F_i, which the reader refuses): a
// variable whose constraint matrix is zero. With c_i != 0, (D)'s equation <F_i, Y> = c_i has no
// solution: dual infeasible, certificate x = -e_i / c_i (sum x_j F_j = 0 ⪰ 0, c'x = -1), checked
// independently. With c_i = 0, x_i is free and irrelevant: the answer is that of the problem
// without it (the closed form min x s.t. [x 1; 1 x] ⪰ 0, x* = 1). For each position of the zero
// F_i among the variables.
TEST(SdpSolver, ZeroConstraintMatrixIsClassifiedExactly) {
  for (int pos = 0; pos < 3; ++pos)
    for (double ci : {0.0, 2.5, -0.5}) {
      Problem p;
      const auto b = p.add_block(BlockKind::Dense, 2);
      coevo::Index used = -1;
      for (int k = 0; k < 3; ++k) {
        if (k == pos) {
          p.add_variable(ci);  // F_k+1 = 0
        } else if (used < 0) {
          used = p.add_variable(1.0);
          p.add_entry(used, b, 0, 0, 1.0);
          p.add_entry(used, b, 1, 1, 1.0);
        } else {
          const auto j = p.add_variable(0.0);  // x_j pinned by the second block below
          const auto b2 = p.add_block(BlockKind::Diagonal, 2);
          p.add_entry(j, b2, 0, 0, 1.0);
          p.add_entry(j, b2, 1, 1, -1.0);
        }
      }
      p.add_entry(0, b, 0, 1, -1.0);
      const std::string what = "zero F_" + std::to_string(pos + 1) + ", c = " + std::to_string(ci);
      const auto r = coevo::sdp::solve(p, Settings{});
      std::cout << "[ info ] " << what << ": " << coevo::to_string(r.status) << ", " << r.info.iterations
                << " iterations: " << r.message << "\n";
      if (ci != 0.0) {
        ASSERT_EQ(r.status, Status::DualInfeasible) << what << ": " << r.message;
        const auto chk = coevo::sdp::check_dual_infeasibility(p, r.certificate_x);
        EXPECT_TRUE(chk.valid(1e-12)) << what << ": c'x " << chk.c_dot_x << ", lambda_min " << chk.lambda_min;
      } else {
        ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
        const auto chk = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
        EXPECT_NEAR(chk.primal_objective, 1.0, 1e-7) << what;
        EXPECT_NEAR(chk.dual_objective, 1.0, 1e-7) << what;
      }
    }
}

// Every F_i zero (an SDPA file with entries for F_0 only). With F_0 = -I, (P) is feasible
// (X = I for every x) and unbounded along c: dual infeasible. With c = 0 as well every x is
// optimal with value 0.
TEST(SdpSolver, AllConstraintMatricesZero) {
  for (double c1 : {1.0, 0.0}) {
    Problem p;
    const auto b = p.add_block(BlockKind::Dense, 2);
    p.add_variable(c1);
    p.add_variable(0.0);
    p.add_entry(0, b, 0, 0, -1.0);
    p.add_entry(0, b, 1, 1, -1.0);
    const auto r = coevo::sdp::solve(p, Settings{});
    std::cout << "[ info ] all F_i = 0, c_1 = " << c1 << ": " << coevo::to_string(r.status) << ": " << r.message << "\n";
    if (c1 != 0.0) {
      ASSERT_EQ(r.status, Status::DualInfeasible) << r.message;
      EXPECT_TRUE(coevo::sdp::check_dual_infeasibility(p, r.certificate_x).valid(1e-12));
    } else {
      ASSERT_EQ(r.status, Status::Solved) << r.message;
      const auto chk = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
      EXPECT_NEAR(chk.primal_objective, 0.0, 1e-8);
      EXPECT_NEAR(chk.dual_objective, 0.0, 1e-8);
    }
  }
}

// Issue 17 item 4 (library side): an answer that meets the tolerances only at reduced accuracy
// (x reduced_factor) is AlmostSolved, never NumericalError or Stalled, and its message says which
// tolerance was met at full and which only at reduced accuracy. Checked against check_solution's
// numbers (recomputed from the data) on the planted pairs far from the start, where the double
// method ends in every status (quad re-solve off, so the double outcome is what is returned).
TEST(SdpSolver, ReducedAccuracyIsAlmostSolvedAndSaysWhichToleranceWasMet) {
  int almost = 0, failed = 0;
  for (double scale : {1e5, 1e6, 1e7, 1e8, 1e9})
    for (unsigned seed : {2u, 3u, 5u, 7u, 11u, 13u})
      for (bool restart : {false, true}) {
        const auto kp = large_known_pair(seed, 6, {4, 3}, scale);
        Settings st;
        st.quad_precision_on_failure = false;
        st.hsd_on_failure = false;  // (the binary128 embedding would turn some into Solved)
        st.restart_on_growth = restart;
        const auto r = coevo::sdp::solve(kp.p, st);
        const std::string what = "scale " + std::to_string(scale) + " seed " + std::to_string(seed) +
                                 (restart ? " restart" : "") + ": " + r.message;
        const auto c = coevo::sdp::check_solution(kp.p, r.x, r.Y, &r.X);
        // the solver's three measures, recomputed: primal residual, dual equations, objective gap
        const double worst = std::max({c.slack_residual / st.eps_feas, c.dual_equation_residual / st.eps_feas,
                                       c.rel_gap / st.eps_gap});
        if (r.status == Status::AlmostSolved) {
          ++almost;
          EXPECT_LE(worst, 1.01 * st.reduced_factor) << what;
          EXPECT_NE(r.message.find("solved to reduced accuracy (tolerances x100)"), std::string::npos) << what;
          EXPECT_NE(r.message.find(" only"), std::string::npos) << what;
          EXPECT_NE(r.message.find("relative gap "), std::string::npos) << what;
        } else if (r.status == Status::Stalled || r.status == Status::NumericalError) {
          ++failed;
          EXPECT_GT(worst, 0.99 * st.reduced_factor) << what << ": a failure status on a reduced-accuracy answer";
        }
      }
  EXPECT_GE(almost, 3) << "the class must produce reduced-accuracy answers";
  EXPECT_GE(failed, 3) << "and failures";
  std::cout << "[ info ] AlmostSolved " << almost << ", Stalled/NumericalError " << failed << " of 60 solves\n";
}

using coevo::test::control_type_lmi;  // (control_generator.hpp)

// Issue 17 item 4: control-type LMIs larger than control3 (blocks 40 + 20, m = 231, control4's
// size) ended AlmostSolved ("reduced accuracy": gap 6e-8 .. 2e-7, the dual residual stuck at ~3e-7
// as on control3 before its extended-precision endgame, which their size excluded; main at 2239ef7
// on four instances of this generator, 2026-12-22). Now the extended Schur matrix is allowed up to
// 1.5e8 flops, for at most 4 iterations above the old cap. Every seed must end with a usable
// answer whose pair checks out from the data (X = sum x_i F_i - F_0 and Y positive semidefinite,
// dual equations, objective gap: weak duality then bounds the error of the value by the gap);
// optimal ones at 1e-8. Seeds 2 and 6 end optimal in double (2026-12-22); since the binary128
// endgame (Settings::extended_endgame, Ipm<binary128> warm-started from the AlmostSolved pair,
// 2026-12-23) the other four do too, with 1-3 binary128 iterations: all 6 must end optimal.
TEST(SdpSolver, ControlTypeLmiOfControl4SizeEndsOptimal) {
  int optimal = 0;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const Problem p = control_type_lmi(20, seed);
    ASSERT_EQ(p.num_variables(), 231);
    const std::string what = "n = 20, seed " + std::to_string(seed);
    const auto r = coevo::sdp::solve(p, Settings{});
    std::cout << "[ info ] control-type " << what << ": " << coevo::to_string(r.status) << ", "
              << r.info.iterations << " iterations, c'x = " << r.info.primal_objective << ": " << r.message << "\n";
    ASSERT_TRUE(r.status == Status::Solved || r.status == Status::AlmostSolved) << what << ": " << r.message;
    const double tol = r.status == Status::Solved ? 1e-8 : 1e-6;
    if (r.status == Status::Solved) ++optimal;
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    EXPECT_LE(c.rel_gap, tol) << what;
    EXPECT_LE(c.dual_equation_residual, tol) << what;
    EXPECT_LE(c.slack_residual, tol) << what;
    EXPECT_LE(c.primal_cone_violation, tol) << what;
    EXPECT_GE(c.min_lambda_Y, -1e-12) << what;
  }
  EXPECT_EQ(optimal, 6);
}

TEST(SdpSolver, EverySchurKernelGivesTheKnownPair) {
  // Dense F_i (F1 kernel by cost) and very sparse F_i (F3 by cost), each forced through all three.
  for (double density : {1.0, 0.15}) {
    const auto kp = random_known_pair(42, 14, {6, 4}, 3, density);
    for (auto kern : {coevo::sdp::SchurKernel::Auto, coevo::sdp::SchurKernel::Dense,
                      coevo::sdp::SchurKernel::Mixed, coevo::sdp::SchurKernel::Sparse,
                      coevo::sdp::SchurKernel::LowRank}) {
      Settings s;
      s.schur_kernel = kern;
      expect_solves_known_pair(
          kp, s, "density " + std::to_string(density) + " kernel " + std::to_string(static_cast<int>(kern)),
          density == 1.0);
    }
  }
}

// (P) infeasible: X = diag(x - 1, -x - 1) ⪰ 0 needs x >= 1 and x <= -1; Y = I / 2 certifies it.
// A 3x3 dense block carries the data, with a coupling entry that keeps it non-diagonal.
TEST(SdpSolver, SmallPrimalInfeasible) {
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 3);
  const auto l = p.add_block(BlockKind::Diagonal, 1);
  const auto i = p.add_variable(1.0);
  const auto j = p.add_variable(0.5);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(i, b, 1, 1, -1.0);
  p.add_entry(j, b, 2, 2, 1.0);
  p.add_entry(j, b, 0, 2, 0.3);
  p.add_entry(j, l, 0, 0, 1.0);
  p.add_entry(0, b, 0, 0, 1.0);
  p.add_entry(0, b, 1, 1, 1.0);
  const auto r = coevo::sdp::solve(p);
  ASSERT_EQ(r.status, Status::PrimalInfeasible) << r.message;
  const auto cert = coevo::sdp::check_primal_infeasibility(p, r.certificate_Y);
  EXPECT_TRUE(cert.valid(1e-7)) << cert.f0_dot_y << " " << cert.equation_residual << " "
                                << cert.lambda_min;
}

// (D) infeasible: <I, Y> = -1 with Y ⪰ 0 is impossible; x = 1 (F_1 = I, c_1 = -1) certifies it.
// Feasible, with the solution far from the data scale: min x1 + x2 s.t. a x1 - 1 >= 0 and
// b x2 >= 0 (two LP blocks), so x* = (1/a, 0) and the value is 1/a (closed form); (D) has Y* = (1/a, 1/b).
// On the way the dual objective grows to 1/a while ||(<F_i, Y>)|| / <F_0, Y> ~ a is small relative
// to max ||F_i|| = b: a Farkas test relative to the data scale alone would call it primal infeasible
// (the integrator's bounded-real SDP with P scaled by 1000 was such a false claim).
TEST(SdpSolver, FeasibleFarFromTheDataScaleIsNotCalledInfeasible) {
  for (const double a : {1e-7, 1e-9}) {
    const double b = 1e4;
    Problem p;
    const auto b1 = p.add_block(BlockKind::Diagonal, 1);
    const auto b2 = p.add_block(BlockKind::Diagonal, 1);
    const auto i1 = p.add_variable(1.0);
    const auto i2 = p.add_variable(1.0);
    p.add_entry(0, b1, 0, 0, 1.0);
    p.add_entry(i1, b1, 0, 0, a);
    p.add_entry(i2, b2, 0, 0, b);
    const auto r = coevo::sdp::solve(p);
    EXPECT_NE(r.status, Status::PrimalInfeasible) << "a = " << a << ": " << r.message;
    ASSERT_EQ(r.status, Status::Solved) << "a = " << a << ": " << r.message;
    EXPECT_NEAR(r.info.primal_objective * a, 1.0, 1e-7);
    const auto chk = coevo::sdp::check_solution(p, r.x, r.Y);
    EXPECT_NEAR(chk.dual_objective * a, 1.0, 1e-7);
    EXPECT_GE(chk.min_lambda_Y, 0.0);
  }
}

TEST(SdpSolver, SmallDualInfeasible) {
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 2);
  const auto l = p.add_block(BlockKind::Diagonal, 2);
  const auto i = p.add_variable(-1.0);
  const auto j = p.add_variable(0.0);
  p.add_entry(i, b, 0, 0, 1.0);
  p.add_entry(i, b, 1, 1, 1.0);
  p.add_entry(i, l, 0, 0, 1.0);
  p.add_entry(i, l, 1, 1, 1.0);
  p.add_entry(j, b, 0, 1, 1.0);
  p.add_entry(j, l, 0, 0, 1.0);
  p.add_entry(j, l, 1, 1, -1.0);
  p.add_entry(0, b, 0, 1, 2.0);
  p.add_entry(0, l, 1, 1, 3.0);
  const auto r = coevo::sdp::solve(p);
  ASSERT_EQ(r.status, Status::DualInfeasible) << r.message;
  const auto cert = coevo::sdp::check_dual_infeasibility(p, r.certificate_x);
  EXPECT_TRUE(cert.valid(1e-7)) << cert.c_dot_x << " " << cert.lambda_min;
}

TEST(SdpSolver, InvalidSettingsAndMissingSetupThrow) {
  Settings s;
  s.eps_gap = -1;
  coevo::sdp::Solver solver(s);
  solver.setup(closed_form_2x2());
  try {
    (void)solver.solve();
    ADD_FAILURE() << "no throw";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("eps_gap"), std::string::npos) << e.what();
  }
  coevo::sdp::Solver fresh;
  EXPECT_THROW((void)fresh.solve(), coevo::invalid_input);
  Problem bad = closed_form_2x2();
  bad.F[1].push_back({0, 1, 0, 1.0});  // row > col
  EXPECT_THROW(fresh.setup(bad), coevo::invalid_input);
}

TEST(SdpSolver, LogCallbackAndLimits) {
  std::ostringstream log;
  int calls = 0;
  Settings s;
  s.verbose = true;
  s.log = &log;
  s.callback = [&](const coevo::sdp::IterationInfo& ii) {
    EXPECT_EQ(ii.iteration, calls);
    ++calls;
    return true;
  };
  const auto kp = random_known_pair(7, 10, {4, 3}, 2, 0.5);
  const auto r = coevo::sdp::solve(kp.p, s);
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_EQ(calls, r.info.iterations + 1);
  EXPECT_NE(log.str().find("rel-gap"), std::string::npos);

  Settings quiet;
  quiet.max_iter = 2;
  const auto r2 = coevo::sdp::solve(kp.p, quiet);
  EXPECT_EQ(r2.status, Status::MaxIterations) << r2.message;
  EXPECT_EQ(r2.info.iterations, 2);
  EXPECT_STREQ(coevo::sdp::status_code(r2.status), "max_iterations");

  Settings fast;
  fast.time_limit_s = 1e-12;
  const auto r3 = coevo::sdp::solve(kp.p, fast);
  EXPECT_EQ(r3.status, Status::TimeLimit) << r3.message;
}

// Issue 16 item 5: a callback returning false stops the solve at that iterate with
// Status::Interrupted ("interrupted"), in the double run and in the quad re-solve alike, and
// nothing runs after it (no restart, no re-solve: the callback is not called again).
TEST(SdpSolver, CallbackReturningFalseInterrupts) {
  const auto kp = random_known_pair(7, 10, {4, 3}, 2, 0.5);
  for (int stop_at : {0, 3}) {
    Settings s;
    int calls = 0, last = -1;
    s.callback = [&](const coevo::sdp::IterationInfo& ii) {
      ++calls;
      last = ii.iteration;
      return ii.iteration < stop_at;
    };
    const auto r = coevo::sdp::solve(kp.p, s);
    EXPECT_EQ(r.status, Status::Interrupted) << r.message;
    EXPECT_STREQ(coevo::sdp::status_code(r.status), "interrupted");
    EXPECT_EQ(calls, stop_at + 1);
    EXPECT_EQ(last, stop_at);
    EXPECT_EQ(r.info.iterations, stop_at) << r.message;
    EXPECT_NE(r.message.find("callback"), std::string::npos) << r.message;
  }
  // The quad re-solve alone: interrupted at its third iterate, never accepted.
  Settings q;
  int qcalls = 0;
  q.callback = [&](const coevo::sdp::IterationInfo&) { return ++qcalls < 3; };
  const auto out = coevo::sdp::detail::solve_in_quad_precision(kp.p, 10.0, 10.0, q);
  EXPECT_TRUE(out.interrupted) << out.why;
  EXPECT_FALSE(out.accepted) << out.why;
  EXPECT_EQ(qcalls, 3) << out.why;
}

}  // namespace

namespace {

// LMI shaped like the certificate module's: a symmetric matrix variable P (n(n+1)/2 elementary
// matrices E_ij as the x_i), min tr P s.t. P ⪰ I and -(A'P + PA) ⪰ I with A = -a I. Then
// -(A'P + PA) = 2a P, so P ⪰ max(1, 1/(2a)) I and the optimum is tr P* = n max(1, 1/(2a)),
// P* = max(1, 1/(2a)) I. Solved through the automatic and the forced sparse (F3) Schur kernel.
TEST(SdpSolver, LyapunovLmiWithElementaryMatrixVariables) {
  const int n = 6;
  const double a = 0.25;
  Problem p;
  const auto b1 = p.add_block(BlockKind::Dense, n);
  const auto b2 = p.add_block(BlockKind::Dense, n);
  for (int r = 0; r < n; ++r) {
    p.add_entry(0, b1, r, r, 1.0);
    p.add_entry(0, b2, r, r, 1.0);
  }
  for (int r = 0; r < n; ++r)
    for (int s = r; s < n; ++s) {
      const auto i = p.add_variable(r == s ? 1.0 : 0.0);  // tr P picks the diagonal
      p.add_entry(i, b1, r, s, 1.0);                       // P
      p.add_entry(i, b2, r, s, 2.0 * a);                   // -(A'E + EA) = 2a E
    }
  for (auto kern : {coevo::sdp::SchurKernel::Auto, coevo::sdp::SchurKernel::Sparse,
                    coevo::sdp::SchurKernel::LowRank}) {
    Settings s;
    s.schur_kernel = kern;
    const auto r = coevo::sdp::solve(p, s);
    ASSERT_EQ(r.status, Status::Solved) << r.message;
    const double level = std::max(1.0, 1.0 / (2.0 * a));
    EXPECT_NEAR(r.info.primal_objective, n * level, 1e-7 * n * level);
    const auto P = coevo::sdp::primal_slack(p, r.x, false).blocks[0];
    EXPECT_LE((P - level * coevo::Mat::Identity(n, n)).norm(), 1e-6);
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y);
    EXPECT_GE(c.min_lambda_X, -1e-8);
  }
}

}  // namespace

namespace {

// Discrete Lyapunov (Stein) LMI with congruence-shaped constraint matrices, as the compiled
// light-touch LMIs have: the variables are the entries of a symmetric P (basis E_pq + E_qp) and
// F_pq = B_pq - A'B_pq A on the second block has rank <= 4 on a support of a few rows (A sparse).
//   min tr P  s.t.  P ⪰ I,  P - A'PA ⪰ I.
// Closed form: any feasible P has P - A'PA = Q ⪰ I, so P = sum_k A'^k Q A^k ⪰ sum_k A'^k A^k = P*,
// the solution of P - A'PA = I (Kronecker solve here): tr P* is the optimum and P* the minimiser.
// Solved through every Schur kernel, each against the same closed form.
TEST(SdpSolver, SteinLmiWithCongruenceShapedMatricesMatchesClosedForm) {
  const int n = 9;
  coevo::Mat A = coevo::Mat::Zero(n, n);  // sparse, spectral radius < 1
  for (int r = 0; r < n; ++r) {
    A(r, r) = 0.3 + 0.05 * r;
    A(r, (r + 1) % n) = 0.25;
    if (r % 3 == 0) A(r, (r + 4) % n) = -0.2;
  }
  // P* from (I - A' (x) A') vec(P) = vec(I): (A'PA)_ij = sum_kl A_ki P_kl A_lj
  coevo::Mat K = coevo::Mat::Identity(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (int l = 0; l < n; ++l) K(i + n * j, k + n * l) -= A(k, i) * A(l, j);
  const coevo::Vec vecI = coevo::Mat::Identity(n, n).reshaped();
  const coevo::Vec vecP = K.colPivHouseholderQr().solve(vecI);
  const coevo::Mat Pstar = vecP.reshaped(n, n);
  const double optimum = Pstar.trace();

  Problem p;
  const auto b1 = p.add_block(BlockKind::Dense, n);
  const auto b2 = p.add_block(BlockKind::Dense, n);
  for (int r = 0; r < n; ++r) {
    p.add_entry(0, b1, r, r, 1.0);
    p.add_entry(0, b2, r, r, 1.0);
  }
  for (int q = 0; q < n; ++q)
    for (int r = 0; r <= q; ++r) {
      const auto i = p.add_variable(r == q ? 1.0 : 0.0);  // tr P
      coevo::Mat B = coevo::Mat::Zero(n, n);
      B(r, q) = B(q, r) = 1.0;
      const coevo::Mat F = B - A.transpose() * B * A;
      p.add_entry(i, b1, r, q, 1.0);
      for (int u = 0; u < n; ++u)
        for (int v = u; v < n; ++v)
          if (F(u, v) != 0.0) p.add_entry(i, b2, u, v, F(u, v));
    }
  // The same matrices described as symmetrised outer products (Problem::factors), pool
  // [e_0 .. e_{n-1}, A'e_0 .. A'e_{n-1}]: F_rq = w sym(e_r, e_q) on block 1 and
  // w sym(e_r, e_q) - w sym(A'e_r, A'e_q) on block 2 (w = 1 on the diagonal, 2 off it).
  Problem pf = p;
  std::vector<coevo::Triplet> tv;
  for (int r = 0; r < n; ++r) {
    tv.emplace_back(r, r, 1.0);
    for (int u = 0; u < n; ++u)
      if (A(r, u) != 0.0) tv.emplace_back(u, n + r, A(r, u));  // column n + r = A' e_r
  }
  for (auto blk : {b1, b2}) {
    coevo::sdp::BlockFactors bf;
    bf.block = blk;
    bf.V.resize(n, 2 * n);
    bf.V.setFromTriplets(tv.begin(), tv.end());
    bf.terms.resize(static_cast<std::size_t>(pf.num_variables() + 1));
    int i = 1;
    for (int q = 0; q < n; ++q)
      for (int r = 0; r <= q; ++r, ++i) {
        const double w = r == q ? 1.0 : 2.0;
        bf.terms[static_cast<std::size_t>(i)].push_back({r, q, w});
        if (blk == b2) bf.terms[static_cast<std::size_t>(i)].push_back({n + r, n + q, -w});
      }
    pf.factors.push_back(std::move(bf));
  }
  struct Case {
    const Problem* problem;
    coevo::sdp::SchurKernel kernel;
    const char* name;
  };
  const std::vector<Case> cases = {
      {&p, coevo::sdp::SchurKernel::Auto, "auto"},       {&p, coevo::sdp::SchurKernel::Dense, "dense"},
      {&p, coevo::sdp::SchurKernel::Mixed, "mixed"},     {&p, coevo::sdp::SchurKernel::Sparse, "sparse"},
      {&p, coevo::sdp::SchurKernel::LowRank, "lowrank"}, {&pf, coevo::sdp::SchurKernel::Auto, "factored auto"},
      {&pf, coevo::sdp::SchurKernel::Factored, "factored"}};
  for (const auto& cs : cases) {
    Settings s;
    s.schur_kernel = cs.kernel;
    const auto r = coevo::sdp::solve(*cs.problem, s);
    const std::string what = cs.name;
    ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
    EXPECT_NEAR(r.info.primal_objective, optimum, 1e-7 * optimum) << what;
    const auto P = coevo::sdp::primal_slack(p, r.x, false).blocks[0];
    EXPECT_LE((P - Pstar).norm(), 1e-5 * Pstar.norm()) << what;
    const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
    EXPECT_GE(c.min_lambda_X, -1e-8) << what;
    EXPECT_GE(c.min_lambda_Y, 0.0) << what;
    EXPECT_LE(c.dual_equation_residual, 1e-7) << what;
  }
  // A description that does not reproduce the entries is invalid input, named at setup.
  Problem bad = pf;
  bad.factors[1].terms[2][1].weight *= 1.001;
  coevo::sdp::Solver solver;
  EXPECT_THROW(solver.setup(bad), coevo::invalid_input);
}

}  // namespace

namespace {

// Independent acceptance of a returned pair at the default tolerances (1e-8), plus Cholesky of
// the returned X and Y in double.
void expect_checked_optimal(const Problem& p, const coevo::sdp::Result& r, double ref, double value_tol,
                            const std::string& what) {
  ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(std::abs(c.primal_objective - ref), value_tol * std::max(1.0, std::abs(ref))) << what;
  EXPECT_LE(std::abs(c.dual_objective - ref), value_tol * std::max(1.0, std::abs(ref))) << what;
  EXPECT_LE(c.rel_gap, 1e-8) << what;
  EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
  EXPECT_LE(c.slack_residual, 1e-8) << what;
  EXPECT_LE(c.primal_cone_violation, 1e-8) << what;
  for (std::size_t k = 0; k < p.blocks.size(); ++k) {
    if (p.blocks[k].kind == BlockKind::Diagonal) {
      EXPECT_GT(r.X.blocks[k].minCoeff(), 0.0) << what;
      EXPECT_GT(r.Y.blocks[k].minCoeff(), 0.0) << what;
    } else {
      EXPECT_EQ(Eigen::LLT<coevo::Mat>(r.X.blocks[k]).info(), Eigen::Success) << what << ": X block " << k;
      EXPECT_EQ(Eigen::LLT<coevo::Mat>(r.Y.blocks[k]).info(), Eigen::Success) << what << ": Y block " << k;
    }
  }
}

TEST(SdpQuadPrecision, SolvesPlantedPairsFromTheIdentity) {
  // The binary128 method alone (a second implementation of the method, dense and plain), on the
  // planted problems of RandomKnownOptimalPairs, LP blocks included.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const auto kp = random_known_pair(seed, 8 + static_cast<int>(seed), {4, 5, 3}, 4, 0.5);
    const auto q = coevo::sdp::detail::solve_in_quad_precision(kp.p, 10.0, 10.0, Settings{});
    const std::string what = "seed " + std::to_string(seed) + " (" + q.why + ")";
    ASSERT_TRUE(q.accepted) << what;
    expect_checked_optimal(kp.p, q.result, kp.p.c.dot(kp.x), 1e-7, what);
  }
}

TEST(SdpQuadPrecision, RejectsBadStartsAndKeepsTheIterationBudget) {
  const auto kp = random_known_pair(1, 9, {4, 5, 3}, 4, 0.5);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW((void)coevo::sdp::detail::solve_in_quad_precision(kp.p, bad, 1.0, Settings{}), coevo::invalid_input);
    EXPECT_THROW((void)coevo::sdp::detail::solve_in_quad_precision(kp.p, 1.0, bad, Settings{}), coevo::invalid_input);
  }
  // A start 1e12 times too large needs more than 5 iterations: the budget holds over all runs.
  Settings five;
  five.max_iter = 5;
  int calls = 0;
  five.callback = [&](const coevo::sdp::IterationInfo&) {
    ++calls;
    return true;
  };
  const auto q = coevo::sdp::detail::solve_in_quad_precision(kp.p, 1e12, 1e12, five);
  EXPECT_FALSE(q.accepted) << q.why;
  EXPECT_LE(q.iterations, 5) << q.why;
  EXPECT_LE(calls, 6) << q.why;  // iterates 0..5
  const auto full = coevo::sdp::detail::solve_in_quad_precision(kp.p, 1e12, 1e12, Settings{});
  EXPECT_TRUE(full.accepted) << full.why;
  EXPECT_GT(full.iterations, 5) << full.why;
}

TEST(SdpQuadPrecision, FinishesPlantedPairsThatStallInDouble) {
  // Planted pairs 1e6 and 1e7 times the data scale (large_known_pair): on 2026-12-13 the double
  // method stalled on each of these seeds (c'x off by 1.0-3.9) or ended AlmostSolved. The quad
  // re-solve must end them optimal, with a rounded pair that passes the independent check at 1e-8
  // and Cholesky in double. (Other seeds at 1e7 and every seed at 1e8 stay unsolved: their X has
  // eigenvalues ~1e7 beside ~1e-9 at a gap of 1e-8, which double cannot hold positive definite.)
  if (coevo::sdp::detail::quad_mantissa_bits() < 113) GTEST_SKIP() << "no binary128 type on this compiler";
  const std::vector<std::pair<double, unsigned>> cases = {{1e6, 2u}, {1e6, 7u}, {1e6, 11u}, {1e7, 3u}, {1e7, 7u}};
  for (const auto& [scale, seed] : cases) {
    const auto kp = large_known_pair(seed, 6, {4, 3}, scale);
    const std::string what = "scale " + std::to_string(scale) + " seed " + std::to_string(seed);
    Settings st;  // (the re-solve itself: without the orthogonal polish, which ends seed 11 in double)
    st.orthogonal_polish = false;
    const auto r = coevo::sdp::solve(kp.p, st);
    EXPECT_NE(r.message.find("113-bit re-solve"), std::string::npos) << what << ": " << r.message;
    expect_checked_optimal(kp.p, r, kp.p.c.dot(kp.x), 1e-7, what);
    Settings off;  // the switch
    off.quad_precision_on_failure = false;
    const auto r0 = coevo::sdp::solve(kp.p, off);
    EXPECT_EQ(r0.message.find("re-solve"), std::string::npos) << what;
  }
}

}  // namespace

namespace {

// Issue 16 item 1: the re-solve is the one interior-point method, Ipm<S> with IpmPolicy::resolve();
// the same code in double, long double and binary128 ends each planted problem optimal, with a
// rounded pair that passes the independent check and the planted objective value.
TEST(SdpResolvePolicy, OneTemplateInDoubleLongDoubleAndBinary128) {
  using coevo::sdp::detail::binary128;
  using coevo::sdp::detail::resolve_in;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto kp = random_known_pair(seed, 8 + static_cast<int>(seed), {4, 5, 3}, 4, 0.5);
    const double ref = kp.p.c.dot(kp.x);
    const auto d = resolve_in<double>(kp.p, 10.0, 10.0, Settings{});
    const auto l = resolve_in<long double>(kp.p, 10.0, 10.0, Settings{});
    const auto q = resolve_in<binary128>(kp.p, 10.0, 10.0, Settings{});
    const std::string what = "seed " + std::to_string(seed);
    ASSERT_TRUE(d.accepted) << what << " (double): " << d.why;
    ASSERT_TRUE(l.accepted) << what << " (long double): " << l.why;
    ASSERT_TRUE(q.accepted) << what << " (binary128): " << q.why;
    expect_checked_optimal(kp.p, d.result, ref, 1e-7, what + " (double)");
    expect_checked_optimal(kp.p, l.result, ref, 1e-7, what + " (long double)");
    expect_checked_optimal(kp.p, q.result, ref, 1e-7, what + " (binary128)");
  }
}

// The square roots of scalar_traits.hpp: for each type the root r of a is within two units in the
// last place (r (1 -+ 2 ulp) squared brackets a, checked by squaring in the type itself, not by the
// Newton iteration that computed it), and the special values follow the documented rule.
template <class S>
void expect_sqrt_correct(int digits) {
  using T = coevo::sdp::detail::ScalarTraits<S>;
  EXPECT_EQ(T::digits, digits);
  S ulp = 1;
  for (int b = 1; b < digits; ++b) ulp /= 2;  // 2^(1 - digits): one unit in the last place of 1
  for (double v : {2.0, 3.0, 0.5, 1e-300, 7.25e10, 1e300, 123456789.0}) {
    const S a = S(v) / S(3);  // not a double: exercises the bits beyond double's
    const S r = T::sqrt(a);
    const S lo = r * (1 - 2 * ulp), hi = r * (1 + 2 * ulp);
    EXPECT_TRUE(lo * lo < a && a < hi * hi) << T::name << " sqrt of " << v << "/3";
    EXPECT_NEAR(static_cast<double>(r) / std::sqrt(v / 3.0), 1.0, 1e-15) << T::name;
  }
  EXPECT_TRUE(T::sqrt(S(0)) == 0);
  EXPECT_TRUE(T::sqrt(S(-1)) == 0);
  const S inf = S(std::numeric_limits<double>::infinity());
  EXPECT_TRUE(T::sqrt(inf) == inf);
  EXPECT_TRUE(T::abs(S(-2)) == S(2));
}

TEST(SdpScalarTraits, SquareRootsAreCorrectToTheLastBits) {
  expect_sqrt_correct<double>(53);
  expect_sqrt_correct<long double>(LDBL_MANT_DIG);
  if (!coevo::sdp::detail::kHasBinary128) GTEST_SKIP() << "no binary128 type on this compiler";
  expect_sqrt_correct<coevo::sdp::detail::binary128>(113);
}

}  // namespace
