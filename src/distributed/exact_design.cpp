// The exact design on the distributed network (docs/distributed.md, docs/exact-design.md).
#include "coevo/distributed/exact_design.hpp"

#include <slepceps.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/log.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/linalg/brent.hpp"

namespace coevo::distributed {

using certificate::Backing;
using certificate::ExactResult;
using certificate::FrontierResult;
using certificate::HEvaluation;
using certificate::HMethod;
using certificate::RhoMinResult;
using certificate::SpectralInfo;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kU = std::numeric_limits<double>::epsilon() / 2;  // unit roundoff
// gamma_k = k u / (1 - k u) (Higham), the rounding constant of a length-k sum
double gamma_k(double k) { return k * kU / (1.0 - k * kU); }

double lambda_max_sym(const coevo::Mat& G) {
  if (G.rows() == 0) return 0.0;
  Eigen::SelfAdjointEigenSolver<coevo::Mat> es(G, Eigen::EigenvaluesOnly);
  return std::max(0.0, es.eigenvalues().maxCoeff());
}

}  // namespace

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

// ---- the designer ------------------------------------------------------------------------

struct DistributedDesigner::Impl {
  DistributedExactSettings s;
  const DistributedNetwork* net = nullptr;
  int N = 1;
  double theta = 0.0;
  certificate::EtaFunction eta;
  std::function<double(double)> theta_of_norm;
  certificate::ExactDesigner scalar;  // omega*(h), monotonicity: the one-process code on 1 x 1
  SpectralInfo spec;
  double gersh_lo = 0.0, gersh_hi = 0.0;
  bool plus_dominated = false;
  bool ready = false;
  bool interrupted = false;
  std::vector<VecHandle> b;  // columns of B
  double b_fro = 0.0;
  struct Side {
    std::vector<VecHandle> y;
    coevo::Mat gram;
    double y_fro2 = 0.0;
    double res_fro = 0.0, res_err = 0.0;
    bool valid = false;
  } side[2];
  MatHandle P;  // rho I -+ A
  KspHandle ksp;
  double last_rho = kNaN;
  double explicit_rho = kNaN, explicit_h = kNaN;

  MPI_Comm comm() const { return net->comm(); }
  Index n() const { return net->n(); }
  Index m() const { return net->m(); }
  std::ostream* out() const { return rank(comm()) == 0 && s.verbose ? &log_stream(s.log) : nullptr; }

  void scan();
  void ensure_spectrum();
  void set_scalar();
  void two_point(double rho, HEvaluation& e);
  HEvaluation h(double rho);
  bool prove_lambda_max_below(double s_try);
  bool frequency_certificate(double rho, ExactResult& r);
  double omega_star(double hval) const { return hval < kInf ? scalar.omega_star_from_h(hval) : 0.0; }
};

void DistributedDesigner::Impl::scan() {
  // Sign pattern and Gershgorin interval of the local rows, then reductions (as
  // certificate::ExactDesigner's one-pass scan, with the same rounding allowance).
  const RowRange rr = net->rows();
  const double g = gamma_k(static_cast<double>(n()) + 1.0);
  double lo = kInf, hi = -kInf;
  int nonneg = 1, metz = 1;
  for (Index i = rr.begin; i < rr.end; ++i) {
    PetscInt nc = 0;
    const PetscInt* c = nullptr;
    const PetscScalar* v = nullptr;
    check(MatGetRow(net->A(), static_cast<PetscInt>(i), &nc, &c, &v), "MatGetRow");
    double d = 0.0, rad = 0.0;
    for (PetscInt k = 0; k < nc; ++k) {
      if (c[k] == i) {
        d += v[k];
      } else {
        rad += std::abs(v[k]);
        if (v[k] < 0) metz = 0;
      }
      if (v[k] < 0) nonneg = 0;
    }
    check(MatRestoreRow(net->A(), static_cast<PetscInt>(i), &nc, &c, &v), "MatRestoreRow");
    lo = std::min(lo, d - rad - g * (std::abs(d) + rad));
    hi = std::max(hi, d + rad + g * (std::abs(d) + rad));
  }
  double ext[2] = {-lo, hi}, gext[2];
  MPI_Allreduce(ext, gext, 2, MPI_DOUBLE, MPI_MAX, comm());
  int flags[2] = {nonneg, metz}, gflags[2];
  MPI_Allreduce(flags, gflags, 2, MPI_INT, MPI_MIN, comm());
  gersh_lo = -gext[0];
  gersh_hi = gext[1];
  spec.nonnegative = gflags[0] != 0;
  spec.metzler = gflags[1] != 0;
  spec.lambda_min_lower = gersh_lo;
  spec.lambda_max_upper = gersh_hi;
  plus_dominated = gersh_lo >= 0.0;
}

