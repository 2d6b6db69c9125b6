// Theorem th:stability through eq:LMI (include/coevo/certificate/stability.hpp).
#include "coevo/certificate/stability.hpp"

#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/certificate/search.hpp"
#include "common.hpp"

namespace coevo::certificate {

void StabilityData::validate() const {
  validate::square(A, "StabilityData::A");
  validate::finite(A, "StabilityData::A");
  validate::finite(B, "StabilityData::B");
  validate::finite(K, "StabilityData::K");
  if (A.rows() < 1) throw invalid_input("StabilityData::A must be at least 1 x 1");
  if (B.rows() != A.rows())
    throw invalid_input("StabilityData::B must have " + std::to_string(A.rows()) + " rows (as A), got " +
                        std::to_string(B.rows()));
  if (K.rows() != B.cols() || K.cols() < 1)
    throw invalid_input("StabilityData::K must have " + std::to_string(B.cols()) + " rows (B's columns), got " +
                        std::to_string(K.rows()) + " x " + std::to_string(K.cols()));
  if (!(theta_over_eta >= 0.0) || !std::isfinite(theta_over_eta))
    throw invalid_input("StabilityData::theta_over_eta must be finite and >= 0, got " + std::to_string(theta_over_eta));
  validate::schur_stable(A, "StabilityData::A");  // Theorem th:stability: Lambda(A) in B_1
}

namespace {

/// eq:LMI as printed, built with Eigen from (X, lambda); margin = min(-lambda_max, lambda_min(X)).
double printed_margin(const StabilityData& d, double rho, const Mat& X, double lambda, double& scale) {
  const Index n = d.A.rows();
  const Mat BK = d.B * d.K;
  const Index p = BK.cols();
  Mat M(n + p, n + p);  // paper eq:LMI
  M.topLeftCorner(n, n) = d.A.transpose() * X * d.A - rho * rho * X +
                          lambda * d.theta_over_eta * d.theta_over_eta * Mat::Identity(n, n);
  M.topRightCorner(n, p) = d.A.transpose() * X * BK;
  M.bottomLeftCorner(p, n) = M.topRightCorner(n, p).transpose();
  M.bottomRightCorner(p, p) = BK.transpose() * X * BK - lambda * Mat::Identity(p, p);
  scale = std::max({1.0, M.cwiseAbs().maxCoeff(), X.cwiseAbs().maxCoeff()});
  return std::min(-detail::lambda_max_sym(M), detail::lambda_min_sym(X));
}

}  // namespace

LmiTestResult certify_stability(const StabilityData& data, double rho, const Settings& settings) {
  data.validate();
  detail::check_settings(settings);
  if (!(rho > 0.0 && rho <= 1.0)) throw invalid_input("certify_stability: rho must lie in (0, 1], got " + std::to_string(rho));
  Timer timer;
  const Index n = data.A.rows();
  const Mat BK = data.B * data.K;
  const Index p = BK.cols();
  const double k2 = data.theta_over_eta * data.theta_over_eta;

  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  const auto lam = m.scalar("lambda");
  const SpMat A = detail::sp(data.A), At = detail::sp(data.A.transpose());
  const SpMat G = detail::sp(BK), Gt = detail::sp(BK.transpose());
  lmi::SymmetricBlocks M({n, p});  // paper eq:LMI
  M.set(0, 0, At * lmi::Expr(X) * A - rho * rho * lmi::Expr(X) + k2 * lmi::scaled_identity(lam, n));
  M.set(1, 0, Gt * lmi::Expr(X) * A);
  M.set(1, 1, Gt * lmi::Expr(X) * G - lmi::scaled_identity(lam, p));
  m.add_lmi(M, lmi::Sense::NegativeDefinite, "eq:LMI");
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  detail::normalize(m, X, lam, k2 == 0.0, settings);

  const auto sol = lmi::solve(m, detail::backend_of(settings), settings.verify_rel_tol);
  LmiTestResult c;
  c.label = "th:stability eq:LMI";
  c.rho = rho;
  detail::fill_from_solution(c, sol);
  c.X = sol.values[X];
  c.lambda = sol.values.scalar(lam);
  double scale = 1.0;
  c.margin = printed_margin(data, rho, c.X, c.lambda, scale);
  c.verified = c.margin > settings.verify_rel_tol * scale && c.lambda >= 0.0;
  c.cond_X = detail::condition_number_spd(c.X);
  c.constants.theta_over_eta = data.theta_over_eta;
  c.constants.source = "theta/eta given";
  c.time_s = timer.seconds();
  return c;
}

RateResult best_rate(const StabilityData& data, const Settings& settings, double tol, double rho_hi) {
  data.validate();
  if (!(tol > 0.0)) throw invalid_input("best_rate: tol must be > 0, got " + std::to_string(tol));
  if (!(rho_hi > 0.0 && rho_hi <= 1.0)) throw invalid_input("best_rate: rho_hi must lie in (0, 1], got " + std::to_string(rho_hi));
  Timer timer;
  RateResult r;
  const double sr = detail::spectral_radius_dense(data.A);
  r.rho_infeasible = sr;
  std::optional<LmiTestResult> best;
  auto feasible = [&](double /*omega*/, double rho) {
    ++r.lmi_solves;
    auto c = certify_stability(data, rho * rho_hi, settings);
    if (!c.verified) return false;
    best = std::move(c);
    return true;
  };
  if (sr >= rho_hi) {  // no rho <= rho_hi can certify (X > 0, A'XA < rho^2 X needs rho > sr)
    r.time_s = timer.seconds();
    return r;
  }
  const auto out = search::smallest_rho(feasible, 1.0, sr / rho_hi, tol / rho_hi);
  r.certified = out.found;
  if (best) {
    r.rho = best->rho;
    r.certificate = *best;
  }
  r.time_s = timer.seconds();
  return r;
}

}  // namespace coevo::certificate
