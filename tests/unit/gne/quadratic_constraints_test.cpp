// Issue 17 items 5, 9 and 10 (GNE library): VIs on sets with convex quadratic constraints
// (projections computed iteratively, through Ipopt), the status and message of a run that stops
// just above the tolerance or whose final residual cannot be computed, pFB on a constant F, and
// games outside the theory (not monotone, diverging).
//
// References, all independent of the solvers:
//   - ellipsoid VIs built so that the solution y* is known in closed form: y* on the boundary of
//     E = {y'Ay <= 1} (A diagonal), F(y) = G(y) - G(y*) - t A y* with G strongly monotone, so
//     F(y*) = -t A y* lies in minus the normal cone of E at y*;
//   - the natural residual recomputed with the projection onto E written here (the multiplier
//     mu >= 0 of P_E(w) = (I + mu A)^{-1} w found by bisection on w'(I + mu A)^{-2} A w = 1);
//   - for the affine cases, y* = -M^{-1} q in the interior, and the contraction of the
//     extragradient map of a normal M written out in the test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <random>

#include "coevo/core/errors.hpp"
#include "coevo/gne/gne.hpp"

using namespace coevo;
using namespace coevo::gne;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// F(y) = B y + 0.1 y.^3 + c: strongly monotone (B + B' > 0) and nonlinear; one agent per
/// coordinate; no constants(): the solvers find their steps by backtracking.
struct CubicGame {
  Mat B;
  Vec c;
  ProductSet Y;
  SharedConstraints S;
  [[nodiscard]] Index num_agents() const { return B.rows(); }
  [[nodiscard]] Index block_offset(Index i) const { return i; }
  [[nodiscard]] Index block_size(Index) const { return 1; }
  [[nodiscard]] Index dimension() const { return B.rows(); }
  [[nodiscard]] Index state_dimension() const { return 0; }
  [[nodiscard]] const ProductSet& local_set() const { return Y; }
  [[nodiscard]] const SharedConstraints& shared_constraints() const { return S; }
  void pseudo_gradient(const Vec& y, const Vec&, Vec& out) const {
    out = B * y + 0.1 * y.cwiseProduct(y).cwiseProduct(y) + c;
  }
};

/// The ellipsoid {y'Ay <= 1} for diagonal A = diag(a) and its exact projection.
struct Ellipsoid {
  Vec a;
  [[nodiscard]] double g(const Vec& y) const { return y.dot(a.cwiseProduct(y)) - 1.0; }
  [[nodiscard]] Vec project(const Vec& w) const {
    if (g(w) <= 0) return w;
    auto excess = [&](double mu) {  // decreasing in mu, positive at 0
      const Vec v = w.cwiseQuotient((Vec::Ones(w.size()) + mu * a));
      return v.dot(a.cwiseProduct(v)) - 1.0;
    };
    double lo = 0.0, hi = 1.0;
    while (excess(hi) > 0) hi *= 2;
    for (int k = 0; k < 200 && hi - lo > 1e-17 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (excess(mid) > 0 ? lo : hi) = mid;
    }
    return w.cwiseQuotient((Vec::Ones(w.size()) + hi * a));
  }
};

struct EllipsoidCase {
  CubicGame game;
  Ellipsoid E;
  Vec ystar;
};

/// The class: y* on the boundary of E, F(y*) = -t A y*, B = S + W (S SPD, W skew).
EllipsoidCase make_case(unsigned seed, Index p) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  EllipsoidCase c;
  c.E.a = Vec::NullaryExpr(p, [&]() { return 0.5 + 1.5 * u(gen); });
  Vec dir = Vec::NullaryExpr(p, [&]() { return 2 * u(gen) - 1; });
  c.ystar = dir / std::sqrt(dir.dot(c.E.a.cwiseProduct(dir)));
  const Mat R = Mat::NullaryExpr(p, p, [&]() { return 2 * u(gen) - 1; });
  Mat W = Mat::NullaryExpr(p, p, [&]() { return u(gen) - 0.5; });
  W = W - Mat(W.transpose());
  c.game.B = R * R.transpose() / static_cast<double>(p) + 0.5 * Mat::Identity(p, p) + W;
  const double t = 0.3 + 0.7 * u(gen);
  const Vec G = c.game.B * c.ystar + 0.1 * c.ystar.cwiseProduct(c.ystar).cwiseProduct(c.ystar);
  c.game.c = -G - t * c.E.a.cwiseProduct(c.ystar);
  return c;
}

