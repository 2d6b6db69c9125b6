// Exact frequency-domain light-touch design (paper eq:LMI_test via the KYP lemma).
// Derivation and the choice of algorithms: docs/exact-design.md.
#include "exact_design_impl.hpp"

#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/certificate/search.hpp"
#include "coevo/certificate/detail/rho_min.hpp"

namespace coevo::certificate {

std::string to_string(HMethod m) {
  switch (m) {
    case HMethod::Auto: return "auto";
    case HMethod::TwoPoint: return "two-point";
    case HMethod::LevelSet: return "level-set";
    case HMethod::Sweep: return "sweep";
  }
  return "?";
}

std::string to_string(SolveMethod m) {
  switch (m) {
    case SolveMethod::Auto: return "auto";
    case SolveMethod::Dense: return "dense";
    case SolveMethod::Cholmod: return "cholmod";
    case SolveMethod::BlockCg: return "block-cg";
  }
  return "?";
}

std::string to_string(Backing b) {
  switch (b) {
    case Backing::None: return "none";
    case Backing::RiccatiLmi: return "riccati-lmi";
    case Backing::FrequencyBound: return "frequency-bound";
  }
  return "?";
}

std::optional<std::string> ExactSettings::validate() const {
  auto bad = [](const char* field, double v, const char* expect) {
    std::ostringstream os;
    os << field << " must be " << expect << ", got " << v;
    return std::optional<std::string>(os.str());
  };
  if (!(fill_ratio_max > 0)) return bad("fill_ratio_max", fill_ratio_max, "> 0");
  if (!(cg_tol > 0 && cg_tol < 1)) return bad("cg_tol", cg_tol, "in (0, 1)");
  if (cg_max_iter < 1) return bad("cg_max_iter", cg_max_iter, ">= 1");
  if (!(level_set_tol > 0 && level_set_tol < 1)) return bad("level_set_tol", level_set_tol, "in (0, 1)");
  if (level_set_max_iter < 1) return bad("level_set_max_iter", level_set_max_iter, ">= 1");
  if (!(unit_circle_tol > 0 && unit_circle_tol < 1)) return bad("unit_circle_tol", unit_circle_tol, "in (0, 1)");
  if (sweep_points < 2) return bad("sweep_points", sweep_points, ">= 2");
  if (sweep_max_evaluations < sweep_points) return bad("sweep_max_evaluations", sweep_max_evaluations, ">= sweep_points");
  if (!(sweep_rel_gap > 0)) return bad("sweep_rel_gap", sweep_rel_gap, "> 0");
  if (!(root_tol > 0 && root_tol < 1)) return bad("root_tol", root_tol, "in (0, 1)");
  if (root_max_iter < 1) return bad("root_max_iter", root_max_iter, ">= 1");
  if (monotonicity_checks < 0) return bad("monotonicity_checks", monotonicity_checks, ">= 0");
  if (cholmod_analyze_max_n < 0) return bad("cholmod_analyze_max_n", static_cast<double>(cholmod_analyze_max_n), ">= 0");
  if (riccati_max_n < 0) return bad("riccati_max_n", static_cast<double>(riccati_max_n), ">= 0");
  if (!(certificate_margin > 0 && certificate_margin < 0.5)) return bad("certificate_margin", certificate_margin, "in (0, 0.5)");
  if (!(riccati_lmi_margin >= 0 && riccati_lmi_margin < 1e-3)) return bad("riccati_lmi_margin", riccati_lmi_margin, "in [0, 1e-3)");
  if (!(riccati_safety >= 1 && riccati_safety <= 1e8)) return bad("riccati_safety", riccati_safety, "in [1, 1e8]");
  if (lanczos_max_iter < 2) return bad("lanczos_max_iter", lanczos_max_iter, ">= 2");
  if (!(lanczos_tol > 0)) return bad("lanczos_tol", lanczos_tol, "> 0");
  if (!(symmetry_tol >= 0)) return bad("symmetry_tol", symmetry_tol, ">= 0");
  if (!(krylov_tol > 0 && krylov_tol < 1e-2)) return bad("krylov_tol", krylov_tol, "in (0, 1e-2)");
  if (krylov_max_steps < 5) return bad("krylov_max_steps", krylov_max_steps, ">= 5");
  if (!(krylov_check_tol > 0)) return bad("krylov_check_tol", krylov_check_tol, "> 0");
  return std::nullopt;
}

// ------------------------------------------------------------------------------------------
// The LMI of eq:LMI_test and its independent check.

// ------------------------------------------------------------------------------------------

ExactDesigner::ExactDesigner(ExactSettings settings) : m_impl(std::make_unique<Impl>()) {
  if (auto msg = settings.validate()) throw invalid_input("ExactSettings: " + *msg);
  m_impl->s = settings;
}
ExactDesigner::~ExactDesigner() = default;
ExactDesigner::ExactDesigner(ExactDesigner&&) noexcept = default;
ExactDesigner& ExactDesigner::operator=(ExactDesigner&&) noexcept = default;

namespace {

void validate_common(Index n, const Mat& B, int N, double theta_hat, const EtaFunction& eta) {
  if (n < 1) throw invalid_input("A must be at least 1 x 1, got 0 x 0");
  validate::dimensions(B, n, B.cols(), "B");
  if (B.cols() < 1) throw invalid_input("B must have at least one column, got 0");
  validate::finite(B, "B");
  if (N < 1) throw invalid_input("N (number of firms) must be >= 1, got " + std::to_string(N));
  if (!(theta_hat > 0) || !std::isfinite(theta_hat))
    throw invalid_input("theta_hat must be finite and > 0, got " + std::to_string(theta_hat));
  if (!eta) throw invalid_input("eta must be a callable eta(omega), got an empty function");
  for (double w : {0.0, 0.5, 1.0}) {
    const double v = eta(w);
    if (!(v > 0) || !std::isfinite(v)) {
      std::ostringstream os;
      os << "eta(omega) must be finite and > 0 on [0, 1], got eta(" << w << ") = " << v;
      throw invalid_input(os.str());
    }
  }
}

}  // namespace

void ExactDesigner::setup(const Mat& A, const Mat& B, int N, double theta_hat, EtaFunction eta) {
  validate::square(A, "A");
  validate::finite(A, "A");
  validate_common(A.rows(), B, N, theta_hat, eta);
  auto& d = *m_impl;
  d.dense = true;
  d.Ad = A;
  d.As = SpMat();
  d.reset_problem(B, N, theta_hat, std::move(eta));
  d.finish_setup(true);
}

void ExactDesigner::setup(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta) {
  validate::square(A, "A");
  validate::finite(A, "A");
  validate_common(A.rows(), B, N, theta_hat, eta);
  auto& d = *m_impl;
  d.reset_problem(B, N, theta_hat, std::move(eta));
  d.B_rows.resize(0, 0);
  d.B_unique.resize(0, 0);
  d.unique_cols.clear();
  d.v_max.resize(0);
  d.As = A;
  d.As.makeCompressed();
  // One pass proves exact symmetry (the usual case); the tolerance check only when it fails.
  d.as_exactly_symmetric = linalg::exactly_symmetric(d.As);
  const bool symmetric = d.as_exactly_symmetric || is_symmetric(d.As, d.s.symmetry_tol);
  if (!symmetric && A.rows() <= 3000) {
    d.dense = true;  // general A: the dense level-set method
    d.Ad = Mat(A);
    d.As = SpMat();
    d.finish_setup(true);
    return;
  }
  d.dense = false;
  d.Ad = Mat();
  d.finish_setup(false);
}

namespace {

double theta_of_norm(const std::function<double(double)>& f, double norm_A) {
  if (!f) throw invalid_input("theta_hat_of_norm_A must be a callable theta_hat(||A||), got an empty function");
  const double t = f(norm_A);
  if (!(t > 0) || !std::isfinite(t)) {
    std::ostringstream os;
    os << "theta_hat_of_norm_A(||A|| = " << norm_A << ") must be finite and > 0, got " << t;
    throw invalid_input(os.str());
  }
  return t;
}

}  // namespace

void ExactDesigner::setup(const Mat& A, const Mat& B, int N, const std::function<double(double)>& theta_hat_of_norm_A,
                          EtaFunction eta) {
  setup(A, B, N, 1.0, std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = theta_of_norm(theta_hat_of_norm_A, norm_A());
}

void ExactDesigner::setup(const SpMat& A, const Mat& B, int N,
                          const std::function<double(double)>& theta_hat_of_norm_A, EtaFunction eta) {
  setup(A, B, N, 1.0, std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = theta_of_norm(theta_hat_of_norm_A, norm_A());
}

double ExactDesigner::theta_hat() const { return m_impl->theta_hat; }

double ExactDesigner::norm_A() const {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::norm_A called before setup()");
  if (d.spec.symmetric) {
    d.ensure_spectrum();
    return std::max(std::abs(d.spec.lambda_max), std::abs(d.spec.lambda_min));
  }
  Eigen::JacobiSVD<Mat> svd(d.Ad);  // general A is dense here
  return svd.singularValues().size() > 0 ? svd.singularValues()(0) : 0.0;
}

void ExactDesigner::set_game(double theta_hat, EtaFunction eta) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::set_game called before setup()");
  validate_common(d.n(), d.B, d.N, theta_hat, eta);
  d.theta_hat = theta_hat;
  d.eta = std::move(eta);
  d.check_monotone();
}

HEvaluation ExactDesigner::h(double rho) {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::h called before setup()");
  return m_impl->h(rho);
}

double ExactDesigner::omega_star_from_h(double h_value, int* iterations) const {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::omega_star_from_h called before setup()");
  return m_impl->omega_star(h_value, 1.0, iterations);
}

ExactResult ExactDesigner::solve(double rho) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::solve called before setup()");
  if (!(rho > 0) || !std::isfinite(rho))
    throw invalid_input("rho must be finite and > 0, got " + std::to_string(rho));
  Timer total;
  ExactResult r;
  r.rho = rho;
  r.spectral = d.spec;
  r.info.spectral_s = d.spec.seconds;
  r.h_eval = d.h(rho);
  r.info.solves_s = r.h_eval.seconds;
  r.h = r.h_eval.h;
  if (!(r.h < kInf)) {
    r.status = Status::PrimalInfeasible;
    r.omega = 0.0;
    r.message = "rho = " + std::to_string(rho) +
                " is not above the spectral radius of A: eq:LMI_test is infeasible for every omega";
    r.info.total_s = total.seconds();
    return r;
  }
  Timer tw;
  r.omega = d.omega_star(r.h, 1.0, &r.info.omega_iterations);
  r.info.omega_s = tw.seconds();
  r.status = Status::Solved;
  std::ostringstream msg;
  msg << "omega*(" << rho << ") = " << r.omega << " (h = " << r.h << ", "
      << to_string(r.h_eval.method);
  if (r.h_eval.method == HMethod::TwoPoint) msg << ", " << to_string(r.h_eval.solve_method);
  msg << ")";
  if (r.h_eval.method == HMethod::Sweep) {
    r.status = Status::AlmostSolved;
    msg << "; level set did not converge, sweep bracket [" << r.h_eval.h_lower << ", "
        << r.h_eval.h_upper << "]";
  }
  if (!d.monotone) msg << "; omega^2/eta(omega) not increasing on the grid";
  if (d.s.certify) {
    Timer tc;
    bool ok = false;
    if (d.n() <= d.s.riccati_max_n) {
      ok = d.riccati_certificate(rho, r.h_eval.h_upper, r);
      if (ok) r.backing = Backing::RiccatiLmi;
    }
    if (!ok && d.spec.symmetric) {
      ExactResult tmp = r;
      ok = d.frequency_certificate(rho, tmp);
      if (ok) {
        r.backing = Backing::FrequencyBound;
        r.omega_certified = tmp.omega_certified;
        r.h_upper = tmp.h_upper;
        r.spectral_radius_upper = tmp.spectral_radius_upper;
        r.spectral_bound_method = tmp.spectral_bound_method;
      } else {
        r.spectral_radius_upper = tmp.spectral_radius_upper;
        r.spectral_bound_method = tmp.spectral_bound_method;
      }
    }
    r.verified = ok;
    r.info.certificate_s = tc.seconds();
    if (ok) msg << "; certified (" << to_string(r.backing) << ") for omega <= " << r.omega_certified;
    if (ok && r.backing == Backing::RiccatiLmi && r.riccati_rho < rho)
      msg << " (X from the DARE at rho' = " << r.riccati_rho << ": the X of rho holds only within rounding)";
    else msg << "; not certified";
  }
  r.message = msg.str();
  r.info.total_s = total.seconds() + r.info.spectral_s;
  return r;
}

RhoMinResult ExactDesigner::rho_min(double omega) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::rho_min called before setup()");
  validate::in_range(omega, 0.0, 1.0, "omega");
  Timer t;
  RhoMinResult r;
  d.ensure_spectrum();
  const double limit = omega > 0.0 ? d.eta(omega) / (d.theta_hat * omega * omega) : 0.0;
  // log h is close to linear in log(rho - sr) near sr (h ~ C / (rho - sr))
  detail::rho_min_search(r, omega, d.spec.spectral_radius, limit, [&](double rho) { return d.h_value(rho); },
                         d.s.root_tol, d.s.root_max_iter, [] { return false; });
  if (r.status != Status::Solved || r.at_spectral_radius) {
    r.seconds = t.seconds();
    return r;
  }
  if (d.use_krylov() && d.krylov) {
    // Check the quadrature at the answer against explicit solves; on disagreement, redo rho_min
    // with explicit solves only (correct first, fast when the quadrature is accurate).
    const double he = d.h(r.rho).h;
    const double diff = std::abs(he - r.h) / std::max(std::abs(he), 1e-300);
    if (!(diff <= d.s.krylov_check_tol)) {
      d.krylov_failed = true;
      RhoMinResult again = rho_min(omega);
      again.iterations += r.iterations;
      again.message += "; block Lanczos quadrature rejected (differs from explicit solves by " + std::to_string(diff) + ")";
      again.seconds = t.seconds();
      return again;
    }
    r.h = he;
  }
  r.status = Status::Solved;
  std::ostringstream os;
  os << "rho_min(" << omega << ") = " << r.rho << " (h = " << r.h << ", " << r.iterations
     << " h evaluations";
  if (d.use_krylov() && d.krylov) os << ", block Lanczos quadrature, " << d.krylov->steps() << " block steps";
  os << ")";
  r.message = os.str();
  r.seconds = t.seconds();
  return r;
}

