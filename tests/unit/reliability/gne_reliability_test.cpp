// Issue 8 parts 1, 5 and 6 for the GNE layer: a monotone but not strongly monotone game (a
// bilinear saddle, eta = 0), an empty feasible set and one without a Slater point
// (standing:basic (ii)), badly scaled data; every solver (extragradient, Solodov-Tseng,
// forward-backward) must report what it found, never a bogus "converged". References are closed
// forms: the saddle's unique solution y* = -M^{-1} q, the residual recomputed from the data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "coevo/gne/gne.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::Status;
using coevo::Vec;
using namespace coevo::gne;
using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

ProductSet boxes(Index p, double lo, double hi) {
  ProductSet Y;
  for (Index i = 0; i < p; ++i) Y.add(Box{Vec::Constant(1, lo), Vec::Constant(1, hi)}, "agent " + std::to_string(i));
  return Y;
}

/// Natural residual ||y - P_box(y - F(y))|| recomputed from the data (no solver code).
double box_natural_residual(const AffineGame& g, const Vec& y, double lo, double hi) {
  const Vec F = g.M() * y + g.q();
  return (y - (y - F).cwiseMax(lo).cwiseMin(hi)).norm();
}

template <typename S>
Result run(const AffineGame& g, Settings s = {}) {
  S solver(s);
  return solver.solve(g, Vec());
}

void report(const char* what, const char* solver, const Result& r) {
  std::cout << "[ info ] " << what << ", " << solver << ": " << coevo::to_string(r.status) << " after "
            << r.info.iterations << " iterations, natural residual " << r.info.natural_residual << ": " << r.message
            << "\n";
}

// ---- part 5: monotone, not strongly monotone ----

/// F(y) = M y + q with M = [[0, 1], [-1, 0]] (zero-sum bilinear saddle: J_1 = y_1 y_2 + q_1 y_1,
/// J_2 = -y_1 y_2 + q_2 y_2), eta = lambda_min(sym M) = 0, on [-1, 1]^2. M is invertible, so the
/// VI has the unique solution y* = -M^{-1} q = (q_2, -q_1) inside the box.
AffineGame saddle() {
  Mat M(2, 2);
  M << 0, 1, -1, 0;
  Vec q(2);
  q << 0.3, 0.2;
  AffineGame g(M, q, {1, 1});
  g.set_local_set(boxes(2, -1.0, 1.0));
  return g;
}

/// Extragradient and Solodov-Tseng converge on a monotone Lipschitz VI (Korpelevich 1976;
/// Solodov-Tseng 1996): they must reach y*. Here the extragradient map of the interior
/// iteration is (1 - tau^2) I - tau M with spectral radius sqrt(1 - tau^2 + tau^4) < 1.
template <typename S>
void expect_solves_saddle(const char* name) {
  const AffineGame g = saddle();
  ASSERT_EQ(g.constants().eta, 0.0);
  Settings s;
  s.eps_abs = 1e-8;
  s.max_iter = 20000;
  const Result r = run<S>(g, s);
  report("bilinear saddle (eta = 0)", name, r);
  Vec ystar(2);
  ystar << 0.2, -0.3;
  EXPECT_THAT(r.message, HasSubstr("not strongly monotone")) << name;
  ASSERT_EQ(r.status, Status::Solved) << name << ": " << r.message;
  // the reported residual is the true one, and it meets the tolerance
  const double nat = box_natural_residual(g, r.y, -1.0, 1.0);
  EXPECT_NEAR(r.info.natural_residual, nat, 1e-12 + 1e-9 * nat) << name;
  EXPECT_LE(nat, s.eps_abs) << name;
  // interior solution of an affine VI with M orthogonal: y - y* = M^{-1} F(y) = M' (residual)
  EXPECT_LE((r.y - ystar).norm(), nat + 1e-12) << name;
}

/// pFB without shared rows is the projected gradient method, which has no guarantee for eta = 0
/// (on this saddle it circles y*): it must not claim a solution it does not have.
template <typename S>
void expect_honest_on_saddle(const char* name) {
  const AffineGame g = saddle();
  ASSERT_EQ(g.constants().eta, 0.0);
  Settings s;
  s.eps_abs = 1e-8;
  s.max_iter = 20000;
  const Result r = run<S>(g, s);
  report("bilinear saddle (eta = 0)", name, r);
  Vec ystar(2);
  ystar << 0.2, -0.3;
  EXPECT_THAT(r.message, HasSubstr("not strongly monotone")) << name;
  // the reported residual is the true one
  const double nat = box_natural_residual(g, r.y, -1.0, 1.0);
  EXPECT_NEAR(r.info.natural_residual, nat, 1e-12 + 1e-9 * nat) << name;
  if (r.status == Status::Solved) {
    EXPECT_LE(nat, s.eps_abs) << name;
    EXPECT_LE((r.y - ystar).norm(), nat + 1e-12) << name;
  } else {
    EXPECT_GT(nat, s.eps_abs) << name;
  }
}

