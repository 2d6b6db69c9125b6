// The counter market generator on P ranks (docs/distributed.md "Generation"): each rank draws
// the edges k of its block of edge indices, the pairs go to the rank owning their smaller end,
// duplicates are resolved there in rounds (dynamics::counter, market_generator.hpp), every edge
// then goes to the owner of its larger end too, and each rank builds its rows of L_F, A_F, B_F.
// O((n_F + |E|) / P) time and memory per rank plus the exchanges; the instance is identical to
// dynamics::generate_market with Generator::Counter for every P.
#include <slepceps.h>

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/distributed/network.hpp"

namespace coevo::distributed {
namespace {

using dynamics::counter::Draws;

struct Cand {  // an edge draw: key = a n + b (a < b), edge index k, attempt
  std::uint64_t key;
  std::uint64_t k;
  std::uint64_t attempt;
};

// The rank owning row i under block_rows(n, ., P).
int owner_of(Index i, Index n, int P) {
  const Index q = n / P, rem = n % P;
  if (i < rem * (q + 1)) return static_cast<int>(i / (q + 1));
  return static_cast<int>(rem + (i - rem * (q + 1)) / q);
}

// Sends out[p] to rank p; returns what every rank sent here, in rank order.
template <typename T>
std::vector<T> exchange(std::vector<std::vector<T>>& out, MPI_Datatype type, MPI_Comm comm) {
  const int P = size(comm);
  std::vector<int> sc(P), rc(P), sd(P), rd(P);
  for (int p = 0; p < P; ++p) sc[p] = static_cast<int>(out[static_cast<std::size_t>(p)].size());
  MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm);
  std::vector<T> send, recv;
  std::size_t ns = 0, nr = 0;
  for (int p = 0; p < P; ++p) {
    sd[p] = static_cast<int>(ns);
    rd[p] = static_cast<int>(nr);
    ns += static_cast<std::size_t>(sc[p]);
    nr += static_cast<std::size_t>(rc[p]);
  }
  send.reserve(ns);
  for (auto& v : out) {
    send.insert(send.end(), v.begin(), v.end());
    std::vector<T>().swap(v);
  }
  recv.resize(nr);
  MPI_Alltoallv(send.data(), sc.data(), sd.data(), type, recv.data(), rc.data(), rd.data(), type, comm);
  return recv;
}

// The whole graph's Laplacian [[L_F, -W], [-W^T, D_I]] as a shell: the followers' rows by
// ranks, the m influencer rows on the last rank.
struct FullLaplacian {
  PMat L_F = nullptr;   // the follower block (MPIAIJ)
  coevo::Mat W_local;   // this rank's rows of W_FI
  coevo::Vec D_I;       // the influencers' weighted degrees
  Index nl = 0, m = 0;
  int last = 0;
  MPI_Comm comm = MPI_COMM_NULL;
  VecHandle xf, yf;  // follower parts of x, y (arrays placed on every product)
};

PetscErrorCode full_mult(PMat M, PVec x, PVec y) {
  void* raw = nullptr;
  PetscCall(MatShellGetContext(M, &raw));
  auto* L = static_cast<FullLaplacian*>(raw);
  const bool on_last = rank(L->comm) == L->last;
  const PetscScalar* xa = nullptr;
  PetscScalar* ya = nullptr;
  PetscCall(VecGetArrayRead(x, &xa));
  PetscCall(VecGetArray(y, &ya));
  coevo::Vec xi(L->m);
  if (on_last) std::copy(xa + L->nl, xa + L->nl + L->m, xi.data());
  MPI_Bcast(xi.data(), static_cast<int>(L->m), MPI_DOUBLE, L->last, L->comm);
  PetscCall(VecPlaceArray(L->xf.get(), xa));
  PetscCall(VecPlaceArray(L->yf.get(), ya));
  PetscCall(MatMult(L->L_F, L->xf.get(), L->yf.get()));  // L_F x_F
  PetscCall(VecResetArray(L->xf.get()));
  PetscCall(VecResetArray(L->yf.get()));
  Eigen::Map<const coevo::Vec> xF(xa, L->nl);
  Eigen::Map<coevo::Vec> yF(ya, L->nl);
  yF.noalias() -= L->W_local * xi;                             // - W x_I
  coevo::Vec part = L->W_local.transpose() * xF, sum(L->m);     // W^T x_F
  MPI_Reduce(part.data(), sum.data(), static_cast<int>(L->m), MPI_DOUBLE, MPI_SUM, L->last, L->comm);
  if (on_last)
    for (Index h = 0; h < L->m; ++h) ya[L->nl + h] = L->D_I(h) * xi(h) - sum(h);  // D_I x_I - W^T x_F
  PetscCall(VecRestoreArrayRead(x, &xa));
  PetscCall(VecRestoreArray(y, &ya));
  return 0;
}

double largest_eigenvalue(PMat M, MPI_Comm comm) {
  Handle<EPS, EPSDestroy> eps;
  check(EPSCreate(comm, eps.out()), "EPSCreate");
  check(EPSSetOperators(eps.get(), M, nullptr), "EPSSetOperators");
  check(EPSSetProblemType(eps.get(), EPS_HEP), "EPSSetProblemType");
  check(EPSSetWhichEigenpairs(eps.get(), EPS_LARGEST_REAL), "EPSSetWhichEigenpairs");
  check(EPSSetTolerances(eps.get(), 1e-13, 3000), "EPSSetTolerances");
  check(EPSSetDimensions(eps.get(), 1, PETSC_DEFAULT, PETSC_DEFAULT), "EPSSetDimensions");
  check(EPSSolve(eps.get()), "EPSSolve");
  PetscInt nconv = 0;
  check(EPSGetConverged(eps.get(), &nconv), "EPSGetConverged");
  if (nconv < 1) throw petsc_error("SLEPc EPS: lambda_max of the Laplacian did not converge");
  PetscScalar re = 0, im = 0;
  check(EPSGetEigenvalue(eps.get(), 0, &re, &im), "EPSGetEigenvalue");
  return re;
}

}  // namespace

