// Theorem th:stability through eq:LMI (docs/certificates.md): for the closed loop
// x+ = A x + B K y*(x) with ||y*(x) - y*(x')|| <= (theta/eta) ||x - x'|| (eq:IQC), find X ≻ 0 and
// lambda >= 0 with
//   [A'XA - rho^2 X + lambda (theta/eta)^2 I,  A'X B K; (X B K)'A,  (BK)'X BK - lambda I] ⪯ 0,
// and the best certified rate by bisection on rho.
#pragma once
#include "coevo/certificate/lmi_certificate.hpp"

namespace coevo::certificate {

/// The data of eq:LMI: A (n x n, Schur), B (n x m), K (m x p), and theta / eta >= 0.
struct StabilityData {
  Mat A;
  Mat B;
  Mat K;
  double theta_over_eta = 0.0;
  /// Throws coevo::invalid_input naming the bad argument (sizes, finiteness, sign).
  void validate() const;
};

/// eq:LMI at a given rho in (0, 1]. Throws coevo::invalid_input for bad data or settings.
LmiTestResult certify_stability(const StabilityData& data, double rho, const Settings& settings = {});

/// The result of a bisection on rho.
struct RateResult {
  bool certified = false;  ///< some rho <= rho_hi was verified
  double rho = 1.0;        ///< the smallest verified rho found
  double rho_infeasible = 0.0;  ///< the largest rho known not to certify (lower end)
  LmiTestResult certificate;      ///< the certificate at `rho`
  int lmi_solves = 0;
  double time_s = 0.0;
};

/// Smallest rho in (rho_lo, rho_hi] certified by eq:LMI, to absolute accuracy `tol`. rho_lo
/// defaults to the spectral radius of A (no rho below it can certify: A'XA ⪯ rho^2 X fails).
RateResult best_rate(const StabilityData& data, const Settings& settings = {}, double tol = 1e-6,
                     double rho_hi = 1.0);

}  // namespace coevo::certificate
