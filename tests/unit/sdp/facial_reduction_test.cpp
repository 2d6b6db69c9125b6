// Facial reduction (include/coevo/sdp/facial_reduction.hpp): a hand-made problem whose face and
// value are known in closed form, refused certificates, a problem without a face left untouched,
// the QAP relaxations of qap6/qap7 size (no strictly feasible Y) ending optimal at the defaults
// against the facially reduced reference of qap_relaxation.hpp, the trace bound of the acceptance
// rule, and the ill-posed hinf instance whose face's answer the rule must refuse.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/sdp/certificate.hpp"
#include "coevo/sdp/facial_reduction.hpp"
#include "coevo/sdp/solver.hpp"
#include "hinf_generator.hpp"
#include "qap_relaxation.hpp"

namespace {

using coevo::Mat;
using coevo::Status;
using coevo::Vec;
using coevo::sdp::BlockKind;
using coevo::sdp::Problem;
using coevo::sdp::Settings;

// (D) max <C, Y> s.t. <e e', Y> = 0, tr Y = 1, Y ⪰ 0 (3 x 3, e = (1, 1, 1), C = diag(1, 0, -1)):
// every feasible Y has Y e = 0, so y = (1, 0) exposes the face Y = V W V' (V a basis of e-perp).
// With V = [(1, -1, 0)/sqrt 2, (1, 1, -2)/sqrt 6], V'CV = [1/2, 1/sqrt 12; 1/sqrt 12, -1/2], whose
// largest eigenvalue sqrt(1/4 + 1/12) = 1/sqrt 3 is the value (tr W = 1).
Problem forced_null_vector() {
  Problem p;
  const auto b = p.add_block(BlockKind::Dense, 3);
  const auto i1 = p.add_variable(0.0);
  for (int r = 0; r < 3; ++r)
    for (int s = r; s < 3; ++s) p.add_entry(i1, b, r, s, 1.0);
  const auto i2 = p.add_variable(1.0);
  for (int r = 0; r < 3; ++r) p.add_entry(i2, b, r, r, 1.0);
  p.add_entry(0, b, 0, 0, 1.0);
  p.add_entry(0, b, 2, 2, -1.0);
  return p;
}

TEST(SdpFacialReduction, HandMadeFaceIsVerifiedReducedAndSolvedInClosedForm) {
  const Problem p = forced_null_vector();
  const auto chk = coevo::sdp::verify_exposing_vector(p, Vec::Unit(2, 0));
  ASSERT_TRUE(chk.valid) << chk.why;
  EXPECT_EQ(chk.rank, 1);
  EXPECT_NEAR(chk.lambda_max, 3.0, 1e-12);  // Z = e e'
  ASSERT_EQ(chk.V.size(), 1u);
  ASSERT_EQ(chk.V[0].cols(), 2);
  EXPECT_LE((chk.V[0].transpose() * Vec::Ones(3)).norm(), 1e-12);  // the face is e-perp
  const auto red = coevo::sdp::reduce_to_face(p, chk.V);
  ASSERT_TRUE(red.valid) << red.why;
  // <e e', V W V'> = 0 for every W: constraint 1 vanishes on the face and is dropped (c_1 = 0 is implied)
  ASSERT_EQ(red.kept.size(), 1u);
  EXPECT_EQ(red.kept[0], 1);
  EXPECT_EQ(red.problem.blocks[0].size, 2);
  const auto r = coevo::sdp::solve(red.problem);
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_NEAR(r.info.dual_objective, 1.0 / std::sqrt(3.0), 1e-8);
  const coevo::sdp::BlockMatrix Y = red.lift(p.blocks, r.Y);
  EXPECT_LE((Y.blocks[0] * Vec::Ones(3)).norm(), 1e-12);
  const auto c = coevo::sdp::check_solution(p, red.lift_x(2, r.x), Y);
  EXPECT_LE(c.dual_equation_residual, 1e-9);
  EXPECT_GE(c.min_lambda_Y, -1e-12);
  // the full problem ends near the value without facial reduction; find_exposing_vector finds y = (1/3, 0)
  Settings off;
  off.facial_reduction = coevo::sdp::FacialReduction::Off;
  const auto full = coevo::sdp::solve(p, off);
  EXPECT_NEAR(full.info.dual_objective, 1.0 / std::sqrt(3.0), 1e-6) << full.message;
  const auto y = coevo::sdp::find_exposing_vector(p);
  ASSERT_TRUE(y.has_value());
  const auto chk2 = coevo::sdp::verify_exposing_vector(p, *y);
  EXPECT_TRUE(chk2.valid) << chk2.why;
  EXPECT_NEAR(std::abs((*y)(1)) / std::abs((*y)(0)), 0.0, 1e-9);  // y is a multiple of (1, 0)
  EXPECT_GT((*y)(0), 0.0);
}

TEST(SdpFacialReduction, BogusCertificatesAreRefused) {
  const Problem p = forced_null_vector();
  // Z = I: ⪰ 0 but c'y = 1
  auto c = coevo::sdp::verify_exposing_vector(p, Vec::Unit(2, 1));
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.why.find("c^T y"), std::string::npos) << c.why;
  // Z = e e' - 0.01 I: indefinite (and c'y != 0)
  c = coevo::sdp::verify_exposing_vector(p, Vec{{1.0, -0.01}});
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.why.find("not ⪰ 0"), std::string::npos) << c.why;
  // Z = -e e': no positive eigenvalue
  c = coevo::sdp::verify_exposing_vector(p, Vec{{-1.0, 0.0}});
  EXPECT_FALSE(c.valid);
  // Z = 0
  c = coevo::sdp::verify_exposing_vector(p, Vec::Zero(2));
  EXPECT_FALSE(c.valid);
  // c'y at rounding level is allowed, 1e-7 of sum |c_i y_i| is not
  EXPECT_FALSE(coevo::sdp::verify_exposing_vector(p, Vec{{1.0, 1e-7}}).valid);
  // a rounding-level negative eigenvalue is allowed, a visible one is not: with F_3 = e_3 e_3'
  // (c_3 = 0), Z = e e' - t e_3 e_3' has an eigenvalue ~ -2t/3
  Problem p3 = p;
  p3.add_entry(p3.add_variable(0.0), 0, 2, 2, 1.0);
  EXPECT_TRUE(coevo::sdp::verify_exposing_vector(p3, Vec{{1.0, 0.0, -1e-13}}).valid);
  c = coevo::sdp::verify_exposing_vector(p3, Vec{{1.0, 0.0, -1e-7}});
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.why.find("not ⪰ 0"), std::string::npos) << c.why;
  // Z = e e' + 3e-4 I + 0.045 e_3 e_3' ≻ 0 (eigenvalues ~ 3e-4, 3e-2, 3): it would leave only Y = 0,
  // and c'y = 3e-4 != 0
  c = coevo::sdp::verify_exposing_vector(p3, Vec{{1.0, 3e-4, 0.045}});
  EXPECT_FALSE(c.valid);
  EXPECT_EQ(c.rank, 3);
  EXPECT_THROW((void)coevo::sdp::verify_exposing_vector(p, Vec::Zero(3)), coevo::invalid_input);
  EXPECT_THROW((void)coevo::sdp::verify_exposing_vector(p, Vec{{1.0, std::nan("")}}), coevo::invalid_input);
  // a reduction whose dropped constraint is not implied: tr Y = 1 and tr Y = 2
  Problem q;
  const auto b = q.add_block(BlockKind::Dense, 2);
  for (double cv : {1.0, 2.0}) {
    const auto i = q.add_variable(cv);
    q.add_entry(i, b, 0, 0, 1.0);
    q.add_entry(i, b, 1, 1, 1.0);
  }
  const auto red = coevo::sdp::reduce_to_face(q, {Mat::Identity(2, 2)});
  EXPECT_FALSE(red.valid);
  EXPECT_NE(red.why.find("not implied"), std::string::npos) << red.why;
  EXPECT_THROW((void)coevo::sdp::reduce_to_face(q, {Mat::Ones(2, 1)}), coevo::invalid_input);  // not orthonormal
  Settings bad;
  bad.facial_reduction_max = 0;
  EXPECT_THROW(coevo::sdp::solve(q, bad), coevo::invalid_input);
  bad = Settings{};
  bad.facial_reduction = static_cast<coevo::sdp::FacialReduction>(7);
  EXPECT_THROW(coevo::sdp::solve(q, bad), coevo::invalid_input);
}

