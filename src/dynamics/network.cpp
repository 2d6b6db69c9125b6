// The follower/influencer network: incidence, Laplacians, (A_F, B_F), tau, random graphs.
#include "coevo/dynamics/network.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_set>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"

namespace coevo::dynamics {

Network::Network(Index n_F, Index m, std::vector<Edge> edges)
    : m_n_F(n_F), m_m(m), m_edges(std::move(edges)) {
  if (n_F <= 0 || m < 0) {
    std::ostringstream os;
    os << "Network: n_F must be > 0 and m >= 0, got n_F = " << n_F << ", m = " << m;
    throw invalid_input(os.str());
  }
  const Index M = n_F + m;
  std::set<std::pair<Index, Index>> seen;
  for (std::size_t e = 0; e < m_edges.size(); ++e) {
    Edge& ed = m_edges[e];
    if (ed.i > ed.j) std::swap(ed.i, ed.j);
    std::ostringstream os;
    os << "Network: edge " << e << " = (" << ed.i << ", " << ed.j << ", w = " << ed.w << ") ";
    if (ed.i < 0 || ed.j >= M) os << "has an end outside [0, " << M << ")";
    else if (ed.i == ed.j) os << "is a self-loop";
    else if (ed.i >= n_F) os << "joins two influencers (influencer nodes follow no protocol)";
    else if (!std::isfinite(ed.w) || !(ed.w > 0)) os << "must have a finite weight > 0";
    else if (!seen.insert({ed.i, ed.j}).second) os << "is a duplicate";
    else continue;
    throw invalid_input(os.str());
  }
}

Network Network::from_market(Index n_F, Index m, const std::vector<std::pair<Index, Index>>& follower_edges,
                             const SpMat& W_FI) {
  if (W_FI.rows() != n_F || W_FI.cols() != m) {
    std::ostringstream os;
    os << "Network::from_market: W_FI must be " << n_F << " x " << m << ", got " << W_FI.rows()
       << " x " << W_FI.cols();
    throw invalid_input(os.str());
  }
  std::vector<Edge> edges;
  edges.reserve(follower_edges.size() + static_cast<std::size_t>(W_FI.nonZeros()));
  for (const auto& [i, j] : follower_edges) edges.push_back({i, j, 1.0});
  for (int h = 0; h < W_FI.outerSize(); ++h)
    for (SpMat::InnerIterator it(W_FI, h); it; ++it)
      if (it.value() != 0.0) edges.push_back({it.row(), n_F + h, it.value()});
  return Network(n_F, m, std::move(edges));
}

SpMat Network::incidence() const {
  std::vector<Triplet> t;
  t.reserve(2 * m_edges.size());
  for (std::size_t e = 0; e < m_edges.size(); ++e) {
    t.emplace_back(static_cast<int>(m_edges[e].i), static_cast<int>(e), 1.0);
    t.emplace_back(static_cast<int>(m_edges[e].j), static_cast<int>(e), -1.0);
  }
  SpMat D(num_nodes(), static_cast<Index>(m_edges.size()));
  D.setFromTriplets(t.begin(), t.end());
  return D;
}

SpMat Network::incidence_followers() const { return incidence().topRows(m_n_F); }
SpMat Network::incidence_influencers() const { return incidence().bottomRows(m_m); }

SpMat Network::edge_weights() const {
  const auto E = static_cast<Index>(m_edges.size());
  SpMat W(E, E);
  W.reserve(Eigen::VectorXi::Constant(E, 1));
  for (Index e = 0; e < E; ++e) W.insert(e, e) = m_edges[static_cast<std::size_t>(e)].w;
  W.makeCompressed();
  return W;
}

SpMat Network::laplacian() const {
  const SpMat D = incidence();
  return SpMat(D * edge_weights() * SpMat(D.transpose()));
}

SpMat Network::follower_laplacian() const {
  const SpMat DF = incidence_followers();
  return SpMat(DF * edge_weights() * SpMat(DF.transpose()));
}

SpMat Network::follower_influencer_weights() const {
  std::vector<Triplet> t;
  for (const Edge& e : m_edges)
    if (e.j >= m_n_F) t.emplace_back(static_cast<int>(e.i), static_cast<int>(e.j - m_n_F), e.w);
  SpMat W(m_n_F, m_m);
  W.setFromTriplets(t.begin(), t.end());
  return W;
}

std::vector<std::pair<Index, Index>> Network::follower_edges() const {
  std::vector<std::pair<Index, Index>> out;
  for (const Edge& e : m_edges)
    if (e.j < m_n_F) out.emplace_back(e.i, e.j);
  return out;
}

bool Network::connected() const {
  const Index M = num_nodes();
  std::vector<std::vector<Index>> adj(static_cast<std::size_t>(M));
  for (const Edge& e : m_edges) {
    adj[static_cast<std::size_t>(e.i)].push_back(e.j);
    adj[static_cast<std::size_t>(e.j)].push_back(e.i);
  }
  std::vector<char> seen(static_cast<std::size_t>(M), 0);
  std::queue<Index> todo;
  todo.push(0);
  seen[0] = 1;
  Index count = 1;
  while (!todo.empty()) {
    const Index v = todo.front();
    todo.pop();
    for (Index w : adj[static_cast<std::size_t>(v)])
      if (!seen[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        ++count;
        todo.push(w);
      }
  }
  return count == M;
}

SpMat follower_matrix(const Network& net, const Vec& alpha, double tau) {
  if (alpha.size() != net.num_followers()) {
    std::ostringstream os;
    os << "follower_matrix: alpha must have n_F = " << net.num_followers() << " entries, got "
       << alpha.size();
    throw invalid_input(os.str());
  }
  SpMat A = -tau * net.follower_laplacian();  // paper eq:LTI_network: diag(alpha) - tau D_F W D_F^T
  for (Index i = 0; i < alpha.size(); ++i) A.coeffRef(i, i) += alpha(i);
  A.makeCompressed();
  return A;
}

SpMat influencer_matrix(const Network& net, double tau) {
  const SpMat DF = net.incidence_followers();
  const SpMat DI = net.incidence_influencers();
  SpMat B = -tau * SpMat(DF * net.edge_weights() * SpMat(DI.transpose()));  // paper eq:LTI_network
  B.prune(0.0);
  return B;
}

std::string to_string(TauRule rule) { return rule == TauRule::Full ? "full" : "follower"; }

TauRule tau_rule_from_string(const std::string& s) {
  if (s == "full") return TauRule::Full;
  if (s == "follower") return TauRule::Follower;
  throw invalid_input("tau_rule must be 'full' or 'follower', got '" + s + "'");
}

double sampling_time(const Network& net, double factor, TauRule rule) {
  const SpMat L = rule == TauRule::Full ? net.laplacian() : net.follower_laplacian();
  const double lmax = symmetric_lambda_max(L);
  if (!(lmax > 0)) throw invalid_input("sampling_time: the Laplacian has no positive eigenvalue (no edges?)");
  return factor / lmax;  // paper sec:case_study: tau = 1.75 / lambda_max(L)
}

double stability_bound(const Network& net, const Vec& alpha) {
  const double lmax = symmetric_lambda_max(net.follower_laplacian());
  return (1.0 + alpha.minCoeff()) / lmax;  // paper prop:stab
}

double require_schur(const SpMat& A, const std::string& name, double margin) {
  const double rho = spectral_radius(A);
  if (!(rho <= 1.0 - margin)) {
    std::ostringstream os;
    os.precision(17);
    os << name << " must be Schur (spectral radius <= 1 - " << margin << ", prop:stab), but its spectral radius is " << rho
       << "; tau is at or beyond prop:stab's bound (1 + alpha) / lambda_max(L_F). The literal reading "
          "tau = 1.75 / lambda_max(L_F) with alpha = 0.75 sits exactly on that bound: use "
          "tau_rule 'full' (lambda_max of the whole graph's Laplacian) or a smaller factor"
       << validate::kPreStabilizingHint;
    throw invalid_input(os.str());
  }
  return rho;
}

std::vector<std::pair<Index, Index>> random_connected_graph(Index n, Index num_edges, Rng& rng) {
  const Index max_edges = n * (n - 1) / 2;
  if (n < 1 || num_edges < n - 1 || num_edges > max_edges) {
    std::ostringstream os;
    os << "random_connected_graph: a connected simple graph on n = " << n << " nodes needs between "
       << n - 1 << " and " << max_edges << " edges, got " << num_edges;
    throw invalid_input(os.str());
  }
  auto key = [n](Index i, Index j) {
    return static_cast<std::uint64_t>(std::min(i, j)) * static_cast<std::uint64_t>(n) +
           static_cast<std::uint64_t>(std::max(i, j));
  };
  std::vector<std::pair<Index, Index>> edges;
  edges.reserve(static_cast<std::size_t>(num_edges));
  std::unordered_set<std::uint64_t> present;
  // Random spanning tree: random node order, each node joined to a uniformly chosen earlier one.
  std::vector<Index> perm(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  rng.shuffle(perm);
  for (Index k = 1; k < n; ++k) {
    const Index a = perm[static_cast<std::size_t>(k)];
    const Index b = perm[static_cast<std::size_t>(rng.below(k))];
    edges.emplace_back(std::min(a, b), std::max(a, b));
    present.insert(key(a, b));
  }
  const Index extra = num_edges - (n - 1);
  if (2 * num_edges <= max_edges) {
    // Sparse: rejection sampling of uniformly drawn node pairs.
    while (static_cast<Index>(edges.size()) < num_edges) {
      const Index a = rng.below(n), b = rng.below(n);
      if (a == b || !present.insert(key(a, b)).second) continue;
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  } else {
    // Dense: a uniform sample of the complement's pairs, in lexicographic order.
    std::vector<std::pair<Index, Index>> absent;
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        if (!present.count(key(i, j))) absent.emplace_back(i, j);
    for (Index k : rng.sample(static_cast<Index>(absent.size()), extra))
      edges.push_back(absent[static_cast<std::size_t>(k)]);
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

}  // namespace coevo::dynamics
