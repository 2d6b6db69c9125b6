// Design methods and their registry (used by coevo-market, coevo-design, --tables). A design
// method answers one question: at contraction rate rho, what is the largest omega in [0, 1] it
// certifies (its *certified gain*): the exact KYP test of eq:LMI_test, eq:LMI_test by the SDP
// solver (prop:controller-omega-BMI), the reduced start.lmi2 + eq:lmi2_controller
// (th:decomposition), ... together with its own independent verification (house rule: `verified`
// only after an eigenvalue / Cholesky check on the returned variables, never because a solver
// said "optimal"). The design (Algorithm alg:bisection's rho scan) and the frontier are built on
// that one function, with the search of coevo/certificate/search.hpp.
//
// A method runs on the general light-touch data (certificate::LightTouchProblem, produced by
// problem::to_light_touch for any coevo-problem/1 problem) or on a dynamics::MarketInstance (one
// producer of it, with the network structure the reduced method needs).
//
//   auto reg = coevo::certificate::builtin_methods();
//   auto d = coevo::certificate::design(*reg.find("exact"), lt);        // lt: LightTouchProblem
//   auto m = coevo::certificate::design(*reg.find("reduced"), inst);    // inst: MarketInstance
//
// Built-in methods register in register_builtin_methods() (src/certificate/builtin_methods.cpp),
// one line each.
#pragma once
#include <functional>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"

namespace coevo::dynamics {
struct MarketInstance;
}

namespace coevo::certificate {

struct LightTouchProblem;

/// A design method's answer at one rho: the largest omega it certifies there.
struct CertifiedGain {
  double rho = 0.0;
  double omega = 0.0;      ///< largest certified omega in [0, 1]; 0 when nothing is certified
  bool verified = false;   ///< the matrix inequality was checked independently on the returned variables
  Status status = Status::Unsolved;
  std::string message;
  double time_s = 0.0;
};

/// A method set up for one problem: the per-rho answer, and what the set-up learnt about A.
struct PreparedMethod {
  std::function<CertifiedGain(double rho)> largest_omega;
  /// The spectral radius of A when the set-up computed it (the exact method does), else NaN:
  /// design() then computes it itself. At 10^6 followers one Lanczos run costs tens of seconds.
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

/// A design method: a name, what it implements, and its set-ups.
struct Method {
  std::string name;         ///< as given to --methods
  std::string description;  ///< one line, with the paper label it implements
  std::function<CertifiedGain(const dynamics::MarketInstance&, double rho)> largest_omega;
  /// Optional: the set-up shared by every rho of one instance (the exact method's spectral
  /// information and constants), returning the per-rho answer with the same meaning as
  /// largest_omega. design() and frontier() use it when present.
  std::function<PreparedMethod(const dynamics::MarketInstance&)> prepare;
  /// Optional: the set-up on the general light-touch data. Empty: the method is not applicable
  /// to a general problem (the reduced method needs A = alpha I - tau L); `not_applicable` says why.
  std::function<PreparedMethod(const LightTouchProblem&)> prepare_general;
  std::string not_applicable = "not applicable to a general problem";

