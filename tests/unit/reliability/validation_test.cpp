// Issue 8 part 1: the entry checks of every public module, one test per row group of the table in
// docs/reliability.md. Each error must name the argument, the expected property and what was
// found ("<argument>: expected <property>, found <what>" for core/validate.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/network.hpp"
#include "coevo/certificate/stability.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/coevolution/coevolution.hpp"
#include "coevo/coevolution/market_game.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/lti.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/network.hpp"
#include "coevo/lmi/expression.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
using ::testing::HasSubstr;
namespace cert = coevo::certificate;
namespace v = coevo::validate;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const coevo::invalid_input& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<other exception> ") + e.what();
  }
  return "<no exception>";
}

Mat unstable_A() {
  Mat A(2, 2);
  A << 1.1, 0.2, 0.0, 0.5;  // eigenvalues 1.1, 0.5
  return A;
}

/// sup over the unit circle of ||(rho z I - A)^{-1} G||_2: a sweep of theta in [0, pi] (real data),
/// then golden-section refinement around the sweep's best point.
double circle_gain(const Mat& A, const Mat& G, double rho) {
  using Cd = std::complex<double>;
  const double pi = std::acos(-1.0);
  const auto at = [&](double theta) {
    const Eigen::MatrixXcd Z = rho * std::exp(Cd(0.0, theta)) * Eigen::MatrixXcd::Identity(A.rows(), A.rows()) - A.cast<Cd>();
    const Eigen::MatrixXcd H = Z.partialPivLu().solve(G.cast<Cd>());
    return Eigen::JacobiSVD<Eigen::MatrixXcd>(H).singularValues()(0);
  };
  const int K = 2000;
  int best_k = 0;
  double best = -1.0;
  for (int k = 0; k <= K; ++k) {
    const double v = at(pi * k / K);
    if (v > best) {
      best = v;
      best_k = k;
    }
  }
  double a = pi * std::max(0, best_k - 1) / K, b = pi * std::min(K, best_k + 1) / K;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int it = 0; it < 80; ++it) {
    const double x1 = b - g * (b - a), x2 = a + g * (b - a);
    if (at(x1) > at(x2)) b = x2; else a = x1;
  }
  return std::max(best, at(0.5 * (a + b)));
}

/// The smallest rho > spectral radius with c * circle_gain(rho) < 1 (bisection; the gain
/// decreases in rho).
double smallest_bounded_real_rho(const Mat& A, const Mat& G, double c) {
  double lo = v::spectral_radius(A), hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (c * circle_gain(A, G, mid) < 1.0) hi = mid; else lo = mid;
  }
  return hi;
}

// ---- core/validate.hpp: the helpers ----

TEST(ValidateHelpers, PositiveDefiniteAndSemidefinite) {
  Mat Q = Mat::Identity(3, 3);
  EXPECT_NO_THROW(v::positive_definite(Q, "Q_1"));
  Q(2, 2) = 0.0;
  EXPECT_NO_THROW(v::positive_semidefinite(Q, "Q_1"));
  EXPECT_THAT(message_of([&] { v::positive_definite(Q, "Q_1"); }),
              HasSubstr("Q_1: expected a symmetric positive definite matrix, found lambda_min = 0"));
  Q(2, 2) = -0.5;
  EXPECT_THAT(message_of([&] { v::positive_semidefinite(Q, "R_2"); }),
              HasSubstr("R_2: expected a symmetric positive semidefinite matrix, found lambda_min = -0.5"));
  Q(0, 1) = 1.0;  // asymmetric is reported as such, before definiteness
  EXPECT_THAT(message_of([&] { v::positive_definite(Q, "X"); }), HasSubstr("X: expected a symmetric matrix"));
  Q = Mat::Identity(2, 2);
  Q(1, 1) = kNaN;
  EXPECT_THAT(message_of([&] { v::positive_definite(Q, "X"); }), HasSubstr("X: expected finite entries"));
  EXPECT_THAT(message_of([&] { v::positive_definite(Mat(0, 0), "X"); }), HasSubstr("X: expected at least 1 x 1"));
}

