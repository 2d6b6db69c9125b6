// The game model: a generalized Nash game with external state x (paper eq:single_prob) in
// variational form (paper eq:vGNE): find y in K(x) = Y ∩ Omega(x) with
//   (z - y)' F(y, x) >= 0  for all z in K(x),
// where F(y, x) = col(grad_{y_i} J_i(y, x)) is the pseudo-gradient, Y = Y_1 x ... x Y_N the
// local sets and Omega(x) the shared constraints
//   C y <= d + E x,   C_eq y = d_eq + E_eq x,   g_k(y, x) <= 0 (convex in y; Ipopt route only).
// The shared constraints are affine in the state so that state constraints can be recast as
// coupling constraints (paper rem:state_constraints).
//
// Any type with the members of `Game` is a game (no base class). Its scalar, scalar_t<G>, is
// G::Scalar when G declares one (double otherwise): y, x and F(y, x) are VecX<scalar_t<G>>, and
// the solvers iterate in that scalar (double and long double are compiled in libcoevo). The data
// of the local sets and of the shared rows C, d, E stay double (exact in any wider scalar). The solvers are templates over
// it (gne/extragradient.hpp, gne/forward_backward.hpp); optional members unlock more:
//   GameWithCosts      cost(i, y, x) = J_i          -> best-response check (gne/best_response.hpp)
//   GameWithConstants  constants()   = eta, ell, theta -> step sizes from the theory
//   QuadraticCosts     agent_hessian(i) = d^2 J_i / dy_i^2 (constant) -> best response by the in-house QP
#pragma once
#include <cstdint>
#include <concepts>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "coevo/core/scalar_types.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::gne {

/// A shared convex inequality g(y, x) <= 0 (convex in y), handled through the Ipopt projection.
struct SharedNonlinear {
  std::function<double(const Vec& y, const Vec& x)> value;
  std::function<void(const Vec& y, const Vec& x, Vec& grad_y)> gradient;
  std::string name;
};

/// Omega(x): C y <= d + E x, C_eq y = d_eq + E_eq x, g_k(y, x) <= 0. Empty matrices mean "no rows";
/// an E (or E_eq) with zero columns means E = 0.
struct SharedConstraints {
  SpMat C;      ///< l x p
  Vec d;        ///< l
  SpMat E;      ///< l x n, or l x 0 / 0 x 0 for no state dependence
  SpMat C_eq;   ///< l_eq x p
  Vec d_eq;     ///< l_eq
  SpMat E_eq;   ///< l_eq x n, or empty
  std::vector<SharedNonlinear> nonlinear;
  std::vector<std::string> names, names_eq;  ///< optional row names for diagnostics
  /// Set by a game that owns these rows (QuadraticGame): a value unique to this content of
  /// C, C_eq and the game's local set, so projectors may reuse their setup between solves.
  /// 0 (the default, e.g. rows built by hand) means unknown: projectors rebuild every time.
  std::uint64_t revision = 0;

  [[nodiscard]] Index rows() const { return d.size(); }
  [[nodiscard]] Index rows_eq() const { return d_eq.size(); }
  [[nodiscard]] bool empty() const { return rows() == 0 && rows_eq() == 0 && nonlinear.empty(); }
  /// out = d + E x.
  void rhs(const Vec& x, Vec& out) const {
    out = d;
    if (E.cols() > 0 && E.rows() > 0) out.noalias() += E * x;
  }
  /// out = d_eq + E_eq x.
  void rhs_eq(const Vec& x, Vec& out) const {
    out = d_eq;
    if (E_eq.cols() > 0 && E_eq.rows() > 0) out.noalias() += E_eq * x;
  }
  /// The same in a wider scalar S (the double data are exact in S).
  template <typename S>
    requires(!std::is_same_v<S, double>)
  void rhs(const VecX<S>& x, VecX<S>& out) const {
    out = d.template cast<S>();
    if (E.cols() > 0 && E.rows() > 0) out.noalias() += E.template cast<S>() * x;
  }
  template <typename S>
    requires(!std::is_same_v<S, double>)
  void rhs_eq(const VecX<S>& x, VecX<S>& out) const {
    out = d_eq.template cast<S>();
    if (E_eq.cols() > 0 && E_eq.rows() > 0) out.noalias() += E_eq.template cast<S>() * x;
  }
  /// Name of inequality row k (or "shared row k").
  [[nodiscard]] std::string row_name(Index k) const {
    return k < static_cast<Index>(names.size()) ? names[static_cast<std::size_t>(k)]
                                                : "shared row " + std::to_string(k);
  }
  [[nodiscard]] std::string row_name_eq(Index k) const {
    return k < static_cast<Index>(names_eq.size()) ? names_eq[static_cast<std::size_t>(k)]
                                                   : "shared equality " + std::to_string(k);
  }
  /// Throws invalid_input unless the sizes fit p decision variables and an n-dimensional state.
  void validate(Index p, Index n) const;
};