ConvexFunction ellipsoid_function(const Vec& a, bool with_hessian) {
  ConvexFunction f;
  f.name = "y'Ay <= 1";
  f.value = [a](const Vec& y) { return y.dot(a.cwiseProduct(y)) - 1.0; };
  f.gradient = [a](const Vec& y, Vec& g) { g = 2 * a.cwiseProduct(y); };
  if (with_hessian) f.hessian = [a](const Vec&, Mat& H) { H = Mat((2.0 * a).asDiagonal()); };
  return f;
}

/// How the ellipsoid enters K: a local ConvexSet (with or without Hessian), or a shared
/// nonlinear constraint over boxes that contain E (so that K = E).
enum class Route { LocalWithHessian, LocalNoHessian, SharedNonlinear };

EllipsoidCase make_routed(unsigned seed, Route route) {
  EllipsoidCase c = make_case(seed, 3);
  const Index p = 3;
  if (route == Route::SharedNonlinear) {
    for (Index i = 0; i < p; ++i) c.game.Y.add(Box{Vec::Constant(1, -2.0), Vec::Constant(1, 2.0)});  // E inside: a >= 0.5
    SharedNonlinear g;
    const Vec a = c.E.a;
    g.value = [a](const Vec& y, const Vec&) { return y.dot(a.cwiseProduct(y)) - 1.0; };
    g.gradient = [a](const Vec& y, const Vec&, Vec& gr) { gr = 2 * a.cwiseProduct(y); };
    g.name = "shared ellipsoid";
    c.game.S.nonlinear.push_back(g);
  } else {
    // one agent owning the three coordinates would change the blocks; the VI is the same with
    // one ConvexSet block of size 3 covering three one-dimensional agents
    c.game.Y.add(ConvexSet{Box{Vec::Constant(p, -kInf), Vec::Constant(p, kInf)},
                           {ellipsoid_function(c.E.a, route == Route::LocalWithHessian)}, 1e-12});
  }
  return c;
}

double true_residual(const EllipsoidCase& c, const Vec& y) {
  Vec F;
  c.game.pseudo_gradient(y, Vec(), F);
  return (y - c.E.project(y - F)).norm();
}

template <typename Solver>
void expect_solves_ellipsoid(Route route, const char* name) {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    const EllipsoidCase c = make_routed(seed, route);
    // the construction: y* is a solution by the independent residual
    ASSERT_LE(true_residual(c, c.ystar), 1e-13) << "seed " << seed;
    Settings s;
    s.eps_abs = 1e-10;
    s.max_iter = 20000;
    Solver solver(s);
    const Result& r = solver.solve(c.game, Vec());
    SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed) + ": " + r.message);
    EXPECT_EQ(r.status, Status::Solved);
    EXPECT_THAT(r.message, HasSubstr("converged"));
    EXPECT_THAT(r.message, Not(HasSubstr("nan")));
    ASSERT_TRUE(std::isfinite(r.info.natural_residual));
    EXPECT_LE(r.info.natural_residual, s.eps_abs);
    const double indep = true_residual(c, r.y);
    EXPECT_NEAR(r.info.natural_residual, indep, 1e-11);
    EXPECT_LE((r.y - c.ystar).norm(), 1e-8);
  }
}

}  // namespace

// ---- item 5: VIs with convex quadratic constraints (iterative projections) ----

