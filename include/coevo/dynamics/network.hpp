// The follower/influencer network of section sec:case_study: a connected, undirected, weighted
// graph on M = n_F + m nodes (followers 0..n_F-1, influencers n_F..n_F+m-1), its weighted
// incidence D = col(D_F, D_I), the grounded Laplacian L_F and the LTI pair (A_F, B_F) of
// eq:LTI_network, with tau from Proposition prop:stab.
//
// Conventions (docs/reproduction.md, "market"):
// - D is the oriented incidence (column e of edge (i, j), i < j: +1 in row i, -1 in row j) and
//   W = diag(w); an influencer is always the second end of its edges, so D_I <= 0.
// - L_F = D_F W D_F^T = L_FF + diag(W_FI 1): the follower-follower Laplacian grounded by the
//   influencer edges; A_F = diag(alpha) - tau L_F, B_F = -tau D_F W D_I^T = tau W_FI. Row i of
//   [A_F B_F] is eq:LTI_network_single_agent.
// - Influencer nodes follow no protocol: influencer-influencer edges are rejected.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/dynamics/random.hpp"

namespace coevo::dynamics {

struct Edge {
  Index i = 0;
  Index j = 0;
  double w = 1.0;
  bool operator==(const Edge&) const = default;
};

class Network {
 public:
  Network() = default;
  /// Throws invalid_input naming the edge when an end is out of range, a self-loop, a duplicate,
  /// an influencer-influencer edge, or a weight that is not finite and > 0.
  Network(Index n_F, Index m, std::vector<Edge> edges);
  /// From follower-follower edges (weight 1) and the n_F x m follower-influencer weights.
  static Network from_market(Index n_F, Index m, const std::vector<std::pair<Index, Index>>& follower_edges,
                             const SpMat& W_FI);

  [[nodiscard]] Index num_followers() const { return m_n_F; }
  [[nodiscard]] Index num_influencers() const { return m_m; }
  [[nodiscard]] Index num_nodes() const { return m_n_F + m_m; }
  [[nodiscard]] const std::vector<Edge>& edges() const { return m_edges; }

  [[nodiscard]] SpMat incidence() const;           ///< D, M x |E|
  [[nodiscard]] SpMat incidence_followers() const;  ///< D_F, n_F x |E|
  [[nodiscard]] SpMat incidence_influencers() const;  ///< D_I, m x |E|
  [[nodiscard]] SpMat edge_weights() const;        ///< W = diag(w), |E| x |E|
  [[nodiscard]] SpMat laplacian() const;           ///< whole graph, D W D^T, M x M
  [[nodiscard]] SpMat follower_laplacian() const;  ///< L_F = D_F W D_F^T, n_F x n_F
  [[nodiscard]] SpMat follower_influencer_weights() const;  ///< W_FI, n_F x m
  /// Follower-follower edges (i < j), in the order they are stored.
  [[nodiscard]] std::vector<std::pair<Index, Index>> follower_edges() const;
  /// Whole graph connected (breadth-first search).
  [[nodiscard]] bool connected() const;

 private:
  Index m_n_F = 0;
  Index m_m = 0;
  std::vector<Edge> m_edges;
};

/// A_F = diag(alpha) - tau D_F W D_F^T (paper eq:LTI_network).
[[nodiscard]] SpMat follower_matrix(const Network& net, const Vec& alpha, double tau);
/// The same from L_F = D_F W D_F^T already built (net.follower_laplacian()), bit-identical.
[[nodiscard]] SpMat follower_matrix(const SpMat& L_F, const Vec& alpha, double tau);
/// B_F = -tau D_F W D_I^T (paper eq:LTI_network).
[[nodiscard]] SpMat influencer_matrix(const Network& net, double tau);

/// Which Laplacian the paper's tau = factor / lambda_max(L) refers to (docs/reproduction.md).
enum class TauRule {
  Full,      ///< lambda_max of the whole graph's Laplacian D W D^T (default; the reference files)
  Follower,  ///< lambda_max(L_F), the literal reading: factor 1 + alpha gives rho(A_F) = 1
};
[[nodiscard]] std::string to_string(TauRule rule);
/// Parses "full" / "follower"; throws invalid_input otherwise.
[[nodiscard]] TauRule tau_rule_from_string(const std::string& s);
/// tau = factor / lambda_max(L) with L chosen by `rule`.
[[nodiscard]] double sampling_time(const Network& net, double factor, TauRule rule);
/// prop:stab's open upper end: min_i (1 + alpha_i) / lambda_max(L_F).
[[nodiscard]] double stability_bound(const Network& net, const Vec& alpha);

/// Throws invalid_input unless the matrix is Schur with a numerical margin (spectral radius
/// <= 1 - margin; a radius within rounding of 1, as at prop:stab's excluded end, is rejected),
/// giving the radius and the tau reading to use instead. Returns the spectral radius.
double require_schur(const SpMat& A, const std::string& name, double margin = 1e-9);

/// A connected random graph on n followers with exactly num_edges follower-follower edges
/// (n - 1 <= num_edges <= n (n - 1) / 2): a random spanning tree (node perm[k] joined to
/// perm[below(k)]) then uniformly drawn extra edges; edges stored with i < j, sorted.
[[nodiscard]] std::vector<std::pair<Index, Index>> random_connected_graph(Index n, Index num_edges,
                                                                          Rng& rng);

}  // namespace coevo::dynamics
