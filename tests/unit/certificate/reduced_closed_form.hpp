// Theorem th:decomposition (start.lmi2 + eq:lmi2_controller as derived from end.lmi2) in closed
// form, computed here from the instance with dense Eigen only (no library certificate, spectral or
// game-constant code), as the independent reference of the reduced design.
//
// Derivation (chi = 1; docs/certificates.md has the matrix). The u entry omega^2 r2 - lambda < 0
// and start.lmi2 r_j + t_j delta_j^2 > 0 give lambda c^2 omega^2 > k s2 with s_j = -t_j,
// k = (c omega^2 delta_2)^2, and r1 > delta_1^2 s1. The gamma block G = [1 - s1, 1; 1, 1 - s2] must
// be negative definite: u = s1 - 1 > 0, v = s2 - 1 > 0, uv > 1, and -1'G^{-1}1 = (u + v + 2) / (uv - 1).
// The Schur complement of G in the x entry then asks
//   rho^2 - alpha^2 > delta_1^2 (1 + u) + k (1 + v) + alpha^2 (u + v + 2) / (uv - 1)
// for some admissible (u, v). With w = uv - 1 the right side is minimal at w = alpha (u + 1) / sqrt(k),
// then at u = (alpha + sqrt(k)) / delta_1, where it equals (delta_1 + sqrt k)^2 + 2 alpha (delta_1 + sqrt k).
// So the reduced condition holds at (omega, rho) iff
//   alpha + delta_1 + delta_2 theta_hat omega^2 / eta(omega) < rho          (a small-gain bound),
// and omega_reduced(rho) is the largest omega in [0, 1] where it holds (0 when none does), found
// by bisection: theta_hat omega^2 / eta(omega) increases with omega (docs/certificates.md).
#pragma once
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

#include "coevo/dynamics/case_study.hpp"

namespace coevo::test {

struct ReducedClosedForm {
  double alpha = 0.0, delta1 = 0.0, delta2 = 0.0, theta_hat = 0.0;
  Vec q, r;
  Mat BtB;  // B_F^T B_F

  explicit ReducedClosedForm(const dynamics::MarketInstance& inst) {
    const Mat A = inst.A_F_dense(), B = inst.B_F_dense();
    const Index n = A.rows();
    alpha = inst.alpha;
    const Mat tauL = alpha * Mat::Identity(n, n) - A;  // A_F = alpha I - tau L_F
    Eigen::SelfAdjointEigenSolver<Mat> el(tauL, Eigen::EigenvaluesOnly);
    delta1 = el.eigenvalues().cwiseAbs().maxCoeff();  // sigma_max of the symmetric tau L_F
    const double normB = Eigen::JacobiSVD<Mat>(B).singularValues()(0);
    delta2 = std::sqrt(static_cast<double>(inst.N)) * normB;  // ||[B ... B]|| = sqrt(N) ||B||
    Eigen::SelfAdjointEigenSolver<Mat> ea(A, Eigen::EigenvaluesOnly);
    theta_hat = inst.q.norm() * ea.eigenvalues().cwiseAbs().maxCoeff() * normB;  // ||q|| ||A_F|| ||B_F||
    q = inst.q;
    r = inst.r;
    BtB = B.transpose() * B;
  }

  /// lambda_min of sym(dF/dy) = omega^2 sym(q 1') (x) B'B + diag(r) (x) I_m, assembled densely.
  [[nodiscard]] double eta(double omega) const {
    const Index N = q.size(), m = BtB.rows();
    Mat J = Mat::Zero(N * m, N * m);
    for (Index i = 0; i < N; ++i)
      for (Index j = 0; j < N; ++j) {
        J.block(i * m, j * m, m, m) = omega * omega * 0.5 * (q(i) + q(j)) * BtB;
        if (i == j) J.block(i * m, j * m, m, m) += r(i) * Mat::Identity(m, m);
      }
    Eigen::SelfAdjointEigenSolver<Mat> es(J, Eigen::EigenvaluesOnly);
    return es.eigenvalues()(0);
  }

  /// The gain of the u channel at omega: delta_2 theta_hat omega^2 / eta(omega).
  [[nodiscard]] double gain(double omega) const { return delta2 * theta_hat * omega * omega / eta(omega); }

  /// rho at which omega is the boundary: alpha + delta_1 + gain(omega).
  [[nodiscard]] double boundary_rho(double omega) const { return alpha + delta1 + gain(omega); }

  /// omega_reduced(rho): the largest omega in [0, 1] with boundary_rho(omega) < rho, 0 when none.
  [[nodiscard]] double largest_omega(double rho) const {
    if (!(rho > alpha + delta1)) return 0.0;
    if (boundary_rho(1.0) < rho) return 1.0;
    double lo = 0.0, hi = 1.0;  // boundary_rho(lo) < rho <= boundary_rho(hi)
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
      const double mid = 0.5 * (lo + hi);
      (boundary_rho(mid) < rho ? lo : hi) = mid;
    }
    return lo;
  }
};

}  // namespace coevo::test
