// The influencer-market case study of the paper's section sec:case_study: one whole instance
// (network, firms, influencers, constraints), its reader for the shared reference JSON shape,
// and the game constants (theta_hat, eta, ell) the certificates need at a gain omega.
//
// Conventions (the same as the reference instances' README; docs/instance-format.md):
//   y = col(y_1, ..., y_N) firm-major, y_i in R^m; u = omega * sum_i y_i (K_i = omega I_m);
//   A_F = diag(alpha) - tau L_F (n_F x n_F, symmetric), B_F = tau W_FI (n_F x m);
//   J_i(y, x) = 1/2 ||A_F x + B_F u - xbar_i||^2_{Q_i} + 1/2 ||y_i||^2_{R_i},
//   Q_i = q_i I_{n_F}, R_i = r_i I_m.
#pragma once
#include <functional>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/types.hpp"

namespace coevo::dynamics {

/// One influencer-market instance (paper sec:case_study, "Numerical results").
struct MarketInstance {
  Index N = 0;    ///< firms (the players)
  Index m = 0;    ///< influencers (the input nodes; u in R^m)
  Index n_F = 0;  ///< followers (the state; x_F in R^{n_F})
  double alpha = 0.75;  ///< susceptibility to persuasion, the same for every follower
  double tau = 0.0;     ///< sampling time of eq:LTI_network
  std::string tau_rule = "full";  ///< how tau was chosen (docs/reproduction.md): full, follower, given
  std::uint64_t seed = 0;         ///< generator seed (0 when the instance was not generated)

  /// Follower-follower edges (i, j), 0-based follower indices, i != j, weight 1.
  std::vector<std::pair<Index, Index>> edges;
  /// Influencer types (small, regular, rising, macro), one per influencer; may be empty.
  std::vector<std::string> influencer_type;
  /// Follower-influencer weights w_{i,h} (n_F x m); zero where follower i does not follow h.
  SpMat W_FI;

  SpMat A_F;  ///< n_F x n_F, paper eq:LTI_network
  SpMat B_F;  ///< n_F x m,   paper eq:LTI_network

  Vec r;        ///< N: R_i = r_i I_m
  Vec q;        ///< N: Q_i = q_i I_{n_F}
  Vec p;        ///< N: production power
  Vec upsilon;  ///< N: price per unit
  Vec varrho;   ///< N: share of the proceeds paid to influencers
  Vec budget;   ///< N: local budget, 1^T y_i <= budget_i (= p_i upsilon_i varrho_i when generated)
  Vec iota;     ///< m: influencers' income limits, sum_i y_i^j <= iota^j (shared)
  Mat xbar;     ///< N x n_F: row i is the target xbar_i of firm i
  Vec xmax;     ///< n_F: state bound 0 <= x_F <= xmax on the next state (rem:state_constraints)

  [[nodiscard]] Mat A_F_dense() const { return Mat(A_F); }
  [[nodiscard]] Mat B_F_dense() const { return Mat(B_F); }
  [[nodiscard]] Mat W_FI_dense() const { return Mat(W_FI); }
  /// Number of follower-follower edges |E_F|.
  [[nodiscard]] Index num_edges() const { return static_cast<Index>(edges.size()); }
  /// Number of decision variables p = N m.
  [[nodiscard]] Index num_decisions() const { return N * m; }

  /// Throws coevo::invalid_input naming the first inconsistent field (sizes, finiteness,
  /// signs, edge indices in range).
  void validate() const;
};

/// Reads an instance in the JSON shape of the reference instances (docs/instance-format.md) (keys N, m, nF,
/// E, seed, alpha, tau, tau_rule, edges, infl_type, W_FI, A, B, r, q, p, upsilon, varrho, budget,
/// iota, xbar, xmax; matrices are row-major lists of rows). Throws coevo::parse_error naming the
/// file, the field and the problem ("small.json: field 'A': row 3 has 19 entries, expected 20").
[[nodiscard]] MarketInstance read_instance_json(const std::string& path);

/// Game constants of the quadratic market game at gain omega (K_i = omega I_m).
struct GameConstants {
  double omega = 0.0;
  double theta_hat = 0.0;  ///< ||q|| ||A_F|| ||B_F||, Prop. prop:controller-omega-BMI
  double eta = 0.0;        ///< strong monotonicity of F(., x): lambda_min(sym(dF/dy))
  double ell = 0.0;        ///< Lipschitz constant of F(., x): ||dF/dy||
  double norm_A = 0.0;     ///< ||A_F||_2
  double norm_B = 0.0;     ///< ||B_F||_2
};

/// theta_hat = ||col(Q_i) A_F|| ||B_F|| = ||q|| ||A_F|| ||B_F|| (prop:controller-omega-BMI).
[[nodiscard]] double theta_hat(const MarketInstance& inst);
/// The same with ||A_F||_2 already known (e.g. from the exact designer's eigenvalues of A_F, which
/// for the symmetric A_F give ||A_F||_2 = max |lambda|): saves a Lanczos run at large n_F.
[[nodiscard]] double theta_hat(const MarketInstance& inst, double norm_A_F);

/// eta(omega) = lambda_min of the symmetric part of dF/dy = omega^2 (q 1^T) (x) B^T B + diag(r) (x) I_m.
/// Computed exactly through the eigenvectors of B^T B: the Jacobian is block diagonal in that
/// basis, with N x N blocks omega^2 g_k q 1^T + diag(r), g_k the eigenvalues of B^T B.
[[nodiscard]] double eta(const MarketInstance& inst, double omega);

/// eta(omega) as a function of omega for repeated use (root finding, frontiers): the eigenvalues
/// of B^T B are computed once here instead of at every call (a sparse product over B_F, ~15 ms at
/// n_F = 1e6). Returns exactly dynamics::eta(inst, omega) (the same operations); keeps copies of
/// q, r and the eigenvalues, so it does not refer to `inst` afterwards.
[[nodiscard]] std::function<double(double)> eta_function(const MarketInstance& inst);

/// All constants at once (one eigendecomposition of B^T B, one norm of A_F).
[[nodiscard]] GameConstants game_constants(const MarketInstance& inst, double omega);

}  // namespace coevo::dynamics
