// The exact design in long double (BasicExactDesigner<long double>, the dense path) against the
// double one on a small market instance: omega*(rho), h(rho) and rho_min agree to 1e-12
// relative, and the long double certificates hold (the rigorous check in long double, and the
// independent eigenvalue check of eq:LMI_test on X rounded to double).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/certificate/exact_design.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "lmi_test_check.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using LD = long double;
using MatLD = coevo::MatX<LD>;
namespace cc = coevo::certificate;

coevo::dynamics::MarketInstance small_market() {
  coevo::dynamics::MarketSettings ms;
  ms.N = 4;
  ms.m = 3;
  ms.n_F = 40;
  ms.num_edges = 120;
  ms.seed = 11;
  return coevo::dynamics::generate_market(ms);
}

/// eta(omega) = lambda_min of the symmetric part of omega^2 (q 1^T) (x) B^T B + diag(r) (x) I_m
/// (case_study.hpp), assembled and solved here in long double.
struct EtaLD {
  MatLD G;  // B^T B
  coevo::VecX<LD> q, r;
  LD operator()(LD w) const {
    const Index N = q.size(), m = G.rows();
    MatLD J = MatLD::Zero(N * m, N * m);
    for (Index i = 0; i < N; ++i) {
      for (Index j = 0; j < N; ++j) J.block(i * m, j * m, m, m) = (w * w * q(i)) * G;
      J.block(i * m, i * m, m, m).diagonal().array() += r(i);
    }
    const MatLD Js = LD(0.5) * (J + J.transpose());
    Eigen::SelfAdjointEigenSolver<MatLD> es(Js, Eigen::EigenvaluesOnly);
    return es.eigenvalues()(0);
  }
};

