// Proposition prop:controller-omega-BMI: the data, eq:LMI_test at one (omega, rho), its printed
// check, and the bounded-real gain (include/coevo/certificate/light_touch.hpp). The searches are
// in light_touch_search.cpp.
#include "coevo/certificate/light_touch.hpp"

#include <cmath>
#include <utility>

#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/sdp/settings.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "common.hpp"

namespace coevo::certificate {

LightTouchProblem LightTouchProblem::from(const dynamics::MarketInstance& inst) {
  inst.validate();
  LightTouchProblem p;
  p.A = inst.A_F_dense();
  p.B = inst.B_F_dense();
  p.N = inst.N;
  auto constants = detail::market_constants(inst);
  p.theta_hat = constants.theta_hat;
  p.eta = std::move(constants.eta);
  p.constants_source = std::move(constants.source);
  return p;
}

Mat LightTouchProblem::Bbar() const {
  Mat Bb(B.rows(), B.cols() * N);
  for (Index i = 0; i < N; ++i) Bb.middleCols(i * B.cols(), B.cols()) = B;  // [B ... B], firm-major y
  return Bb;
}

double LightTouchProblem::c(double omega) const { return theta_hat / eta(omega); }

void LightTouchProblem::validate() const {
  validate::square(A, "LightTouchProblem::A");
  validate::finite(A, "LightTouchProblem::A");
  validate::finite(B, "LightTouchProblem::B");
  if (A.rows() < 1) throw invalid_input("LightTouchProblem::A must be at least 1 x 1");
  if (B.rows() != A.rows() || B.cols() < 1)
    throw invalid_input("LightTouchProblem::B must be " + std::to_string(A.rows()) + " x m (m >= 1), got " +
                        std::to_string(B.rows()) + " x " + std::to_string(B.cols()));
  if (N < 1) throw invalid_input("LightTouchProblem::N must be >= 1, got " + std::to_string(N));
  if (!(theta_hat >= 0.0) || !std::isfinite(theta_hat))
    throw invalid_input("LightTouchProblem::theta_hat must be finite and >= 0, got " + std::to_string(theta_hat));
  if (!eta) throw invalid_input("LightTouchProblem::eta is empty (expected a callable eta(omega) > 0)");
  validate::schur_stable(A, "LightTouchProblem::A");  // Theorem th:stability: Lambda(A) in B_1
}

void detail::check_light_touch_point(const LightTouchProblem& p, double omega, double rho, const char* who) {
  if (!(omega >= 0.0 && omega <= 1.0)) throw invalid_input(std::string(who) + ": omega must lie in [0, 1], got " + std::to_string(omega));
  if (!(rho > 0.0 && rho <= 1.0)) throw invalid_input(std::string(who) + ": rho must lie in (0, 1], got " + std::to_string(rho));
  const double e = p.eta(omega);
  if (!(e > 0.0) || !std::isfinite(e))
    throw invalid_input(std::string(who) + ": eta(omega) must be positive and finite, got " + std::to_string(e) +
                        " at omega = " + std::to_string(omega));
}

PrintedCheck check_lmi_test(const LightTouchProblem& p, double omega, double rho, const Mat& X,
                            double lambda, double rel_tol) {
  const Index n = p.A.rows();
  // entry checks (docs/reliability.md): X is the candidate under test, so X not PD is a finding
  // (holds = false), but a wrong size or a NaN is bad input
  validate::dimensions(X, n, n, "check_lmi_test: X");
  validate::finite(X, "check_lmi_test: X");
  validate::finite(lambda, "check_lmi_test: lambda");
  const Mat Bb = p.Bbar();
  const Index nu = Bb.cols();
  const double c = p.c(omega);
  // paper eq:LMI_test, as printed: blocks (n, N m, n)
  Mat M = Mat::Zero(2 * n + nu, 2 * n + nu);
  M.topLeftCorner(n, n) = -rho * rho * X + lambda * c * c * omega * omega * Mat::Identity(n, n);
  M.block(n, n, nu, nu) = -lambda * Mat::Identity(nu, nu);
  M.block(n + nu, 0, n, n) = X * p.A;
  M.block(n + nu, n, n, nu) = omega * X * Bb;
  M.block(0, n + nu, n, n) = p.A.transpose() * X;
  M.block(n, n + nu, nu, n) = omega * Bb.transpose() * X;
  M.bottomRightCorner(n, n) = -X;
  PrintedCheck ck;
  ck.lambda_max = detail::lambda_max_sym(M);
  ck.lambda_min_X = detail::lambda_min_sym(X);
  ck.margin = std::min(-ck.lambda_max, ck.lambda_min_X);
  const double scale = std::max({1.0, M.cwiseAbs().maxCoeff()});
  ck.holds = ck.margin > rel_tol * scale && lambda >= 0.0 && M.allFinite();
  return ck;
}

LmiTestResult certify_light_touch(const LightTouchProblem& p, double omega, double rho, const Settings& settings) {
  p.validate();
  detail::check_settings(settings);
  detail::check_light_touch_point(p, omega, rho, "certify_light_touch");
  Timer timer;
  const Index n = p.A.rows(), m = p.B.cols(), nu = m * p.N;
  const double eta = p.eta(omega), c = p.theta_hat / eta, k2 = c * c * omega * omega;

  lmi::Model model;
  const auto X = model.symmetric(n, "X");
  const auto lam = model.scalar("lambda");
  const lmi::Expr Xe(X);
  const SpMat A = detail::sp(p.A), At = detail::sp(p.A.transpose());
  if (settings.formulation == Formulation::AsPrinted) {
    const Mat Bb = p.Bbar();
    lmi::SymmetricBlocks M({n, nu, n});  // paper eq:LMI_test
    M.set(0, 0, -rho * rho * Xe + k2 * lmi::scaled_identity(lam, n));
    M.set(1, 1, -lmi::scaled_identity(lam, nu));
    M.set(2, 0, Xe * A);
    M.set(2, 1, omega * (Xe * detail::sp(Bb)));
    M.set(2, 2, -Xe);
    model.add_lmi(M, lmi::Sense::NegativeDefinite, "eq:LMI_test");
  } else {
    // Schur complement of -X and Bbar = sqrt(N) B U' (U'U = I_m): the same feasible set,
    //   [A'XA - rho^2 X + lambda c^2 w^2 I, w A'X Bt; ., w^2 Bt'X Bt - lambda I]
    //   = L'XL - rho^2 E'XE + lambda D,  L = [A, w Bt], E = [I, 0], D = diag(c^2 w^2 I_n, -I_m),
    // written as one congruence so that each F_i is two outer products (l_p l_q', e_p e_q'):
    // the Schur matrix is then formed from 2 instead of 5 factor terms per constraint
    const Mat Bt = std::sqrt(static_cast<double>(p.N)) * p.B;
    Mat L(n, n + m);
    L << p.A, omega * Bt;
    Mat E = Mat::Zero(n, n + m);
    E.leftCols(n).setIdentity();
    Vec dvec(n + m);
    dvec.head(n).setConstant(k2);
    dvec.tail(m).setConstant(-1.0);
    const SpMat Ls = detail::sp(L), Lst = detail::sp(L.transpose());
    const SpMat Es = detail::sp(E), Est = detail::sp(E.transpose());
    const SpMat D = detail::sp(Mat(dvec.asDiagonal()));
    lmi::SymmetricBlocks M({n + m});
    M.set(0, 0, Lst * Xe * Ls - rho * rho * (Est * Xe * Es) + lam * D);
    model.add_lmi(M, lmi::Sense::NegativeDefinite, "eq:LMI_test (compressed)");
  }
  model.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  detail::normalize(model, X, lam, k2 == 0.0, settings);

  const auto sol = lmi::solve(model, detail::backend_of(settings), settings.verify_rel_tol);
  LmiTestResult cert;
  cert.label = "eq:LMI_test";
  cert.rho = rho;
  cert.omega = omega;
  detail::fill_from_solution(cert, sol);
  cert.X = sol.values[X];
  cert.lambda = sol.values.scalar(lam);
  const auto ck = check_lmi_test(p, omega, rho, cert.X, cert.lambda, settings.verify_rel_tol);
  cert.margin = ck.margin;
  cert.verified = ck.holds;
  cert.cond_X = detail::condition_number_spd(cert.X);
  cert.constants.theta = p.theta_hat * omega;
  cert.constants.eta = eta;
  cert.constants.theta_over_eta = c * omega;
  cert.constants.source = p.constants_source;
  cert.time_s = timer.seconds();
  return cert;
}

GainResult bounded_real_gain(const LightTouchProblem& p, double rho, const Settings& settings) {
  p.validate();
  detail::check_settings(settings);
  Timer timer;
  const Index n = p.A.rows(), m = p.B.cols();
  lmi::Model model;
  const auto P = model.symmetric(n, "P");
  const auto g = model.scalar("g");
  const lmi::Expr Pe(P);
  // bounded-real lemma for (rho z I - A)^{-1} Bt, [A'PA - rho^2 P + I, A'P Bt; ., Bt'P Bt - g I]
  // = L'PL - rho^2 E'PE + diag(I_n, 0) - g diag(0, I_m), L = [A, Bt], E = [I, 0] (one congruence,
  // two factor terms per F_i, as in certify_light_touch)
  const Mat Bt = std::sqrt(static_cast<double>(p.N)) * p.B;
  Mat L(n, n + m);
  L << p.A, Bt;
  Mat E = Mat::Zero(n, n + m);
  E.leftCols(n).setIdentity();
  Vec top = Vec::Zero(n + m), bottom = Vec::Zero(n + m);
  top.head(n).setOnes();
  bottom.tail(m).setOnes();
  const SpMat Ls = detail::sp(L), Lst = detail::sp(L.transpose());
  const SpMat Es = detail::sp(E), Est = detail::sp(E.transpose());
  lmi::SymmetricBlocks M({n + m});
  M.set(0, 0, Lst * Pe * Ls - rho * rho * (Est * Pe * Es) + lmi::Expr::constant(detail::sp(Mat(top.asDiagonal()))) -
                  g * detail::sp(Mat(bottom.asDiagonal())));
  model.add_lmi(M, lmi::Sense::NegativeSemidefinite, "bounded real");
  model.add_lmi(P, lmi::Sense::PositiveSemidefinite, "P >= 0");
  model.minimize(lmi::value(g));
  auto sol = lmi::solve(model, detail::backend_of(settings), settings.verify_rel_tol);
  if (!settings.backend && !is_usable(sol.sdp.status)) {
    // Near the spectral radius the optimal P is ill-conditioned (eigenvalues ~ 1/(rho^2 - sr^2))
    // and the default fraction-to-boundary 0.95 can hit the cone's boundary from the second
    // iteration on; a shorter step (SDPA's 0.9) keeps the iterates central (docs/certificates.md)
    sdp::Settings shorter;
    shorter.step_to_boundary = 0.9;
    auto retry = lmi::solve(model, lmi::sdp_backend(shorter), settings.verify_rel_tol);
    if (is_usable(retry.sdp.status)) sol = std::move(retry);
  }
  GainResult r;
  r.status = sol.sdp.status;
  const double gv = sol.values.scalar(g);
  r.h = gv > 0.0 ? std::sqrt(gv) : 0.0;
  r.time_s = timer.seconds();
  return r;
}

}  // namespace coevo::certificate
