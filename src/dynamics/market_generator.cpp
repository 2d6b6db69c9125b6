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

// The fields both generators set the same way: sizes, alpha, seed, tau rule and the follower graph.
MarketInstance instance_header(const MarketSettings& s, Index n_F, std::vector<std::pair<Index, Index>> edges) {
  MarketInstance inst;
  inst.N = s.N;
  inst.m = s.m;
  inst.n_F = n_F;
  inst.alpha = s.alpha;
  inst.seed = s.seed;
  inst.tau_rule = to_string(s.tau_rule);
  inst.edges = std::move(edges);
  return inst;
}

MarketInstance build(const MarketSettings& s, Index n_F, std::vector<std::pair<Index, Index>> edges,
                     Rng& rng) {
  MarketInstance inst = instance_header(s, n_F, std::move(edges));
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

// The counter generator's graph (market_generator.hpp, counter (1)): draws, then rounds of
// duplicate resolution (the smallest k keeps a repeated pair). Sorted pairs a < b.
std::vector<std::pair<Index, Index>> counter_edges(const counter::Draws& d, Index num_edges) {
  struct Cand {
    std::uint64_t key;
    Index k;
    std::uint64_t attempt;
  };
  const auto n = static_cast<std::uint64_t>(d.n_F());
  auto cand = [&](Index k, std::uint64_t t) {
    const counter::EdgeDraw e = d.edge(k, t);
    return Cand{static_cast<std::uint64_t>(e.a) * n + static_cast<std::uint64_t>(e.b), k, e.attempt};
  };
  std::vector<Cand> all;
  all.reserve(static_cast<std::size_t>(num_edges));
  for (Index k = 0; k < num_edges; ++k) all.push_back(cand(k, 0));
  auto by_key = [](const Cand& x, const Cand& y) { return x.key != y.key ? x.key < y.key : x.k < y.k; };
  for (;;) {
    std::sort(all.begin(), all.end(), by_key);
    // in each run of equal pairs the first (smallest k) stays, the later ones move on
    std::vector<std::size_t> losers;
    for (std::size_t i = 1; i < all.size(); ++i)
      if (all[i].key == all[i - 1].key) losers.push_back(i);
    if (losers.empty()) break;
    for (std::size_t i : losers) all[i] = cand(all[i].k, all[i].attempt + 1);
  }
  std::vector<std::pair<Index, Index>> edges;
  edges.reserve(all.size());
  for (const Cand& c : all) edges.emplace_back(static_cast<Index>(c.key / n), static_cast<Index>(c.key % n));
  return edges;
}

// An instance of the counter generator from its (sorted, duplicate-free) follower graph.
MarketInstance build_counter(const MarketSettings& s, const counter::Draws& d,
                             std::vector<std::pair<Index, Index>> edges) {
  const Index n_F = d.n_F();
  MarketInstance inst = instance_header(s, n_F, std::move(edges));
  // (2) influencers' followers
  std::vector<Triplet> w;
  for (Index h = 0; h < s.m; ++h) {
    inst.influencer_type.emplace_back(d.type_name(h));
    for (Index f = 0; f < n_F; ++f)
      if (d.follows(f, h)) w.emplace_back(static_cast<int>(f), static_cast<int>(h), d.weight(h));
  }
  inst.W_FI = SpMat(n_F, s.m);
  inst.W_FI.setFromTriplets(w.begin(), w.end());
  // (3), (4)
  d.firms(inst);
  inst.budget = inst.p.cwiseProduct(inst.upsilon).cwiseProduct(inst.varrho);
  inst.xbar.resize(s.N, n_F);
  for (Index i = 0; i < s.N; ++i) inst.xbar.row(i).setConstant(inst.p(i) / static_cast<double>(n_F));
  inst.xmax = Vec::Constant(n_F, inst.xbar.col(0).sum());
  const Network net = network_of(inst);
  if (!net.connected()) throw invalid_input("generate_market: the follower graph is not connected (prop:stab needs a connected graph)");
  const double lmax = symmetric_lambda_max(s.tau_rule == TauRule::Full ? net.laplacian() : net.follower_laplacian());
  if (!(lmax > 0)) throw invalid_input("generate_market: the Laplacian has no positive eigenvalue");
  inst.tau = s.tau_factor / counter::round_lambda(lmax);  // paper sec:case_study: tau = 1.75 / lambda_max(L)
  // A_F = alpha I - tau L_F, B_F = tau W_FI (eq:LTI_network), entry by entry as on P ranks
  std::vector<Index> degree(static_cast<std::size_t>(n_F), 0);
  for (const auto& [a, b] : inst.edges) {
    ++degree[static_cast<std::size_t>(a)];
    ++degree[static_cast<std::size_t>(b)];
  }
  std::vector<Triplet> t;
  t.reserve(2 * inst.edges.size() + static_cast<std::size_t>(n_F));
  double gersh = 0.0;
  for (Index f = 0; f < n_F; ++f) {
    const double dw = d.diag_weight(f, degree[static_cast<std::size_t>(f)]);
    t.emplace_back(static_cast<int>(f), static_cast<int>(f), inst.alpha - inst.tau * dw);
    gersh = std::max(gersh, dw + static_cast<double>(degree[static_cast<std::size_t>(f)]));
  }
  for (const auto& [a, b] : inst.edges) {
    t.emplace_back(static_cast<int>(a), static_cast<int>(b), inst.tau);
    t.emplace_back(static_cast<int>(b), static_cast<int>(a), inst.tau);
  }
  inst.A_F = SpMat(n_F, n_F);
  inst.A_F.setFromTriplets(t.begin(), t.end());
  for (Triplet& x : w) x = Triplet(x.row(), x.col(), inst.tau * x.value());
  inst.B_F = SpMat(n_F, s.m);
  inst.B_F.setFromTriplets(w.begin(), w.end());
  counter::require_gershgorin_schur(inst.alpha, inst.tau, gersh);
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
  if (s.generator == Generator::Counter) {
    const counter::Draws d(s);
    return build_counter(s, d, counter_edges(d, s.num_edges));
  }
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
  if (s.generator == Generator::Counter) {
    std::sort(edges.begin(), edges.end());
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end())
      throw invalid_input("generate_market: the follower graph has a repeated edge");
    return build_counter(t, counter::Draws(t), std::move(edges));
  }
  Rng rng(s.seed);
  return build(t, n_F, std::move(edges), rng);
}