FrontierResult ExactDesigner::frontier(std::vector<double> rhos) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  Timer t;
  FrontierResult f;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  std::sort(rhos.begin(), rhos.end());
  for (double rho : rhos)
    if (!(rho > 0) || !std::isfinite(rho))
      throw invalid_input("frontier: every rho must be finite and > 0, got " + std::to_string(rho));
  f.points = search::frontier(rhos, [&](double rho) {  // omega*(rho) at every rho
    const double hv = d.h_value(rho);
    ++f.h_evaluations;
    Timer tw;
    const FrontierPoint point{rho, d.omega_star(hv, 1.0, nullptr), hv};
    f.timing.omega_s += tw.seconds();
    return point;
  });
  std::string how = "explicit solves";
  if (d.use_krylov() && d.krylov && !f.points.empty()) {
    // Check the quadrature against explicit solves at the two ends (the smallest rho is the
    // hardest for both).
    f.krylov_steps = d.krylov->steps();
    double worst = 0.0;
    for (std::size_t k : {f.points.size() - 1, std::size_t{0}}) {
      // The largest rho is often rho_min(1), whose explicit value rho_min has just computed.
      const double rk = f.points[k].rho;
      double he = d.explicit_h;
      if (!(d.explicit_rho == rk)) {
        he = d.h(rk).h;
        ++f.h_evaluations;
      }
      const double q = f.points[k].h;
      const double diff = he == q ? 0.0 : std::abs(he - q) / std::max(std::abs(he), 1e-300);
      worst = std::max(worst, std::isfinite(diff) ? diff : kInf);
    }
    f.krylov_check = worst;
    std::ostringstream os;
    os << "block Lanczos quadrature (" << f.krylov_steps << " block steps; explicit solves at both ends differ by "
       << worst << ")";
    how = os.str();
    if (!(worst <= d.s.krylov_check_tol)) {
      for (auto& p : f.points) {
        const HEvaluation e = d.h(p.rho);
        ++f.h_evaluations;
        p.h = e.h;
        p.omega = d.omega_star(e.h, 1.0, nullptr);
      }
      how += " above krylov_check_tol: every point recomputed by explicit solves";
      d.krylov_failed = true;
    }
  }
  f.timing.spectral_s = d.t_spectral - t0_spectral;
  f.timing.krylov_s = d.t_krylov - t0_krylov;
  f.timing.solves_s = d.t_solves - t0_solves;
  f.status = Status::Solved;
  f.message = std::to_string(f.points.size()) + " frontier points, h by " + how;
  f.seconds = t.seconds();
  return f;
}

