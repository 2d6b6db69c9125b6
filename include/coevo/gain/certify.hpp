// The certificate of Theorem th:stability / eq:LMI for one fixed gain K, in frequency form.
//
// eq:LMI at K with lambda = 1 (homogeneous) is, after the Schur complement and Y = rho^2 X, the
// discrete-time bounded-real LMI of (A / rho, B K / rho, (theta/eta) I) at level 1 (the derivation
// of docs/exact-design.md section 1 with omega Bbar replaced by B K and c omega by theta/eta).
// By the KYP lemma it is feasible iff rho > sr(A) and
//
//     (theta(K) / eta(K)) * h_K(rho) <= 1,    h_K(rho) = sup_{|z|=1} ||(rho z I - A)^{-1} B K||_2,
//
// with eta(K), theta(K) of the game at gain K (gain/model.hpp). certify_gain evaluates the ratio
// and builds the rigorous certificate with the exact designer (certificate::ExactDesigner on
// (A, B K, N = 1, theta(K), constant eta(K)): the Riccati X of eq:LMI_test at omega = 1 proven by
// kyp_check_lmi_test, or the rigorous frequency bound for symmetric A); `certified` means that
// certificate holds at omega = 1, i.e. at K itself (docs/gains.md section 1).
//
//   coevo::gain::GainModel g(pb);
//   auto c = coevo::gain::certify_gain(g, K, 0.9);     // c.certified, c.ratio, c.X
#pragma once
#include <limits>
#include <optional>
#include <string>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/gain/model.hpp"

namespace coevo::gain {

struct CertifySettings {
  ThetaMode theta = ThetaMode::Exact;
  certificate::ExactSettings exact;  ///< of the exact designer that builds the certificate
};

struct GainCertificate {
  bool certified = false;  ///< the rigorous certificate holds at K (Riccati/LMI or frequency bound)
  std::string message;
  double rho = 0.0;
  double eta = 0.0, theta = 0.0;  ///< of the game at K
  double h = std::numeric_limits<double>::quiet_NaN();        ///< h_K(rho) (estimate)
  double h_upper = std::numeric_limits<double>::quiet_NaN();  ///< rigorous bound (frequency backing)
  double ratio = std::numeric_limits<double>::infinity();     ///< theta h / eta (<= 1: feasible)
  certificate::Backing backing = certificate::Backing::None;
  Mat X;           ///< eq:LMI's X (Riccati backing), lambda = 1
  double c = 0.0;  ///< theta / eta as used in the LMI (theta floored at 1e-300)
  /// The exact designer ran on (A, B S) with S^2 >= K K' (m columns instead of p; n above
  /// ExactSettings::riccati_max_n and p > m only): ||G(z) B K|| <= ||G(z) B S|| for every z, so
  /// its certificate covers K (docs/gains.md section 1).
  bool compressed = false;
  double seconds = 0.0;
};

/// Throws coevo::invalid_input for a K of the wrong size or not finite, rho outside (0, 1].
/// eta(K) <= 0: not certified (the message says so), no exception.
[[nodiscard]] GainCertificate certify_gain(const GainModel& model, const Mat& K, double rho,
                                           const CertifySettings& settings = {});

/// The resolvent of a symmetric A at one rho, prepared once for every gain K (docs/gains.md
/// section 6): W_+- = (rho I -+ A)^{-1} B (n x m: the m columns of B, not the p of B K), their Gram
/// matrices G_+- = W' W and square roots R'R = G (m x m). Then
///     h_K(rho) = max_+- ||W_+- K||_2 = max_+- sqrt(lambda_max(R_+- K K' R_+-')),
/// m x m work per K after the set-up (the two-point formula, docs/exact-design.md section 2). For a
/// non-symmetric A nothing is prepared (h_K by the level-set iteration, dense, per K). An estimate,
/// like every h here: returned gains are certified by certify_gain.
class Resolvent {
 public:
  /// Throws coevo::invalid_input for rho outside (0, 1].
  Resolvent(const GainModel& model, double rho);
  /// rho I -+ A positive definite (symmetric A) or sr(A) < rho (estimate).
  [[nodiscard]] bool stable() const { return m_stable; }
  [[nodiscard]] double rho() const { return m_rho; }
  [[nodiscard]] bool prepared() const { return !m_W.empty(); }
  /// W_+ = (rho I - A)^{-1} B, W_- = (rho I + A)^{-1} B (symmetric A and stable only).
  [[nodiscard]] const std::vector<Mat>& W() const { return m_W; }
  /// R_+- (m x m) with R'R = W'W: ||W K|| = ||R K|| and, for the top singular pair (u_R, v) of
  /// R K, the pair of W K is (W R^+ u_R, v) with W' u = R' u_R (the cut of design_matrix).
  [[nodiscard]] const std::vector<Mat>& R() const { return m_R; }
  /// h_K(rho) for an m x p gain K (+inf when not stable).
  [[nodiscard]] double h(const Mat& K) const;
  /// h for M = B K given as K K' (m x m): max_+- sqrt(lambda_max(R KK' R')) (prepared only).
  [[nodiscard]] double h_from_KKt(const Mat& KKt) const;
  [[nodiscard]] double seconds() const { return m_seconds; }

 private:
  const GainModel* m_model;
  double m_rho;
  bool m_stable = true;
  std::vector<Mat> m_W, m_R;
  double m_seconds = 0.0;
};

/// h_K(rho) = sup_{|z|=1} ||(rho z I - A)^{-1} M||_2 for an n x k matrix M (B K): the two-point
/// formula for symmetric A (sparse Cholesky), the level-set iteration otherwise (dense A). +inf
/// when rho <= sr(A).
[[nodiscard]] double resolvent_gain(const GainModel& model, const Mat& M, double rho);

/// (rho I - s A)^{-1} M for a symmetric sparse A, s = +1 or -1: sparse LDLT for n <= direct_max_n
/// (nothing when a pivot is <= 0: rho I - s A is not positive definite, rho <= sr), else
/// Jacobi-preconditioned block CG (linalg::block_cg, one sparse product per iteration for all
/// columns) to 1e-13 relative after checking sr(A) < rho on the estimate `sr` (NaN: a Lanczos run
/// here; a random graph's LDLT fills in: n = 10^4 took minutes). An estimate, like every h here:
/// the returned gains are certified by certify_gain.
[[nodiscard]] std::optional<Mat> shifted_solve(const SpMat& A, double rho, double s, const Mat& M,
                                               Index direct_max_n = 3000,
                                               double sr = std::numeric_limits<double>::quiet_NaN());

}  // namespace coevo::gain
