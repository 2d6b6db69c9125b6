// The game data every gain design needs, for a general gain K = [K_1 ... K_N] (m x p,
// eq:controller u = K y) on a problem::Problem with quadratic f_i. F is affine, so
//   dF/dy(K) = [K_i' P_i K_j]_{ij} + blkdiag(R_i),   P_i = B' Q_i B   (m x m),
//   dF/dx(K) = col(K_i' B' Q_i A)                    (p x n),
//   eta(K)   = lambda_min(sym dF/dy(K))   (Standing Assumption standing:strong_monotonicity (i)),
//   theta(K) = ||dF/dx(K)||_2             (its (ii)), exactly; or the paper's bound
//   theta_bar(K) = ||col(Q_i A)|| max_i ||B K_i|| (ThetaMode::PaperBound, as in eq:control_opt).
// With a pre-stabilizing H (Problem::H) everything uses A + B H. For K = omega Kbar these are
// problem::Constants' eta(omega), theta(omega) (tested).
//
//   coevo::gain::GainModel g(pb);
//   Mat K = g.per_agent_gain(omega);            // Kbar diag(omega_i I_{p_i})
//   double e = g.eta(K), t = g.theta(K, coevo::gain::ThetaMode::Exact);
#pragma once
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::gain {

/// Which theta the certificate uses.
enum class ThetaMode {
  Exact,      ///< theta(K) = ||col(K_i' B' Q_i A)||_2 (the smallest valid value)
  PaperBound  ///< ||col(Q_i A)||_2 max_i ||B K_i||_2 (paper, eq:control_opt / prop:controller-omega-BMI)
};
[[nodiscard]] std::string to_string(ThetaMode m);
/// "exact" or "paper_bound"; throws coevo::invalid_input otherwise.
[[nodiscard]] ThetaMode theta_mode_from_string(const std::string& s);

class GainModel {
 public:
  /// Validates the problem (coevo::invalid_input); refuses expression costs (eta is then only a
  /// bound, and the designs here need it exactly) and n above max_n (dense n x m, m x n blocks).
  explicit GainModel(const problem::Problem& pb, Index max_n = 200000);

  [[nodiscard]] Index n() const { return m_n; }
  [[nodiscard]] Index m() const { return m_m; }
  [[nodiscard]] Index N() const { return static_cast<Index>(m_off.size()) - 1; }
  [[nodiscard]] Index p() const { return m_off.back(); }
  [[nodiscard]] Index offset(Index i) const { return m_off[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Index size(Index i) const { return offset(i + 1) - offset(i); }

  /// The closed-loop A (A + B H when the problem has H), sparse, and B dense.
  [[nodiscard]] const SpMat& A() const { return m_A; }
  [[nodiscard]] const Mat& B() const { return m_B; }
  [[nodiscard]] bool symmetric_A() const { return m_symmetric; }
  /// The nominal gain Kbar = [Kbar_1 ... Kbar_N] (m x p).
  [[nodiscard]] const Mat& Kbar() const { return m_Kbar; }
  /// Kbar diag(omega_i I_{p_i}) (omega of size N).
  [[nodiscard]] Mat per_agent_gain(const Vec& omega) const;
  /// The problem (closed loop: A + B H, H cleared) with Kbar_i replaced by the blocks of K, so that
  /// problem::make_game(..., 1.0) is the game at gain K.
  [[nodiscard]] problem::Problem problem_at(const Mat& K) const;
  [[nodiscard]] const problem::Problem& problem() const { return m_pb; }

  /// dF/dy(K) (p x p) and dF/dx(K) (p x n).
  [[nodiscard]] Mat dFdy(const Mat& K) const;
  [[nodiscard]] Mat dFdx(const Mat& K) const;
  /// eta(K) = lambda_min(sym dF/dy(K)); *u (if given) its unit eigenvector.
  [[nodiscard]] double eta(const Mat& K, Vec* u = nullptr) const;
  /// theta(K); Exact: sqrt(lambda_max([K_i' (PA_i PA_j') K_j]_ij)), p x p work (the m x m blocks
  /// PA_i PA_j' are formed once), = ||dF/dx(K)||_2 without the p x n matrix.
  [[nodiscard]] double theta(const Mat& K, ThetaMode mode) const;
  /// dF/dx(K) dF/dx(K)' = [K_i' (PA_i PA_j') K_j]_ij (p x p).
  [[nodiscard]] Mat theta_gram(const Mat& K) const;
  /// PA_i PA_j' (m x m), formed once.
  [[nodiscard]] const Mat& PAPA(Index i, Index j) const { return m_PP[static_cast<std::size_t>(i * N() + j)]; }
  /// Estimate of sr(A) (closed loop), computed on first use and kept (Lanczos for a large
  /// symmetric A, eigenvalues otherwise): shared by every shifted solve of the designs.
  [[nodiscard]] double spectral_radius_estimate() const;

  [[nodiscard]] const Mat& P(Index i) const { return m_P[static_cast<std::size_t>(i)]; }    ///< B' Q_i B
  [[nodiscard]] const Mat& PA(Index i) const { return m_PA[static_cast<std::size_t>(i)]; }  ///< B' Q_i A (m x n)
  [[nodiscard]] const Mat& R() const { return m_R; }  ///< blkdiag(R_i)
  [[nodiscard]] double norm_QA() const { return m_norm_QA; }  ///< ||col(Q_i A)||_2

  void check_gain(const Mat& K, const char* where) const;

 private:
  problem::Problem m_pb;
  Index m_n = 0, m_m = 0;
  std::vector<Index> m_off;
  SpMat m_A;
  Mat m_B, m_Kbar, m_R;
  std::vector<Mat> m_P, m_PA, m_PP;
  mutable double m_sr = -1.0;  // < 0: not computed yet
  double m_norm_QA = 0.0;
  bool m_symmetric = false;
};

}  // namespace coevo::gain
