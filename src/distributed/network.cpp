// The follower network distributed by rows (docs/distributed.md).
#include "coevo/distributed/network.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "coevo/core/errors.hpp"
#include "coevo/linalg/rounding.hpp"

namespace coevo::distributed {
namespace {

using RowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// Rows [r.begin, r.end) of a row-major matrix in CSR with global column indices.
LocalRows rows_of(const RowMajor& M, RowRange r) {
  LocalRows out;
  out.ptr.reserve(static_cast<std::size_t>(r.size()) + 1);
  for (Index i = r.begin; i < r.end; ++i) {
    for (RowMajor::InnerIterator it(M, i); it; ++it) {
      out.col.push_back(static_cast<PetscInt>(it.col()));
      out.val.push_back(it.value());
    }
    out.ptr.push_back(static_cast<PetscInt>(out.col.size()));
  }
  return out;
}

void require_finite(const SpMat& M, const char* name) {
  for (Index k = 0; k < M.nonZeros(); ++k)
    if (!std::isfinite(M.valuePtr()[k])) throw invalid_input(std::string(name) + " has a non-finite entry");
}

void check_sizes(const SpMat& A, const SpMat& B) {
  if (A.rows() != A.cols() || A.rows() < 1)
    throw invalid_input("distributed network: A must be square and non-empty, got " + std::to_string(A.rows()) +
                        " x " + std::to_string(A.cols()));
  if (B.rows() != A.rows() || B.cols() < 1)
    throw invalid_input("distributed network: B must have " + std::to_string(A.rows()) +
                        " rows and >= 1 column, got " + std::to_string(B.rows()) + " x " + std::to_string(B.cols()));
  require_finite(A, "distributed network: A");
  require_finite(B, "distributed network: B");
}

MatHandle create_from_rows(MPI_Comm comm, Index local_rows, Index local_cols, Index n, Index ncols,
                           LocalRows& rows) {
  MatHandle M;
  check(MatCreateMPIAIJWithArrays(comm, static_cast<PetscInt>(local_rows), static_cast<PetscInt>(local_cols),
                                  static_cast<PetscInt>(n), static_cast<PetscInt>(ncols), rows.ptr.data(),
                                  rows.col.data(), rows.val.data(), M.out()),
        "MatCreateMPIAIJWithArrays");
  return M;
}

// Sends each rank its part of a root-held CSR (counts then entries).
LocalRows scatter_rows(const RowMajor* M, Index n, MPI_Comm comm, int root) {
  const int P = size(comm), me = rank(comm);
  std::vector<int> row_counts(P), row_displs(P), nz_counts(P), nz_displs(P);
  std::vector<PetscInt> row_nnz;
  if (me == root) {
    row_nnz.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) row_nnz[static_cast<std::size_t>(i)] = static_cast<PetscInt>(M->outerIndexPtr()[i + 1] - M->outerIndexPtr()[i]);
    for (int p = 0; p < P; ++p) {
      const RowRange r = block_rows(n, p, P);
      row_counts[p] = static_cast<int>(r.size());
      row_displs[p] = static_cast<int>(r.begin);
      nz_displs[p] = M->outerIndexPtr()[r.begin];
      nz_counts[p] = M->outerIndexPtr()[r.end] - M->outerIndexPtr()[r.begin];
    }
  }
  const RowRange mine = block_rows(n, me, P);
  std::vector<PetscInt> my_nnz(static_cast<std::size_t>(mine.size()));
  MPI_Scatterv(row_nnz.data(), row_counts.data(), row_displs.data(), MPIU_INT, my_nnz.data(),
               static_cast<int>(mine.size()), MPIU_INT, root, comm);
  LocalRows out;
  for (PetscInt c : my_nnz) out.ptr.push_back(out.ptr.back() + c);
  out.col.resize(static_cast<std::size_t>(out.ptr.back()));
  out.val.resize(static_cast<std::size_t>(out.ptr.back()));
  std::vector<PetscInt> cols;
  if (me == root) cols.assign(M->innerIndexPtr(), M->innerIndexPtr() + M->nonZeros());
  MPI_Scatterv(cols.data(), nz_counts.data(), nz_displs.data(), MPIU_INT, out.col.data(),
               static_cast<int>(out.col.size()), MPIU_INT, root, comm);
  MPI_Scatterv(me == root ? M->valuePtr() : nullptr, nz_counts.data(), nz_displs.data(), MPIU_SCALAR,
               out.val.data(), static_cast<int>(out.val.size()), MPIU_SCALAR, root, comm);
  return out;
}

// Errors found on some ranks become the same exception on every rank (so no rank is left
// waiting in a collective call): the message of the lowest failing rank, kind 1 = invalid_input,
// 2 = parse_error.
void agree_on_error(MPI_Comm comm, int kind, const std::string& message) {
  const int me = rank(comm);
  int mine[2] = {kind != 0 ? 1 : 0, kind != 0 ? me : size(comm)};
  int any = 0, first = 0;
  MPI_Allreduce(&mine[0], &any, 1, MPI_INT, MPI_MAX, comm);
  if (any == 0) return;
  MPI_Allreduce(&mine[1], &first, 1, MPI_INT, MPI_MIN, comm);
  int info[2] = {kind, static_cast<int>(message.size())};
  MPI_Bcast(info, 2, MPI_INT, first, comm);
  std::string text(static_cast<std::size_t>(info[1]), ' ');
  if (me == first) text = message;
  MPI_Bcast(text.data(), info[1], MPI_CHAR, first, comm);
  if (me != first) text += " (reported by rank " + std::to_string(first) + ")";
  if (info[0] == 2) throw parse_error(text);
  throw invalid_input(text);
}

}  // namespace

