// The directly assembled Laplacians, A_F and B_F (src/dynamics/network.cpp, made fast for the
// 10^6-follower benchmarks of issue 7) against the product formulas D W D^T, -tau D_F W D_I^T
// evaluated here with Eigen's sparse products: equal bit for bit, values and storage, so the
// generated instances (and tau, a Lanczos value of the same matrix) do not change.
#include <gtest/gtest.h>

#include <cstring>

#include "coevo/core/errors.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/network.hpp"
#include "coevo/dynamics/random.hpp"

namespace {

using coevo::Index;
using coevo::SpMat;
using coevo::Vec;
namespace dyn = coevo::dynamics;

::testing::AssertionResult bit_identical(const SpMat& a, const SpMat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "shape " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  if (!a.isCompressed() || !b.isCompressed()) return ::testing::AssertionFailure() << "not compressed";
  if (a.nonZeros() != b.nonZeros()) return ::testing::AssertionFailure() << "nnz " << a.nonZeros() << " vs " << b.nonZeros();
  const auto nz = static_cast<std::size_t>(a.nonZeros());
  if (std::memcmp(a.outerIndexPtr(), b.outerIndexPtr(), sizeof(int) * static_cast<std::size_t>(a.outerSize() + 1)) != 0)
    return ::testing::AssertionFailure() << "outer indices differ";
  if (std::memcmp(a.innerIndexPtr(), b.innerIndexPtr(), sizeof(int) * nz) != 0)
    return ::testing::AssertionFailure() << "inner indices differ";
  if (std::memcmp(a.valuePtr(), b.valuePtr(), sizeof(double) * nz) != 0)
    return ::testing::AssertionFailure() << "values differ";
  return ::testing::AssertionSuccess();
}

// A random network with weighted follower edges, influencer edges of the case-study weights and
// isolated followers (no diagonal entry in the product).
dyn::Network random_network(Index nF, Index m, std::uint64_t seed) {
  dyn::Rng rng(seed);
  std::vector<dyn::Edge> edges;
  for (Index i = 0; i < nF; ++i)
    for (Index j = i + 1; j < nF; ++j)
      if (rng.uniform01() < 4.0 / static_cast<double>(nF) && i % 7 != 3 && j % 7 != 3)
        edges.push_back({j, i, rng.uniform(0.1, 3.0)});  // stored reversed: the constructor swaps
  const double wt[4] = {1.2, 2.5, 7.5, 12.0};
  for (Index h = 0; h < m; ++h)
    for (Index i = 0; i < nF; ++i)
      if (rng.uniform01() < 0.4 && i % 7 != 3) edges.push_back({i, nF + h, wt[h % 4]});
  rng.shuffle(edges);
  return dyn::Network(nF, m, std::move(edges));
}

TEST(GenerationIdentity, LaplaciansAndLtiPairEqualTheProductsBitForBit) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const dyn::Network net = random_network(60 + 10 * static_cast<Index>(seed), 5, seed);
    const SpMat D = net.incidence(), W = net.edge_weights();
    const SpMat DF = net.incidence_followers(), DI = net.incidence_influencers();
    EXPECT_TRUE(bit_identical(net.laplacian(), SpMat(D * W * SpMat(D.transpose())))) << "seed " << seed;
    const SpMat LF = SpMat(DF * W * SpMat(DF.transpose()));
    EXPECT_TRUE(bit_identical(net.follower_laplacian(), LF)) << "seed " << seed;
    const double tau = 0.0137;
    SpMat B = -tau * SpMat(DF * W * SpMat(DI.transpose()));
    B.prune(0.0);
    EXPECT_TRUE(bit_identical(dyn::influencer_matrix(net, tau), B)) << "seed " << seed;
    Vec alpha = Vec::Constant(net.num_followers(), 0.75);
    SpMat A = -tau * LF;
    for (Index i = 0; i < alpha.size(); ++i) A.coeffRef(i, i) += alpha(i);
    A.makeCompressed();
    EXPECT_TRUE(bit_identical(dyn::follower_matrix(net, alpha, tau), A)) << "seed " << seed;
  }
}

TEST(GenerationIdentity, MarketInstanceUsesTheProductMatrices) {
  dyn::MarketSettings s;
  s.N = 3;
  s.m = 6;
  s.n_F = 400;
  s.num_edges = 1600;
  s.seed = 99;
  const dyn::MarketInstance inst = dyn::generate_market(s);
  const dyn::Network net = dyn::network_of(inst);
  const SpMat D = net.incidence(), W = net.edge_weights();
  const SpMat DF = net.incidence_followers(), DI = net.incidence_influencers();
  const SpMat LF = SpMat(DF * W * SpMat(DF.transpose()));
  SpMat A = -inst.tau * LF;
  for (Index i = 0; i < inst.n_F; ++i) A.coeffRef(i, i) += inst.alpha;
  A.makeCompressed();
  EXPECT_TRUE(bit_identical(inst.A_F, A));
  SpMat B = -inst.tau * SpMat(DF * W * SpMat(DI.transpose()));
  B.prune(0.0);
  EXPECT_TRUE(bit_identical(inst.B_F, B));
  EXPECT_TRUE(net.connected());
}

TEST(GenerationIdentity, NetworkReportsTheFirstBadEdge) {
  // Duplicate at 3 (of 1), self-loop at 4: the duplicate is reported.
  try {
    dyn::Network(5, 1, {{0, 1, 1.0}, {1, 2, 1.0}, {2, 3, 1.0}, {1, 0, 1.0}, {4, 4, 1.0}});
    FAIL() << "no throw";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("edge 3 = (0, 1, w = 1) is a duplicate"), std::string::npos) << e.what();
  }
  // Self-loop at 2 before the duplicate at 3.
  try {
    dyn::Network(5, 1, {{0, 1, 1.0}, {1, 2, 1.0}, {3, 3, 1.0}, {1, 0, 1.0}});
    FAIL() << "no throw";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("edge 2 = (3, 3, w = 1) is a self-loop"), std::string::npos) << e.what();
  }
  // Two duplicated pairs: the earlier second occurrence wins.
  try {
    dyn::Network(5, 1, {{2, 3, 1.0}, {0, 1, 1.0}, {1, 0, 2.0}, {3, 2, 1.0}});
    FAIL() << "no throw";
  } catch (const coevo::invalid_input& e) {
    EXPECT_NE(std::string(e.what()).find("edge 2 = (0, 1, w = 2) is a duplicate"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(dyn::Network(4, 0, {{0, 1, 1.0}, {2, 3, 1.0}}).connected());
  EXPECT_TRUE(dyn::Network(4, 1, {{0, 1, 1.0}, {2, 3, 1.0}, {1, 4, 1.0}, {2, 4, 1.0}}).connected());
}

}  // namespace
