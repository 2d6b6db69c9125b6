// Per-agent light-touch gains K_i = omega_i Kbar_i (coevo/gain/per_agent.hpp): the model's
// constants against problem::Constants, the ratio against the rigorous certificate, tied omegas
// against the scalar exact design (1e-8), the ray boundary, the designs, the region files.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <sstream>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/gain/gain.hpp"
#include "coevo/problem/constants.hpp"
#include "coevo/problem/light_touch.hpp"
#include "gain_fixtures.hpp"

using namespace coevo;

namespace {

// the first Q scale in 1, 3, 9, ... at which the nominal gain is not certified at rho while the
// game stays strongly monotone at omega = 1 (eta(Kbar) > 0); the next seeds when none does
problem::Problem hard_problem(Index n, Index m, const std::vector<Index>& sizes, unsigned seed, bool sym, double rho) {
  for (unsigned sd = seed; sd < seed + 2000; sd += 100)
    for (double scale = 1.0; scale < 1e4; scale *= 3.0) {
      auto pb = test::gain_problem(n, m, sizes, sd, sym, 0.7, scale);
      gain::GainModel g(pb);
      if (!(g.eta(g.Kbar()) > 0.0)) break;
      gain::PerAgentCertifier c(g, rho);
      if (c.ratio(Vec::Ones(g.N())) > 2.0) return pb;
    }
  ADD_FAILURE() << "no scale makes the nominal gain uncertifiable";
  return test::gain_problem(n, m, sizes, seed, sym);
}

double scalar_exact_omega(const problem::Problem& pb, double rho, problem::ThetaHat th) {
  const auto lt = problem::to_light_touch(pb, {.theta_hat = th});
  certificate::ExactDesigner d;
  d.setup(lt.A, lt.B, static_cast<int>(lt.N), lt.theta_hat, lt.eta);
  return d.solve(rho).omega;
}

}  // namespace

TEST(GainModel, ConstantsAtScalarGainEqualProblemConstants) {
  for (bool sym : {true, false}) {
    const auto pb = test::gain_problem(6, 2, {2, 3, 1}, 11, sym);
    const gain::GainModel g(pb);
    const problem::Constants c(pb);
    for (double w : {0.0, 0.3, 1.0}) {
      const Mat K = w * g.Kbar();
      EXPECT_NEAR(g.eta(K), c.eta(w), 1e-12 * (1 + std::abs(c.eta(w))));
      EXPECT_NEAR(g.theta(K, gain::ThetaMode::Exact), c.theta(w), 1e-12 * (1 + c.theta(w)));
      EXPECT_NEAR(g.theta(K, gain::ThetaMode::PaperBound), w * c.theta_hat_bound(), 1e-12 * (1 + c.theta_hat_bound()));
    }
    // dF/dy at a general K against finite differences of the game's pseudo-gradient
    Mat K = g.Kbar();
    K(0, 1) += 0.4;
    K(1, 0) *= 0.2;
    auto q = g.problem_at(K);
    const auto game = problem::make_game(q, 1.0);
    const Vec x = Vec::Constant(6, 0.3);
    const Mat J = g.dFdy(K);
    Vec y0 = Vec::Zero(g.p()), F0, F1;
    game.pseudo_gradient(y0, x, F0);
    for (Index j = 0; j < g.p(); ++j) {
      Vec y1 = y0;
      y1(j) = 1.0;
      game.pseudo_gradient(y1, x, F1);  // F affine in y: the difference is column j exactly
      EXPECT_LE((F1 - F0 - J.col(j)).norm(), 1e-10 * (1 + J.col(j).norm()));
    }
    const Mat T = g.dFdx(K);
    Vec xs = x;
    xs(2) += 1.0;
    Vec F2;
    game.pseudo_gradient(y0, xs, F2);
    EXPECT_LE((F2 - F0 - T.col(2)).norm(), 1e-10 * (1 + T.col(2).norm()));
  }
}

TEST(PerAgent, TiedOmegasEqualTheScalarExactDesign) {
  const double rho = 0.85;
  for (bool sym : {true, false})
    for (unsigned seed : {1U, 2U, 3U}) {
      const auto pb = hard_problem(7, 2, {2, 2, 3}, seed, sym, rho);
      const gain::GainModel g(pb);
      for (auto mode : {gain::ThetaMode::Exact, gain::ThetaMode::PaperBound}) {
        gain::PerAgentSettings s;
        s.theta = mode;
        const gain::PerAgentCertifier c(g, rho, s);
        const auto r = gain::design_max_min(c);
        const double w = scalar_exact_omega(pb, rho, mode == gain::ThetaMode::Exact ? problem::ThetaHat::Exact : problem::ThetaHat::PaperBound);
        ASSERT_LT(w, 0.99);
        for (Index i = 0; i < g.N(); ++i) EXPECT_NEAR(r.omega_boundary(i), w, 1e-8) << "sym " << sym << " seed " << seed;
        EXPECT_EQ(r.status, Status::Solved) << r.message;
        EXPECT_TRUE(r.certificate.certified);
        EXPECT_LT(r.omega.maxCoeff(), w);
      }
    }
}

