// The matrix gain of eq:control_opt by sequential convex restriction and cutting planes
// (coevo/gain/matrix.hpp, docs/gains.md section 3).
#include "coevo/gain/matrix.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <ostream>
#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/gne/polyhedral_projection.hpp"

namespace coevo::gain {
namespace {

using CMat = Eigen::MatrixXcd;
using CVec = Eigen::VectorXcd;

struct Triple {
  double sigma = 0.0;
  Vec u, v;  // M v = sigma u
};

// Top singular triple of a real matrix through the smaller Gram matrix.
Triple top_triple(const Mat& M) {
  Triple t;
  if (M.cols() <= M.rows()) {
    Eigen::SelfAdjointEigenSolver<Mat> es(M.transpose() * M);
    const Index k = M.cols() - 1;
    t.sigma = std::sqrt(std::max(0.0, es.eigenvalues()(k)));
    t.v = es.eigenvectors().col(k);
    t.u = t.sigma > 0 ? Vec(M * t.v / t.sigma) : Vec(Vec::Zero(M.rows()));
  } else {
    Eigen::SelfAdjointEigenSolver<Mat> es(M * M.transpose());
    const Index k = M.rows() - 1;
    t.sigma = std::sqrt(std::max(0.0, es.eigenvalues()(k)));
    t.u = es.eigenvectors().col(k);
    t.v = t.sigma > 0 ? Vec(M.transpose() * t.u / t.sigma) : Vec(Vec::Zero(M.cols()));
  }
  return t;
}

double sym_lambda_min(const Mat& S, Vec* u) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()));
  *u = es.eigenvectors().col(0);
  return es.eigenvalues()(0);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The data of one design: vec(K) is column-major (K(a, b) -> a + m b).
class Design {
 public:
  // W_+- = (rho I -+ A)^{-1} B from the resolvent prepared once (docs/exact-design.md section 2)
  Design(const GainModel& g, const Resolvent& res, const MatrixSettings& s) : g_(g), rho_(res.rho()), s_(s), R_(res.R()) {
    if (g.symmetric_A() && R_.empty()) validate::fail("gain::design_matrix: rho", "rho > sr(A)", std::to_string(rho_));
    if (!g.symmetric_A()) A_ = Mat(g.A());
  }

  [[nodiscard]] Index dim() const { return g_.m() * g_.p(); }
  [[nodiscard]] Index idx(Index a, Index b) const { return a + g_.m() * b; }

  // L_k(K) = R + sym(Phi(K, K_k) + Phi(K_k, K) - Phi(K_k, K_k)), Phi(K1, K2)_ij = K1_i' P_i K2_j
  [[nodiscard]] Mat phi(const Mat& K1, const Mat& K2) const {
    Mat J(g_.p(), g_.p());
    for (Index i = 0; i < g_.N(); ++i)
      J.middleRows(g_.offset(i), g_.size(i)) = K1.middleCols(g_.offset(i), g_.size(i)).transpose() * g_.P(i) * K2;
    return J;
  }

  struct Cut {
    Vec a;
    double b = 0.0;
    double violation = 0.0;  // relative
  };