  /// prepare(inst) when present, else largest_omega bound to inst (spectral radius unknown).
  [[nodiscard]] PreparedMethod for_instance(const dynamics::MarketInstance& inst) const;
  /// prepare_general(p); throws coevo::invalid_input with `not_applicable` when it is empty.
  [[nodiscard]] PreparedMethod for_problem(const LightTouchProblem& p) const;
  [[nodiscard]] bool applies_to_general() const { return static_cast<bool>(prepare_general); }
};

/// One design (Algorithm alg:bisection's rho scan): the smallest rho on the grid rho_0,
/// rho_0 + step, ... <= 1 at which the method certifies omega >= omega_min, and that omega.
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
  /// The spectral radius of A used for the grid start (from the method's set-up, or computed);
  /// NaN when the design did not need it (a given rho).
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();
};

/// What a design's callback sees after each test (one largest_omega call: one rho tested).
struct DesignInfo {
  std::string method;      ///< the method's name (empty for frontier() on a bare PreparedMethod)
  double rho = 0.0;        ///< the rho just tested
  double omega = 0.0;      ///< the omega certified there (0 when none)
  bool verified = false;   ///< that omega was verified independently
  Status status = Status::Unsolved;
  int tests = 0;           ///< largest_omega calls so far, this one included
  double elapsed_s = 0.0;  ///< seconds since the design (or frontier) started
};

struct DesignSettings {
  double rho_start = 0.01;  ///< paper: epsilon = 0.01
  double rho_step = 0.01;   ///< paper: varsigma = 0.01
  double omega_min = 0.01;  ///< the grid search's smallest omega that counts as a design (paper: epsilon); not applied at a given rho
  /// Start the rho grid at the spectral radius of A (no smaller rho can be certified).
  bool start_at_spectral_radius = true;
  bool verbose = false;           ///< one line per test on *log
  std::ostream* log = nullptr;    ///< null: standard output (coevo::log_stream)
  /// Called once per test (per largest_omega call). Returning false stops the design or frontier
  /// with Status::Interrupted; the design keeps only a point certified before the stop.
  std::function<bool(const DesignInfo&)> callback;
  [[nodiscard]] std::optional<std::string> validate() const;
};

class MethodRegistry {
 public:
  /// Throws invalid_input if the name is empty, already taken, or the function is empty.
  void add(Method method);
  [[nodiscard]] const Method* find(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] bool empty() const { return m_methods.empty(); }
  [[nodiscard]] const std::vector<Method>& methods() const { return m_methods; }

 private:
  std::vector<Method> m_methods;
};

/// The methods compiled into this libcoevo: exact, reduced, full (in that order).
void register_builtin_methods(MethodRegistry& registry);
/// A registry with the built-in methods.
[[nodiscard]] MethodRegistry builtin_methods();

/// Algorithm alg:bisection's rho scan on a method's largest_omega (see Design). With `rho` set,
/// designs for that rho only: the largest verified omega at rho, however small (found = a
/// verified omega > 0; omega_min is the grid search's threshold only). settings.callback is
/// called after each test; when it returns false the design stops with Status::Interrupted,
/// keeping a point only if that test (or an earlier one) certified it.
[[nodiscard]] Design design(const Method& method, const dynamics::MarketInstance& inst,
                            const DesignSettings& settings = {}, std::optional<double> rho = std::nullopt);
/// The same on the general light-touch data (method.for_problem(p)).
[[nodiscard]] Design design(const Method& method, const LightTouchProblem& p, const DesignSettings& settings = {},
                            std::optional<double> rho = std::nullopt);

/// The same on a method already set up for `inst` (method.for_instance(inst)): a caller that
/// designs and then draws the frontier pays the set-up once.
[[nodiscard]] Design design(const PreparedMethod& prepared, const std::string& method_name,
                            const dynamics::MarketInstance& inst, const DesignSettings& settings = {},
                            std::optional<double> rho = std::nullopt);
/// The same on a method set up for the light-touch data p (method.for_problem(p)).
[[nodiscard]] Design design(const PreparedMethod& prepared, const std::string& method_name, const LightTouchProblem& p,
                            const DesignSettings& settings = {}, std::optional<double> rho = std::nullopt);

/// The (omega, rho) frontier: largest_omega at each rho of the grid, one entry per rho. When
/// settings.callback returns false after test k, entries k+1, ... are not tested: omega 0,
/// not verified, Status::Interrupted (settings' rho grid fields are not used here).
[[nodiscard]] std::vector<CertifiedGain> frontier(const Method& method, const dynamics::MarketInstance& inst,
                                                  const std::vector<double>& rhos,
                                                  const DesignSettings& settings = {});
[[nodiscard]] std::vector<CertifiedGain> frontier(const Method& method, const LightTouchProblem& p,
                                                  const std::vector<double>& rhos,
                                                  const DesignSettings& settings = {});
/// The same on a method already set up (DesignInfo::method is method_name).
[[nodiscard]] std::vector<CertifiedGain> frontier(const PreparedMethod& prepared, const std::vector<double>& rhos,
                                                  const DesignSettings& settings = {},
                                                  const std::string& method_name = {});

}  // namespace coevo::certificate
