// The exact design against independent references: the reference values of
// /work/shared/reference (numpy/scipy/cvxopt, computed outside coevo), closed forms, and the
// independent Cholesky/eigenvalue check of eq:LMI_test on Riccati-built certificates.
#include "coevo/certificate/exact_design.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "shared_data.hpp"
#include "generators.hpp"

namespace {

using coevo::test::random_matrix;
using coevo::test::spectral_radius;

using coevo::Mat;
using coevo::SpMat;
namespace cc = coevo::certificate;

// ---- the two reference instances ------------------------------------------------------------

class ReferenceInstance : public ::testing::TestWithParam<const char*> {};

TEST_P(ReferenceInstance, OmegaHAndRhoMinMatchReference) {
  COEVO_REQUIRE_SHARED("reference");
  const auto dir = coevo::test::shared_path("reference");
  const std::string name = GetParam();
  const auto inst = coevo::dynamics::read_instance_json((dir / (name + ".instance.json")).string());
  std::ifstream in(dir / (name + ".reference.json"));
  const auto ref = nlohmann::json::parse(in);
  const double theta_hat = coevo::dynamics::theta_hat(inst);
  ASSERT_NEAR(theta_hat, ref["theta_hat"].get<double>(), 1e-12 * theta_hat);
  auto eta = [&inst](double w) { return coevo::dynamics::eta(inst, w); };
  const int N = static_cast<int>(inst.N);
  const Mat B = inst.B_F_dense();
  for (const bool sparse : {false, true}) {
    SCOPED_TRACE(sparse ? "sparse A" : "dense A");
    cc::ExactDesigner d;
    if (sparse) d.setup(inst.A_F, B, N, theta_hat, eta);
    else d.setup(inst.A_F_dense(), B, N, theta_hat, eta);
    EXPECT_NEAR(d.spectral().spectral_radius, ref["spectral_radius_A"].get<double>(), 1e-12);
    for (const auto& row : ref["rows"]) {
      const double rho = row["rho"].get<double>();
      const cc::ExactResult r = d.solve(rho);
      SCOPED_TRACE("rho = " + std::to_string(rho));
      ASSERT_EQ(r.status, coevo::Status::Solved) << r.message;
      EXPECT_NEAR(r.h, row["h"].get<double>(), 1e-9 * row["h"].get<double>());
      EXPECT_NEAR(r.omega, row["omega_full"].get<double>(), 1e-8);
      // the independent check backs the design: the Riccati X on eq:LMI_test for these small n,
      // or, where that X holds only within riccati_lmi_margin (rho a hair above the spectral
      // radius: medium_n50's first row, rho - sr = 5e-4), the rigorous frequency bound
      EXPECT_TRUE(r.verified) << r.message;
      EXPECT_TRUE(r.backing == cc::Backing::RiccatiLmi || r.backing == cc::Backing::FrequencyBound) << r.message;
      EXPECT_LE(r.omega_certified, r.omega);
      EXPECT_GE(r.omega_certified, r.omega * (1 - 1e-5));
      EXPECT_EQ(r.h_eval.solve_method, sparse ? cc::SolveMethod::Cholmod : cc::SolveMethod::Dense);
    }
    const cc::RhoMinResult rm = d.rho_min(1.0);
    ASSERT_EQ(rm.status, coevo::Status::Solved) << rm.message;
    EXPECT_NEAR(rm.rho, ref["rho_min_at_omega_1"].get<double>(), 1e-8);
  }
}

TEST_P(ReferenceInstance, LevelSetAgreesWithTwoPointOnCaseStudy) {
  COEVO_REQUIRE_SHARED("reference");
  const auto dir = coevo::test::shared_path("reference");
  const std::string name = GetParam();
  const auto inst = coevo::dynamics::read_instance_json((dir / (name + ".instance.json")).string());
  const double theta_hat = coevo::dynamics::theta_hat(inst);
  auto eta = [&inst](double w) { return coevo::dynamics::eta(inst, w); };
  cc::ExactSettings ls;
  ls.h_method = cc::HMethod::LevelSet;
  ls.certify = false;
  cc::ExactDesigner a, b(ls);
  a.setup(inst.A_F_dense(), inst.B_F_dense(), static_cast<int>(inst.N), theta_hat, eta);
  b.setup(inst.A_F_dense(), inst.B_F_dense(), static_cast<int>(inst.N), theta_hat, eta);
  for (double rho : {0.80, 0.9, 0.99}) {
    const double h2 = a.h(rho).h, hl = b.h(rho).h;
    EXPECT_NEAR(hl, h2, 1e-10 * h2) << "rho " << rho;
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, ReferenceInstance, ::testing::Values("small_n20", "medium_n50"));

// ---- closed form: n = 1 -------------------------------------------------------------------

TEST(ExactDesign, ScalarClosedForm) {
  // h = sqrt(N) ||b|| / (rho - |a|); constant eta: omega* = min(1, sqrt(eta / (theta h))).
  Mat A(1, 1), B(1, 2);
  A << -0.6;
  B << 0.3, 0.4;
  const int N = 3;
  const double theta = 0.2, eta = 0.05, rho = 0.7;
  const auto r = cc::exact_design(A, B, N, theta, cc::constant_eta(eta), rho);
  const double h = std::sqrt(3.0) * 0.5 / (0.7 - 0.6);
  EXPECT_NEAR(r.h, h, 1e-13 * h);
  EXPECT_NEAR(r.omega, std::sqrt(eta / (theta * h)), 1e-14);
  EXPECT_TRUE(r.verified) << r.message;
  cc::ExactDesigner d;
  d.setup(A, B, N, theta, cc::constant_eta(eta));
  const auto rm = d.rho_min(1.0);
  // theta * (sqrt(3)/2) / (rho - 0.6) = eta  =>  rho = 0.6 + theta sqrt(3) / (2 eta)
  EXPECT_NEAR(rm.rho, 0.6 + theta * std::sqrt(3.0) / (2 * eta), 1e-13);
  EXPECT_EQ(d.solve(0.6).status, coevo::Status::PrimalInfeasible);
}

// ---- Riccati certificates: pass below omega*, nothing passes above ---------------------------

struct RandomCase {
  Mat A, B;
  bool symmetric;
};

RandomCase random_case(unsigned seed, bool symmetric) {
  const int n = 6 + static_cast<int>(seed % 7);
  Mat A = random_matrix(n, n, seed);
  if (symmetric) A = 0.5 * (A + A.transpose());
  A *= 0.8 / spectral_radius(A);
  return {A, random_matrix(n, 2, seed + 1000) * 0.3, symmetric};
}

TEST(ExactDesign, RiccatiCertificatesPassTheLmiCheckAndFailAboveOmegaStar) {
  const double theta = 3.0;
  auto eta = [](double w) { return 1.0 + 0.2 * w * w; };  // increasing, concave in w^2
  int interior = 0;  // cases with omega* < 1 (the boundary is tested there)
  for (unsigned seed = 1; seed <= 8; ++seed) {
    for (const bool sym : {true, false}) {
      const RandomCase c = random_case(seed, sym);
      for (double rho : {0.85, 0.95}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + (sym ? " symmetric" : " general") +
                     " rho " + std::to_string(rho));
        cc::ExactDesigner d;
        d.setup(c.A, c.B, 2, theta, eta);
        const auto r = d.solve(rho);
        ASSERT_TRUE(r.status == coevo::Status::Solved) << r.message;
        ASSERT_TRUE(r.verified) << r.message;
        ASSERT_EQ(r.backing, cc::Backing::RiccatiLmi);
        // Re-check the returned X independently (eigenvalues of the assembled matrix).
        const double wc = r.omega_certified;
        const double cst = theta / eta(wc);
        const Mat M = cc::kyp_lmi_test_matrix(c.A, c.B, 2, r.X, 1.0, cst, wc, rho);
        EXPECT_LT(Eigen::SelfAdjointEigenSolver<Mat>(M).eigenvalues().maxCoeff(), 0.0);
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat>(r.X).eigenvalues().minCoeff(), 0.0);
        if (r.omega < 1.0) {
          ++interior;
          // Just above omega*: the frequency condition fails ...
          const double wa = std::min(1.0, r.omega * (1 + 1e-6));
          EXPECT_GT(theta * wa * wa * r.h, eta(wa));
          // ... and the certificate built at omega_c does not carry over.
          const double ca = theta / eta(wa);
          EXPECT_FALSE(cc::kyp_check_lmi_test(c.A, c.B, 2, r.X, 1.0, ca, wa, rho));
          // Nor does any X: the KYP frequency-domain test at a point z0 where the sup is attained
          // is a necessary condition (checked through the h value of an independent sweep).
          if (seed > 3) continue;  // the sweep is slow under sanitizers; three seeds suffice
          cc::ExactSettings sw;
          sw.h_method = cc::HMethod::Sweep;
          sw.sweep_rel_gap = 1e-3;
          sw.certify = false;
          cc::ExactDesigner ds(sw);
          ds.setup(c.A, c.B, 2, theta, eta);
          const auto hs = ds.h(rho);
          EXPECT_GT(theta * wa * wa * hs.h_lower, eta(wa) * (1 - 1e-9));
        }
      }
    }
  }
  EXPECT_GE(interior, 16);
}