void DistributedDesigner::Impl::ensure_spectrum() {
  if (spec.estimated) return;
  Timer t;
  double vals[2] = {kNaN, kNaN};
  int its_total = 0;
  // Gershgorin proves the sign of the spectrum (lambda_min >= 0, or lambda_max <= 0): then the
  // spectral radius is the other end and only that one EPS run is needed (the other stays NaN)
  const bool need_max = !(gersh_hi <= 0.0), need_min = !(gersh_lo >= 0.0);
  for (int k = 0; k < 2; ++k) {
    if ((k == 0 && !need_max) || (k == 1 && !need_min)) continue;
    Handle<EPS, EPSDestroy> eps;
    check(EPSCreate(comm(), eps.out()), "EPSCreate");
    check(EPSSetOperators(eps.get(), net->A(), nullptr), "EPSSetOperators");
    check(EPSSetProblemType(eps.get(), EPS_HEP), "EPSSetProblemType");
    check(EPSSetWhichEigenpairs(eps.get(), k == 0 ? EPS_LARGEST_REAL : EPS_SMALLEST_REAL), "EPSSetWhichEigenpairs");
    check(EPSSetTolerances(eps.get(), s.eps_tol, s.eps_max_iter), "EPSSetTolerances");
    check(EPSSetDimensions(eps.get(), 1, PETSC_DEFAULT, PETSC_DEFAULT), "EPSSetDimensions");
    check(EPSSetFromOptions(eps.get()), "EPSSetFromOptions");  // -eps_ncv, -eps_type, ... on the command line
    check(EPSSolve(eps.get()), "EPSSolve");
    PetscInt nconv = 0, its = 0;
    check(EPSGetConverged(eps.get(), &nconv), "EPSGetConverged");
    check(EPSGetIterationNumber(eps.get(), &its), "EPSGetIterationNumber");
    its_total += static_cast<int>(its);
    if (nconv < 1) throw petsc_error("SLEPc EPS: no eigenvalue of A converged (eps_max_iter = " + std::to_string(s.eps_max_iter) + ")");
    PetscScalar re = 0, im = 0;
    check(EPSGetEigenvalue(eps.get(), 0, &re, &im), "EPSGetEigenvalue");
    vals[k] = re;
  }
  spec.lambda_max = vals[0];
  spec.lambda_min = vals[1];
  spec.spectral_radius = !need_min ? std::abs(vals[0]) : !need_max ? std::abs(vals[1])
                                                                   : std::max(std::abs(vals[0]), std::abs(vals[1]));
  spec.lanczos_iterations = its_total;
  spec.estimated = true;
  spec.lanczos_seconds = t.seconds();
}

void DistributedDesigner::Impl::set_scalar() {
  // 1 x 1 zero A and a 1 x m B of ones: only theta_hat, eta, N and the monotonicity grid matter
  // for omega_star_from_h (the same code as the one-process design).
  certificate::ExactSettings es;
  es.monotonicity_checks = s.monotonicity_checks;
  es.root_tol = s.root_tol;
  es.root_max_iter = s.root_max_iter;
  es.certify = false;
  scalar = certificate::ExactDesigner(es);
  scalar.setup(coevo::Mat::Zero(1, 1), coevo::Mat::Ones(1, m()), N, theta, eta);
}

