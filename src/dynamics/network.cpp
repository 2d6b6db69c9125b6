// The follower/influencer network: incidence, Laplacians, (A_F, B_F), tau, random graphs.
#include "coevo/dynamics/network.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <queue>
#include <set>
#include <sstream>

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
  // The first bad edge (in storage order) is reported: per-edge faults in one pass, duplicates
  // (an equal pair stored earlier) by sorting (pair, index); the smaller index of the two wins.
  // (A sort instead of a std::set: 10^7 edges in about a second.)
  std::size_t first_bad = m_edges.size();
  for (std::size_t e = 0; e < m_edges.size() && first_bad == m_edges.size(); ++e) {
    Edge& ed = m_edges[e];
    if (ed.i > ed.j) std::swap(ed.i, ed.j);
    if (ed.i < 0 || ed.j >= M || ed.i == ed.j || ed.i >= n_F || !std::isfinite(ed.w) || !(ed.w > 0))
      first_bad = e;
  }
  std::size_t first_dup = m_edges.size();
  {
    const auto key = [M](const Edge& ed) {
      return static_cast<std::uint64_t>(ed.i) * static_cast<std::uint64_t>(M) + static_cast<std::uint64_t>(ed.j);
    };
    const std::size_t upto = first_bad;  // edges before the first per-edge fault are in range
    std::vector<std::pair<std::uint64_t, std::size_t>> keys(upto);
    for (std::size_t e = 0; e < upto; ++e) keys[e] = {key(m_edges[e]), e};
    std::sort(keys.begin(), keys.end());
    for (std::size_t k = 1; k < keys.size(); ++k)
      if (keys[k].first == keys[k - 1].first) first_dup = std::min(first_dup, keys[k].second);
  }
  const std::size_t e = std::min(first_bad, first_dup);
  if (e == m_edges.size()) return;
  const Edge& ed = m_edges[e];
  std::ostringstream os;
  os << "Network: edge " << e << " = (" << ed.i << ", " << ed.j << ", w = " << ed.w << ") ";
  if (ed.i < 0 || ed.j >= M) os << "has an end outside [0, " << M << ")";
  else if (ed.i == ed.j) os << "is a self-loop";
  else if (ed.i >= n_F) os << "joins two influencers (influencer nodes follow no protocol)";
  else if (!std::isfinite(ed.w) || !(ed.w > 0)) os << "must have a finite weight > 0";
  else os << "is a duplicate";
  throw invalid_input(os.str());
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

namespace {

/// For every node, its incident edges in increasing edge index (counting sort): offsets into ids.
struct Incidence {
  std::vector<Index> start;  // size M + 1
  std::vector<Index> ids;    // edge indices, node by node, increasing
};

Incidence incident_edges(const std::vector<Edge>& edges, Index M) {
  Incidence inc;
  inc.start.assign(static_cast<std::size_t>(M) + 1, 0);
  for (const Edge& e : edges) {
    ++inc.start[static_cast<std::size_t>(e.i) + 1];
    ++inc.start[static_cast<std::size_t>(e.j) + 1];
  }
  for (std::size_t k = 1; k < inc.start.size(); ++k) inc.start[k] += inc.start[k - 1];
  inc.ids.resize(static_cast<std::size_t>(inc.start.back()));
  std::vector<Index> fill(inc.start.begin(), inc.start.end() - 1);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    inc.ids[static_cast<std::size_t>(fill[static_cast<std::size_t>(edges[e].i)]++)] = static_cast<Index>(e);
    inc.ids[static_cast<std::size_t>(fill[static_cast<std::size_t>(edges[e].j)]++)] = static_cast<Index>(e);
  }
  return inc;
}

/// The leading K x K block of D W D^T (K = M: the whole Laplacian; K = n_F: L_F = D_F W D_F^T),
/// assembled directly, with the values and the storage of Eigen's conservative sparse product
/// (D W) D^T bit for bit: entry (j, j) = the sum of w_e over the edges at j in increasing e
/// (the product's accumulation order), (i, j) = -w_e for the edge e joining i and j (an exact
/// product (+-w)(-+1)); a column has a diagonal entry iff the node has an edge; rows sorted.
/// (The product itself took 9 s at n_F = 10^6; this takes a fraction of a second.)
SpMat laplacian_block(const std::vector<Edge>& edges, Index M, Index K) {
  const Incidence inc = incident_edges(edges, M);
  std::vector<int> outer(static_cast<std::size_t>(K) + 1, 0);
  for (Index j = 0; j < K; ++j) {
    int count = 0;
    const Index b = inc.start[static_cast<std::size_t>(j)], f = inc.start[static_cast<std::size_t>(j) + 1];
    for (Index k = b; k < f; ++k) {
      const Edge& e = edges[static_cast<std::size_t>(inc.ids[static_cast<std::size_t>(k)])];
      const Index other = e.i == j ? e.j : e.i;
      if (other < K) ++count;
    }
    if (f > b) ++count;  // diagonal
    outer[static_cast<std::size_t>(j) + 1] = outer[static_cast<std::size_t>(j)] + count;
  }
  SpMat L(K, K);
  L.resizeNonZeros(outer.back());
  std::copy(outer.begin(), outer.end(), L.outerIndexPtr());
  std::vector<std::pair<int, double>> col;
  for (Index j = 0; j < K; ++j) {
    col.clear();
    const Index b = inc.start[static_cast<std::size_t>(j)], f = inc.start[static_cast<std::size_t>(j) + 1];
    double diag = 0.0;
    for (Index k = b; k < f; ++k) {
      const Edge& e = edges[static_cast<std::size_t>(inc.ids[static_cast<std::size_t>(k)])];
      diag = k == b ? e.w : diag + e.w;
      const Index other = e.i == j ? e.j : e.i;
      if (other < K) col.emplace_back(static_cast<int>(other), -e.w);
    }
    if (f > b) col.emplace_back(static_cast<int>(j), diag);
    std::sort(col.begin(), col.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    int pos = outer[static_cast<std::size_t>(j)];
    for (const auto& [r, v] : col) {
      L.innerIndexPtr()[pos] = r;
      L.valuePtr()[pos] = v;
      ++pos;
    }
  }
  return L;
}

}  // namespace

