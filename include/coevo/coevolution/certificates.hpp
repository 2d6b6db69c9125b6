// The registry of light-touch certificate methods used by `coevo-market` (and --tables).
// A method answers one question: at contraction rate rho, what is the largest omega in [0, 1]
// it certifies for the instance (prop:controller-omega-BMI / eq:LMI_test, the reduced
// start.lmi2 + eq:lmi2_controller, an exact frequency-domain test, ...), together with its own
// independent verification of the returned matrix inequality (house rule: a certificate is
// `verified` only after an eigenvalue / Cholesky check on the returned variables, never because a
// solver said "optimal"). Everything else — Algorithm alg:bisection's (omega, rho) design, the
// (omega, rho) frontier, the tables — is built on that one function.
//
// Certificate modules register their methods in register_builtin_certificate_methods()
// (src/coevolution/certificate_methods.cpp), one line each:
//   registry.add({"full", "eq:LMI_test by the in-house SDP solver", &full_largest_omega, {}});
#pragma once
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/dynamics/case_study.hpp"

namespace coevo::coevolution {

/// One answer of a method at a fixed rho.
struct CertifiedGain {
  double rho = 0.0;
  double omega = 0.0;      ///< largest certified omega in [0, 1]; 0 when nothing is certified
  bool verified = false;   ///< the matrix inequality was checked independently on the returned variables
  Status status = Status::Unsolved;
  std::string message;
  double time_s = 0.0;
};

/// A method set up for one instance: the per-rho answer, and what the set-up learnt about A_F.
struct PreparedMethod {
  std::function<CertifiedGain(double rho)> largest_omega;
  /// The spectral radius of A_F when the set-up computed it (the exact method does), else NaN:
  /// design() then computes it itself. At 10^6 followers one Lanczos run costs tens of seconds.
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

struct CertificateMethod {
  std::string name;         ///< as given to --methods
  std::string description;  ///< one line, with the paper label it implements
  std::function<CertifiedGain(const dynamics::MarketInstance&, double rho)> largest_omega;
  /// Optional: the set-up shared by every rho of one instance (the exact method's spectral
  /// information and constants), returning the per-rho answer with the same meaning as
  /// largest_omega. design() and frontier() use it when present.
  std::function<PreparedMethod(const dynamics::MarketInstance&)> prepare;

  /// prepare(inst) when present, else largest_omega bound to inst (spectral radius unknown).
  [[nodiscard]] PreparedMethod for_instance(const dynamics::MarketInstance& inst) const;
};

/// One design (Algorithm alg:bisection): the smallest rho on the grid rho_0, rho_0 + step, ... < 1
/// at which the method certifies omega >= omega_min, and that omega.
struct Design {
  std::string method;
  double omega = 0.0;
  double rho = std::numeric_limits<double>::quiet_NaN();
  bool verified = false;
  bool found = false;
  Status status = Status::Unsolved;
  std::string message;
  double time_s = 0.0;         ///< total over the calls
  int evaluations = 0;         ///< calls of largest_omega
  /// The spectral radius of A_F used for the grid start (from the method's set-up, or computed);
  /// NaN when the design did not need it (a given rho).
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

struct DesignSettings {
  double rho_start = 0.01;  ///< paper: epsilon = 0.01
  double rho_step = 0.01;   ///< paper: varsigma = 0.01
  double omega_min = 0.01;  ///< the grid search's smallest omega that counts as a design (paper: epsilon); not applied at a given rho
  /// Start the rho grid at the spectral radius of A_F (no smaller rho can be certified).
  bool start_at_spectral_radius = true;
  [[nodiscard]] std::optional<std::string> validate() const;
};

class CertificateRegistry {
 public:
  /// Throws invalid_input if the name is empty, already taken, or the function is empty.
  void add(CertificateMethod method);
  [[nodiscard]] const CertificateMethod* find(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] bool empty() const { return m_methods.empty(); }
  [[nodiscard]] const std::vector<CertificateMethod>& methods() const { return m_methods; }

 private:
  std::vector<CertificateMethod> m_methods;
};

/// The methods compiled into this libcoevo (possibly none).
void register_builtin_certificate_methods(CertificateRegistry& registry);
/// A registry with the built-in methods.
[[nodiscard]] CertificateRegistry builtin_certificate_methods();

/// Algorithm alg:bisection on a method's largest_omega (see Design). With `rho` set, designs for
/// that rho only: the largest verified omega at rho, however small (found = a verified omega > 0;
/// omega_min is the grid search's threshold only).
[[nodiscard]] Design design(const CertificateMethod& method, const dynamics::MarketInstance& inst,
                            const DesignSettings& settings = {}, std::optional<double> rho = std::nullopt);

/// The same on a method already set up for `inst` (method.for_instance(inst)): a caller that
/// designs and then draws the frontier pays the set-up once.
[[nodiscard]] Design design(const PreparedMethod& prepared, const std::string& method_name,
                            const dynamics::MarketInstance& inst, const DesignSettings& settings = {},
                            std::optional<double> rho = std::nullopt);

/// The (omega, rho) frontier: largest_omega at each rho of the grid.
[[nodiscard]] std::vector<CertifiedGain> frontier(const CertificateMethod& method,
                                                  const dynamics::MarketInstance& inst,
                                                  const std::vector<double>& rhos);
/// The same on a method already set up for the instance.
[[nodiscard]] std::vector<CertifiedGain> frontier(const PreparedMethod& prepared, const std::vector<double>& rhos);

}  // namespace coevo::coevolution
