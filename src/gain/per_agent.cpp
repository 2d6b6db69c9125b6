// Per-agent light-touch gains (coevo/gain/per_agent.hpp, docs/gains.md section 2).
#include "coevo/gain/per_agent.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <ostream>
#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/validate.hpp"

namespace coevo::gain {
namespace {

double lambda_max_sym(const Mat& S) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(es.eigenvalues().size() - 1);
}
double lambda_min_sym(const Mat& S) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

// D S D for D = diag(omega_i I_{p_i}) as a vector of per-column scales
Vec scales(const GainModel& g, const Vec& omega) {
  Vec s(g.p());
  for (Index i = 0; i < g.N(); ++i) s.segment(g.offset(i), g.size(i)).setConstant(omega(i));
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::optional<std::string> PerAgentSettings::validate() const {
  auto bad = [](const char* f, double v) { return std::string(f) + " = " + std::to_string(v); };
  if (!(ray_tol > 0 && ray_tol < 1)) return bad("ray_tol", ray_tol);
  if (!(certificate_margin > 0 && certificate_margin < 0.1)) return bad("certificate_margin", certificate_margin);
  if (!(initial_step > 0 && initial_step <= 1)) return bad("initial_step", initial_step);
  if (!(step_tol > 0 && step_tol <= initial_step)) return bad("step_tol", step_tol);
  if (max_ray_searches < 1) return bad("max_ray_searches", max_ray_searches);
  if (auto e = exact.validate()) return "exact." + *e;
  return std::nullopt;
}

std::string to_string(PerAgentObjective o) {
  switch (o) {
    case PerAgentObjective::MaxMin: return "max_min";
    case PerAgentObjective::MaxWeighted: return "max_weighted";
    case PerAgentObjective::ClosestToNominal: return "closest";
  }
  return "?";
}

PerAgentCertifier::PerAgentCertifier(const GainModel& model, double rho, PerAgentSettings settings)
    : m_model(&model), m_rho(rho), m_settings(std::move(settings)), m_res(model, rho) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto e = m_settings.validate()) validate::fail("gain::PerAgentSettings", "valid settings", *e);
  const GainModel& g = model;
  const Mat& Kbar = g.Kbar();
  const Mat BK = g.B() * Kbar;  // n x p
  if (!(lambda_min_sym(g.R()) > 0.0))
    validate::fail("gain::PerAgentCertifier: R", "every R_i positive definite (eta(0) > 0)",
                   "lambda_min(blkdiag(R_i)) = " + std::to_string(lambda_min_sym(g.R())));
  m_stable = m_res.stable();
  for (Index i = 0; i < g.N(); ++i) {
    const auto Ki = Kbar.middleCols(g.offset(i), g.size(i));
    m_KKt.push_back(Ki * Ki.transpose());
  }
  if (!g.symmetric_A()) {
    m_A_dense = Mat(g.A());
    Eigen::EigenSolver<Mat> es(m_A_dense, false);
    m_stable = es.eigenvalues().cwiseAbs().maxCoeff() < rho;
    m_BKbar = BK;
  }
  m_TT = g.theta_gram(Kbar);  // T0 T0', T0 = dF/dx(Kbar)
  m_Phi0 = g.dFdy(Kbar) - g.R();
  m_BK_norm.resize(g.N());
  m_Kbar_norm2.resize(g.N());
  for (Index i = 0; i < g.N(); ++i) {
    const Mat Bi = BK.middleCols(g.offset(i), g.size(i));
    m_BK_norm(i) = std::sqrt(std::max(0.0, lambda_max_sym(Bi.transpose() * Bi)));
    m_Kbar_norm2(i) = Kbar.middleCols(g.offset(i), g.size(i)).squaredNorm();
  }
  m_setup_seconds = m_res.seconds() + seconds_since(t0);
}

double PerAgentCertifier::distance(const Vec& omega) const {
  return std::sqrt(((Vec::Ones(omega.size()) - omega).array().square() * m_Kbar_norm2.array()).sum());
}

