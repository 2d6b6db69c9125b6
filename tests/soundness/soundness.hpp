// Randomized soundness test of every certificate method (issue 8 part 4, docs/soundness.md).
//
// Every claimed certificate (omega, rho, variables) is checked two ways, both built here from the
// instance data and the returned variables, never through the library's own verify functions:
//
//  (1) the matrix inequality of the theorem the method claims (eq:LMI, eq:LMI_test, start.lmi /
//      end.lmi, start.lmi2 / end.lmi2 and their lift to start.lmi / end.lmi), assembled with plain
//      Eigen, with the game constants theta_hat and eta(omega) recomputed here by dense SVD /
//      eigenvalues of the explicit Jacobian; extreme eigenvalues by SelfAdjointEigenSolver;
//  (2) a simulation of Algorithm alg:two_layer (y_k = GNE(x_k) by a solver to tight tolerance,
//      x_{k+1} = A x_k + B K y_k computed here) from several initial states, requiring
//          ||x_k - x*|| <= sqrt(cond(X)) rho^k ||x_0 - x*|| + tol_k      for every k,
//      and, sharper, the Lyapunov decrease the proof actually establishes,
//          ||x_{k+1} - x*||_X <= rho ||x_k - x*||_X + tol'              for every k.
//
// Which variable the bound is for (the proof of th:stability in the appendix, written out):
// eq:MI / eq:LMI is a matrix inequality in the stacked vector (e, v) = (x - x*, y*(x) - y*(x*)) —
// the state error and the *decision* error, not the input. Multiplying it by (e, v) on both sides,
// with x+ - x* = A e + B K v (x* = A x* + B K y*(x*) is the fixed point):
//     (x+ - x*)' X (x+ - x*) - rho^2 e' X e + lambda ((theta/eta)^2 ||e||^2 - ||v||^2) <= 0.
// Lemma lemma:properties(ii) (eq:IQC) gives ||v|| <= (theta/eta) ||e||, and lambda >= 0, so the
// bracket is >= 0 and V(x) = (x - x*)' X (x - x*) satisfies V(x_{k+1}) <= rho^2 V(x_k), hence
// V(x_k) <= rho^{2k} V(x_0). With lambda_min(X) ||e||^2 <= V <= lambda_max(X) ||e||^2:
//     ||x_k - x*|| <= sqrt(lambda_max / lambda_min) rho^k ||x_0 - x*|| = sqrt(cond X) rho^k ||x_0 - x*||.
// So the bound is for the state x alone (the decisions follow through eq:IQC:
// ||y_k - y*|| <= (theta/eta) ||x_k - x*||). The same holds for th:CL_S_proc (X of end.lmi) and
// th:decomposition (X = chi I, cond = 1: the bound is rho^k itself). In the light-touch case
// (K_i = omega I, eq:LMI_test) the IQC constant is (theta_hat omega / eta(omega))^2 and v is the
// decision error y - y* in R^{N m}.
//
// Tolerance of the simulation (why the bound may be exceeded by rounding only): each computed
// y_k has natural residual r_k <= eps_gne, so ||y_k - y*(x_k)|| <= (1 + ell)/eta r_k =: eps_y (the
// error bound of an eta-strongly monotone, ell-Lipschitz VI). The computed step is then the exact
// step plus g = ||B K|| eps_y (+ the rounding of the product), and in the X-norm
//     ||x_{k+1} - x*||_X <= rho ||x_k - x*||_X + sqrt(lambda_max) g,
// so ||x_k - x*|| <= sqrt(cond) (rho^k ||x_0 - x*|| + g / (1 - rho)). The reference x̂* is the end of
// a long run with last step s: ||x̂* - x*|| <= delta = sqrt(cond) (s + g) / (1 - rho) (contraction
// in the X-norm). Replacing x* by x̂* costs delta on both sides. All of this is computed per run.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "coevo/core/types.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/quadratic_game.hpp"

