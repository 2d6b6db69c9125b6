// The distributed network: every way of building it gives the one-process matrices.
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(MpiNetwork, MarketFilesRoundTrip) {
  auto s = small_settings(260, 21);
  s.generator = coevo::dynamics::Generator::Counter;
  const auto inst = coevo::dynamics::generate_market(s);
  const cd::DistributedMarket mk = cd::generate_market(s);
  const std::string prefix = scratch("market");
  cd::save_market(mk, prefix);
  const cd::DistributedMarket back = cd::load_market(prefix);
  EXPECT_EQ(max_abs_diff(back.net.gather_A(), inst.A_F), 0.0);
  EXPECT_EQ(max_abs_diff(back.net.gather_B(), inst.B_F), 0.0);
  EXPECT_EQ(back.N, inst.N);
  EXPECT_EQ(back.m, inst.m);
  EXPECT_EQ(back.alpha, inst.alpha);
  EXPECT_EQ(back.tau, inst.tau);
  EXPECT_EQ(back.seed, inst.seed);
  EXPECT_EQ(back.q, inst.q);
  EXPECT_EQ(back.r, inst.r);
  EXPECT_EQ(back.budget, inst.budget);
  EXPECT_EQ(back.iota, inst.iota);
  const cd::RowRange r = back.net.rows();
  EXPECT_EQ(back.xbar_local, inst.xbar.middleCols(r.begin, r.size()));
  EXPECT_EQ(back.xmax_local, inst.xmax.segment(r.begin, r.size()));
  EXPECT_THROW((void)cd::load_market(scratch("no_such_market")), coevo::invalid_input);
  const cd::DistributedMarket part = cd::partition(cd::generate_market(s), "auto");
  if (part.net.renumbered()) {
    EXPECT_THROW(cd::save_market(part, scratch("renumbered")), coevo::invalid_input);
  }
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

namespace {
// The original index of every row of a partitioned network, on every rank (row k of the whole
// renumbered network is original row result[k]).
std::vector<PetscInt> all_original_rows(const cd::DistributedNetwork& net) {
  const int P = cd::size(net.comm());
  std::vector<PetscInt> mine = net.original_rows();
  if (!net.renumbered())
    for (Index i = net.rows().begin; i < net.rows().end; ++i) mine.push_back(static_cast<PetscInt>(i));
  int cnt = static_cast<int>(mine.size());
  std::vector<int> counts(P), displs(P);
  MPI_Allgather(&cnt, 1, MPI_INT, counts.data(), 1, MPI_INT, net.comm());
  for (int p = 1; p < P; ++p) displs[p] = displs[p - 1] + counts[p - 1];
  std::vector<PetscInt> all(static_cast<std::size_t>(displs[P - 1] + counts[P - 1]));
  MPI_Allgatherv(mine.data(), cnt, MPIU_INT, all.data(), counts.data(), displs.data(), MPIU_INT, net.comm());
  return all;
}

long long total_ghosts(const cd::DistributedNetwork& net) {
  long long g = net.ghost_entries(), sum = 0;
  MPI_Allreduce(&g, &sum, 1, MPI_LONG_LONG, MPI_SUM, net.comm());
  return sum;
}
}  // namespace

// partition(): A' = Pi A Pi^T and B' = Pi B entry for entry, xbar and xmax carried along, a state
// vector maps back, and fewer ghost entries
TEST(MpiNetwork, PartitionRenumbersRowsConsistently) {
  const auto s = small_settings(500, 13);
  const auto inst = coevo::dynamics::generate_market(s);
  const cd::DistributedMarket g0 = cd::generate_market(s);
  const long long ghosts_before = total_ghosts(g0.net);
  const cd::DistributedMarket g = cd::partition(cd::generate_market(s), "auto");
  const std::vector<PetscInt> orig = all_original_rows(g.net);
  ASSERT_EQ(static_cast<Index>(orig.size()), inst.n_F);  // the same on every rank
  std::vector<PetscInt> sorted = orig;
  std::sort(sorted.begin(), sorted.end());
  for (Index i = 0; i < inst.n_F; ++i) ASSERT_EQ(sorted[static_cast<std::size_t>(i)], i);  // a permutation (the same on every rank)
  // Pi A Pi^T and Pi B written out here, compared bit for bit
  std::vector<Index> new_of(static_cast<std::size_t>(inst.n_F));
  for (std::size_t k = 0; k < orig.size(); ++k) new_of[static_cast<std::size_t>(orig[k])] = static_cast<Index>(k);
  std::vector<coevo::Triplet> ta, tb;
  for (Index j = 0; j < inst.A_F.outerSize(); ++j)
    for (SpMat::InnerIterator it(inst.A_F, j); it; ++it)
      ta.emplace_back(new_of[static_cast<std::size_t>(it.row())], new_of[static_cast<std::size_t>(it.col())], it.value());
  for (Index j = 0; j < inst.B_F.outerSize(); ++j)
    for (SpMat::InnerIterator it(inst.B_F, j); it; ++it)
      tb.emplace_back(new_of[static_cast<std::size_t>(it.row())], it.col(), it.value());
  SpMat PA(inst.n_F, inst.n_F), PB(inst.n_F, inst.m);
  PA.setFromTriplets(ta.begin(), ta.end());
  PB.setFromTriplets(tb.begin(), tb.end());
  EXPECT_EQ(max_abs_diff(g.net.gather_A(), PA), 0.0);
  EXPECT_EQ(max_abs_diff(g.net.gather_B(), PB), 0.0);
  const cd::RowRange r = g.net.rows();
  for (Index k = 0; k < r.size(); ++k) {
    const auto o = static_cast<Index>(orig[static_cast<std::size_t>(r.begin + k)]);
    EXPECT_EQ(g.xmax_local(k), inst.xmax(o));
    EXPECT_EQ(g.xbar_local.col(k), inst.xbar.col(o));
    EXPECT_EQ(g.net.B_local().row(k), coevo::Mat(inst.B_F).row(o));
  }
  EXPECT_EQ(g.q, inst.q);
  EXPECT_EQ(g.iota, inst.iota);
  // to_original / from_original: a vector with entry i = i in the original order
  cd::VecHandle v;
  EXPECT_EQ(MatCreateVecs(g0.net.A(), nullptr, v.out()), 0);
  for (Index i = g0.net.rows().begin; i < g0.net.rows().end; ++i)
    EXPECT_EQ(VecSetValue(v.get(), static_cast<PetscInt>(i), static_cast<double>(i), INSERT_VALUES), 0);
  EXPECT_EQ(VecAssemblyBegin(v.get()), 0);
  EXPECT_EQ(VecAssemblyEnd(v.get()), 0);
  const cd::VecHandle w = g.net.from_original(v.get());
  const PetscScalar* a = nullptr;
  EXPECT_EQ(VecGetArrayRead(w.get(), &a), 0);
  for (Index k = 0; k < r.size(); ++k) EXPECT_EQ(a[k], static_cast<double>(orig[static_cast<std::size_t>(r.begin + k)]));
  EXPECT_EQ(VecRestoreArrayRead(w.get(), &a), 0);
  const cd::VecHandle back = g.net.to_original(w.get());
  PetscBool same = PETSC_FALSE;
  EXPECT_EQ(VecEqual(back.get(), v.get(), &same), 0);
  EXPECT_TRUE(same);
  const long long ghosts_after = total_ghosts(g.net);
  if (g.net.renumbered()) {
    EXPECT_LT(ghosts_after, ghosts_before);
    if (cd::rank() == 0)
      std::printf("ghost entries over all ranks: %lld in contiguous blocks, %lld partitioned\n", ghosts_before,
                  ghosts_after);
  }
  EXPECT_THROW((void)cd::partition(cd::generate_market(s), "metis"), coevo::invalid_input);
}

// A graph of P disconnected rings with shuffled labels: a partition into the rings has no ghosts.
TEST(MpiNetwork, PartitionFindsTheComponents) {
  const int P = cd::size();
  const Index per = 120, n = per * P;
  std::vector<Index> label(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) label[static_cast<std::size_t>(i)] = (i * 7919) % n;  // gcd(7919, n) = 1
  std::vector<coevo::Triplet> t;
  for (Index c = 0; c < P; ++c)
    for (Index k = 0; k < per; ++k) {
      const Index i = label[static_cast<std::size_t>(c * per + k)];
      const Index j = label[static_cast<std::size_t>(c * per + (k + 1) % per)];
      t.emplace_back(i, j, 0.1);
      t.emplace_back(j, i, 0.1);
      t.emplace_back(i, i, 0.5);
    }
  SpMat A(n, n), B(n, 1);
  A.setFromTriplets(t.begin(), t.end());
  for (Index i = 0; i < n; ++i) B.insert(i, 0) = 1.0;
  auto net = cd::DistributedNetwork::from_local_copy(A, B);
  const long long before = total_ghosts(net);
  const auto part = cd::partition(std::move(net), "auto");
  const long long after = total_ghosts(part);
  if (P > 1 && part.renumbered()) {
    EXPECT_GT(before, 0);
    EXPECT_EQ(after, 0);
  }
}