TEST(GneQuadraticConstraints, EllipsoidConvexSetWithHessian) {
  expect_solves_ellipsoid<Extragradient<CubicGame>>(Route::LocalWithHessian, "extragradient");
  expect_solves_ellipsoid<SolodovTseng<CubicGame>>(Route::LocalWithHessian, "solodov-tseng");
}

TEST(GneQuadraticConstraints, EllipsoidConvexSetWithoutHessian) {
  expect_solves_ellipsoid<Extragradient<CubicGame>>(Route::LocalNoHessian, "extragradient");
  expect_solves_ellipsoid<SolodovTseng<CubicGame>>(Route::LocalNoHessian, "solodov-tseng");
}

TEST(GneQuadraticConstraints, EllipsoidAsSharedNonlinearConstraint) {
  expect_solves_ellipsoid<Extragradient<CubicGame>>(Route::SharedNonlinear, "extragradient");
  expect_solves_ellipsoid<SolodovTseng<CubicGame>>(Route::SharedNonlinear, "solodov-tseng");
}

TEST(GneQuadraticConstraints, BallWithSharedRowGoesThroughIpopt) {
  // Ball {||y|| <= 1} of one 3-dimensional block plus an inactive shared row 1'y <= 10: the Ipopt
  // route with the ball as a quadratic row. The ellipsoid with a = 1 is the ball.
  for (unsigned seed = 11; seed <= 13; ++seed) {
    EllipsoidCase c = make_case(seed, 3);
    c.E.a = Vec::Ones(3);
    c.ystar.normalize();
    const double t = 0.5;
    c.game.c = -(c.game.B * c.ystar + 0.1 * c.ystar.cwiseProduct(c.ystar).cwiseProduct(c.ystar)) - t * c.ystar;
    c.game.Y.add(Ball{Vec::Zero(3), 1.0});
    c.game.S.C = Mat::Ones(1, 3).sparseView();
    c.game.S.d = Vec::Constant(1, 10.0);
    ASSERT_LE(true_residual(c, c.ystar), 1e-13);
    Settings s;
    s.eps_abs = 1e-10;
    for (int m = 0; m < 2; ++m) {
      const Result r = m == 0 ? Extragradient<CubicGame>(s).solve(c.game, Vec()) : SolodovTseng<CubicGame>(s).solve(c.game, Vec());
      SCOPED_TRACE("seed " + std::to_string(seed) + (m == 0 ? " extragradient: " : " solodov-tseng: ") + r.message);
      EXPECT_EQ(r.status, Status::Solved);
      EXPECT_NEAR(r.info.natural_residual, true_residual(c, r.y), 1e-11);
      EXPECT_LE((r.y - c.ystar).norm(), 1e-8);
      ASSERT_EQ(r.multipliers.size(), 1);
      EXPECT_NEAR(r.multipliers(0), 0.0, 1e-8);  // the shared row is inactive
    }
  }
}

