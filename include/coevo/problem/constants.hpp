// The constants of Standing Assumption standing:strong_monotonicity for a Problem's quadratic
// game at gain omega (K_i = omega Kbar_i), computed exactly (F is affine):
//   dF/dy = omega^2 M + D,  M = [Kbar_i' B' Q_i B Kbar_j]_{ij},  D = blkdiag(R_i),
//   dF/dx = omega T,        T = col(Kbar_i' B' Q_i A),
//   eta(omega)   = lambda_min((dF/dy + dF/dy') / 2)   (strong monotonicity of F(., x)),
//   ell(omega)   = ||dF/dy||_2                         (Lipschitz constant of F(., x)),
//   theta(omega) = ||dF/dx||_2 = omega ||T||_2         (Lipschitz constant of F(y, .)),
//   theta_hat    = ||T||_2 (exact, per unit omega: theta(omega) = theta_hat omega), and the
//   paper's bound theta_hat_bound = ||col(Q_i A)|| max_i ||B Kbar_i|| >= theta_hat
//   (prop:controller-omega-BMI: ||col(Q_i) A|| ||B|| for Kbar_i = I_m; the market's value).
// With expression-defined f_i (problem::ExpressionCost, user-supplied mu_i, L_i) F is no longer
// affine and eta, ell are BOUNDS derived from the supplied values (exact() = false):
//   eta(omega) = lambda_min(sym(omega^2 M + D)), D = blkdiag(R_i, or mu_i I for an expression f_i),
//   ell(omega) = ||omega^2 M + D_track||_2 + max_i L_i, D_track = blkdiag(R_i, or 0),
// valid if the supplied mu_i, L_i are; problem/bounds.hpp checks them. theta, theta_hat stay exact
// (the f_i do not depend on x).
// M, D and the norms are computed once (p x p blocks from m x m products B' Q_i B: no n x n
// matrix for scalar or diagonal Q_i); each eta(omega) is one p x p symmetric eigenproblem.
//
//   coevo::problem::Constants c(pb);
//   double e = c.eta(0.5), l = c.ell(0.5), t = c.theta(0.5);
//   auto eta = c.eta_function();          // for certificate::LightTouchProblem::eta
#pragma once
#include <functional>

#include "coevo/core/types.hpp"
#include "coevo/problem/problem.hpp"

namespace coevo::problem {

class Constants {
 public:
  /// Validates the problem (throws coevo::invalid_input) and precomputes M, D, ||T||, the bound.
  explicit Constants(const Problem& problem);

  /// eta(omega) = lambda_min(sym(omega^2 M + D)). Throws invalid_input for omega not finite.
  [[nodiscard]] double eta(double omega) const;
  /// ell(omega) = ||omega^2 M + D||_2.
  [[nodiscard]] double ell(double omega) const;
  /// theta(omega) = omega theta_hat.
  [[nodiscard]] double theta(double omega) const;
  /// ||col(Kbar_i' B' Q_i A)||_2 (exact).
  [[nodiscard]] double theta_hat() const { return m_theta_hat; }
  /// ||col(Q_i A)||_2 max_i ||B Kbar_i||_2 (the paper's bound; the market's theta_hat).
  [[nodiscard]] double theta_hat_bound() const { return m_theta_hat_bound; }
  /// ||col(Q_i A)||_2 and max_i ||B Kbar_i||_2, the two factors of the bound.
  [[nodiscard]] double norm_QA() const { return m_norm_QA; }
  [[nodiscard]] double norm_BKbar() const { return m_norm_BK; }
  /// The p x p matrices M and D (dF/dy = omega^2 M + D for quadratic f_i; an expression f_i's
  /// block of D is mu_i I).
  [[nodiscard]] const Mat& M() const { return m_M; }
  [[nodiscard]] const Mat& D() const { return m_D; }
  /// eta as a function holding copies of M and D (does not refer to *this afterwards).
  [[nodiscard]] std::function<double(double)> eta_function() const;
  /// False when some f_i is an expression: eta, ell are then bounds from the supplied mu_i, L_i.
  [[nodiscard]] bool exact() const { return m_exact; }
  /// max_i L_i over the expression f_i (0 when none).
  [[nodiscard]] double supplied_lipschitz() const { return m_L_expr; }
  /// All three at omega, as gne::MonotonicityConstants (exact = exact()).
  [[nodiscard]] gne::MonotonicityConstants at(double omega) const;

 private:
  Mat m_M, m_D, m_D_track;
  double m_L_expr = 0.0;
  bool m_exact = true;
  double m_theta_hat = 0.0, m_theta_hat_bound = 0.0, m_norm_QA = 0.0, m_norm_BK = 0.0;
};

}  // namespace coevo::problem
