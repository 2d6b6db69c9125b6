// The follower network distributed by rows (issue 18, docs/distributed.md): A_F (n x n) and B_F
// (n x m) of paper eq:LTI_network as PETSc MPIAIJ matrices, rows in contiguous blocks (rank r of P
// owns rows [r n / P, (r + 1) n / P) up to PETSc's remainder rule, block_rows; partition()
// renumbers them by a graph partition, original_rows() maps back), and the market
// data each rank needs for its rows (targets xbar_i, bounds xmax) plus the small replicated part
// (q, r, budget, iota).
//
// Where an instance comes from:
//   from_local_copy(A, B)        every rank holds the same matrices and keeps its rows;
//   scatter(&A, &B) / nullptrs   only the root holds them; MPI_Scatterv sends each rank its rows;
//   load(file_A, file_B)         PETSc binary files (MatLoad; written by save, any P);
//   load_market(prefix)          a whole market in PETSc binary files (save_market, any P);
//   read_edge_lists(parts, ...)  partitioned edge lists (one file per part, any number of parts);
//   generate_market(settings)    the influencer-market generator, the same instance for every P
//                                and bit-identical to the one-process dynamics::generate_market
//                                with the same settings. Generator::Stream (the default) is
//                                sequential: each rank replays the whole stream and keeps its rows
//                                (generation time and peak memory do not shrink with P).
//                                Generator::Counter: each rank draws only its block of edge
//                                indices and its rows (O((n_F + |E|) / P) per rank, two exchanges).
#pragma once
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/distributed/petsc.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/market_generator.hpp"

namespace coevo::distributed {

/// Rows [begin, end) owned by one rank.
struct RowRange {
  Index begin = 0;
  Index end = 0;
  [[nodiscard]] Index size() const { return end - begin; }
};

/// PETSc's PETSC_DECIDE split of n rows over `size` ranks: n / size each, one more on the first
/// n % size ranks.
[[nodiscard]] RowRange block_rows(Index n, int rank, int size);

/// Local rows in compressed sparse row form (0-based global column indices).
struct LocalRows {
  std::vector<PetscInt> ptr{0};  ///< size rows + 1
  std::vector<PetscInt> col;
  std::vector<PetscScalar> val;
};

class DistributedNetwork {
 public:
  DistributedNetwork() = default;
  DistributedNetwork(DistributedNetwork&&) noexcept = default;
  DistributedNetwork& operator=(DistributedNetwork&&) noexcept = default;

  /// Every rank holds the same A (n x n) and B (n x m) and keeps its rows. Throws invalid_input
  /// on bad sizes or non-finite entries.
  static DistributedNetwork from_local_copy(const SpMat& A, const SpMat& B, MPI_Comm comm = PETSC_COMM_WORLD);
  /// Only `root` holds A and B (the others pass nullptr); each rank receives its rows.
  static DistributedNetwork scatter(const SpMat* A, const SpMat* B, MPI_Comm comm = PETSC_COMM_WORLD,
                                    int root = 0);
  /// From this rank's rows of A and B (rows = block_rows(n, rank, size)).
  static DistributedNetwork from_local_rows(MPI_Comm comm, Index n, Index m, LocalRows A_rows, LocalRows B_rows);
  /// PETSc binary files (MatLoad), any number of ranks; A square, B with as many rows.
  static DistributedNetwork load(const std::string& path_A, const std::string& path_B,
                                 MPI_Comm comm = PETSC_COMM_WORLD);
  /// Writes A and B as PETSc binary files (MatView), readable by load() with any P.
  void save(const std::string& path_A, const std::string& path_B) const;

  [[nodiscard]] PMat A() const { return m_A.get(); }
  [[nodiscard]] PMat B() const { return m_B.get(); }
  /// |A| entrywise (the rounding allowances of the residuals).
  [[nodiscard]] PMat abs_A() const { return m_absA.get(); }
  [[nodiscard]] Index n() const { return m_n; }
  [[nodiscard]] Index m() const { return m_m; }
  [[nodiscard]] RowRange rows() const { return m_rows; }
  [[nodiscard]] MPI_Comm comm() const { return m_comm; }
  /// This rank's rows of B as a dense rows().size() x m block.
  [[nodiscard]] const coevo::Mat& B_local() const { return m_B_local; }
  /// Largest number of stored entries in a row of A, over all ranks.
  [[nodiscard]] Index max_row_terms() const { return m_max_row_terms; }
  /// Stored entries of A and B, over all ranks.
  [[nodiscard]] double nnz_A() const { return m_nnz_A; }
  /// Ghost entries of this rank: the columns of A outside its rows (values received per MatMult).
  [[nodiscard]] Index ghost_entries() const { return m_ghosts; }

  /// After partition(): the global index, in the order the network was built in, of each local
  /// row (local row k is original row original_rows()[k]); empty when the rows were not renumbered.
  [[nodiscard]] const std::vector<PetscInt>& original_rows() const { return m_original; }
  [[nodiscard]] bool renumbered() const { return m_renumbered; }
  /// Collective: v (this network's row layout) as a Vec in the original order, contiguous blocks
  /// (block_rows); from_original the other way. Copies when the rows were not renumbered.
  [[nodiscard]] VecHandle to_original(PVec v) const;
  [[nodiscard]] VecHandle from_original(PVec v) const;

  /// Collective: a rigorous upper bound on rho(|A|) >= rho(A), the Collatz-Wielandt bound
  /// max_i (|A| x)_i / x_i for x > 0 (rounded up), x from power steps with |A| + I from x = 1
  /// (Gershgorin's max row sum is x = 1). Stops at the first bound below `target` or after
  /// `max_steps` steps; returns the smallest bound seen.
  [[nodiscard]] double perron_bound(double target, int max_steps = 200) const;

