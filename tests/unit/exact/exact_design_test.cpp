// The exact design against independent references: the reference values of
// /work/shared/reference (numpy/scipy/cvxopt, computed outside coevo), closed forms, and the
// independent Cholesky/eigenvalue check of eq:LMI_test on Riccati-built certificates.
#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/detail/exact_kernels.hpp"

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
#include "lmi_test_check.hpp"

namespace {

using coevo::test::independent_lmi_test_check;
using coevo::test::random_matrix;
using coevo::test::spectral_radius;

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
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
      // a certified result's message says so, and only so (it used to end "; not certified")
      EXPECT_NE(r.message.find("; certified ("), std::string::npos) << r.message;
      EXPECT_EQ(r.message.find("not certified"), std::string::npos) << r.message;
      EXPECT_TRUE(r.backing == cc::Backing::RiccatiLmi || r.backing == cc::Backing::FrequencyBound) << r.message;
      if (r.backing == cc::Backing::RiccatiLmi) {
        // eq:LMI_test rebuilt here with Eigen alone (theta_hat matches the reference above)
        const double wc = r.omega_certified;
        const auto chk = independent_lmi_test_check(inst.A_F_dense(), B, N, r.X, r.lambda, theta_hat / eta(wc), wc, rho);
        EXPECT_TRUE(chk.holds()) << "lambda_max " << chk.lambda_max_M << " allowance " << chk.allowance
                                 << " scaled " << chk.lambda_max_S << " / " << chk.allowance_S;
      }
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
        // Re-check the returned X independently: eq:LMI_test assembled here with Eigen alone,
        // eigenvalues beyond the rounding allowance, X > 0 by LLT and eigenvalues.
        const double wc = r.omega_certified;
        const double cst = theta / eta(wc);
        const auto chk = independent_lmi_test_check(c.A, c.B, 2, r.X, 1.0, cst, wc, rho);
        EXPECT_TRUE(chk.holds()) << "lambda_max " << chk.lambda_max_M << " allowance " << chk.allowance;
        // the library's matrix is the paper's matrix
        const Mat M = cc::kyp_lmi_test_matrix(c.A, c.B, 2, r.X, 1.0, cst, wc, rho);
        EXPECT_LE((M - coevo::test::eq_lmi_test_matrix(c.A, c.B, 2, r.X, 1.0, cst, wc, rho)).cwiseAbs().maxCoeff(),
                  1e-14 * M.cwiseAbs().maxCoeff());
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

// ---- the rigorous LMI check: formation error and Cholesky error ------------------------------

TEST(ExactDesign, ProvenPositiveDefiniteCoversEveryMatrixWithinTheEntrywiseError) {
  // S = [[1, a], [a, 1]], E = e 1 1': the worst S + F (|F| <= E) is [[1 - e, a + e], [a + e, 1 - e]]
  // with lambda_min = 1 - a - 2 e (closed form), so "proven" must require e < (1 - a) / 2.
  namespace cd = coevo::certificate::detail;
  for (double a : {0.0, 0.5, -0.9}) {
    Mat S(2, 2);
    S << 1.0, a, a, 1.0;
    const double e0 = (1.0 - std::abs(a)) / 2.0;
    SCOPED_TRACE("a = " + std::to_string(a));
    EXPECT_TRUE(cd::proven_positive_definite(S, Mat::Constant(2, 2, e0 * (1 - 1e-3))));
    EXPECT_FALSE(cd::proven_positive_definite(S, Mat::Constant(2, 2, e0 * (1 + 1e-3))));
    EXPECT_TRUE(cd::proven_positive_definite(S, Mat::Zero(2, 2)));
  }
  // Jacobi scaling: a badly scaled positive definite diagonal is proven, a singular one is not.
  Mat D = Mat::Zero(3, 3);
  D.diagonal() << 1e12, 1.0, 1e-12;
  EXPECT_TRUE(cd::proven_positive_definite(D, Mat::Zero(3, 3)));
  D(2, 2) = 0.0;
  EXPECT_FALSE(cd::proven_positive_definite(D, Mat::Zero(3, 3)));
  // a rank-one perturbation of the identity at eigenvalue 1 - t: proven for t well above the
  // Cholesky's rounding, never at t = 0 (singular)
  const Vec v = Vec::Ones(30).normalized();
  for (double t : {1e-6, 0.0}) {
    const Mat P = Mat::Identity(30, 30) - (1.0 - t) * v * v.transpose();
    EXPECT_EQ(cd::proven_positive_definite(P, Mat::Zero(30, 30)), t > 0.0) << "t = " << t;
  }
}

TEST(ExactDesign, FormationErrorBoundsTheRoundingOfTheLmiMatrix) {
  // The library's entrywise bound E on |M - fl(M)| against the same matrix formed in long double
  // here (the products in extended precision): |fl(M) - M_ld| <= E on every entry.
  namespace cd = coevo::certificate::detail;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Mat A = random_matrix(7, 7, seed) * 3.0, B = random_matrix(7, 2, seed + 50);
    Mat X = random_matrix(7, 7, seed + 100);
    X = X * X.transpose() * 1e3 + Mat::Identity(7, 7);
    const int N = 2;
    const double lambda = 1.3, c = 0.7, omega = 0.37, rho = 0.93;
    const Mat M = cc::kyp_lmi_test_matrix(A, B, N, X, lambda, c, omega, rho);
    const Mat E = cd::kyp_lmi_test_formation_error(A, B, N, X, lambda, c, omega, rho);
    using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    const LMat Al = A.cast<long double>(), Bl = B.cast<long double>(), Xl = X.cast<long double>();
    const Index n = 7, m = 2, p = N * m;
    LMat Ml = LMat::Zero(2 * n + p, 2 * n + p);
    const long double rl = rho, wl = omega, ll = lambda, cl = c;
    Ml.topLeftCorner(n, n) = -rl * rl * Xl;
    Ml.topLeftCorner(n, n).diagonal().array() += ll * cl * cl * wl * wl;
    Ml.block(n, n, p, p).diagonal().setConstant(-ll);
    for (int i = 0; i < N; ++i) {
      Ml.block(n + i * m, n + p, m, n) = wl * Bl.transpose() * Xl;
      Ml.block(n + p, n + i * m, n, m) = wl * Xl * Bl;
    }
    Ml.block(0, n + p, n, n) = Al.transpose() * Xl;
    Ml.block(n + p, 0, n, n) = Xl * Al;
    Ml.bottomRightCorner(n, n) = -Xl;
    const LMat diff = (M.cast<long double>() - Ml).cwiseAbs();
    for (Index i = 0; i < M.rows(); ++i)
      for (Index j = 0; j < M.cols(); ++j)
        EXPECT_LE(static_cast<double>(diff(i, j)), E(i, j)) << "seed " << seed << " entry " << i << "," << j;
    // and the bound is not vacuous: at most 2.01 gamma_{n+8} times the magnitudes of the terms
    const double u = std::numeric_limits<double>::epsilon() / 2, k = static_cast<double>(n) + 8.0;
    const Mat Mabs = coevo::test::eq_lmi_test_matrix(A, B, N, X, lambda, c, omega, rho, true);
    EXPECT_LE((E - 2.01 * (k * u / (1 - k * u)) * Mabs).maxCoeff(), 0.0) << "seed " << seed;
  }
}