TEST(GneQuadraticConstraints, TangentQuadraticConstraintsAtTheSolution) {
  // Two quadratic constraints that touch where the solution is (LICQ fails there): the ball
  // ||y|| <= 1 inside the ellipsoid y0^2 + 0.4 y1^2 + 0.6 y2^2 <= 1, tangent at +-e0. K is the
  // ball; with F(e0) = -t e0 the solution is y* = e0. Both rows look active near e0, only the
  // ball's is; before the fix the projections were off by O(||y - e0||) and Solodov-Tseng
  // stalled at residuals ~1e-7.
  for (unsigned seed = 21; seed <= 22; ++seed) {
    EllipsoidCase c = make_case(seed, 3);
    c.E.a = Vec::Ones(3);  // K = the ball: its projection is the reference
    c.ystar = Vec::Unit(3, 0);
    const double t = 0.8;
    c.game.c = -(c.game.B * c.ystar + 0.1 * c.ystar.cwiseProduct(c.ystar).cwiseProduct(c.ystar)) - t * c.ystar;
    const Vec a_ell = (Vec(3) << 1.0, 0.4, 0.6).finished();
    c.game.Y.add(ConvexSet{Box{Vec::Constant(3, -kInf), Vec::Constant(3, kInf)},
                           {ellipsoid_function(a_ell, true), ellipsoid_function(Vec::Ones(3), true)}, 1e-12});
    ASSERT_LE(true_residual(c, c.ystar), 1e-13);
    Settings s;
    s.eps_abs = 1e-10;
    s.max_iter = 5000;
    for (int m = 0; m < 2; ++m) {
      const Result r = m == 0 ? Extragradient<CubicGame>(s).solve(c.game, Vec()) : SolodovTseng<CubicGame>(s).solve(c.game, Vec());
      SCOPED_TRACE("seed " + std::to_string(seed) + (m == 0 ? " extragradient: " : " solodov-tseng: ") + r.message);
      EXPECT_EQ(r.status, Status::Solved);
      EXPECT_NEAR(r.info.natural_residual, true_residual(c, r.y), 1e-11);
      EXPECT_LE(true_residual(c, r.y), s.eps_abs);
      EXPECT_LE((r.y - c.ystar).norm(), 1e-8);
    }
  }
}

TEST(GneQuadraticConstraints, ProjectionOntoEllipsoidIsCertifiedAndExact) {
  // The projector itself, away from any solver: certified (Solved) and equal to the bisection's
  // answer, for points outside, on and inside E, through both nonlinear routes.
  for (Route route : {Route::LocalNoHessian, Route::SharedNonlinear}) {
    const EllipsoidCase c = make_routed(5, route);
    FeasibleSetProjector proj;
    proj.setup(c.game.Y, c.game.S, 0);
    proj.set_state(Vec());
    std::mt19937 gen(7);
    std::normal_distribution<double> nd;
    for (int k = 0; k < 20; ++k) {
      const Vec w = Vec::NullaryExpr(3, [&]() { return nd(gen); }) * (k % 3 == 0 ? 0.2 : 3.0);
      Vec out;
      ASSERT_EQ(proj.project(w, out), Status::Solved) << proj.message();
      EXPECT_LE((out - c.E.project(w)).norm(), 1e-11 * std::max(1.0, w.norm())) << "point " << k;
    }
    // at a solution's fixed point: P_E(y* - F(y*)) = y*
    Vec F, out;
    c.game.pseudo_gradient(c.ystar, Vec(), F);
    ASSERT_EQ(proj.project(c.ystar - F, out), Status::Solved) << proj.message();
    EXPECT_LE((out - c.ystar).norm(), 1e-12);
  }
}

// ---- item 5: the final status and message ----

namespace {

/// F(y) = y - 1 on [-10, 10]: the natural residual at y is |y - 1| exactly.
AffineGame shifted_identity() {
  AffineGame g(Mat::Identity(1, 1), Vec::Constant(1, -1.0), {1});
  ProductSet Y;
  Y.add(Box{Vec::Constant(1, -10.0), Vec::Constant(1, 10.0)});
  g.set_local_set(Y);
  return g;
}

}  // namespace

