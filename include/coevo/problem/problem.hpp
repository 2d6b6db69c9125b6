// The general co-evolution problem of paper sec:problem_description: a GNEP with external
// influence Gamma = (I, (J_i), (Y_i), (A, B)) (eq:single_prob) over the LTI system x+ = A x + B u
// (eq:linear_dynamics), with the linear controller u = K y (eq:controller) and the costs
//   J_i(y, x) = 1/2 ||A x + B K y - xbar_i||^2_{Q_i} + f_i(y_i)        (eq:costfun_new),
//   f_i(y_i)  = 1/2 y_i' R_i y_i + r_i' y_i,
// shared and state-dependent constraints Omega(x) = {C y <= d + E x} and optional bounds on the
// next state (rem:state_constraints). The controller structure is the light-touch family
// K = omega Kbar, Kbar = [Kbar_1 ... Kbar_N], Kbar_i m x p_i (the paper's K_i = omega I_m is
// Kbar_i = I_m, which needs p_i = m; a general Kbar lifts that).
//
// The influencer market is one producer of a Problem (problem::from_market); the GNE solvers get
// a gne::QuadraticGame from make_game; the light-touch designs a certificate::LightTouchProblem
// from to_light_touch (problem/light_touch.hpp); the constants eta, ell, theta, theta_hat from
// problem/constants.hpp. The file format is docs/problem-format.md (problem/io.hpp).
//
//   coevo::problem::Problem pb;
//   pb.A = A; pb.B = B;                                   // sparse (dense: A.sparseView())
//   pb.agents.push_back({.name = "firm 0", .Kbar = Mat::Identity(m, m),
//                        .Q = coevo::gne::Weight::scalar(1.0), .xbar = xbar0,
//                        .cost = coevo::problem::QuadraticCost{R0, r0},
//                        .local = coevo::gne::BudgetSet{m, 2.0}, .polyhedron = {}});
//   pb.shared.push_back({.C = C, .d = d, .E = {}, .names = {}});   // C y <= d (+ E x)
//   pb.x0 = Vec::Zero(n);
//   const auto props = pb.validate();                     // throws on bad data; props.schur ...
//   auto game = coevo::problem::make_game(pb, 0.5);       // K_i = 0.5 Kbar_i
#pragma once
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::problem {

/// f_i(y_i) = 1/2 y_i' R_i y_i + r_i' y_i. R_i symmetric p_i x p_i (empty: zero), r_i of size
/// p_i (empty: zero).
struct QuadraticCost {
  Mat R;
  Vec r;
};

/// f_i(y_i) given by expressions (muparser, as in the gnep-anchor/1 reader) in the agent's own
/// variables y[0], ..., y[p_i - 1], with its gradient (p_i expressions, df_i/dy_i[k]) and two
/// user-supplied bounds on Y_i (the agent's local set):
///   mu: f_i is mu-strongly convex on Y_i, <g(y) - g(z), y - z> >= mu ||y - z||^2, g = grad f_i,
///   L:  grad f_i is L-Lipschitz on Y_i,  ||g(y) - g(z)|| <= L ||y - z||.
/// Per agent because F = tracking part + col(grad f_i) is block separable in the f part: the
/// constants of Standing Assumption standing:strong_monotonicity follow as
///   eta(omega) >= lambda_min(sym(omega^2 M + blkdiag(R_i or mu_i I))),
///   ell(omega) <= ||omega^2 M + blkdiag(R_i or 0)|| + max_i L_i        (problem/constants.hpp).
/// The bounds are NOT verified by the type system: problem/bounds.hpp checks them by sampling and
/// along trajectories, and reports a violation. The gradient is checked against central
/// differences of f at a few points of Y_i by Problem::check (an inconsistent gradient is an
/// error naming the agent and the component).
struct ExpressionCost {
  std::string f;                      ///< f_i(y_i)
  std::vector<std::string> gradient;  ///< p_i expressions, gradient[k] = df_i / dy_i[k]
  double mu = 0.0;                    ///< supplied strong-convexity modulus (>= 0)
  double L = 0.0;                     ///< supplied Lipschitz constant of grad f_i (>= mu)
};

/// The agent-local part f_i of the cost.
using LocalCost = std::variant<QuadraticCost, ExpressionCost>;

/// A polyhedron {G y_i <= h} in the agent's own coordinates (in addition to its local set).
struct LocalRows {
  Mat G;  ///< rows x p_i
  Vec h;  ///< rows
};

/// One agent of the game.
struct Agent {
  std::string name;             ///< for diagnostics ("agent i" when empty)
  Mat Kbar;                     ///< m x p_i nominal gain (p_i = Kbar.cols()); K_i = omega Kbar_i
  gne::Weight Q = gne::Weight::scalar(1.0);  ///< Q_i (n x n): scalar, diagonal or dense, PSD
  Vec xbar;                     ///< set point xbar_i (size n)
  LocalCost cost;               ///< f_i
  gne::Set local = gne::Orthant{};  ///< Y_i (dimension p_i)
  std::optional<LocalRows> polyhedron;  ///< optional extra rows G y_i <= h

  [[nodiscard]] Index p() const { return Kbar.cols(); }
};

/// Shared rows C y <= d + E x (E empty: no state dependence), paper eq:single_prob's Omega(x).
struct SharedRows {
  SpMat C;  ///< l x p
  Vec d;    ///< l
  SpMat E;  ///< l x n or empty
  std::vector<std::string> names;  ///< optional, one per row
};

/// lower <= A x + B K y <= upper on the next state (rem:state_constraints); +-inf: no bound.
struct StateBounds {
  Vec lower, upper;
};

/// What validate() finds that is a property of the data, not an error in it.
struct Properties {
  Index n = 0, m = 0, N = 0, p = 0;
  bool symmetric_A = false;
  double spectral_radius = 0.0;  ///< of A + B H (A without H; dense eigensolver or Arnoldi)
  bool schur = false;            ///< spectral_radius < 1 (Theorem th:stability needs it)
  bool kbar_identity = false;    ///< every Kbar_i = I_m (the paper's K_i = omega I_m)
  bool kbar_uniform = false;     ///< every Kbar_i equal (then Bbar = [B Kbar_1 ... B Kbar_1])
  /// True when the designs can run: A Schur. Otherwise `message` says why not (with the
  /// pre-stabilizing remedy of the remark after Theorem th:stability).
  bool design_ready = false;
  std::string message;
};

/// The general problem.
struct Problem {
  std::string name;
  SpMat A;  ///< n x n (any n; symmetric or not)
  SpMat B;  ///< n x m
  std::vector<Agent> agents;
  std::vector<SharedRows> shared;
  std::optional<StateBounds> next_state_bounds;
  Vec x0;  ///< initial state (size n; empty: zero)
  /// Optional pre-stabilizing state feedback (remark after Theorem th:stability): the regulator
  /// applies u = H x + K y through B, so the loop, the game and the designs see A + B H (m x n,
  /// dense). gain::prestabilize (coevo/gain/prestabilize.hpp) designs one; docs/gains.md.
  std::optional<Mat> H;

  [[nodiscard]] Index n() const { return A.rows(); }
  [[nodiscard]] Index m() const { return B.cols(); }
  [[nodiscard]] Index N() const { return static_cast<Index>(agents.size()); }
  /// p = sum_i p_i.
  [[nodiscard]] Index p() const;
  /// Offset of agent i's block in y = col(y_1, ..., y_N).
  [[nodiscard]] Index offset(Index i) const;
  /// Kbar = [Kbar_1 ... Kbar_N] (m x p).
  [[nodiscard]] Mat Kbar() const;
  /// The initial state (x0, or zero when x0 is empty).
  [[nodiscard]] Vec initial_state() const;
  /// A + B H when H is set (the closed-loop matrix every consumer uses), A otherwise.
  [[nodiscard]] SpMat closed_loop_A() const;
  /// True when some agent's f_i is an ExpressionCost (then make_expression_game, not make_game).
  [[nodiscard]] bool has_expression_costs() const;

  /// Throws coevo::invalid_input naming the field and the agent ("Problem: agents[2] (firm 2).Q:
  /// expected a symmetric matrix, found ...") for bad sizes, NaN/Inf, non-symmetric or indefinite
  /// Q_i / R_i, negative weights, bad sets and constraint rows, lower > upper. An unstable A is
  /// not an error (the game and the loop are defined for any A): it is reported in the returned
  /// Properties (schur = false, design_ready = false, message).
  Properties validate() const;
  /// The checks of validate() alone, without the properties (no spectral radius of A: at large n
  /// that is a Lanczos / Arnoldi run). What make_game and Constants call.
  void check() const;
};

/// The quadratic game at gain omega: K_i = omega Kbar_i (eq:controller), Q_i, xbar_i, R_i, r_i,
/// Y_i, the agents' polyhedra and the shared rows, and the next-state bounds. Validates first;
/// throws coevo::invalid_input when omega is not finite or negative, or when some agent has an
/// ExpressionCost (use make_expression_game, problem/expression_game.hpp).
[[nodiscard]] gne::QuadraticGame make_game(const Problem& problem, double omega);

/// The name of agent i for messages: its name, or "agent i".
[[nodiscard]] std::string agent_label(const Problem& problem, Index i);

}  // namespace coevo::problem
