// The distributed exact design against the one-process certificate::ExactDesigner (the same
// instance, any P) and against dense solves written out here.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <sstream>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/distributed/exact_design.hpp"
#include "coevo/dynamics/market_generator.hpp"

namespace cd = coevo::distributed;
namespace cc = coevo::certificate;
using coevo::Index;

namespace {

coevo::dynamics::MarketSettings settings(Index n_F, std::uint64_t seed) {
  coevo::dynamics::MarketSettings s;
  s.N = 5;
  s.m = 4;
  s.n_F = n_F;
  s.num_edges = 4 * n_F;
  s.seed = seed;
  return s;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

struct Pair {
  coevo::dynamics::MarketInstance inst;
  cd::DistributedMarket market;
  cc::ExactDesigner one;
  cd::DistributedDesigner dist;
};

// The one-process reference with block CG (the frequency-bound certificate path of large n) and
// explicit solves for rho_min and the frontier.
void set_up(Pair& p, Index n_F, std::uint64_t seed, const std::string& partition = "none") {
  p.inst = coevo::dynamics::generate_market(settings(n_F, seed));
  p.market = cd::partition(cd::generate_market(settings(n_F, seed)), partition);
  cc::ExactSettings es;
  es.solve_method = cc::SolveMethod::BlockCg;
  es.krylov_frontier = false;
  es.riccati_max_n = 0;  // the frequency bound (b), as the distributed certificate
  // CG to 1e-14: near the spectral radius (the first frontier points) h is ill-conditioned and the
  // 1e-12 default leaves ~1e-10 of solver error in omega on either side
  es.cg_tol = 1e-14;
  p.one = cc::ExactDesigner(es);
  const auto& inst = p.inst;
  p.one.setup(inst.A_F, inst.B_F_dense(), static_cast<int>(inst.N),
              [&inst](double nA) { return coevo::dynamics::theta_hat(inst, nA); },
              coevo::dynamics::eta_function(inst));
  const coevo::dynamics::MarketInstance red = cd::reduced_instance(p.market);
  cd::DistributedExactSettings ds;
  ds.cg_tol = 1e-14;
  p.dist = cd::DistributedDesigner(ds);
  p.dist.setup(p.market.net, static_cast<int>(p.market.N),
               [red](double nA) { return coevo::dynamics::theta_hat(red, nA); }, coevo::dynamics::eta_function(red));
}

}  // namespace

TEST(MpiExact, ReducedInstanceGivesTheMarketConstants) {
  const auto inst = coevo::dynamics::generate_market(settings(400, 5));
  const auto market = cd::generate_market(settings(400, 5));
  const auto red = cd::reduced_instance(market);
  const auto e1 = coevo::dynamics::eta_function(inst), e2 = coevo::dynamics::eta_function(red);
  for (double w : {0.0, 0.3, 0.7, 1.0}) EXPECT_LE(rel(e2(w), e1(w)), 1e-12) << w;
  EXPECT_LE(rel(coevo::dynamics::theta_hat(red, 0.8), coevo::dynamics::theta_hat(inst, 0.8)), 1e-12);
}

TEST(MpiExact, HAgreesWithDenseSolves) {
  // independent: h = sqrt(N) max ||(rho I -+ A)^{-1} B|| by dense Cholesky and a dense SVD
  const auto inst = coevo::dynamics::generate_market(settings(120, 9));
  const auto market = cd::distribute(inst);
  cd::DistributedDesigner d;
  d.setup(market.net, static_cast<int>(inst.N), 1.0, cc::constant_eta(1.0));
  const coevo::Mat A = inst.A_F_dense(), B = inst.B_F_dense();
  Eigen::SelfAdjointEigenSolver<coevo::Mat> es(A, Eigen::EigenvaluesOnly);
  const double sr = std::max(std::abs(es.eigenvalues()(0)), std::abs(es.eigenvalues()(A.rows() - 1)));
  EXPECT_LE(rel(d.spectral().spectral_radius, sr), 1e-12);
  for (double rho : {sr + 1e-3, sr + 0.05, 0.99}) {
    double worst = 0.0;
    for (double sign : {-1.0, 1.0}) {
      coevo::Mat P = sign * A;
      P.diagonal().array() += rho;
      const coevo::Mat Y = P.llt().solve(B);
      worst = std::max(worst, Eigen::JacobiSVD<coevo::Mat>(Y).singularValues()(0));
    }
    const double ref = std::sqrt(static_cast<double>(inst.N)) * worst;
    const auto e = d.h(rho);
    EXPECT_TRUE(e.stable);
    EXPECT_LE(rel(e.h, ref), 1e-10) << rho;
  }
  EXPECT_FALSE(d.h(0.5 * sr).h < std::numeric_limits<double>::infinity());  // below the radius: +inf
}

TEST(MpiExact, OmegaRhoMinAndFrontierMatchOneProcess) {
  Pair p;
  set_up(p, 1500, 2024);
  EXPECT_LE(rel(p.dist.theta_hat(), p.one.theta_hat()), 1e-12);
  const double sr = p.one.spectral().spectral_radius;
  EXPECT_LE(rel(p.dist.spectral().spectral_radius, sr), 1e-12);
  for (double rho : {sr + 1e-4, sr + 0.01, sr + 0.05}) {
    const cc::ExactResult a = p.one.solve(rho);
    const cc::ExactResult b = p.dist.solve(rho);
    ASSERT_EQ(b.status, coevo::Status::Solved) << b.message;
    EXPECT_LE(rel(b.h, a.h), 1e-10) << rho;
    EXPECT_LE(rel(b.omega, a.omega), 1e-10) << rho;
    // the certificate: both by the frequency bound, within the same rounding
    EXPECT_EQ(b.verified, a.verified) << a.message << " | " << b.message;
    if (a.verified) {
      EXPECT_EQ(b.backing, cc::Backing::FrequencyBound);
      EXPECT_LE(b.omega_certified, b.omega);
      EXPECT_LE(rel(b.omega_certified, a.omega_certified), 1e-8);
      EXPECT_GE(b.h_upper, b.h);
      EXPECT_LE(rel(b.h_upper, a.h_upper), 1e-8);
    }
  }
  {
    // between the spectral radius and the Gershgorin bound the enclosure comes from the M-matrix
    // test of s I - A (A_F is Metzler), on both sides
    const double gh = p.dist.spectral_known().lambda_max_upper;
    ASSERT_GT(gh, sr);
    const double rho = sr + 0.5 * (gh - sr);
    const cc::ExactResult a = p.one.solve(rho);
    const cc::ExactResult b = p.dist.solve(rho);
    EXPECT_TRUE(b.verified) << b.message;
    EXPECT_EQ(b.verified, a.verified) << a.message << " | " << b.message;
    EXPECT_NE(b.spectral_bound_method.find("M-matrix"), std::string::npos) << b.spectral_bound_method;
    EXPECT_LT(b.spectral_radius_upper, rho);
    EXPECT_GT(b.spectral_radius_upper, sr);
    EXPECT_LE(rel(b.omega, a.omega), 1e-10);
    if (a.verified) {
      EXPECT_LE(rel(b.omega_certified, a.omega_certified), 1e-8);
    }
  }
  const cc::RhoMinResult ra = p.one.rho_min(1.0);
  const cc::RhoMinResult rb = p.dist.rho_min(1.0);
  ASSERT_EQ(rb.status, coevo::Status::Solved) << rb.message;
  EXPECT_LE(rel(rb.rho, ra.rho), 1e-10);
  // at rho_min the condition holds with equality: theta_hat h = eta(1) (independent of the search)
  EXPECT_LE(rel(p.dist.theta_hat() * rb.h, coevo::dynamics::eta(p.inst, 1.0)), 1e-9);
  const cc::FrontierResult fa = p.one.frontier(6);
  const cc::FrontierResult fb = p.dist.frontier(6);
  ASSERT_EQ(fb.points.size(), fa.points.size());
  // The sample points sr + f (rho_min - sr) move with the spectral-radius estimate (SLEPc and the
  // one-process Lanczos agree to ~1e-14), and near sr omega* is that sensitive to rho: compare
  // the points, then omega* at the distributed points.
  std::vector<double> rhos;
  for (std::size_t k = 0; k < fa.points.size(); ++k) {
    EXPECT_LE(rel(fb.points[k].rho, fa.points[k].rho), 1e-10) << k;
    rhos.push_back(fb.points[k].rho);
    if (k > 0) {
      EXPECT_GE(fb.points[k].omega, fb.points[k - 1].omega);
    }
  }
  const cc::FrontierResult fc = p.one.frontier(rhos);
  for (std::size_t k = 0; k < fc.points.size(); ++k) EXPECT_LE(rel(fb.points[k].omega, fc.points[k].omega), 1e-10) << k;
}

// The rows renumbered by a graph partition (PT-Scotch where PETSc has it): the same omega*, h,
// certificate and rho_min as the one-process designer on the original order.
TEST(MpiExact, PartitionedNetworkGivesTheSameAnswers) {
  Pair p;
  set_up(p, 1200, 77, "auto");
  EXPECT_EQ(p.market.net.renumbered(), cd::size() > 1 && cd::resolve_partition_type("auto", cd::size()) != "none");
  EXPECT_LE(rel(p.dist.theta_hat(), p.one.theta_hat()), 1e-12);
  const double sr = p.one.spectral().spectral_radius;
  for (double rho : {sr + 1e-3, sr + 0.02, 0.95}) {
    const cc::ExactResult a = p.one.solve(rho);
    const cc::ExactResult b = p.dist.solve(rho);
    ASSERT_EQ(b.status, coevo::Status::Solved) << b.message;
    EXPECT_LE(rel(b.h, a.h), 1e-10) << rho;
    EXPECT_LE(rel(b.omega, a.omega), 1e-10) << rho;
    EXPECT_EQ(b.verified, a.verified) << a.message << " | " << b.message;
    if (a.verified) {
      EXPECT_LE(rel(b.omega_certified, a.omega_certified), 1e-8);
    }
  }
  const cc::RhoMinResult ra = p.one.rho_min(1.0);
  const cc::RhoMinResult rb = p.dist.rho_min(1.0);
  ASSERT_EQ(rb.status, coevo::Status::Solved) << rb.message;
  EXPECT_LE(rel(rb.rho, ra.rho), 1e-10);
}

TEST(MpiExact, GamgPreconditionerGivesTheSameOmega) {
  Pair p;
  set_up(p, 800, 17);
  cd::DistributedExactSettings s;
  s.pc = "gamg";
  cd::DistributedDesigner g(s);
  const auto red = cd::reduced_instance(p.market);
  g.setup(p.market.net, static_cast<int>(p.market.N), p.dist.theta_hat(), coevo::dynamics::eta_function(red));
  const double rho = p.one.spectral().spectral_radius + 0.02;
  EXPECT_LE(rel(g.solve(rho).omega, p.one.solve(rho).omega), 1e-10);
}

TEST(MpiExact, BadInputIsRejected) {
  cd::DistributedExactSettings s;
  s.pc = "ilu";
  EXPECT_THROW(cd::DistributedDesigner{s}, coevo::invalid_input);
  // a non-symmetric A
  coevo::SpMat A(3, 3), B(3, 1);
  A.insert(0, 1) = 0.1;
  A.insert(1, 1) = 0.2;
  A.insert(2, 2) = 0.3;
  B.insert(0, 0) = 1.0;
  const auto net = cd::DistributedNetwork::from_local_copy(A, B);
  cd::DistributedDesigner d;
  EXPECT_THROW(d.setup(net, 2, 1.0, cc::constant_eta(1.0)), coevo::invalid_input);
  EXPECT_THROW(d.solve(0.9), coevo::invalid_input);  // not set up
}

TEST(MpiExact, LanczosFindsBothEndsOfAnIndefiniteSpectrum) {
  // A symmetric A with both signs off the diagonal and a spectrum around 0 (not Metzler, no sign
  // proven by Gershgorin): one Lanczos run for lambda_max and lambda_min, against dense
  // eigenvalues and against SLEPc's Krylov-Schur (eigen = "slepc").
  const Index n = 240;
  std::vector<coevo::Triplet> t;
  for (Index i = 0; i < n; ++i) {
    const double sgn = (i % 3 == 0) ? -1.0 : 1.0;
    t.emplace_back(i, i, 0.2 * std::sin(0.7 * static_cast<double>(i)));
    for (const Index j : {(i + 1) % n, (i + 17) % n}) {
      t.emplace_back(i, j, 0.12 * sgn);
      t.emplace_back(j, i, 0.12 * sgn);
    }
  }
  coevo::SpMat A(n, n), B(n, 2);
  A.setFromTriplets(t.begin(), t.end());
  for (Index i = 0; i < n; ++i) B.insert(i, i % 2) = 1.0;
  const auto net = cd::DistributedNetwork::from_local_copy(A, B);
  Eigen::SelfAdjointEigenSolver<coevo::Mat> es{coevo::Mat(A), Eigen::EigenvaluesOnly};
  const double lmin = es.eigenvalues()(0), lmax = es.eigenvalues()(n - 1);
  ASSERT_LT(lmin, 0.0);
  ASSERT_GT(lmax, 0.0);
  for (const std::string eigen : {"lanczos", "slepc"}) {
    cd::DistributedExactSettings s;
    s.eigen = eigen;
    cd::DistributedDesigner d(s);
    d.setup(net, 3, 1.0, cc::constant_eta(1.0));
    const auto& sp = d.spectral();
    EXPECT_LE(rel(sp.lambda_max, lmax), 1e-12) << eigen;
    EXPECT_LE(rel(sp.lambda_min, lmin), 1e-12) << eigen;
    EXPECT_LE(rel(sp.spectral_radius, std::max(-lmin, lmax)), 1e-12) << eigen;
    EXPECT_GT(sp.lanczos_iterations, 0) << eigen;
  }
  cd::DistributedExactSettings bad;
  bad.eigen = "arnoldi";
  EXPECT_THROW(cd::DistributedDesigner{bad}, coevo::invalid_input);
}

TEST(MpiExact, BlockCgMatchesPerColumnKsp) {
  // h_solver = "block-cg" against the per-column KSP path (and against the one-process designer)
  // on the same instance: h, omega*, the certificate, rho_min; near the spectral radius (many
  // iterations), far from it, and below it (+inf). Counts: the block path's products.
  Pair p;
  set_up(p, 1500, 2024);
  const coevo::dynamics::MarketInstance red = cd::reduced_instance(p.market);
  cd::DistributedExactSettings bs;
  bs.cg_tol = 1e-14;
  bs.h_solver = "block-cg";
  cd::DistributedDesigner blk(bs);
  blk.setup(p.market.net, static_cast<int>(p.market.N),
            [red](double nA) { return coevo::dynamics::theta_hat(red, nA); }, coevo::dynamics::eta_function(red));
  const double sr = p.dist.spectral().spectral_radius;
  for (double rho : {sr + 1e-5, sr + 1e-3, sr + 0.05, 0.99}) {
    const cc::ExactResult a = p.dist.solve(rho);
    const cc::ExactResult b = blk.solve(rho);
    const cc::ExactResult c = p.one.solve(rho);
    ASSERT_EQ(b.status, coevo::Status::Solved) << b.message;
    EXPECT_LE(rel(b.h, a.h), 1e-10) << rho;
    EXPECT_LE(rel(b.h, c.h), 1e-10) << rho;
    EXPECT_LE(rel(b.omega, a.omega), 1e-10) << rho;
    EXPECT_EQ(b.verified, a.verified) << a.message << " | " << b.message;
    if (a.verified) {
      EXPECT_GE(b.h_upper, b.h);
      EXPECT_LE(rel(b.h_upper, a.h_upper), 1e-8) << rho;
      EXPECT_LE(rel(b.omega_certified, a.omega_certified), 1e-8) << rho;
    }
    EXPECT_GT(b.h_eval.iterations, 0);
  }
  EXPECT_FALSE(blk.h(0.5 * sr).h < std::numeric_limits<double>::infinity());
  const auto ra = p.dist.rho_min(1.0), rb = blk.rho_min(1.0);
  ASSERT_EQ(rb.status, coevo::Status::Solved) << rb.message;
  EXPECT_LE(rel(rb.rho, ra.rho), 1e-10);
  cd::DistributedExactSettings bad = bs;
  bad.pc = "gamg";
  EXPECT_THROW(cd::DistributedDesigner{bad}, coevo::invalid_input);
  bad.pc = "jacobi";
  bad.h_solver = "pipelined";
  EXPECT_THROW(cd::DistributedDesigner{bad}, coevo::invalid_input);
}

TEST(MpiExact, BlockCgDeflatesDependentColumns) {
  // B with an exactly dependent column (b2 = 2 b0, as influencers with the same followers give)
  // and a zero column: the block's Gram matrix is singular from the first step, the rank-revealing
  // orth() drops those directions; h against dense Cholesky solves and a dense SVD.
  const auto inst = coevo::dynamics::generate_market(settings(150, 4));
  const coevo::SpMat& A = inst.A_F;
  coevo::Mat Bd(inst.n_F, 4);
  const coevo::Mat B0 = inst.B_F_dense();
  Bd.col(0) = B0.col(0);
  Bd.col(1) = B0.col(1);
  Bd.col(2) = 2.0 * B0.col(0);
  Bd.col(3).setZero();
  const coevo::SpMat B = Bd.sparseView();
  const auto net = cd::DistributedNetwork::from_local_copy(A, B);
  cd::DistributedExactSettings s;
  s.h_solver = "block-cg";
  s.cg_tol = 1e-14;
  std::ostringstream log;
  s.verbose = true;
  s.log = &log;
  cd::DistributedDesigner d(s);
  d.setup(net, 3, 1.0, cc::constant_eta(1.0));
  const coevo::Mat Ad(A);
  Eigen::SelfAdjointEigenSolver<coevo::Mat> es(Ad, Eigen::EigenvaluesOnly);
  const double sr = std::max(std::abs(es.eigenvalues()(0)), std::abs(es.eigenvalues()(Ad.rows() - 1)));
  for (double rho : {sr + 1e-4, sr + 0.05}) {
    double worst = 0.0;
    for (double sign : {-1.0, 1.0}) {
      coevo::Mat P = sign * Ad;
      P.diagonal().array() += rho;
      worst = std::max(worst, Eigen::JacobiSVD<coevo::Mat>(P.llt().solve(Bd)).singularValues()(0));
    }
    const auto e = d.h(rho);
    EXPECT_TRUE(e.stable);
    EXPECT_LE(rel(e.h, std::sqrt(3.0) * worst), 1e-10) << rho;
    const auto r = d.solve(rho);
    EXPECT_TRUE(r.verified) << r.message;
    EXPECT_GE(r.h_upper, r.h);
  }
  EXPECT_EQ(log.str().find("lost rank"), std::string::npos) << log.str();  // no per-column fallback
}