RowRange block_rows(Index n, int rank, int size) {
  const Index q = n / size, rem = n % size;
  const Index begin = rank * q + std::min<Index>(rank, rem);
  return {begin, begin + q + (rank < rem ? 1 : 0)};
}

DistributedNetwork DistributedNetwork::from_local_rows(MPI_Comm comm, Index n, Index m, LocalRows A_rows,
                                                       LocalRows B_rows) {
  DistributedNetwork d;
  d.m_comm = comm;
  d.m_n = n;
  d.m_m = m;
  d.m_rows = block_rows(n, rank(comm), size(comm));
  const Index nl = d.m_rows.size();
  if (static_cast<Index>(A_rows.ptr.size()) != nl + 1 || static_cast<Index>(B_rows.ptr.size()) != nl + 1)
    throw invalid_input("DistributedNetwork::from_local_rows: expected " + std::to_string(nl) + " local rows");
  d.m_A = create_from_rows(comm, nl, nl, n, n, A_rows);
  d.m_B = create_from_rows(comm, nl, PETSC_DECIDE, n, m, B_rows);
  d.finish();
  return d;
}

DistributedNetwork DistributedNetwork::from_local_copy(const SpMat& A, const SpMat& B, MPI_Comm comm) {
  check_sizes(A, B);
  const RowRange r = block_rows(A.rows(), rank(comm), size(comm));
  const RowMajor Ar(A), Br(B);
  return from_local_rows(comm, A.rows(), B.cols(), rows_of(Ar, r), rows_of(Br, r));
}

DistributedNetwork DistributedNetwork::scatter(const SpMat* A, const SpMat* B, MPI_Comm comm, int root) {
  const int me = rank(comm);
  long long dims[2] = {0, 0};
  RowMajor Ar, Br;
  int kind = 0;
  std::string err;
  if (me == root) {
    try {
      if (A == nullptr || B == nullptr) throw invalid_input("DistributedNetwork::scatter: the root must pass A and B");
      check_sizes(*A, *B);
    } catch (const invalid_input& e) {
      kind = 1;
      err = e.what();
    }
  }
  agree_on_error(comm, kind, err);
  if (me == root) {
    Ar = RowMajor(*A);
    Br = RowMajor(*B);
    Ar.makeCompressed();
    Br.makeCompressed();
    dims[0] = A->rows();
    dims[1] = B->cols();
  }
  MPI_Bcast(dims, 2, MPI_LONG_LONG, root, comm);
  const Index n = static_cast<Index>(dims[0]), m = static_cast<Index>(dims[1]);
  LocalRows a = scatter_rows(me == root ? &Ar : nullptr, n, comm, root);
  LocalRows b = scatter_rows(me == root ? &Br : nullptr, n, comm, root);
  return from_local_rows(comm, n, m, std::move(a), std::move(b));
}

