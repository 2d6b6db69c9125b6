// problem::ExpressionGame: the tracking part (gne::QuadraticGame) plus the expression f_i.
#include "coevo/problem/expression_game.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/problem/constants.hpp"
#include "expression.hpp"

namespace coevo::problem {

struct ExpressionGame::Impl {
  std::vector<std::optional<detail::CompiledCost>> costs;  // one per agent; empty for quadratic f_i
  Problem problem;                                         // for the constants, computed on demand
  double omega = 0.0;
  mutable std::optional<gne::MonotonicityConstants> constants;
};

namespace {
gne::QuadraticGame checked_tracking(const Problem& problem, double omega) {
  if (!std::isfinite(omega) || omega < 0) {
    std::ostringstream os;
    os << omega;
    validate::fail("ExpressionGame: omega", "a finite value >= 0", os.str());
  }
  problem.check();
  return detail::tracking_game(problem, omega);
}
}  // namespace

ExpressionGame::ExpressionGame(const Problem& problem, double omega)
    : m_track(checked_tracking(problem, omega)), m(std::make_unique<Impl>()) {
  m->problem = problem;
  m->omega = omega;
  for (Index i = 0; i < problem.N(); ++i) {
    const auto& a = problem.agents[static_cast<std::size_t>(i)];
    if (const auto* e = std::get_if<ExpressionCost>(&a.cost))
      m->costs.emplace_back(std::in_place, *e, a.p(), "Problem: " + agent_label(problem, i) + ".cost");
    else
      m->costs.emplace_back(std::nullopt);
  }
}

ExpressionGame::~ExpressionGame() = default;
ExpressionGame::ExpressionGame(ExpressionGame&&) noexcept = default;
ExpressionGame& ExpressionGame::operator=(ExpressionGame&&) noexcept = default;

gne::MonotonicityConstants ExpressionGame::constants() const {
  // p x p eigenproblems (problem/constants.hpp): only when a solver asks
  if (!m->constants) m->constants = Constants(m->problem).at(m->omega);
  return *m->constants;
}

bool ExpressionGame::is_expression(Index i) const {
  if (i < 0 || i >= num_agents()) throw invalid_input("ExpressionGame::is_expression: agent index " + std::to_string(i) + " outside [0, " + std::to_string(num_agents()) + ")");
  return m->costs[static_cast<std::size_t>(i)].has_value();
}

void ExpressionGame::pseudo_gradient(const Vec& y, const Vec& x, Vec& out) const {
  m_track.pseudo_gradient(y, x, out);  // checks the sizes of y and x
  Vec g;
  for (Index i = 0; i < num_agents(); ++i) {
    const auto& c = m->costs[static_cast<std::size_t>(i)];
    if (!c) continue;
    g.resize(c->p());
    c->gradient(y.segment(block_offset(i), c->p()), g);
    out.segment(block_offset(i), c->p()) += g;  // F_i = d/dy_i (tracking) + grad f_i(y_i), eq:vGNE
  }
}

double ExpressionGame::cost(Index i, const Vec& y, const Vec& x) const {
  double J = m_track.cost(i, y, x);
  if (const auto& c = m->costs.at(static_cast<std::size_t>(i))) J += c->value(y.segment(block_offset(i), c->p()));
  return J;  // eq:costfun_new
}

ExpressionGame make_expression_game(const Problem& problem, double omega) { return ExpressionGame(problem, omega); }

}  // namespace coevo::problem
