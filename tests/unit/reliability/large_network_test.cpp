// Issue 8 part 6, the long variant (label slow; run by hand or in the Release pass):
// a market with n_F = 10^6 followers. The generator's Schur check (Lanczos), the GNE at x_0 by two
// methods (Solodov-Tseng and extragradient must agree within the strong-monotonicity error bound
// ||y_1 - y_2|| <= (1 + ell) / eta (r_1 + r_2), r the natural residuals), and the steady state
// x* = (I - A_F)^{-1} B_F u (CHOLMOD) checked by its residual.
//   ctest --test-dir build -R LargeNetwork --output-on-failure
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/lti.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/gne/extragradient.hpp"

namespace {

using coevo::Index;
using coevo::Vec;

TEST(LargeNetwork, MillionFollowersGneAndSteadyState) {
  coevo::Timer total;
  coevo::dynamics::MarketSettings s;
  s.N = 3;
  s.m = 4;
  s.n_F = 1000000;
  s.num_edges = 2 * s.n_F;
  s.seed = 8;
  coevo::Timer t;
  const auto inst = coevo::dynamics::generate_market(s);  // throws with a message if A_F is not Schur
  std::cout << "[ info ] generate_market n_F = " << inst.n_F << ": " << t.seconds() << " s\n";
  // Schur, independently of the generator's Lanczos: Gershgorin discs of the symmetric A_F bound
  // its spectrum (the full spectral radius by Lanczos does not converge in minutes at this size:
  // its lambda_min end is a cluster near 0 of L_F).
  t = coevo::Timer();
  Vec centre = Vec::Zero(inst.n_F), radius = Vec::Zero(inst.n_F);
  for (int k = 0; k < inst.A_F.outerSize(); ++k)
    for (coevo::SpMat::InnerIterator it(inst.A_F, k); it; ++it)
      (it.row() == it.col() ? centre(it.row()) : radius(it.row())) += it.row() == it.col() ? it.value() : std::abs(it.value());
  const double sr_bound = std::max((centre + radius).maxCoeff(), -(centre - radius).minCoeff());
  std::cout << "[ info ] Gershgorin bound on the spectral radius of A_F " << sr_bound << " (" << t.seconds() << " s)\n";
  EXPECT_LT(sr_bound, 1.0);

  coevo::coevolution::MarketGameOptions opt;
  opt.state_bounds = false;  // 2 n_F next-state rows would make every projection a 2e6-row QP
  const auto game = coevo::coevolution::make_market_game(inst, 1.0, opt);
  const Vec x0 = Vec::Zero(inst.n_F);
  coevo::gne::Settings gs;
  gs.eps_abs = 1e-8;
  gs.eps_rel = 1e-10;
  gs.max_iter = 20000;
  t = coevo::Timer();
  coevo::gne::SolodovTseng<coevo::gne::QuadraticGame> st(gs);
  const auto r1 = st.solve(game, x0);
  std::cout << "[ info ] Solodov-Tseng: " << coevo::to_string(r1.status) << ", " << r1.info.iterations
            << " iterations, residual " << r1.info.natural_residual << ", " << t.seconds() << " s: " << r1.message << "\n";
  t = coevo::Timer();
  coevo::gne::Extragradient<coevo::gne::QuadraticGame> eg(gs);
  const auto r2 = eg.solve(game, x0);
  std::cout << "[ info ] extragradient: " << coevo::to_string(r2.status) << ", " << r2.info.iterations
            << " iterations, residual " << r2.info.natural_residual << ", " << t.seconds() << " s: " << r2.message << "\n";
  ASSERT_TRUE(coevo::is_usable(r1.status)) << r1.message;
  ASSERT_TRUE(coevo::is_usable(r2.status)) << r2.message;
  const auto c = game.constants();
  ASSERT_GT(c.eta, 0.0);
  const double bound = (1.0 + c.ell) / c.eta * (r1.info.natural_residual + r2.info.natural_residual);
  EXPECT_LE((r1.y - r2.y).norm(), bound * (1 + 1e-9) + 1e-12)
      << "eta " << c.eta << ", ell " << c.ell << ", residuals " << r1.info.natural_residual << ", "
      << r2.info.natural_residual;

  // steady state of the LTI layer at u = K y (eq:linear_dynamics), residual from the data
  t = coevo::Timer();
  const coevo::dynamics::LtiSystem sys(inst.A_F, inst.B_F);
  const Vec u = game.input(r1.y);
  const Vec xs = coevo::dynamics::equilibrium_state(sys, u);
  const Vec b = inst.B_F * u;
  const Vec res = xs - inst.A_F * xs - b;
  std::cout << "[ info ] steady state: ||(I - A) x* - B u|| / ||B u|| = " << res.norm() / b.norm() << ", "
            << t.seconds() << " s; total " << total.seconds() << " s\n";
  EXPECT_LE(res.norm(), 1e-10 * b.norm());
}

}  // namespace
