// The exact design on the distributed network (docs/distributed.md, docs/exact-design.md).
#include "exact_design_impl.hpp"

#include <slepceps.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <vector>

#include "coevo/certificate/detail/rho_min.hpp"
#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"

namespace coevo::distributed {

std::optional<std::string> DistributedExactSettings::validate() const {
  std::ostringstream os;
  if (!(cg_tol > 0 && cg_tol < 1)) os << "cg_tol must lie in (0, 1), got " << cg_tol;
  else if (cg_max_iter < 1) os << "cg_max_iter must be >= 1, got " << cg_max_iter;
  else if (pc != "jacobi" && pc != "gamg" && pc != "none") os << "pc must be jacobi, gamg or none, got '" << pc << "'";
  else if (h_solver != "ksp" && h_solver != "block-cg") os << "h_solver must be ksp or block-cg, got '" << h_solver << "'";
  else if (h_solver == "block-cg" && pc == "gamg") os << "h_solver block-cg takes pc jacobi or none, not gamg";
  else if (!(root_tol > 0 && root_tol < 1)) os << "root_tol must lie in (0, 1), got " << root_tol;
  else if (root_max_iter < 1) os << "root_max_iter must be >= 1, got " << root_max_iter;
  else if (monotonicity_checks < 0) os << "monotonicity_checks must be >= 0, got " << monotonicity_checks;
  else if (!(certificate_margin >= 0 && certificate_margin < 1))
    os << "certificate_margin must lie in [0, 1), got " << certificate_margin;
  else if (!(eps_tol > 0 && eps_tol < 1)) os << "eps_tol must lie in (0, 1), got " << eps_tol;
  else if (eps_max_iter < 1) os << "eps_max_iter must be >= 1, got " << eps_max_iter;
  else if (eigen != "lanczos" && eigen != "slepc") os << "eigen must be lanczos or slepc, got '" << eigen << "'";
  else return std::nullopt;
  return os.str();
}

namespace {

/// True iff every stored entry A(i, j) has a stored A(j, i) == A(i, j) (then A = A^T exactly).
/// Local columns are looked up in this rank's rows (MatGetRow: sorted global columns); each
/// entry in another rank's column goes to that rank as (j, i, value) (one MPI_Alltoallv), which
/// finds it in its rows; equal counts make the matching a bijection. Collective.
bool mirrored_entries(PMat A, MPI_Comm comm) {
  const int P = size(comm), me = rank(comm);
  const PetscInt* ranges = nullptr;
  check(MatGetOwnershipRanges(A, &ranges), "MatGetOwnershipRanges");
  const PetscInt lo = ranges[me], hi = ranges[me + 1];
  const auto nl = static_cast<std::size_t>(hi - lo);
  std::vector<std::size_t> ptr(nl + 1, 0);
  std::vector<PetscInt> col;
  std::vector<double> val;
  MatInfo info;
  check(MatGetInfo(A, MAT_LOCAL, &info), "MatGetInfo");
  col.reserve(static_cast<std::size_t>(info.nz_used));
  val.reserve(static_cast<std::size_t>(info.nz_used));
  for (PetscInt i = lo; i < hi; ++i) {
    PetscInt nc = 0;
    const PetscInt* c = nullptr;
    const PetscScalar* v = nullptr;
    check(MatGetRow(A, i, &nc, &c, &v), "MatGetRow");
    col.insert(col.end(), c, c + nc);
    val.insert(val.end(), v, v + nc);
    check(MatRestoreRow(A, i, &nc, &c, &v), "MatRestoreRow");
    ptr[static_cast<std::size_t>(i - lo) + 1] = col.size();
  }
  auto find = [&](PetscInt r, PetscInt c, double v) {  // row r (owned) has (r, c) == v
    const auto b = col.begin() + static_cast<std::ptrdiff_t>(ptr[static_cast<std::size_t>(r - lo)]);
    const auto e = col.begin() + static_cast<std::ptrdiff_t>(ptr[static_cast<std::size_t>(r - lo) + 1]);
    const auto it = std::lower_bound(b, e, c);
    return it != e && *it == c && val[static_cast<std::size_t>(it - col.begin())] == v;
  };
  struct Entry {
    PetscInt r, c;
    double v;
  };
  std::vector<std::vector<Entry>> out(static_cast<std::size_t>(P));
  bool ok = true;
  long long remote = 0;
  for (PetscInt i = lo; i < hi && ok; ++i)
    for (std::size_t k = ptr[static_cast<std::size_t>(i - lo)]; k < ptr[static_cast<std::size_t>(i - lo) + 1]; ++k) {
      const PetscInt j = col[k];
      if (j >= lo && j < hi) {
        if (!find(j, i, val[k])) ok = false;
      } else {
        const int q = static_cast<int>(std::upper_bound(ranges, ranges + P + 1, j) - ranges) - 1;
        out[static_cast<std::size_t>(q)].push_back({j, i, val[k]});
        ++remote;
      }
    }
  std::vector<int> scount(static_cast<std::size_t>(P)), rcount(static_cast<std::size_t>(P)), sdis(static_cast<std::size_t>(P)),
      rdis(static_cast<std::size_t>(P));
  std::vector<Entry> sbuf;
  for (int q = 0; q < P; ++q) {
    sdis[static_cast<std::size_t>(q)] = static_cast<int>(sbuf.size() * sizeof(Entry));
    scount[static_cast<std::size_t>(q)] = static_cast<int>(out[static_cast<std::size_t>(q)].size() * sizeof(Entry));
    sbuf.insert(sbuf.end(), out[static_cast<std::size_t>(q)].begin(), out[static_cast<std::size_t>(q)].end());
    out[static_cast<std::size_t>(q)] = {};
  }
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm);
  std::size_t rbytes = 0;
  for (int q = 0; q < P; ++q) {
    rdis[static_cast<std::size_t>(q)] = static_cast<int>(rbytes);
    rbytes += static_cast<std::size_t>(rcount[static_cast<std::size_t>(q)]);
  }
  std::vector<Entry> rbuf(rbytes / sizeof(Entry));
  MPI_Alltoallv(sbuf.data(), scount.data(), sdis.data(), MPI_BYTE, rbuf.data(), rcount.data(), rdis.data(), MPI_BYTE,
                comm);
  ok = ok && static_cast<long long>(rbuf.size()) == remote;
  for (std::size_t k = 0; k < rbuf.size() && ok; ++k)
    if (!(rbuf[k].r >= lo && rbuf[k].r < hi) || !find(rbuf[k].r, rbuf[k].c, rbuf[k].v)) ok = false;
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, comm);
  return all != 0;
}

}  // namespace