TEST(ValidateHelpers, SchurStablePointsToThePreStabilizingGain) {
  Mat A = 0.5 * Mat::Identity(2, 2);
  EXPECT_NO_THROW(v::schur_stable(A, "A"));
  const std::string msg = message_of([] { v::schur_stable(unstable_A(), "A"); });
  EXPECT_THAT(msg, HasSubstr("A: expected a Schur matrix (spectral radius < 1), found spectral radius 1.1"));
  EXPECT_THAT(msg, HasSubstr("pre-stabilizing gain H"));
  EXPECT_THAT(msg, HasSubstr("remark after Theorem th:stability"));
  // a rotation with |lambda| = 1 is not Schur either (marginal)
  Mat R(2, 2);
  R << 0, -1, 1, 0;
  EXPECT_THAT(message_of([&] { v::schur_stable(R, "A"); }), HasSubstr("A: expected a Schur matrix"));
  EXPECT_THAT(message_of([] { v::schur_stable(Mat(2, 3), "A"); }), HasSubstr("A: expected a square matrix"));
  EXPECT_NEAR(v::spectral_radius(unstable_A()), 1.1, 1e-14);
}

TEST(ValidateHelpers, RangesAndScalars) {
  EXPECT_NO_THROW(v::in_half_open(0.0, 0.0, 1.0, "rho"));
  EXPECT_THAT(message_of([] { v::in_half_open(1.0, 0.0, 1.0, "rho"); }),
              HasSubstr("rho: expected a value in [0, 1), found 1"));
  EXPECT_THAT(message_of([] { v::in_half_open(kNaN, 0.0, 1.0, "rho"); }), HasSubstr("found nan"));
  EXPECT_THAT(message_of([] { v::in_range(-0.1, 0.0, 1.0, "omega"); }),
              HasSubstr("omega: expected a value in [0, 1], found -0.1"));
  EXPECT_THAT(message_of([] { v::finite(kInf, "tol"); }), HasSubstr("tol: expected a finite value, found inf"));
  EXPECT_THAT(message_of([] { v::greater_than(0.0, 0.0, "margin"); }),
              HasSubstr("margin: expected a finite value > 0, found 0"));
  EXPECT_THAT(message_of([] { v::at_least(kInf, 0.0, "theta"); }), HasSubstr("theta: expected a finite value >= 0"));
  EXPECT_THAT(message_of([] { v::size(Vec(3), 4, "xbar_1"); }), HasSubstr("xbar_1: expected 4 entries, found 3 entries"));
}

// ---- certificate: Theorem th:stability needs A Schur; omega in [0, 1]; rho in (0, 1] ----

TEST(CertificateValidation, StabilityRejectsNonSchurAWithThePreStabilizingHint) {
  cert::StabilityData d{unstable_A(), Mat::Ones(2, 1), Mat::Ones(1, 1), 0.1};
  const std::string msg = message_of([&] { (void)cert::certify_stability(d, 0.9); });
  EXPECT_THAT(msg, HasSubstr("StabilityData::A: expected a Schur matrix"));
  EXPECT_THAT(msg, HasSubstr("pre-stabilizing gain"));
  EXPECT_THAT(message_of([&] { (void)cert::best_rate(d); }), HasSubstr("StabilityData::A: expected a Schur matrix"));
  // the remedy of the remark: A + B H Schur, then the same data certify
  Mat H(1, 2);
  H << -0.8, -0.2;  // A + B H = [[0.3, 0], [-0.8, 0.3]]: eigenvalues 0.3
  d.A = unstable_A() + d.B * H;
  const double rho = 0.9;
  const auto c = cert::certify_stability(d, rho);
  ASSERT_TRUE(c.verified) << c.message;
  // eq:LMI rebuilt here from the returned (X, lambda) with Eigen alone: negative definite, X > 0
  const Mat G = d.B * d.K;
  const double t = d.theta_over_eta;
  Mat M(3, 3);
  M.topLeftCorner(2, 2) = d.A.transpose() * c.X * d.A - rho * rho * c.X + c.lambda * t * t * Mat::Identity(2, 2);
  M.topRightCorner(2, 1) = d.A.transpose() * c.X * G;
  M.bottomLeftCorner(1, 2) = M.topRightCorner(2, 1).transpose();
  M.bottomRightCorner(1, 1) = G.transpose() * c.X * G - c.lambda * Mat::Identity(1, 1);
  const double lmax = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (M + M.transpose())).eigenvalues().maxCoeff();
  const double xmin = Eigen::SelfAdjointEigenSolver<Mat>(0.5 * (c.X + c.X.transpose())).eigenvalues().minCoeff();
  EXPECT_LT(lmax, 0.0);
  EXPECT_GT(xmin, 0.0);
  EXPECT_GT(c.lambda, 0.0);
  // The best certified rate against the bounded-real form of eq:LMI, computed here: eq:LMI is
  // feasible at rho exactly when A / rho is Schur and (theta/eta) sup_{|z|=1} ||(rho z I - A)^{-1} B K|| < 1
  // (divide eq:LMI by rho^2: the discrete bounded real lemma with C = (theta/eta)/rho I, gamma = 1/rho).
  const double rho_true = smallest_bounded_real_rho(d.A, G, t);
  const auto rate = cert::best_rate(d);
  ASSERT_TRUE(rate.certified) << rate.certificate.message;
  EXPECT_GE(rate.rho, rho_true - 1e-9) << "certified below the true boundary " << rho_true;
  EXPECT_LE(rate.rho, rho_true + 1e-4) << "boundary " << rho_true;  // SDP accuracy (shared/reference README)
  EXPECT_TRUE(rate.certificate.verified);
  d.A = 0.5 * Mat::Identity(2, 2);
  for (double rho : {0.0, -0.1, 1.5, kNaN})
    EXPECT_THROW((void)cert::certify_stability(d, rho), coevo::invalid_input) << rho;
  d.theta_over_eta = kNaN;
  EXPECT_THROW((void)cert::certify_stability(d, 0.9), coevo::invalid_input);
}