FrontierResult ExactDesigner::frontier(int points) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  if (points < 2) throw invalid_input("frontier: points must be >= 2, got " + std::to_string(points));
  Timer t;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  const RhoMinResult rm = rho_min(1.0);
  if (rm.status != Status::Solved) {
    FrontierResult f;
    f.status = rm.status;
    f.message = "rho_min(1) failed: " + rm.message;
    f.seconds = t.seconds();
    return f;
  }
  FrontierResult f = frontier(detail::frontier_rhos(d.spec.spectral_radius, rm.rho, points));
  f.timing.spectral_s = d.t_spectral - t0_spectral;
  f.timing.krylov_s = d.t_krylov - t0_krylov;
  f.timing.solves_s = d.t_solves - t0_solves;
  f.rho_min_at_omega_1 = rm.rho;
  f.h_evaluations += rm.iterations;
  f.seconds = t.seconds();
  return f;
}

const SpectralInfo& ExactDesigner::spectral() const {
  if (m_impl->ready) m_impl->ensure_spectrum();
  return m_impl->spec;
}
const SpectralInfo& ExactDesigner::spectral_known() const { return m_impl->spec; }
const ExactSettings& ExactDesigner::settings() const { return m_impl->s; }

ExactResult exact_design(const Mat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

ExactResult exact_design(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta,
                         double rho, const ExactSettings& s) {
  ExactDesigner d(s);
  d.setup(A, B, N, theta_hat, std::move(eta));
  return d.solve(rho);
}

}  // namespace coevo::certificate
