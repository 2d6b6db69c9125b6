// Which rounded pair the re-solve accepts (issue 16 goal "same iterates", docs/sdp.md "Which
// iterate the re-solve returns"): Ipm::rounded_pair_passes under IpmPolicy::resolve() decides Y's
// cone by its computed eigenvalues against their error bound (SolutionCheck::Y_psd_within_rounding),
// not by whether the Cholesky factorisation of the rounded Y happens to succeed; X's Cholesky and
// the tolerances are asked as before.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/detail/ipm.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/settings.hpp"

namespace {

using coevo::sdp::BlockKind;
using coevo::sdp::Problem;
using coevo::sdp::Settings;
using Quad = coevo::sdp::detail::binary128;
using QuadIpm = coevo::sdp::detail::Ipm<Quad>;

// One dense 2 x 2 block, F_0 = I, F_1 = I, F_2 = E_11, c = (s - delta, s). The pair
// x = (2, t - 1), X = x_1 F_1 + x_2 F_2 - F_0 = diag(t, 1), Y = diag(s, -delta) meets the dual
// equations and the slack exactly; c'x - <F_0, Y> = s t - delta.
struct Pair {
  Problem p;
  QuadIpm w;
  // the independent check of the pair rounded to double
  [[nodiscard]] coevo::sdp::SolutionCheck check() const {
    coevo::sdp::BlockMatrix Yd;
    Yd.blocks.push_back(w.Y.blocks[0].cast<double>());
    return coevo::sdp::check_solution(p, w.x.cast<double>(), Yd);
  }
};

void make(Pair& q, double s, double t, double delta) {
  q.p.add_block(BlockKind::Dense, 2);
  q.p.resize_variables(2);
  q.p.add_entry(0, 0, 0, 0, 1.0);
  q.p.add_entry(0, 0, 1, 1, 1.0);
  q.p.add_entry(1, 0, 0, 0, 1.0);
  q.p.add_entry(1, 0, 1, 1, 1.0);
  q.p.add_entry(2, 0, 0, 0, 1.0);
  q.p.c(0) = s - delta;
  q.p.c(1) = s;
  q.w.build(q.p);
  q.w.original = q.p;
  q.w.x.resize(2);
  q.w.x(0) = Quad(2);
  q.w.x(1) = Quad(t) - Quad(1);
  q.w.X.blocks.assign(1, QuadIpm::Mat::Zero(2, 2));
  q.w.Y.blocks.assign(1, QuadIpm::Mat::Zero(2, 2));
  q.w.X.blocks[0](0, 0) = Quad(t);
  q.w.X.blocks[0](1, 1) = Quad(1);
  q.w.Y.blocks[0](0, 0) = Quad(s);
  q.w.Y.blocks[0](1, 1) = Quad(-delta);
}

// Y = diag(1e6, 0) is singular: its Cholesky fails (zero pivot) although lambda_min = 0 is exact.
// The pair is optimal to 5e-13 (relative gap), so the re-solve accepts it; with the Cholesky of
// the rounded Y asked (the endgame's policy) the same pair is refused as indefinite.
TEST(SdpResolveChoice, SingularYPassesByItsEigenvaluesNotByItsCholesky) {
  Pair q;
  make(q, 1e6, 1e-12, 0.0);
  const auto chk = q.check();
  ASSERT_LE(chk.rel_gap, 1e-12);  // the independent check: optimal to the tolerances
  ASSERT_LE(chk.dual_equation_residual, 1e-15);
  ASSERT_TRUE(chk.Y_psd_within_rounding);
  ASSERT_EQ(chk.min_lambda_Y, 0.0);

  const Settings st;
  q.w.policy = coevo::sdp::detail::IpmPolicy::resolve();
  EXPECT_FALSE(q.w.policy.cholesky_of_rounded_Y);
  coevo::sdp::Result out;
  bool indefinite = true;
  EXPECT_TRUE(q.w.rounded_pair_passes(st, out, &indefinite));
  EXPECT_FALSE(indefinite);
  EXPECT_EQ(out.status, coevo::Status::Solved);
  EXPECT_NEAR(out.info.dual_objective, 1e6, 1e-9 * 1e6);
  EXPECT_NEAR(out.info.primal_objective, 1e6 * (1.0 + 1e-12), 1e-9 * 1e6);

  q.w.policy.cholesky_of_rounded_Y = true;  // the old rule (and the endgame's)
  coevo::sdp::Result refused;
  EXPECT_FALSE(q.w.rounded_pair_passes(st, refused, &indefinite));
  EXPECT_TRUE(indefinite);
}

// A negative eigenvalue beyond the bound 2 u ||Y||_F (here -1e-3 against 2.2e-10) is refused by
// the re-solve too, although the gap (5e-10) and the dual equations meet the tolerances.
TEST(SdpResolveChoice, NegativeEigenvalueBeyondRoundingIsRefused) {
  Pair q;
  make(q, 1e6, 1e-12, 1e-3);
  const auto chk = q.check();
  ASSERT_LE(chk.rel_gap, 1e-8);
  ASSERT_LE(chk.dual_equation_residual, 1e-15);
  ASSERT_FALSE(chk.Y_psd_within_rounding);
  q.w.policy = coevo::sdp::detail::IpmPolicy::resolve();
  coevo::sdp::Result out;
  bool indefinite = false;
  EXPECT_FALSE(q.w.rounded_pair_passes(Settings{}, out, &indefinite));
  EXPECT_TRUE(indefinite);
}

// X's Cholesky is still asked: X = diag(0, 1) (t = 0, singular; the pair is exactly optimal) is
// refused as indefinite.
TEST(SdpResolveChoice, SingularXIsStillRefused) {
  Pair q;
  make(q, 1e6, 0.0, 0.0);
  q.w.policy = coevo::sdp::detail::IpmPolicy::resolve();
  coevo::sdp::Result out;
  bool indefinite = false;
  EXPECT_FALSE(q.w.rounded_pair_passes(Settings{}, out, &indefinite));
  EXPECT_TRUE(indefinite);
}

}  // namespace