TEST(GneHonestFailure, BilinearSaddleExtragradient) { expect_solves_saddle<Extragradient<AffineGame>>("extragradient"); }
TEST(GneHonestFailure, BilinearSaddleSolodovTseng) { expect_solves_saddle<SolodovTseng<AffineGame>>("solodov-tseng"); }
TEST(GneHonestFailure, BilinearSaddleForwardBackward) {
  expect_honest_on_saddle<ForwardBackward<AffineGame>>("forward-backward");
}

// ---- part 5: empty feasible set ----

/// M = I (strongly monotone), Y = [0, 1]^2, shared row y_1 + y_2 <= d.
AffineGame with_shared_row(double d) {
  AffineGame g(Mat::Identity(2, 2), Vec::Constant(2, -1.0), {1, 1});
  g.set_local_set(boxes(2, 0.0, 1.0));
  auto& S = g.shared();
  Mat C(1, 2);
  C << 1, 1;
  S.C = C.sparseView();
  S.d = Vec::Constant(1, d);
  S.names = {"budget y_1 + y_2 <= d"};
  return g;
}

template <typename S>
void expect_empty_reported(const char* name) {
  const AffineGame g = with_shared_row(-1.0);
  Settings s;
  s.max_iter = 2000;
  const Result r = run<S>(g, s);
  report("empty feasible set", name, r);
  EXPECT_EQ(r.status, Status::PrimalInfeasible) << name << ": " << r.message;
  EXPECT_THAT(r.message, HasSubstr("empty")) << name;
  EXPECT_FALSE(r.infeasible_constraints.empty()) << name;
}

TEST(GneHonestFailure, EmptySetExtragradient) { expect_empty_reported<Extragradient<AffineGame>>("extragradient"); }
TEST(GneHonestFailure, EmptySetSolodovTseng) { expect_empty_reported<SolodovTseng<AffineGame>>("solodov-tseng"); }
TEST(GneHonestFailure, EmptySetForwardBackward) { expect_empty_reported<ForwardBackward<AffineGame>>("forward-backward"); }

// ---- part 1: standing:basic (ii), nonempty and Slater ----

TEST(GneValidation, StandingBasicSlaterCheck) {
  using V = FeasibleSetCheck::Verdict;
  const Vec x;
  {
    const AffineGame g = with_shared_row(1.0);  // contains the ball of radius 0.2 around (0.3, 0.3)
    const auto c = check_feasible_set(g, x);
    EXPECT_EQ(c.verdict, V::Slater) << c.message;
    EXPECT_NO_THROW(require_standing_basic(g, x));
  }
  {
    const AffineGame g = with_shared_row(0.0);  // K = {(0, 0)}: nonempty, no interior
    const auto c = check_feasible_set(g, x);
    EXPECT_EQ(c.verdict, V::NoInterior) << c.message;
    try {
      require_standing_basic(g, x);
      ADD_FAILURE() << "no exception for a set without a Slater point";
    } catch (const coevo::invalid_input& e) {
      EXPECT_THAT(e.what(), HasSubstr("K(x) = Omega(x) ∩ Y: expected nonempty with a Slater point (standing:basic (ii)), found"));
    }
  }
  {
    const AffineGame g = with_shared_row(-1.0);  // empty
    const auto c = check_feasible_set(g, x);
    EXPECT_EQ(c.verdict, V::Empty) << c.message;
    EXPECT_FALSE(c.conflicting.empty());
    EXPECT_THROW(require_standing_basic(g, x), coevo::invalid_input);
  }
  {
    // a thin but genuine interior (width 1e-3) is still Slater at the default margin 1e-7
    const AffineGame g = with_shared_row(1e-3);
    EXPECT_EQ(check_feasible_set(g, x).verdict, V::Slater);
  }
  {
    // equalities are kept: {y in [0,1]^2 : y_1 = y_2} is Slater (interior relative to the affine hull)
    AffineGame g = with_shared_row(1.0);
    Mat Ceq(1, 2);
    Ceq << 1, -1;
    g.shared().C_eq = Ceq.sparseView();
    g.shared().d_eq = Vec::Zero(1);
    EXPECT_EQ(check_feasible_set(g, x).verdict, V::Slater);
  }
  EXPECT_THROW((void)check_feasible_set(with_shared_row(1.0), x, -1.0), coevo::invalid_input);
}