// A problem with a strictly feasible Y has no exposing vector: the search finds none in the
// returned Y of an optimal run, and Auto gives exactly the answer of Off.
TEST(SdpFacialReduction, ProblemWithoutAFaceIsUntouched) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(5, 4, A, B);
  const Problem red = coevo::test::qap_relaxation_reduced(coevo::test::qap_relaxation(A, B), 5);
  Settings off;
  off.facial_reduction = coevo::sdp::FacialReduction::Off;
  const auto r0 = coevo::sdp::solve(red, off);
  const auto r1 = coevo::sdp::solve(red);
  ASSERT_EQ(r1.status, Status::Solved) << r1.message;
  EXPECT_EQ(r1.info.iterations, r0.info.iterations);
  EXPECT_EQ(r1.x, r0.x);
  EXPECT_EQ(r1.info.facial_reductions, 0);
  EXPECT_EQ(r1.facial_reduction.reductions, 0);
  EXPECT_FALSE(coevo::sdp::find_exposing_vector(red).has_value());
}

// Generated QAP relaxations (no strictly feasible Y; docs/sdp.md "QAP above qap5") at the defaults:
// optimal at the 1e-8 gap through facial reduction, the value within 1e-7 relative of the
// facially reduced reference (qap_relaxation_reduced, built from the known exposing vectors
// w = (-1, indicator of a facility / location), independent of the solver's search), the pair
// checked as FacialReductionRecord states.
void qap_through_facial_reduction(int n, unsigned seed) {
  coevo::Mat A, B;
  coevo::test::qap_random_instance(n, seed, A, B);
  const Problem p = coevo::test::qap_relaxation(A, B);
  const std::string what = "n = " + std::to_string(n) + ", seed " + std::to_string(seed);
  const auto rr = coevo::sdp::solve(coevo::test::qap_relaxation_reduced(p, n));
  ASSERT_EQ(rr.status, Status::Solved) << what << " (reference): " << rr.message;
  const double ref = rr.info.dual_objective;
  Settings st;
  int last = -1;
  st.callback = [&](const coevo::sdp::IterationInfo& ii) {
    last = std::max(last, ii.iteration);
    return true;
  };
  const auto r = coevo::sdp::solve(p, st);
  std::cout << std::setprecision(10) << "[ info ] QAP " << what << ": " << coevo::to_string(r.status) << ", "
            << r.info.iterations << " iterations, " << r.info.solve_time_s << " s, <F_0,Y> = " << r.info.dual_objective
            << ", c'x = " << r.info.primal_objective << ", reference " << ref << " (off by "
            << std::abs(r.info.dual_objective - ref) / std::abs(ref) << "), reductions " << r.facial_reduction.reductions
            << std::setprecision(2) << "; acceptance: trace bound " << r.facial_reduction.trace_bound << ", off-face mass "
            << r.facial_reduction.off_face_mass_bound << ", angle " << r.facial_reduction.face_angle_bound << ", value miss "
            << r.facial_reduction.value_miss_bound << " (tolerance "
            << 1e-8 * (1 + std::abs(r.info.primal_objective) + std::abs(r.info.dual_objective)) << "); iterations: auxiliary "
            << r.facial_reduction.auxiliary_iterations << ", reduced " << r.facial_reduction.reduced_iterations << "\n";
  ASSERT_EQ(r.status, Status::Solved) << what << ": " << r.message;
  EXPECT_LE(r.info.rel_gap, 1e-8) << what;
  EXPECT_NEAR(r.info.dual_objective, ref, 1e-7 * std::abs(ref)) << what;
  EXPECT_NEAR(r.info.primal_objective, ref, 1e-7 * std::abs(ref)) << what;
  const auto& fr = r.facial_reduction;
  ASSERT_GE(fr.reductions, 1) << what;
  EXPECT_EQ(r.info.facial_reductions, fr.reductions);
  ASSERT_EQ(fr.face_dims.size(), 1u);
  EXPECT_EQ(fr.face_dims[0], (n - 1) * (n - 1) + 1) << what;  // the face of Zhao et al.
  EXPECT_GE(fr.certificate_lambda_min, -1e-9);
  EXPECT_LE(fr.certificate_c_dot_y, 1e-9);
  EXPECT_LE(fr.face_residual_bound, 1e-8);
  // the acceptance rule: every feasible Y of this relaxation has trace n + 1 (the returned one too),
  // so the proved bound is n + 1 at best; the value's miss below the gap tolerance
  EXPECT_NEAR(r.Y.blocks[0].trace(), n + 1.0, 1e-8 * (n + 1)) << what;
  EXPECT_GE(fr.trace_bound, (n + 1) * (1 - 1e-9)) << what;
  EXPECT_LE(fr.trace_bound, (n + 1) * (1 + 1e-6)) << what;
  EXPECT_LE(fr.value_miss_bound, 1e-8 * (1 + std::abs(r.info.primal_objective) + std::abs(r.info.dual_objective))) << what;
  EXPECT_LE(fr.off_face_mass_bound, 1e-6) << what;
  // every iteration counted (the auxiliary problem's and the reduced run's among them) and named
  EXPECT_GT(fr.auxiliary_iterations, 0) << what;
  EXPECT_GT(fr.reduced_iterations, 0) << what;
  EXPECT_EQ(r.info.iterations, last) << what << ": " << r.message;
  EXPECT_GE(r.info.iterations, fr.auxiliary_iterations + fr.reduced_iterations) << what;
  EXPECT_NE(r.message.find("facial reduction 1: auxiliary problem"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("facial reduction 1: reduced problem"), std::string::npos) << r.message;
  // the face comes before a restart from growth on these sizes (not tiny): no restart ran (n = 6
  // seed 3 restarted before it, 87 -> 63 iterations; docs/sdp.md "QAP: the face before the restart")
  EXPECT_EQ(r.message.find(") restart from a"), std::string::npos) << r.message;
  // the record's claims, recomputed: Y feasible for (D), V'XV ⪰ 0, every w' Y w = 0
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y);
  EXPECT_LE(c.dual_equation_residual, 1e-8) << what;
  EXPECT_GE(c.min_lambda_Y, -1e-10 * r.Y.blocks[0].norm()) << what;
  EXPECT_LE(c.rel_gap, 1e-8) << what;
  const Mat& V = fr.V[0];
  const Mat X = V.transpose() * coevo::sdp::primal_slack(p, r.x).blocks[0] * V;
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat>(X).eigenvalues()(0), -1e-8 * (1.0 + X.norm())) << what;
  for (int k = 0; k < 2 * n - 1; ++k) {
    Vec w = Vec::Zero(n * n + 1);
    w(0) = -1.0;
    for (int t = 0; t < n; ++t) w(1 + (k < n ? k * n + t : t * n + (k - n + 1))) = 1.0;
    EXPECT_LE(w.dot(r.Y.blocks[0] * w), 1e-9 * r.Y.blocks[0].trace()) << what << ", w " << k;
    EXPECT_LE((V.transpose() * w).norm(), 1e-8 * w.norm()) << what << ", w " << k;
  }
}