  // Every violated cut at K (relative violation > tol), for the set C_k of the current outer step.
  void separate(const Mat& K, const Mat& Kk, double theta_bar, double eta_k, double gamma, double C, double tol,
                std::vector<Cut>& cuts, double& worst) const {
    worst = 0.0;
    const Index m = g_.m();
    auto add = [&](Vec a, double b, double value) {
      const double viol = (value - b) / std::max(std::abs(b), 1e-300);
      worst = std::max(worst, viol);
      if (viol > tol) cuts.push_back({std::move(a), b, viol});
    };
    // h_K(rho) <= gamma
    if (g_.symmetric_A()) {
      for (const Mat& Rw : R_) {
        // W K = Q (R K) with Q'Q = I on the range of W: the top pair of W K is (Q u_R, v), and
        // u' W K v = (R' u_R)' K v = sum_ab (R' u_R)_a K_ab v_b: m x p work, no n-vector
        const Triple t = top_triple(Rw * K);
        if (t.sigma <= gamma * (1 + tol)) {
          worst = std::max(worst, (t.sigma - gamma) / gamma);
          continue;
        }
        const Vec wu = Rw.transpose() * t.u;
        Vec a(dim());
        for (Index b = 0; b < g_.p(); ++b)
          for (Index r = 0; r < m; ++r) a(idx(r, b)) = wu(r) * t.v(b);
        add(std::move(a), gamma, t.sigma);
      }
    } else {
      const Mat BK = g_.B() * K;
      const auto ls = certificate::detail::kyp_level_set(A_, BK, rho_, 1e-10, 60, 1e-6);
      const double th = ls.theta;
      const std::complex<double> z = rho_ * std::polar(1.0, th);
      const CMat Wz = (z * CMat::Identity(A_.rows(), A_.rows()) - A_.cast<std::complex<double>>()).partialPivLu().solve(
          g_.B().cast<std::complex<double>>());
      const CMat M = Wz * K.cast<std::complex<double>>();
      Eigen::JacobiSVD<CMat> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const double sigma = svd.singularValues()(0);
      if (sigma > gamma * (1 + tol)) {
        const CVec wu = Wz.adjoint() * svd.matrixU().col(0);  // u^H W K v = sum_ab conj(W^H u)_a K_ab v_b
        const CVec v = svd.matrixV().col(0);
        Vec a(dim());
        for (Index b = 0; b < g_.p(); ++b)
          for (Index r = 0; r < m; ++r) a(idx(r, b)) = (std::conj(wu(r)) * v(b)).real();
        add(std::move(a), gamma, sigma);
      } else {
        worst = std::max(worst, (sigma - gamma) / gamma);
      }
    }
    // ||K_i|| <= C
    for (Index i = 0; i < g_.N(); ++i) {
      const Triple t = top_triple(K.middleCols(g_.offset(i), g_.size(i)));
      Vec a = Vec::Zero(dim());
      for (Index b = 0; b < g_.size(i); ++b)
        for (Index r = 0; r < m; ++r) a(idx(r, g_.offset(i) + b)) = t.u(r) * t.v(b);
      add(std::move(a), C, t.sigma);
    }
    // theta(K) <= theta_bar
    if (s_.theta == ThetaMode::Exact) {
      // T = dF/dx(K): top eigenpair (sigma^2, u) of T T' = [K_i' PA_i PA_j' K_j] (p x p), v = T' u / sigma;
      // u' T v = sum_i (PA_i v)' K_i u_i with PA_i v = sum_j PA_i PA_j' K_j u_j / sigma (m-vectors)
      Eigen::SelfAdjointEigenSolver<Mat> es(g_.theta_gram(K));
      const Index top = g_.p() - 1;
      Triple t;
      t.sigma = std::sqrt(std::max(0.0, es.eigenvalues()(top)));
      t.u = es.eigenvectors().col(top);
      Vec a = Vec::Zero(dim());
      for (Index i = 0; i < g_.N(); ++i) {
        Vec pv = Vec::Zero(m);
        if (t.sigma > 0)
          for (Index j = 0; j < g_.N(); ++j)
            pv += g_.PAPA(i, j) * (K.middleCols(g_.offset(j), g_.size(j)) * t.u.segment(g_.offset(j), g_.size(j)));
        if (t.sigma > 0) pv /= t.sigma;
        for (Index b = 0; b < g_.size(i); ++b)
          for (Index r = 0; r < m; ++r) a(idx(r, g_.offset(i) + b)) = pv(r) * t.u(g_.offset(i) + b);
      }
      add(std::move(a), theta_bar, t.sigma);
    } else {
      const double beta = theta_bar / g_.norm_QA();  // ||col(Q_i A)|| max_i ||B K_i|| <= theta_bar
      for (Index i = 0; i < g_.N(); ++i) {
        const Triple t = top_triple(g_.B() * K.middleCols(g_.offset(i), g_.size(i)));
        const Vec bu = g_.B().transpose() * t.u;
        Vec a = Vec::Zero(dim());
        for (Index b = 0; b < g_.size(i); ++b)
          for (Index r = 0; r < m; ++r) a(idx(r, g_.offset(i) + b)) = bu(r) * t.v(b);
        add(std::move(a), beta, t.sigma);
      }
    }
    // lambda_min(L_k(K)) >= eta_k, as -u' L_k(K) u <= -eta_k
    {
      const Mat L = g_.R() + phi(K, Kk) + phi(Kk, K) - phi(Kk, Kk);
      Vec u;
      const double lmin = sym_lambda_min(L, &u);
      const Vec bk = Kk * u;  // b^k = K_k u
      Vec q = Vec::Zero(m);
      for (Index i = 0; i < g_.N(); ++i) q += g_.P(i) * (Kk.middleCols(g_.offset(i), g_.size(i)) * u.segment(g_.offset(i), g_.size(i)));
      double c0 = 0.0;  // sum_i a_i^k' P_i b^k
      Vec a = Vec::Zero(dim());
      for (Index i = 0; i < g_.N(); ++i) {
        const Vec ui = u.segment(g_.offset(i), g_.size(i));
        const Vec pb = g_.P(i) * bk;
        c0 += (Kk.middleCols(g_.offset(i), g_.size(i)) * ui).dot(pb);
        for (Index b = 0; b < g_.size(i); ++b)
          for (Index r = 0; r < m; ++r) a(idx(r, g_.offset(i) + b)) = pb(r) * ui(b) + q(r) * ui(b);
      }
      const double uRu = u.dot(g_.R() * u);
      // u'L(K)u = uRu + a.k - c0 >= eta_k  <=>  (-a).k <= uRu - c0 - eta_k; the value of (-a).k is uRu - c0 - lmin
      const double viol = (eta_k - lmin) / eta_k;
      worst = std::max(worst, viol);
      if (viol > tol) cuts.push_back({-a, uRu - c0 - eta_k, viol});
    }
  }