coevo::Mat gram(const DistributedNetwork& net) {
  const coevo::Mat& Bl = net.B_local();
  coevo::Mat G = Bl.transpose() * Bl;
  coevo::Mat out(G.rows(), G.cols());
  MPI_Allreduce(G.data(), out.data(), static_cast<int>(G.size()), MPI_DOUBLE, MPI_SUM, net.comm());
  return 0.5 * (out + out.transpose());
}

dynamics::MarketInstance reduced_instance(const DistributedMarket& market) {
  const coevo::Mat G = gram(market.net);
  Eigen::SelfAdjointEigenSolver<coevo::Mat> es(G);
  const coevo::Vec g = es.eigenvalues().cwiseMax(0.0);
  const coevo::Mat Br = g.cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();  // Br^T Br = G
  dynamics::MarketInstance inst;
  inst.N = market.N;
  inst.m = market.m;
  inst.n_F = market.m;
  inst.alpha = market.alpha;
  inst.tau = market.tau;
  inst.q = market.q;
  inst.r = market.r;
  inst.B_F = Br.sparseView(0.0, 0.0);
  return inst;
}

DistributedDesigner::DistributedDesigner(DistributedExactSettings settings) : m_impl(std::make_unique<Impl>()) {
  if (auto err = settings.validate()) throw invalid_input("DistributedExactSettings: " + *err);
  m_impl->s = std::move(settings);
}
DistributedDesigner::~DistributedDesigner() = default;
DistributedDesigner::DistributedDesigner(DistributedDesigner&&) noexcept = default;
DistributedDesigner& DistributedDesigner::operator=(DistributedDesigner&&) noexcept = default;