cert::LightTouchProblem light_touch(const Mat& A) {
  cert::LightTouchProblem p;
  p.A = A;
  p.B = Mat::Ones(A.rows(), 1);
  p.N = 2;
  p.theta_hat = 0.1;
  p.eta = [](double) { return 1.0; };
  return p;
}

TEST(CertificateValidation, LightTouchChecksSchurOmegaRho) {
  EXPECT_THAT(message_of([] { (void)cert::certify_light_touch(light_touch(unstable_A()), 0.5, 0.9); }),
              HasSubstr("LightTouchProblem::A: expected a Schur matrix"));
  const auto p = light_touch(0.5 * Mat::Identity(2, 2));
  for (double omega : {-0.1, 1.1, kNaN})
    EXPECT_THAT(message_of([&] { (void)cert::certify_light_touch(p, omega, 0.9); }), HasSubstr("omega must lie in [0, 1]"));
  for (double rho : {0.0, 1.01, kNaN})
    EXPECT_THAT(message_of([&] { (void)cert::certify_light_touch(p, 0.5, rho); }), HasSubstr("rho must lie in (0, 1]"));
  auto q = p;
  q.eta = [](double) { return -1.0; };
  EXPECT_THAT(message_of([&] { (void)cert::certify_light_touch(q, 0.5, 0.9); }), HasSubstr("eta(omega) must be positive"));
  q = p;
  q.B = Mat::Ones(3, 1);
  EXPECT_THROW((void)cert::certify_light_touch(q, 0.5, 0.9), coevo::invalid_input);
  // the independent check: X is the candidate (not PD -> holds = false), but its size is checked
  EXPECT_THAT(message_of([&] { (void)cert::check_lmi_test(p, 0.5, 0.9, Mat::Identity(3, 3), 1.0); }),
              HasSubstr("check_lmi_test: X: expected 2 x 2, found 3 x 3"));
  EXPECT_FALSE(cert::check_lmi_test(p, 0.5, 0.9, -Mat::Identity(2, 2), 1.0).holds);
}

TEST(CertificateValidation, NetworkChecksSchurThroughDelta1) {
  cert::NetworkProblem p;
  p.alpha = 0.75;
  p.tau_L = (2.0 * Mat::Identity(3, 3)).sparseView();  // A_F = -1.25 I: not Schur
  p.B_F = Mat::Ones(3, 1).sparseView();
  p.N = 2;
  p.theta_hat = 0.1;
  p.eta = [](double) { return 1.0; };
  const std::string msg = message_of([&] { (void)cert::network_deltas(p); });
  EXPECT_THAT(msg, HasSubstr("NetworkProblem::A_F = alpha I - tau_L: expected a Schur matrix"));
  EXPECT_THAT(msg, HasSubstr("found spectral radius 1.25"));
  p.tau_L = (0.5 * Mat::Identity(3, 3)).sparseView();  // A_F = 0.25 I
  EXPECT_NO_THROW((void)cert::network_deltas(p));
  Mat asym = 0.5 * Mat::Identity(3, 3);
  asym(0, 1) = 0.1;
  p.tau_L = asym.sparseView();
  EXPECT_THROW(p.validate(), coevo::invalid_input);
}