 private:
  const GainModel& g_;
  double rho_;
  const MatrixSettings& s_;
  const std::vector<Mat>& R_;  // R'R = W'W, W_+- = (rho I -+ A)^{-1} B
  Mat A_;
};

Vec vec_of(const Mat& K) { return Eigen::Map<const Vec>(K.data(), K.size()); }
Mat mat_of(const Vec& k, Index m, Index p) { return Eigen::Map<const Mat>(k.data(), m, p); }

}  // namespace

std::optional<std::string> MatrixSettings::validate() const {
  auto bad = [](const char* f, double v) { return std::string(f) + " = " + std::to_string(v); };
  if (!(C >= 0 && std::isfinite(C))) return bad("C", C);
  if (max_outer < 0) return bad("max_outer", max_outer);
  if (max_cuts < 1) return bad("max_cuts", max_cuts);
  if (!(cut_tol > 0 && cut_tol < 1)) return bad("cut_tol", cut_tol);
  if (!(margin > 0 && margin < 0.5)) return bad("margin", margin);
  if (!(improvement_tol > 0 && improvement_tol < 1)) return bad("improvement_tol", improvement_tol);
  if (line_search_steps < 0) return bad("line_search_steps", line_search_steps);
  if (!(screen > 0 && screen < 0.1)) return bad("screen", screen);
  if (certify_attempts < 1) return bad("certify_attempts", certify_attempts);
  if (theta_splits.empty()) return std::string("theta_splits: empty");
  for (double f : theta_splits)
    if (!(f > 0 && std::isfinite(f))) return "theta_splits: " + std::to_string(f);
  if (auto e = start.validate()) return "start." + *e;
  if (auto e = exact.validate()) return "exact." + *e;
  return std::nullopt;
}

std::string to_string(MatrixStart st) {
  switch (st) {
    case MatrixStart::Scalar: return "scalar";
    case MatrixStart::PerAgentClosest: return "per_agent_closest";
    case MatrixStart::Auto: return "auto";
  }
  return "?";
}