  /// A and B gathered on every rank (tests and small instances only: n x n sparse per rank).
  [[nodiscard]] SpMat gather_A() const;
  [[nodiscard]] SpMat gather_B() const;

 private:
  friend DistributedNetwork partition(DistributedNetwork net, const std::string& type);
  void finish();  // |A|, B_local, max_row_terms from the assembled A and B
  MPI_Comm m_comm = MPI_COMM_NULL;
  Index m_n = 0, m_m = 0;
  RowRange m_rows;
  MatHandle m_A, m_B, m_absA;
  coevo::Mat m_B_local;
  Index m_max_row_terms = 0;
  double m_nnz_A = 0.0;
  Index m_ghosts = 0;
  std::vector<PetscInt> m_original;
  bool m_renumbered = false;  // the same on every rank (a part can be empty)
};

/// The row partitioning types partition() accepts: "none" (the given order, contiguous blocks),
/// "auto" (ptscotch where this PETSc has it, else parmetis, else none) and PETSc's
/// MatPartitioning types built into this PETSc ("ptscotch", "parmetis", "average",
/// "hierarch", "current", ...; Debian 12's PETSc has PT-Scotch, not ParMETIS).
[[nodiscard]] std::vector<std::string> partition_types();
/// "auto" resolved for this PETSc and P ranks ("none" when P = 1); throws invalid_input naming
/// the accepted types otherwise.
[[nodiscard]] std::string resolve_partition_type(const std::string& type, int P);

/// Collective: the same network with its rows renumbered so that each rank owns one part of a
/// partition of A's graph (PETSc MatPartitioning of `type`, one part per rank, rows of a part in
/// their original order): A' = Pi A Pi^T, B' = Pi B. Cuts the ghost entries of each product; the
/// design's answers do not depend on the order, a state Vec maps back by to_original. PETSc
/// options -mat_partitioning_* apply. Throws invalid_input on an unknown type or a network that
/// was renumbered already.
[[nodiscard]] DistributedNetwork partition(DistributedNetwork net, const std::string& type);

/// The influencer market distributed: the network plus, for this rank's followers, the targets
/// and bounds, and the replicated firm/influencer data.
struct DistributedMarket {
  DistributedNetwork net;
  Index N = 0;  ///< firms
  Index m = 0;  ///< influencers
  double alpha = 0.0, tau = 0.0;
  std::uint64_t seed = 0;
  coevo::Vec q, r, budget, iota;  ///< as in dynamics::MarketInstance (replicated)
  coevo::Mat xbar_local;          ///< N x rows().size(): this rank's columns of xbar
  coevo::Vec xmax_local;          ///< this rank's entries of xmax
};

/// Collective: partition(market.net, type) with the targets xbar and bounds xmax carried along.
[[nodiscard]] DistributedMarket partition(DistributedMarket market, const std::string& type);

/// Collective: writes the market as PREFIX.A.petsc, PREFIX.B.petsc (DistributedNetwork::save),
/// PREFIX.x.petsc (PETSc binary: xmax, then the N rows of xbar, as Vecs) and PREFIX.market (text,
/// rank 0: N, m, alpha, tau, seed, q, r, budget, iota, the reals as hexadecimal floats, exact).
/// load_market reads them back on any number of ranks (MatLoad / VecLoad in parallel), entry for
/// entry. Throws invalid_input for a renumbered market (save it before partition()) or a file that
/// cannot be read, naming it.
void save_market(const DistributedMarket& market, const std::string& prefix);
[[nodiscard]] DistributedMarket load_market(const std::string& prefix, MPI_Comm comm = PETSC_COMM_WORLD);

/// Every rank holds `inst` and keeps its part.
[[nodiscard]] DistributedMarket distribute(const dynamics::MarketInstance& inst, MPI_Comm comm = PETSC_COMM_WORLD);
/// Only `root` holds the instance (the others pass nullptr).
[[nodiscard]] DistributedMarket scatter_market(const dynamics::MarketInstance* inst,
                                               MPI_Comm comm = PETSC_COMM_WORLD, int root = 0);
/// The generator (see the file comment): identical to dynamics::generate_market(s) for every P;
/// s.generator == Generator::Counter draws each rank's part only (generate_counter_market).
[[nodiscard]] DistributedMarket generate_market(const dynamics::MarketSettings& s, MPI_Comm comm = PETSC_COMM_WORLD);
/// The counter generator on the ranks of comm (whatever s.generator says).
[[nodiscard]] DistributedMarket generate_counter_market(const dynamics::MarketSettings& s,
                                                        MPI_Comm comm = PETSC_COMM_WORLD);

/// Partitioned edge lists: part files, each line `i j [w]` (0-based nodes of the whole graph,
/// followers 0..n_F-1, influencers n_F..n_F+m-1, weight 1 when omitted; `#` starts a comment).
/// Part k is read by rank k mod P; entries are sent to the ranks owning their rows (PETSc's
/// stash). A_F = alpha I - tau L_F and B_F = tau W_FI (eq:LTI_network) with the given tau.
/// Throws coevo::parse_error naming the file and line; invalid_input on an influencer-influencer
/// edge or an index out of range.
[[nodiscard]] DistributedNetwork read_edge_lists(const std::vector<std::string>& parts, Index n_F, Index m,
                                                 double alpha, double tau, MPI_Comm comm = PETSC_COMM_WORLD);

}  // namespace coevo::distributed
