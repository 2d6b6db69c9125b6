// The network model against hand-derived matrices, eq:LTI_network_single_agent evaluated node by
// node, prop:stab's range, and the independently built (Python) reference instances.
#include "coevo/dynamics/network.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "shared_data.hpp"
#include "tolerances.hpp"

namespace {

using coevo::Index;
using coevo::Mat;
using coevo::SpMat;
using coevo::Vec;
namespace dyn = coevo::dynamics;

// Followers 0, 1, 2; influencers 3, 4 (h = 0, 1).
dyn::Network five_node() {
  return dyn::Network(3, 2, {{0, 1, 1.0}, {1, 2, 2.0}, {0, 3, 3.0}, {2, 4, 0.5}, {3, 1, 1.5}});
}

TEST(Network, FiveNodeMatricesEqualHandDerived) {
  const auto net = five_node();
  // L_F by hand: degrees (incl. influencer edges) 1+3, 1+2+1.5, 2+0.5; follower couplings.
  Mat LF(3, 3);
  LF << 4, -1, 0, -1, 4.5, -2, 0, -2, 2.5;
  EXPECT_EQ(Mat(net.follower_laplacian()), LF);
  Mat WFI(3, 2);
  WFI << 3, 0, 1.5, 0, 0, 0.5;
  EXPECT_EQ(Mat(net.follower_influencer_weights()), WFI);
  const Vec alpha = Vec::Constant(3, 0.5);
  const double tau = 0.1;
  Mat A(3, 3), B(3, 2);
  A << 0.1, 0.1, 0, 0.1, 0.05, 0.2, 0, 0.2, 0.25;
  B << 0.3, 0, 0.15, 0, 0, 0.05;
  EXPECT_LE((Mat(dyn::follower_matrix(net, alpha, tau)) - A).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((Mat(dyn::influencer_matrix(net, tau)) - B).cwiseAbs().maxCoeff(), 1e-15);
  // Whole-graph Laplacian: influencer rows too.
  const Mat L = Mat(net.laplacian());
  EXPECT_EQ(L(3, 3), 4.5);
  EXPECT_EQ(L(4, 4), 0.5);
  EXPECT_EQ(L(3, 1), -1.5);
  EXPECT_LE(L.rowwise().sum().cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(net.connected());
}

// Row i of [A_F B_F] is eq:LTI_network_single_agent, evaluated node by node from the edge list.
TEST(Network, RowsReproduceSingleAgentUpdate) {
  const auto net = five_node();
  const Vec alpha = (Vec(3) << 0.9, 0.6, 0.75).finished();
  const double tau = 0.07;
  const Vec x = (Vec(3) << 1.0, -2.0, 0.5).finished();
  const Vec u = (Vec(2) << 3.0, -1.0).finished();
  Vec xall(5);
  xall << x, u;
  Vec expected = alpha.cwiseProduct(x);
  for (const auto& e : net.edges()) {
    // edge (i, j): follower i hears j; if j is a follower, j hears i as well.
    expected(e.i) += tau * e.w * (xall(e.j) - xall(e.i));
    if (e.j < 3) expected(e.j) += tau * e.w * (xall(e.i) - xall(e.j));
  }
  const Vec got = dyn::follower_matrix(net, alpha, tau) * x + dyn::influencer_matrix(net, tau) * u;
  EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Network, SchurExactlyInsidePropStabRange) {
  const auto net = five_node();
  const Vec alpha = Vec::Constant(3, 0.75);
  const double bound = dyn::stability_bound(net, alpha);
  const SpMat inside = dyn::follower_matrix(net, alpha, 0.999 * bound);
  EXPECT_TRUE(dyn::is_symmetric(inside));
  EXPECT_LT(dyn::spectral_radius(inside), 1.0);
  EXPECT_NO_THROW((void)dyn::require_schur(inside, "A_F"));
  const SpMat outside = dyn::follower_matrix(net, alpha, 1.001 * bound);
  EXPECT_GT(dyn::spectral_radius(outside), 1.0);
  try {
    (void)dyn::require_schur(outside, "A_F");
    ADD_FAILURE() << "no error outside prop:stab's range";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("A_F must be Schur"), std::string::npos) << e.what();
  }
  // At the bound itself an eigenvalue sits at -1.
  EXPECT_NEAR(dyn::spectral_radius(dyn::follower_matrix(net, alpha, bound)), 1.0, 1e-14);
}

TEST(Network, RejectsBadEdges) {
  EXPECT_THROW(dyn::Network(3, 2, {{3, 4, 1.0}}), coevo::invalid_input);  // influencer-influencer
  EXPECT_THROW(dyn::Network(3, 2, {{0, 0, 1.0}}), coevo::invalid_input);
  EXPECT_THROW(dyn::Network(3, 2, {{0, 5, 1.0}}), coevo::invalid_input);
  EXPECT_THROW(dyn::Network(3, 2, {{0, 1, 1.0}, {1, 0, 2.0}}), coevo::invalid_input);
  EXPECT_THROW(dyn::Network(3, 2, {{0, 1, -1.0}}), coevo::invalid_input);
}

class ReferenceNetwork : public ::testing::TestWithParam<std::string> {};

// The reference files' A and B were built by numpy from the same edges and weights.
TEST_P(ReferenceNetwork, RebuiltDynamicsEqualFile) {
  COEVO_REQUIRE_SHARED("reference");
  const auto inst = dyn::read_instance_json(
      (coevo::test::shared_path("reference") / (GetParam() + ".instance.json")).string());
  const auto net = dyn::network_of(inst);
  EXPECT_TRUE(net.connected());
  EXPECT_NEAR(dyn::sampling_time(net, 1.75, dyn::TauRule::Full), inst.tau, 1e-15);
  auto rebuilt = inst;
  dyn::rebuild_dynamics(rebuilt);
  EXPECT_LE((Mat(rebuilt.A_F) - inst.A_F_dense()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((Mat(rebuilt.B_F) - inst.B_F_dense()).cwiseAbs().maxCoeff(), 1e-15);
  // The literal reading tau = (1 + alpha) / lambda_max(L_F) gives spectral radius exactly 1.
  const double literal = dyn::sampling_time(net, 1.0 + inst.alpha, dyn::TauRule::Follower);
  const SpMat A_lit = dyn::follower_matrix(net, Vec::Constant(inst.n_F, inst.alpha), literal);
  EXPECT_NEAR(dyn::spectral_radius(A_lit), 1.0, 1e-12);
  EXPECT_THROW((void)dyn::require_schur(A_lit, "A_F"), coevo::invalid_input);
}

INSTANTIATE_TEST_SUITE_P(Shared, ReferenceNetwork, ::testing::Values("small_n20", "medium_n50"));

TEST(RandomGraph, ConnectedExactCountNoDuplicatesReproducible) {
  for (auto [n, E] : {std::pair<Index, Index>{100, 582}, {30, 400}, {50, 49}, {12, 66}}) {
    dyn::Rng rng(7), rng2(7), rng3(8);
    const auto edges = dyn::random_connected_graph(n, E, rng);
    ASSERT_EQ(static_cast<Index>(edges.size()), E);
    std::set<std::pair<Index, Index>> s(edges.begin(), edges.end());
    EXPECT_EQ(static_cast<Index>(s.size()), E);
    for (auto [i, j] : edges) {
      EXPECT_LT(i, j);
      EXPECT_LT(j, n);
    }
    std::vector<dyn::Edge> es;
    for (auto [i, j] : edges) es.push_back({i, j, 1.0});
    EXPECT_TRUE(dyn::Network(n, 0, es).connected());
    EXPECT_EQ(dyn::random_connected_graph(n, E, rng2), edges);
    if (E < n * (n - 1) / 2 && E > n - 1) {
      EXPECT_NE(dyn::random_connected_graph(n, E, rng3), edges);
    }
  }
  dyn::Rng rng(1);
  EXPECT_THROW((void)dyn::random_connected_graph(10, 8, rng), coevo::invalid_input);
  EXPECT_THROW((void)dyn::random_connected_graph(10, 46, rng), coevo::invalid_input);
}

// The sampling procedure of random_connected_graph written out again with std::set for the drawn
// edges: the generator's own hash set must give the same graphs (the instances of a seed are
// fixed), on both branches (rejection sampling and the complement) and at a size with collisions.
std::vector<std::pair<Index, Index>> reference_graph(Index n, Index E, dyn::Rng& rng) {
  std::set<std::pair<Index, Index>> present;
  std::vector<std::pair<Index, Index>> edges;
  std::vector<Index> perm(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  rng.shuffle(perm);
  for (Index k = 1; k < n; ++k) {
    const Index a = perm[static_cast<std::size_t>(k)], b = perm[static_cast<std::size_t>(rng.below(k))];
    edges.emplace_back(std::min(a, b), std::max(a, b));
    present.insert(edges.back());
  }
  if (2 * E <= n * (n - 1) / 2) {
    while (static_cast<Index>(edges.size()) < E) {
      const Index a = rng.below(n), b = rng.below(n);
      if (a == b || !present.insert({std::min(a, b), std::max(a, b)}).second) continue;
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  } else {
    std::vector<std::pair<Index, Index>> absent;
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        if (!present.count({i, j})) absent.emplace_back(i, j);
    for (Index k : rng.sample(static_cast<Index>(absent.size()), E - (n - 1)))
      edges.push_back(absent[static_cast<std::size_t>(k)]);
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

TEST(RandomGraph, SameGraphsAsTheProcedureWithAnOrderedSet) {
  for (auto [n, E] : {std::pair<Index, Index>{100, 582}, {30, 400}, {12, 66}, {20000, 80000}}) {
    for (std::uint64_t seed : {1u, 2024u}) {
      dyn::Rng a(seed), b(seed);
      EXPECT_EQ(dyn::random_connected_graph(n, E, a), reference_graph(n, E, b)) << "n " << n << " E " << E << " seed " << seed;
    }
  }
}

}  // namespace
