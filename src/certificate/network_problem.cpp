// NetworkProblem (the data of Theorems th:CL_S_proc and th:decomposition): construction from a
// market instance with its spectral quantities, validation, and the deltas of th:decomposition
// (include/coevo/certificate/network.hpp; the certificates themselves are in network.cpp).
#include "coevo/certificate/network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coevo/core/validate.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "coevo/linalg/gram.hpp"
#include "coevo/linalg/lanczos_ends.hpp"
#include "coevo/linalg/sparse_symmetric.hpp"
#include "common.hpp"

namespace coevo::certificate {

namespace {

/// The extreme eigenvalues of tau_L and how far each may be from the true one.
struct TauLSpectrum {
  double lambda_min = 0.0, lambda_max = 0.0;
  double allowance_min = 0.0, allowance_max = 0.0;  ///< |Ritz value - eigenvalue| bounds (0: dense)
  int products = 0;
};

// Stopping tolerances of the one Lanczos run, relative to c = the Gershgorin bound of tau_L, set
// by what each end feeds (docs/certificates.md, "Spectral quantities"):
//  - lambda_min gives ||A_F|| = alpha - lambda_min, hence theta_hat, a constant of the certificate
//    (taken with its allowance, an upper bound) and sr(A_F), where design() starts its rho grid
//    (a Ritz value, a lower bound: no certifiable rho is skipped). A relative error of 1e-10 in
//    theta_hat moves the reduced condition's boundary by 1e-10 of delta_2 theta_hat / eta and is
//    10x below the certificate check's own tolerance (verify_rel_tol = 1e-9): 1e-10 (|alpha| + c).
//    (The residual test is conservative: the Ritz value's error is ~ residual^2 / gap, 1e-14 of
//    ||A_F|| at n_F = 10^6.)
//  - lambda_max is delta_1 (start.lmi2 and the threshold rho > alpha + delta_1): 1e-12 c, which
//    this end meets within ~60 steps anyway.
constexpr double kTolMin = 1e-10, kTolMax = 1e-12;

/// lambda_min and lambda_max of the symmetric tau_L: dense below the spectral threshold, else one
/// Lanczos run for both ends (linalg::lanczos_ends) to the tolerances above, each end's allowance
/// its residual estimate (Weyl) plus the recurrence's rounding, steps * eps * c. Falls back to
/// dynamics::symmetric_extreme_eigenvalues (thick-restart runs, relative residual eps_rel on c I
/// -/+ tau_L: allowance 2 eps_rel c) if the single run does not settle.
TauLSpectrum tau_L_spectrum(const SpMat& tau_L, double alpha) {
  const dynamics::SpectralSettings s;
  TauLSpectrum out;
  if (tau_L.rows() <= std::max<Index>(s.dense_threshold, 3)) {
    const auto sp = dynamics::symmetric_extreme_eigenvalues(Mat(tau_L));
    out.lambda_min = sp.lambda_min;
    out.lambda_max = sp.lambda_max;
    return out;
  }
  Vec rowsum = Vec::Zero(tau_L.rows());
  for (int k = 0; k < tau_L.outerSize(); ++k)
    for (SpMat::InnerIterator it(tau_L, k); it; ++it) rowsum(it.row()) += std::abs(it.value());
  const double c = rowsum.maxCoeff();
  if (c == 0.0) return out;
  const auto r = linalg::lanczos_ends(tau_L, kTolMin * (std::abs(alpha) + c), kTolMax * c, 20000);
  out.products = r.iterations;
  const double rounding = r.iterations * std::numeric_limits<double>::epsilon() * c;
  if (r.converged) {
    out.lambda_min = r.lambda_min;
    out.lambda_max = r.lambda_max;
    out.allowance_min = r.residual_min + rounding;
    out.allowance_max = r.residual_max + rounding;
    return out;
  }
  const auto sp = dynamics::symmetric_extreme_eigenvalues(tau_L, s);
  out.lambda_min = sp.lambda_min;
  out.lambda_max = sp.lambda_max;
  out.allowance_min = out.allowance_max = 2.0 * s.eps_rel * c;
  return out;
}

/// alpha I - A_F, compressed: when every diagonal entry of A_F is stored, a copy of A_F with its
/// values negated and alpha added on the diagonal (the values of the sparse sum, bit for bit:
/// 0 - a = -a and alpha - a_ii), without the sparse sum's merge of two patterns.
SpMat tau_L_of(const SpMat& A_F, double alpha) {
  SpMat L = A_F;
  L.makeCompressed();
  std::vector<int> diag_pos(static_cast<std::size_t>(L.cols()), -1);
  for (int j = 0; j < L.outerSize(); ++j)
    for (int k = L.outerIndexPtr()[j]; k < L.outerIndexPtr()[j + 1]; ++k)
      if (L.innerIndexPtr()[k] == j) diag_pos[static_cast<std::size_t>(j)] = k;
  if (L.rows() != L.cols() || std::find(diag_pos.begin(), diag_pos.end(), -1) != diag_pos.end()) {
    SpMat I(A_F.rows(), A_F.cols());
    I.setIdentity();
    L = SpMat(alpha * I - A_F);
    L.makeCompressed();
    return L;
  }
  double* v = L.valuePtr();
  for (Index k = 0; k < L.nonZeros(); ++k) v[k] = -v[k];
  for (int j = 0; j < L.outerSize(); ++j) v[diag_pos[static_cast<std::size_t>(j)]] += alpha;  // alpha + (-a_jj)
  return L;
}

/// tau_L == tau_L^T: the exact one-pass proof first, else the tolerance check.
bool symmetric(const SpMat& tau_L) { return linalg::exactly_symmetric(tau_L) || dynamics::is_symmetric(tau_L); }

/// ||B||_2 = sqrt(lambda_max(B^T B)) for a tall sparse B (n x m, m small) from the dense m x m
/// Gram matrix (linalg::column_gram: the values of dynamics::spectral_norm's sparse B^T B, bit for
/// bit, without the sparse product)
double norm_by_gram(const SpMat& B) {
  const Index m = B.cols();
  if (B.rows() == 0 || m == 0) return 0.0;
  if (m > B.rows()) return dynamics::spectral_norm(B);  // wide: the other Gram matrix is smaller
  const Mat G = linalg::column_gram(B);
  const double lmax = Eigen::SelfAdjointEigenSolver<Mat>(G, Eigen::EigenvaluesOnly).eigenvalues()(m - 1);
  return std::sqrt(std::max(0.0, lmax));
}

/// NetworkProblem::validate(), with the symmetry test of tau_L (one pass over its entries, ~11
/// products with A_F at 10^6) only when the caller has not proven it already.
void validate_problem(const NetworkProblem& p, bool test_symmetry) {
  validate::square(p.tau_L, "NetworkProblem::tau_L");
  validate::finite(p.tau_L, "NetworkProblem::tau_L");
  validate::finite(p.B_F, "NetworkProblem::B_F");
  validate::nonempty(p.tau_L, "NetworkProblem::tau_L");
  if (test_symmetry && !symmetric(p.tau_L))
    validate::fail("NetworkProblem::tau_L", "a symmetric matrix (tau L_F)", "an asymmetric one");
  if (p.B_F.rows() != p.tau_L.rows() || p.B_F.cols() < 1)
    throw invalid_input("NetworkProblem::B_F must be " + std::to_string(p.tau_L.rows()) + " x m, got " +
                        std::to_string(p.B_F.rows()) + " x " + std::to_string(p.B_F.cols()));
  if (p.N < 1) validate::fail("NetworkProblem::N", ">= 1 firm", std::to_string(p.N));
  validate::finite(p.alpha, "NetworkProblem::alpha");
  validate::at_least(p.theta_hat, 0.0, "NetworkProblem::theta_hat");
  if (!p.eta) throw invalid_input("NetworkProblem::eta is empty (expected a callable eta(omega) > 0)");
}

/// network_deltas after p.validate()
NetworkDeltas deltas_of(const NetworkProblem& p) {
  NetworkDeltas d;
  // sigma_max of a symmetric matrix: from from()'s one Lanczos run when it made it, an upper
  // bound (each end moved out by its allowance; 0 when dense)
  auto allowance = [](double a) { return std::isfinite(a) ? a : 0.0; };
  if (std::isfinite(p.tau_L_lambda_min) && std::isfinite(p.tau_L_lambda_max))
    d.delta1 = std::max(std::abs(p.tau_L_lambda_min) + allowance(p.tau_L_allowance_min),
                        std::abs(p.tau_L_lambda_max) + allowance(p.tau_L_allowance_max));
  else
    d.delta1 = dynamics::spectral_radius_symmetric(p.tau_L);
  // A_F = alpha I - tau_L, tau_L >= 0 (grounded Laplacian), alpha <= 1: every eigenvalue of A_F
  // lies in [alpha - delta1, alpha], so A_F is Schur iff delta1 - alpha < 1 (prop:stab).
  if (!(d.delta1 - p.alpha < 1.0))
    validate::schur_radius(d.delta1 - p.alpha, "NetworkProblem::A_F = alpha I - tau_L");
  const double norm_B = std::isfinite(p.norm_B_F) ? p.norm_B_F : dynamics::spectral_norm(p.B_F);
  d.delta2 = std::sqrt(static_cast<double>(p.N)) * norm_B;  // ||[B ... B]||
  return d;
}

}  // namespace

NetworkProblem NetworkProblem::from(const dynamics::MarketInstance& inst) {
  inst.validate();
  NetworkProblem p;
  p.alpha = inst.alpha;
  p.tau_L = tau_L_of(inst.A_F, inst.alpha);  // A_F = alpha I - tau L_F
  p.B_F = inst.B_F;
  p.N = inst.N;
  if (!symmetric(p.tau_L)) {  // not a network instance: the general constants (validate() rejects it later)
    auto constants = detail::market_constants(inst);
    p.theta_hat = constants.theta_hat;
    p.norm_A_F = constants.norm_A_F;
    p.eta = std::move(constants.eta);
    p.constants_source = std::move(constants.source);
    return p;
  }
  // One spectral computation for everything: the eigenvalues of A_F = alpha I - tau_L are
  // alpha - those of tau_L, so ||A_F|| (theta_hat, sr(A_F)) and delta_1 come from tau_L's two ends
  const auto sp = tau_L_spectrum(p.tau_L, p.alpha);
  p.tau_L_lambda_min = sp.lambda_min;
  p.tau_L_lambda_max = sp.lambda_max;
  p.tau_L_allowance_min = sp.allowance_min;
  p.tau_L_allowance_max = sp.allowance_max;
  p.lanczos_products = sp.products;
  p.norm_A_F = std::max(std::abs(p.alpha - sp.lambda_min), std::abs(p.alpha - sp.lambda_max));
  // the certificate's ||A_F||: an upper bound, each end moved out by its allowance
  const double norm_A_F_upper = std::max(std::abs(p.alpha - sp.lambda_min) + sp.allowance_min,
                                         std::abs(p.alpha - sp.lambda_max) + sp.allowance_max);
  p.norm_B_F = norm_by_gram(inst.B_F);
  // prop:controller-omega-BMI: theta_hat = ||q|| ||A_F|| ||B_F|| (dynamics::theta_hat's product)
  p.theta_hat = inst.q.norm() * norm_A_F_upper * p.norm_B_F;
  p.eta = dynamics::eta_function(inst);
  p.constants_source =
      "theta_hat = ||q|| ||A_F|| ||B_F|| (prop:controller-omega-BMI); eta(omega) = lambda_min(sym dF/dy) at K_i = omega I";
  return p;
}

void NetworkProblem::validate() const { validate_problem(*this, true); }

NetworkDeltas network_deltas(const NetworkProblem& p) {
  p.validate();
  return deltas_of(p);
}

namespace detail {

PreparedNetwork prepare_network(const dynamics::MarketInstance& inst) {
  PreparedNetwork out{NetworkProblem::from(inst), {}};
  // from() took its network branch (tau_L_lambda_min set) only after proving tau_L symmetric
  validate_problem(out.problem, !std::isfinite(out.problem.tau_L_lambda_min));
  out.deltas = deltas_of(out.problem);
  return out;
}

}  // namespace detail

}  // namespace coevo::certificate