SpMat Network::laplacian() const { return laplacian_block(m_edges, num_nodes(), num_nodes()); }

SpMat Network::follower_laplacian() const { return laplacian_block(m_edges, num_nodes(), m_n_F); }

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
  const Incidence inc = incident_edges(m_edges, M);
  std::vector<char> seen(static_cast<std::size_t>(M), 0);
  std::vector<Index> todo;
  todo.reserve(static_cast<std::size_t>(M));
  todo.push_back(0);
  seen[0] = 1;
  for (std::size_t head = 0; head < todo.size(); ++head) {
    const Index v = todo[head];
    for (Index k = inc.start[static_cast<std::size_t>(v)]; k < inc.start[static_cast<std::size_t>(v) + 1]; ++k) {
      const Edge& e = m_edges[static_cast<std::size_t>(inc.ids[static_cast<std::size_t>(k)])];
      const Index w = e.i == v ? e.j : e.i;
      if (!seen[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        todo.push_back(w);
      }
    }
  }
  return static_cast<Index>(todo.size()) == M;
}

SpMat follower_matrix(const Network& net, const Vec& alpha, double tau) {
  if (alpha.size() != net.num_followers()) {
    std::ostringstream os;
    os << "follower_matrix: alpha must have n_F = " << net.num_followers() << " entries, got "
       << alpha.size();
    throw invalid_input(os.str());
  }
  return follower_matrix(net.follower_laplacian(), alpha, tau);
}

SpMat follower_matrix(const SpMat& L_F, const Vec& alpha, double tau) {
  if (L_F.rows() != L_F.cols() || alpha.size() != L_F.rows()) {
    std::ostringstream os;
    os << "follower_matrix: L_F must be square with alpha's " << alpha.size() << " rows, got " << L_F.rows()
       << " x " << L_F.cols();
    throw invalid_input(os.str());
  }
  SpMat A = -tau * L_F;  // paper eq:LTI_network: diag(alpha) - tau D_F W D_F^T
  for (Index i = 0; i < alpha.size(); ++i) A.coeffRef(i, i) += alpha(i);
  A.makeCompressed();
  return A;
}

SpMat influencer_matrix(const Network& net, double tau) {
  // paper eq:LTI_network: B_F = -tau D_F W D_I^T. Entry (i, h) of D_F W D_I^T is (+w_e)(-1) for
  // the edge e joining follower i and influencer h (an influencer is always the second end), so
  // B_F(i, h) = (-tau)(-w_e), assembled directly (same values and storage as the product).
  const Index nF = net.num_followers(), m = net.num_influencers();
  std::vector<Triplet> t;
  for (const Edge& e : net.edges())
    if (e.j >= nF) t.emplace_back(static_cast<int>(e.i), static_cast<int>(e.j - nF), (-tau) * (-e.w));
  SpMat B(nF, m);
  B.setFromTriplets(t.begin(), t.end());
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

namespace {

// The set of drawn edges of random_connected_graph: open addressing with linear probing in a
// power-of-two table at most half full, keys stored as key + 1 (0 marks an empty slot). Same
// answers as std::unordered_set, without a heap node per key (4e6 keys at 10^6 followers).
class EdgeKeySet {
 public:
  explicit EdgeKeySet(std::size_t expected) : m_slots(std::bit_ceil(2 * expected + 2), 0), m_mask(m_slots.size() - 1) {}
  /// True if the key was not there (and is now).
  bool insert(std::uint64_t key) {
    std::size_t h = slot(key);
    while (m_slots[h] != 0) {
      if (m_slots[h] == key + 1) return false;
      h = (h + 1) & m_mask;
    }
    m_slots[h] = key + 1;
    return true;
  }
  [[nodiscard]] bool contains(std::uint64_t key) const {
    for (std::size_t h = slot(key); m_slots[h] != 0; h = (h + 1) & m_mask)
      if (m_slots[h] == key + 1) return true;
    return false;
  }

 private:
  [[nodiscard]] std::size_t slot(std::uint64_t key) const {
    std::uint64_t z = key + 0x9e3779b97f4a7c15ULL;  // splitmix64 finaliser: spreads consecutive keys
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<std::size_t>(z ^ (z >> 31)) & m_mask;
  }
  std::vector<std::uint64_t> m_slots;
  std::size_t m_mask;
};

}  // namespace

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
  EdgeKeySet present(static_cast<std::size_t>(num_edges));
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
      if (a == b || !present.insert(key(a, b))) continue;
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  } else {
    // Dense: a uniform sample of the complement's pairs, in lexicographic order.
    std::vector<std::pair<Index, Index>> absent;
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        if (!present.contains(key(i, j))) absent.emplace_back(i, j);
    for (Index k : rng.sample(static_cast<Index>(absent.size()), extra))
      edges.push_back(absent[static_cast<std::size_t>(k)]);
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

}  // namespace coevo::dynamics