void DistributedDesigner::Impl::two_point(double rho, HEvaluation& e) {
  e.method = HMethod::TwoPoint;
  e.solve_method = certificate::SolveMethod::BlockCg;
  const int sides = plus_dominated ? 1 : 2;
  double worst = 0.0, rel = 0.0, absr = 0.0;
  bool ok = true;
  const double bn = std::max(b_fro, 1e-300);
  for (int k = 0; k < sides && ok; ++k) {
    const double sign = k == 0 ? -1.0 : 1.0;  // rho I - A, rho I + A
    Side& sd = side[k];
    sd.valid = false;
    check(MatCopy(net->A(), P.get(), SAME_NONZERO_PATTERN), "MatCopy");
    check(MatScale(P.get(), sign), "MatScale");
    check(MatShift(P.get(), rho), "MatShift");
    check(KSPSetOperators(ksp.get(), P.get(), P.get()), "KSPSetOperators");
    if (sd.y.size() != static_cast<std::size_t>(m())) {
      sd.y.clear();
      for (Index j = 0; j < m(); ++j) {
        VecHandle v;
        check(VecDuplicate(b[0].get(), v.out()), "VecDuplicate");
        check(VecSet(v.get(), 0.0), "VecSet");
        sd.y.push_back(std::move(v));
      }
    }
    VecHandle r, t, ay;
    check(VecDuplicate(b[0].get(), r.out()), "VecDuplicate");
    check(VecDuplicate(b[0].get(), t.out()), "VecDuplicate");
    check(VecDuplicate(b[0].get(), ay.out()), "VecDuplicate");
    double res2 = 0.0, abs2 = 0.0;
    for (Index j = 0; j < m() && ok; ++j) {
      check(KSPSolve(ksp.get(), b[static_cast<std::size_t>(j)].get(), sd.y[static_cast<std::size_t>(j)].get()), "KSPSolve");
      KSPConvergedReason reason;
      PetscInt its = 0;
      check(KSPGetConvergedReason(ksp.get(), &reason), "KSPGetConvergedReason");
      check(KSPGetIterationNumber(ksp.get(), &its), "KSPGetIterationNumber");
      e.iterations += static_cast<int>(its);
      if (reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_INDEFINITE_PC) {
        ok = false;
        break;
      }
      if (reason < 0)
        throw petsc_error("KSP (CG) did not converge for column " + std::to_string(j) + " at rho = " +
                          std::to_string(rho) + " (reason " + std::to_string(static_cast<int>(reason)) +
                          "): raise cg_max_iter");
      // the true residual R = B - P Y (the recursive one drifts) and its rounding allowance:
      // |fl(R) - R| <= gamma_{k+3} (|B| + |P| |Y|) <= gamma_{k+3} (|B| + rho |Y| + |A| |Y|)
      PVec yj = sd.y[static_cast<std::size_t>(j)].get(), bj = b[static_cast<std::size_t>(j)].get();
      check(MatMult(P.get(), yj, t.get()), "MatMult");
      check(VecWAXPY(r.get(), -1.0, t.get(), bj), "VecWAXPY");
      PetscReal rn = 0;
      check(VecNorm(r.get(), NORM_2, &rn), "VecNorm");
      res2 += rn * rn;
      check(VecCopy(yj, t.get()), "VecCopy");
      check(VecAbs(t.get()), "VecAbs");
      check(MatMult(net->abs_A(), t.get(), ay.get()), "MatMult");
      check(VecAXPY(ay.get(), std::abs(rho), t.get()), "VecAXPY");
      check(VecCopy(bj, t.get()), "VecCopy");
      check(VecAbs(t.get()), "VecAbs");
      check(VecAXPY(ay.get(), 1.0, t.get()), "VecAXPY");
      PetscReal an = 0;
      check(VecNorm(ay.get(), NORM_2, &an), "VecNorm");
      abs2 += an * an;
    }
    if (!ok) break;
    // Gram matrix of the m solutions: m VecMDot reductions
    sd.gram.resize(m(), m());
    std::vector<PVec> ys;
    for (auto& v : sd.y) ys.push_back(v.get());
    std::vector<PetscScalar> dots(static_cast<std::size_t>(m()));
    for (Index j = 0; j < m(); ++j) {
      check(VecMDot(ys[static_cast<std::size_t>(j)], static_cast<PetscInt>(m()), ys.data(), dots.data()), "VecMDot");
      for (Index i = 0; i < m(); ++i) sd.gram(j, i) = dots[static_cast<std::size_t>(i)];
    }
    sd.gram = 0.5 * (sd.gram + sd.gram.transpose()).eval();
    sd.y_fro2 = sd.gram.trace();
    sd.res_fro = std::sqrt(res2);
    sd.res_err = gamma_k(static_cast<double>(net->max_row_terms()) + 3.0) * std::sqrt(abs2);
    sd.valid = true;
    rel = std::max(rel, sd.res_fro / bn);
    absr = std::max(absr, sd.res_fro);
    worst = std::max(worst, std::sqrt(lambda_max_sym(sd.gram)));
  }
  e.residual = rel;
  e.residual_abs = absr;
  if (!ok) {
    e.stable = false;
    e.h = e.h_lower = e.h_upper = kInf;
    last_rho = kNaN;
    for (auto& sd : side) sd.y.clear();  // no warm start from an indefinite run
    return;
  }
  e.stable = true;
  e.h = std::sqrt(static_cast<double>(N)) * worst;  // ||M Bbar|| = sqrt(N) ||M B||
  e.h_lower = e.h_upper = e.h;
  last_rho = rho;
}

