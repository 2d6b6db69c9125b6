// The influencer-market instance: validation, the reference-JSON reader, the game constants.
#include "coevo/dynamics/case_study.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/gram.hpp"

namespace coevo::dynamics {
namespace {

void check_vec(const Vec& v, Index n, const char* name, bool positive, bool nonneg) {
  std::ostringstream os;
  if (v.size() != n) {
    os << "MarketInstance: " << name << " must have " << n << " entries, got " << v.size();
    throw invalid_input(os.str());
  }
  for (Index i = 0; i < n; ++i) {
    const double x = v(i);
    if (!std::isfinite(x) || (positive && !(x > 0)) || (nonneg && !(x >= 0))) {
      os << "MarketInstance: " << name << "(" << i << ") must be "
         << (positive ? "finite and > 0" : nonneg ? "finite and >= 0" : "finite") << ", got " << x;
      throw invalid_input(os.str());
    }
  }
}

void check_sparse(const SpMat& M, Index rows, Index cols, const char* name) {
  if (M.rows() != rows || M.cols() != cols) {
    std::ostringstream os;
    os << "MarketInstance: " << name << " must be " << rows << " x " << cols << ", got " << M.rows()
       << " x " << M.cols();
    throw invalid_input(os.str());
  }
  for (int k = 0; k < M.outerSize(); ++k)
    for (SpMat::InnerIterator it(M, k); it; ++it)
      if (!std::isfinite(it.value())) {
        std::ostringstream os;
        os << "MarketInstance: " << name << "(" << it.row() << ", " << it.col()
           << ") must be finite, got " << it.value();
        throw invalid_input(os.str());
      }
}

/// Eigen-decomposition of G = B^T B (m x m, symmetric PSD): eigenvalues ascending.
Vec gram_eigenvalues(const MarketInstance& inst) {
  const Mat G = linalg::column_gram(inst.B_F);  // = SpMat(B^T B) bit for bit, without the sparse product
  Eigen::SelfAdjointEigenSolver<Mat> es(G, Eigen::EigenvaluesOnly);
  return es.eigenvalues().cwiseMax(0.0);
}

// paper Standing Assumption standing:strong_monotonicity: in the eigenbasis of B^T B the
// Jacobian omega^2 (q 1^T) (x) B^T B + diag(r) (x) I_m splits into m blocks
// J_k = omega^2 g_k q 1^T + diag(r) (N x N). eta = min_k lambda_min(sym J_k), ell = max_k ||J_k||.
// ell_out == nullptr: eta only (the same operations for eta, so the same value).
void monotonicity_constants(const Vec& q, const Vec& r, double omega, const Vec& g, double& eta_out,
                            double* ell_out) {
  const Index N = q.size();
  const Vec ones = Vec::Ones(N);
  double eta_min = std::numeric_limits<double>::infinity();
  double ell_max = 0.0;
  for (Index k = 0; k < g.size(); ++k) {
    Mat J = omega * omega * g(k) * q * ones.transpose();
    J.diagonal() += r;
    const Mat S = 0.5 * (J + J.transpose());
    Eigen::SelfAdjointEigenSolver<Mat> es(S, Eigen::EigenvaluesOnly);
    eta_min = std::min(eta_min, es.eigenvalues()(0));
    if (ell_out != nullptr) {
      Eigen::JacobiSVD<Mat> svd(J);
      ell_max = std::max(ell_max, svd.singularValues()(0));
    }
  }
  eta_out = eta_min;
  if (ell_out != nullptr) *ell_out = ell_max;
}

}  // namespace

void MarketInstance::validate() const {
  if (N <= 0 || m <= 0 || n_F <= 0) {
    std::ostringstream os;
    os << "MarketInstance: N, m, n_F must be positive, got N = " << N << ", m = " << m
       << ", n_F = " << n_F;
    throw invalid_input(os.str());
  }
  if (!std::isfinite(alpha) || !(alpha > 0) || !(alpha <= 1)) {
    std::ostringstream os;
    os << "MarketInstance: alpha must lie in (0, 1] (prop:stab), got " << alpha;
    throw invalid_input(os.str());
  }
  if (!std::isfinite(tau) || !(tau > 0)) {
    std::ostringstream os;
    os << "MarketInstance: tau must be finite and > 0, got " << tau;
    throw invalid_input(os.str());
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [i, j] = edges[e];
    if (i < 0 || j < 0 || i >= n_F || j >= n_F || i == j) {
      std::ostringstream os;
      os << "MarketInstance: edges[" << e << "] = (" << i << ", " << j
         << ") must join two distinct followers in [0, " << n_F << ")";
      throw invalid_input(os.str());
    }
  }
  if (!influencer_type.empty() && static_cast<Index>(influencer_type.size()) != m) {
    std::ostringstream os;
    os << "MarketInstance: influencer_type must have m = " << m << " entries, got "
       << influencer_type.size();
    throw invalid_input(os.str());
  }
  check_sparse(W_FI, n_F, m, "W_FI");
  check_sparse(A_F, n_F, n_F, "A_F");
  check_sparse(B_F, n_F, m, "B_F");
  check_vec(r, N, "r", true, false);
  check_vec(q, N, "q", true, false);
  check_vec(p, N, "p", false, true);
  check_vec(upsilon, N, "upsilon", false, true);
  check_vec(varrho, N, "varrho", false, true);
  check_vec(budget, N, "budget", false, true);
  check_vec(iota, m, "iota", false, true);
  check_vec(xmax, n_F, "xmax", false, true);
  if (xbar.rows() != N || xbar.cols() != n_F || !xbar.allFinite()) {
    std::ostringstream os;
    os << "MarketInstance: xbar must be a finite " << N << " x " << n_F << " matrix, got "
       << xbar.rows() << " x " << xbar.cols();
    throw invalid_input(os.str());
  }
}

MarketInstance read_instance_json(const std::string& path) {
  // The reference shape is the all-inline case of the instance-file format.
  return read_instance(path);
}

double theta_hat(const MarketInstance& inst) { return theta_hat(inst, spectral_norm(inst.A_F)); }

double theta_hat(const MarketInstance& inst, double norm_A_F) {
  if (!(std::isfinite(norm_A_F) && norm_A_F >= 0.0))
    throw invalid_input("theta_hat: norm_A_F: expected a finite value >= 0, found " + std::to_string(norm_A_F));
  // paper prop:controller-omega-BMI: theta_hat = ||col(Q_i) A|| ||B|| = ||q|| ||A|| ||B||
  return inst.q.norm() * norm_A_F * spectral_norm(inst.B_F);
}

double eta(const MarketInstance& inst, double omega) {
  double e = 0.0;
  monotonicity_constants(inst.q, inst.r, omega, gram_eigenvalues(inst), e, nullptr);
  return e;
}

std::function<double(double)> eta_function(const MarketInstance& inst) {
  return [q = Vec(inst.q), r = Vec(inst.r), g = gram_eigenvalues(inst)](double omega) {
    double e = 0.0;
    monotonicity_constants(q, r, omega, g, e, nullptr);
    return e;
  };
}

GameConstants game_constants(const MarketInstance& inst, double omega) {
  GameConstants c;
  c.omega = omega;
  c.norm_A = spectral_norm(inst.A_F);
  const Vec g = gram_eigenvalues(inst);
  c.norm_B = std::sqrt(g.maxCoeff());
  c.theta_hat = inst.q.norm() * c.norm_A * c.norm_B;
  monotonicity_constants(inst.q, inst.r, omega, g, c.eta, &c.ell);
  return c;
}

}  // namespace coevo::dynamics
