// What every LMI test of the paper reports (LmiTestResult: the variables of one matrix
// inequality at fixed data and their independent check), and the settings they share
// (docs/certificates.md). Names: an "LMI test" is one of the paper's matrix inequalities solved
// and checked here; a "design method" searches (omega, rho) with one (certificate/methods.hpp)
// and reports a "certified gain"; an SDP "solution check" is the solver's own check of its
// iterates (sdp/). An LMI test is `verified` only after the paper's matrix inequality
// has been rebuilt from the returned (rounded) variables with plain Eigen and its extreme
// eigenvalue found negative (positive) by a margin; a solver status never decides it.
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"
#include "coevo/lmi/model.hpp"

namespace coevo::certificate {

/// How the cone of solutions (X, lambda) is cut to one bounded slice (docs/certificates.md):
///  - TraceX: trace(X) = n, lambda >= 0 free, margin t maximized. Without loss of generality
///    (any strictly feasible (X, lambda) scaled by n / trace(X) > 0 stays strictly feasible) and
///    bounded (X ⪰ 0 with trace n; lambda through the (1,1) block whenever its coefficient is
///    nonzero, else through `lambda_cap`).
///  - LambdaOne: lambda = 1 (the paper's remark), margin t maximized with trace(X) <= n *
///    `trace_cap`: that cap is a bound, not w.l.o.g. (it can only lose certificates that need a
///    huge X); a certificate found is valid all the same.
enum class Normalization { TraceX, LambdaOne };

/// The form of the light-touch LMI handed to the SDP solver. The certificate is always checked
/// on the printed eq:LMI_test, whichever is solved.
///  - AsPrinted: eq:LMI_test literally, blocks (n, N m, n), Bbar = [B ... B].
///  - Compressed: the equivalent (Schur complement of -X, and Bbar = sqrt(N) B U^T with
///    U^T U = I_m) blocks (n, m): [A'XA - rho^2 X + lambda c^2 w^2 I, w A'X Bt; ., w^2 Bt'X Bt -
///    lambda I], Bt = sqrt(N) B (docs/certificates.md has the proof).
enum class Formulation { AsPrinted, Compressed };

struct LmiTestResult;

struct Settings {
  Normalization normalization = Normalization::TraceX;
  Formulation formulation = Formulation::Compressed;
  double lambda_cap = 1e6;  ///< lambda <= lambda_cap * n when lambda is otherwise unbounded
  double trace_cap = 1e6;   ///< LambdaOne: trace(X) <= trace_cap * n
  /// A strict inequality holds when its margin exceeds verify_rel_tol * max(1, max|entry|).
  double verify_rel_tol = 1e-9;
  /// The SDP solver. Empty: lmi::default_backend() (our interior-point solver).
  lmi::SdpBackend backend;
  /// Called once per LMI solve with every certificate a search (largest_omega, smallest_rho,
  /// frontier, improved_search) computes, verified or not: progress output for long designs
  /// (core/log.hpp). Returning false stops the search: no further LMI is solved and the search
  /// returns the best certificate verified so far (a returned certificate is verified whatever
  /// stopped the search).
  std::function<bool(const LmiTestResult&)> callback;

  /// The first bad field, or nothing.
  [[nodiscard]] std::optional<std::string> validate() const;
};

/// The constants of the game a certificate used (paper standing:strong_monotonicity).
struct ConstantsUsed {
  double theta = 0.0;          ///< theta (or theta_hat * omega for K = omega (1^T (x) I))
  double eta = 0.0;            ///< eta at the certificate's gain
  double theta_over_eta = 0.0; ///< the ratio in the LMI
  std::string source;          ///< e.g. "theta_hat = ||q|| ||A|| ||B||, eta(omega) exact"
};

/// One LMI test: feasibility at fixed data, its variables and its independent check (a
/// certificate in the mathematical sense when `verified`).
struct LmiTestResult {
  std::string label;          ///< paper label, e.g. "eq:LMI_test"
  Status status = Status::Unsolved;  ///< the SDP solver's status (informative only)
  std::string message;        ///< one line: solver status and the verification's worst block
  bool verified = false;      ///< the printed inequality holds at the returned variables
  double margin = 0.0;        ///< independent: min(-lambda_max(M), lambda_min(X)) (>0 = holds)
  double solver_margin = 0.0; ///< the SDP's t (normalization-dependent, not trusted)
  double rho = 0.0;
  double omega = 1.0;
  Mat X;                      ///< the Lyapunov matrix (empty for scalar certificates)
  double lambda = 0.0;
  double cond_X = 0.0;        ///< lambda_max(X) / lambda_min(X) (convergence constant sqrt)
  ConstantsUsed constants;
  Index sdp_variables = 0;
  Index sdp_dimension = 0;
  double time_s = 0.0;
};

/// The old name.
using Certificate = LmiTestResult;

}  // namespace coevo::certificate
