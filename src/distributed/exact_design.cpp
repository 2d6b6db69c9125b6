// The exact design on the distributed network (docs/distributed.md, docs/exact-design.md).
#include "exact_design_impl.hpp"

#include <slepceps.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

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
  else if (!(root_tol > 0 && root_tol < 1)) os << "root_tol must lie in (0, 1), got " << root_tol;
  else if (root_max_iter < 1) os << "root_max_iter must be >= 1, got " << root_max_iter;
  else if (monotonicity_checks < 0) os << "monotonicity_checks must be >= 0, got " << monotonicity_checks;
  else if (!(certificate_margin >= 0 && certificate_margin < 1))
    os << "certificate_margin must lie in [0, 1), got " << certificate_margin;
  else if (!(eps_tol > 0 && eps_tol < 1)) os << "eps_tol must lie in (0, 1), got " << eps_tol;
  else if (eps_max_iter < 1) os << "eps_max_iter must be >= 1, got " << eps_max_iter;
  else return std::nullopt;
  return os.str();
}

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
  // Exact symmetry: max |A - A^T| = 0 (a difference of doubles is 0 iff they are equal).
  // (PETSc 3.18's MatIsSymmetric on MPIAIJ crashes when a rank owns no row.)
  double asym = 0.0;
  {
    MatHandle At;
    check(MatTranspose(net.A(), MAT_INITIAL_MATRIX, At.out()), "MatTranspose");
    check(MatAXPY(At.get(), -1.0, net.A(), DIFFERENT_NONZERO_PATTERN), "MatAXPY");
    PetscReal nrm = 0;
    check(MatNorm(At.get(), NORM_INFINITY, &nrm), "MatNorm");
    asym = nrm;
  }
  if (!(asym == 0.0))
    throw invalid_input("DistributedDesigner::setup: A must be exactly symmetric (n = " + std::to_string(net.n()) + ")");
  d.spec.symmetric = true;
  d.scan();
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