MatrixResult design_matrix(const GainModel& g, double rho, const MatrixSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto e = s.validate()) validate::fail("gain::MatrixSettings", "valid settings", *e);
  if (!std::isfinite(rho) || rho <= 0.0 || rho > 1.0) validate::fail("gain::design_matrix: rho", "a value in (0, 1]", std::to_string(rho));
  MatrixResult out;
  const Mat& Kbar = g.Kbar();
  const Index m = g.m(), p = g.p();
  double C = s.C;
  if (C == 0.0)
    for (Index i = 0; i < g.N(); ++i) C = std::max(C, top_triple(Kbar.middleCols(g.offset(i), g.size(i))).sigma);
  out.C = C;
  const double C_cut = C * (1.0 - 4.0 * s.cut_tol);  // the projection may violate a cut by cut_tol
  CertifySettings cs;
  cs.theta = s.theta;
  cs.exact = s.exact;
  auto certify = [&](const Mat& K) {
    const auto tc = std::chrono::steady_clock::now();
    ++out.certify_calls;
    auto c = certify_gain(g, K, rho, cs);
    out.timing.certify_s += seconds_since(tc);
    return c;
  };

  // the starts: the scalar design (prop:controller-omega-BMI through the per-agent certifier's
  // diagonal) and, by default, the per-agent closest point
  const auto ts = std::chrono::steady_clock::now();
  PerAgentSettings ps = s.start;
  ps.theta = s.theta;
  ps.exact = s.exact;
  const PerAgentCertifier pc(g, rho, ps);
  out.timing.resolvent_s = pc.setup_seconds();
  const auto scalar = design_max_min(pc);
  out.certify_calls = 1;
  out.timing.certify_s += scalar.certificate.seconds;
  out.omega_scalar = scalar.omega.size() > 0 ? scalar.omega(0) : 0.0;
  Mat Kk = g.per_agent_gain(scalar.omega);
  out.certificate = scalar.certificate;
  // the start must satisfy ||K_i|| <= C_cut: scale it down when C < max ||omega Kbar_i|| (r(t K) is
  // increasing in t, so a certified K stays certifiable; re-certified)
  auto fit_C = [&](Mat& K, GainCertificate& cert, double* omega) {
    double kmax = 0.0;
    for (Index i = 0; i < g.N(); ++i) kmax = std::max(kmax, top_triple(K.middleCols(g.offset(i), g.size(i))).sigma);
    if (kmax > C_cut && kmax > 0.0) {
      K *= C_cut / kmax;
      if (omega) *omega *= C_cut / kmax;
      cert = certify(K);
    }
  };
  fit_C(Kk, out.certificate, &out.omega_scalar);
  out.distance_scalar = (Kk - Kbar).norm();
  if (!out.certificate.certified) {
    out.status = Status::NumericalError;
    out.K = Kk;
    out.distance = out.distance_scalar;
    out.message = "the scalar start is not certified: " + scalar.message;
    out.seconds = seconds_since(t0);
    return out;
  }
  Mat K_scalar = Kk;
  GainCertificate c_scalar = out.certificate;
  // the per-agent closest start (certified, within C), when asked for
  std::optional<Mat> K_closest;
  GainCertificate c_closest;
  if (s.start_from != MatrixStart::Scalar) {
    const auto cl = design_closest(pc);
    ++out.certify_calls;
    out.timing.certify_s += cl.certificate.seconds;
    if (cl.certificate.certified) {
      Mat K1 = g.per_agent_gain(cl.omega);
      GainCertificate c1 = cl.certificate;
      fit_C(K1, c1, nullptr);
      if (c1.certified) {
        out.distance_closest = (K1 - Kbar).norm();
        K_closest = std::move(K1);
        c_closest = std::move(c1);
      }
    }
  }
  out.timing.start_s = seconds_since(ts) - out.timing.resolvent_s;
  const Resolvent& res = pc.resolvent();
  const Design d(g, res, s);
  // the estimated ratio theta h / eta at K (h from the prepared resolvent)
  auto ratio_estimate = [&](const Mat& K) {
    const double e = g.eta(K);
    if (!(e > 0.0)) return std::numeric_limits<double>::infinity();
    return std::max(g.theta(K, s.theta), 1e-300) * res.h(K) / e;
  };

  // the sign rows (fixed)
  std::vector<Vec> rows;
  std::vector<double> rhs;
  if (s.sign_constraints)
    for (Index b = 0; b < p; ++b)
      for (Index a = 0; a < m; ++a) {
        Vec r = Vec::Zero(d.dim());
        r(d.idx(a, b)) = Kbar(a, b) >= 0.0 ? -1.0 : 1.0;  // K_ab >= 0, or <= 0 where Kbar_ab < 0
        rows.push_back(std::move(r));
        rhs.push_back(0.0);
      }
  const std::size_t fixed_rows = rows.size();
  const Vec target = vec_of(Kbar);
  Status status = Status::Solved;
  std::string note;
  // one sequential restriction from a certified start (Kk, cert); the history and outer steps of
  // the run are returned through hist / outer_its
  auto restrict = [&](Mat Kk, GainCertificate cert, std::vector<double>& hist, int& outer_its) {
    hist.push_back((Kk - Kbar).norm());
    for (int outer = 1; outer <= s.max_outer; ++outer) {
      const double theta_k = g.theta(Kk, s.theta);
      const double eta_k = g.eta(Kk);
      const double h_k = res.h(Kk);
      const double dk = (Kk - Kbar).norm();
      struct Candidate {
        Mat K0, Kcp;  // the segment K_k -> K_cp
        double t = 0.0;
        double distance = 0.0;
      };
      std::vector<Candidate> cands;
      double worst = 0.0;
      int rounds = 0;
      // the split of the budget eta_k between theta and h: theta_bar = f theta(K_k), gamma =
      // (1 - margin) eta_k / theta_bar. f = 1 keeps K_k in C_k (the monotonicity argument); the
      // other splits let the design trade theta against h (their proposals are accepted only
      // when certified and closer, like every proposal)
      for (double f : s.theta_splits) {
        const auto tc = std::chrono::steady_clock::now();
        const double theta_bar = f * theta_k;
        const double gamma = f == 1.0 ? std::max(h_k, (1.0 - s.margin) * eta_k / std::max(theta_bar, 1e-300))
                                      : (1.0 - s.margin) * eta_k / std::max(theta_bar, 1e-300);
        rows.resize(fixed_rows);
        rhs.resize(fixed_rows);
        // tangent cuts at K_k itself (for f = 1, K_k is in C_k: they cut nothing feasible)
        std::vector<Design::Cut> cuts;
        d.separate(Kk, Kk, theta_bar, eta_k, gamma, C_cut, -1.0, cuts, worst);
        Vec kc = vec_of(Kk);
        bool projected = false;
        for (rounds = 0; rounds < s.max_cuts; ++rounds) {
          for (auto& c : cuts) {
            rows.push_back(std::move(c.a));
            rhs.push_back(c.b);
          }
          out.cuts += static_cast<int>(cuts.size());
          cuts.clear();
          std::vector<Triplet> t;
          for (std::size_t r = 0; r < rows.size(); ++r)
            for (Index j = 0; j < d.dim(); ++j)
              if (rows[r](j) != 0.0) t.emplace_back(static_cast<int>(r), static_cast<int>(j), rows[r](j));
          SpMat G(static_cast<Index>(rows.size()), d.dim());
          G.setFromTriplets(t.begin(), t.end());
          const gne::PolyhedralProjector proj(G, SpMat(0, d.dim()));
          const auto pr = proj.project(target, Eigen::Map<const Vec>(rhs.data(), static_cast<Index>(rhs.size())), Vec(), 1e-12);
          if (pr.status != Status::Solved) {
            note = "cutting-plane projection: " + pr.message;
            break;
          }
          kc = pr.y;
          projected = true;
          d.separate(mat_of(kc, m, p), Kk, theta_bar, eta_k, gamma, C_cut, s.cut_tol, cuts, worst);
          if (cuts.empty()) break;
        }
        out.timing.cuts_s += seconds_since(tc);
        if (!projected) continue;
        const auto tl = std::chrono::steady_clock::now();
        Mat Kcp = mat_of(kc, m, p);
        if (s.sign_constraints)  // the QP meets the sign rows to 1e-12: make them exact
          for (Index b = 0; b < p; ++b)
            for (Index a = 0; a < m; ++a) Kcp(a, b) = Kbar(a, b) >= 0.0 ? std::max(Kcp(a, b), 0.0) : std::min(Kcp(a, b), 0.0);
        if ((Kcp - Kbar).norm() >= dk) continue;  // no closer point on this segment's far end
        // the largest t with the estimated ratio <= 1 - screen (bisection; t = 0 is K_k itself)
        auto passes = [&](double tt) { return ratio_estimate(Kk + tt * (Kcp - Kk)) <= 1.0 - s.screen; };
        double tt = 1.0;
        if (!passes(1.0)) {
          double lo = 0.0, hi = 1.0;
          for (int k = 0; k < s.line_search_steps; ++k) {
            const double mid = 0.5 * (lo + hi);
            (passes(mid) ? lo : hi) = mid;
          }
          tt = lo;
        }
        out.timing.line_search_s += seconds_since(tl);
        const Mat Kt = Kk + tt * (Kcp - Kk);
        if (tt > 0.0 && (Kt - Kbar).norm() < dk) cands.push_back({Kk, Kcp, tt, (Kt - Kbar).norm()});
      }
      // the rigorous certificate, closest candidate first; t shrunk after a failure
      std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
      Mat best = Kk;
      GainCertificate best_c;
      double best_t = 0.0;
      bool accepted = false;
      int attempts = 0;
      for (const auto& c : cands) {
        double tt = c.t;
        for (int k = 0; k < 3 && attempts < s.certify_attempts && !accepted; ++k, tt *= 0.5) {
          const Mat Kt = c.K0 + tt * (c.Kcp - c.K0);
          if (!((Kt - Kbar).norm() < dk)) break;
          ++attempts;
          auto cert = certify(Kt);
          if (cert.certified) {
            best = Kt;
            best_c = std::move(cert);
            best_t = tt;
            accepted = true;
          }
        }
        if (accepted || attempts >= s.certify_attempts) break;
      }
      const double dn = (best - Kbar).norm();
      ++outer_its;
      const bool progress = accepted && dn < dk * (1.0 - s.improvement_tol);
      if (progress) {
        Kk = best;
        cert = best_c;
        hist.push_back(dn);
      }
      if (s.verbose)
        log_stream(s.log) << "matrix gain outer " << outer << ": " << rounds << " cut rounds (" << out.cuts
                          << " cuts), projection worst violation " << worst << ", step t = " << best_t
                          << ", ||K - Kbar||_F = " << (progress ? dn : dk) << '\n';
      if (s.callback && !s.callback(MatrixInfo{outer, out.cuts, progress ? dn : dk, best_t})) {
        status = Status::Interrupted;
        break;
      }
      if (!progress) break;
      if (outer == s.max_outer) note = "max_outer reached";
    }
    return std::make_pair(std::move(Kk), std::move(cert));
  };
  auto take = [&](std::pair<Mat, GainCertificate>&& r, MatrixStart st, double d0, std::vector<double>& hist, int its) {
    Kk = std::move(r.first);
    out.certificate = std::move(r.second);
    out.start = st;
    out.distance_start = d0;
    out.history = hist;
    out.outer_iterations = its;
  };
  {
    const bool closest_first = s.start_from == MatrixStart::PerAgentClosest && K_closest &&
                               out.distance_closest < out.distance_scalar;
    std::vector<double> hist;
    int its = 0;
    // (the run first, then take: the argument order of take(restrict(...), ..., its) is unspecified)
    if (closest_first) {
      auto r1 = restrict(*K_closest, c_closest, hist, its);
      take(std::move(r1), MatrixStart::PerAgentClosest, out.distance_closest, hist, its);
    } else {
      auto r1 = restrict(K_scalar, c_scalar, hist, its);
      take(std::move(r1), MatrixStart::Scalar, out.distance_scalar, hist, its);
      // Auto: the scalar-start result is farther than the per-agent closest point: run from it too
      if (s.start_from == MatrixStart::Auto && K_closest && status != Status::Interrupted &&
          out.distance_closest < (Kk - Kbar).norm()) {
        std::vector<double> hist2;
        int its2 = 0;
        auto r2 = restrict(*K_closest, c_closest, hist2, its2);
        ++out.runs;
        if ((r2.first - Kbar).norm() < (Kk - Kbar).norm()) take(std::move(r2), MatrixStart::PerAgentClosest, out.distance_closest, hist2, its2);
      }
    }
  }
  out.K = Kk;
  out.distance = (Kk - Kbar).norm();
  {
    Eigen::JacobiSVD<Mat> svd(Kk - Kbar);
    out.distance_2 = svd.singularValues().size() ? svd.singularValues()(0) : 0.0;
  }
  out.status = out.certificate.certified ? status : Status::NumericalError;
  std::ostringstream os;
  os << "matrix gain: ||K - Kbar||_F = " << out.distance << " (start " << to_string(out.start) << ": " << out.distance_start
     << "; scalar omega = " << out.omega_scalar << ": " << out.distance_scalar << "), " << out.outer_iterations
     << " outer steps, " << out.cuts << " cuts, " << out.certify_calls << " certificates; " << out.certificate.message;
  if (!note.empty()) os << "; " << note;
  out.message = os.str();
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace coevo::gain