double PerAgentCertifier::h_of(const Vec& omega) const {
  if (m_model->symmetric_A()) {  // ||W Kbar D||^2 = lambda_max(R Kbar D^2 Kbar' R')
    Mat KKt = Mat::Zero(m_model->m(), m_model->m());
    for (Index i = 0; i < m_model->N(); ++i) KKt += (omega(i) * omega(i)) * m_KKt[static_cast<std::size_t>(i)];
    return m_res.h_from_KKt(KKt);
  }
  const Vec s = scales(*m_model, omega);
  const Mat M = m_BKbar * s.asDiagonal();
  const auto ls = certificate::detail::kyp_level_set(m_A_dense, M, m_rho, 1e-13, 60, 1e-6);
  return ls.converged ? ls.upper : ls.h;
}

double PerAgentCertifier::ratio(const Vec& omega) const {
  if (omega.size() != m_model->N())
    validate::fail("gain::PerAgentCertifier::ratio: omega", std::to_string(m_model->N()) + " entries", std::to_string(omega.size()));
  ++m_evaluations;
  if (!m_stable) return std::numeric_limits<double>::infinity();
  const Vec s = scales(*m_model, omega);
  const double eta = lambda_min_sym(s.asDiagonal() * m_Phi0 * s.asDiagonal() + m_model->R());
  if (!(eta > 0.0)) return std::numeric_limits<double>::infinity();
  double theta = 0.0;
  if (m_settings.theta == ThetaMode::Exact)
    theta = std::sqrt(std::max(0.0, lambda_max_sym(s.asDiagonal() * m_TT * s.asDiagonal())));  // ||D T0||
  else
    theta = m_model->norm_QA() * (omega.array().abs() * m_BK_norm.array()).maxCoeff();
  if (theta == 0.0) return 0.0;
  return theta * h_of(omega) / eta;  // eq:LMI at K = Kbar D in frequency form (gain/certify.hpp)
}

double PerAgentCertifier::ray(const Vec& d) const {
  if (d.size() != m_model->N() || (d.array() < 0.0).any() || !(d.maxCoeff() > 0.0) || !d.allFinite())
    validate::fail("gain::PerAgentCertifier::ray: d", "a nonnegative nonzero vector of size N", "another vector");
  if (!m_stable) return 0.0;
  const double tmax = 1.0 / d.maxCoeff();
  if (ratio(tmax * d) <= 1.0) return tmax;
  // r(0 d) = 0 < 1 and r increases along the ray: one crossing. Illinois regula falsi on
  // f(t) = r(t d) - 1, after bisection while f(hi) is infinite (eta(t d) <= 0 beyond some t)
  double lo = 0.0, hi = tmax, flo = -1.0, fhi = ratio(hi * d) - 1.0;
  while (!std::isfinite(fhi) && hi - lo > m_settings.ray_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    const double fm = ratio(mid * d) - 1.0;
    if (fm <= 0.0) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
      fhi = fm;
    }
  }
  int side = 0;
  for (int it = 0; it < 200 && hi - lo > m_settings.ray_tol * hi; ++it) {
    double t = hi - fhi * (hi - lo) / (fhi - flo);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const double ft = ratio(t * d) - 1.0;
    if (ft <= 0.0) {
      lo = t;
      flo = ft;
      if (side == -1) fhi *= 0.5;
      side = -1;
    } else {
      hi = t;
      fhi = ft;
      if (side == 1) flo *= 0.5;
      side = 1;
    }
    if (ft == 0.0) break;
  }
  return lo;
}

GainCertificate PerAgentCertifier::certify(const Vec& omega) const {
  CertifySettings cs;
  cs.theta = m_settings.theta;
  cs.exact = m_settings.exact;
  return certify_gain(*m_model, m_model->per_agent_gain(omega), m_rho, cs);
}

