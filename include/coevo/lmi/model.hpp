// An LMI model: variables, matrix inequalities (strict ones through one margin t), linear
// equalities, an objective; compiled to the SDP solver's SDPA-form problem (sdp/problem.hpp) with
// sparse coefficient blocks, and the solution mapped back (docs/lmi.md).
//
//   coevo::lmi::Model m;
//   auto X = m.symmetric(n, "X");
//   m.add_lmi(A.transpose() * X * A - X, coevo::lmi::Sense::NegativeDefinite, "lyapunov");
//   m.add_lmi(X, coevo::lmi::Sense::PositiveDefinite, "X > 0");
//   m.add_equality(coevo::lmi::trace(X), double(n));   // normalization (see docs/lmi.md)
//   m.maximize_margin();                                 // max t: E <= -t I, X >= t I
//   auto compiled = m.compile();                         // compiled.problem is an sdp::Problem
//   ... x = SDP solution ...
//   auto values = compiled.values(x);                    // X as a matrix
//   auto check = m.verify(values);                       // independent eigenvalue check
#pragma once
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/status.hpp"
#include "coevo/lmi/expression.hpp"
#include "coevo/sdp/problem.hpp"
#include "coevo/sdp/settings.hpp"

namespace coevo::lmi {

/// The sense of a matrix inequality. The *Definite senses are strict: they are imposed with
/// the model's margin t (E ⪯ -t I, E ⪰ t I) and count towards the verified margin.
enum class Sense { NegativeSemidefinite, NegativeDefinite, PositiveSemidefinite, PositiveDefinite };

/// A linear form in the model's scalars: constant + sum coef * (scalar k of variable v).
struct LinearForm {
  double constant = 0.0;
  std::vector<std::pair<Index, double>> terms;  ///< (global scalar index, coefficient)
};

/// trace(V) and the value of a 1 x 1 variable as linear forms.
LinearForm trace(const Variable& v);
LinearForm value(const Variable& s);

/// Values of every variable of a model, indexed by Variable::id (dense n x n matrices).
struct Values {
  std::vector<Mat> of;
  [[nodiscard]] const Mat& operator[](const Variable& v) const {
    return of[static_cast<std::size_t>(v.id)];
  }
  [[nodiscard]] Mat& operator[](const Variable& v) { return of[static_cast<std::size_t>(v.id)]; }
  [[nodiscard]] double scalar(const Variable& s) const { return (*this)[s](0, 0); }
};

/// One constraint's independent check: its extreme eigenvalue at the given values.
struct ConstraintCheck {
  std::string name;
  Sense sense = Sense::NegativeSemidefinite;
  Index size = 0;
  double extreme_eigenvalue = 0.0;  ///< lambda_max for NSD/ND, lambda_min for PSD/PD
  double scale = 0.0;               ///< max |entry| of the evaluated matrix (for tolerances)
  bool holds = false;               ///< strict ones: margin > tolerance; others: >= -tolerance
};

/// The result of Model::verify: every constraint evaluated at the values (dense, Eigen's
/// SelfAdjointEigenSolver; no solver output is used except the values themselves).
struct Verification {
  bool verified = false;    ///< every constraint holds (strict ones with a positive margin)
  double margin = 0.0;      ///< min over strict constraints of -lambda_max / lambda_min
  double max_violation = 0.0;  ///< max over non-strict constraints of their violation (>= 0)
  std::vector<ConstraintCheck> constraints;
  std::string message;      ///< one line: the worst constraint
};

/// The compiled SDP and the map back to the model's variables.
struct Compiled {
  sdp::Problem problem;  ///< SDPA form: min c'x s.t. sum x_i F_i - F_0 ⪰ 0
  /// model scalar k = substitution[k].constant + sum coef * x_j (x = the SDP variables).
  std::vector<LinearForm> substitution;
  std::optional<Index> margin_index;  ///< 0-based SDP variable holding t, if any
  std::vector<Variable> variables;    ///< the model's variables (for values())
  std::vector<Index> scalar_offset;   ///< per variable id: its first global scalar index

  /// The model's variables at the SDP point x (size problem.num_variables()).
  [[nodiscard]] Values values(const Vec& x) const;
  /// The margin t at x (0 when the model has no strict constraint).
  [[nodiscard]] double margin(const Vec& x) const;
};

/// A model of linear matrix inequalities.
class Model {
 public:
  /// Variables. Names are used in messages and in docs only.
  Variable symmetric(Index n, std::string name);
  Variable diagonal(Index n, std::string name);
  Variable scaled_identity(Index n, std::string name);
  Variable scalar(std::string name);