TEST(CertificateValidation, ExactDesignChecksSchurAndArguments) {
  const Mat B = Mat::Ones(2, 1);
  cert::ExactDesigner d;
  EXPECT_THAT(message_of([&] { d.setup(unstable_A(), B, 2, 0.1, cert::constant_eta(1.0)); }),
              HasSubstr("A: expected a Schur matrix (spectral radius < 1), found spectral radius 1.1"));
  Mat An(2, 2);
  An << 1.5, 0.1, 0.0, 0.2;  // not symmetric: the dense level-set route
  const SpMat As = An.sparseView();
  EXPECT_THAT(message_of([&] { d.setup(As, B, 2, 0.1, cert::constant_eta(1.0)); }), HasSubstr("expected a Schur matrix"));
  d.setup(Mat(0.5 * Mat::Identity(2, 2)), B, 2, 0.1, cert::constant_eta(1.0));
  EXPECT_THROW((void)d.solve(-0.5), coevo::invalid_input);
  EXPECT_THROW((void)d.solve(kNaN), coevo::invalid_input);
  EXPECT_THAT(message_of([&] { (void)d.rho_min(1.5); }), HasSubstr("omega: expected a value in [0, 1], found 1.5"));
}

// kyp_check_lmi_test claims X > 0 only when a Cholesky proves it with the rounding allowance.
// X = G G' with an integer 3 x 2 matrix G is exactly singular (rank 2) and exactly representable;
// the last pivot of its Jacobi-scaled Cholesky is pure rounding noise, so a Cholesky without the
// allowance accepts some of them. With A = 0, B = 0, c = 0 the matrix of eq:LMI_test is
// blkdiag(-rho^2 X, -lambda I, -X): the check reduces to "X > 0", false for every such X.
TEST(CertificateValidation, ExactCheckNeverProvesAnExactlySingularX) {
  std::mt19937 gen(20261222);
  std::uniform_int_distribution<int> entry(-6, 6);
  int naive_accepts = 0, cases = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Mat G(3, 2);
    for (Index i = 0; i < 3; ++i)
      for (Index j = 0; j < 2; ++j) G(i, j) = entry(gen);
    const Mat X = G * G.transpose();  // small integers: exact, rank <= 2
    if ((X.diagonal().array() <= 0.0).any()) continue;
    // what a Cholesky without the allowance says (the same Jacobi scaling)
    const Vec dinv = X.diagonal().array().rsqrt().matrix();
    Mat T = dinv.asDiagonal() * X * dinv.asDiagonal();
    T = 0.5 * (T + T.transpose());
    if (Eigen::LLT<Mat>(T).info() == Eigen::Success) ++naive_accepts;
    ++cases;
    EXPECT_FALSE(cert::kyp_check_lmi_test(Mat::Zero(3, 3), Mat::Zero(3, 1), 1, X, 1.0, 0.0, 1.0, 1.0))
        << "singular X = G G', G = " << G;
  }
  EXPECT_GT(naive_accepts, 0) << "no case where rounding alone makes a Cholesky accept (of " << cases << ")";
}

// ---- dynamics ----