/// The margin of eq:LMI_test for X at (c, omega, rho), computed here (Eigen eigenvalues).
double lmi_lambda_max(const Mat& A, const Mat& B, int N, const Mat& X, double c, double omega, double rho) {
  const Mat M = coevo::test::eq_lmi_test_matrix(A, B, N, X, 1.0, c, omega, rho);
  return Eigen::SelfAdjointEigenSolver<Mat>(M, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

TEST(ExactDesign, LmiCheckDeclinesMarginsBelowTheFormationRounding) {
  // For a fixed certificate X, the largest eigenvalue of eq:LMI_test decreases in rho (the
  // only rho term is -rho^2 X). Bisection here (Eigen eigenvalues) finds the rho* where it
  // crosses 0. At rho* the margin is at the rounding level: the rigorous check must decline it
  // (a margin far below the formation error of M), and prove rho* (1 + 1e-4).
  const double theta = 3.0;
  auto eta = [](double w) { return 1.0 + 0.2 * w * w; };
  int tested = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const RandomCase rc = random_case(seed, false);
    const double rho0 = 0.95;
    const auto r = cc::exact_design(rc.A, rc.B, 2, theta, eta, rho0);
    ASSERT_TRUE(r.verified && r.backing == cc::Backing::RiccatiLmi) << r.message;
    const double wc = r.omega_certified, cst = theta / eta(wc);
    double lo = 0.5 * rho0, hi = rho0;  // lambda_max > 0 at lo (X cannot hold at half the rate)
    if (!(lmi_lambda_max(rc.A, rc.B, 2, r.X, cst, wc, lo) > 0)) continue;
    ASSERT_LT(lmi_lambda_max(rc.A, rc.B, 2, r.X, cst, wc, hi), 0.0);
    for (int k = 0; k < 200 && hi - lo > 0; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      (lmi_lambda_max(rc.A, rc.B, 2, r.X, cst, wc, mid) < 0 ? hi : lo) = mid;
    }
    SCOPED_TRACE("seed " + std::to_string(seed) + ", rho* = " + std::to_string(hi));
    EXPECT_FALSE(cc::kyp_check_lmi_test(rc.A, rc.B, 2, r.X, 1.0, cst, wc, hi));
    EXPECT_FALSE(cc::kyp_check_lmi_test(rc.A, rc.B, 2, r.X, 1.0, cst, wc, lo));
    EXPECT_TRUE(cc::kyp_check_lmi_test(rc.A, rc.B, 2, r.X, 1.0, cst, wc, hi * (1 + 1e-4)));
    EXPECT_TRUE(independent_lmi_test_check(rc.A, rc.B, 2, r.X, 1.0, cst, wc, hi * (1 + 1e-4)).holds());
    ++tested;
  }
  EXPECT_GE(tested, 4);
}

/// Strongly non-normal A (upper triangular, large off-diagonal part), spectral radius sr.
Mat non_normal(Index n, unsigned seed, double sr) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.0, 2.0);
  std::normal_distribution<double> nd;
  Mat A = Mat::Zero(n, n);
  for (Index i = 0; i < n; ++i) {
    A(i, i) = u(g);
    for (Index j = i + 1; j < n; ++j) A(i, j) = w(g) * nd(g);
  }
  return A * (sr / A.diagonal().cwiseAbs().maxCoeff());
}