HEvaluation DistributedDesigner::Impl::h(double rho) {
  Timer t;
  HEvaluation e;
  e.rho = rho;
  if (!(rho > 0) || !std::isfinite(rho)) {
    e.h = e.h_lower = e.h_upper = kInf;
    e.seconds = t.seconds();
    return e;
  }
  // CG on an indefinite rho I -+ A need not meet negative curvature: below the Gershgorin
  // enclosure decide stability by the SLEPc estimate first (+inf when rho <= spectral radius).
  if (!(rho > std::max(std::abs(gersh_lo), std::abs(gersh_hi)))) {
    ensure_spectrum();
    if (!(rho > spec.spectral_radius)) {
      e.method = HMethod::TwoPoint;
      e.h = e.h_lower = e.h_upper = kInf;
      e.seconds = t.seconds();
      return e;
    }
  }
  two_point(rho, e);
  e.seconds = t.seconds();
  explicit_rho = rho;
  explicit_h = e.h;
  if (auto* o = out())
    *o << "h(" << rho << ") = " << e.h << "  (" << e.iterations << " CG iterations, residual " << e.residual
       << ", " << e.seconds << " s)\n";
  if (s.callback && !s.callback(e)) interrupted = true;
  return e;
}

bool DistributedDesigner::Impl::prove_lambda_max_below(double s_try) {
  // Metzler A: s > lambda_max(A) iff s I - A is a nonsingular M-matrix iff some x > 0 has
  // (s I - A) x > 0. x from CG on (s I - A) x = 1; the test allows the rounding of the product.
  check(MatCopy(net->A(), P.get(), SAME_NONZERO_PATTERN), "MatCopy");
  check(MatScale(P.get(), -1.0), "MatScale");
  check(MatShift(P.get(), s_try), "MatShift");
  KspHandle k;
  check(KSPCreate(comm(), k.out()), "KSPCreate");
  check(KSPSetOperators(k.get(), P.get(), P.get()), "KSPSetOperators");
  check(KSPSetType(k.get(), KSPCG), "KSPSetType");
  PC pc;
  check(KSPGetPC(k.get(), &pc), "KSPGetPC");
  check(PCSetType(pc, PCJACOBI), "PCSetType");
  check(KSPSetTolerances(k.get(), 1e-8, 0.0, PETSC_DEFAULT, s.cg_max_iter), "KSPSetTolerances");
  VecHandle one, x, y, ax;
  check(VecDuplicate(b[0].get(), one.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), x.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), y.out()), "VecDuplicate");
  check(VecDuplicate(b[0].get(), ax.out()), "VecDuplicate");
  check(VecSet(one.get(), 1.0), "VecSet");
  check(KSPSolve(k.get(), one.get(), x.get()), "KSPSolve");
  KSPConvergedReason reason;
  check(KSPGetConvergedReason(k.get(), &reason), "KSPGetConvergedReason");
  last_rho = kNaN;  // P now holds another matrix
  if (reason < 0) return false;
  PetscReal xmin = 0;
  check(VecMin(x.get(), nullptr, &xmin), "VecMin");
  if (!(xmin > 0)) return false;
  check(MatMult(P.get(), x.get(), y.get()), "MatMult");
  // y - gamma (s |x| + |A| |x|) > 0 everywhere (x > 0, so |x| = x)
  check(MatMult(net->abs_A(), x.get(), ax.get()), "MatMult");
  check(VecAXPY(ax.get(), std::abs(s_try), x.get()), "VecAXPY");
  check(VecAXPY(y.get(), -gamma_k(static_cast<double>(net->max_row_terms()) + 3.0), ax.get()), "VecAXPY");
  PetscReal ymin = 0;
  check(VecMin(y.get(), nullptr, &ymin), "VecMin");
  return ymin > 0;
}

