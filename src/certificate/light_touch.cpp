// Proposition prop:controller-omega-BMI, eq:LMI_test and Algorithm alg:bisection
// (include/coevo/certificate/light_touch.hpp).
#include "coevo/certificate/light_touch.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "coevo/certificate/detail/search.hpp"
#include "coevo/certificate/exact_design.hpp"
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

namespace {

void check_point(const LightTouchProblem& p, double omega, double rho, const char* who) {
  if (!(omega >= 0.0 && omega <= 1.0)) throw invalid_input(std::string(who) + ": omega must lie in [0, 1], got " + std::to_string(omega));
  if (!(rho > 0.0 && rho <= 1.0)) throw invalid_input(std::string(who) + ": rho must lie in (0, 1], got " + std::to_string(rho));
  const double e = p.eta(omega);
  if (!(e > 0.0) || !std::isfinite(e))
    throw invalid_input(std::string(who) + ": eta(omega) must be positive and finite, got " + std::to_string(e) +
                        " at omega = " + std::to_string(omega));
}

}  // namespace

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

Certificate certify_light_touch(const LightTouchProblem& p, double omega, double rho, const Settings& settings) {
  p.validate();
  detail::check_settings(settings);
  check_point(p, omega, rho, "certify_light_touch");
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
  Certificate cert;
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

namespace {

/// Runs eq:LMI_test at (omega, rho) once per point (a search may ask twice) and keeps the last
/// verified certificate.
struct Tracker {
  const LightTouchProblem& p;
  const Settings& s;
  std::optional<Certificate> best;  // the last verified one
  int solves = 0;
  std::map<std::pair<double, double>, bool> seen;
  bool stopped = false;  // Settings::callback returned false: solve nothing more
  bool operator()(double omega, double rho) {
    const auto key = std::make_pair(omega, rho);
    if (const auto it = seen.find(key); it != seen.end()) return it->second;
    if (stopped) return false;
    ++solves;
    auto c = certify_light_touch(p, omega, rho, s);
    seen.emplace(key, c.verified);
    if (s.callback && !s.callback(c)) stopped = true;
    if (!c.verified) return false;
    best = std::move(c);
    return true;
  }
};

/// The exact KYP level as a guide (Search::Exact, docs/exact-design.md): omega*(rho) and
/// rho_min(omega) of ExactDesigner on the same (A, B, N, theta_hat, eta). Never a certificate.
/// Empty answers when the exact method cannot be set up or fails (the search then bisects).
class ExactGuide {
 public:
  explicit ExactGuide(const LightTouchProblem& p) : m_zero_theta(p.theta_hat == 0.0) {
    if (m_zero_theta) return;  // c = 0: every omega is feasible for rho > sr
    ExactSettings s;
    s.certify = false;
    try {
      m_designer = std::make_unique<ExactDesigner>(s);
      m_designer->setup(p.A, p.B, static_cast<int>(p.N), p.theta_hat, p.eta);
    } catch (const std::exception&) {
      m_designer.reset();
    }
  }
  /// omega*(rho) in [0, 1] (0 for rho at or below the spectral radius).
  std::optional<double> omega_star(double rho) {
    if (m_zero_theta) return 1.0;
    return ask([&] {
      const auto r = m_designer->solve(rho);
      if (!(r.h < std::numeric_limits<double>::infinity())) return std::optional<double>(0.0);
      return is_usable(r.status) ? std::optional<double>(r.omega) : std::nullopt;
    });
  }
  /// rho_min(omega) (may exceed 1: nothing to certify).
  std::optional<double> rho_min(double omega, double sr) {
    if (m_zero_theta) return sr;
    return ask([&] {
      const auto r = m_designer->rho_min(omega);
      return is_usable(r.status) ? std::optional<double>(r.rho) : std::nullopt;
    });
  }

 private:
  /// A finite answer of the designer, or nothing when it is not set up, throws or fails.
  template <class Query>
  std::optional<double> ask(const Query& query) {
    if (!m_designer) return std::nullopt;
    try {
      const auto v = query();
      if (v && std::isfinite(*v)) return v;
    } catch (const std::exception&) {
    }
    return std::nullopt;
  }

  bool m_zero_theta = false;
  std::unique_ptr<ExactDesigner> m_designer;
};

/// eq:LMI_test checked just inside a guide's boundary ws at rho: omega = ws (1 - delta) for
/// delta = tol, 10 tol, ... 1e-2 (omega = 1 first when ws >= 1); when an earlier candidate failed
/// and a later one holds, bisection closes the gap; when all fail, bisection below the last
/// failure. `lo` is known verified (0: none), `hi` is the upper end of the search.
bool verify_below_guide(Tracker& t, double rho, double ws, double tol, double lo = 0.0, double hi = 1.0,
                        bool hi_checked = false) {
  ws = std::min(ws, hi);
  if (ws >= 1.0 && !hi_checked && t(1.0, rho)) return true;
  double failed_at = hi;
  bool failed = false;
  for (double delta = tol; delta <= 1e-2; delta *= 10.0) {
    const double wc = ws * (1.0 - delta);
    if (wc <= lo) break;
    if (t(wc, rho)) {
      if (failed && failed_at - wc > tol)
        (void)detail::largest_feasible_omega(std::ref(t), rho, tol, false, wc, failed_at, true);
      return true;
    }
    failed_at = wc;
    failed = true;
  }
  return detail::largest_feasible_omega(std::ref(t), rho, tol, false, lo, failed_at, true).found;
}

}  // namespace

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

namespace {

/// May a bounded-real solve steer the search? It is a guide, never a certificate (every candidate
/// it proposes is verified on the printed eq:LMI_test, with a bisection fallback), so a solve that
/// stalled or hit its iteration limit near the optimum still guides; only a missing or
/// non-finite level does not.
bool guide_usable(const GainResult& g) {
  const bool near_optimal = is_usable(g.status) || g.status == Status::Stalled ||
                            g.status == Status::MaxIterations;
  return near_optimal && std::isfinite(g.h) && g.h > 0.0;
}

/// omega* with theta_hat omega^2 h / eta(omega) = 1 (increasing in omega); 1 when below at 1.
double omega_star(const LightTouchProblem& p, double h) {
  auto f = [&](double w) { return p.theta_hat * w * w * h / p.eta(w) - 1.0; };
  if (f(1.0) < 0.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

namespace {

OmegaResult largest_omega_impl(const LightTouchProblem& p, double rho, const Settings& settings, double tol,
                               Search search, ExactGuide* guide) {
  Timer timer;
  OmegaResult r;
  r.rho = rho;
  if (rho <= detail::spectral_radius_dense(p.A)) {  // X > 0 with A'XA < rho^2 X is impossible
    r.time_s = timer.seconds();
    return r;
  }
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  bool done = false;
  bool guided = false;  // a guide ran, including its own bisection fallback
  if (search == Search::Exact && guide != nullptr) {
    if (const auto ws = guide->omega_star(rho)) {
      guided = true;
      done = *ws > 0.0 ? verify_below_guide(t, rho, *ws, tol) : false;
      if (!done && *ws <= 0.0) guided = false;  // no level: let bisection try
    }
  } else if (search == Search::BoundedReal) {
    ++t.solves;
    const auto gain = bounded_real_gain(p, rho, settings);
    if (guide_usable(gain)) {
      guided = true;
      done = verify_below_guide(t, rho, omega_star(p, gain.h), tol);
    }
  }
  if (!done && !guided) {  // plain bisection, also when no guide was usable
    const auto out = detail::largest_feasible_omega(std::ref(t), rho, tol, false);
    done = out.found;
  }
  r.lmi_solves = t.solves;
  if (done && t.best) {
    r.certified = true;
    r.omega = t.best->omega;
    r.certificate = *t.best;
  }
  r.time_s = timer.seconds();
  return r;
}

}  // namespace

OmegaResult largest_omega(const LightTouchProblem& p, double rho, const Settings& settings, double tol,
                          Search search) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("largest_omega: tol must be > 0, got " + std::to_string(tol));
  check_point(p, 1.0, rho, "largest_omega");
  std::optional<ExactGuide> guide;
  if (search == Search::Exact) guide.emplace(p);
  return largest_omega_impl(p, rho, settings, tol, search, guide ? &*guide : nullptr);
}

OmegaResult smallest_rho(const LightTouchProblem& p, double omega, const Settings& settings, double tol,
                         Search search) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("smallest_rho: tol must be > 0, got " + std::to_string(tol));
  check_point(p, omega, 1.0, "smallest_rho");
  Timer timer;
  OmegaResult r;
  r.omega = omega;
  r.rho = 1.0;
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  const double sr = detail::spectral_radius_dense(p.A);
  bool done = false;
  // candidates just above a guide's rho_min; a failure raises the bisection's lower end
  double rho_lo = sr;
  auto verify_above = [&](double rho_guess) {
    for (double delta = 0.5 * tol; delta <= 1e-2; delta *= 10.0) {
      const double rc = std::min(std::max(rho_guess, sr) + delta, 1.0);
      if (t(omega, rc)) return true;
      rho_lo = std::max(rho_lo, rc);
      if (rc >= 1.0) break;
    }
    return false;
  };
  if (sr < 1.0 && search == Search::Exact) {
    ExactGuide guide(p);
    if (const auto rm = guide.rho_min(omega, sr); rm && *rm < 1.0) done = verify_above(*rm);
  } else if (sr < 1.0 && search == Search::BoundedReal) {
    // phi(rho) = 1 / h(rho) increases from 0 at rho = sr; certified iff phi(rho) > c omega^2
    const double target = p.c(omega) * omega * omega;
    double a = sr, fa = -target;  // phi(sr) = 0
    double b = 1.0;
    ++t.solves;
    const auto gb = bounded_real_gain(p, b, settings);
    double fb = gb.h > 0.0 ? 1.0 / gb.h - target : -target;
    if (guide_usable(gb) && fb > 0.0) {
      int side = 0;
      for (int it = 0; it < 60 && b - a > 0.5 * tol; ++it) {  // Illinois regula falsi
        const double x = (a * fb - b * fa) / (fb - fa);
        ++t.solves;
        const auto gx = bounded_real_gain(p, x, settings);
        if (!guide_usable(gx)) break;
        const double fx = 1.0 / gx.h - target;
        if (fx > 0.0) {
          b = x;
          fb = fx;
          if (side == 1) fa *= 0.5;
          side = 1;
        } else {
          a = x;
          fa = fx;
          if (side == -1) fb *= 0.5;
          side = -1;
        }
        if (std::abs(fx) < 1e-12 * target) break;
      }
      done = verify_above(b);
    }
  }
  if (!done && sr < 1.0) {  // bisection: no guide, or the guide's candidates failed
    const auto out = detail::smallest_feasible_rho(std::ref(t), omega, rho_lo, tol);
    done = out.found;
  }
  if (done && t.best) {
    r.certified = true;
    r.rho = t.best->rho;
    r.certificate = *t.best;
  }
  r.lmi_solves = t.solves;
  r.time_s = timer.seconds();
  return r;
}

std::vector<OmegaResult> frontier(const LightTouchProblem& p, const std::vector<double>& rhos,
                                  const Settings& settings, double tol, Search search) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("frontier: tol must be > 0, got " + std::to_string(tol));
  for (double rho : rhos) check_point(p, 1.0, rho, "frontier");
  std::optional<ExactGuide> guide;  // set up once for every rho
  if (search == Search::Exact) guide.emplace(p);
  std::vector<OmegaResult> out;
  out.reserve(rhos.size());
  for (double rho : rhos)
    out.push_back(largest_omega_impl(p, rho, settings, tol, search, guide ? &*guide : nullptr));
  return out;
}

std::vector<double> algorithm2_rho_grid(double epsilon, double varsigma) {
  if (!(epsilon > 0.0 && epsilon < 1.0)) throw invalid_input("algorithm2: epsilon must lie in (0, 1), got " + std::to_string(epsilon));
  if (!(varsigma > 0.0 && varsigma < 1.0)) throw invalid_input("algorithm2: varsigma must lie in (0, 1), got " + std::to_string(varsigma));
  std::vector<double> g{epsilon};
  while (g.back() < 1.0) g.push_back(std::min(g.back() + varsigma, 1.0));
  return g;
}

std::vector<double> algorithm2_omega_grid(double epsilon, double varsigma) {
  (void)algorithm2_rho_grid(epsilon, varsigma);  // validates
  std::vector<double> g{1.0};
  while (g.back() > epsilon) g.push_back(std::max(g.back() - varsigma, epsilon));
  return g;
}

Algorithm2Result algorithm2(const LightTouchProblem& p, double epsilon, double varsigma,
                            const Settings& settings, int max_solves) {
  p.validate();
  (void)algorithm2_rho_grid(epsilon, varsigma);
  Timer timer;
  Algorithm2Result r;
  double rho = epsilon, omega = 1.0;  // alg:bisection initialization
  while (true) {
    if (r.lmi_solves >= max_solves) {
      r.hit_max_solves = true;
      break;
    }
    ++r.lmi_solves;
    auto c = certify_light_touch(p, omega, rho, settings);  // eq:LMI_test
    if (c.verified) {  // flag = 1
      r.certified = true;
      r.omega = omega;
      r.rho = rho;
      r.certificate = std::move(c);
      break;
    }
    if (omega <= epsilon) {
      if (rho >= 1.0) break;  // added stop: nothing certified at omega = epsilon, rho = 1
      omega = 1.0;
      rho = std::min(rho + varsigma, 1.0);
    } else {
      omega = std::max(omega - varsigma, epsilon);
    }
  }
  r.time_s = timer.seconds();
  return r;
}

namespace {

/// Algorithm alg:bisection's grid answer predicted by the KYP level and confirmed by four
/// eq:LMI_test solves (docs/certificates.md); empty when the guide fails or a solve disagrees.
std::optional<detail::GridOutcome> guided_grid(Tracker& t, ExactGuide& guide, const std::vector<double>& rhos,
                                               const std::vector<double>& omegas) {
  const double w_min = omegas.back();
  bool guide_failed = false;
  auto kyp_feasible = [&](double omega, double rho) {  // strict LMI: omega < omega*, or omega* = 1
    const auto ws = guide.omega_star(rho);
    if (!ws) {
      guide_failed = true;
      return false;
    }
    return *ws >= 1.0 || omega < *ws;
  };
  if (!kyp_feasible(w_min, rhos.back()) || guide_failed) return std::nullopt;
  const std::size_t k = detail::first_true(rhos.size(), [&](std::size_t i) { return kyp_feasible(w_min, rhos[i]); });
  const std::size_t j = detail::first_true(omegas.size(), [&](std::size_t i) { return kyp_feasible(omegas[i], rhos[k]); });
  if (guide_failed) return std::nullopt;
  const int before = t.solves;
  const bool confirmed = t(w_min, rhos[k]) && (k == 0 || !t(w_min, rhos[k - 1])) &&
                         t(omegas[j], rhos[k]) && (j == 0 || !t(omegas[j - 1], rhos[k]));
  if (!confirmed) return std::nullopt;
  detail::GridOutcome g;
  g.certified = true;
  g.rho = rhos[k];
  g.omega = omegas[j];
  g.omega_index = j;
  g.solves = t.solves - before;
  return g;
}

}  // namespace

ImprovedResult improved_search(const LightTouchProblem& p, double epsilon, double varsigma,
                               const Settings& settings, double tol, Search search) {
  p.validate();
  if (!(tol > 0.0)) throw invalid_input("improved_search: tol must be > 0, got " + std::to_string(tol));
  Timer timer;
  const auto rhos = algorithm2_rho_grid(epsilon, varsigma);
  const auto omegas = algorithm2_omega_grid(epsilon, varsigma);
  Tracker t{p, settings, std::nullopt, 0, {}, false};
  std::optional<ExactGuide> guide;
  if (search == Search::Exact) guide.emplace(p);
  ImprovedResult r;
  std::optional<detail::GridOutcome> guided;
  if (guide) guided = guided_grid(t, *guide, rhos, omegas);
  const auto g = guided ? *guided : detail::grid_search(std::ref(t), rhos, omegas);
  if (g.certified) {
    r.certified = true;
    r.grid_rho = g.rho;
    r.grid_omega = g.omega;
    r.omega = g.omega;
    const auto at = [&](const std::optional<Certificate>& c, double omega, double rho) {
      return c && c->omega == omega && c->rho == rho;
    };
    // the certificate at the grid answer (t.best may be a later, smaller-omega solve)
    std::optional<Certificate> at_grid;
    if (at(t.best, g.omega, g.rho)) at_grid = t.best;
    if (g.omega_index > 0) {  // refine between the infeasible grid omega above and g.omega
      const double above = omegas[g.omega_index - 1];
      const auto ws = guide ? guide->omega_star(g.rho) : std::nullopt;
      if (ws && *ws > g.omega)
        (void)verify_below_guide(t, g.rho, *ws, tol, g.omega, above, true);
      else
        (void)detail::largest_feasible_omega(std::ref(t), g.rho, tol, false, g.omega, above, true);
      // both search (g.omega, above): a verified certificate there is the refined answer
      if (t.best && t.best->rho == g.rho && t.best->omega > g.omega) {
        r.omega = t.best->omega;
        at_grid = t.best;
      }
    }
    if (!at_grid) {
      ++t.solves;
      at_grid = certify_light_touch(p, r.omega, r.grid_rho, settings);
    }
    r.certificate = *at_grid;
  }
  r.lmi_solves = t.solves;
  r.time_s = timer.seconds();
  return r;
}

}  // namespace coevo::certificate
