// Internal to src/distributed/exact_design*.cpp: the distributed designer's state (Impl) and
// the constants its rigorous bounds use. Not installed.
#pragma once
#include "coevo/distributed/exact_design.hpp"

#include <slepceps.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <vector>

#include "coevo/core/log.hpp"
#include "coevo/linalg/rounding.hpp"
#include "coevo/linalg/symmetric_eigen.hpp"

namespace coevo::distributed {

using certificate::Backing;
using certificate::ExactResult;
using certificate::FrontierResult;
using certificate::HEvaluation;
using certificate::HMethod;
using certificate::RhoMinResult;
using certificate::SpectralInfo;

namespace exact_impl {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kU = linalg::kUnitRoundoff;
using linalg::gamma_k;

/// PETSc log events of the designer's own steps (-log_view): symmetry check, Gershgorin scan,
/// Lanczos, h(rho), certificate.
struct Events {
  PetscLogEvent symmetry = 0, scan = 0, lanczos = 0, h = 0, certificate = 0;
};
inline const Events& events() {
  static const Events e = [] {
    Events ev;
    PetscClassId id = 0;
    PetscClassIdRegister("coevo design", &id);
    PetscLogEventRegister("CoevoSymmetry", id, &ev.symmetry);
    PetscLogEventRegister("CoevoScan", id, &ev.scan);
    PetscLogEventRegister("CoevoLanczos", id, &ev.lanczos);
    PetscLogEventRegister("CoevoH", id, &ev.h);
    PetscLogEventRegister("CoevoCertificate", id, &ev.certificate);
    return ev;
  }();
  return e;
}
/// Begins a log event here, ends it at scope exit.
class EventScope {
 public:
  explicit EventScope(PetscLogEvent e) : m_e(e) { PetscLogEventBegin(m_e, 0, 0, 0, 0); }
  ~EventScope() { PetscLogEventEnd(m_e, 0, 0, 0, 0); }
  EventScope(const EventScope&) = delete;
  EventScope& operator=(const EventScope&) = delete;

 private:
  PetscLogEvent m_e;
};

/// Largest eigenvalue of the symmetric positive semidefinite G (0 for an empty G), clipped at 0.
inline double lambda_max_psd(const coevo::Mat& G) { return std::max(0.0, linalg::lambda_max_sym(G)); }

}  // namespace exact_impl
using namespace exact_impl;  // NOLINT: internal header of two .cpp files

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
    coevo::Mat y_local;  // block CG: this rank's rows of Y (warm start)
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
  bool lanczos(bool need_max, bool need_min, double vals[2], int& steps);
  void set_scalar();
  void two_point(double rho, HEvaluation& e);
  /// Block CG for (rho I -+ A) Y = B on side k: 1 solved (the side's Gram, residual and
  /// allowance set), 0 when the block Gram matrix loses rank (the caller runs the per-column KSP
  /// from sd.y, set to the block iterate), -1 when P is indefinite.
  int block_cg(int k, double rho, HEvaluation& e);
  HEvaluation h(double rho);
  bool prove_lambda_max_below(double s_try);
  bool frequency_certificate(double rho, ExactResult& r);
  double omega_star(double hval) const { return hval < kInf ? scalar.omega_star_from_h(hval) : 0.0; }
};

}  // namespace coevo::distributed