std::string to_string(Generator g) { return g == Generator::Counter ? "counter" : "stream"; }

Generator generator_from_string(const std::string& s) {
  if (s == "stream") return Generator::Stream;
  if (s == "counter") return Generator::Counter;
  throw invalid_input("generator: expected 'stream' or 'counter', got '" + s + "'");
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

namespace coevo::dynamics::counter {

Draws::Draws(const MarketSettings& s)
    : m_s(s), m_n(s.n_F), m_rng(s.seed), m_labels(m_rng, kLabelStream, s.n_F) {
  for (Index h = 0; h < s.m; ++h) m_sigma.emplace_back(m_rng, kInfluencerStream + static_cast<std::uint64_t>(h), s.n_F);
}

EdgeDraw Draws::edge(Index k, std::uint64_t t) const {
  const auto uk = static_cast<std::uint64_t>(k);
  if (k < m_n - 1) {  // spanning tree: node perm(k + 1) joined to a uniformly chosen earlier one
    const Index a = m_labels(k + 1), b = m_labels(m_rng.below(k + 1, kTreeStream, uk));
    return {std::min(a, b), std::max(a, b), 0};
  }
  for (;; ++t) {  // extra edge: a uniform pair, loops skipped
    const Index a = m_rng.below(m_n, kExtraStream, uk, 2 * t), b = m_rng.below(m_n, kExtraStream, uk, 2 * t + 1);
    if (a != b) return {std::min(a, b), std::max(a, b), t};
  }
}

bool Draws::follows(Index f, Index h) const {
  return m_sigma[static_cast<std::size_t>(h)](f) < follower_count(h);
}

Index Draws::follower_count(Index h) const {
  return std::max<Index>(1, m_n / kTypes[static_cast<std::size_t>(h % 4)].divisor);
}

double Draws::weight(Index h) const { return kTypes[static_cast<std::size_t>(h % 4)].weight; }

const char* Draws::type_name(Index h) const { return kTypes[static_cast<std::size_t>(h % 4)].name; }

double Draws::diag_weight(Index f, Index degree) const {
  double dw = static_cast<double>(degree);
  for (Index h = 0; h < m_s.m; ++h)
    if (follows(f, h)) dw += weight(h);
  return dw;
}

void Draws::firms(MarketInstance& inst) const {
  const Index N = m_s.N;
  inst.r.resize(N);
  inst.q.resize(N);
  inst.p.resize(N);
  inst.upsilon.resize(N);
  inst.varrho.resize(N);
  for (Index i = 0; i < N; ++i) {
    const auto ui = static_cast<std::uint64_t>(i);
    inst.r(i) = m_rng.uniform(1.0, 2.0, kFirmStream, ui, 0);                                // R_i ~ U(1,2) I_m
    inst.q(i) = m_rng.uniform(0.001, 0.1, kFirmStream, ui, 1);                              // Q_i ~ U(0.001,0.1) I
    inst.p(i) = m_rng.uniform(50.0, 500.0, kFirmStream, ui, 2) * static_cast<double>(m_n);  // p_i ~ U(50,500) n_F
    inst.upsilon(i) = m_rng.uniform(1.8, 2.25, kFirmStream, ui, 3);
    inst.varrho(i) = m_rng.uniform(0.02, 0.08, kFirmStream, ui, 4);
  }
  inst.iota.resize(m_s.m);
  for (Index j = 0; j < m_s.m; ++j) inst.iota(j) = m_rng.uniform(400.0, 2000.0, kIotaStream, static_cast<std::uint64_t>(j));
}

double round_lambda(double lambda) {
  if (!(std::isfinite(lambda) && lambda > 0)) return lambda;
  int e = 0;
  const double mant = std::frexp(lambda, &e);  // lambda = mant 2^e, mant in [0.5, 1)
  return std::ldexp(std::nearbyint(std::ldexp(mant, 30)), e - 30);
}

void require_gershgorin_schur(double alpha, double tau, double row_sum_bound) {
  // prop:stab: the spectrum of A_F = alpha I - tau L_F lies in [alpha - tau lambda_max(L_F), alpha]
  // and lambda_max(L_F) <= max_f sum_g |L_F(f, g)| (Gershgorin, with a rounding allowance)
  const double g = row_sum_bound * (1.0 + 1e-12);
  if (std::max(std::abs(alpha), std::abs(alpha - tau * g)) <= 1.0 - 1e-9) return;
  std::ostringstream os;
  os.precision(17);
  os << "counter generator: A_F is not proven Schur by Gershgorin (alpha = " << alpha << ", tau = " << tau
     << ", max row sum of |L_F| = " << row_sum_bound << "); use a smaller tau_factor or the stream generator";
  throw invalid_input(os.str());
}

}  // namespace coevo::dynamics::counter
