// certify_gain and resolvent_gain (coevo/gain/certify.hpp).
#include "coevo/gain/certify.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <chrono>
#include <cmath>
#include <sstream>

#include "coevo/certificate/detail/exact_kernels.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"

namespace coevo::gain {

std::optional<Mat> shifted_solve(const SpMat& A, double rho, double s, const Mat& M, Index direct_max_n) {
  const Index n = A.rows();
  SpMat I(n, n);
  I.setIdentity();
  const SpMat P = SpMat(rho * I - s * A);
  if (n <= direct_max_n) {
    Eigen::SimplicialLDLT<SpMat> ldlt(P);
    if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() <= 0.0).any()) return std::nullopt;
    return Mat(ldlt.solve(M));
  }
  if (!(dynamics::spectral_radius_symmetric(A) < rho)) return std::nullopt;
  Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(1e-14);
  cg.setMaxIterations(20000);
  cg.compute(P);
  Mat Y = cg.solve(M);
  if (cg.info() != Eigen::Success && cg.error() > 1e-10) return std::nullopt;
  return Y;
}

double resolvent_gain(const GainModel& model, const Mat& M, double rho) {
  if (model.symmetric_A()) {
    // h = max over z = +-1 of ||(rho I -+ A)^{-1} M|| (docs/exact-design.md section 2)
    double h = 0.0;
    for (double s : {1.0, -1.0}) {
      const auto Y = shifted_solve(model.A(), rho, s, M);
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
    const Mat BK = model.B() * K;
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