TEST(GneValidation, ConvexityAndSizesAreChecked) {
  // standing:basic (i): the diagonal blocks of M (the agents' Hessians) must be PSD
  Mat M(2, 2);
  M << -1, 0, 0, 1;
  try {
    AffineGame g(M, Vec::Zero(2), {1, 1});
    ADD_FAILURE() << "no exception for a nonconvex agent";
  } catch (const coevo::invalid_input& e) {
    EXPECT_THAT(e.what(), HasSubstr("standing:basic (i)"));
    EXPECT_THAT(e.what(), HasSubstr("expected a symmetric positive semidefinite matrix, found lambda_min = -1"));
  }
  // QuadraticGame: H_i = K_i' B' Q_i B K_i + R_i must be PSD; dense Q_i PSD
  const coevo::SpMat A = (0.5 * Mat::Identity(2, 2)).sparseView(), B = Mat::Identity(2, 2).sparseView();
  {
    QuadraticGame game(A, B);
    QuadraticAgent a;
    a.K = Mat::Identity(2, 1) * 0.1;
    a.Q = Weight::scalar(1.0);
    a.xbar = Vec::Zero(2);
    a.R = Mat::Constant(1, 1, -1.0);  // H = 0.01 - 1 < 0
    a.local = Box{Vec::Zero(1), Vec::Ones(1)};
    try {
      game.add_agent(a);
      ADD_FAILURE() << "no exception for R_i making J_i nonconvex";
    } catch (const coevo::invalid_input& e) {
      EXPECT_THAT(e.what(), HasSubstr("H_i = K_i' B' Q_i B K_i + R_i of agent 0"));
    }
    a.R = Mat::Constant(1, 1, 1.0);
    a.Q = Weight::full((Mat(2, 2) << 1, 0, 0, -2).finished());
    EXPECT_THROW(game.add_agent(a), coevo::invalid_input);
    a.Q = Weight::scalar(std::nan(""));
    EXPECT_THROW(game.add_agent(a), coevo::invalid_input);
    a.Q = Weight::scalar(1.0);
    a.r = Vec::Constant(1, kInf);
    EXPECT_THROW(game.add_agent(a), coevo::invalid_input);
  }
  // solver entry: state size, settings
  const AffineGame g = saddle();
  SolodovTseng<AffineGame> st;
  EXPECT_THROW(st.solve(g, Vec::Ones(3)), coevo::invalid_input);
  Settings bad;
  bad.armijo_nu = 1.5;
  SolodovTseng<AffineGame> st2(bad);
  EXPECT_THROW(st2.solve(g, Vec()), coevo::invalid_input);
}

// ---- part 6: badly scaled data ----

/// Decoupled strongly monotone game F(y) = D y + q, D = diag(1e-6, 1e-2, 1e2, 1e6) (entries span
/// 1e-6 .. 1e6), y* = (0.5, -0.25, 0.1, 0.3) inside [-1, 1]^4 (q = -D y*). eta / ell = 1e-12: a
/// first-order method cannot reach 1e-9 in any reasonable number of iterations on the slow
/// coordinate. The solvers must say so (not Solved), with a residual that is the true one, and be
/// accurate wherever they claim to be.
template <typename S>
void expect_honest_on_badly_scaled(const char* name) {
  Vec d(4), ystar(4);
  d << 1e-6, 1e-2, 1e2, 1e6;
  ystar << 0.5, -0.25, 0.1, 0.3;
  AffineGame g(Mat(d.asDiagonal()), -d.cwiseProduct(ystar), {1, 1, 1, 1});
  g.set_local_set(boxes(4, -1.0, 1.0));
  Settings s;
  s.eps_abs = 1e-9;
  s.max_iter = 5000;
  const Result r = run<S>(g, s);
  report("badly scaled diag(1e-6..1e6)", name, r);
  const double nat = box_natural_residual(g, r.y, -1.0, 1.0);
  EXPECT_NEAR(r.info.natural_residual, nat, 1e-12 + 1e-9 * nat) << name;
  if (coevo::is_usable(r.status)) {
    // strongly monotone 1-d VI with modulus and Lipschitz constant d_j: |y_j - y*_j| <= (1 + d_j) / d_j * r_j
    for (Index j = 0; j < 4; ++j)
      EXPECT_LE(std::abs(r.y(j) - ystar(j)), (1 + d(j)) / d(j) * nat * (1 + 1e-9)) << name << " coordinate " << j;
  } else {
    EXPECT_GT(nat, s.eps_abs) << name;
    EXPECT_THAT(r.message, HasSubstr("not a solution")) << name;
  }
}

TEST(GneRobustness, BadlyScaledExtragradient) { expect_honest_on_badly_scaled<Extragradient<AffineGame>>("extragradient"); }
TEST(GneRobustness, BadlyScaledSolodovTseng) { expect_honest_on_badly_scaled<SolodovTseng<AffineGame>>("solodov-tseng"); }
TEST(GneRobustness, BadlyScaledForwardBackward) {
  expect_honest_on_badly_scaled<ForwardBackward<AffineGame>>("forward-backward");
}

}  // namespace
