// The quadratic game of paper eq:costfun_new and eq:single_prob_example_schematic:
//   J_i(y, x) = 1/2 ||A x + B K y - xbar_i||^2_{Q_i} + 1/2 y_i' R_i y_i + r_i' y_i,
//   K y = sum_i K_i y_i,
// so that (paper sec:synthesis_analysis)
//   F_i(y, x) = K_i' B' Q_i (A x + B K y - xbar_i) + R_i y_i + r_i,
//   dF/dy = [K_i' B' Q_i B K_j]_{ij} + blkdiag(R_i),   dF/dx = col(K_i' B' Q_i A).
// A and B are sparse, Q_i is a scalar, a diagonal or (for small n only) a dense matrix; no
// n x n dense matrix is ever formed for scalar or diagonal weights. One evaluation of F costs
// O(nnz(B) + n) when every Q_i is scalar and O(N (nnz(B) + n)) when diagonal; A x is computed once
// per state (cached by value).
//
//   coevo::gne::QuadraticGame game(A, B);                    // x+ = A x + B u
//   for (int i = 0; i < N; ++i)
//     game.add_agent({.K = omega * Mat::Identity(m, m),     // u = omega * sum_i y_i
//                     .Q = Weight::scalar(q[i]), .xbar = xbar[i],
//                     .R = r[i] * Mat::Identity(m, m), .local = BudgetSet{m, budget[i]}});
//   game.add_shared_rows(C_income, iota);                   // sum_i y_i^j <= iota^j
//   game.set_next_state_bounds(Vec::Zero(n), xmax);         // 0 <= A x + B K y <= xmax
//   coevo::gne::SolodovTseng<QuadraticGame> solver;
//   auto r = solver.solve(game, x_k);                       // warm-started at every call
//
// The game is a template on its scalar Real: QuadraticGame = BasicQuadraticGame<double>, and
// BasicQuadraticGame<long double> runs the GNE solvers and the co-evolution loop in extended
// precision (A, B, K_i, Q_i, xbar_i, R_i, r_i in Real). Both are compiled in libcoevo
// (src/gne/quadratic_game.cpp; definitions in detail/quadratic_game_impl.hpp). The local sets and
// the shared rows (user rows and the next-state bounds C = +-B K) are stored in double
// (gne/game.hpp), the eta/ell/theta constants are computed in double (they only set steps).
// AffineGame is double only.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "coevo/core/scalar_types.hpp"
#include "coevo/gne/game.hpp"
#include "coevo/gne/sets.hpp"

namespace coevo::gne {

enum class WeightKind { Scalar, Diagonal, Dense };

/// A weight Q_i: scalar q I, diagonal diag(v) or dense symmetric Q (all positive semidefinite).
template <typename Real>
struct BasicWeight {
  using Kind = WeightKind;
  using Vec = VecX<Real>;
  using Mat = MatX<Real>;
  Kind kind = Kind::Scalar;
  Real s = 1;
  Vec diag;
  Mat dense;
  static BasicWeight scalar(Real q) { return {Kind::Scalar, q, {}, {}}; }
  static BasicWeight diagonal(Vec v) { return {Kind::Diagonal, Real(0), std::move(v), {}}; }
  static BasicWeight full(Mat Q) { return {Kind::Dense, Real(0), {}, std::move(Q)}; }
  /// out = Q v.
  void apply(const Vec& v, Vec& out) const;
};
using Weight = BasicWeight<double>;

/// One agent (firm) of the quadratic game.
template <typename Real>
struct BasicQuadraticAgent {
  using Vec = VecX<Real>;
  using Mat = MatX<Real>;
  Mat K;                ///< m x p_i gain K_i (paper eq:controller)
  BasicWeight<Real> Q;  ///< Q_i (n x n as scalar, diagonal or dense)
  Vec xbar;             ///< set point xbar_i (size n)
  Mat R;                ///< p_i x p_i symmetric R_i (may be empty: zero)
  Vec r;                ///< linear term r_i (size p_i, may be empty: zero)
  Set local = Orthant{};  ///< Y_i; its dimension must be p_i = K.cols()
  std::string name;     ///< for diagnostics ("agent i" when empty)
};
using QuadraticAgent = BasicQuadraticAgent<double>;

template <typename Real>
class BasicQuadraticGame {
 public:
  using Scalar = Real;  ///< gne::scalar_t of the game
  using Vec = VecX<Real>;
  using Mat = MatX<Real>;
  using SpMat = SpMatX<Real>;
  using Triplet = TripletX<Real>;
  using Agent = BasicQuadraticAgent<Real>;