TEST(GneFinalStatus, JustAboveToleranceIsAlmostSolvedNotConverged) {
  const AffineGame g = shifted_identity();
  FeasibleSetProjector proj;
  proj.setup(g.local_set(), g.shared_constraints(), 0);
  proj.set_state(Vec());
  const double delta = 0x1p-20;  // exact in binary: the residual is exactly delta
  Settings s;
  s.eps_abs = delta / 1.01;
  for (bool stopped_ok : {true, false}) {
    Result r;
    r.y = Vec::Constant(1, 1.0 + delta);
    detail::finish(g, Vec(), proj, s, r, stopped_ok, stopped_ok ? "converged" : "iteration limit reached", Timer());
    EXPECT_EQ(r.info.natural_residual, delta);
    EXPECT_EQ(r.status, Status::AlmostSolved) << r.message;
    EXPECT_THAT(r.message, HasSubstr("reduced accuracy"));
    EXPECT_THAT(r.message, Not(HasSubstr("converged")));
    EXPECT_THAT(r.message, Not(HasSubstr("not a solution")));
  }
  // beyond the reduced tolerance: never "converged"; the iteration limit when the run hit it
  s.eps_abs = delta / 200;
  Result r;
  r.y = Vec::Constant(1, 1.0 + delta);
  detail::finish(g, Vec(), proj, s, r, false, "iteration limit reached", Timer());
  EXPECT_EQ(r.status, Status::MaxIterations) << r.message;
  Result r2;
  r2.y = r.y;
  detail::finish(g, Vec(), proj, s, r2, true, "converged", Timer());
  EXPECT_FALSE(is_usable(r2.status)) << r2.message;
  EXPECT_THAT(r2.message, Not(HasSubstr("converged")));
}

TEST(GneFinalStatus, UncomputableResidualIsANumericalErrorWithTheReason) {
  // a shared constraint whose value is NaN: no projection onto K can be computed
  CubicGame game;
  game.B = Mat::Identity(2, 2);
  game.c = Vec::Zero(2);
  for (int i = 0; i < 2; ++i) game.Y.add(Box{Vec::Constant(1, -1.0), Vec::Constant(1, 1.0)});
  SharedNonlinear g;
  g.value = [](const Vec&, const Vec&) { return std::numeric_limits<double>::quiet_NaN(); };
  g.gradient = [](const Vec& y, const Vec&, Vec& gr) { gr = Vec::Zero(y.size()); };
  game.S.nonlinear.push_back(g);
  FeasibleSetProjector proj;
  proj.setup(game.Y, game.S, 0);
  proj.set_state(Vec());
  Result r;
  r.y = Vec::Zero(2);
  detail::finish(game, Vec(), proj, Settings{}, r, true, "converged", Timer());
  EXPECT_TRUE(std::isnan(r.info.natural_residual));
  EXPECT_EQ(r.status, Status::NumericalError) << r.message;
  EXPECT_THAT(r.message, HasSubstr("could not be computed"));
  EXPECT_THAT(r.message, HasSubstr("projection onto K(x) failed"));
  EXPECT_THAT(r.message, Not(HasSubstr("converged")));
  EXPECT_THAT(r.message, Not(HasSubstr("nan")));
  // and the solvers say the same from the start
  const Result rs = SolodovTseng<CubicGame>().solve(game, Vec());
  EXPECT_EQ(rs.status, Status::NumericalError) << rs.message;
  EXPECT_THAT(rs.message, HasSubstr("projection onto K(x) failed"));
}

TEST(GneFinalStatus, IterationLimitJustAboveToleranceInARealRun) {
  // M = 0.1 I + J (J the rotation by 90 degrees) is normal with |lambda| = sqrt(1.01) for both
  // eigenvalues, so with an interior solution the extragradient error ||y_k - y*|| and the
  // natural residual sqrt(1.01) ||y_k - y*|| decrease strictly: a run limited to k iterations
  // ends at a residual we know, never below it earlier.
  Mat M(2, 2);
  M << 0.1, 1, -1, 0.1;
  const Vec ystar = (Vec(2) << 0.2, -0.3).finished();
  AffineGame g(M, -M * ystar, {1, 1});
  ProductSet Y;
  for (int i = 0; i < 2; ++i) Y.add(Box{Vec::Constant(1, -1.0), Vec::Constant(1, 1.0)});
  g.set_local_set(Y);
  Settings s;
  s.max_iter = 60;
  s.eps_abs = 1e-30;
  s.warm_start = false;
  const Result first = Extragradient<AffineGame>(s).solve(g, Vec());
  const double nat = std::sqrt(1.01) * (first.y - ystar).norm();
  ASSERT_NEAR(first.info.natural_residual, nat, 1e-14);
  ASSERT_GT(nat, 1e-9);
  s.eps_abs = nat / 1.01;  // the run stops at 1.01 x tolerance
  const Result r = Extragradient<AffineGame>(s).solve(g, Vec());
  EXPECT_EQ(r.info.iterations, 60);
  EXPECT_EQ(r.status, Status::AlmostSolved) << r.message;
  EXPECT_THAT(r.message, HasSubstr("iteration limit reached"));
  EXPECT_THAT(r.message, HasSubstr("reduced accuracy"));
  EXPECT_THAT(r.message, Not(HasSubstr("converged")));
}

