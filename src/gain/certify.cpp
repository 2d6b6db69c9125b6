// certify_gain, Resolvent and resolvent_gain (coevo/gain/certify.hpp).
#include "coevo/gain/certify.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/block_cg.hpp"

namespace coevo::gain {

std::optional<Mat> shifted_solve(const SpMat& A, double rho, double s, const Mat& M, Index direct_max_n, double sr) {
  const Index n = A.rows();
  if (n <= direct_max_n) {
    SpMat I(n, n);
    I.setIdentity();
    const SpMat P = SpMat(rho * I - s * A);
    Eigen::SimplicialLDLT<SpMat> ldlt(P);
    if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() <= 0.0).any()) return std::nullopt;
    return Mat(ldlt.solve(M));
  }
  if (std::isnan(sr)) sr = dynamics::spectral_radius_symmetric(A);
  if (!(sr < rho)) return std::nullopt;
  Mat Y;
  const auto cg = linalg::block_cg(A, rho, -s, M, Y, 1e-13, 20000);  // (rho I - s A) Y = M
  if (cg.indefinite || !(cg.relative_residual <= 1e-10)) return std::nullopt;
  return Y;
}

Resolvent::Resolvent(const GainModel& model, double rho) : m_model(&model), m_rho(rho) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!std::isfinite(rho) || rho <= 0.0 || rho > 1.0) validate::fail("gain::Resolvent: rho", "a value in (0, 1]", std::to_string(rho));
  if (model.symmetric_A()) {
    const double sr = model.n() > 3000 ? model.spectral_radius_estimate() : std::numeric_limits<double>::quiet_NaN();
    for (double s : {1.0, -1.0}) {  // z = +1, -1 (docs/exact-design.md section 2)
      auto W = shifted_solve(model.A(), rho, s, model.B(), 3000, sr);
      if (!W) {
        m_stable = false;
        m_W.clear();
        m_R.clear();
        break;
      }
      // R'R = W'W: R = diag(sqrt(lambda)) V' of the m x m Gram matrix
      Eigen::SelfAdjointEigenSolver<Mat> es(W->transpose() * *W);
      m_R.push_back(es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * es.eigenvectors().transpose());
      m_W.push_back(std::move(*W));
    }
  } else {
    m_stable = model.spectral_radius_estimate() < rho;
  }
  m_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Resolvent::h_from_KKt(const Mat& KKt) const {
  if (!m_stable) return std::numeric_limits<double>::infinity();
  double h2 = 0.0;
  for (const Mat& R : m_R) {
    const Mat S = R * KKt * R.transpose();
    Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly);
    h2 = std::max(h2, es.eigenvalues()(es.eigenvalues().size() - 1));
  }
  return std::sqrt(std::max(0.0, h2));
}

double Resolvent::h(const Mat& K) const {
  if (!m_stable) return std::numeric_limits<double>::infinity();
  if (prepared()) return h_from_KKt(K * K.transpose());
  return resolvent_gain(*m_model, m_model->B() * K, m_rho);
}

double resolvent_gain(const GainModel& model, const Mat& M, double rho) {
  if (model.symmetric_A()) {
    // h = max over z = +-1 of ||(rho I -+ A)^{-1} M|| (docs/exact-design.md section 2)
    const double sr = model.n() > 3000 ? model.spectral_radius_estimate() : std::numeric_limits<double>::quiet_NaN();
    double h = 0.0;
    for (double s : {1.0, -1.0}) {
      const auto Y = shifted_solve(model.A(), rho, s, M, 3000, sr);
      if (!Y) return std::numeric_limits<double>::infinity();  // rho I -+ A not positive definite: rho <= sr
      const Mat G = Y->transpose() * *Y;
      Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
      h = std::max(h, std::sqrt(std::max(0.0, es.eigenvalues()(es.eigenvalues().size() - 1))));
    }
    return h;
  }
  const Mat A = Mat(model.A());
  Eigen::EigenSolver<Mat> es(A, false);
  if (es.eigenvalues().cwiseAbs().maxCoeff() >= rho) return std::numeric_limits<double>::infinity();
  const auto ls = certificate::detail::kyp_level_set(A, M, rho, 1e-13, 60, 1e-6);
  return ls.converged ? ls.upper : ls.h;
}