DistributedNetwork DistributedNetwork::load(const std::string& path_A, const std::string& path_B, MPI_Comm comm) {
  DistributedNetwork d;
  d.m_comm = comm;
  for (int k = 0; k < 2; ++k) {
    const std::string& path = k == 0 ? path_A : path_B;
    if (!std::ifstream(path)) throw invalid_input("DistributedNetwork::load: cannot open '" + path + "'");
    Handle<PetscViewer, PetscViewerDestroy> viewer;
    check(PetscViewerBinaryOpen(comm, path.c_str(), FILE_MODE_READ, viewer.out()), "PetscViewerBinaryOpen");
    MatHandle M;
    check(MatCreate(comm, M.out()), "MatCreate");
    check(MatSetType(M.get(), MATAIJ), "MatSetType");
    // PETSC_DECIDE local sizes: PetscSplitOwnership, the same split as block_rows
    check(MatLoad(M.get(), viewer.get()), ("MatLoad '" + path + "'").c_str());
    PetscInt gr = 0, gc = 0;
    check(MatGetSize(M.get(), &gr, &gc), "MatGetSize");
    if (k == 0) {
      if (gr != gc || gr < 1)
        throw invalid_input("DistributedNetwork::load: '" + path + "' must hold a square matrix, got " +
                            std::to_string(gr) + " x " + std::to_string(gc));
      d.m_n = gr;
      d.m_rows = block_rows(d.m_n, rank(comm), size(comm));
      PetscInt lo = 0, hi = 0;
      check(MatGetOwnershipRange(M.get(), &lo, &hi), "MatGetOwnershipRange");
      if (lo != d.m_rows.begin || hi != d.m_rows.end) throw petsc_error("DistributedNetwork::load: unexpected row split");
    }
    if (k == 1) {
      if (gr != d.m_n) throw invalid_input("DistributedNetwork::load: '" + path + "' has " + std::to_string(gr) +
                                           " rows, A has " + std::to_string(d.m_n));
      d.m_m = gc;
      d.m_B = std::move(M);
    } else {
      d.m_A = std::move(M);
    }
  }
  d.finish();
  return d;
}

void DistributedNetwork::save(const std::string& path_A, const std::string& path_B) const {
  for (int k = 0; k < 2; ++k) {
    Handle<PetscViewer, PetscViewerDestroy> viewer;
    const std::string& path = k == 0 ? path_A : path_B;
    check(PetscViewerBinaryOpen(m_comm, path.c_str(), FILE_MODE_WRITE, viewer.out()),
          ("PetscViewerBinaryOpen '" + path + "'").c_str());
    check(MatView(k == 0 ? m_A.get() : m_B.get(), viewer.get()), "MatView");
  }
}