TEST(SdpFacialReduction, QapOfQap6SizeEndsOptimalAtTheDefaults) {
  for (unsigned seed : {1u, 2u, 3u}) qap_through_facial_reduction(6, seed);
}

TEST(SdpFacialReduction, QapOfQap7SizeEndsOptimalAtTheDefaults) {
  for (unsigned seed : {1u, 2u}) qap_through_facial_reduction(7, seed);
}

// dual_trace_bound on closed forms: the hand-made problem has tr Y = 1 as a constraint (bound 1,
// x_hat = (0, 1)); a problem whose (D) leaves Y_22 free has no bound; the recomputed combination
// is as positive definite as the bound claims.
TEST(SdpFacialReduction, TraceBoundIsProvedFromTheData) {
  const Problem p = forced_null_vector();
  const auto tb = coevo::sdp::dual_trace_bound(p);
  ASSERT_TRUE(tb.valid) << tb.why;
  EXPECT_NEAR(tb.bound, 1.0, 1e-12);
  EXPECT_NEAR(tb.lambda_min, 1.0, 1e-12);
  const auto S = coevo::sdp::primal_slack(p, tb.x, false);
  EXPECT_GE(coevo::sdp::lambda_min(p.blocks, S), tb.lambda_min);
  EXPECT_NEAR(tb.c_dot_x, p.c.dot(tb.x), 1e-15);
  // (D): max <F_0, Y> s.t. Y_11 = 1: Y_22 is unbounded, no combination of F_1 = e_1 e_1' is ≻ 0
  Problem q;
  const auto b = q.add_block(BlockKind::Dense, 2);
  q.add_entry(q.add_variable(1.0), b, 0, 0, 1.0);
  q.add_entry(0, b, 0, 1, 1.0);
  const auto tq = coevo::sdp::dual_trace_bound(q);
  EXPECT_FALSE(tq.valid);
  EXPECT_NE(tq.why.find("unbounded"), std::string::npos) << tq.why;
}

