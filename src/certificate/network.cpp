// Theorems th:CL_S_proc and th:decomposition, eq:lmi2_controller
// (include/coevo/certificate/network.hpp).
#include "coevo/certificate/network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "coevo/certificate/light_touch.hpp"
#include "coevo/certificate/search.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "common.hpp"

namespace coevo::certificate {

namespace {

void check_point(const NetworkProblem& p, double omega, double rho, const char* who) {
  if (!(omega >= 0.0 && omega <= 1.0)) throw invalid_input(std::string(who) + ": omega must lie in [0, 1], got " + std::to_string(omega));
  if (!(rho > 0.0 && rho <= 1.0)) throw invalid_input(std::string(who) + ": rho must lie in (0, 1], got " + std::to_string(rho));
  const double e = p.eta(omega);
  if (!(e > 0.0) || !std::isfinite(e)) throw invalid_input(std::string(who) + ": eta(omega) must be positive, got " + std::to_string(e));
}

Mat bbar(const NetworkProblem& p) {
  const Mat B = Mat(p.B_F);
  Mat Bb(B.rows(), B.cols() * p.N);
  for (Index i = 0; i < p.N; ++i) Bb.middleCols(i * B.cols(), B.cols()) = B;
  return Bb;
}

/// The outer factors of end.lmi over (x, gamma, u): G1 = [alpha I, I, I, 0] (x+), G2 = [I 0 0 0]
/// (the rho row), F2 = [zeta; gamma] = [[I 0 0 0]; [0 0 0 omega I]; [0 I 0]], and H = [I; Delta].
struct Factors {
  Mat G1, G2, F2, H, Lam;  // Lam = diag(c^2 omega^2 I_n, 0_2n, -I_Nm)
};

Factors factors(const NetworkProblem& p, double omega) {
  const Index n = p.n(), nu = p.B_F.cols() * p.N, np = n + nu, tot = 3 * n + nu;
  Factors f;
  f.G1 = Mat::Zero(n, tot);
  f.G1.leftCols(n) = p.alpha * Mat::Identity(n, n);  // script A = alpha I (A_F = alpha I - tau L_F)
  f.G1.middleCols(n, n) = Mat::Identity(n, n);
  f.G1.middleCols(2 * n, n) = Mat::Identity(n, n);
  f.G2 = Mat::Zero(n, tot);
  f.G2.leftCols(n) = Mat::Identity(n, n);
  f.F2 = Mat::Zero(np + 2 * n, tot);
  f.F2.block(0, 0, n, n) = Mat::Identity(n, n);                  // zeta_1 = x
  f.F2.block(n, 3 * n, nu, nu) = omega * Mat::Identity(nu, nu);  // zeta_2 = omega u
  f.F2.block(np, n, 2 * n, 2 * n) = Mat::Identity(2 * n, 2 * n);  // gamma
  f.H = Mat::Zero(np + 2 * n, np);
  f.H.topRows(np) = Mat::Identity(np, np);
  f.H.block(np, 0, n, n) = -Mat(p.tau_L);  // Delta = blkdiag(-tau L_F, Bbar_F)
  f.H.block(np + n, n, n, nu) = bbar(p);
  const double c = p.c(omega);
  f.Lam = Mat::Zero(tot, tot);
  f.Lam.topLeftCorner(n, n) = c * c * omega * omega * Mat::Identity(n, n);
  f.Lam.bottomRightCorner(nu, nu) = -Mat::Identity(nu, nu);
  return f;
}

}  // namespace

namespace {

/// end.lmi's and start.lmi's matrices at (X, P, lambda), with Eigen.
std::pair<Mat, Mat> s_procedure_matrices(const NetworkProblem& p, double omega, double rho, const Mat& X,
                                         const Mat& P, double lambda) {
  const auto f = factors(p, omega);
  // paper end.lmi and start.lmi
  Mat E = f.G1.transpose() * X * f.G1 - rho * rho * f.G2.transpose() * X * f.G2 +
          f.F2.transpose() * P * f.F2 + lambda * f.Lam;
  Mat S = f.H.transpose() * P * f.H;
  return {std::move(E), std::move(S)};
}

/// D M D with D = diag(|M_ii|^-1/2): the same inertia, unit diagonal; empty when a diagonal
/// entry is zero or not finite.
Mat jacobi_scaled(const Mat& M) {
  Vec d(M.rows());
  for (Index i = 0; i < M.rows(); ++i) {
    const double a = std::abs(M(i, i));
    if (!(a > 0.0) || !std::isfinite(a)) return {};
    d(i) = 1.0 / std::sqrt(a);
  }
  return d.asDiagonal() * M * d.asDiagonal();
}

}  // namespace

SProcedureCheck check_s_procedure(const NetworkProblem& p, double omega, double rho, const Mat& X,
                                  const Mat& P, double lambda, double rel_tol) {
  const auto [E, S] = s_procedure_matrices(p, omega, rho, X, P, lambda);
  SProcedureCheck ck;
  ck.end_lambda_max = detail::lambda_max_sym(E);
  ck.start_lambda_min = detail::lambda_min_sym(S);
  ck.X_lambda_min = detail::lambda_min_sym(X);
  const double scale = std::max({1.0, E.cwiseAbs().maxCoeff(), S.cwiseAbs().maxCoeff()});
  const double tol = rel_tol * scale;
  ck.holds = -ck.end_lambda_max > tol && ck.start_lambda_min > tol && ck.X_lambda_min > tol && lambda >= 0.0;
  return ck;
}

SProcedureCertificate certify_s_procedure(const NetworkProblem& p, double omega, double rho, const Settings& settings) {
  p.validate();
  detail::check_settings(settings);
  check_point(p, omega, rho, "certify_s_procedure");
  Timer timer;
  const Index n = p.n(), nu = p.B_F.cols() * p.N, np = n + nu;
  const auto f = factors(p, omega);
  lmi::Model m;
  const auto X = m.symmetric(n, "X");
  const auto P = m.symmetric(np + 2 * n, "P = [R S; S' T]");
  const auto lam = m.scalar("lambda");
  const lmi::Expr Xe(X), Pe(P);
  const SpMat G1 = detail::sp(f.G1), G2 = detail::sp(f.G2), F2 = detail::sp(f.F2), H = detail::sp(f.H);
  const SpMat G1t = SpMat(G1.transpose()), G2t = SpMat(G2.transpose()), F2t = SpMat(F2.transpose()),
              Ht = SpMat(H.transpose());
  // paper end.lmi
  lmi::Expr end = G1t * Xe * G1 - rho * rho * (G2t * Xe * G2) + F2t * Pe * F2;
  {
    const double c = p.c(omega);
    SpMat Lx(3 * n + nu, 1), Lu(3 * n + nu, 1);
    lmi::Expr lam_term(3 * n + nu, 3 * n + nu);
    SpMat D(3 * n + nu, 3 * n + nu);
    std::vector<Triplet> t;
    for (Index i = 0; i < n; ++i) t.emplace_back(static_cast<int>(i), static_cast<int>(i), c * c * omega * omega);
    for (Index i = 0; i < nu; ++i) t.emplace_back(static_cast<int>(3 * n + i), static_cast<int>(3 * n + i), -1.0);
    D.setFromTriplets(t.begin(), t.end());
    end += lam * D;
  }
  m.add_lmi(end, lmi::Sense::NegativeDefinite, "end.lmi");
  m.add_lmi(Ht * Pe * H, lmi::Sense::PositiveDefinite, "start.lmi");  // paper start.lmi
  m.add_lmi(X, lmi::Sense::PositiveDefinite, "X > 0");
  // bound on the multiplier (not w.l.o.g.; see docs/certificates.md)
  const double cap = settings.lambda_cap;
  m.add_lmi(Pe - cap * lmi::identity(np + 2 * n), lmi::Sense::NegativeSemidefinite, "P <= cap I");
  m.add_lmi(Pe + cap * lmi::identity(np + 2 * n), lmi::Sense::PositiveSemidefinite, "P >= -cap I");
  detail::normalize(m, X, lam, p.c(omega) * omega == 0.0, settings);

  const auto sol = lmi::solve(m, detail::backend_of(settings), settings.verify_rel_tol);
  SProcedureCertificate out;
  auto& c = out.base;
  c.label = "th:CL_S_proc start.lmi end.lmi";
  c.rho = rho;
  c.omega = omega;
  detail::fill_from_solution(c, sol);
  c.X = sol.values[X];
  c.lambda = sol.values.scalar(lam);
  out.P = sol.values[P];
  const auto ck = check_s_procedure(p, omega, rho, c.X, out.P, c.lambda, settings.verify_rel_tol);
  out.start_margin = ck.start_lambda_min;
  out.end_margin = -ck.end_lambda_max;
  c.margin = std::min({out.start_margin, out.end_margin, ck.X_lambda_min});
  c.verified = ck.holds;
  c.cond_X = detail::condition_number_spd(c.X);
  c.constants.theta = p.theta_hat * omega;
  c.constants.eta = p.eta(omega);
  c.constants.theta_over_eta = p.c(omega) * omega;
  c.constants.source = p.constants_source;
  c.time_s = timer.seconds();
  return out;
}

Mat reduced_matrix(ReducedVariant variant, double alpha, double c, double omega, double rho, double chi,
                   double lambda, double r1, double r2, double t1, double t2, double sigma) {
  // (x, gamma_1, gamma_2, u): the congruence of end.lmi2 with omega D (docs/certificates.md),
  // then diag(1, 1, sigma, 1) (.) diag(1, 1, sigma, 1): gamma_2 measured in units of 1 / sigma
  Mat M = Mat::Zero(4, 4);
  M(0, 0) = (alpha * alpha - rho * rho) * chi + r1 + lambda * c * c * omega * omega;
  M(0, 1) = M(1, 0) = alpha * chi;
  M(0, 2) = M(2, 0) = sigma * alpha * chi;
  M(1, 1) = chi + t1;
  M(2, 2) = sigma * sigma * chi + sigma * sigma * t2;
  M(1, 2) = M(2, 1) = variant == ReducedVariant::Derived ? sigma * chi : 0.0;  // chi 1 1' vs chi I_2
  M(3, 3) = omega * omega * r2 - lambda;
  return M;
}

namespace {

/// x > rel_tol * scale, the test of one scalar condition against the size of its own terms.
bool holds_relative(double x, double scale, double rel_tol) { return std::isfinite(x) && x > rel_tol * scale; }

}  // namespace

ReducedCheck check_reduced(const ReducedCertificate& c, double alpha, double theta_over_eta, double rel_tol) {
  const double d1 = c.deltas.delta1, d2 = c.deltas.delta2, s = c.gamma2_scale, w = c.omega;
  const Mat M4 = reduced_matrix(c.variant, alpha, theta_over_eta, w, c.rho, c.chi, c.lambda, c.r1, c.r2, c.t1,
                                c.t2, s);
  ReducedCheck ck;
  // the (x, gamma) block and the u entry are decoupled (structural zeros): each is checked on its
  // own. The block is checked after the congruence D G D, D = diag(|G_ii|^-1/2), which has G's
  // inertia and unit diagonal: a large multiplier on one coordinate (t2) no longer sets the
  // threshold of another (x); the entries of D G D are rounded to a few ulp each
  const Mat G = M4.topLeftCorner(3, 3);
  Vec dg(3);
  for (Index i = 0; i < 3; ++i) dg(i) = G(i, i) < 0.0 ? 1.0 / std::sqrt(-G(i, i)) : 0.0;
  const bool diagonal_ok = (dg.array() > 0.0).all() && dg.allFinite();
  const Mat DGD = dg.asDiagonal() * G * dg.asDiagonal();
  ck.block_margin = diagonal_ok ? -detail::lambda_max_sym(DGD) : -std::numeric_limits<double>::infinity();
  ck.u_margin = c.lambda - w * w * c.r2;
  const double r2s = s * s * c.r2, t2s = s * s * c.t2;  // start.lmi2 j = 2 times sigma^2 > 0
  ck.start1 = c.r1 + c.t1 * d1 * d1;
  ck.start2 = r2s + t2s * d2 * d2;
  const bool block_ok = M4.allFinite() && diagonal_ok && holds_relative(ck.block_margin, 1.0, rel_tol);
  const bool u_ok = holds_relative(ck.u_margin, std::max(std::abs(c.lambda), std::abs(w * w * c.r2)), rel_tol);
  const bool start_ok = holds_relative(ck.start1, std::max(std::abs(c.r1), std::abs(c.t1) * d1 * d1), rel_tol) &&
                        holds_relative(ck.start2, std::max(std::abs(r2s), std::abs(t2s) * d2 * d2), rel_tol);
  ck.holds = block_ok && u_ok && start_ok && c.chi > 0.0 && c.r1 > 0.0 && c.r2 > 0.0 && c.lambda >= 0.0;
  ck.margin = std::min({ck.block_margin, ck.u_margin, ck.start1, ck.start2, c.r1, r2s, c.chi});
  return ck;
}

namespace {

void check_deltas(const NetworkDeltas& d) {
  if (!(d.delta1 >= 0.0) || !(d.delta2 >= 0.0) || !std::isfinite(d.delta1) || !std::isfinite(d.delta2))
    throw invalid_input("certify_reduced: deltas: expected finite values >= 0, found delta1 = " +
                        std::to_string(d.delta1) + ", delta2 = " + std::to_string(d.delta2));
}

/// certify_reduced after the checks of p, d and settings, which depend on neither omega nor rho:
/// the searches make them once, not once per solve (p.validate() reads all of tau_L).
ReducedCertificate certify_reduced_checked(const NetworkProblem& p, const NetworkDeltas& d, double omega, double rho,
                                           ReducedVariant variant, const Settings& settings);

}  // namespace

ReducedCertificate certify_reduced(const NetworkProblem& p, const NetworkDeltas& d, double omega, double rho,
                                   ReducedVariant variant, const Settings& settings) {
  p.validate();
  detail::check_settings(settings);
  check_point(p, omega, rho, "certify_reduced");
  check_deltas(d);
  return certify_reduced_checked(p, d, omega, rho, variant, settings);
}

namespace {

ReducedCertificate certify_reduced_checked(const NetworkProblem& p, const NetworkDeltas& d, double omega, double rho,
                                           ReducedVariant variant, const Settings& settings) {
  check_point(p, omega, rho, "certify_reduced");
  Timer timer;
  const double eta = p.eta(omega);
  const double c = p.theta_hat / eta, a = p.alpha;
  // gamma_2 = Bbar omega u scales like omega, and so do its multipliers (t_2, r_2 ~ 1 / omega^2 as
  // omega -> 0): the congruence diag(1, 1, sigma, 1), sigma = omega, and the variables
  // r2s = sigma^2 r2, t2s = sigma^2 t2 keep every entry of order one (docs/certificates.md)
  const double sigma = omega > 0.0 ? omega : 1.0;
  const double u_coef = (omega / sigma) * (omega / sigma);  // omega^2 r2 = (omega / sigma)^2 r2s
  lmi::Model m;
  const auto chi = m.scalar("chi"), lam = m.scalar("lambda"), r1 = m.scalar("r1"), r2s = m.scalar("sigma^2 r2"),
             t1 = m.scalar("t1"), t2s = m.scalar("sigma^2 t2");
  using lmi::Expr;
  lmi::SymmetricBlocks M({1, 1, 1, 1});  // eq:lmi2_controller, derived from end.lmi2
  M.set(0, 0, (a * a - rho * rho) * Expr(chi) + Expr(r1) + c * c * omega * omega * Expr(lam));
  M.set(1, 0, a * Expr(chi));
  M.set(2, 0, sigma * a * Expr(chi));
  M.set(1, 1, Expr(chi) + Expr(t1));
  M.set(2, 2, sigma * sigma * Expr(chi) + Expr(t2s));
  if (variant == ReducedVariant::Derived) M.set(2, 1, sigma * Expr(chi));
  M.set(3, 3, u_coef * Expr(r2s) - Expr(lam));
  m.add_lmi(M, lmi::Sense::NegativeDefinite, variant == ReducedVariant::Derived ? "eq:lmi2_controller (derived)"
                                                                                  : "eq:lmi2_controller (as printed)");
  // start.lmi2 with the theorem's r_j > 0 (from eq.dd2 at sigma = 0); j = 2 times sigma^2
  auto form = [&](std::initializer_list<std::pair<lmi::Variable, double>> terms) {
    lmi::LinearForm f;
    for (const auto& [v, w] : terms) f.terms.emplace_back(lmi::value(v).terms[0].first, w);
    return f;
  };
  m.add_nonnegative(form({{r1, 1.0}}), true, "r1 > 0");
  m.add_nonnegative(form({{r2s, 1.0}}), true, "r2 > 0");
  m.add_nonnegative(form({{r1, 1.0}, {t1, d.delta1 * d.delta1}}), true, "start.lmi2 j=1");
  m.add_nonnegative(form({{r2s, 1.0}, {t2s, d.delta2 * d.delta2}}), true, "start.lmi2 j=2");
  m.add_nonnegative(form({{lam, 1.0}}), false, "lambda >= 0");
  m.add_equality(lmi::value(chi), 1.0);  // w.l.o.g.: a cone, chi > 0
  // Bounds (not w.l.o.g.; they can only lose certificates): lambda's coefficient c^2 omega^2 in
  // the x entry vanishes as omega -> 0, and -t1 (delta1 = 0), -t2s grow along the optimal face;
  // a bounded feasible set keeps the SDP's answer well scaled (docs/certificates.md).
  auto cap = [&](const lmi::Variable& v, double sign, const char* name) {
    lmi::LinearForm f = form({{v, -sign}});
    f.constant = settings.lambda_cap;
    m.add_nonnegative(f, false, name);
  };
  cap(lam, 1.0, "lambda <= lambda_cap");
  cap(t1, -1.0, "-t1 <= lambda_cap");
  cap(t2s, -1.0, "-sigma^2 t2 <= lambda_cap");
  m.maximize_margin();
  const auto sol = lmi::solve(m, detail::backend_of(settings), settings.verify_rel_tol);

  ReducedCertificate rc;
  rc.variant = variant;
  rc.status = sol.sdp.status;
  rc.omega = omega;
  rc.rho = rho;
  rc.deltas = d;
  rc.gamma2_scale = sigma;
  rc.chi = sol.values.scalar(chi);
  rc.lambda = sol.values.scalar(lam);
  rc.r1 = sol.values.scalar(r1);
  rc.r2 = sol.values.scalar(r2s) / (sigma * sigma);
  rc.t1 = sol.values.scalar(t1);
  rc.t2 = sol.values.scalar(t2s) / (sigma * sigma);
  // independent check with Eigen and plain arithmetic
  const auto ck = check_reduced(rc, a, c, settings.verify_rel_tol);
  rc.margin = ck.margin;
  rc.verified = ck.holds;
  {  // the verdict is check_reduced's, not the modelling layer's generic check of the SDP's matrices
    std::ostringstream os;
    os << to_string(sol.sdp.status) << "; check_reduced: (x, gamma) block margin " << ck.block_margin
       << " (diagonally scaled), u entry " << ck.u_margin << ", start.lmi2 " << ck.start1 << ", " << ck.start2 << ": "
       << (ck.holds ? "holds" : "fails");
    rc.message = os.str();
  }
  rc.constants.theta = p.theta_hat * omega;
  rc.constants.eta = eta;
  rc.constants.theta_over_eta = c * omega;
  rc.constants.source = p.constants_source;
  rc.time_s = timer.seconds();
  return rc;
}

}  // namespace

SProcedureCheck check_lifted(const NetworkProblem& p, const ReducedCertificate& c, double rel_tol) {
  const Index n = p.n(), nu = p.B_F.cols() * p.N, np = n + nu;
  const Mat X = c.chi * Mat::Identity(n, n);
  Mat P = Mat::Zero(np + 2 * n, np + 2 * n);
  P.diagonal().head(n).setConstant(c.r1);          // R = diag(r1 I_n, r2 I_Nm)
  P.diagonal().segment(n, nu).setConstant(c.r2);
  P.diagonal().segment(np, n).setConstant(c.t1);   // T = diag(t1, t2) (x) I_n, S = 0
  P.diagonal().segment(np + n, n).setConstant(c.t2);
  // The lifted matrices carry the reduced certificate's spread of scales (t2 ~ 1 / omega^2, lambda
  // up to lambda_cap): checked after the diagonal congruence D M D, D = diag(|M_ii|^-1/2) (same
  // inertia), against rel_tol, so that no large entry sets the threshold of a small one.
  const auto [E, S] = s_procedure_matrices(p, c.omega, c.rho, X, P, c.lambda);
  const Mat Es = jacobi_scaled(E), Ss = jacobi_scaled(S);
  SProcedureCheck ck;
  ck.X_lambda_min = c.chi;
  if (Es.size() == 0 || Ss.size() == 0 || !Es.allFinite() || !Ss.allFinite()) return ck;  // holds = false
  ck.end_lambda_max = detail::lambda_max_sym(Es);
  ck.start_lambda_min = detail::lambda_min_sym(Ss);
  ck.holds = -ck.end_lambda_max > rel_tol && ck.start_lambda_min > rel_tol && c.chi > 0.0 && c.lambda >= 0.0;
  return ck;
}

ReducedOmegaResult reduced_largest_omega(const NetworkProblem& p, const NetworkDeltas& d, double rho,
                                         ReducedVariant variant, const Settings& settings, double tol) {
  Timer timer;
  p.validate();
  auto r = detail::reduced_largest_omega_validated(p, d, rho, variant, settings, tol);
  r.time_s = timer.seconds();
  return r;
}

ReducedOmegaResult detail::reduced_largest_omega_validated(const NetworkProblem& p, const NetworkDeltas& d, double rho,
                                                           ReducedVariant variant, const Settings& settings,
                                                           double tol) {
  Timer timer;
  detail::check_settings(settings);
  check_deltas(d);
  ReducedOmegaResult r;
  r.rho = rho;
  std::optional<ReducedCertificate> best;
  auto feasible = [&](double omega, double rh) {
    ++r.lmi_solves;
    auto c = certify_reduced_checked(p, d, omega, rh, variant, settings);
    if (!c.verified) return false;
    best = std::move(c);
    return true;
  };
  const auto out = search::largest_omega(feasible, rho, tol, search::Scale::OmegaSquared);
  if (out.found && best) {
    r.certified = true;
    r.omega = best->omega;
    r.certificate = *best;
  }
  r.time_s = timer.seconds();
  return r;
}

ReducedDesign reduced_design(const NetworkProblem& p, double epsilon, double varsigma, const Settings& settings,
                             double tol) {
  Timer timer;
  const auto rhos = algorithm2_rho_grid(epsilon, varsigma);
  const auto omegas = algorithm2_omega_grid(epsilon, varsigma);
  const auto d = network_deltas(p);  // validates p
  detail::check_settings(settings);
  check_deltas(d);
  ReducedDesign r;
  std::optional<ReducedCertificate> best;
  auto feasible = [&](double omega, double rho) {
    ++r.lmi_solves;
    auto c = certify_reduced_checked(p, d, omega, rho, ReducedVariant::Derived, settings);
    if (!c.verified) return false;
    best = std::move(c);
    return true;
  };
  const auto s = search::improved_search(feasible, rhos, omegas, tol, search::Scale::OmegaSquared);
  if (s.grid.certified) {
    r.certified = true;
    r.rho = s.grid.rho;
    r.grid_omega = s.grid.omega;
    r.omega = s.omega;
    if (!best || best->omega != r.omega || best->rho != r.rho) {
      ++r.lmi_solves;
      best = certify_reduced_checked(p, d, r.omega, r.rho, ReducedVariant::Derived, settings);
    }
    r.certificate = *best;
  }
  r.time_s = timer.seconds();
  return r;
}

}  // namespace coevo::certificate
