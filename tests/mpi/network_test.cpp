// The distributed network: every way of building it gives the one-process matrices.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "coevo/core/errors.hpp"
#include "coevo/distributed/network.hpp"
#include "coevo/dynamics/market_generator.hpp"

namespace cd = coevo::distributed;
using coevo::Index;
using coevo::SpMat;

namespace {

coevo::dynamics::MarketSettings small_settings(Index n_F = 300, std::uint64_t seed = 7) {
  coevo::dynamics::MarketSettings s;
  s.N = 4;
  s.m = 3;
  s.n_F = n_F;
  s.num_edges = 4 * n_F;
  s.seed = seed;
  return s;
}

double max_abs_diff(const SpMat& a, const SpMat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  const SpMat d = a - b;
  double w = 0.0;
  for (Index k = 0; k < d.nonZeros(); ++k) w = std::max(w, std::abs(d.valuePtr()[k]));
  return w;
}

std::string scratch(const std::string& name) {
  // one name for all ranks (rank 0 writes, every rank reads)
  return std::string(::testing::TempDir()) + "coevo_mpi_" + std::to_string(cd::size()) + "_" + name;
}

}  // namespace

TEST(MpiNetwork, BlockRowsCoverEveryRowOnce) {
  for (Index n : {1, 2, 7, 100, 101})
    for (int P : {1, 2, 3, 4, 7}) {
      Index next = 0;
      for (int r = 0; r < P; ++r) {
        const cd::RowRange rr = cd::block_rows(n, r, P);
        EXPECT_EQ(rr.begin, next);
        EXPECT_GE(rr.size(), n / P);
        EXPECT_LE(rr.size(), n / P + 1);
        next = rr.end;
      }
      EXPECT_EQ(next, n);
    }
}

TEST(MpiNetwork, LocalCopyScatterAndGeneratorGiveTheOneProcessMatrices) {
  const auto s = small_settings();
  const auto inst = coevo::dynamics::generate_market(s);
  const cd::DistributedNetwork a = cd::DistributedNetwork::from_local_copy(inst.A_F, inst.B_F);
  const cd::DistributedNetwork b =
      cd::DistributedNetwork::scatter(cd::rank() == 0 ? &inst.A_F : nullptr, cd::rank() == 0 ? &inst.B_F : nullptr);
  const cd::DistributedMarket g = cd::generate_market(s);
  for (const cd::DistributedNetwork* net : {&a, &b, &g.net}) {
    EXPECT_EQ(net->n(), inst.n_F);
    EXPECT_EQ(net->m(), inst.m);
    EXPECT_EQ(max_abs_diff(net->gather_A(), inst.A_F), 0.0);  // bit for bit
    EXPECT_EQ(max_abs_diff(net->gather_B(), inst.B_F), 0.0);
    const cd::RowRange r = net->rows();
    EXPECT_EQ(net->B_local(), coevo::Mat(inst.B_F).middleRows(r.begin, r.size()));
  }
  EXPECT_EQ(g.q, inst.q);
  EXPECT_EQ(g.budget, inst.budget);
  EXPECT_EQ(g.xbar_local, inst.xbar.middleCols(g.net.rows().begin, g.net.rows().size()));
  const cd::DistributedMarket sc = cd::scatter_market(cd::rank() == 0 ? &inst : nullptr);
  EXPECT_EQ(sc.r, inst.r);
  EXPECT_EQ(sc.iota, inst.iota);
  EXPECT_EQ(sc.tau, inst.tau);
  EXPECT_EQ(sc.xbar_local, g.xbar_local);
  EXPECT_EQ(sc.xmax_local, g.xmax_local);
}

TEST(MpiNetwork, BinaryFilesRoundTrip) {
  const auto inst = coevo::dynamics::generate_market(small_settings(150, 3));
  const auto net = cd::DistributedNetwork::from_local_copy(inst.A_F, inst.B_F);
  const std::string fa = scratch("A.petsc"), fb = scratch("B.petsc");
  net.save(fa, fb);
  const auto back = cd::DistributedNetwork::load(fa, fb);
  EXPECT_EQ(max_abs_diff(back.gather_A(), inst.A_F), 0.0);
  EXPECT_EQ(max_abs_diff(back.gather_B(), inst.B_F), 0.0);
  EXPECT_THROW((void)cd::DistributedNetwork::load(scratch("missing"), fb), coevo::invalid_input);
}

TEST(MpiNetwork, PartitionedEdgeListsGiveEqLtiNetwork) {
  const auto inst = coevo::dynamics::generate_market(small_settings(200, 11));
  const int parts = 3;  // any number of parts, independent of P
  std::vector<std::string> files;
  for (int k = 0; k < parts; ++k) files.push_back(scratch("edges." + std::to_string(k)));
  if (cd::rank() == 0) {
    std::vector<std::ofstream> out;
    for (const auto& f : files) out.emplace_back(f);
    out[0] << "# follower-follower, then follower-influencer edges\n";
    std::size_t e = 0;
    for (const auto& [i, j] : inst.edges) out[e++ % parts] << i << ' ' << j << '\n';
    for (int h = 0; h < inst.W_FI.outerSize(); ++h)
      for (SpMat::InnerIterator it(inst.W_FI, h); it; ++it)
        out[e++ % parts] << it.row() << ' ' << inst.n_F + h << ' ' << it.value() << '\n';
  }
  MPI_Barrier(PETSC_COMM_WORLD);
  const auto net = cd::read_edge_lists(files, inst.n_F, inst.m, inst.alpha, inst.tau);
  // the sums are taken in another order than follower_matrix: equal to rounding
  EXPECT_LE(max_abs_diff(net.gather_A(), inst.A_F), 1e-14);
  EXPECT_EQ(max_abs_diff(net.gather_B(), inst.B_F), 0.0);
  if (cd::rank() == 0) {
    std::ofstream(files[0]) << "0 " << inst.n_F << " 1\n" << inst.n_F << ' ' << inst.n_F + 1 << "\n";
  }
  MPI_Barrier(PETSC_COMM_WORLD);
  // an influencer-influencer edge (read by rank 0) is reported on every rank
  bool threw = false;
  try {
    (void)cd::read_edge_lists({files[0]}, inst.n_F, inst.m, inst.alpha, inst.tau);
  } catch (const coevo::invalid_input& e) {
    threw = std::string(e.what()).find("influencer-influencer") != std::string::npos;
  }
  EXPECT_TRUE(threw);
}