// The generated ill-posed hinf LMI (generic plant, seed 3; the integrator's counterexample of
// session 10): its verified certificate has lambda_min/lambda_max ~ -6.6e-11 and the face's
// "optimal" value is ~6e-8, far from the value the bounded versions approach. The acceptance rule
// refuses it (the lifted slack's part across the face is huge, so the value's miss bound is far
// above the gap tolerance), and the default solve is not answered from the face: it ends optimal
// within the bounded versions' values (the bracket of hinf_test.cpp: U(1e6) <= p* + ...).
TEST(SdpFacialReduction, IllPosedHinfFaceIsRefusedByTheAcceptanceRule) {
  const coevo::test::HinfOptions o;  // generic
  const Problem p = coevo::test::hinf_problem(3, o);
  Settings off;
  off.facial_reduction = coevo::sdp::FacialReduction::Off;
  off.extended_endgame = false;
  off.quad_precision_on_failure = false;
  off.hsd_on_failure = false;
  off.rescale_on_failure = false;
  const auto first = coevo::sdp::solve(p, off);
  ASSERT_NE(first.status, Status::Solved) << first.message;
  const auto fr = coevo::sdp::solve_on_face(p, first, Settings{}, first.info.solve_time_s, first.info.iterations);
  ASSERT_TRUE(fr.attempted) << fr.why;
  EXPECT_EQ(fr.result.status, Status::NumericalError) << fr.why;
  EXPECT_NE(fr.why.find("refused"), std::string::npos) << fr.why;
  EXPECT_NE(fr.why.find("value miss"), std::string::npos) << fr.why;
  const auto& rec = fr.result.facial_reduction;
  ASSERT_EQ(rec.reductions, 1);
  EXPECT_GT(rec.trace_bound, 0.0);  // (D)'s feasible set is bounded here: the miss bound decides
  const double face_value = fr.result.info.primal_objective;  // the reduced run's c'x
  EXPECT_GT(rec.value_miss_bound, 1e-8 * (1 + std::abs(face_value)));
  std::cout << "[ info ] hinf generic seed 3, refused face: c'x = " << face_value << ", trace bound " << rec.trace_bound
            << ", off-face mass " << rec.off_face_mass_bound << ", angle " << rec.face_angle_bound << ", value miss "
            << rec.value_miss_bound << "\n";
  // every run named, the auxiliary problem's iterations counted
  ASSERT_EQ(fr.runs.size(), 2u);
  EXPECT_NE(fr.runs[0].what.find("auxiliary problem"), std::string::npos);
  EXPECT_EQ(fr.iterations, fr.runs[0].iterations + fr.runs[1].iterations);
  EXPECT_EQ(fr.iterations, rec.auxiliary_iterations + rec.reduced_iterations);
  // the reference: the bounded version (|x_i| <= 1e6, a strictly feasible dual) gives an upper
  // bound U of p* that is within 1e-4 of it (hinf_test.cpp's bracket); the face's value is not
  const auto rb = coevo::sdp::solve(coevo::test::hinf_problem(3, o, 1e6));
  ASSERT_EQ(rb.status, Status::Solved) << rb.message;
  const double U = rb.info.primal_objective;
  EXPECT_GT(std::abs(face_value - U), 0.1) << "the refused face's value was wrong";
  const auto r = coevo::sdp::solve(p);
  EXPECT_EQ(r.status, Status::Solved) << r.message;
  // (not answered from the face: on this tiny problem the binary128 re-solve runs before facial
  // reduction and answers it; were it to fail, the face above would be refused as shown)
  EXPECT_EQ(r.facial_reduction.reductions, 0) << r.message;
  EXPECT_NEAR(r.info.primal_objective, U, 1e-4 * (1 + std::abs(U))) << r.message;
  const auto c = coevo::sdp::check_solution(p, r.x, r.Y, &r.X);
  EXPECT_LE(c.primal_cone_violation, 1e-8);
  EXPECT_LE(c.rel_gap, 1e-8);
}

}  // namespace