namespace {

// S (m x m, symmetric) with S^2 >= K K' (Loewner), or nothing: S = V diag(sqrt(lambda + tau)) V'
// of K K' = V diag(lambda) V', tau = 1e-10 lambda_max. Checked: lambda_min(fl(S S - K K')) must
// exceed the rounding allowance of forming it (gamma_k (|S| |S| + |K| |K'|), Frobenius) plus the
// eigensolver's error (1e-12 of the norm) by a factor 10; tau leaves ~1e4 times that.
std::optional<Mat> gram_root_above(const Mat& K) {
  const Mat KKt = K * K.transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (KKt + KKt.transpose()));
  const double lmax = es.eigenvalues().maxCoeff();
  if (!(lmax > 0.0) || !std::isfinite(lmax)) return std::nullopt;
  const double tau = 1e-10 * lmax;
  const Mat V = es.eigenvectors();
  const Mat S0 = V * (es.eigenvalues().cwiseMax(0.0).array() + tau).sqrt().matrix().asDiagonal() * V.transpose();
  const Mat S = 0.5 * (S0 + S0.transpose());
  const Mat D = S * S - KKt;
  const double k = static_cast<double>(std::max(K.cols(), K.rows())) + 2.0;
  const double u = std::numeric_limits<double>::epsilon() / 2;
  const double gam = k * u / (1.0 - k * u);
  const double alloc = gam * (S.cwiseAbs() * S.cwiseAbs() + K.cwiseAbs() * K.cwiseAbs().transpose()).norm();
  Eigen::SelfAdjointEigenSolver<Mat> ed(0.5 * (D + D.transpose()), Eigen::EigenvaluesOnly);
  if (!(ed.eigenvalues()(0) > 10.0 * (alloc + 1e-12 * D.norm()))) return std::nullopt;
  return S;
}

}  // namespace

GainCertificate certify_gain(const GainModel& model, const Mat& K, double rho, const CertifySettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  model.check_gain(K, "gain::certify_gain");
  if (!std::isfinite(rho) || rho <= 0.0 || rho > 1.0) validate::fail("gain::certify_gain: rho", "a value in (0, 1]", std::to_string(rho));
  GainCertificate out;
  out.rho = rho;
  out.eta = model.eta(K);
  out.theta = model.theta(K, settings.theta);
  if (!(out.eta > 0.0)) {
    std::ostringstream os;
    os << "eta(K) = " << out.eta << " <= 0: the game at K is not strongly monotone (standing:strong_monotonicity)";
    out.message = os.str();
    return out;
  }
  // theta = 0 (K = 0 or dF/dx = 0): any positive theta is an upper bound, so flooring is sound
  const double theta = std::max(out.theta, 1e-300);
  out.c = theta / out.eta;
  try {
    certificate::ExactDesigner d(settings.exact);
    Mat BK;
    // p > m and no Riccati X wanted (n above riccati_max_n: the frequency bound backs it): the
    // designer runs on B S with S^2 >= K K', m columns instead of p (||G B K|| <= ||G B S||)
    if (model.p() > model.m() && model.n() > settings.exact.riccati_max_n && model.symmetric_A())
      if (const auto S = gram_root_above(K)) {
        BK = model.B() * *S;
        out.compressed = true;
      }
    if (!out.compressed) BK = model.B() * K;
    d.setup(model.A(), BK, 1, theta, certificate::constant_eta(out.eta));
    const auto r = d.solve(rho);  // eq:LMI_test at (omega, rho) for (A, B K): omega = 1 is K itself
    out.h = r.h;
    out.h_upper = r.h_upper;
    out.ratio = theta * r.h / out.eta;
    out.backing = r.backing;
    out.X = r.X;
    out.certified = r.verified && r.omega_certified >= 1.0;
    std::ostringstream os;
    os << "theta h / eta = " << out.ratio << " (theta " << out.theta << ", eta " << out.eta << ", h " << r.h << "); "
       << (out.certified ? "certified at K (" + certificate::to_string(r.backing) + ")"
                         : "not certified at K (omega certified " + std::to_string(r.omega_certified) + "): " + r.message);
    out.message = os.str();
  } catch (const invalid_input& e) {
    out.message = std::string("not certified: ") + e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace coevo::gain