/// Constants of paper standing:strong_monotonicity: F(., x) is eta-strongly monotone and
/// ell-Lipschitz, ||grad_x F|| <= theta.
struct MonotonicityConstants {
  double eta = 0.0;    ///< lambda_min of the symmetric part of the Jacobian d F / d y
  double ell = 0.0;    ///< Lipschitz constant of F(., x) (spectral norm of the Jacobian)
  double theta = 0.0;  ///< spectral norm of d F / d x
  bool exact = false;  ///< true when global and exact (affine F), false for local estimates
};

/// The scalar of a game: G::Scalar if G declares it, else double.
template <typename G>
struct scalar_of {
  using type = double;
};
template <typename G>
  requires requires { typename G::Scalar; }
struct scalar_of<G> {
  using type = typename G::Scalar;
};
template <typename G>
using scalar_t = typename scalar_of<std::remove_cvref_t<G>>::type;

/// The contract every game satisfies (see the file comment), in three parts so that a type that
/// misses one is told which:
///   AgentBlocks       N agents, agent i owns y.segment(block_offset(i), block_size(i)) (contiguous),
///                     p = dimension() = sum_i p_i, n = state_dimension() (0: no state)
///   FeasibleSetData   the local set Y (gne/sets.hpp) and the shared constraints Omega(x)
///   PseudoGradient    out = F(y, x), the stacked partial gradients (paper eq:vGNE)
/// This is exactly what the GNE solvers (gne/extragradient.hpp, gne/forward_backward.hpp), the
/// residuals (gne/residuals.hpp) and the feasibility checks call.
template <typename G>
concept AgentBlocks = requires(const G& g, Index i) {
  { g.num_agents() } -> std::convertible_to<Index>;
  { g.block_offset(i) } -> std::convertible_to<Index>;
  { g.block_size(i) } -> std::convertible_to<Index>;
  { g.dimension() } -> std::convertible_to<Index>;        // p = sum_i p_i
  { g.state_dimension() } -> std::convertible_to<Index>;  // n (0 for a game without state)
};

template <typename G>
concept FeasibleSetData = requires(const G& g) {
  { g.local_set() } -> std::convertible_to<const ProductSet&>;                  // Y = Y_1 x ... x Y_N
  { g.shared_constraints() } -> std::convertible_to<const SharedConstraints&>;  // Omega(x)
};

template <typename G>
concept PseudoGradient = requires(const G& g, const VecX<scalar_t<G>>& y, const VecX<scalar_t<G>>& x,
                                  VecX<scalar_t<G>>& out) {
  g.pseudo_gradient(y, x, out);  // out = F(y, x), paper eq:vGNE
};

template <typename G>
concept Game = AgentBlocks<G> && FeasibleSetData<G> && PseudoGradient<G>;

/// A game that can also evaluate each agent's cost J_i(y, x).
template <typename G>
concept GameWithCosts = Game<G> && requires(const G& g, Index i, const VecX<scalar_t<G>>& y,
                                            const VecX<scalar_t<G>>& x) {
  { g.cost(i, y, x) } -> std::convertible_to<scalar_t<G>>;
};

/// A game that knows its constants eta, ell, theta.
template <typename G>
concept GameWithConstants = Game<G> && requires(const G& g) {
  { g.constants() } -> std::convertible_to<MonotonicityConstants>;
};

/// A game whose costs are quadratic in the agent's own variables, with constant Hessian
/// H_i = d^2 J_i / d y_i^2 (symmetric positive definite): best responses are QPs.
template <typename G>
concept QuadraticCosts = GameWithCosts<G> && requires(const G& g, Index i) {
  { g.agent_hessian(i) } -> std::convertible_to<MatX<scalar_t<G>>>;
};

/// Optional run-time refinement of QuadraticCosts: a game type whose instances may or may not
/// have quadratic costs (FileGame) says so through quadratic_costs().
template <typename G>
bool has_quadratic_costs(const G& g) {
  if constexpr (requires { { g.quadratic_costs() } -> std::convertible_to<bool>; }) return g.quadratic_costs();
  else return QuadraticCosts<G>;
}

}  // namespace coevo::gne