void DistributedDesigner::setup(const DistributedNetwork& net, int N, const std::function<double(double)>& theta_of,
                                certificate::EtaFunction eta) {
  auto& d = *m_impl;
  if (N < 1) throw invalid_input("DistributedDesigner::setup: N must be >= 1, got " + std::to_string(N));
  if (!eta) throw invalid_input("DistributedDesigner::setup: eta is empty");
  if (net.n() < 1 || !net.A()) throw invalid_input("DistributedDesigner::setup: the network is empty");
  Timer t;
  d.ready = false;
  d.net = &net;
  d.N = N;
  d.eta = std::move(eta);
  d.spec = SpectralInfo{};
  d.last_rho = d.explicit_rho = d.explicit_h = kNaN;
  for (auto& sd : d.side) sd = Impl::Side{};
  // Exact symmetry: every stored entry has its mirror with an equal value (mirrored_entries, one
  // exchange of the entries in other ranks' columns); when it says no (e.g. an explicit zero
  // without its mirror), max |A - A^T| = 0 decides (a difference of doubles is 0 iff they are equal), which costs a
  // matrix with the union pattern. (PETSc 3.18's MatIsSymmetric on MPIAIJ crashes when a rank
  // owns no row.)
  double asym = 0.0;
  if (EventScope e(events().symmetry); !mirrored_entries(net.A(), net.comm())) {
    MatHandle At;
    check(MatTranspose(net.A(), MAT_INITIAL_MATRIX, At.out()), "MatTranspose");
    {
      check(MatAXPY(At.get(), -1.0, net.A(), DIFFERENT_NONZERO_PATTERN), "MatAXPY");
      PetscReal nrm = 0;
      check(MatNorm(At.get(), NORM_INFINITY, &nrm), "MatNorm");
      asym = nrm;
    }
  }
  if (!(asym == 0.0))
    throw invalid_input("DistributedDesigner::setup: A must be exactly symmetric (n = " + std::to_string(net.n()) + ")");
  d.spec.symmetric = true;
  {
    EventScope e(events().scan);
    d.scan();
  }
  // Theorem th:stability: Gershgorin proves Schur when its interval lies in (-1, 1); otherwise
  // the SLEPc estimate decides
  if (!(std::max(std::abs(d.gersh_lo), std::abs(d.gersh_hi)) < 1.0)) {
    d.ensure_spectrum();
    validate::schur_radius(d.spec.spectral_radius, "A");
  }
  if (theta_of) {
    d.ensure_spectrum();
    d.theta = theta_of(d.spec.spectral_radius);  // ||A||_2 = max |lambda| (symmetric A)
  }
  validate::greater_than(d.theta, 0.0, "theta_hat");
  // the columns of B, the solver
  d.b.clear();
  double fro2 = 0.0;
  for (Index j = 0; j < net.m(); ++j) {
    VecHandle v;
    check(MatCreateVecs(net.A(), nullptr, v.out()), "MatCreateVecs");
    check(MatGetColumnVector(net.B(), v.get(), static_cast<PetscInt>(j)), "MatGetColumnVector");
    PetscReal nb = 0;
    check(VecNorm(v.get(), NORM_2, &nb), "VecNorm");
    fro2 += nb * nb;
    d.b.push_back(std::move(v));
  }
  d.b_fro = std::sqrt(fro2);
  check(MatDuplicate(net.A(), MAT_COPY_VALUES, d.P.out()), "MatDuplicate");
  check(MatShift(d.P.get(), 1.0), "MatShift");  // the diagonal is in the pattern from here on
  check(KSPCreate(net.comm(), d.ksp.out()), "KSPCreate");
  check(KSPSetType(d.ksp.get(), KSPCG), "KSPSetType");
  check(KSPSetInitialGuessNonzero(d.ksp.get(), PETSC_TRUE), "KSPSetInitialGuessNonzero");
  check(KSPSetNormType(d.ksp.get(), KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  check(KSPSetTolerances(d.ksp.get(), d.s.cg_tol, 0.0, PETSC_DEFAULT, d.s.cg_max_iter), "KSPSetTolerances");
  PC pc;
  check(KSPGetPC(d.ksp.get(), &pc), "KSPGetPC");
  check(PCSetType(pc, d.s.pc == "gamg" ? PCGAMG : d.s.pc == "none" ? PCNONE : PCJACOBI), "PCSetType");
  check(KSPSetFromOptions(d.ksp.get()), "KSPSetFromOptions");
  d.set_scalar();
  d.spec.seconds = t.seconds();
  d.ready = true;
}

void DistributedDesigner::setup(const DistributedNetwork& net, int N, double theta_hat, certificate::EtaFunction eta) {
  validate::greater_than(theta_hat, 0.0, "theta_hat");
  m_impl->theta = theta_hat;
  setup(net, N, std::function<double(double)>{}, std::move(eta));
}

double DistributedDesigner::theta_hat() const { return m_impl->theta; }
double DistributedDesigner::norm_A() {
  m_impl->ensure_spectrum();
  return m_impl->spec.spectral_radius;
}
const SpectralInfo& DistributedDesigner::spectral() {
  if (m_impl->ready) m_impl->ensure_spectrum();
  return m_impl->spec;
}
const SpectralInfo& DistributedDesigner::spectral_known() const { return m_impl->spec; }
const DistributedExactSettings& DistributedDesigner::settings() const { return m_impl->s; }

HEvaluation DistributedDesigner::h(double rho) {
  if (!m_impl->ready) throw invalid_input("DistributedDesigner::h called before setup()");
  return m_impl->h(rho);
}

double DistributedDesigner::omega_star_from_h(double h_value) const {
  if (!m_impl->ready) throw invalid_input("DistributedDesigner::omega_star_from_h called before setup()");
  return m_impl->omega_star(h_value);
}

ExactResult DistributedDesigner::solve(double rho) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("DistributedDesigner::solve called before setup()");
  validate::finite(rho, "rho");
  validate::greater_than(rho, 0.0, "rho");
  Timer total;
  ExactResult r;
  r.rho = rho;
  Timer ts;
  r.h_eval = d.h(rho);
  r.info.solves_s = ts.seconds();
  r.h = r.h_eval.h;
  Timer tw;
  r.omega = d.omega_star(r.h);
  r.info.omega_s = tw.seconds();
  std::ostringstream msg;
  if (!(r.h < kInf)) {
    r.status = Status::PrimalInfeasible;
    msg << "rho = " << rho << " is not above the spectral radius of A: eq:LMI_test is infeasible for every omega";
  } else {
    r.status = Status::Solved;
    msg << "omega*(" << rho << ") = " << r.omega << " (h = " << r.h << ", " << r.h_eval.iterations
        << " CG iterations on " << size(d.comm()) << " ranks)";
    if (d.s.certify) {
      Timer tc;
      const bool ok = d.frequency_certificate(rho, r);
      r.info.certificate_s = tc.seconds();
      r.verified = ok;
      r.backing = ok ? Backing::FrequencyBound : Backing::None;
      if (ok) msg << "; certified omega " << r.omega_certified << " (frequency bound h <= " << r.h_upper << ")";
      else msg << "; not certified";
    }
  }
  r.spectral = d.spec;
  r.info.spectral_s = d.spec.seconds + d.spec.lanczos_seconds;
  r.message = msg.str();
  r.info.total_s = total.seconds();
  return r;
}

RhoMinResult DistributedDesigner::rho_min(double omega) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("DistributedDesigner::rho_min called before setup()");
  validate::in_range(omega, 0.0, 1.0, "omega");
  Timer t;
  RhoMinResult r;
  d.interrupted = false;
  d.ensure_spectrum();
  const double limit = omega > 0.0 ? d.eta(omega) / (d.theta * omega * omega) : 0.0;
  // the one-process designer's search (certificate/detail/rho_min.hpp)
  certificate::detail::rho_min_search(r, omega, d.spec.spectral_radius, limit, [&](double rho) { return d.h(rho).h; },
                                      d.s.root_tol, d.s.root_max_iter, [&] { return d.interrupted; });
  if (r.status != Status::Solved || r.at_spectral_radius) {
    r.seconds = t.seconds();
    return r;
  }
  r.status = Status::Solved;
  std::ostringstream os;
  os << "rho_min(" << omega << ") = " << r.rho << " (h = " << r.h << ", " << r.iterations
     << " h evaluations, explicit KSP solves)";
  r.message = os.str();
  r.seconds = t.seconds();
  return r;
}