bool DistributedDesigner::Impl::frequency_certificate(double rho, ExactResult& r) {
  if (!(last_rho == rho)) {
    HEvaluation e;
    two_point(rho, e);
    if (!e.stable) return false;
  }
  const Side sm = {{}, side[0].gram, side[0].y_fro2, side[0].res_fro, side[0].res_err, side[0].valid};
  const Side sp = plus_dominated ? Side{}
                                 : Side{{}, side[1].gram, side[1].y_fro2, side[1].res_fro, side[1].res_err, side[1].valid};
  // rigorous spectral enclosure: Gershgorin, tightened for a Metzler A by the M-matrix test
  double lmax_upper = gersh_hi, lmin_lower = gersh_lo;
  std::string how_max = "Gershgorin", how_min = "Gershgorin";
  if (gersh_hi >= rho) ensure_spectrum();
  if (gersh_hi >= rho && spec.metzler && spec.lambda_max < rho) {
    for (double f : {0.25, 0.5, 0.75, 0.9, 0.99}) {
      const double s_try = spec.lambda_max + f * (rho - spec.lambda_max);
      if (prove_lambda_max_below(s_try)) {
        lmax_upper = std::min(lmax_upper, s_try);
        how_max = "M-matrix test of s I - A (x > 0, (s I - A) x > 0)";
        break;
      }
    }
  }
  if (spec.nonnegative) {
    lmin_lower = std::max(lmin_lower, -lmax_upper);  // Perron-Frobenius
    how_min = "Perron-Frobenius (A >= 0)";
  }
  r.spectral_bound_method = "lambda_max: " + how_max + "; lambda_min: " + how_min;
  r.spectral_radius_upper = std::max(lmax_upper, -lmin_lower);
  if (!(rho > r.spectral_radius_upper)) return false;
  if (!sm.valid || (!plus_dominated && !sp.valid)) return false;
  const double P = static_cast<double>(size(comm()));
  auto block_norm_upper = [&](const Side& sd) {
    // |fl(G) - G| <= gamma_{n + P} |Y|^T |Y| (local sums, then a P-term reduction); eigenvalue
    // error <= c m u ||G|| (as the one-process bound)
    const double slack = gamma_k(static_cast<double>(n()) + P) * sd.y_fro2 + 10.0 * static_cast<double>(m()) * kU * sd.y_fro2;
    return std::sqrt(lambda_max_sym(sd.gram) + slack) * (1.0 + 4.0 * kU);
  };
  auto side_bound = [&](const Side& sd, double gap) {
    // true solution Y_hat + P^{-1} R, ||P^{-1}|| <= 1 / gap, ||R|| <= ||fl(R)|| + allowance
    const double rnorm = (sd.res_fro + sd.res_err) * (1.0 + 4.0 * kU);
    return block_norm_upper(sd) + rnorm / gap;
  };
  double worst = side_bound(sm, rho - lmax_upper);
  if (!plus_dominated) worst = std::max(worst, side_bound(sp, rho + lmin_lower));
  const double ub = std::sqrt(static_cast<double>(N)) * (1.0 + 4.0 * kU) * worst;
  r.h_upper = ub;
  if (plus_dominated) r.spectral_bound_method += "; z = -1 dominated (lambda_min(A) >= 0, Gershgorin)";
  // the root of theta_hat w^2 h_upper = (1 - margin) eta(w), as the one-process certificate:
  // omega*(h_upper / (1 - margin)) with the quotient rounded up
  const double scaled = ub / (1.0 - s.certificate_margin) * (1.0 + 4.0 * kU);
  const double wc = omega_star(scaled);
  r.omega_certified = wc;
  return wc > 0;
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
  r.omega = omega;
  d.interrupted = false;
  d.ensure_spectrum();
  const double sr = d.spec.spectral_radius;
  if (omega == 0.0) {
    r.rho = sr;
    r.at_spectral_radius = true;
    r.status = Status::Solved;
    r.message = "omega = 0: every rho > spectral radius is certified";
    r.seconds = t.seconds();
    return r;
  }
  const double L = d.eta(omega) / (d.theta * omega * omega);  // need h(rho) <= L
  auto hval = [&](double rho) {
    ++r.iterations;
    return d.h(rho).h;
  };
  // The same search as certificate::ExactDesigner::rho_min: Brent in t = log(rho - sr), the
  // answer the smallest t at which an evaluation found the condition satisfied.
  double t_feasible = kInf;
  auto g = [&](double tt) {
    if (d.interrupted) return -1.0;  // stops the search (reported below)
    const double hv = hval(sr + std::exp(tt));
    const double v = hv < kInf ? std::log(hv / L) : 1e300;
    if (v <= 0 && tt < t_feasible) t_feasible = tt;
    return v;
  };
  auto stopped = [&]() {
    r.status = Status::Interrupted;
    r.message = "stopped by the callback";
    r.seconds = t.seconds();
    return r;
  };
  const double scale = std::max(sr, 1e-3);
  double thi = std::log(scale * 1e-2);
  double ghi = g(thi);
  int guard = 0;
  while (ghi > 0 && guard++ < 60) {
    thi += std::log(4.0);
    ghi = g(thi);
  }
  if (d.interrupted) return stopped();
  if (ghi > 0) {
    r.status = Status::MaxIterations;
    r.message = "no rho found with h(rho) <= eta/(theta_hat omega^2)";
    r.seconds = t.seconds();
    return r;
  }
  double tlo = thi - std::log(4.0);
  double glo = g(tlo);
  const double tmin = std::log(std::max(sr, 1e-300) * 1e-15 + 1e-300);
  while (glo <= 0 && tlo > tmin && !d.interrupted) {
    thi = tlo;
    ghi = glo;
    tlo -= std::log(10.0);
    glo = g(tlo);
  }
  if (d.interrupted) return stopped();
  if (glo <= 0) {
    r.rho = sr + std::exp(tlo);
    r.h = hval(r.rho);
    r.at_spectral_radius = true;
    r.status = Status::Solved;
    r.message = "the condition holds down to the spectral radius (B has no component on the top eigenvector)";
    r.seconds = t.seconds();
    return r;
  }
  const double width = d.s.root_tol * (sr + std::exp(thi)) / std::exp(thi);
  double other = tlo;
  int its = 0;
  (void)linalg::brent(g, tlo, thi, glo, ghi, width, d.s.root_max_iter, &its, &other);
  if (d.interrupted) return stopped();
  const double tf = std::min(t_feasible, thi);
  r.rho = sr + std::exp(tf);
  r.h = hval(r.rho);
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
  const double sr = d.spec.spectral_radius;
  const double span = rm.rho - sr;
  std::vector<double> rhos;
  for (int k = 0; k < points - 1; ++k) rhos.push_back(sr + std::pow(10.0, -2.0 + 2.0 * k / (points - 1)) * span);
  rhos.push_back(rm.rho);
  FrontierResult f = frontier(rhos);
  f.timing.spectral_s = d.spec.lanczos_seconds - t0;
  f.rho_min_at_omega_1 = rm.rho;
  f.h_evaluations += rm.iterations;
  f.seconds = t.seconds();
  return f;
}

}  // namespace coevo::distributed