namespace {

// Shrink the boundary point by the margin (x10 up to 3 times) until the rigorous certificate holds.
void finish(const PerAgentCertifier& c, PerAgentResult& r, std::chrono::steady_clock::time_point t0) {
  double margin = c.settings().certificate_margin;
  for (int k = 0; k < 4; ++k, margin *= 10.0) {
    r.omega = (1.0 - margin) * r.omega_boundary;
    r.certificate = c.certify(r.omega);
    if (r.certificate.certified) break;
  }
  r.distance = c.distance(r.omega);
  if (r.status == Status::Unsolved) r.status = r.certificate.certified ? Status::Solved : Status::NumericalError;
  else if (!r.certificate.certified) r.status = Status::NumericalError;
  std::ostringstream os;
  os << to_string(r.objective) << ": omega = [";
  for (Index i = 0; i < r.omega.size(); ++i) os << (i ? ", " : "") << r.omega(i);
  os << "], ||K - Kbar||_F = " << r.distance << "; " << r.certificate.message;
  if (!r.message.empty()) os << "; " << r.message;
  r.message = os.str();
  r.ratio_evaluations = c.ratio_evaluations();
  r.seconds = seconds_since(t0);
}

// Compass search over ray directions d in [0, 1]^N (max d = 1): maximizes value(t*(d) d).
void compass(const PerAgentCertifier& c, PerAgentResult& r, const std::vector<Vec>& starts,
             const std::function<double(const Vec&)>& value) {
  const auto& s = c.settings();
  const Index N = c.model().N();
  Vec best_d;
  double best = -std::numeric_limits<double>::infinity();
  auto eval = [&](const Vec& d, Vec& point) {
    ++r.ray_searches;
    point = c.ray(d) * d;
    return value(point);
  };
  Vec pt;
  for (const Vec& d0 : starts) {
    const double v = eval(d0, pt);
    if (v > best) {
      best = v;
      best_d = d0;
      r.omega_boundary = pt;
    }
  }
  double step = s.initial_step;
  int it = 0;
  while (step >= s.step_tol && r.ray_searches < s.max_ray_searches) {
    bool improved = false;
    for (Index i = 0; i < N && !improved; ++i)
      for (double sg : {1.0, -1.0}) {
        Vec d = best_d;
        d(i) = std::clamp(d(i) + sg * step, 0.0, 1.0);
        if (!(d.maxCoeff() > 0.0) || d == best_d) continue;
        d /= d.maxCoeff();
        const double v = eval(d, pt);
        if (v > best + 1e-13 * std::abs(best) + 1e-300) {
          best = v;
          best_d = d;
          r.omega_boundary = pt;
          improved = true;
          break;
        }
      }
    if (!improved) step *= 0.5;
    else step = std::min(2.0 * step, s.initial_step);  // expand after a success (fewer zig-zags)
    ++it;
    PerAgentInfo info{it, best, step, r.omega_boundary};
    if (s.verbose && improved) log_stream(s.log) << "per-agent " << to_string(r.objective) << " step " << it << ": objective " << best << ", step " << step << '\n';
    if (s.callback && !s.callback(info)) {
      r.status = Status::Interrupted;
      r.message = "stopped by the callback";
      break;
    }
  }
  if (r.status == Status::Unsolved && r.ray_searches >= s.max_ray_searches) r.message = "max_ray_searches reached";
}

}  // namespace

PerAgentResult design_max_min(const PerAgentCertifier& c) {
  const auto t0 = std::chrono::steady_clock::now();
  PerAgentResult r;
  r.objective = PerAgentObjective::MaxMin;
  const Vec one = Vec::Ones(c.model().N());
  r.omega_boundary = c.ray(one) * one;  // the diagonal = prop:controller-omega-BMI's omega*
  r.ray_searches = 1;
  r.value = r.omega_boundary.minCoeff();
  finish(c, r, t0);
  return r;
}

PerAgentResult design_max_weighted(const PerAgentCertifier& c, const Vec& w) {
  const auto t0 = std::chrono::steady_clock::now();
  const Index N = c.model().N();
  if (w.size() != N || (w.array() < 0.0).any() || !(w.maxCoeff() > 0.0) || !w.allFinite())
    validate::fail("gain::design_max_weighted: w", "N = " + std::to_string(N) + " nonnegative weights, not all zero",
                   "size " + std::to_string(w.size()));
  PerAgentResult r;
  r.objective = PerAgentObjective::MaxWeighted;
  std::vector<Vec> starts{Vec::Ones(N), w / w.maxCoeff()};
  for (Index i = 0; i < N; ++i) {
    Vec e = Vec::Constant(N, 0.05);
    e(i) = 1.0;
    starts.push_back(e);
  }
  compass(c, r, starts, [&](const Vec& om) { return w.dot(om); });
  r.value = w.dot(r.omega_boundary);
  finish(c, r, t0);
  return r;
}