TEST(PerAgent, RatioIsTheCertificateRatioAndTheRayBoundaryIsTight) {
  const double rho = 0.85;
  for (bool sym : {true, false}) {
    const auto pb = hard_problem(6, 2, {2, 1}, 5, sym, rho);
    const gain::GainModel g(pb);
    const gain::PerAgentCertifier c(g, rho);
    const Vec d{{0.3, 1.0}};
    const double t = c.ray(d);
    ASSERT_GT(t, 0.0);
    ASSERT_LT(t, 1.0);
    EXPECT_NEAR(c.ratio(t * d), 1.0, 1e-10);
    const auto in = c.certify((1 - 1e-4) * t * d);
    EXPECT_TRUE(in.certified) << in.message;
    EXPECT_NEAR(in.ratio, c.ratio((1 - 1e-4) * t * d), 1e-9);
    const auto out = c.certify((1 + 1e-4) * t * d);
    EXPECT_FALSE(out.certified) << out.message;
    EXPECT_GT(out.ratio, 1.0);
    // an independent check of the certificate's X: eq:MI at K with Eigen
    if (in.X.size() > 0) {
      const Mat K = g.per_agent_gain((1 - 1e-4) * t * d);
      EXPECT_LT(gain::mi_lambda_max(Mat(g.A()), g.B() * K, in.X, 1.0, in.c, rho), 0.0);
      Eigen::SelfAdjointEigenSolver<Mat> es(in.X);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
    }
  }
}

TEST(PerAgent, DesignsImproveOnTheScalarDesign) {
  const double rho = 0.85;
  const auto pb = hard_problem(6, 2, {1, 2, 2}, 7, true, rho);
  const gain::GainModel g(pb);
  const gain::PerAgentCertifier c(g, rho);
  const auto mm = gain::design_max_min(c);
  const auto cl = gain::design_closest(c);
  const Vec w{{1.0, 2.0, 0.5}};
  const auto wt = gain::design_max_weighted(c, w);
  for (const auto* r : {&mm, &cl, &wt}) {
    EXPECT_EQ(r->status, Status::Solved) << r->message;
    EXPECT_TRUE(r->certificate.certified);
    EXPECT_LE(c.ratio(r->omega), 1.0);
    EXPECT_GE(r->omega.minCoeff(), 0.0);
    EXPECT_LE(r->omega.maxCoeff(), 1.0);
  }
  EXPECT_LE(cl.distance, mm.distance * (1 + 1e-9));
  EXPECT_GE(w.dot(wt.omega), w.dot(mm.omega) * (1 - 1e-9));
  // the closest point lies on the boundary (or is the nominal gain)
  EXPECT_NEAR(c.ratio(cl.omega_boundary), 1.0, 1e-8);
}

TEST(PerAgent, RegionFilesForTwoAndThreeAgents) {
  const double rho = 0.85;
  for (Index N : {2, 3}) {
    std::vector<Index> sizes(static_cast<std::size_t>(N), 1);
    const auto pb = hard_problem(5, 1, sizes, 9, true, rho);
    const gain::GainModel g(pb);
    const gain::PerAgentCertifier c(g, rho);
    const int pts = 9;
    const auto reg = gain::certified_region(c, pts);
    ASSERT_EQ(reg.size(), static_cast<std::size_t>(N == 2 ? pts : pts * pts));
    for (const auto& p : reg) {
      EXPECT_LE(c.ratio(p.omega), 1.0 + 1e-12);
      EXPECT_LE(p.omega.maxCoeff(), 1.0 + 1e-15);
    }
    std::ostringstream os;
    gain::write_region_csv(reg, N, pts, os);
    const std::string csv = os.str();
    EXPECT_EQ(csv.substr(0, 7), "omega_1");
    EXPECT_NE(gain::region_gnuplot_script(N, "r.csv", "r.png", rho).find(N == 2 ? "plot 'r.csv'" : "splot 'r.csv'"), std::string::npos);
  }
  EXPECT_THROW((void)gain::certified_region(gain::PerAgentCertifier(gain::GainModel(test::gain_problem(4, 1, {1, 1, 1, 1}, 3, true)), 0.9), 5),
               invalid_input);
}

TEST(PerAgent, BadInputIsRefusedWithAMessage) {
  const auto pb = test::gain_problem(4, 1, {1, 1}, 3, true);
  const gain::GainModel g(pb);
  EXPECT_THROW(gain::PerAgentCertifier(g, 1.5), invalid_input);
  const gain::PerAgentCertifier c(g, 0.9);
  EXPECT_THROW((void)c.ratio(Vec::Ones(3)), invalid_input);
  EXPECT_THROW((void)c.ray(Vec::Zero(2)), invalid_input);
  EXPECT_THROW((void)gain::design_max_weighted(c, Vec{{-1.0, 1.0}}), invalid_input);
  try {
    (void)gain::certify_gain(g, Mat::Ones(2, 2), 0.9);
    ADD_FAILURE();
  } catch (const invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("K"), std::string::npos);
  }
}