  /// Matrix inequalities. The expression must be square (and is used through its symmetric
  /// part). Returns the constraint's index.
  Index add_lmi(const SymmetricBlocks& blocks, Sense sense, std::string name);
  Index add_lmi(const Expr& e, Sense sense, std::string name);
  /// Scalar inequality form(x) >= 0 (> 0 with strict = true, through the margin).
  Index add_nonnegative(const LinearForm& form, bool strict, std::string name);
  /// form(x) == rhs; compiled by eliminating one scalar (no equality rows reach the SDP).
  void add_equality(const LinearForm& form, double rhs);

  /// Objective: maximize the margin t of the strict constraints (the default when any strict
  /// constraint exists). `cap` adds t <= cap (keeps the optimum bounded when the model alone
  /// does not).
  void maximize_margin(std::optional<double> cap = std::nullopt);
  /// Objective: minimize form(x). Strict constraints then use a fixed margin `fixed_margin`.
  void minimize(const LinearForm& form, double fixed_margin = 0.0);

  [[nodiscard]] Compiled compile() const;

  /// Evaluates constraint `index` at `values` (dense, symmetric part).
  [[nodiscard]] Mat evaluate(Index index, const Values& values) const;
  /// Evaluates any expression at `values` (dense).
  [[nodiscard]] Mat evaluate(const Expr& e, const Values& values) const;
  /// Independent check of every constraint at `values`. A strict constraint holds when its
  /// margin exceeds `rel_tol * max(1, scale)`; a non-strict one when its violation is below it.
  [[nodiscard]] Verification verify(const Values& values, double rel_tol = 1e-9) const;

  [[nodiscard]] const std::vector<Variable>& variables() const noexcept { return m_vars; }
  [[nodiscard]] const std::string& name(const Variable& v) const {
    return m_names[static_cast<std::size_t>(v.id)];
  }
  [[nodiscard]] Index num_scalars() const noexcept { return m_num_scalars; }
  [[nodiscard]] Index scalar_offset(const Variable& v) const {
    return m_offsets[static_cast<std::size_t>(v.id)];
  }
  [[nodiscard]] Index num_constraints() const noexcept {
    return static_cast<Index>(m_lmis.size());
  }

 private:
  struct Lmi {
    SymmetricBlocks blocks;
    Sense sense;
    std::string name;
  };
  struct Equality {
    LinearForm form;
    double rhs;
  };
  Variable add_variable(Index n, Structure s, std::string name);
  void check_variable(const Variable& v, const char* where) const;

  std::vector<Variable> m_vars;
  std::vector<std::string> m_names;
  std::vector<Index> m_offsets;
  Index m_num_scalars = 0;
  std::vector<Lmi> m_lmis;
  std::vector<Equality> m_equalities;
  bool m_minimize = false;
  LinearForm m_cost;
  double m_fixed_margin = 0.0;
  std::optional<double> m_margin_cap;
};

/// The outcome of an SDP solve as the LMI layer needs it (any backend).
struct SdpOutcome {
  Status status = Status::Unsolved;
  std::string message;
  Vec x;  ///< the SDPA-form x (primal variables of (P))
  int iterations = 0;
  double time_s = 0.0;
};

/// Anything that solves an SDPA-form problem: our interior-point solver (sdp_backend, sdp/solver.hpp) or an
/// external program on the exported file (csdp_backend).
using SdpBackend = std::function<SdpOutcome(const sdp::Problem&)>;

/// Runs the `csdp` executable on the exported SDPA file (temporary files, output discarded).
/// For development and as an independent reference; throws coevo::backend_unavailable when the
/// program cannot be run.
SdpBackend csdp_backend(std::string executable = "csdp");

/// Our interior-point SDP solver (coevo::sdp::Solver) as a backend, with the given settings.
SdpBackend sdp_backend(const sdp::Settings& settings);
/// sdp_backend with the solver's default settings: what the certificates use unless told.
SdpBackend default_backend();

/// A solved model: the SDP outcome, the variables, the solver's margin and the independent check.
struct Solution {
  SdpOutcome sdp;
  Values values;
  double solver_margin = 0.0;  ///< t as returned by the SDP solver (not trusted)
  Verification verification;   ///< Model::verify at `values`: the only basis of `verified`
  Index sdp_variables = 0;
  Index sdp_dimension = 0;
  double time_s = 0.0;         ///< compile + solve + verify
};

/// compile(), backend, values(), verify(). Values are those of the returned x even when the
/// status is not usable (the check decides); x is replaced by zeros when it has the wrong size.
Solution solve(const Model& model, const SdpBackend& backend, double rel_tol = 1e-9);

}  // namespace coevo::lmi
