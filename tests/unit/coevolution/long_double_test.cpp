// The co-evolution loop in long double (issue 16 item 4): on a small influencer market the long
// double run converges to the same equilibrium as the double run (to 1e-12) and further: a
// step tolerance of 1e-17 and GNE residuals of 1e-17, below double's reach, are met, and the
// steady state (I - A) x* = B K y* holds to long double rounding, checked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/quadratic_game.hpp"

namespace {

using coevo::Index;
using coevo::Vec;
namespace co = coevo::coevolution;
namespace gne = coevo::gne;
namespace dyn = coevo::dynamics;
using LD = long double;
using VecL = coevo::VecX<LD>;
using MatL = coevo::MatX<LD>;

static_assert(co::DynamicGame<gne::BasicQuadraticGame<LD>>);

dyn::MarketInstance small_market() {
  dyn::MarketSettings s;
  s.N = 3;
  s.m = 2;
  s.n_F = 12;
  s.num_edges = 20;
  return dyn::generate_market(s);
}

TEST(CoEvolutionLongDouble, SameEquilibriumAsDoubleAndFurther) {
  const auto inst = small_market();
  const double omega = 0.7;
  const Vec x0 = Vec::Zero(inst.n_F);

  co::Settings sd;
  sd.eps = 1e-12;
  gne::Settings gd;
  gd.eps_abs = 1e-13;
  co::CoEvolution loop_d(co::make_market_game(inst, omega), gne::SolodovTseng<gne::QuadraticGame>(gd), sd);
  const auto& rd = loop_d.run(x0);
  ASSERT_EQ(rd.status, coevo::Status::Solved) << rd.message;

  using GameL = gne::BasicQuadraticGame<LD>;
  co::BasicSettings<LD> sl;
  sl.eps = 1e-17;
  gne::BasicSettings<LD> gl;
  gl.eps_abs = 1e-18;
  co::CoEvolution loop_l(co::make_market_game<LD>(inst, omega), gne::SolodovTseng<GameL>(gl), sl);
  const auto& rl = loop_l.run(VecL(x0.cast<LD>()));
  ASSERT_EQ(rl.status, coevo::Status::Solved) << rl.message;
  ASSERT_TRUE(rl.equilibrium.done);
  EXPECT_EQ(rl.equilibrium.steady_state_method, "dense_lu");

  // the same equilibrium as double, relative to its size
  const double xs = static_cast<double>(rl.x_final.norm());
  ASSERT_GT(xs, 0.0);
  EXPECT_LE(static_cast<double>((rl.x_final - rd.x_final.cast<LD>()).norm()), 1e-12 * xs);
  EXPECT_LE(static_cast<double>((rl.equilibrium.x_star - rd.equilibrium.x_star.cast<LD>()).norm()), 1e-12 * xs);
  EXPECT_LE(static_cast<double>((rl.y_final - rd.y_final.cast<LD>()).norm()),
            1e-12 * static_cast<double>(rl.y_final.norm()));
  // and further: tolerances below double's reach (eps_double ||x|| would be ~1e-16 ||x|| here)
  EXPECT_LE(rl.trajectory.back().step_norm, 1e-17);
  EXPECT_LE(rl.trajectory.back().gne_residual, 1e-17);
  EXPECT_LE(rl.equilibrium.gne_residual, 1e-17);
  EXPECT_TRUE(std::isnan(rl.equilibrium.best_response_decrease));  // double-only check, not run
  // steady state by hand in long double: (I - A_F) x* = B_F omega sum_i y*_i (paper def:e_GNEP (i))
  const MatL A = inst.A_F_dense().cast<LD>(), B = inst.B_F_dense().cast<LD>();
  VecL u = VecL::Zero(inst.m);
  for (Index i = 0; i < inst.N; ++i) u += static_cast<LD>(omega) * rl.equilibrium.y_star.segment(i * inst.m, inst.m);
  const VecL& xstar = rl.equilibrium.x_star;
  const double ss = static_cast<double>((xstar - A * xstar - B * u).norm());
  EXPECT_LE(ss, 1e-17 * xs);
  EXPECT_LE(rl.equilibrium.steady_state_residual, 1e-17 * xs);
}

}  // namespace