void DistributedNetwork::finish() {
  const Index nl = m_rows.size();
  LocalRows abs;
  long long my_max = 0;
  double my_nnz = 0.0;
  for (Index i = m_rows.begin; i < m_rows.end; ++i) {
    PetscInt nc = 0;
    const PetscInt* cols = nullptr;
    const PetscScalar* vals = nullptr;
    check(MatGetRow(m_A.get(), static_cast<PetscInt>(i), &nc, &cols, &vals), "MatGetRow");
    for (PetscInt k = 0; k < nc; ++k) {
      if (!std::isfinite(vals[k])) throw invalid_input("distributed network: A has a non-finite entry in row " + std::to_string(i));
      abs.col.push_back(cols[k]);
      abs.val.push_back(std::abs(vals[k]));
    }
    abs.ptr.push_back(static_cast<PetscInt>(abs.col.size()));
    my_max = std::max<long long>(my_max, nc);
    my_nnz += nc;
    check(MatRestoreRow(m_A.get(), static_cast<PetscInt>(i), &nc, &cols, &vals), "MatRestoreRow");
  }
  m_absA = create_from_rows(m_comm, nl, nl, m_n, m_n, abs);
  m_B_local = coevo::Mat::Zero(nl, m_m);
  for (Index i = m_rows.begin; i < m_rows.end; ++i) {
    PetscInt nc = 0;
    const PetscInt* cols = nullptr;
    const PetscScalar* vals = nullptr;
    check(MatGetRow(m_B.get(), static_cast<PetscInt>(i), &nc, &cols, &vals), "MatGetRow");
    for (PetscInt k = 0; k < nc; ++k) m_B_local(i - m_rows.begin, cols[k]) += vals[k];
    check(MatRestoreRow(m_B.get(), static_cast<PetscInt>(i), &nc, &cols, &vals), "MatRestoreRow");
  }
  if (!m_B_local.allFinite()) throw invalid_input("distributed network: B has a non-finite entry");
  long long gmax = 0;
  MPI_Allreduce(&my_max, &gmax, 1, MPI_LONG_LONG, MPI_MAX, m_comm);
  MPI_Allreduce(&my_nnz, &m_nnz_A, 1, MPI_DOUBLE, MPI_SUM, m_comm);
  m_max_row_terms = static_cast<Index>(gmax);
  PMat Ad = nullptr, Ao = nullptr;
  const PetscInt* colmap = nullptr;
  PetscInt ghost_rows = 0, ghosts = 0;
  if (size(m_comm) > 1) {
    check(MatMPIAIJGetSeqAIJ(m_A.get(), &Ad, &Ao, &colmap), "MatMPIAIJGetSeqAIJ");
    check(MatGetSize(Ao, &ghost_rows, &ghosts), "MatGetSize");
  }
  m_ghosts = static_cast<Index>(ghosts);
}

double DistributedNetwork::perron_bound(double target, int max_steps) const {
  // Collatz-Wielandt: for x > 0, rho(|A|) <= max_i (|A| x)_i / x_i, and rho(A) <= rho(|A|).
  // fl(|A| x)_i sums at most max_row_terms nonnegative terms: the exact sum is at most
  // fl / (1 - gamma_k); with the quotient's rounding, one factor 1 + gamma_{k+2} covers both.
  const double inflate = 1.0 + linalg::gamma_k(static_cast<double>(m_max_row_terms) + 2.0);
  VecHandle x, y;
  check(MatCreateVecs(m_absA.get(), x.out(), y.out()), "MatCreateVecs");
  check(VecSet(x.get(), 1.0), "VecSet");
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= max_steps; ++k) {
    check(MatMult(m_absA.get(), x.get(), y.get()), "MatMult");
    const PetscScalar* xa = nullptr;
    const PetscScalar* ya = nullptr;
    check(VecGetArrayRead(x.get(), &xa), "VecGetArrayRead");
    check(VecGetArrayRead(y.get(), &ya), "VecGetArrayRead");
    double local = 0.0;
    for (Index i = 0; i < m_rows.size(); ++i) local = std::max(local, ya[i] / xa[i]);
    check(VecRestoreArrayRead(y.get(), &ya), "VecRestoreArrayRead");
    check(VecRestoreArrayRead(x.get(), &xa), "VecRestoreArrayRead");
    double global = 0.0;
    MPI_Allreduce(&local, &global, 1, MPI_DOUBLE, MPI_MAX, m_comm);
    best = std::min(best, global * inflate);
    if (best < target || k == max_steps) break;
    // x <- (|A| + I) x / max: stays > 0 (>= x / max), the Perron vector of |A| in the limit
    check(VecAXPY(y.get(), 1.0, x.get()), "VecAXPY");
    PetscReal mx = 0;
    check(VecMax(y.get(), nullptr, &mx), "VecMax");
    check(VecScale(y.get(), 1.0 / mx), "VecScale");
    std::swap(x, y);
  }
  return best;
}