// ---- item 9: pFB on a constant F ----

TEST(GneForwardBackward, ConstantFNamesTheStepSettingAndSolvesWithIt) {
  // F = q constant: the VI is the LP min q'y over K = [0, 1]^2 ∩ {y_0 + y_1 <= 1}; q = (-1, -2)
  // gives the vertex y* = (0, 1) (q'y = -2 there, -1 at (1, 0), 0 at (0, 0)).
  AffineGame g(Mat::Zero(2, 2), (Vec(2) << -1, -2).finished(), {1, 1});
  ProductSet Y;
  for (int i = 0; i < 2; ++i) Y.add(Box{Vec::Zero(1), Vec::Ones(1)});
  g.set_local_set(Y);
  g.shared().C = Mat::Ones(1, 2).sparseView();
  g.shared().d = Vec::Ones(1);
  ASSERT_EQ(g.constants().ell, 0.0);
  try {
    ForwardBackward<AffineGame>().solve(g, Vec());
    ADD_FAILURE() << "no exception without a step";
  } catch (const invalid_input& e) {
    EXPECT_THAT(e.what(), HasSubstr("Settings::step"));
    EXPECT_THAT(e.what(), HasSubstr("--step"));
    EXPECT_THAT(e.what(), HasSubstr("constant"));
  }
  Settings s;
  s.step = 0.5;  // the dual step follows from it (c = 0 for a constant F)
  s.eps_abs = 1e-10;
  const Result r = ForwardBackward<AffineGame>(s).solve(g, Vec());
  ASSERT_EQ(r.status, Status::Solved) << r.message;
  EXPECT_LE((r.y - Vec::Unit(2, 1)).norm(), 1e-9);
  // the multiplier of y_0 + y_1 <= 1: stationarity of agent 1 at its upper bound 1 leaves
  // lambda in [0, 2] with agent 0 at its lower bound 0: -1 + lambda >= 0, so lambda in [1, 2]
  ASSERT_EQ(r.multipliers.size(), 1);
  EXPECT_GE(r.multipliers(0), 1.0 - 1e-9);
  EXPECT_LE(r.multipliers(0), 2.0 + 1e-9);
}

// ---- item 10: games outside the theory ----

namespace {

/// F(y) = -y: every agent's cost -1/2 y_i^2 is concave; F is not monotone. On R^2 the only
/// VI solution is y = 0, unstable for every projection method.
struct ConcaveGame {
  ProductSet Y;
  SharedConstraints S;
  ConcaveGame() {
    for (int i = 0; i < 2; ++i) Y.add(Box{Vec::Constant(1, -kInf), Vec::Constant(1, kInf)});
  }
  [[nodiscard]] Index num_agents() const { return 2; }
  [[nodiscard]] Index block_offset(Index i) const { return i; }
  [[nodiscard]] Index block_size(Index) const { return 1; }
  [[nodiscard]] Index dimension() const { return 2; }
  [[nodiscard]] Index state_dimension() const { return 0; }
  [[nodiscard]] const ProductSet& local_set() const { return Y; }
  [[nodiscard]] const SharedConstraints& shared_constraints() const { return S; }
  void pseudo_gradient(const Vec& y, const Vec&, Vec& out) const { out = -y; }
};

void expect_diverging_reported(const Result& r, const char* name) {
  SCOPED_TRACE(std::string(name) + ": " + r.message);
  EXPECT_EQ(r.status, Status::NumericalError);
  EXPECT_THAT(r.message, HasSubstr("diverging"));
  EXPECT_THAT(r.message, HasSubstr("F is not monotone"));
  EXPECT_LT(r.info.iterations, 1000);
  EXPECT_TRUE(r.y.allFinite());
}

}  // namespace

