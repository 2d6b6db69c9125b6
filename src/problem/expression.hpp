// Private to libcoevo (src/problem/): an ExpressionCost compiled with muparser. Not installed:
// muparser is a PRIVATE dependency, so no public header names it.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "coevo/core/types.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/problem/problem.hpp"

namespace mu {
class Parser;
}

namespace coevo::problem::detail {

/// f_i and grad f_i of one agent, compiled. Evaluation writes into an internal buffer: not
/// thread-safe (one instance per thread). `where` ("Problem: agents[1] (firm 1).cost") prefixes
/// every message; parse failures throw coevo::invalid_input naming the expression.
class CompiledCost {
 public:
  CompiledCost(const ExpressionCost& cost, Index p, const std::string& where);
  ~CompiledCost();
  CompiledCost(CompiledCost&&) noexcept;
  CompiledCost& operator=(CompiledCost&&) noexcept;
  CompiledCost(const CompiledCost&) = delete;
  CompiledCost& operator=(const CompiledCost&) = delete;

  [[nodiscard]] Index p() const { return m_p; }
  [[nodiscard]] double value(const gne::ConstRef& y) const;
  void gradient(const gne::ConstRef& y, gne::VecRef out) const;

 private:
  Index m_p = 0;
  std::string m_where;
  mutable std::vector<double> m_y;
  std::unique_ptr<mu::Parser> m_f;
  std::vector<std::unique_ptr<mu::Parser>> m_g;
};

/// Checks an ExpressionCost: gradient has p entries, mu and L finite with 0 <= mu <= L, every
/// expression parses, and at a few points of Y_i (projections of fixed pseudo-random points) each
/// gradient component agrees with a fourth-order central difference of f (relative 1e-5). Throws
/// coevo::invalid_input naming `where` and the component.
void check_expression_cost(const ExpressionCost& cost, const gne::Set& local, Index p, const std::string& where);

/// The quadratic game of make_game with the ExpressionCost agents' f_i left out (R_i = 0, r_i = 0):
/// the tracking part. `problem` is checked by the caller.
[[nodiscard]] gne::QuadraticGame tracking_game(const Problem& problem, double omega);

/// Y_i with Orthant{} (n = 0) resolved to the orthant of dimension p.
[[nodiscard]] gne::Set resolved_set(const gne::Set& s, Index p);

}  // namespace coevo::problem::detail