PerAgentResult design_closest(const PerAgentCertifier& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const Index N = c.model().N();
  PerAgentResult r;
  r.objective = PerAgentObjective::ClosestToNominal;
  if (c.ratio(Vec::Ones(N)) <= 1.0) {
    r.omega_boundary = Vec::Ones(N);  // the nominal gain itself is certified
  } else {
    std::vector<Vec> starts{Vec::Ones(N)};
    for (Index i = 0; i < N; ++i) {
      Vec e = Vec::Ones(N);
      e(i) = 0.5;
      starts.push_back(e);
    }
    compass(c, r, starts, [&](const Vec& om) { return -c.distance(om); });
  }
  r.value = c.distance(r.omega_boundary);
  finish(c, r, t0);
  return r;
}

std::vector<RegionPoint> certified_region(const PerAgentCertifier& c, int points) {
  const Index N = c.model().N();
  if (N != 2 && N != 3) validate::fail("gain::certified_region: N", "2 or 3 agents", std::to_string(N));
  if (points < 2) validate::fail("gain::certified_region: points", ">= 2", std::to_string(points));
  std::vector<RegionPoint> out;
  const double q = 0.5 * std::numbers::pi;
  auto add = [&](Vec d) {
    for (Index k = 0; k < d.size(); ++k) d(k) = std::max(0.0, d(k));  // cos(pi/2) is 6e-17, not 0
    RegionPoint p;
    p.direction = d;
    p.t = c.ray(d);
    p.omega = p.t * d;
    out.push_back(std::move(p));
  };
  for (int a = 0; a < points; ++a) {
    const double phi = q * a / (points - 1);
    if (N == 2) {
      add(Vec{{std::cos(phi), std::sin(phi)}});
    } else {
      for (int b = 0; b < points; ++b) {
        const double psi = q * b / (points - 1);
        add(Vec{{std::sin(phi) * std::cos(psi), std::sin(phi) * std::sin(psi), std::cos(phi)}});
      }
    }
  }
  return out;
}

void write_region_csv(const std::vector<RegionPoint>& region, Index N, int points, std::ostream& out) {
  for (Index i = 0; i < N; ++i) out << (i ? "," : "") << "omega_" << (i + 1);
  out << '\n';
  out.precision(17);
  for (std::size_t k = 0; k < region.size(); ++k) {
    for (Index i = 0; i < N; ++i) out << (i ? "," : "") << region[k].omega(i);
    out << '\n';
    if (N == 3 && (k + 1) % static_cast<std::size_t>(points) == 0) out << '\n';
  }
}

std::string region_gnuplot_script(Index N, const std::string& csv, const std::string& png, double rho) {
  std::ostringstream g;
  g << "set terminal pngcairo size 900,800\nset output '" << png << "'\nset datafile separator ','\n"
    << "set key top right\nset title 'certified per-agent gains at rho = " << rho << "'\n";
  if (N == 2) {
    g << "set xlabel 'omega_1'\nset ylabel 'omega_2'\nset xrange [0:1.05]\nset yrange [0:1.05]\nset size ratio -1\n"
      << "plot '" << csv << "' using 1:2 skip 1 with filledcurves x1 fs transparent solid 0.3 title 'certified', \\\n"
      << "     '" << csv << "' using 1:2 skip 1 with lines lw 2 title 'boundary t*(d) d', \\\n"
      << "     x with lines dt 2 title 'tied omegas (scalar design)'\n";
  } else {
    g << "set xlabel 'omega_1'\nset ylabel 'omega_2'\nset zlabel 'omega_3'\nset xrange [0:1]\nset yrange [0:1]\n"
      << "set zrange [0:1]\nset view 60,45\nset hidden3d\n"
      << "splot '" << csv << "' using 1:2:3 skip 1 with lines title 'boundary of the certified set'\n";
  }
  return g.str();
}

}  // namespace coevo::gain