TEST(GneOutsideTheory, ConcaveGameIsStoppedEarly) {
  const ConcaveGame g;
  const Vec y0 = (Vec(2) << 1.0, 0.5).finished();
  // the probe seen by the test itself: <F(u) - F(v), u - v> = -||u - v||^2 < 0
  expect_diverging_reported(Extragradient<ConcaveGame>().solve(g, Vec(), y0), "extragradient");
  expect_diverging_reported(SolodovTseng<ConcaveGame>().solve(g, Vec(), y0), "solodov-tseng");
}

TEST(GneOutsideTheory, IndefiniteAffineGameIsStoppedEarly) {
  // M = [[0, 2], [2, 0]]: convex agents (zero diagonal blocks) but sym(M) has eigenvalue -2 on
  // (1, -1): not monotone; y* = 0 is unstable along (1, -1) for all three methods (the
  // extragradient map multiplies that direction by 1 + 2 tau + 4 tau^2 > 1).
  Mat M(2, 2);
  M << 0, 2, 2, 0;
  AffineGame g(M, Vec::Zero(2), {1, 1});
  ASSERT_LT(g.constants().eta, 0.0);
  const Vec y0 = (Vec(2) << 1.0, 0.5).finished();
  expect_diverging_reported(Extragradient<AffineGame>().solve(g, Vec(), y0), "extragradient");
  expect_diverging_reported(SolodovTseng<AffineGame>().solve(g, Vec(), y0), "solodov-tseng");
  expect_diverging_reported(ForwardBackward<AffineGame>().solve(g, Vec(), y0), "pfb");
}

TEST(GneOutsideTheory, NonMonotoneBoundedGameSolvedWithTheWarning) {
  // the same F on the box [-1, 1]^2: iterates stay bounded (no divergence). The VI has the
  // solutions 0, (1, -1) and (-1, 1) (at those two corners y - F(y) = 3 y projects back to y).
  // A run may stop at any of them; whatever it returns must be one of them by the residual
  // recomputed here, and the message must say that F is not monotone.
  Mat M(2, 2);
  M << 0, 2, 2, 0;
  AffineGame g(M, Vec::Zero(2), {1, 1});
  ProductSet Y;
  for (int i = 0; i < 2; ++i) Y.add(Box{Vec::Constant(1, -1.0), Vec::Constant(1, 1.0)});
  g.set_local_set(Y);
  Settings s;
  s.max_iter = 2000;
  for (int m = 0; m < 3; ++m) {
    const Result r = solve(g, Vec(), static_cast<Method>(m), s, (Vec(2) << 1.0, 0.5).finished());
    SCOPED_TRACE(std::string(to_string(static_cast<Method>(m))) + ": " + r.message);
    const Vec F = M * r.y;
    const double nat = (r.y - (r.y - F).cwiseMax(-1.0).cwiseMin(1.0)).norm();
    EXPECT_EQ(r.status, Status::Solved);
    EXPECT_NEAR(r.info.natural_residual, nat, 1e-12);
    EXPECT_LE(nat, s.eps_abs);
    const double d = std::min({r.y.norm(), (r.y - Vec::Unit(2, 0) + Vec::Unit(2, 1)).norm(),
                               (r.y + Vec::Unit(2, 0) - Vec::Unit(2, 1)).norm()});
    EXPECT_LE(d, 1e-8);
    EXPECT_THAT(r.message, HasSubstr("not monotone"));
  }
}