DistributedMarket generate_counter_market(const dynamics::MarketSettings& s, MPI_Comm comm) {
  if (auto err = s.validate()) throw invalid_input("MarketSettings: " + *err);
  const Draws d(s);
  const int P = size(comm), me = rank(comm);
  const Index n = s.n_F, m = s.m;
  const auto un = static_cast<std::uint64_t>(n);
  const RowRange mine = block_rows(n, me, P);
  const Index nl = mine.size();
  MPI_Datatype cand_type = MPI_DATATYPE_NULL;
  MPI_Type_contiguous(3, MPI_UINT64_T, &cand_type);
  MPI_Type_commit(&cand_type);
  // (1) the graph: this rank's edge indices, then rounds at the owners of the smaller ends
  auto cand = [&](std::uint64_t k, std::uint64_t t) {
    const auto e = d.edge(static_cast<Index>(k), t);
    return Cand{static_cast<std::uint64_t>(e.a) * un + static_cast<std::uint64_t>(e.b), k, e.attempt};
  };
  std::vector<std::vector<Cand>> out(static_cast<std::size_t>(P));
  const RowRange kr = block_rows(s.num_edges, me, P);
  for (Index k = kr.begin; k < kr.end; ++k) {
    const Cand c = cand(static_cast<std::uint64_t>(k), 0);
    out[static_cast<std::size_t>(owner_of(static_cast<Index>(c.key / un), n, P))].push_back(c);
  }
  std::vector<Cand> held;
  auto by_key = [](const Cand& x, const Cand& y) { return x.key != y.key ? x.key < y.key : x.k < y.k; };
  for (;;) {
    std::vector<Cand> got = exchange(out, cand_type, comm);
    held.insert(held.end(), got.begin(), got.end());
    std::vector<Cand>().swap(got);
    std::sort(held.begin(), held.end(), by_key);
    // in each run of equal pairs the first (smallest k) stays, the later ones move on
    long long moved = 0;
    std::size_t w = 0;
    for (std::size_t i = 0; i < held.size(); ++i) {
      if (w > 0 && held[i].key == held[w - 1].key) {
        const Cand c = cand(held[i].k, held[i].attempt + 1);
        out[static_cast<std::size_t>(owner_of(static_cast<Index>(c.key / un), n, P))].push_back(c);
        ++moved;
      } else {
        held[w++] = held[i];
      }
    }
    held.resize(w);
    long long total = 0;
    MPI_Allreduce(&moved, &total, 1, MPI_LONG_LONG, MPI_SUM, comm);
    if (total == 0) break;
  }
  // every edge to the owner of its larger end as well: then each rank has its rows' edges
  std::vector<std::vector<std::uint64_t>> keys_out(static_cast<std::size_t>(P));
  for (const Cand& c : held) keys_out[static_cast<std::size_t>(owner_of(static_cast<Index>(c.key % un), n, P))].push_back(c.key);
  std::vector<std::uint64_t> incident;  // (local row) * n + column
  incident.reserve(2 * held.size());
  for (const Cand& c : held)
    incident.push_back(static_cast<std::uint64_t>(static_cast<Index>(c.key / un) - mine.begin) * un + c.key % un);
  std::vector<Cand>().swap(held);
  for (std::uint64_t key : exchange(keys_out, MPI_UINT64_T, comm))
    incident.push_back(static_cast<std::uint64_t>(static_cast<Index>(key % un) - mine.begin) * un + key / un);
  MPI_Type_free(&cand_type);
  std::sort(incident.begin(), incident.end());
  std::vector<Index> degree(static_cast<std::size_t>(nl), 0);
  for (std::uint64_t e : incident) ++degree[static_cast<std::size_t>(e / un)];
  // (2) influencers and the rows of L_F (unscaled: its diagonal is diag_weight)
  coevo::Mat W_local = coevo::Mat::Zero(nl, m);
  coevo::Vec dw(nl);
  double gersh = 0.0;
  for (Index f = 0; f < nl; ++f) {
    for (Index h = 0; h < m; ++h)
      if (d.follows(mine.begin + f, h)) W_local(f, h) = d.weight(h);
    dw(f) = d.diag_weight(mine.begin + f, degree[static_cast<std::size_t>(f)]);
    gersh = std::max(gersh, dw(f) + static_cast<double>(degree[static_cast<std::size_t>(f)]));
  }
  // rows with sorted columns: the neighbours below f, the diagonal, the neighbours above
  auto rows_with = [&](auto diag_value, double off) {
    LocalRows r;
    r.col.reserve(incident.size() + static_cast<std::size_t>(nl));
    r.val.reserve(incident.size() + static_cast<std::size_t>(nl));
    std::size_t e = 0;
    for (Index f = 0; f < nl; ++f) {
      const Index gf = mine.begin + f;
      bool diag_done = false;
      for (; e < incident.size() && static_cast<Index>(incident[e] / un) == f; ++e) {
        const auto c = static_cast<Index>(incident[e] % un);
        if (!diag_done && c > gf) {
          r.col.push_back(static_cast<PetscInt>(gf));
          r.val.push_back(diag_value(f));
          diag_done = true;
        }
        r.col.push_back(static_cast<PetscInt>(c));
        r.val.push_back(off);
      }
      if (!diag_done) {
        r.col.push_back(static_cast<PetscInt>(gf));
        r.val.push_back(diag_value(f));
      }
      r.ptr.push_back(static_cast<PetscInt>(r.col.size()));
    }
    return r;
  };
  // tau = tau_factor / lambda_max(L) (paper sec:case_study), lambda rounded (counter::round_lambda)
  double lambda = 0.0;
  {
    LocalRows lf = rows_with([&](Index f) { return dw(f); }, -1.0);
    MatHandle L_F;
    check(MatCreateMPIAIJWithArrays(comm, static_cast<PetscInt>(nl), static_cast<PetscInt>(nl), static_cast<PetscInt>(n),
                                    static_cast<PetscInt>(n), lf.ptr.data(), lf.col.data(), lf.val.data(), L_F.out()),
          "MatCreateMPIAIJWithArrays");
    if (s.tau_rule == dynamics::TauRule::Follower) {
      lambda = largest_eigenvalue(L_F.get(), comm);
    } else {
      FullLaplacian ctx;
      ctx.L_F = L_F.get();
      ctx.W_local = W_local;
      ctx.m = m;
      ctx.nl = nl;
      ctx.last = P - 1;
      ctx.comm = comm;
      coevo::Vec part = W_local.colwise().sum().transpose();
      ctx.D_I.resize(m);
      MPI_Allreduce(part.data(), ctx.D_I.data(), static_cast<int>(m), MPI_DOUBLE, MPI_SUM, comm);
      check(VecCreateMPIWithArray(comm, 1, static_cast<PetscInt>(nl), static_cast<PetscInt>(n), nullptr, ctx.xf.out()),
            "VecCreateMPIWithArray");
      check(VecCreateMPIWithArray(comm, 1, static_cast<PetscInt>(nl), static_cast<PetscInt>(n), nullptr, ctx.yf.out()),
            "VecCreateMPIWithArray");
      const Index local = nl + (me == P - 1 ? m : 0);
      MatHandle shell;
      check(MatCreateShell(comm, static_cast<PetscInt>(local), static_cast<PetscInt>(local), static_cast<PetscInt>(n + m),
                           static_cast<PetscInt>(n + m), &ctx, shell.out()),
            "MatCreateShell");
      check(MatShellSetOperation(shell.get(), MATOP_MULT, reinterpret_cast<void (*)(void)>(&full_mult)),
            "MatShellSetOperation");
      lambda = largest_eigenvalue(shell.get(), comm);
    }
  }
  if (!(lambda > 0)) throw invalid_input("generate_market: the Laplacian has no positive eigenvalue");
  const double tau = s.tau_factor / dynamics::counter::round_lambda(lambda);
  double gmax = 0.0;
  MPI_Allreduce(&gersh, &gmax, 1, MPI_DOUBLE, MPI_MAX, comm);
  // prop:stab by Gershgorin; when it does not prove A_F Schur, the Collatz-Wielandt bound on
  // rho(|A_F|) (DistributedNetwork::perron_bound, rigorous) decides once A_F is built
  std::string gershgorin_failed;
  try {
    dynamics::counter::require_gershgorin_schur(s.alpha, tau, gmax);
  } catch (const invalid_input& e) {
    gershgorin_failed = e.what();  // the same on every rank (gmax, tau are)
  }
  // A_F = alpha I - tau L_F, B_F = tau W_FI (eq:LTI_network), entry by entry as on one process
  LocalRows a = rows_with([&](Index f) { return s.alpha - tau * dw(f); }, tau);
  std::vector<std::uint64_t>().swap(incident);
  LocalRows b;
  for (Index f = 0; f < nl; ++f) {
    for (Index h = 0; h < m; ++h)
      if (W_local(f, h) != 0.0) {
        b.col.push_back(static_cast<PetscInt>(h));
        b.val.push_back(tau * W_local(f, h));
      }
    b.ptr.push_back(static_cast<PetscInt>(b.col.size()));
  }
  DistributedMarket out_market;
  out_market.net = DistributedNetwork::from_local_rows(comm, n, m, std::move(a), std::move(b));
  if (!gershgorin_failed.empty()) {
    const double target = 1.0 - 1e-9;  // the Gershgorin test's margin
    const double cw = out_market.net.perron_bound(target);
    if (!(cw < target)) {
      std::ostringstream os;
      os.precision(17);
      os << gershgorin_failed << "; the Collatz-Wielandt bound rho(|A_F|) <= " << cw << " does not prove it either";
      throw invalid_input(os.str());
    }
  }
  // (3), (4) and the derived data, as dynamics::generate_market computes them
  dynamics::MarketInstance firms;
  d.firms(firms);
  out_market.N = s.N;
  out_market.m = m;
  out_market.alpha = s.alpha;
  out_market.tau = tau;
  out_market.seed = s.seed;
  out_market.q = firms.q;
  out_market.r = firms.r;
  out_market.budget = firms.p.cwiseProduct(firms.upsilon).cwiseProduct(firms.varrho);
  out_market.iota = firms.iota;
  coevo::Mat xbar(s.N, 1);
  for (Index i = 0; i < s.N; ++i) xbar(i, 0) = firms.p(i) / static_cast<double>(n);
  out_market.xbar_local = xbar.replicate(1, nl);
  out_market.xmax_local = coevo::Vec::Constant(nl, xbar.col(0).sum());
  return out_market;
}

}  // namespace coevo::distributed