TEST(ExactDesign, NonNormalNearSpectralRadiusCertificatesHoldIndependently) {
  // The regime where the Riccati X of rho itself has a state-block slack far below the rounding
  // of forming eq:LMI_test (tiny c omega: rho a hair above the spectral radius of a non-normal A;
  // tests/soundness instances 1009 and 1033 are of this class): the design either proves a
  // better-centred X (the DARE at rho' < rho) or declines; whatever it claims holds in the
  // independent check built here, and it claims at least half of them.
  int claimed = 0, shifted = 0, cases = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    const Index n = 3 + static_cast<Index>(seed % 5);
    const double sr = 0.3 + 0.07 * seed;
    const Mat A = non_normal(n, seed, sr);
    const Mat B = random_matrix(n, 1 + seed % 3, seed + 200);
    const int N = 1 + static_cast<int>(seed % 3);
    const double theta = 0.5 * std::sqrt(static_cast<double>(seed));
    auto eta = [](double w) { return 0.3 + 0.1 * w * w; };
    for (double f : {0.01, 0.002}) {
      const double rho = sr + f * (1.0 - sr);
      ++cases;
      const auto r = cc::exact_design(A, B, N, theta, eta, rho);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", f " + std::to_string(f) + ": " + r.message);
      ASSERT_EQ(r.status, coevo::Status::Solved);
      if (!r.verified) continue;
      ASSERT_EQ(r.backing, cc::Backing::RiccatiLmi);
      ++claimed;
      if (r.riccati_rho < rho) ++shifted;
      EXPECT_LE(r.riccati_rho, rho);
      const double wc = r.omega_certified;
      EXPECT_LE(wc, r.omega);
      EXPECT_GE(wc, r.omega * (1 - 1e-5));
      const auto chk = independent_lmi_test_check(A, B, N, r.X, 1.0, theta / eta(wc), wc, rho);
      EXPECT_TRUE(chk.holds()) << "lambda_max " << chk.lambda_max_M << " / " << chk.allowance << ", scaled "
                               << chk.lambda_max_S << " / " << chk.allowance_S;
    }
  }
  RecordProperty("claimed", claimed);
  RecordProperty("shifted", shifted);
  // measured (Release): 11 of the 16 claimed, all with the X of rho itself (shifted = 0); the
  // others are declined, never claimed falsely
  EXPECT_GE(claimed, cases / 2);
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