TEST(ExactDesign, FrontierIsMonotoneAndEndsAtRhoMin) {
  const RandomCase c = random_case(3, true);
  cc::ExactDesigner d;
  d.setup(c.A, c.B, 4, 0.3, [](double w) { return 0.5 + 0.1 * w * w; });
  const auto f = d.frontier(12);
  ASSERT_EQ(f.status, coevo::Status::Solved) << f.message;
  ASSERT_EQ(f.points.size(), 12u);
  for (std::size_t k = 1; k < f.points.size(); ++k) {
    EXPECT_GT(f.points[k].rho, f.points[k - 1].rho);
    EXPECT_GE(f.points[k].omega, f.points[k - 1].omega);
    EXPECT_LT(f.points[k].h, f.points[k - 1].h);
  }
  EXPECT_EQ(f.points.back().omega, 1.0);
  EXPECT_LT(f.points[f.points.size() - 2].omega, 1.0);
  EXPECT_NEAR(f.points.back().rho, f.rho_min_at_omega_1, 0.0);
}

TEST(ExactDesign, InvalidInputThrows) {
  Mat A = Mat::Identity(3, 3) * 0.5, B = Mat::Ones(3, 2);
  EXPECT_THROW(cc::exact_design(A, Mat::Ones(2, 2), 1, 1.0, cc::constant_eta(1.0), 0.9),
               coevo::invalid_input);
  EXPECT_THROW(cc::exact_design(A, B, 0, 1.0, cc::constant_eta(1.0), 0.9), coevo::invalid_input);
  EXPECT_THROW(cc::exact_design(A, B, 1, -1.0, cc::constant_eta(1.0), 0.9), coevo::invalid_input);
  EXPECT_THROW(cc::exact_design(A, B, 1, 1.0, cc::constant_eta(-1.0), 0.9), coevo::invalid_input);
  EXPECT_THROW(cc::exact_design(A, B, 1, 1.0, cc::constant_eta(1.0), -0.9), coevo::invalid_input);
  cc::ExactSettings s;
  s.cg_tol = 0;
  EXPECT_TRUE(s.validate().has_value());
  EXPECT_THROW(cc::ExactDesigner{s}, coevo::invalid_input);
  Mat G = random_matrix(3, 3, 1);
  cc::ExactSettings tp;
  tp.h_method = cc::HMethod::TwoPoint;
  EXPECT_THROW(cc::exact_design(G, B, 1, 1.0, cc::constant_eta(1.0), 9.0, tp), coevo::invalid_input);
}

}  // namespace