  /// x+ = A x + B u with A n x n and B n x m (sparse). Throws invalid_input on bad sizes.
  BasicQuadraticGame(SpMat A, SpMat B);

  /// Appends agent i = num_agents(); validates sizes, symmetry of R_i and Q_i, finiteness.
  void add_agent(Agent agent);
  /// Appends shared rows C y <= d + E x (E may be empty: no state dependence; double data).
  void add_shared_rows(const coevo::SpMat& C, const coevo::Vec& d, const coevo::SpMat& E = {},
                       std::vector<std::string> names = {});
  /// Appends shared equalities C_eq y = d_eq + E_eq x.
  void add_shared_equalities(const coevo::SpMat& C_eq, const coevo::Vec& d_eq, const coevo::SpMat& E_eq = {});
  /// State constraints on the next state, lower <= A x + B K y <= upper (paper
  /// rem:state_constraints), recast as 2n (or fewer, for infinite bounds) shared rows that are
  /// affine in x. Rebuilt automatically when a gain changes.
  void set_next_state_bounds(coevo::Vec lower, coevo::Vec upper);

  /// Update data without rebuilding the game (invalidate the cached constants and rows).
  void set_gain(Index i, Mat K_i);
  void set_target(Index i, Vec xbar_i);

  // ---- the Game concept ----
  [[nodiscard]] Index num_agents() const { return static_cast<Index>(m_agents.size()); }
  [[nodiscard]] Index block_offset(Index i) const { return m_offsets[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Index block_size(Index i) const { return m_agents[static_cast<std::size_t>(i)].K.cols(); }
  [[nodiscard]] Index dimension() const { return m_p; }
  [[nodiscard]] Index state_dimension() const { return m_A.rows(); }
  [[nodiscard]] Index input_dimension() const { return m_B.cols(); }
  [[nodiscard]] const ProductSet& local_set() const { return m_local; }
  [[nodiscard]] const SharedConstraints& shared_constraints() const;
  /// out = F(y, x) (paper eq:vGNE with the costs of eq:costfun_new).
  void pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const;
  /// J_i(y, x).
  [[nodiscard]] Real cost(Index i, const Vec& y, const Vec& x) const;
  /// H_i = K_i' B' Q_i B K_i + R_i.
  [[nodiscard]] Mat agent_hessian(Index i) const;
  /// Exact eta, ell, theta (global: F is affine). Computed once (p x p eigenproblems) and cached.
  [[nodiscard]] MonotonicityConstants constants() const;
  /// The p x p Jacobian dF/dy (exact, formed from m x m blocks B' Q_i B).
  [[nodiscard]] Mat jacobian_y() const;
  /// Forget the per-state cache (A x and F(0, x)); the next evaluation recomputes it. For benchmarks.
  void reset_state_cache() const { m_cache_valid = false; }
  /// Evaluate F as J y + F(0, x) with the dense p x p Jacobian (cached) when p^2 is below
  /// `dense_factor` * (nnz(B) + n) (default 4): one iteration then costs O(p^2) instead of
  /// O(N (nnz(B) + n)), and a solve O(nnz(A) + N nnz(B)) once per state plus O(p^2) per iteration.
  void set_dense_factor(double f) { m_dense_factor = f; }

  /// u = K y (size m) and the next state A x + B K y.
  [[nodiscard]] Vec input(const Vec& y) const;
  [[nodiscard]] Vec next_state(const Vec& y, const Vec& x) const;

  [[nodiscard]] const SpMat& A() const { return m_A; }
  [[nodiscard]] const SpMat& B() const { return m_B; }
  [[nodiscard]] const Agent& agent(Index i) const { return m_agents[static_cast<std::size_t>(i)]; }

 private:
  void invalidate() const;
  void state_offset(const Vec& x) const;  // fills m_cache_Ax for x (cached by value)
  [[nodiscard]] SpMat BK() const;          // n x p sparse

  SpMat m_A, m_B;
  std::vector<Agent> m_agents;
  std::vector<Index> m_offsets;
  Index m_p = 0;
  ProductSet m_local;
  SharedConstraints m_user;  // rows added by the user
  std::optional<std::pair<coevo::Vec, coevo::Vec>> m_state_bounds;
  bool m_all_scalar = true;
  std::vector<Vec> m_Btxbar;  // B' Q_i xbar_i (m), precomputed

  // caches (mutable: const evaluation with lazy state; not safe for concurrent calls on one object)
  mutable SharedConstraints m_shared;
  mutable bool m_shared_valid = false;
  mutable std::optional<MonotonicityConstants> m_constants;
  mutable Vec m_cache_x, m_cache_Ax;
  mutable bool m_cache_valid = false;
  mutable Vec m_u, m_v, m_w, m_t;
  mutable std::optional<Mat> m_J;  // dense dF/dy (cached)
  mutable Vec m_cache_F0;          // F(0, x) for the cached state
  double m_dense_factor = 4.0;
  void pseudo_gradient_sparse(const Vec& y, Vec& out) const;
};

using QuadraticGame = BasicQuadraticGame<double>;

/// An affine game F(y, x) = M y + q + E_F x with costs
/// J_i = 1/2 y_i' M_ii y_i + y_i' (sum_{j != i} M_ij y_j + q_i + (E_F x)_i) (the costs whose partial
/// gradients give F). Small and dense; used for tests and for user-built affine games.
class AffineGame {
 public:
  AffineGame(Mat M, Vec q, std::vector<Index> block_sizes, Mat E_F = {});
  void set_local_set(ProductSet Y);  ///< default: R^p as boxes (-inf, inf) per agent
  SharedConstraints& shared() { return m_shared; }

  [[nodiscard]] Index num_agents() const { return static_cast<Index>(m_sizes.size()); }
  [[nodiscard]] Index block_offset(Index i) const { return m_offsets[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Index block_size(Index i) const { return m_sizes[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Index dimension() const { return m_M.rows(); }
  [[nodiscard]] Index state_dimension() const { return m_E.cols(); }
  [[nodiscard]] const ProductSet& local_set() const { return m_local; }
  [[nodiscard]] const SharedConstraints& shared_constraints() const { return m_shared; }
  void pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const;
  [[nodiscard]] double cost(Index i, const Vec& y, const Vec& x) const;
  [[nodiscard]] Mat agent_hessian(Index i) const;
  [[nodiscard]] MonotonicityConstants constants() const;
  [[nodiscard]] const Mat& M() const { return m_M; }
  [[nodiscard]] const Vec& q() const { return m_q; }

 private:
  Mat m_M, m_E;
  Vec m_q;
  std::vector<Index> m_sizes, m_offsets;
  ProductSet m_local;
  SharedConstraints m_shared;
};

/// eta, ell for a constant Jacobian J: lambda_min((J + J')/2) and ||J||_2.
MonotonicityConstants constants_of_jacobian(const Mat& J);

namespace detail {
/// A value never returned before in this process (SharedConstraints::revision).
std::uint64_t next_shared_revision();
}  // namespace detail

}  // namespace coevo::gne

#include "coevo/gne/detail/quadratic_game_impl.hpp"

// The GNE solvers on the quadratic game are compiled once, in libcoevo
// (src/gne/quadratic_game_solvers.cpp), so a program that uses them does not compile them again.
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/forward_backward.hpp"

namespace coevo::gne {
extern template struct BasicWeight<double>;
extern template struct BasicWeight<long double>;
extern template class BasicQuadraticGame<double>;
extern template class BasicQuadraticGame<long double>;
extern template class ProjectionSolver<QuadraticGame, ProjectionMethod::Extragradient>;
extern template class ProjectionSolver<QuadraticGame, ProjectionMethod::SolodovTseng>;
extern template class ForwardBackward<QuadraticGame>;
extern template class ProjectionSolver<BasicQuadraticGame<long double>, ProjectionMethod::Extragradient>;
extern template class ProjectionSolver<BasicQuadraticGame<long double>, ProjectionMethod::SolodovTseng>;
extern template class ForwardBackward<BasicQuadraticGame<long double>>;
}  // namespace coevo::gne
