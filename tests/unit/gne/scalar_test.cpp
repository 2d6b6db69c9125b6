// The GNE solvers in long double (issue 16 item 4): on a box-constrained quadratic game (a GNEP
// with a box set per agent and one shared row) the long double solutions of the three solvers
// agree with the double ones within the error bound of the double tolerance, and meet a
// tolerance double cannot reach (1e-17); the long double solution is checked against an
// independent exact solve of its active-set system (dense LU in long double).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/forward_backward.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/gne/residuals.hpp"
#include "coevo/gne/solver_concept.hpp"
#include "generators.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace gne = coevo::gne;
using LD = long double;
using VecL = coevo::VecX<LD>;
using MatL = coevo::MatX<LD>;

static_assert(std::is_same_v<gne::scalar_t<gne::QuadraticGame>, double>);
static_assert(std::is_same_v<gne::scalar_t<gne::BasicQuadraticGame<LD>>, LD>);
static_assert(gne::SolverFor<gne::SolodovTseng<gne::BasicQuadraticGame<LD>>, gne::BasicQuadraticGame<LD>>);

// The data: x+ = A x + B u, u = sum_i K_i y_i, J_i = q_i/2 ||x+ - xbar_i||^2 + r_i/2 ||y_i||^2,
// y_i in [lo, hi] (2 entries per agent), one shared row sum(y) <= 0.5.
struct Data {
  static constexpr Index n = 5, m = 2, N = 3, pi = 2;
  Mat A = coevo::test::random_stable(n, 11, 0.6);
  Mat B = 0.5 * coevo::test::random_matrix(n, m, 12);
  std::vector<Mat> K;
  std::vector<Vec> xbar;
  Vec q = Vec::LinSpaced(N, 1.0, 2.0), r = Vec::LinSpaced(N, 0.5, 1.5);
  Vec lo = Vec::Constant(pi, -0.4), hi = Vec::Constant(pi, 0.3);
  Vec x = coevo::test::random_matrix(n, 1, 13).col(0);
  Data() {
    for (Index i = 0; i < N; ++i) {
      K.push_back(coevo::test::random_matrix(m, pi, 20 + static_cast<unsigned>(i)));
      xbar.push_back(3.0 * coevo::test::random_matrix(n, 1, 30 + static_cast<unsigned>(i)).col(0));
    }
  }
  template <typename Real>
  gne::BasicQuadraticGame<Real> game() const {
    gne::BasicQuadraticGame<Real> g(SpMat(A.sparseView()).template cast<Real>(), SpMat(B.sparseView()).template cast<Real>());
    for (Index i = 0; i < N; ++i) {
      gne::BasicQuadraticAgent<Real> a;
      a.K = K[static_cast<std::size_t>(i)].template cast<Real>();
      a.Q = gne::BasicWeight<Real>::scalar(static_cast<Real>(q(i)));
      a.xbar = xbar[static_cast<std::size_t>(i)].template cast<Real>();
      a.R = static_cast<Real>(r(i)) * coevo::MatX<Real>::Identity(pi, pi);
      a.local = gne::Box(lo, hi);
      g.add_agent(std::move(a));
    }
    SpMat C(1, N * pi);
    for (Index j = 0; j < N * pi; ++j) C.insert(0, j) = 1.0;
    g.add_shared_rows(C, Vec::Constant(1, 0.5));
    return g;
  }
  // F(y) = J y + F0 by hand, in long double (independent of the game class).
  void affine_map(MatL& J, VecL& F0) const {
    MatL BK(n, N * pi);
    for (Index i = 0; i < N; ++i) BK.middleCols(i * pi, pi) = (B * K[static_cast<std::size_t>(i)]).cast<LD>();
    J = MatL::Zero(N * pi, N * pi);
    F0 = VecL(N * pi);
    const VecL Ax = A.cast<LD>() * x.cast<LD>();
    for (Index i = 0; i < N; ++i) {
      const MatL Gi = BK.middleCols(i * pi, pi).transpose() * static_cast<LD>(q(i));
      J.middleRows(i * pi, pi) = Gi * BK;
      J.block(i * pi, i * pi, pi, pi) += static_cast<LD>(r(i)) * MatL::Identity(pi, pi);
      F0.segment(i * pi, pi) = Gi * (Ax - xbar[static_cast<std::size_t>(i)].cast<LD>());
    }
  }
};

template <typename Solver, typename Game>
typename Solver::Result solve(const Game& g, const coevo::VecX<gne::scalar_t<Game>>& x, double eps) {
  typename Solver::Settings s;
  s.eps_abs = eps;
  s.max_iter = 200000;
  Solver solver(s);
  return solver.solve(g, x);
}

// ||y - y*|| <= (1 + ell) / eta * r_nat(y) for an eta-strongly monotone, ell-Lipschitz VI.
double error_bound(const gne::QuadraticGame& g, double residual) {
  const auto c = g.constants();
  return (1.0 + c.ell) / c.eta * residual;
}