namespace coevo::soundness {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// ---- plain Eigen linear algebra -------------------------------------------------------------

inline Mat sym(const Mat& M) { return 0.5 * (M + M.transpose()); }

inline double lambda_max(const Mat& M) {
  Eigen::SelfAdjointEigenSolver<Mat> es(sym(M), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(es.eigenvalues().size() - 1);
}
inline double lambda_min(const Mat& M) {
  Eigen::SelfAdjointEigenSolver<Mat> es(sym(M), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}
inline double norm2(const Mat& M) {
  if (M.size() == 0) return 0.0;
  Eigen::JacobiSVD<Mat> svd(M);
  return svd.singularValues()(0);
}
inline double spectral_radius(const Mat& A) { return A.eigenvalues().cwiseAbs().maxCoeff(); }
/// A symmetric matrix holds "M < 0" beyond rounding when lambda_max(M) < -tol, tol = c n eps ||M||.
inline double rounding_allowance(const Mat& M) {
  return 64.0 * static_cast<double>(M.rows()) * kEps * std::max(1.0, M.cwiseAbs().maxCoeff());
}

/// Bbar = [B ... B] (N copies): the light-touch input matrix (y firm-major, u = omega sum_i y_i).
inline Mat bbar(const Mat& B, Index N) {
  Mat Bb(B.rows(), B.cols() * N);
  for (Index i = 0; i < N; ++i) Bb.middleCols(i * B.cols(), B.cols()) = B;
  return Bb;
}

// ---- game constants, recomputed from the raw data -------------------------------------------

/// The Jacobian dF/dy of the quadratic game J_i = 1/2 ||A x + B K y - xbar_i||^2_{q_i I} + 1/2
/// y_i' R_i y_i: block (i, j) = q_i K_i' B' B K_j + delta_ij R_i (paper sec:synthesis_analysis).
inline Mat game_jacobian(const Mat& B, const std::vector<Mat>& K, const Vec& q, const std::vector<Mat>& R) {
  const Index N = static_cast<Index>(K.size());
  std::vector<Index> off(static_cast<std::size_t>(N) + 1, 0);
  for (Index i = 0; i < N; ++i) off[static_cast<std::size_t>(i) + 1] = off[static_cast<std::size_t>(i)] + K[static_cast<std::size_t>(i)].cols();
  const Index p = off.back();
  Mat J = Mat::Zero(p, p);
  for (Index i = 0; i < N; ++i)
    for (Index j = 0; j < N; ++j) {
      const auto& Ki = K[static_cast<std::size_t>(i)];
      const auto& Kj = K[static_cast<std::size_t>(j)];
      J.block(off[static_cast<std::size_t>(i)], off[static_cast<std::size_t>(j)], Ki.cols(), Kj.cols()) =
          q(i) * Ki.transpose() * B.transpose() * B * Kj;
    }
  for (Index i = 0; i < N; ++i)
    J.block(off[static_cast<std::size_t>(i)], off[static_cast<std::size_t>(i)], R[static_cast<std::size_t>(i)].rows(),
            R[static_cast<std::size_t>(i)].cols()) += R[static_cast<std::size_t>(i)];
  return J;
}

/// dF/dx = col(q_i K_i' B' A) and theta = its spectral norm (standing:strong_monotonicity (ii)).
inline double game_theta(const Mat& A, const Mat& B, const std::vector<Mat>& K, const Vec& q) {
  Index p = 0;
  for (const auto& k : K) p += k.cols();
  Mat G(p, A.cols());
  Index off = 0;
  for (std::size_t i = 0; i < K.size(); ++i) {
    G.middleRows(off, K[i].cols()) = q(static_cast<Index>(i)) * K[i].transpose() * B.transpose() * A;
    off += K[i].cols();
  }
  return norm2(G);
}

/// The light-touch data of a game with Q_i = q_i I, R_i given, K_i = omega I_m.
struct LightTouchData {
  Mat A, B;
  Index N = 1;
  Vec q;
  std::vector<Mat> R;
  /// theta_hat = ||q|| ||A|| ||B|| (prop:controller-omega-BMI), by dense SVD.
  [[nodiscard]] double theta_hat() const { return q.norm() * norm2(A) * norm2(B); }
  [[nodiscard]] std::vector<Mat> gains(double omega) const {
    return std::vector<Mat>(static_cast<std::size_t>(N), omega * Mat::Identity(B.cols(), B.cols()));
  }
  [[nodiscard]] Mat jacobian(double omega) const { return game_jacobian(B, gains(omega), q, R); }
  /// eta(omega) = lambda_min(sym dF/dy) of the explicit p x p Jacobian.
  [[nodiscard]] double eta(double omega) const { return lambda_min(jacobian(omega)); }
  [[nodiscard]] double ell(double omega) const { return norm2(jacobian(omega)); }
  [[nodiscard]] Mat BK(double omega) const { return omega * bbar(B, N); }
};

inline LightTouchData light_touch_data(const dynamics::MarketInstance& inst) {
  LightTouchData d;
  d.A = Mat(inst.A_F);
  d.B = Mat(inst.B_F);
  d.N = inst.N;
  d.q = inst.q;
  for (Index i = 0; i < inst.N; ++i) d.R.push_back(inst.r(i) * Mat::Identity(inst.m, inst.m));
  return d;
}

// ---- check (1): the matrix inequalities, assembled here --------------------------------------

/// The outcome of one independent matrix-inequality check.
struct LmiCheck {
  bool holds = false;
  double margin = 0.0;      ///< min over the blocks of (scaled margin - its rounding allowance); holds iff > 0
  double raw_margin = 0.0;  ///< min over the blocks of the unscaled margins (-lambda_max of "<0", lambda_min of ">0")
  std::string detail;
};

/// gamma_k = k eps / (1 - k eps) (Higham): the relative error bound of a length-k inner product.
inline double gamma_k(double k) { return k * kEps / (1.0 - k * kEps); }
/// The longest inner product in F' M F with these sparsity patterns (nonzeros per row of M plus
/// per column of F): the k of gamma_k for |fl(F' M F) - F' M F| <= gamma_k |F|' |M| |F|.
inline double product_length(const Mat& F, const Mat& M) {
  Index kf = 0, km = 0;
  for (Index j = 0; j < F.cols(); ++j) kf = std::max<Index>(kf, (F.col(j).array() != 0.0).count());
  for (Index i = 0; i < M.rows(); ++i) km = std::max<Index>(km, (M.row(i).array() != 0.0).count());
  return static_cast<double>(kf + km + 2);
}

/// One definiteness block: M < 0 (negative) or M > 0, decided beyond rounding. The symmetric
/// diagonal congruence S = D M D, D = diag(|M_ii|)^(-1/2) (Sylvester's law of inertia: same
/// inertia as M), puts badly scaled certificates (X with a wide spectrum) on an O(1) scale. E
/// bounds |fl(M) - M| entrywise (from the magnitudes of the terms that form M, and the accuracy
/// of the game constants); the allowance is ||D E D||_F plus the eigensolver's backward error
/// 64 n eps ||S||_F.
/// Two sufficient tests, and the block holds when either does: the scaled one, and the unscaled
/// lambda_max(M) < -(||E||_F + 64 n eps ||M||_F) (better when a diagonal entry of M is small
/// through cancellation, which the scaling would amplify). `excess` > 0 means it holds.
struct Block {
  double margin = 0.0, allowance = 0.0, raw = 0.0, raw_allowance = 0.0;
  bool llt_proof = false;  ///< third test: Cholesky of the scaled matrix minus the error shifts
  [[nodiscard]] double excess() const {
    const double e = std::max(margin - allowance, raw_allowance >= 0.0 ? (raw - raw_allowance) : -1.0);
    return (e <= 0.0 && llt_proof) ? std::numeric_limits<double>::min() : e;
  }
};

/// T > 0 proven by Cholesky: with unit diagonal (Jacobi scaling), a successful floating-point LLT
/// of T - delta I, delta = (d + 1) gamma_{d+1} (Demmel's backward error bound for Cholesky,
/// ||Delta|| <= gamma_{d+1} ||L||^2 <= gamma_{d+1} trace), implies T - delta I + Delta = L L' with
/// ||Delta|| < delta, hence T > 0.
inline bool llt_proves_positive(Mat T) {
  const Index d = T.rows();
  Vec s(d);
  for (Index i = 0; i < d; ++i) {
    if (!(T(i, i) > 0.0)) return false;
    s(i) = 1.0 / std::sqrt(T(i, i));
  }
  T = s.asDiagonal() * T * s.asDiagonal();
  const double dd = static_cast<double>(d) + 1.0;
  // (the scaling's own rounding: 3 eps per entry of |T|, bounded by its row sums)
  const double delta = dd * gamma_k(dd) + 3.0 * kEps * T.cwiseAbs().rowwise().sum().maxCoeff();
  T.diagonal().array() -= delta;
  Eigen::LLT<Mat> llt(T);
  return llt.info() == Eigen::Success;
}
inline Block definite(const Mat& M, const Mat& E, bool negative) {
  const Index n = M.rows();
  Vec d(n);
  for (Index i = 0; i < n; ++i) d(i) = std::abs(M(i, i)) > 0.0 ? 1.0 / std::sqrt(std::abs(M(i, i))) : 1.0;
  const Mat S = d.asDiagonal() * sym(M) * d.asDiagonal();
  const Mat Es = d.asDiagonal() * E.cwiseAbs() * d.asDiagonal();
  Block b;
  b.margin = negative ? -lambda_max(S) : lambda_min(S);
  b.allowance = Es.norm() + 64.0 * static_cast<double>(n) * kEps * S.norm();
  b.raw = negative ? -lambda_max(M) : lambda_min(M);
  b.raw_allowance = E.cwiseAbs().norm() + 64.0 * static_cast<double>(n) * kEps * M.norm();
  // Cholesky proof: (-S or S) minus diag(row sums of D E D) (any symmetric F with |F| <= Es has
  // F <= diag(Es 1), diagonal dominance), then llt_proves_positive.
  Mat T = negative ? Mat(-S) : S;
  T.diagonal() -= Es.rowwise().sum();
  b.llt_proof = M.allFinite() && llt_proves_positive(T);
  if (!M.allFinite()) b.margin = b.raw = -1.0;
  return b;
}

inline LmiCheck finish(const std::vector<Block>& blocks, std::string detail) {
  LmiCheck c;
  c.margin = std::numeric_limits<double>::infinity();
  c.raw_margin = std::numeric_limits<double>::infinity();
  std::ostringstream os;
  os << detail << " [scaled margin/allowance:";
  for (const auto& b : blocks) {
    c.margin = std::min(c.margin, b.excess());
    c.raw_margin = std::min(c.raw_margin, b.raw);
    os << " " << b.margin << "/" << b.allowance << " (unscaled " << b.raw << "/" << b.raw_allowance
       << (b.llt_proof ? ", LLT proof" : "") << ")";
  }
  os << "]";
  c.holds = std::isfinite(c.margin) && c.margin > 0.0;
  c.detail = os.str();
  return c;
}
inline LmiCheck bad(const std::string& why) {
  LmiCheck c;
  c.margin = c.raw_margin = -1.0;
  c.detail = why;
  return c;
}

/// Relative accuracy of theta_hat = ||q|| ||A|| ||B|| (three SVDs) and of eta = lambda_min(sym J).
inline double theta_rel_error(Index n, Index m) { return gamma_k(8.0 * static_cast<double>(n + m)); }
inline double eta_rel_error(const Mat& J, double eta) {
  return gamma_k(8.0 * static_cast<double>(J.rows())) * norm2(J) / std::abs(eta);
}

/// paper eq:LMI_test, as printed: blocks (n, N m, n), c = theta_hat / eta(omega). With
/// magnitudes = true, the same matrix from |A|, |B|, |X| with every term added in absolute value.
inline Mat lmi_test_matrix(const Mat& A, const Mat& B, Index N, const Mat& X, double lambda, double c,
                           double omega, double rho, bool magnitudes = false) {
  const Index n = A.rows();
  const Mat Aa = magnitudes ? Mat(A.cwiseAbs()) : A, Xa = magnitudes ? Mat(X.cwiseAbs()) : X;
  const Mat Bb = magnitudes ? Mat(bbar(B, N).cwiseAbs()) : bbar(B, N);
  const double sgn = magnitudes ? 1.0 : -1.0;
  const Index nu = Bb.cols();
  Mat M = Mat::Zero(2 * n + nu, 2 * n + nu);
  M.topLeftCorner(n, n) = sgn * rho * rho * Xa + lambda * c * c * omega * omega * Mat::Identity(n, n);
  M.block(n, n, nu, nu) = sgn * lambda * Mat::Identity(nu, nu);
  M.block(0, n + nu, n, n) = Aa.transpose() * Xa;
  M.block(n + nu, 0, n, n) = Xa * Aa;
  M.block(n, n + nu, nu, n) = omega * Bb.transpose() * Xa;
  M.block(n + nu, n, n, nu) = omega * Xa * Bb;
  M.bottomRightCorner(n, n) = sgn * Xa;
  return M;
}

inline LmiCheck check_lmi_test(const LightTouchData& d, double omega, double rho, const Mat& X, double lambda) {
  if (X.rows() != d.A.rows() || !X.allFinite() || !(lambda >= 0.0)) return bad("bad variables");
  const Index n = d.A.rows();
  const double eta = d.eta(omega);
  const double c = d.theta_hat() / eta;
  const double dc = theta_rel_error(n, d.B.cols()) + eta_rel_error(d.jacobian(omega), eta);
  const Mat M = lmi_test_matrix(d.A, d.B, d.N, X, lambda, c, omega, rho);
  Mat E = gamma_k(static_cast<double>(n) + 4.0) * lmi_test_matrix(d.A, d.B, d.N, X, lambda, c, omega, rho, true);
  E.topLeftCorner(n, n).diagonal().array() += 2.0 * dc * lambda * c * c * omega * omega;
  std::ostringstream os;
  os << "eq:LMI_test lambda_max = " << lambda_max(M) << ", lambda_min(X) = " << lambda_min(X);
  return finish({definite(M, E, true), definite(X, Mat::Zero(n, n), false)}, os.str());
}

/// paper eq:LMI (th:stability) for a general gain: blocks (n, p). `toe_rel_error`: the relative
/// accuracy of theta/eta.
inline LmiCheck check_lmi_stability(const Mat& A, const Mat& BK, double theta_over_eta, double toe_rel_error,
                                    double rho, const Mat& X, double lambda) {
  const Index n = A.rows(), p = BK.cols();
  if (X.rows() != n || !X.allFinite() || !(lambda >= 0.0)) return bad("bad variables");
  auto build = [&](bool mag) {
    const Mat Aa = mag ? Mat(A.cwiseAbs()) : A, Xa = mag ? Mat(X.cwiseAbs()) : X, Ba = mag ? Mat(BK.cwiseAbs()) : BK;
    const double sg = mag ? 1.0 : -1.0;
    Mat M(n + p, n + p);
    M.topLeftCorner(n, n) = Aa.transpose() * Xa * Aa + sg * rho * rho * Xa +
                            lambda * theta_over_eta * theta_over_eta * Mat::Identity(n, n);
    M.topRightCorner(n, p) = Aa.transpose() * Xa * Ba;
    M.bottomLeftCorner(p, n) = Ba.transpose() * Xa * Aa;
    M.bottomRightCorner(p, p) = Ba.transpose() * Xa * Ba + sg * lambda * Mat::Identity(p, p);
    return M;
  };
  const Mat M = build(false);
  Mat E = gamma_k(2.0 * static_cast<double>(n) + 4.0) * build(true);
  E.topLeftCorner(n, n).diagonal().array() += 2.0 * toe_rel_error * lambda * theta_over_eta * theta_over_eta;
  std::ostringstream os;
  os << "eq:LMI lambda_max = " << lambda_max(M) << ", lambda_min(X) = " << lambda_min(X);
  return finish({definite(M, E, true), definite(X, Mat::Zero(n, n), false)}, os.str());
}

/// The network data of th:CL_S_proc: A_F = alpha I - tau L_F, Delta = blkdiag(-tau L_F, Bbar_F).
struct NetworkData {
  LightTouchData lt;
  double alpha = 0.0;
  [[nodiscard]] Index n() const { return lt.A.rows(); }
  [[nodiscard]] Mat tau_L() const { return alpha * Mat::Identity(n(), n()) - lt.A; }
  [[nodiscard]] Mat Delta() const {
    const Index n0 = n(), nu = lt.B.cols() * lt.N;
    Mat D = Mat::Zero(2 * n0, n0 + nu);
    D.topLeftCorner(n0, n0) = -tau_L();
    D.bottomRightCorner(n0, nu) = bbar(lt.B, lt.N);
    return D;
  }
  /// delta_max,1 = sigma_max(tau L_F), delta_max,2 = sigma_max(Bbar_F) (th:decomposition), by SVD.
  [[nodiscard]] double delta1() const { return norm2(tau_L()); }
  [[nodiscard]] double delta2() const { return norm2(bbar(lt.B, lt.N)); }
};

/// start.lmi and end.lmi (th:CL_S_proc) with the light-touch omega (D -> omega D, IQC constant
/// (theta_hat omega / eta)^2) at (X, P = [R S; S' T], lambda). Variables of end.lmi: (x, gamma, y).
inline LmiCheck check_s_procedure(const NetworkData& net, double omega, double rho, const Mat& X, const Mat& P,
                                  double lambda) {
  const Index n = net.n(), nu = net.lt.B.cols() * net.lt.N, np = n + nu, ng = 2 * n;
  if (X.rows() != n || P.rows() != np + ng || !X.allFinite() || !P.allFinite() || !(lambda >= 0.0))
    return bad("bad variables");
  // start.lmi: (*)' P [I; Delta] > 0
  Mat H(np + ng, np);
  H.topRows(np) = Mat::Identity(np, np);
  H.bottomRows(ng) = net.Delta();
  const Mat S1 = H.transpose() * sym(P) * H;
  const Mat E1 = gamma_k(product_length(H, P)) * (H.cwiseAbs().transpose() * P.cwiseAbs() * H.cwiseAbs());
  // end.lmi: outer factor over (x, gamma, y) with rows (x+ ; rho x ; zeta ; gamma).
  const Index nv = n + ng + nu;
  Mat F = Mat::Zero(2 * n + np + ng, nv);
  F.block(0, 0, n, n) = net.alpha * Mat::Identity(n, n);        // x+ = alpha x + [I I] gamma
  F.block(0, n, n, n) = Mat::Identity(n, n);
  F.block(0, 2 * n, n, n) = Mat::Identity(n, n);
  F.block(n, 0, n, n) = rho * Mat::Identity(n, n);              // rho x
  F.block(2 * n, 0, n, n) = Mat::Identity(n, n);                // zeta = (x, omega y)
  F.block(3 * n, ng + n, nu, nu) = omega * Mat::Identity(nu, nu);
  F.block(2 * n + np, n, ng, ng) = Mat::Identity(ng, ng);       // gamma
  Mat Mid = Mat::Zero(F.rows(), F.rows());
  Mid.block(0, 0, n, n) = X;
  Mid.block(n, n, n, n) = -X;
  Mid.bottomRightCorner(np + ng, np + ng) = sym(P);
  Mat M2 = F.transpose() * Mid * F;
  const double eta = net.lt.eta(omega);
  const double c = net.lt.theta_hat() / eta;
  const double dc = theta_rel_error(n, net.lt.B.cols()) + eta_rel_error(net.lt.jacobian(omega), eta);
  M2.topLeftCorner(n, n) += lambda * c * c * omega * omega * Mat::Identity(n, n);
  M2.bottomRightCorner(nu, nu) -= lambda * Mat::Identity(nu, nu);
  Mat E2 = gamma_k(product_length(F, Mid)) * (F.cwiseAbs().transpose() * Mid.cwiseAbs() * F.cwiseAbs());
  E2.topLeftCorner(n, n).diagonal().array() += (2.0 * dc + gamma_k(4)) * lambda * c * c * omega * omega;
  E2.bottomRightCorner(nu, nu).diagonal().array() += gamma_k(2) * lambda;
  std::ostringstream os;
  os << "start.lmi lambda_min = " << lambda_min(S1) << ", end.lmi lambda_max = " << lambda_max(M2)
     << ", lambda_min(X) = " << lambda_min(X);
  // start.lmi is strict (> 0); end.lmi is printed non-strict: we require it strictly as well, as
  // every method claims (a margin beyond rounding).
  return finish({definite(S1, E1, false), definite(M2, E2, true), definite(X, Mat::Zero(n, n), false)}, os.str());
}

/// The reduced scalars of th:decomposition.
struct ReducedVars {
  double chi = 0, lambda = 0, r1 = 0, r2 = 0, t1 = 0, t2 = 0;
};

/// end.lmi2 with omega D, as the (*)' M1 M2 product printed in the theorem, variables
/// (x, gamma_1, gamma_2, y) (docs/certificates.md derives the closed form; here it is recomputed
/// from the outer factor). magnitudes: |F|' |W| |F| (+ the lambda terms in absolute value).
inline Mat end_lmi2_matrix(double alpha, double c, double omega, double rho, const ReducedVars& v,
                           bool magnitudes = false) {
  Mat F = Mat::Zero(6, 4);
  F.row(0) << alpha, 1, 1, 0;   // x+
  F.row(1) << rho, 0, 0, 0;     // rho x
  F.row(2) << 1, 0, 0, 0;       // zeta_1 = x
  F.row(3) << 0, 0, 0, omega;   // zeta_2 = omega y
  F.row(4) << 0, 1, 0, 0;       // gamma_1
  F.row(5) << 0, 0, 1, 0;       // gamma_2
  Vec w(6);
  w << v.chi, -v.chi, v.r1, v.r2, v.t1, v.t2;
  if (magnitudes) {
    F = F.cwiseAbs();
    w = w.cwiseAbs();
  }
  Mat M = F.transpose() * w.asDiagonal() * F;
  M(0, 0) += v.lambda * c * c * omega * omega;
  M(3, 3) += (magnitudes ? 1.0 : -1.0) * v.lambda;
  return M;
}

/// start.lmi2 + end.lmi2 (deltas by SVD here) and, for n <= lift_max_n, the lift to start.lmi /
/// end.lmi at full size with the actual Delta (X = chi I, R = diag(r1 I, r2 I), T = diag(t1, t2) (x) I).
inline LmiCheck check_reduced(const NetworkData& net, double omega, double rho, const ReducedVars& v,
                              Index lift_max_n = 60) {
  const Index n = net.n();
  const double d1 = net.delta1(), d2 = net.delta2();
  const double eta = net.lt.eta(omega);
  const double c = net.lt.theta_hat() / eta;
  const double dc = theta_rel_error(n, net.lt.B.cols()) + eta_rel_error(net.lt.jacobian(omega), eta);
  const Mat M4 = end_lmi2_matrix(net.alpha, c, omega, rho, v);
  Mat E4 = gamma_k(8) * end_lmi2_matrix(net.alpha, c, omega, rho, v, true);
  E4(0, 0) += 2.0 * dc * v.lambda * c * c * omega * omega;
  const double dd = gamma_k(8.0 * static_cast<double>(n));  // relative accuracy of the SVD's delta^2
  auto scalar = [](double value, double err) { return Block{value, err, value, err}; };
  const double s1 = v.r1 + v.t1 * d1 * d1, s2 = v.r2 + v.t2 * d2 * d2;
  std::vector<Block> blocks{scalar(v.chi, 0.0), scalar(v.r1, 0.0), scalar(v.r2, 0.0),
                            scalar(s1, gamma_k(3) * std::abs(s1) + (gamma_k(3) + 2.0 * dd) * std::abs(v.t1) * d1 * d1),
                            scalar(s2, gamma_k(3) * std::abs(s2) + (gamma_k(3) + 2.0 * dd) * std::abs(v.t2) * d2 * d2),
                            definite(M4, E4, true)};
  std::ostringstream os;
  os << "start.lmi2 (" << v.r1 << ", " << v.r2 << ", " << s1 << ", " << s2 << "), end.lmi2 lambda_max = "
     << lambda_max(M4);
  LmiCheck out = finish(blocks, os.str());
  if (n <= lift_max_n) {
    const Index nu = net.lt.B.cols() * net.lt.N;
    Mat P = Mat::Zero(2 * n + nu + n, 2 * n + nu + n);
    P.diagonal().segment(0, n).setConstant(v.r1);
    P.diagonal().segment(n, nu).setConstant(v.r2);
    P.diagonal().segment(n + nu, n).setConstant(v.t1);
    P.diagonal().segment(2 * n + nu, n).setConstant(v.t2);
    const LmiCheck lifted = check_s_procedure(net, omega, rho, v.chi * Mat::Identity(n, n), P, v.lambda);
    out.detail += "; lifted to start.lmi/end.lmi: " + lifted.detail;
    out.margin = std::min(out.margin, lifted.margin);
    out.raw_margin = std::min(out.raw_margin, lifted.raw_margin);
    out.holds = out.holds && lifted.holds;
  }
  return out;
}

/// Exact method, backing FrequencyBound (no X is returned): check the frequency-domain condition it
/// rests on, rho > spectral radius(A) and theta_hat omega^2 h(rho) < eta(omega), with
/// h(rho) = sqrt(N) max(||(rho I - A)^{-1} B||, ||(rho I + A)^{-1} B||) for symmetric A
/// (docs/exact-design.md section 2), h computed here from a dense eigendecomposition of A. The
/// allowance is the accuracy of theta_hat, eta and h in double precision.
struct FrequencyGap {
  double sr = 0.0;       ///< spectral radius of A
  double h = 0.0;        ///< h(rho)
  double lhs = 0.0;      ///< theta_hat omega^2 h(rho)
  double eta = 0.0;      ///< eta(omega)
  double lam_err = 0.0;  ///< accuracy of the eigenvalues of A
  double rel_err = 0.0;  ///< relative accuracy of lhs / eta
  [[nodiscard]] double relative_gap() const { return (eta - lhs) / eta; }
};
inline FrequencyGap frequency_gap(const LightTouchData& d, double omega, double rho) {
  const Index n = d.A.rows();
  Eigen::SelfAdjointEigenSolver<Mat> es(sym(d.A));
  const Vec lam = es.eigenvalues();
  FrequencyGap g;
  g.sr = lam.cwiseAbs().maxCoeff();
  const Mat Bt = es.eigenvectors().transpose() * d.B;  // B in the eigenbasis
  for (double s : {-1.0, 1.0}) {
    // (rho I - s A)^{-1} B = V diag(1 / (rho - s lambda_i)) V' B
    const Vec w = (rho - s * lam.array()).inverse().matrix();
    g.h = std::max(g.h, norm2(w.asDiagonal() * Bt));
  }
  g.h *= std::sqrt(static_cast<double>(d.N));
  g.eta = d.eta(omega);
  g.lhs = d.theta_hat() * omega * omega * g.h;
  g.lam_err = gamma_k(8.0 * static_cast<double>(n)) * norm2(d.A);
  const double dh = g.lam_err / std::max(rho - g.sr, 1e-300) + gamma_k(8.0 * static_cast<double>(n));
  g.rel_err = theta_rel_error(n, d.B.cols()) + eta_rel_error(d.jacobian(omega), g.eta) + dh;
  return g;
}

inline LmiCheck check_frequency_condition(const LightTouchData& d, double omega, double rho) {
  const FrequencyGap g = frequency_gap(d, omega, rho);
  std::ostringstream os;
  os << std::setprecision(17) << "frequency: sr = " << g.sr << " < rho = " << rho << ", theta_hat w^2 h = " << g.lhs
     << " < eta = " << g.eta;
  return finish({Block{rho - g.sr, g.lam_err, rho - g.sr, g.lam_err},
                 Block{g.relative_gap(), 2.0 * g.rel_err, g.eta - g.lhs, 2.0 * g.rel_err * g.eta}},
                os.str());
}

// ---- check (2): simulation of Algorithm alg:two_layer ----------------------------------------

/// One claim to test by simulation: the game is fixed by omega (the caller), the bound by (X, rho).
struct SimClaim {
  std::string method;
  double rho = 0.0;
  Mat X;
};

struct SimStats {
  int runs = 0;              ///< (claim, initial state) pairs checked
  int bound_violations = 0;  ///< ||x_k - x*|| > sqrt(cond X) rho^k ||x_0 - x*|| + tol
  int lyapunov_violations = 0;  ///< ||x_{k+1} - x*||_X > rho ||x_k - x*||_X + tol
  int no_convergence = 0;       ///< the reference run did not reach a fixed point
  int gne_failures = 0;         ///< a GNE solve was not usable (reported, never counted as pass)
  int rate_free = 0;            ///< claims at rho = 1 (no rate): matrix inequality only
  int claims_simulated = 0;     ///< distinct claims checked on every trajectory of their omega
  double worst_bound_ratio = 0.0;  ///< max_k ||x_k - x*|| / bound (<= 1 expected)
  double worst_lyapunov_ratio = 0.0;
  std::vector<std::string> messages;
};

/// The closed loop x+ = A x + BK y*(x) for a quadratic game; `eta`, `ell` are the game's
/// (recomputed) constants for the GNE error bound.
struct ClosedLoop {
  const gne::QuadraticGame* game = nullptr;
  Mat A, BK;
  double eta = 1.0, ell = 1.0;
};

/// Simulates the closed loop from `inits` initial states (random directions and, per claim, the
/// extreme eigenvectors of X) and checks every claim on every trajectory.
inline SimStats simulate_rated(const ClosedLoop& cl, const std::vector<SimClaim>& claims, int random_inits,
                               double init_scale, std::mt19937_64& rng, double gne_eps, SimStats st);
inline SimStats simulate_claims(const ClosedLoop& cl, const std::vector<SimClaim>& claims, int random_inits,
                                double init_scale, std::mt19937_64& rng, double gne_eps = 1e-12) {
  SimStats st;
  // A certificate at rho = 1 (Algorithm alg:bisection's grid ends there) claims V non-increasing
  // only, no rate, and th:stability needs rho < 1: such claims are checked by (1) alone.
  std::vector<SimClaim> rated;
  for (const auto& c : claims) {
    if (c.rho < 1.0) rated.push_back(c);
    else ++st.rate_free;
  }
  if (rated.empty()) return st;
  return simulate_rated(cl, rated, random_inits, init_scale, rng, gne_eps, st);
}

inline SimStats simulate_rated(const ClosedLoop& cl, const std::vector<SimClaim>& claims, int random_inits,
                               double init_scale, std::mt19937_64& rng, double gne_eps, SimStats st) {
  const Index n = cl.A.rows();
  st.claims_simulated += static_cast<int>(claims.size());
  gne::Settings gs;
  gs.eps_abs = gne_eps;
  gs.eps_rel = gne_eps;
  gs.max_iter = 200000;
  gne::SolodovTseng<gne::QuadraticGame> solver(gs);
  const double err_factor = (1.0 + cl.ell) / cl.eta;  // ||y - y*|| <= (1 + ell)/eta ||natural residual||
  const double nBK = norm2(cl.BK), nA = norm2(cl.A);
  double eps_y = 0.0;
  bool gne_ok = true;
  auto step = [&](const Vec& x, Vec& xn) {
    const auto& r = solver.solve(*cl.game, x);
    if (!is_usable(r.status)) gne_ok = false;
    eps_y = std::max(eps_y, err_factor * r.info.natural_residual +
                                 4.0 * kEps * (1.0 + r.y.norm()));
    xn = cl.A * x + cl.BK * r.y;  // paper alg:two_layer (control deployment)
  };
  double worst_rho = 0.0, worst_cond = 1.0;
  std::vector<double> conds;
  for (const auto& c : claims) {
    Eigen::SelfAdjointEigenSolver<Mat> es(sym(c.X), Eigen::EigenvaluesOnly);
    conds.push_back(es.eigenvalues()(n - 1) / es.eigenvalues()(0));
    worst_rho = std::max(worst_rho, c.rho);
    worst_cond = std::max(worst_cond, conds.back());
  }
  // Reference fixed point: a long run from 0 (the loop contracts at rate rho in the X-norm).
  Vec x = Vec::Zero(n), xn(n);
  const double steps_needed =
      (std::log(1e-15) - 0.5 * std::log(worst_cond)) / std::log(std::max(worst_rho, 1e-3));
  const int max_ref = static_cast<int>(std::min(20000.0, 3.0 * steps_needed + 200.0));
  double s_last = std::numeric_limits<double>::infinity();
  int k = 0;
  for (; k < max_ref; ++k) {
    step(x, xn);
    s_last = (xn - x).norm();
    x = xn;
    if (s_last <= 1e-13 * (1.0 + x.norm())) break;
  }
  if (!gne_ok) {
    ++st.gne_failures;
    st.messages.push_back("GNE solve failed on the reference run");
    return st;
  }
  const Vec xstar = x;
  if (!(s_last <= 1e-9 * (1.0 + x.norm()))) {
    ++st.no_convergence;
    std::ostringstream os;
    os << "reference run did not converge in " << max_ref << " steps (last step " << s_last << ")";
    st.messages.push_back(os.str());
    return st;
  }
  // initial states
  std::vector<Vec> dirs;
  std::normal_distribution<double> nd(0.0, 1.0);
  for (int i = 0; i < random_inits; ++i) {
    Vec d(n);
    for (Index j = 0; j < n; ++j) d(j) = nd(rng);
    dirs.push_back(d.normalized());
  }
  for (const auto& c : claims) {
    Eigen::SelfAdjointEigenSolver<Mat> es(sym(c.X));
    dirs.push_back(es.eigenvectors().col(0));
    dirs.push_back(es.eigenvectors().col(n - 1));
    if (dirs.size() > static_cast<std::size_t>(random_inits + 6)) break;
  }
  std::uniform_real_distribution<double> ud(0.2, 1.0);
  const double scale = init_scale * (1.0 + xstar.norm());
  for (const auto& d : dirs) {
    const Vec x0 = xstar + scale * ud(rng) * d;
    // one trajectory, long enough for the slowest claim
    const int K = static_cast<int>(std::min(
        3000.0, (std::log(1e-11) - 0.5 * std::log(worst_cond)) / std::log(std::max(worst_rho, 1e-3)) + 5.0));
    std::vector<Vec> traj{x0};
    Vec xx = x0;
    double xmax = x0.norm();
    for (int t = 0; t < K; ++t) {
      step(xx, xn);
      xx = xn;
      xmax = std::max(xmax, xx.norm());
      traj.push_back(xx);
    }
    if (!gne_ok) {
      ++st.gne_failures;
      st.messages.push_back("GNE solve failed on a trajectory");
      return st;
    }
    // per-step perturbation g (GNE error through BK, and the rounding of A x + BK y)
    const double g = nBK * eps_y + 4.0 * static_cast<double>(n) * kEps * (nA + nBK) * (1.0 + xmax);
    for (std::size_t ci = 0; ci < claims.size(); ++ci) {
      const auto& c = claims[ci];
      const double cond = conds[ci], sc = std::sqrt(cond);
      Eigen::SelfAdjointEigenSolver<Mat> es(sym(c.X), Eigen::EigenvaluesOnly);
      const double lmax = es.eigenvalues()(n - 1);
      const double delta = sc * (s_last + g) / (1.0 - c.rho);  // ||x̂* - x*||
      const double e0 = (x0 - xstar).norm();
      const double floor_bound = sc * g / (1.0 - c.rho) + delta + 64.0 * kEps * (1.0 + xmax) * sc;
      const double lyap_tol = std::sqrt(lmax) * (g + (1.0 + c.rho) * delta + 64.0 * kEps * (1.0 + xmax));
      ++st.runs;
      bool bad_b = false, bad_l = false;
      double rk = 1.0;
      for (std::size_t t = 0; t < traj.size(); ++t) {
        const Vec e = traj[t] - xstar;
        const double bound = sc * rk * (e0 + delta) + floor_bound;
        // the informative ratio: after the first step and above the tolerance floor
        if (t > 0 && e.norm() > 10.0 * floor_bound)
          st.worst_bound_ratio = std::max(st.worst_bound_ratio, e.norm() / bound);
        if (e.norm() > bound && !bad_b) {
          bad_b = true;
          std::ostringstream os;
          os << c.method << ": ||x_" << t << " - x*|| = " << e.norm() << " > sqrt(cond) rho^k ||x_0 - x*|| + tol = "
             << bound << " (rho = " << c.rho << ", cond = " << cond << ")";
          st.messages.push_back(os.str());
        }
        if (t + 1 < traj.size()) {
          const Vec e1 = traj[t + 1] - xstar;
          const double v0 = std::sqrt(std::max(0.0, e.dot(c.X * e))), v1 = std::sqrt(std::max(0.0, e1.dot(c.X * e1)));
          const double rhs = c.rho * v0 + lyap_tol;
          if (c.rho * v0 > 10.0 * lyap_tol) st.worst_lyapunov_ratio = std::max(st.worst_lyapunov_ratio, v1 / rhs);
          if (v1 > rhs && !bad_l) {
            bad_l = true;
            std::ostringstream os;
            os << c.method << ": ||x_" << t + 1 << " - x*||_X = " << v1 << " > rho ||x_" << t << " - x*||_X + tol = " << rhs
               << " (rho = " << c.rho << ")";
            st.messages.push_back(os.str());
          }
        }
        rk *= c.rho;
      }
      st.bound_violations += bad_b ? 1 : 0;
      st.lyapunov_violations += bad_l ? 1 : 0;
    }
  }
  return st;
}

// ---- bookkeeping -----------------------------------------------------------------------------

/// Instances per family: the quick default, or COEVO_SOUNDNESS_INSTANCES (the long variant).
inline int instance_count(int quick_default) {
  if (const char* s = std::getenv("COEVO_SOUNDNESS_INSTANCES")) {
    const int v = std::atoi(s);
    if (v > 0) return v;
  }
  return quick_default;
}
inline bool long_variant() { return std::getenv("COEVO_SOUNDNESS_INSTANCES") != nullptr; }

struct Tally {
  int instances = 0;
  std::map<std::string, int> claimed;         ///< certificates claimed, per method
  std::map<std::string, int> lmi_violations;  ///< check (1) failed, per method
  std::map<std::string, int> declined;        ///< method answered "not certified" (no claim)
  SimStats sim;
  std::vector<std::string> messages;

  void claim(const std::string& method, const LmiCheck& c, const std::string& where) {
    ++claimed[method];
    lmi_violations[method] += 0;
    if (!c.holds) {
      ++lmi_violations[method];
      std::ostringstream os;
      os << method << " @ " << where << ": " << c.detail << " (margin beyond rounding " << c.margin << " <= 0)";
      messages.push_back(os.str());
    }
  }
  void add(const SimStats& s, const std::string& where) {
    sim.runs += s.runs;
    sim.bound_violations += s.bound_violations;
    sim.lyapunov_violations += s.lyapunov_violations;
    sim.no_convergence += s.no_convergence;
    sim.gne_failures += s.gne_failures;
    sim.rate_free += s.rate_free;
    sim.claims_simulated += s.claims_simulated;
    sim.worst_bound_ratio = std::max(sim.worst_bound_ratio, s.worst_bound_ratio);
    sim.worst_lyapunov_ratio = std::max(sim.worst_lyapunov_ratio, s.worst_lyapunov_ratio);
    for (const auto& m : s.messages) messages.push_back(where + ": " + m);
  }
  [[nodiscard]] int total_lmi_violations() const {
    int t = 0;
    for (const auto& [k, v] : lmi_violations) t += v;
    return t;
  }
  [[nodiscard]] std::string summary(const std::string& family, double seconds) const {
    std::ostringstream os;
    os << "[soundness] " << family << ": instances " << instances << "; claimed";
    for (const auto& [k, v] : claimed) os << " " << k << "=" << v;
    os << "; declined";
    for (const auto& [k, v] : declined) os << " " << k << "=" << v;
    os << "; violations: matrix-inequality " << total_lmi_violations() << ", simulation bound "
       << sim.bound_violations << ", Lyapunov step " << sim.lyapunov_violations << ", no convergence "
       << sim.no_convergence << " (claims simulated " << sim.claims_simulated << ", runs " << sim.runs << ", worst ||x_k - x*||/bound "
       << std::setprecision(3) << sim.worst_bound_ratio << ", worst Lyapunov ratio " << sim.worst_lyapunov_ratio
       << ", GNE failures " << sim.gne_failures << ", rho = 1 claims not simulated " << sim.rate_free << "); " << std::setprecision(3) << seconds << " s";
    return os.str();
  }
  /// No violation, and every method in `min_claims_per_instance` claimed at least that many
  /// certificates per instance of the run, rounded down (a suite in which nothing is claimed
  /// checks nothing: declining everything is never a pass). The rates are set in soundness_test.cpp from what
  /// the methods claim, with a margin (docs/soundness.md section 3).
  void expect_clean(const std::map<std::string, double>& min_claims_per_instance) const {
    for (const auto& m : messages) ADD_FAILURE() << m;
    EXPECT_EQ(total_lmi_violations(), 0);
    EXPECT_EQ(sim.bound_violations, 0);
    EXPECT_EQ(sim.lyapunov_violations, 0);
    EXPECT_EQ(sim.no_convergence, 0);
    EXPECT_EQ(sim.gne_failures, 0);
    for (const auto& [method, rate] : min_claims_per_instance) {
      const auto it = claimed.find(method);
      const int got = it == claimed.end() ? 0 : it->second;
      const double need = std::floor(rate * static_cast<double>(instances));
      EXPECT_GE(static_cast<double>(got), need)
          << method << ": " << got << " certificates claimed on " << instances << " instances, expected at least "
          << need << " (" << rate << " per instance); declined " << (declined.count(method) ? declined.at(method) : 0);
    }
    EXPECT_GT(sim.claims_simulated, 0) << "no claim was simulated";
  }
};

}  // namespace coevo::soundness
