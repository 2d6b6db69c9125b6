// The case study end to end: the default instance of Figures fig:co_evol / fig:convergence and the
// shared reference instances converge under Algorithm alg:two_layer, and the final pair satisfies
// Definition def:e_GNEP (checked at x* = (I - A)^{-1} B u* by a fresh GNE solve, its natural
// residual and the best-response check). The observed rate is compared with every certificate
// method compiled in.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/config.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/gne/extragradient.hpp"
#include "shared_data.hpp"

namespace {

using coevo::Vec;
namespace co = coevo::coevolution;
namespace dyn = coevo::dynamics;
namespace gne = coevo::gne;

co::Result simulate(const dyn::MarketInstance& inst, double omega) {
  const auto game = co::make_market_game(inst, omega);
  gne::Settings gs;
  gs.eps_abs = 1e-11;
  gne::SolodovTseng<gne::QuadraticGame> solver(gs);
  co::Settings cs;
  cs.eps = 1e-10;
  cs.max_iter = 2000;
  return co::CoEvolution(game, solver, cs).run(Vec::Zero(inst.n_F));
}

void expect_equilibrium(const dyn::MarketInstance& inst, const co::Result& r) {
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.equilibrium.done);
  EXPECT_EQ(r.equilibrium.steady_state_method, coevo::config::has_cholmod ? "cholmod" : "sparse_lu");
  EXPECT_LE(r.equilibrium.steady_state_residual, 1e-8);  // def:e_GNEP (i)
  EXPECT_LE(r.equilibrium.gne_residual, 1e-8);           // def:e_GNEP (ii), eq:vGNE
  EXPECT_LE(r.equilibrium.best_response_decrease, 1e-8); // def:e_GNEP (ii), eq:standard_GNE
  // x* is feasible for the state bounds and the final decisions for the budgets / income limits.
  EXPECT_GE(r.equilibrium.x_star.minCoeff(), -1e-8);
  EXPECT_LE((r.equilibrium.x_star - inst.xmax).maxCoeff(), 1e-8);
  const Vec& y = r.equilibrium.y_star;
  EXPECT_GE(y.minCoeff(), -1e-10);
  for (coevo::Index i = 0; i < inst.N; ++i) EXPECT_LE(y.segment(i * inst.m, inst.m).sum(), inst.budget(i) + 1e-8);
  EXPECT_LE((co::income_limit_rows(inst.N, inst.m) * y - inst.iota).maxCoeff(), 1e-8);
  // A linear rate below 1, and (x_k) contracts at least as fast as A_F alone would allow it to
  // be perturbed: the observed rate is a real number in (0, 1).
  EXPECT_GT(r.observed_rate, 0.0);
  EXPECT_LT(r.observed_rate, 1.0);
}

TEST(MarketCoevolution, DefaultInstanceConvergesToCoevolutionaryEquilibrium) {
  const auto inst = dyn::default_instance();
  const auto r = simulate(inst, 1.0);
  expect_equilibrium(inst, r);
  EXPECT_FALSE(r.state_constraint_active);
}

TEST(MarketCoevolution, ObservedRateAtMostCertifiedRho) {
  // Every compiled-in certificate: the observed rate is at most the certified rho, on the default
  // instance and on small generated ones with a macro influencer (tau small enough for the reduced
  // condition to certify). A run is compared when its design is verified and no state bound binds
  // (the certificate covers the unconstrained loop); each method must be compared at least twice.
  const auto registry = co::builtin_certificate_methods();
  if (registry.empty()) GTEST_SKIP() << "no certificate method is compiled in yet: nothing to compare with";
  std::vector<dyn::MarketInstance> insts{dyn::default_instance()};
  for (std::uint64_t seed = 11; seed < 23; ++seed) {
    dyn::MarketSettings s;
    s.N = 2;
    s.m = 4;
    s.n_F = 24;
    s.num_edges = 48;
    s.seed = seed;
    insts.push_back(dyn::generate_market(s));
  }
  constexpr int kMinCompared = 2;
  for (const auto& m : registry.methods()) {
    // "full" (the SDP design of eq:LMI_test) takes minutes at n_F = 100; it is checked against
    // the exact method on the reference instances (certificate tests).
    if (m.name == "full") continue;
    int compared = 0;
    for (const auto& inst : insts) {
      if (compared >= kMinCompared + 1) break;
      const auto d = co::design(m, inst);
      if (!d.found || !d.verified) continue;
      const auto rd = simulate(inst, d.omega);
      expect_equilibrium(inst, rd);
      if (rd.state_constraint_active) continue;
      EXPECT_LE(rd.observed_rate, d.rho + 1e-6) << m.name << " seed " << inst.seed;
      ++compared;
    }
    EXPECT_GE(compared, kMinCompared) << m.name << ": too few verified designs with no binding state bound";
  }
}

