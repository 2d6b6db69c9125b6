// Definitions of BasicExactDesigner<S> (certificate/exact_design.hpp): the public entry points,
// each a short sequence of the engine's steps (detail/exact_engine.hpp and the *_impl.hpp files
// it names). Compiled in libcoevo for double and long double
// (src/certificate/exact_design_instantiations.cpp); include this header only to instantiate
// the designer in another scalar. docs/exact-design.md.
#pragma once
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "coevo/certificate/detail/exact_certificates_impl.hpp"
#include "coevo/certificate/detail/exact_engine.hpp"
#include "coevo/certificate/detail/exact_h_impl.hpp"
#include "coevo/certificate/detail/exact_kernels_impl.hpp"
#include "coevo/certificate/detail/exact_lmi_test_impl.hpp"
#include "coevo/certificate/detail/exact_setup_impl.hpp"
#include "coevo/certificate/detail/rho_min.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"

namespace coevo::certificate {

namespace detail {

template <typename S>
std::string num(S v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// The checks of setup() and set_game() on (B, N, theta_hat, eta).
template <typename S>
void validate_exact_problem(Index n, const MatX<S>& B, int N, S theta_hat, const BasicEtaFunction<S>& eta) {
  if (n < 1) throw invalid_input("A must be at least 1 x 1, got 0 x 0");
  validate::dimensions(B, n, B.cols(), "B");
  if (B.cols() < 1) throw invalid_input("B must have at least one column, got 0");
  validate::finite(B, "B");
  if (N < 1) throw invalid_input("N (number of firms) must be >= 1, got " + std::to_string(N));
  if (!(theta_hat > S(0)) || !std::isfinite(theta_hat))
    throw invalid_input("theta_hat must be finite and > 0, got " + std::to_string(static_cast<double>(theta_hat)));
  if (!eta) throw invalid_input("eta must be a callable eta(omega), got an empty function");
  for (S w : {S(0), S(0.5), S(1)}) {
    const S v = eta(w);
    if (!(v > S(0)) || !std::isfinite(v))
      throw invalid_input("eta(omega) must be finite and > 0 on [0, 1], got eta(" + num(w) + ") = " + num(v));
  }
}

template <typename S>
S theta_of_norm(const std::function<S(S)>& f, S norm_A) {
  if (!f) throw invalid_input("theta_hat_of_norm_A must be a callable theta_hat(||A||), got an empty function");
  const S t = f(norm_A);
  if (!(t > S(0)) || !std::isfinite(t))
    throw invalid_input("theta_hat_of_norm_A(||A|| = " + num(norm_A) + ") must be finite and > 0, got " + num(t));
  return t;
}

}  // namespace detail

template <typename S>
BasicExactDesigner<S>::BasicExactDesigner(ExactSettings settings) : m_impl(std::make_unique<detail::ExactEngine<S>>()) {
  if (auto msg = settings.validate()) throw invalid_input("ExactSettings: " + *msg);
  m_impl->s = settings;
}
template <typename S>
BasicExactDesigner<S>::~BasicExactDesigner() = default;
template <typename S>
BasicExactDesigner<S>::BasicExactDesigner(BasicExactDesigner&&) noexcept = default;
template <typename S>
BasicExactDesigner<S>& BasicExactDesigner<S>::operator=(BasicExactDesigner&&) noexcept = default;

template <typename S>
void BasicExactDesigner<S>::setup(const Matrix& A, const Matrix& B, int N, S theta_hat, Eta eta) {
  validate::square(A, "A");
  validate::finite(A, "A");
  detail::validate_exact_problem<S>(A.rows(), B, N, theta_hat, eta);
  auto& d = *m_impl;
  d.dense = true;
  d.Ad = A;
  d.As = SpMat();
  d.reset_problem(B, N, theta_hat, std::move(eta));
  d.finish_setup(true);
}

template <typename S>
void BasicExactDesigner<S>::setup(const SpMat& A, const Mat& B, int N, double theta_hat, EtaFunction eta)
  requires std::same_as<S, double>
{
  validate::square(A, "A");
  validate::finite(A, "A");
  detail::validate_exact_problem<S>(A.rows(), B, N, theta_hat, eta);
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
  const bool symmetric = d.as_exactly_symmetric || detail::is_symmetric(d.As, d.s.symmetry_tol);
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

template <typename S>
void BasicExactDesigner<S>::setup(const Matrix& A, const Matrix& B, int N, const std::function<S(S)>& theta_hat_of_norm_A,
                                  Eta eta) {
  setup(A, B, N, S(1), std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = detail::theta_of_norm<S>(theta_hat_of_norm_A, norm_A());
}

template <typename S>
void BasicExactDesigner<S>::setup(const SpMat& A, const Mat& B, int N,
                                  const std::function<double(double)>& theta_hat_of_norm_A, EtaFunction eta)
  requires std::same_as<S, double>
{
  setup(A, B, N, 1.0, std::move(eta));  // provisional theta_hat (nothing in setup depends on it)
  m_impl->theta_hat = detail::theta_of_norm<S>(theta_hat_of_norm_A, norm_A());
}

template <typename S>
S BasicExactDesigner<S>::theta_hat() const {
  return m_impl->theta_hat;
}

template <typename S>
S BasicExactDesigner<S>::norm_A() const {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::norm_A called before setup()");
  if (d.spec.symmetric) {
    d.ensure_spectrum();
    return std::max(std::abs(d.spec.lambda_max), std::abs(d.spec.lambda_min));
  }
  Eigen::JacobiSVD<MatX<S>> svd(d.Ad);  // general A is dense here
  return svd.singularValues().size() > 0 ? svd.singularValues()(0) : S(0);
}

template <typename S>
void BasicExactDesigner<S>::set_game(S theta_hat, Eta eta) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::set_game called before setup()");
  detail::validate_exact_problem<S>(d.n(), d.B, d.N, theta_hat, eta);
  d.theta_hat = theta_hat;
  d.eta = std::move(eta);
  d.check_monotone();
}

template <typename S>
BasicHEvaluation<S> BasicExactDesigner<S>::h(S rho) {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::h called before setup()");
  return m_impl->h(rho);
}

template <typename S>
S BasicExactDesigner<S>::omega_star_from_h(S h_value, int* iterations) const {
  if (!m_impl->ready) throw invalid_input("ExactDesigner::omega_star_from_h called before setup()");
  return m_impl->omega_star(h_value, S(1), iterations);
}

template <typename S>
BasicExactResult<S> BasicExactDesigner<S>::solve(S rho) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::solve called before setup()");
  if (!(rho > S(0)) || !std::isfinite(rho)) throw invalid_input("rho must be finite and > 0, got " + std::to_string(static_cast<double>(rho)));
  Timer total;
  BasicExactResult<S> r;
  r.rho = rho;
  r.spectral = d.spec;
  r.info.spectral_s = d.spec.seconds;
  r.h_eval = d.h(rho);  // h(rho) (docs/exact-design.md section 2)
  r.info.solves_s = r.h_eval.seconds;
  r.h = r.h_eval.h;
  if (!(r.h < d.kInf)) {
    r.status = Status::PrimalInfeasible;
    r.omega = 0;
    r.message = "rho = " + std::to_string(static_cast<double>(rho)) +
                " is not above the spectral radius of A: eq:LMI_test is infeasible for every omega";
    r.info.total_s = total.seconds();
    return r;
  }
  Timer tw;
  r.omega = d.omega_star(r.h, S(1), &r.info.omega_iterations);  // omega*(rho)
  r.info.omega_s = tw.seconds();
  r.status = Status::Solved;
  std::ostringstream msg;
  msg << "omega*(" << rho << ") = " << r.omega << " (h = " << r.h << ", " << to_string(r.h_eval.method);
  if (r.h_eval.method == HMethod::TwoPoint) msg << ", " << to_string(r.h_eval.solve_method);
  msg << ")";
  if (r.h_eval.method == HMethod::Sweep) {
    r.status = Status::AlmostSolved;
    msg << "; level set did not converge, sweep bracket [" << r.h_eval.h_lower << ", " << r.h_eval.h_upper << "]";
  }
  if (!d.monotone) msg << "; omega^2/eta(omega) not increasing on the grid";
  if (d.s.certify) {
    // certificate (a), else (b) for symmetric A
    Timer tc;
    bool ok = false;
    if (d.n() <= d.s.riccati_max_n) {
      ok = d.riccati_certificate(rho, r.h_eval.h_upper, r);
      if (ok) r.backing = Backing::RiccatiLmi;
    }
    if (!ok && d.spec.symmetric) {
      BasicExactResult<S> tmp = r;
      ok = d.frequency_certificate(rho, tmp);
      if (ok) {
        r.backing = Backing::FrequencyBound;
        r.omega_certified = tmp.omega_certified;
        r.h_upper = tmp.h_upper;
      }
      r.spectral_radius_upper = tmp.spectral_radius_upper;
      r.spectral_bound_method = tmp.spectral_bound_method;
    }
    r.verified = ok;
    r.info.certificate_s = tc.seconds();
    if (ok) msg << "; certified (" << to_string(r.backing) << ") for omega <= " << r.omega_certified;
    if (ok && r.backing == Backing::RiccatiLmi && r.riccati_rho < rho)
      msg << " (X from the DARE at rho' = " << r.riccati_rho << ": the X of rho holds only within rounding)";
    if (!ok) msg << "; not certified";
  }
  r.message = msg.str();
  r.info.total_s = total.seconds() + r.info.spectral_s;
  return r;
}

template <typename S>
BasicRhoMinResult<S> BasicExactDesigner<S>::rho_min(S omega) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::rho_min called before setup()");
  validate::in_range(static_cast<double>(omega), 0.0, 1.0, "omega");
  Timer t;
  d.ensure_spectrum();
  const S limit = omega > S(0) ? d.eta(omega) / (d.theta_hat * omega * omega) : S(0);
  // The search brackets rho in double (certificate/search.hpp): log h is close to linear in
  // log(rho - sr) near sr (h ~ C / (rho - sr)); h itself is evaluated in S.
  RhoMinResult rd;
  detail::rho_min_search(
      rd, static_cast<double>(omega), static_cast<double>(d.spec.spectral_radius), static_cast<double>(limit),
      [&](double rho) { return static_cast<double>(d.h_value(static_cast<S>(rho))); }, d.s.root_tol,
      d.s.root_max_iter, [] { return false; });
  BasicRhoMinResult<S> r;
  r.status = rd.status;
  r.message = rd.message;
  r.omega = omega;
  r.rho = rd.rho;
  r.h = rd.h;
  r.at_spectral_radius = rd.at_spectral_radius;
  r.iterations = rd.iterations;
  if constexpr (!std::is_same_v<S, double>) {
    if (omega == S(0)) r.rho = d.spec.spectral_radius;
    else if (rd.status == Status::Solved) r.h = d.h_value(r.rho);  // h(rho) in S at the answer
  }
  if (r.status != Status::Solved || r.at_spectral_radius) {
    r.seconds = t.seconds();
    return r;
  }
  if (d.use_krylov() && d.krylov) {
    // Check the quadrature at the answer against explicit solves; on disagreement, redo rho_min
    // with explicit solves only (correct first, fast when the quadrature is accurate).
    const S he = d.h(r.rho).h;
    const S diff = std::abs(he - r.h) / std::max(std::abs(he), S(1e-300));
    if (!(diff <= d.s.krylov_check_tol)) {
      d.krylov_failed = true;
      BasicRhoMinResult<S> again = rho_min(omega);
      again.iterations += r.iterations;
      again.message += "; block Lanczos quadrature rejected (differs from explicit solves by " +
                       std::to_string(static_cast<double>(diff)) + ")";
      again.seconds = t.seconds();
      return again;
    }
    r.h = he;
  }
  r.status = Status::Solved;
  std::ostringstream os;
  os << "rho_min(" << omega << ") = " << r.rho << " (h = " << r.h << ", " << r.iterations << " h evaluations";
  if (d.use_krylov() && d.krylov) os << ", block Lanczos quadrature, " << d.krylov->steps() << " block steps";
  os << ")";
  r.message = os.str();
  r.seconds = t.seconds();
  return r;
}

template <typename S>
BasicFrontierResult<S> BasicExactDesigner<S>::frontier(std::vector<S> rhos) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  Timer t;
  BasicFrontierResult<S> f;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  std::sort(rhos.begin(), rhos.end());
  for (S rho : rhos)
    if (!(rho > S(0)) || !std::isfinite(rho))
      throw invalid_input("frontier: every rho must be finite and > 0, got " + std::to_string(static_cast<double>(rho)));
  f.points.reserve(rhos.size());
  for (S rho : rhos) {  // omega*(rho) at every rho
    const S hv = d.h_value(rho);
    ++f.h_evaluations;
    Timer tw;
    f.points.push_back({rho, d.omega_star(hv, S(1), nullptr), hv});
    f.timing.omega_s += tw.seconds();
  }
  std::string how = "explicit solves";
  if (d.use_krylov() && d.krylov && !f.points.empty()) {
    // Check the quadrature against explicit solves at the two ends (the smallest rho is the
    // hardest for both).
    f.krylov_steps = d.krylov->steps();
    S worst = 0;
    for (std::size_t k : {f.points.size() - 1, std::size_t{0}}) {
      // The largest rho is often rho_min(1), whose explicit value rho_min has just computed.
      const S rk = f.points[k].rho;
      S he = d.explicit_h;
      if (!(d.explicit_rho == rk)) {
        he = d.h(rk).h;
        ++f.h_evaluations;
      }
      const S q = f.points[k].h;
      const S diff = he == q ? S(0) : std::abs(he - q) / std::max(std::abs(he), S(1e-300));
      worst = std::max(worst, std::isfinite(diff) ? diff : d.kInf);
    }
    f.krylov_check = static_cast<double>(worst);
    std::ostringstream os;
    os << "block Lanczos quadrature (" << f.krylov_steps << " block steps; explicit solves at both ends differ by "
       << worst << ")";
    how = os.str();
    if (!(worst <= d.s.krylov_check_tol)) {
      for (auto& p : f.points) {
        const BasicHEvaluation<S> e = d.h(p.rho);
        ++f.h_evaluations;
        p.h = e.h;
        p.omega = d.omega_star(e.h, S(1), nullptr);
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

template <typename S>
BasicFrontierResult<S> BasicExactDesigner<S>::frontier(int points) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("ExactDesigner::frontier called before setup()");
  if (points < 2) throw invalid_input("frontier: points must be >= 2, got " + std::to_string(points));
  Timer t;
  const double t0_spectral = d.t_spectral, t0_krylov = d.t_krylov, t0_solves = d.t_solves;
  const BasicRhoMinResult<S> rm = rho_min(S(1));
  if (rm.status != Status::Solved) {
    BasicFrontierResult<S> f;
    f.status = rm.status;
    f.message = "rho_min(1) failed: " + rm.message;
    f.seconds = t.seconds();
    return f;
  }
  std::vector<S> rhos;
  for (double rho : detail::frontier_rhos(static_cast<double>(d.spec.spectral_radius), static_cast<double>(rm.rho), points))
    rhos.push_back(static_cast<S>(rho));
  rhos.back() = rm.rho;  // rho_min(1) itself, in S
  BasicFrontierResult<S> f = frontier(std::move(rhos));
  f.timing.spectral_s = d.t_spectral - t0_spectral;
  f.timing.krylov_s = d.t_krylov - t0_krylov;
  f.timing.solves_s = d.t_solves - t0_solves;
  f.rho_min_at_omega_1 = rm.rho;
  f.h_evaluations += rm.iterations;
  f.seconds = t.seconds();
  return f;
}

template <typename S>
const BasicSpectralInfo<S>& BasicExactDesigner<S>::spectral() const {
  if (m_impl->ready) m_impl->ensure_spectrum();
  return m_impl->spec;
}
template <typename S>
const BasicSpectralInfo<S>& BasicExactDesigner<S>::spectral_known() const {
  return m_impl->spec;
}
template <typename S>
const ExactSettings& BasicExactDesigner<S>::settings() const {
  return m_impl->s;
}

namespace detail {
extern template struct ExactEngine<double>;
extern template struct ExactEngine<long double>;
}  // namespace detail

}  // namespace coevo::certificate