TEST(DynamicsValidation, LtiNetworkMarket) {
  EXPECT_THROW(coevo::dynamics::LtiSystem(Mat::Identity(2, 2), Mat::Ones(3, 1)), coevo::invalid_input);
  Mat A = Mat::Identity(2, 2) * 0.5;
  A(0, 1) = kNaN;
  EXPECT_THROW(coevo::dynamics::LtiSystem(A, Mat::Ones(2, 1)), coevo::invalid_input);
  // I - A singular: no unique equilibrium
  EXPECT_THROW(coevo::dynamics::SteadyStateSolver(SpMat(Mat::Identity(2, 2).sparseView())), coevo::invalid_input);
  // network edges
  EXPECT_THROW(coevo::dynamics::Network(3, 1, {{0, 0, 1.0}}), coevo::invalid_input);       // self-loop
  EXPECT_THROW(coevo::dynamics::Network(3, 1, {{0, 5, 1.0}}), coevo::invalid_input);       // out of range
  EXPECT_THROW(coevo::dynamics::Network(3, 1, {{0, 1, -1.0}}), coevo::invalid_input);      // weight
  EXPECT_THROW(coevo::dynamics::Network(3, 1, {{0, 1, kNaN}}), coevo::invalid_input);
  // A_F not Schur (tau beyond prop:stab's bound): the message points to the pre-stabilizing gain too
  coevo::dynamics::MarketSettings s;
  s.n_F = 20;
  s.num_edges = 40;
  s.tau_rule = coevo::dynamics::TauRule::Follower;
  s.tau_factor = 2.5;  // > 1 + alpha
  const std::string msg = message_of([&] { (void)coevo::dynamics::generate_market(s); });
  EXPECT_THAT(msg, HasSubstr("must be Schur"));
  EXPECT_THAT(msg, HasSubstr("pre-stabilizing gain"));
  s = {};
  s.alpha = 1.5;
  EXPECT_THAT(message_of([&] { (void)coevo::dynamics::generate_market(s); }), HasSubstr("alpha must lie in (0, 1]"));
  // MarketInstance: Q_i = q_i I > 0 and R_i = r_i I > 0 (paper: positive definite weights)
  auto inst = coevo::dynamics::default_instance();
  inst.q(1) = 0.0;
  EXPECT_THAT(message_of([&] { inst.validate(); }), HasSubstr("q(1) must be finite and > 0"));
  inst = coevo::dynamics::default_instance();
  inst.r(0) = -1.0;
  EXPECT_THAT(message_of([&] { inst.validate(); }), HasSubstr("r(0) must be finite and > 0"));
  inst = coevo::dynamics::default_instance();
  inst.budget(0) = kNaN;
  EXPECT_THROW(inst.validate(), coevo::invalid_input);
}

// ---- coevolution ----

TEST(CoevolutionValidation, GameSettingsRegistry) {
  const auto inst = coevo::dynamics::default_instance();
  EXPECT_THAT(message_of([&] { (void)coevo::coevolution::make_market_game(inst, -0.5); }),
              HasSubstr("omega must be finite and >= 0"));
  EXPECT_THROW((void)coevo::coevolution::make_market_game(inst, kNaN), coevo::invalid_input);
  coevo::coevolution::Settings s;
  s.eps = 0.0;
  ASSERT_TRUE(s.validate().has_value());
  EXPECT_THAT(*s.validate(), HasSubstr("eps"));
  s = {};
  s.max_iter = 0;
  EXPECT_THAT(*s.validate(), HasSubstr("max_iter"));
  s = {};
  s.time_limit_s = 0.0;
  EXPECT_THAT(*s.validate(), HasSubstr("time_limit_s"));
  coevo::coevolution::CertificateRegistry reg;
  EXPECT_THROW(reg.add({}), coevo::invalid_input);
  coevo::coevolution::DesignSettings ds;
  ds.rho_step = -1.0;
  EXPECT_TRUE(ds.validate().has_value());
}

// ---- lmi: model building ----

TEST(LmiValidation, ModelBuildingChecks) {
  Mat C = Mat::Identity(2, 2);
  C(0, 0) = kNaN;
  EXPECT_THAT(message_of([&] { (void)coevo::lmi::Expr::constant(C); }),
              HasSubstr("lmi::Expr::constant: expected finite entries, found entry (0, 0) = nan"));
  coevo::lmi::Model m;
  const auto X = m.symmetric(2, "X");
  EXPECT_THAT(message_of([&] { (void)(kInf * coevo::lmi::Expr(X)); }), HasSubstr("lmi::Expr: scalar factor: expected a finite value"));
  EXPECT_THAT(message_of([&] { (void)(C * coevo::lmi::Expr(X)); }), HasSubstr("lmi: left matrix factor: expected finite entries"));
  EXPECT_THROW((void)m.symmetric(0, "Z"), coevo::invalid_input);
  coevo::lmi::SymmetricBlocks M({2, 1});
  EXPECT_THROW(M.set(0, 0, coevo::lmi::Expr::constant(Mat::Identity(3, 3))), coevo::invalid_input);  // wrong block size
  EXPECT_THROW((void)coevo::lmi::SymmetricBlocks::single(coevo::lmi::Expr::constant(Mat::Ones(2, 3))),
               coevo::invalid_input);  // not square
}

}  // namespace
