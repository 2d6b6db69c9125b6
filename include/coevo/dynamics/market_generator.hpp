// The influencer-market generator: every distribution of the paper's "Numerical results"
// paragraph (sec:case_study), seeded and bit-for-bit reproducible (coevo::dynamics::Rng).
//
// Draw order (fixed; docs/reproduction.md "market"): (1) the follower graph
// (random_connected_graph); (2) for influencer h = 0..m-1, its followers: a uniform sample
// without replacement of n_F/10, n_F/5, n_F/2, n_F followers (types small, regular, rising,
// macro, cyclically: h mod 4) with weights 1.2, 2.5, 7.5, 12; (3) for firm i = 0..N-1, in this
// order: r_i ~ U(1,2), q_i ~ U(0.001, 0.1), p_i ~ U(50,500) n_F, upsilon_i ~ U(1.8, 2.25),
// varrho_i ~ U(0.02, 0.08); (4) iota^j ~ U(400, 2000), j = 0..m-1.
// Derived: xbar_i = (p_i / n_F) 1, budget_i = p_i upsilon_i varrho_i, xmax = (sum_i p_i / n_F) 1,
// tau = tau_factor / lambda_max(L) by `tau_rule`, A_F and B_F from eq:LTI_network.
//
// Two generators draw from these distributions (MarketSettings::generator):
//  - Stream (the default): one std::mt19937_64 stream in the order above; the reference instances.
//  - Counter: every random quantity a pure function of (seed, its index) through CounterRng, so a
//    distributed run draws each rank's rows only (coevo::distributed::generate_market). The same
//    distributions, another instance than Stream's for the same seed (namespace counter below).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/network.hpp"
#include "coevo/dynamics/random.hpp"

namespace coevo::dynamics {

/// Which random-number scheme draws the instance (see the file comment).
enum class Generator { Stream, Counter };
[[nodiscard]] std::string to_string(Generator g);
/// Parses "stream" / "counter"; throws invalid_input otherwise.
[[nodiscard]] Generator generator_from_string(const std::string& s);

struct MarketSettings {
  Index N = 10;            ///< firms
  Index m = 5;             ///< influencers
  Index n_F = 100;         ///< followers
  Index num_edges = 582;   ///< follower-follower edges |E|
  double alpha = 0.75;     ///< susceptibility to persuasion (all followers)
  double tau_factor = 1.75;  ///< tau = tau_factor / lambda_max(L)
  TauRule tau_rule = TauRule::Full;
  std::uint64_t seed = 2024;
  Generator generator = Generator::Stream;
  bool operator==(const MarketSettings&) const = default;
  /// Names the first bad field, or nullopt.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// A fresh random instance. Throws invalid_input if the settings are invalid or A_F is not Schur.
[[nodiscard]] MarketInstance generate_market(const MarketSettings& s = {});

/// The same with a user's follower graph (edges 0-based, n_F = max index + 1 unless larger in s);
/// s.num_edges is ignored. Throws invalid_input if the graph is not connected.
[[nodiscard]] MarketInstance generate_market(const MarketSettings& s,
                                             const std::vector<std::pair<Index, Index>>& follower_edges);

/// The embedded default instance of Figures fig:co_evol and fig:convergence (N = 10, m = 5,
/// n_F = 100, |E| = 582, alpha = 0.75, tau = 1.75 / lambda_max(whole-graph Laplacian), seed 2024).
[[nodiscard]] MarketInstance default_instance();

/// The network of an instance (follower edges with weight 1 plus W_FI).
[[nodiscard]] Network network_of(const MarketInstance& inst);

/// Recomputes A_F and B_F from edges, W_FI, alpha and tau (eq:LTI_network) and checks A_F is Schur.
void rebuild_dynamics(MarketInstance& inst);

/// The counter generator's parts, shared by generate_market (one process) and
/// coevo::distributed::generate_market (each rank its rows): the instance is a pure function of
/// the settings, whatever the number of processes.
///  (1) follower graph: edge k < n_F - 1 of the spanning tree joins perm(k + 1) to
///      perm(below(k + 1)) (perm a CounterPermutation: a random recursive tree with random labels,
///      as Stream's tree); edge k >= n_F - 1 is the pair drawn at its attempt t (loops skipped).
///      Duplicates are resolved in rounds: among the current edges with the same pair the one
///      with the smallest k stays, every other one moves to its next attempt; until none remain.
///  (2) follower f follows influencer h iff sigma_h(f) < count_h (sigma_h a CounterPermutation):
///      a uniform subset of exactly count_h = max(1, n_F / divisor) followers.
///  (3), (4) firm i's and influencer j's scalars from (stream, i, field).
///  tau = tau_factor / round_lambda(lambda_max(L)): the eigenvalue rounded to 30 bits, so that the
///  instance does not depend on the eigensolver's last digits (Lanczos on one process, SLEPc on
///  P ranks agree to ~1e-15; they round differently only within that distance of a 2^-30 step).
///  A_F(f, f) = alpha - tau diag_weight(f), A_F(f, g) = tau per edge, B_F(f, h) = tau w_h
///  (eq:LTI_network), diag_weight(f) = deg_F(f) + sum over h ascending of w_h [f follows h].
namespace counter {

inline constexpr std::uint64_t kTreeStream = 1, kExtraStream = 2, kFirmStream = 3, kIotaStream = 4,
                               kLabelStream = 5, kInfluencerStream = 100;  // + h

/// An edge draw: endpoints a < b at attempt t.
struct EdgeDraw {
  Index a = 0, b = 0;
  std::uint64_t attempt = 0;
};

class Draws {
 public:
  explicit Draws(const MarketSettings& s);
  /// Follower-follower edge k at its first non-loop attempt >= t (tree edges ignore t).
  [[nodiscard]] EdgeDraw edge(Index k, std::uint64_t t = 0) const;
  /// True if follower f follows influencer h.
  [[nodiscard]] bool follows(Index f, Index h) const;
  [[nodiscard]] Index follower_count(Index h) const;
  [[nodiscard]] double weight(Index h) const;
  [[nodiscard]] const char* type_name(Index h) const;
  /// L_F(f, f): deg_F(f) + sum over h = 0..m-1 (in this order) of w_h [f follows h].
  [[nodiscard]] double diag_weight(Index f, Index degree) const;
  /// Firms' r, q, p, upsilon, varrho (paper sec:case_study) and the influencers' iota.
  void firms(MarketInstance& inst) const;
  [[nodiscard]] Index n_F() const { return m_n; }
  [[nodiscard]] Index tree_edges() const { return m_n - 1; }

 private:
  MarketSettings m_s;
  Index m_n;
  CounterRng m_rng;
  CounterPermutation m_labels;
  std::vector<CounterPermutation> m_sigma;
};

/// Throws invalid_input unless Gershgorin (max_f sum_g |L_F(f, g)| <= row_sum_bound) proves
/// A_F = alpha I - tau L_F Schur with a 1e-9 margin (prop:stab).
void require_gershgorin_schur(double alpha, double tau, double row_sum_bound);
/// lambda rounded to the nearest multiple of 2^(e - 30), 2^(e-1) <= lambda < 2^e.
[[nodiscard]] double round_lambda(double lambda);

}  // namespace counter

}  // namespace coevo::dynamics