template <template <typename> class Solver>
void check_solver(const char* name) {
  const Data data;
  const auto gd = data.game<double>();
  const auto gl = data.game<LD>();
  const auto rd = solve<Solver<gne::QuadraticGame>>(gd, data.x, 1e-12);
  const auto rl = solve<Solver<gne::BasicQuadraticGame<LD>>>(gl, VecL(data.x.cast<LD>()), 1e-17);
  ASSERT_EQ(rd.status, coevo::Status::Solved) << name << ": " << rd.message;
  ASSERT_EQ(rl.status, coevo::Status::Solved) << name << ": " << rl.message;
  EXPECT_LE(rl.info.natural_residual, 1e-17) << name;  // below double's reach (eps ||y|| ~ 1e-16)
  EXPECT_LE(gne::natural_residual(gl, rl.y, VecL(data.x.cast<LD>())), 1e-17) << name;
  // double and long double agree within the double solution's error bound
  const double bound = error_bound(gd, rd.info.natural_residual);
  EXPECT_LE(static_cast<double>((rl.y - rd.y.template cast<LD>()).norm()), bound + 1e-15) << name;
  // independent check of the long double solution: the exact solution of its active-set system
  MatL J;
  VecL F0;
  data.affine_map(J, F0);
  const Index p = J.rows();
  const VecL& y = rl.y;
  const LD lam = rl.multipliers.size() == 1 ? rl.multipliers(0) : LD(0);
  const bool row_active = lam > 0;
  // unknowns: the free entries of y, plus lambda when the shared row is active
  std::vector<Index> free;
  for (Index k = 0; k < p; ++k) {
    const LD l = data.lo(k % Data::pi), h = data.hi(k % Data::pi);
    if (y(k) - l > 1e-15L && h - y(k) > 1e-15L) free.push_back(k);
  }
  const Index nf = static_cast<Index>(free.size()), nu = nf + (row_active ? 1 : 0);
  ASSERT_GT(nf, 0);
  MatL M = MatL::Zero(nu, nu);
  VecL rhs = VecL::Zero(nu);
  VecL y_fixed = y;
  for (Index k : free) y_fixed(k) = 0;
  for (Index a = 0; a < nf; ++a) {
    const Index ka = free[static_cast<std::size_t>(a)];
    for (Index b = 0; b < nf; ++b) M(a, b) = J(ka, free[static_cast<std::size_t>(b)]);
    if (row_active) M(a, nf) = 1;  // + C' lambda, C = ones
    rhs(a) = -(F0(ka) + J.row(ka).dot(y_fixed));
  }
  if (row_active) {
    for (Index b = 0; b < nf; ++b) M(nf, b) = 1;
    rhs(nf) = 0.5L - y_fixed.sum();
  }
  const VecL sol = Eigen::PartialPivLU<MatL>(M).solve(rhs);
  VecL y_ref = y_fixed;
  for (Index a = 0; a < nf; ++a) y_ref(free[static_cast<std::size_t>(a)]) = sol(a);
  // y is within the error bound of its residual (<= 1e-17) of the exact solution
  EXPECT_LE(static_cast<double>((y - y_ref).norm()), error_bound(gd, 1e-17) + 1e-18) << name;
  if (row_active) {
    EXPECT_NEAR(static_cast<double>(lam), static_cast<double>(sol(nf)), 1e-15) << name;
  }
}

TEST(GneLongDouble, SolodovTsengAgreesWithDoubleAndGoesFurther) { check_solver<gne::SolodovTseng>("SolodovTseng"); }
TEST(GneLongDouble, ExtragradientAgreesWithDoubleAndGoesFurther) { check_solver<gne::Extragradient>("Extragradient"); }
TEST(GneLongDouble, ForwardBackwardAgreesWithDoubleAndGoesFurther) {
  check_solver<gne::ForwardBackward>("ForwardBackward");
}

TEST(GneLongDouble, IpoptRouteIsRefusedOutsideDouble) {
  const Data data;
  gne::BasicQuadraticGame<LD> g(SpMat(data.A.sparseView()).cast<LD>(), SpMat(data.B.sparseView()).cast<LD>());
  gne::BasicQuadraticAgent<LD> a;
  a.K = data.K[0].cast<LD>();
  a.Q = gne::BasicWeight<LD>::scalar(1);
  a.xbar = data.xbar[0].cast<LD>();
  a.local = gne::Ball{Vec::Zero(Data::pi), 1.0};
  g.add_agent(std::move(a));
  SpMat C(1, Data::pi);
  C.insert(0, 0) = 1.0;
  g.add_shared_rows(C, Vec::Constant(1, 0.5));  // ball + shared row: the Ipopt route
  gne::SolodovTseng<gne::BasicQuadraticGame<LD>> solver;
  EXPECT_THROW((void)solver.solve(g, VecL(data.x.cast<LD>())), coevo::invalid_input);
}

}  // namespace
