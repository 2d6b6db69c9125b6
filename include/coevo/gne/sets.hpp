// Feasible sets of the agents (the local sets Y_i of paper eq:single_prob) with exact Euclidean
// projections, and their Cartesian product Y = Y_1 x ... x Y_N.
//
//   Box        {lo <= y <= hi}            clamp                          (entries may be +-inf)
//   Orthant    {y >= 0}                   max(y, 0)
//   Simplex    {y >= 0, 1'y = b}          sort-based threshold (Held-Wolfe-Crowder 1974)
//   BudgetSet  {y >= 0, 1'y <= b}         max(y, 0) if feasible, else the simplex projection
//   Ball       {||y - c|| <= r}           radial scaling
//   Halfspace  {a'y <= b}                 y - max(0, a'y - b) a / ||a||^2
//   ConvexSet  {lo <= y <= hi, g_k(y) <= 0} projection as an NLP solved by Ipopt (src/gne/ipopt_projection.cpp)
//
// Every polyhedral set also gives its rows G y <= h (and equalities) so that a polyhedron
// {C y <= d} intersected with Y can be projected by the in-house QP (gne/polyhedral_projection.hpp).
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "coevo/core/scalar_types.hpp"

namespace coevo::gne {

using ConstRef = Eigen::Ref<const Vec>;
using VecRef = Eigen::Ref<Vec>;

/// Linear description of a polyhedral set in global coordinates: G y <= h, G_eq y = h_eq.
struct LinearRows {
  std::vector<Triplet> G, G_eq;  ///< (row, column, value) with columns already offset
  std::vector<double> h, h_eq;
  std::vector<std::string> names, names_eq;  ///< one per row, for diagnostics
};

/// {lo <= y <= hi}; use +-infinity for missing bounds.
struct Box {
  Vec lower, upper;
  Box() = default;
  Box(Vec lo, Vec hi);
  [[nodiscard]] Index dimension() const { return lower.size(); }
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
  void append_rows(Index offset, LinearRows& rows, const std::string& name) const;
};

/// The nonnegative orthant of R^n.
struct Orthant {
  Index n = 0;
  [[nodiscard]] Index dimension() const { return n; }
  void project(const ConstRef& z, VecRef out) const { out = z.cwiseMax(0.0); }
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const { return y.minCoeff() >= -tol; }
  void append_rows(Index offset, LinearRows& rows, const std::string& name) const;
};

/// {y >= 0, 1'y = b}, b > 0.
struct Simplex {
  Index n = 0;
  double b = 1.0;
  [[nodiscard]] Index dimension() const { return n; }
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
  void append_rows(Index offset, LinearRows& rows, const std::string& name) const;
};

/// The budget set {y >= 0, 1'y <= b}, b >= 0 (a firm's advertising budget in
/// paper eq:single_prob_example_schematic).
struct BudgetSet {
  Index n = 0;
  double b = 1.0;
  [[nodiscard]] Index dimension() const { return n; }
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
  void append_rows(Index offset, LinearRows& rows, const std::string& name) const;
};

/// {||y - center|| <= radius}.
struct Ball {
  Vec center;
  double radius = 1.0;
  [[nodiscard]] Index dimension() const { return center.size(); }
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
};

/// {a'y <= b}, a != 0.
struct Halfspace {
  Vec a;
  double b = 0.0;
  [[nodiscard]] Index dimension() const { return a.size(); }
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const { return a.dot(y) - b <= tol; }
  void append_rows(Index offset, LinearRows& rows, const std::string& name) const;
};

/// A smooth convex inequality g(y) <= 0 with its gradient (and optionally its Hessian).
struct ConvexFunction {
  std::function<double(const Vec& y)> value;
  std::function<void(const Vec& y, Vec& grad)> gradient;
  std::function<void(const Vec& y, Mat& hess)> hessian;  ///< optional (else quasi-Newton)
  std::string name;
};

/// A general convex set {lower <= y <= upper, g_k(y) <= 0}; the projection is the NLP
/// min 1/2 ||y - z||^2 over the set, solved by Ipopt (throws backend_unavailable without it).
struct ConvexSet {
  Box box;
  std::vector<ConvexFunction> inequalities;
  double tol = 1e-12;  ///< Ipopt tolerance of the projection NLP
  [[nodiscard]] Index dimension() const { return box.dimension(); }
  void project(const ConstRef& z, VecRef out) const;  // src/gne/ipopt_projection.cpp
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
};

/// One agent's local set.
using Set = std::variant<Box, Orthant, Simplex, BudgetSet, Ball, Halfspace, ConvexSet>;

[[nodiscard]] Index dimension(const Set& s);
/// True for Box, Orthant, Simplex, BudgetSet, Halfspace (the sets with append_rows).
[[nodiscard]] bool is_polyhedral(const Set& s);

/// Cartesian product of sets, one block per agent (or several blocks per agent).
///
///   coevo::gne::ProductSet Y;
///   Y.add(coevo::gne::BudgetSet{5, 100.0});   // agent 1: y_1 in R^5, 1'y_1 <= 100
///   Y.add(coevo::gne::Box{lo, hi});           // agent 2
///   Y.project(z, y);                         // exact, O(p log p)
class ProductSet {
 public:
  ProductSet() = default;
  /// Appends a block; throws invalid_input if the set's data are inconsistent.
  void add(Set s, std::string name = {});
  [[nodiscard]] Index dimension() const { return m_dim; }
  [[nodiscard]] Index num_blocks() const { return static_cast<Index>(m_sets.size()); }
  [[nodiscard]] const Set& block(Index k) const { return m_sets[static_cast<std::size_t>(k)]; }
  [[nodiscard]] Index offset(Index k) const { return m_offsets[static_cast<std::size_t>(k)]; }
  [[nodiscard]] const std::string& name(Index k) const { return m_names[static_cast<std::size_t>(k)]; }
  /// out = P_Y(z), block by block (exact for every kind but ConvexSet, which uses Ipopt).
  void project(const ConstRef& z, VecRef out) const;
  [[nodiscard]] bool contains(const ConstRef& y, double tol) const;
  [[nodiscard]] bool is_polyhedral() const;
  /// Rows of every polyhedral block (throws invalid_input if a block is not polyhedral).
  void append_rows(LinearRows& rows) const;

 private:
  std::vector<Set> m_sets;
  std::vector<std::string> m_names;
  std::vector<Index> m_offsets;
  Index m_dim = 0;
};

/// out = P_Y(z) in the scalar S (double or long double: the GNE solvers call it with the game's
/// scalar, gne::scalar_t). The sets' data are double, exact in S; ConvexSet blocks (Ipopt) are
/// double only and throw invalid_input for another S.
template <typename S>
void project(const ProductSet& Y, const VecX<S>& z, VecX<S>& out);

}  // namespace coevo::gne

#include "coevo/gne/detail/sets_impl.hpp"