TEST(MarketCoevolution, PreparedMethodsAnswerAsThePerRhoFunction) {
  // a method's per-instance set-up (CertificateMethod::prepare, used by design and frontier)
  // gives the same answers as its one-shot largest_omega at every rho
  const auto inst = dyn::default_instance();
  const double sr = dyn::spectral_radius(inst.A_F);
  const std::vector<double> rhos{sr + 0.3 * (1.0 - sr), sr + 0.6 * (1.0 - sr), 1.0};
  int compared = 0;
  const auto registry = co::builtin_certificate_methods();
  for (const auto& m : registry.methods()) {
    if (!m.prepare) continue;
    const auto front = co::frontier(m, inst, rhos);
    ASSERT_EQ(front.size(), rhos.size());
    for (std::size_t k = 0; k < rhos.size(); ++k) {
      const auto one = m.largest_omega(inst, rhos[k]);
      EXPECT_EQ(front[k].verified, one.verified) << m.name << " rho " << rhos[k];
      EXPECT_NEAR(front[k].omega, one.omega, 1e-12) << m.name << " rho " << rhos[k];
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "no compiled-in method has a per-instance set-up";
}

TEST(MarketCoevolution, PreparedSetUpSharesTheSpectralRadius) {
  // design() on a prepared method takes the grid start from the set-up's spectral radius when the
  // set-up computed it, and gives the same design as design() on the method
  const auto inst = dyn::default_instance();
  const double sr = dyn::spectral_radius(inst.A_F);  // dense eigensolver (n_F = 100): independent
  int compared = 0;
  const auto registry = co::builtin_certificate_methods();
  for (const auto& m : registry.methods()) {
    if (m.name == "full") continue;  // minutes per design; the logic is the same for every method
    const co::PreparedMethod p = m.for_instance(inst);
    if (m.prepare) {
      ASSERT_FALSE(std::isnan(p.spectral_radius)) << m.name << ": a set-up that computes sr(A_F) reports it";
      EXPECT_NEAR(p.spectral_radius, sr, 1e-12) << m.name;
    } else {
      EXPECT_TRUE(std::isnan(p.spectral_radius)) << m.name;
    }
    const auto a = co::design(p, m.name, inst);
    const auto b = co::design(m, inst);
    EXPECT_NEAR(a.spectral_radius, sr, 1e-12) << m.name;
    EXPECT_EQ(a.found, b.found) << m.name;
    EXPECT_EQ(a.verified, b.verified) << m.name;
    EXPECT_EQ(a.evaluations, b.evaluations) << m.name;
    EXPECT_NEAR(a.rho, b.rho, 1e-15) << m.name;
    EXPECT_NEAR(a.omega, b.omega, 1e-12) << m.name;
    ++compared;
  }
  ASSERT_GT(compared, 0) << "no certificate method compiled in";
  co::PreparedMethod empty;
  EXPECT_THROW((void)co::design(empty, "none", inst), coevo::invalid_input);
  EXPECT_THROW((void)co::frontier(empty, {0.9}), coevo::invalid_input);
}

TEST(MarketCoevolution, ExactSetUpUsesTheGamesThetaHat) {
  // the exact method's set-up takes ||A_F|| from its own eigenvalues (set_game after setup): its
  // answers equal a one-shot exact_design given dynamics::theta_hat (a separate spectral norm),
  // dense (n_F = 100) and sparse (n_F = 320, above the dense threshold of the spectral norm)
  dyn::MarketSettings s;
  s.n_F = 320;
  s.num_edges = 1280;
  const std::vector<dyn::MarketInstance> instances{dyn::default_instance(), dyn::generate_market(s)};
  const auto registry = co::builtin_certificate_methods();
  const auto* exact = registry.find("exact");
  if (!exact) GTEST_SKIP() << "the exact method is not compiled in";
  for (const auto& inst : instances) {
    const double sr = dyn::spectral_radius(inst.A_F);
    const auto prepared = exact->for_instance(inst);
    const std::vector<double> rhos = inst.n_F <= 100 ? std::vector<double>{sr + 0.2 * (1.0 - sr), sr + 0.7 * (1.0 - sr)}
                                                     : std::vector<double>{sr + 0.5 * (1.0 - sr)};
    for (double rho : rhos) {
      const auto one = coevo::certificate::exact_design(
          inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N), dyn::theta_hat(inst),
          [&inst](double w) { return dyn::eta(inst, w); }, rho);
      const auto g = prepared.largest_omega(rho);
      ASSERT_TRUE(one.verified) << "n_F " << inst.n_F << " rho " << rho << ": " << one.message;
      EXPECT_TRUE(g.verified) << g.message;
      EXPECT_NEAR(g.omega, one.omega_certified, 1e-10) << "n_F " << inst.n_F << " rho " << rho;
    }
  }
}

class ReferenceCoevolution : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceCoevolution, ConvergesAtSeveralGains) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = dyn::read_instance((coevo::test::shared_path("reference") / (GetParam() + ".instance.json")).string());
  for (double omega : {0.5, 1.0}) {
    const auto r = simulate(inst, omega);
    expect_equilibrium(inst, r);
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, ReferenceCoevolution, ::testing::Values("small_n20", "medium_n50"));

TEST(MarketCoevolution, BindingStateBoundIsReported) {
  // Shrink xmax below the unconstrained equilibrium: the next-state bound must bind and the run
  // is flagged as not covered by the certificates.
  auto inst = dyn::default_instance();
  const auto free_run = simulate(inst, 1.0);
  ASSERT_TRUE(free_run.converged);
  inst.xmax.setConstant(0.5 * free_run.x_final.maxCoeff());
  const auto r = simulate(inst, 1.0);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_TRUE(r.state_constraint_active);
  EXPECT_GE(r.first_active_step, 0);
  EXPECT_LE(r.x_final.maxCoeff(), inst.xmax(0) + 1e-8);
}

}  // namespace