FrontierResult DistributedDesigner::frontier(std::vector<double> rhos) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("DistributedDesigner::frontier called before setup()");
  Timer t;
  FrontierResult f;
  d.interrupted = false;
  std::sort(rhos.begin(), rhos.end());
  for (double rho : rhos)
    if (!(rho > 0) || !std::isfinite(rho))
      throw invalid_input("frontier: every rho must be finite and > 0, got " + std::to_string(rho));
  for (double rho : rhos) {
    double hv = d.explicit_h;
    if (!(d.explicit_rho == rho)) {
      Timer ts;
      hv = d.h(rho).h;
      f.timing.solves_s += ts.seconds();
      ++f.h_evaluations;
    }
    Timer tw;
    f.points.push_back({rho, d.omega_star(hv), hv});
    f.timing.omega_s += tw.seconds();
    if (d.interrupted) {
      f.status = Status::Interrupted;
      f.message = "stopped by the callback after " + std::to_string(f.points.size()) + " points";
      f.seconds = t.seconds();
      return f;
    }
  }
  f.status = Status::Solved;
  f.message = std::to_string(f.points.size()) + " frontier points, h by explicit KSP solves";
  f.seconds = t.seconds();
  return f;
}

FrontierResult DistributedDesigner::frontier(int points) {
  auto& d = *m_impl;
  if (!d.ready) throw invalid_input("DistributedDesigner::frontier called before setup()");
  if (points < 2) throw invalid_input("frontier: points must be >= 2, got " + std::to_string(points));
  Timer t;
  const double t0 = d.spec.lanczos_seconds;
  const RhoMinResult rm = rho_min(1.0);
  if (rm.status != Status::Solved) {
    FrontierResult f;
    f.status = rm.status;
    f.message = "rho_min(1) failed: " + rm.message;
    f.seconds = t.seconds();
    return f;
  }
  FrontierResult f = frontier(certificate::detail::frontier_rhos(d.spec.spectral_radius, rm.rho, points));
  f.timing.spectral_s = d.spec.lanczos_seconds - t0;
  f.rho_min_at_omega_1 = rm.rho;
  f.h_evaluations += rm.iterations;
  f.seconds = t.seconds();
  return f;
}

}  // namespace coevo::distributed
