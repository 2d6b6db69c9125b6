// Pre-stabilizing LQR feedback (coevo/gain/prestabilize.hpp).
#include "coevo/gain/prestabilize.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "coevo/core/validate.hpp"
#include "coevo/linalg/riccati.hpp"

namespace coevo::gain {
namespace {
double spectral_radius(const Mat& A) {
  Eigen::EigenSolver<Mat> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}
}  // namespace

std::optional<std::string> PrestabilizeSettings::validate() const {
  if (!(target_radius > 0 && target_radius < 1)) return "target_radius = " + std::to_string(target_radius) + " (need (0, 1))";
  if (!(state_weight > 0 && std::isfinite(state_weight))) return "state_weight = " + std::to_string(state_weight);
  if (!(input_weight > 0 && std::isfinite(input_weight))) return "input_weight = " + std::to_string(input_weight);
  if (max_doublings < 1) return "max_doublings = " + std::to_string(max_doublings);
  if (!(tol > 0)) return "tol = " + std::to_string(tol);
  return std::nullopt;
}

PrestabilizeResult prestabilize(const SpMat& As, const SpMat& Bs, const PrestabilizeSettings& s) {
  if (auto e = s.validate()) validate::fail("gain::PrestabilizeSettings", "valid settings", *e);
  const Index n = As.rows();
  if (n < 1 || As.cols() != n) validate::fail("gain::prestabilize: A", "a square matrix", std::to_string(As.rows()) + " x " + std::to_string(As.cols()));
  if (Bs.rows() != n || Bs.cols() < 1) validate::fail("gain::prestabilize: B", "an n x m matrix", std::to_string(Bs.rows()) + " x " + std::to_string(Bs.cols()));
  validate::finite(As, "gain::prestabilize: A");
  validate::finite(Bs, "gain::prestabilize: B");
  const Mat A(As), B(Bs);
  const Index m = B.cols();
  const double r = s.target_radius;
  PrestabilizeResult out;
  out.spectral_radius_before = spectral_radius(A);
  // DARE of (A / r, B / r, q I, s I) in the doubling form P = Ad' P (I + G P)^{-1} Ad + Hq
  const Mat Ad = A / r, Bd = B / r;
  const Mat G = Bd * Bd.transpose() / s.input_weight;
  const Mat Hq = s.state_weight * Mat::Identity(n, n);
  const auto dare = linalg::dare_doubling(Ad, G, Hq, s.max_doublings, s.tol);
  out.doublings = dare.iterations;
  out.riccati_residual = dare.residual;
  const Mat& P = dare.Y;
  const Mat S = s.input_weight * Mat::Identity(m, m) + Bd.transpose() * P * Bd;
  out.H = -S.ldlt().solve(Bd.transpose() * P * Ad);  // (A + B H) / r = Ad + Bd H: the LQR closed loop
  if (!out.H.allFinite()) {
    out.status = Status::NumericalError;
    out.message = "the Riccati doubling diverged (is (A / r, B) stabilizable?)";
    out.H = Mat::Zero(m, n);
    return out;
  }
  out.spectral_radius_after = spectral_radius(A + B * out.H);
  std::ostringstream os;
  os << "LQR pre-stabilizer: sr(A) = " << out.spectral_radius_before << " -> sr(A + B H) = " << out.spectral_radius_after
     << " (target < " << r << ", " << out.doublings << " doublings, DARE residual " << out.riccati_residual << ")";
  out.status = dare.converged && out.spectral_radius_after < r ? Status::Solved : Status::NumericalError;
  if (out.status != Status::Solved) os << ": not achieved (is (A / r, B) stabilizable?)";
  out.message = os.str();
  return out;
}

}  // namespace coevo::gain
