// The influencer-market generator (paper sec:case_study, "Numerical results").
#include "coevo/dynamics/market_generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/spectral.hpp"

namespace coevo::dynamics {
namespace {

// A_F, B_F and the Schur check (defined below, after the public rebuild_dynamics).
void rebuild_dynamics(MarketInstance& inst, const Network& net);

struct InfluencerType {
  const char* name;
  Index divisor;  // follower count n_F / divisor
  double weight;
};
// paper sec:case_study: small (n_F/10, 1.2), regular (n_F/5, 2.5), rising (n_F/2, 7.5), macro (n_F, 12)
constexpr std::array<InfluencerType, 4> kTypes{{{"small", 10, 1.2},
                                                {"regular", 5, 2.5},
                                                {"rising", 2, 7.5},
                                                {"macro", 1, 12.0}}};

MarketInstance build(const MarketSettings& s, Index n_F, std::vector<std::pair<Index, Index>> edges,
                     Rng& rng) {
  MarketInstance inst;
  inst.N = s.N;
  inst.m = s.m;
  inst.n_F = n_F;
  inst.alpha = s.alpha;
  inst.seed = s.seed;
  inst.tau_rule = to_string(s.tau_rule);
  inst.edges = std::move(edges);
  // (2) influencers' followers
  std::vector<Triplet> w;
  for (Index h = 0; h < s.m; ++h) {
    const InfluencerType& type = kTypes[static_cast<std::size_t>(h % 4)];
    inst.influencer_type.emplace_back(type.name);
    const Index count = std::max<Index>(1, n_F / type.divisor);
    for (Index f : rng.sample(n_F, count))
      w.emplace_back(static_cast<int>(f), static_cast<int>(h), type.weight);
  }
  inst.W_FI = SpMat(n_F, s.m);
  inst.W_FI.setFromTriplets(w.begin(), w.end());
  // (3) firms
  inst.r.resize(s.N);
  inst.q.resize(s.N);
  inst.p.resize(s.N);
  inst.upsilon.resize(s.N);
  inst.varrho.resize(s.N);
  for (Index i = 0; i < s.N; ++i) {
    inst.r(i) = rng.uniform(1.0, 2.0);                                // R_i ~ U(1,2) I_m
    inst.q(i) = rng.uniform(0.001, 0.1);                              // Q_i ~ U(0.001,0.1) I
    inst.p(i) = rng.uniform(50.0, 500.0) * static_cast<double>(n_F);  // p_i ~ U(50,500) n_F
    inst.upsilon(i) = rng.uniform(1.8, 2.25);                         // price per unit
    inst.varrho(i) = rng.uniform(0.02, 0.08);                         // influencers' share
  }
  // (4) influencers' income limits
  inst.iota.resize(s.m);
  for (Index j = 0; j < s.m; ++j) inst.iota(j) = rng.uniform(400.0, 2000.0);
  // derived
  inst.budget = inst.p.cwiseProduct(inst.upsilon).cwiseProduct(inst.varrho);
  inst.xbar.resize(s.N, n_F);
  for (Index i = 0; i < s.N; ++i) inst.xbar.row(i).setConstant(inst.p(i) / static_cast<double>(n_F));
  inst.xmax = Vec::Constant(n_F, inst.xbar.col(0).sum());  // xbar_F = (sum_i xbar_F^{i,1}) 1
  const Network net = network_of(inst);
  if (!net.connected()) throw invalid_input("generate_market: the follower graph is not connected (prop:stab needs a connected graph)");
  inst.tau = sampling_time(net, s.tau_factor, s.tau_rule);
  rebuild_dynamics(inst, net);
  return inst;
}

}  // namespace

std::optional<std::string> MarketSettings::validate() const {
  std::ostringstream os;
  if (N < 1) os << "N must be >= 1, got " << N;
  else if (m < 1) os << "m must be >= 1, got " << m;
  else if (n_F < 2) os << "n_F must be >= 2, got " << n_F;
  else if (num_edges < n_F - 1 || num_edges > n_F * (n_F - 1) / 2)
    os << "num_edges must lie in [n_F - 1, n_F (n_F - 1) / 2] = [" << n_F - 1 << ", "
       << n_F * (n_F - 1) / 2 << "] for a connected graph, got " << num_edges;
  else if (!(alpha > 0 && alpha <= 1)) os << "alpha must lie in (0, 1], got " << alpha;
  else if (!(tau_factor > 0 && std::isfinite(tau_factor)))
    os << "tau_factor must be finite and > 0, got " << tau_factor;
  else return std::nullopt;
  return os.str();
}

MarketInstance generate_market(const MarketSettings& s) {
  if (auto err = s.validate()) throw invalid_input("MarketSettings: " + *err);
  Rng rng(s.seed);
  auto edges = random_connected_graph(s.n_F, s.num_edges, rng);  // (1)
  return build(s, s.n_F, std::move(edges), rng);
}

MarketInstance generate_market(const MarketSettings& s,
                               const std::vector<std::pair<Index, Index>>& follower_edges) {
  Index n_F = s.n_F;
  for (const auto& [i, j] : follower_edges) n_F = std::max({n_F, i + 1, j + 1});
  MarketSettings t = s;
  t.n_F = n_F;
  t.num_edges = static_cast<Index>(follower_edges.size());
  if (auto err = t.validate()) throw invalid_input("MarketSettings: " + *err);
  std::vector<std::pair<Index, Index>> edges;
  for (auto [i, j] : follower_edges) edges.emplace_back(std::min(i, j), std::max(i, j));
  Rng rng(s.seed);
  return build(t, n_F, std::move(edges), rng);
}

MarketInstance default_instance() { return generate_market(MarketSettings{}); }

Network network_of(const MarketInstance& inst) {
  return Network::from_market(inst.n_F, inst.m, inst.edges, inst.W_FI);
}

void rebuild_dynamics(MarketInstance& inst) { rebuild_dynamics(inst, network_of(inst)); }

namespace {

// A_F, B_F and the Schur check from the instance's network, built once by the caller (the
// generator has it already; at 10^6 followers a Network and an L_F cost seconds each).
void rebuild_dynamics(MarketInstance& inst, const Network& net) {
  const SpMat L_F = net.follower_laplacian();
  inst.A_F = follower_matrix(L_F, Vec::Constant(inst.n_F, inst.alpha), inst.tau);
  inst.B_F = influencer_matrix(net, inst.tau);
  // paper prop:stab: A_F = alpha I - tau L_F with L_F = D_F W D_F' >= 0 has its eigenvalues in
  // [alpha - tau lambda_max(L_F), alpha], so it is Schur when both ends lie in (-1, 1).
  // lambda_max(L_F) <= max_i sum_j |L_F(i, j)| (Gershgorin, with a rounding allowance): a proof
  // in one pass over L_F, enough for the case-study tau (tau lambda_max(L_F) << 1 + alpha). Only
  // when it is not enough, one Lanczos run for lambda_max(L_F) and, failing that, the exact check
  // (which says why). The instance does not depend on which check passed.
  Vec rowsum = Vec::Zero(L_F.rows());
  for (int k = 0; k < L_F.outerSize(); ++k)
    for (SpMat::InnerIterator it(L_F, k); it; ++it) rowsum(it.row()) += std::abs(it.value());
  const double gersh = rowsum.size() > 0 ? rowsum.maxCoeff() * (1.0 + 1e-12) : 0.0;
  auto schur_by = [&](double lmax_F) {
    return std::max(std::abs(inst.alpha), std::abs(inst.alpha - inst.tau * lmax_F)) <= 1.0 - 1e-9;
  };
  if (schur_by(gersh)) return;
  if (!schur_by(symmetric_lambda_max(L_F))) require_schur(inst.A_F, "A_F");
}

}  // namespace

}  // namespace coevo::dynamics
