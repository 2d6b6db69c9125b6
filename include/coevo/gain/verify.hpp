// Independent verification of a designed gain K at a rate rho (docs/gains.md section 5):
//  (a) the rigorous check of eq:LMI_test (omega = 1, Bbar = B K) on the certificate's X
//      (certificate::kyp_check_lmi_test: formation and Cholesky rounding covered);
//  (b) eq:LMI at K solved by the in-house SDP (certificate::certify_light_touch on the data
//      (A, B K, theta(K), eta(K)), checked on the printed inequality), then eq:MI rebuilt here with
//      Eigen from the returned X: lambda_max < 0, lambda_min(X) > 0 and an LLT of X; optionally
//      the SDP written as SDPA and solved by csdp too;
//  (c) the co-evolution (Algorithm alg:two_layer, coevolution::CoEvolution on the problem's game
//      at gain K): converged, the observed rate, and Theorem th:stability's bound
//      ||x_k - x*|| <= sqrt(cond X) rho^k ||x_0 - x*|| along the run.
#pragma once
#include <limits>
#include <string>

#include "coevo/gain/certify.hpp"

namespace coevo::gain {

struct VerifySettings {
  bool sdp = true;
  Index sdp_max_n = 80;       ///< the SDP is skipped above this n (dense LMI of size 2n + p)
  std::string sdpa_path;      ///< when set, the SDP handed to the solver is also written here (SDPA)
  bool csdp = false;          ///< solve the same SDP with the csdp program (skipped when absent)
  bool simulate = true;
  int max_steps = 400;
  double eps = 1e-11;         ///< ||x_{k+1} - x_k|| stop of the loop
  double gne_eps = 1e-13;     ///< natural-residual target of the GNE solves
};

struct GainVerification {
  bool kyp_check = false;  ///< (a) on the certificate's X (false when it has none)
  bool sdp_run = false, sdp_verified = false;
  double sdp_margin = std::numeric_limits<double>::quiet_NaN();
  double mi_lambda_max = std::numeric_limits<double>::quiet_NaN();  ///< eq:MI at the SDP's X
  double X_lambda_min = std::numeric_limits<double>::quiet_NaN();
  bool X_cholesky = false;
  bool csdp_run = false, csdp_verified = false;
  std::string csdp_message;
  bool simulated = false, converged = false;
  double observed_rate = std::numeric_limits<double>::quiet_NaN();
  bool bound_holds = false;  ///< Theorem th:stability's bound along the run (X of the certificate or SDP)
  bool state_constraint_active = false;
  int steps = 0;
  std::string message;
};

[[nodiscard]] GainVerification verify_gain(const GainModel& model, const Mat& K, double rho,
                                           const GainCertificate& certificate, const VerifySettings& settings = {});

/// lambda_max of eq:MI at (X, lambda) for gain K: [A'XA - rho^2 X + lambda c^2 I, A'X B K;
/// K'B'X A, K'B'X B K - lambda I], c = theta/eta (Eigen, symmetric part).
[[nodiscard]] double mi_lambda_max(const Mat& A, const Mat& BK, const Mat& X, double lambda, double c, double rho);

}  // namespace coevo::gain