namespace {
SpMat gather(PMat M, Index rows, Index cols, MPI_Comm comm) {
  std::vector<double> mine;  // (i, j, v) triples
  PetscInt lo = 0, hi = 0;
  check(MatGetOwnershipRange(M, &lo, &hi), "MatGetOwnershipRange");
  for (PetscInt i = lo; i < hi; ++i) {
    PetscInt nc = 0;
    const PetscInt* c = nullptr;
    const PetscScalar* v = nullptr;
    check(MatGetRow(M, i, &nc, &c, &v), "MatGetRow");
    for (PetscInt k = 0; k < nc; ++k) {
      mine.push_back(i);
      mine.push_back(c[k]);
      mine.push_back(v[k]);
    }
    check(MatRestoreRow(M, i, &nc, &c, &v), "MatRestoreRow");
  }
  const int P = size(comm);
  int cnt = static_cast<int>(mine.size());
  std::vector<int> counts(P), displs(P);
  MPI_Allgather(&cnt, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  int tot = 0;
  for (int p = 0; p < P; ++p) {
    displs[p] = tot;
    tot += counts[p];
  }
  std::vector<double> all(static_cast<std::size_t>(tot));
  MPI_Allgatherv(mine.data(), cnt, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, comm);
  std::vector<Triplet> t;
  for (std::size_t k = 0; k + 2 < all.size(); k += 3)
    t.emplace_back(static_cast<int>(all[k]), static_cast<int>(all[k + 1]), all[k + 2]);
  SpMat S(rows, cols);
  S.setFromTriplets(t.begin(), t.end());
  return S;
}
}  // namespace

SpMat DistributedNetwork::gather_A() const { return gather(m_A.get(), m_n, m_n, m_comm); }
SpMat DistributedNetwork::gather_B() const { return gather(m_B.get(), m_n, m_m, m_comm); }

// ---- the market --------------------------------------------------------------------------

namespace {
DistributedMarket market_part(const dynamics::MarketInstance& inst, DistributedNetwork net) {
  DistributedMarket d;
  const RowRange r = net.rows();
  d.net = std::move(net);
  d.N = inst.N;
  d.m = inst.m;
  d.alpha = inst.alpha;
  d.tau = inst.tau;
  d.seed = inst.seed;
  d.q = inst.q;
  d.r = inst.r;
  d.budget = inst.budget;
  d.iota = inst.iota;
  d.xbar_local = inst.xbar.middleCols(r.begin, r.size());
  d.xmax_local = inst.xmax.segment(r.begin, r.size());
  return d;
}
}  // namespace

DistributedMarket distribute(const dynamics::MarketInstance& inst, MPI_Comm comm) {
  inst.validate();
  return market_part(inst, DistributedNetwork::from_local_copy(inst.A_F, inst.B_F, comm));
}

DistributedMarket generate_market(const dynamics::MarketSettings& s, MPI_Comm comm) {
  if (s.generator == dynamics::Generator::Counter) return generate_counter_market(s, comm);
  // The generator's stream is sequential (random_connected_graph, then the samples and the
  // firms): each rank replays it whole and keeps its rows, so the instance is the same for any P.
  const dynamics::MarketInstance inst = dynamics::generate_market(s);
  return distribute(inst, comm);
}

DistributedMarket scatter_market(const dynamics::MarketInstance* inst, MPI_Comm comm, int root) {
  const int me = rank(comm);
  int kind = 0;
  std::string err;
  if (me == root) {
    try {
      if (inst == nullptr) throw invalid_input("scatter_market: the root must pass the instance");
      inst->validate();
    } catch (const invalid_input& e) {
      kind = 1;
      err = e.what();
    }
  }
  agree_on_error(comm, kind, err);
  DistributedNetwork net = DistributedNetwork::scatter(me == root ? &inst->A_F : nullptr,
                                                       me == root ? &inst->B_F : nullptr, comm, root);
  DistributedMarket d;
  const RowRange r = net.rows();
  d.net = std::move(net);
  double sc[3] = {0, 0, 0};
  long long dims[3] = {0, 0, 0};
  if (me == root) {
    sc[0] = inst->alpha;
    sc[1] = inst->tau;
    dims[0] = inst->N;
    dims[1] = inst->m;
    dims[2] = static_cast<long long>(inst->seed);
  }
  MPI_Bcast(sc, 3, MPI_DOUBLE, root, comm);
  MPI_Bcast(dims, 3, MPI_LONG_LONG, root, comm);
  d.alpha = sc[0];
  d.tau = sc[1];
  d.N = static_cast<Index>(dims[0]);
  d.m = static_cast<Index>(dims[1]);
  d.seed = static_cast<std::uint64_t>(dims[2]);
  auto bcast = [&](coevo::Vec& v, const coevo::Vec* src, Index len) {
    v.resize(len);
    if (me == root) v = *src;
    MPI_Bcast(v.data(), static_cast<int>(len), MPI_DOUBLE, root, comm);
  };
  bcast(d.q, me == root ? &inst->q : nullptr, d.N);
  bcast(d.r, me == root ? &inst->r : nullptr, d.N);
  bcast(d.budget, me == root ? &inst->budget : nullptr, d.N);
  bcast(d.iota, me == root ? &inst->iota : nullptr, d.m);
  // xbar (N x n, column-major: column j holds follower j) and xmax, by rows of the network
  const int P = size(comm);
  const Index n = d.net.n();
  std::vector<int> cnt(P), dsp(P), cntx(P), dspx(P);
  for (int p = 0; p < P; ++p) {
    const RowRange rp = block_rows(n, p, P);
    cnt[p] = static_cast<int>(rp.size() * d.N);
    dsp[p] = static_cast<int>(rp.begin * d.N);
    cntx[p] = static_cast<int>(rp.size());
    dspx[p] = static_cast<int>(rp.begin);
  }
  d.xbar_local.resize(d.N, r.size());
  d.xmax_local.resize(r.size());
  MPI_Scatterv(me == root ? inst->xbar.data() : nullptr, cnt.data(), dsp.data(), MPI_DOUBLE, d.xbar_local.data(),
               static_cast<int>(d.xbar_local.size()), MPI_DOUBLE, root, comm);
  MPI_Scatterv(me == root ? inst->xmax.data() : nullptr, cntx.data(), dspx.data(), MPI_DOUBLE, d.xmax_local.data(),
               static_cast<int>(r.size()), MPI_DOUBLE, root, comm);
  return d;
}

// ---- partitioned edge lists ---------------------------------------------------------------

DistributedNetwork read_edge_lists(const std::vector<std::string>& parts, Index n_F, Index m, double alpha,
                                   double tau, MPI_Comm comm) {
  if (n_F < 1 || m < 1) throw invalid_input("read_edge_lists: n_F and m must be >= 1");
  if (!(std::isfinite(alpha) && std::isfinite(tau) && tau > 0))
    throw invalid_input("read_edge_lists: alpha must be finite and tau finite and > 0");
  const int P = size(comm), me = rank(comm);
  const RowRange r = block_rows(n_F, me, P);
  MatHandle A, B;
  check(MatCreateAIJ(comm, static_cast<PetscInt>(r.size()), static_cast<PetscInt>(r.size()), static_cast<PetscInt>(n_F),
                     static_cast<PetscInt>(n_F), 16, nullptr, 16, nullptr, A.out()),
        "MatCreateAIJ");
  check(MatCreateAIJ(comm, static_cast<PetscInt>(r.size()), PETSC_DECIDE, static_cast<PetscInt>(n_F),
                     static_cast<PetscInt>(m), static_cast<PetscInt>(m), nullptr, static_cast<PetscInt>(m), nullptr,
                     B.out()),
        "MatCreateAIJ");
  check(MatSetOption(A.get(), MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_FALSE), "MatSetOption");
  check(MatSetOption(B.get(), MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_FALSE), "MatSetOption");
  for (Index i = r.begin; i < r.end; ++i) {
    const PetscInt ii = static_cast<PetscInt>(i);
    const PetscScalar a = alpha;  // A_F = alpha I - tau L_F (eq:LTI_network)
    check(MatSetValues(A.get(), 1, &ii, 1, &ii, &a, ADD_VALUES), "MatSetValues");
  }
  int kind = 0;
  std::string err;
  try {
    for (std::size_t k = static_cast<std::size_t>(me); k < parts.size(); k += static_cast<std::size_t>(P)) {
      std::ifstream in(parts[k]);
      if (!in) throw parse_error(parts[k] + ": cannot open");
      std::string line;
      long long lineno = 0;
      while (std::getline(in, line)) {
        ++lineno;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream ls(line);
        long long i = 0, j = 0;
        if (!(ls >> i)) continue;  // blank or comment
        double w = 1.0;
        if (!(ls >> j)) throw parse_error(parts[k] + ":" + std::to_string(lineno) + ": expected 'i j [w]'");
        if (!(ls >> w)) w = 1.0;
        const Index M = n_F + m;
        if (i < 0 || j < 0 || i >= M || j >= M || i == j || !(std::isfinite(w) && w > 0))
          throw invalid_input(parts[k] + ":" + std::to_string(lineno) + ": edge (" + std::to_string(i) + ", " +
                              std::to_string(j) + ", " + std::to_string(w) + ") must join two distinct nodes in [0, " +
                              std::to_string(M) + ") with a finite weight > 0");
        if (i >= n_F && j >= n_F)
          throw invalid_input(parts[k] + ":" + std::to_string(lineno) + ": influencer-influencer edge (" +
                              std::to_string(i) + ", " + std::to_string(j) + ")");
        const PetscScalar tw = tau * w;
        if (i < n_F && j < n_F) {
          const PetscInt pi = static_cast<PetscInt>(i), pj = static_cast<PetscInt>(j);
          const PetscInt rows[2] = {pi, pj};
          const PetscScalar vals[4] = {-tw, tw, tw, -tw};  // -tau L_F: [[-w, w], [w, -w]]
          check(MatSetValues(A.get(), 2, rows, 2, rows, vals, ADD_VALUES), "MatSetValues");
        } else {
          const PetscInt f = static_cast<PetscInt>(std::min(i, j));
          const PetscInt h = static_cast<PetscInt>(std::max(i, j) - n_F);
          const PetscScalar mtw = -tw;
          check(MatSetValues(A.get(), 1, &f, 1, &f, &mtw, ADD_VALUES), "MatSetValues");
          check(MatSetValues(B.get(), 1, &f, 1, &h, &tw, ADD_VALUES), "MatSetValues");  // B_F = tau W_FI
        }
      }
    }
  } catch (const parse_error& e) {
    kind = 2;
    err = e.what();
  } catch (const invalid_input& e) {
    kind = 1;
    err = e.what();
  }
  agree_on_error(comm, kind, err);  // before the collective assembly
  for (PMat M : {A.get(), B.get()}) {
    check(MatAssemblyBegin(M, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    check(MatAssemblyEnd(M, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  }
  // Into the house layout (block_rows, |A|, B's local block) through the local CSR rows.
  auto local = [&](PMat M) {
    LocalRows out;
    for (Index i = r.begin; i < r.end; ++i) {
      PetscInt nc = 0;
      const PetscInt* c = nullptr;
      const PetscScalar* v = nullptr;
      check(MatGetRow(M, static_cast<PetscInt>(i), &nc, &c, &v), "MatGetRow");
      out.col.insert(out.col.end(), c, c + nc);
      out.val.insert(out.val.end(), v, v + nc);
      out.ptr.push_back(static_cast<PetscInt>(out.col.size()));
      check(MatRestoreRow(M, static_cast<PetscInt>(i), &nc, &c, &v), "MatRestoreRow");
    }
    return out;
  };
  return DistributedNetwork::from_local_rows(comm, n_F, m, local(A.get()), local(B.get()));
}

}  // namespace coevo::distributed