LD rel(LD a, LD b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

class ExactLongDouble : public ::testing::Test {
 protected:
  void SetUp() override {
    inst = small_market();
    N = static_cast<int>(inst.N);
    A = inst.A_F_dense();
    B = inst.B_F_dense();
    theta = coevo::dynamics::theta_hat(inst);
    eta_ld.G = (B.transpose() * B).cast<LD>();
    eta_ld.q = inst.q.cast<LD>();
    eta_ld.r = inst.r.cast<LD>();
  }
  coevo::dynamics::MarketInstance inst;
  int N = 1;
  Mat A, B;
  double theta = 0.0;
  EtaLD eta_ld;
};

TEST_F(ExactLongDouble, EtaAssembledHereMatchesTheLibrary) {
  for (double w : {0.0, 0.3, 0.7, 1.0})
    EXPECT_LE(rel(eta_ld(w), coevo::dynamics::eta(inst, w)), 1e-13L) << "omega = " << w;
}

TEST_F(ExactLongDouble, OmegaStarHAndRhoMinAgreeWithDouble) {
  cc::ExactDesigner dd;
  dd.setup(A, B, N, theta, coevo::dynamics::eta_function(inst));
  cc::BasicExactDesigner<LD> dl;
  dl.setup(A.cast<LD>(), B.cast<LD>(), N, static_cast<LD>(theta), eta_ld);
  const double sr = dd.spectral().spectral_radius;
  EXPECT_LE(rel(dl.spectral().spectral_radius, sr), 1e-13L);
  const cc::RhoMinResult md = dd.rho_min(1.0);
  ASSERT_EQ(md.status, coevo::Status::Solved) << md.message;
  int interior = 0;
  for (double t : {0.02, 0.1, 0.3, 0.6, 1.0}) {
    const double rho = sr + t * (md.rho - sr);
    SCOPED_TRACE("rho = " + std::to_string(rho));
    const cc::ExactResult rd = dd.solve(rho);
    const cc::BasicExactResult<LD> rl = dl.solve(rho);
    ASSERT_EQ(rl.status, coevo::Status::Solved) << rl.message;
    EXPECT_LE(rel(rl.h, rd.h), 1e-12L);
    EXPECT_LE(rel(rl.omega, rd.omega), 1e-12L);
    if (rl.omega < 1) ++interior;
    // The long double omega* is a root of theta omega^2 h = eta(omega) (or 1 with slack).
    if (rl.omega < 1) {
      EXPECT_LE(rel(static_cast<LD>(theta) * rl.omega * rl.omega * rl.h, eta_ld(rl.omega)), 1e-15L);
    }
  }
  EXPECT_GE(interior, 3);  // the comparison is not only at omega* = 1
  for (double w : {1.0, 0.5}) {
    const cc::RhoMinResult a = dd.rho_min(w);
    const cc::BasicRhoMinResult<LD> b = dl.rho_min(static_cast<LD>(w));
    ASSERT_EQ(b.status, coevo::Status::Solved) << b.message;
    EXPECT_FALSE(b.at_spectral_radius);
    EXPECT_LE(rel(b.rho, a.rho), 1e-12L) << "omega = " << w;
    // At rho_min the condition holds with equality (to the search's resolution).
    EXPECT_LE(rel(static_cast<LD>(theta) * LD(w) * LD(w) * b.h, eta_ld(LD(w))), 1e-9L) << "omega = " << w;
  }
  const cc::BasicFrontierResult<LD> f = dl.frontier(6);
  ASSERT_EQ(f.status, coevo::Status::Solved) << f.message;
  for (std::size_t k = 1; k < f.points.size(); ++k) EXPECT_GE(f.points[k].omega, f.points[k - 1].omega);
  EXPECT_LE(rel(f.points.back().rho, md.rho), 1e-12L);
}

TEST_F(ExactLongDouble, RiccatiCertificateHoldsInLongDoubleAndIndependently) {
  cc::BasicExactDesigner<LD> dl;
  dl.setup(A.cast<LD>(), B.cast<LD>(), N, static_cast<LD>(theta), eta_ld);
  const LD sr = dl.spectral().spectral_radius;
  const cc::BasicRhoMinResult<LD> m = dl.rho_min(1);
  for (LD t : {LD(0.1), LD(0.5)}) {
    const LD rho = sr + t * (m.rho - sr);
    const cc::BasicExactResult<LD> r = dl.solve(rho);
    ASSERT_TRUE(r.verified) << r.message;
    ASSERT_EQ(r.backing, cc::Backing::RiccatiLmi) << r.message;
    EXPECT_LE(r.omega_certified, r.omega);
    EXPECT_GE(r.omega_certified, r.omega * (1 - 1e-5L));
    const LD c = static_cast<LD>(theta) / eta_ld(r.omega_certified);
    // the rigorous check, with the rounding allowances of long double
    EXPECT_TRUE(cc::detail::kyp_check_lmi_test<LD>(A.cast<LD>(), B.cast<LD>(), N, r.X, 1, c, r.omega_certified, rho));
    // and the independent eigenvalue check in double (plain Eigen) on X rounded to double
    const auto chk = coevo::test::independent_lmi_test_check(A, B, N, r.X.cast<double>(), 1.0, static_cast<double>(c),
                                                             static_cast<double>(r.omega_certified),
                                                             static_cast<double>(rho));
    EXPECT_TRUE(chk.holds()) << "lambda_max(M) = " << chk.lambda_max_M << ", allowance " << chk.allowance;
    // a larger omega than omega* must fail the rigorous check
    const LD w_bad = std::min(LD(1), r.omega * LD(1.01));
    if (r.omega < 1) {
      EXPECT_FALSE(cc::detail::kyp_check_lmi_test<LD>(A.cast<LD>(), B.cast<LD>(), N, r.X, 1,
                                                      static_cast<LD>(theta) / eta_ld(w_bad), w_bad, rho));
    }
  }
}

TEST_F(ExactLongDouble, FrequencyBoundCertificateInLongDouble) {
  cc::ExactSettings s;
  s.riccati_max_n = 0;  // certificate (b) only
  cc::BasicExactDesigner<LD> dl(s);
  dl.setup(A.cast<LD>(), B.cast<LD>(), N, static_cast<LD>(theta), eta_ld);
  cc::ExactDesigner dd(s);
  dd.setup(A, B, N, theta, coevo::dynamics::eta_function(inst));
  const LD sr = dl.spectral().spectral_radius;
  const LD rho = sr + LD(0.2) * (dl.rho_min(1).rho - sr);
  const cc::BasicExactResult<LD> r = dl.solve(rho);
  const cc::ExactResult rdb = dd.solve(static_cast<double>(rho));
  ASSERT_TRUE(r.verified) << r.message;
  ASSERT_EQ(r.backing, cc::Backing::FrequencyBound) << r.message;
  EXPECT_GE(r.h_upper, r.h);
  EXPECT_LE(r.h_upper / r.h - 1, 1e-14L);  // tighter than double can be
  EXPECT_GT(r.spectral_radius_upper, sr);
  EXPECT_LT(r.spectral_radius_upper, rho);
  EXPECT_LE(r.omega_certified, r.omega);
  ASSERT_TRUE(rdb.verified) << rdb.message;
  EXPECT_LE(rel(r.omega_certified, rdb.omega_certified), 1e-12L);
}

}  // namespace
