// problem::Problem: validation, properties, the quadratic game at a gain omega.
#include "coevo/problem/problem.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "coevo/core/errors.hpp"
#include "coevo/core/validate.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "expression.hpp"

namespace coevo::problem {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string dims(Index r, Index c) { return std::to_string(r) + " x " + std::to_string(c); }

[[noreturn]] void fail(const std::string& field, const std::string& expected, const std::string& found) {
  validate::fail("Problem: " + field, expected, found);
}

void check_finite(const SpMat& M, const std::string& field) { validate::finite(M, "Problem: " + field); }
void check_finite(const Mat& M, const std::string& field) { validate::finite(M, "Problem: " + field); }
void check_finite(const Vec& v, const std::string& field) { validate::finite(v, "Problem: " + field); }

void check_size(const Vec& v, Index n, const std::string& field) {
  if (v.size() != n) fail(field, std::to_string(n) + " entries", std::to_string(v.size()));
}

void check_dims(Index r, Index c, Index er, Index ec, const std::string& field) {
  if (r != er || c != ec) fail(field, "a " + dims(er, ec) + " matrix", dims(r, c));
}

// A dense square matrix: symmetric (relative 1e-10) and positive semidefinite.
void check_symmetric_psd(const Mat& S, const std::string& field) {
  validate::symmetric(S, "Problem: " + field);
  validate::positive_semidefinite(S, "Problem: " + field);
}

void check_weight(const gne::Weight& Q, Index n, const std::string& field) {
  switch (Q.kind) {
    case gne::Weight::Kind::Scalar:
      if (!std::isfinite(Q.s)) fail(field, "a finite weight", num(Q.s));
      if (Q.s < 0) fail(field, "a weight >= 0", num(Q.s));
      break;
    case gne::Weight::Kind::Diagonal:
      check_size(Q.diag, n, field + " (diagonal)");
      check_finite(Q.diag, field + " (diagonal)");
      for (Index k = 0; k < n; ++k)
        if (Q.diag(k) < 0) fail(field + " (diagonal)", "entries >= 0", "entry " + std::to_string(k) + " = " + num(Q.diag(k)));
      break;
    case gne::Weight::Kind::Dense:
      check_dims(Q.dense.rows(), Q.dense.cols(), n, n, field);
      check_finite(Q.dense, field);
      check_symmetric_psd(Q.dense, field);
      break;
  }
}

Index set_dimension(const gne::Set& s) {
  return std::visit([](const auto& set) { return set.dimension(); }, s);
}

void check_set(const gne::Set& s, Index p, const std::string& field) {
  // Orthant{} with n = 0 is the default: it means the orthant of the agent's own dimension.
  if (const auto* o = std::get_if<gne::Orthant>(&s); o != nullptr && o->n == 0) return;
  const Index d = set_dimension(s);
  if (d != p) fail(field, "a set of dimension p_i = " + std::to_string(p), "dimension " + std::to_string(d));
  if (const auto* b = std::get_if<gne::Box>(&s)) {
    for (Index k = 0; k < p; ++k) {
      if (std::isnan(b->lower(k)) || std::isnan(b->upper(k)))
        fail(field, "bounds that are numbers", "NaN at entry " + std::to_string(k));
      if (b->lower(k) > b->upper(k))
        fail(field, "lower <= upper", "entry " + std::to_string(k) + ": " + num(b->lower(k)) + " > " + num(b->upper(k)));
    }
  } else if (const auto* bs = std::get_if<gne::BudgetSet>(&s)) {
    if (!std::isfinite(bs->b) || bs->b < 0) fail(field, "a finite budget >= 0", num(bs->b));
  } else if (const auto* sx = std::get_if<gne::Simplex>(&s)) {
    if (!std::isfinite(sx->b) || !(sx->b > 0)) fail(field, "a finite simplex total > 0", num(sx->b));
  } else if (const auto* ball = std::get_if<gne::Ball>(&s)) {
    check_finite(ball->center, field + " (center)");
    if (!std::isfinite(ball->radius) || ball->radius < 0) fail(field, "a finite radius >= 0", num(ball->radius));
  } else if (const auto* hs = std::get_if<gne::Halfspace>(&s)) {
    check_finite(hs->a, field + " (a)");
    if (!std::isfinite(hs->b)) fail(field + " (b)", "a finite value", num(hs->b));
    if (hs->a.norm() == 0.0) fail(field + " (a)", "a nonzero normal", "a = 0");
  }
}

}  // namespace

Index Problem::p() const {
  Index p = 0;
  for (const auto& a : agents) p += a.p();
  return p;
}

Index Problem::offset(Index i) const {
  if (i < 0 || i > N()) throw invalid_input("Problem::offset: agent index " + std::to_string(i) + " outside [0, " + std::to_string(N()) + "]");
  Index o = 0;
  for (Index j = 0; j < i; ++j) o += agents[static_cast<std::size_t>(j)].p();
  return o;
}

Mat Problem::Kbar() const {
  Mat K(m(), p());
  Index o = 0;
  for (const auto& a : agents) {
    K.middleCols(o, a.p()) = a.Kbar;
    o += a.p();
  }
  return K;
}

Vec Problem::initial_state() const { return x0.size() == 0 ? Vec(Vec::Zero(n())) : x0; }

SpMat Problem::closed_loop_A() const {
  if (!H) return A;
  return SpMat(A + (B * (*H)).sparseView());  // u = H x + K y: x+ = (A + B H) x + B K y
}

bool Problem::has_expression_costs() const {
  return std::any_of(agents.begin(), agents.end(), [](const Agent& a) { return std::holds_alternative<ExpressionCost>(a.cost); });
}

std::string agent_label(const Problem& problem, Index i) {
  const auto& a = problem.agents[static_cast<std::size_t>(i)];
  return "agents[" + std::to_string(i) + "]" + (a.name.empty() ? std::string() : " (" + a.name + ")");
}

void Problem::check() const {
  const Index n = A.rows();
  if (n < 1 || A.cols() != n) fail("A", "a square matrix with n >= 1", dims(A.rows(), A.cols()));
  check_finite(A, "A");
  if (B.rows() != n || B.cols() < 1) fail("B", "an " + std::to_string(n) + " x m matrix with m >= 1", dims(B.rows(), B.cols()));
  check_finite(B, "B");
  const Index m = B.cols();
  if (agents.empty()) fail("agents", "at least one agent", "none");
  for (Index i = 0; i < N(); ++i) {
    const auto& a = agents[static_cast<std::size_t>(i)];
    const std::string ag = agent_label(*this, i);
    if (a.Kbar.rows() != m || a.Kbar.cols() < 1)
      fail(ag + ".Kbar", "an m x p_i matrix with m = " + std::to_string(m) + " and p_i >= 1", dims(a.Kbar.rows(), a.Kbar.cols()));
    check_finite(a.Kbar, ag + ".Kbar");
    const Index pi = a.p();
    check_weight(a.Q, n, ag + ".Q");
    check_size(a.xbar, n, ag + ".xbar");
    check_finite(a.xbar, ag + ".xbar");
    check_set(a.local, pi, ag + ".local");
    if (const auto* e = std::get_if<ExpressionCost>(&a.cost)) {
      detail::check_expression_cost(*e, a.local, pi, "Problem: " + ag + ".cost");
    } else {
      const auto& c = std::get<QuadraticCost>(a.cost);
      if (c.R.size() > 0) {
        check_dims(c.R.rows(), c.R.cols(), pi, pi, ag + ".R");
        check_finite(c.R, ag + ".R");
        check_symmetric_psd(c.R, ag + ".R");
      }
      if (c.r.size() > 0) {
        check_size(c.r, pi, ag + ".r");
        check_finite(c.r, ag + ".r");
      }
    }
    if (a.polyhedron) {
      const auto& P = *a.polyhedron;
      check_dims(P.G.rows(), P.G.cols(), P.h.size(), pi, ag + ".polyhedron.G");
      check_finite(P.G, ag + ".polyhedron.G");
      check_finite(P.h, ag + ".polyhedron.h");
    }
  }
  const Index p = this->p();
  for (std::size_t k = 0; k < shared.size(); ++k) {
    const auto& s = shared[k];
    const std::string f = "shared[" + std::to_string(k) + "]";
    if (s.C.cols() != p) fail(f + ".C", "p = " + std::to_string(p) + " columns", std::to_string(s.C.cols()));
    check_size(s.d, s.C.rows(), f + ".d");
    check_finite(s.C, f + ".C");
    check_finite(s.d, f + ".d");
    if (s.E.size() > 0) {
      check_dims(s.E.rows(), s.E.cols(), s.C.rows(), n, f + ".E");
      check_finite(s.E, f + ".E");
    }
    if (!s.names.empty() && static_cast<Index>(s.names.size()) != s.C.rows())
      fail(f + ".names", std::to_string(s.C.rows()) + " names (one per row)", std::to_string(s.names.size()));
  }
  if (next_state_bounds) {
    const auto& b = *next_state_bounds;
    check_size(b.lower, n, "next_state_bounds.lower");
    check_size(b.upper, n, "next_state_bounds.upper");
    for (Index k = 0; k < n; ++k) {
      if (std::isnan(b.lower(k)) || std::isnan(b.upper(k)) || b.lower(k) == INFINITY || b.upper(k) == -INFINITY)
        fail("next_state_bounds", "lower < +inf and upper > -inf (numbers)", "entry " + std::to_string(k) + ": [" + num(b.lower(k)) + ", " + num(b.upper(k)) + "]");
      if (b.lower(k) > b.upper(k))
        fail("next_state_bounds", "lower <= upper", "entry " + std::to_string(k) + ": " + num(b.lower(k)) + " > " + num(b.upper(k)));
    }
  }
  if (x0.size() > 0) {
    check_size(x0, n, "x0");
    check_finite(x0, "x0");
  }
  if (H) {
    check_dims(H->rows(), H->cols(), m, n, "H");
    check_finite(*H, "H");
  }
}

Properties Problem::validate() const {
  check();
  Properties pr;
  const Index n = A.rows(), m = B.cols();
  pr.n = n;
  pr.m = m;
  pr.N = N();
  pr.p = p();
  const SpMat Acl = closed_loop_A();
  pr.symmetric_A = dynamics::is_symmetric(Acl);
  pr.spectral_radius = pr.symmetric_A ? dynamics::spectral_radius_symmetric(Acl) : dynamics::spectral_radius(Acl);
  pr.schur = pr.spectral_radius < 1.0;
  pr.kbar_uniform = true;
  pr.kbar_identity = true;
  const Mat& K0 = agents.front().Kbar;
  for (const auto& a : agents) {
    if (a.Kbar.cols() != K0.cols() || a.Kbar != K0) pr.kbar_uniform = false;
    if (a.Kbar.cols() != m || a.Kbar != Mat::Identity(m, m)) pr.kbar_identity = false;
  }
  pr.design_ready = pr.schur;
  if (!pr.schur)
    pr.message = std::string(H ? "A + B H" : "A") + " has spectral radius " + num(pr.spectral_radius) + " >= 1" +
                 std::string(validate::kPreStabilizingHint);
  return pr;
}

gne::QuadraticGame make_game(const Problem& problem, double omega) {
  if (!std::isfinite(omega) || omega < 0) validate::fail("make_game: omega", "a finite value >= 0", num(omega));
  problem.check();
  for (Index i = 0; i < problem.N(); ++i)
    if (std::holds_alternative<ExpressionCost>(problem.agents[static_cast<std::size_t>(i)].cost))
      validate::fail("make_game: " + agent_label(problem, i) + ".cost", "a quadratic f_i (R, r)",
                     "an expression cost: use problem::make_expression_game (problem/expression_game.hpp)");
  return detail::tracking_game(problem, omega);
}

namespace detail {

gne::QuadraticGame tracking_game(const Problem& problem, double omega) {
  gne::QuadraticGame game(problem.closed_loop_A(), problem.B);  // eq:linear_dynamics (A + B H with H)
  const Index p = problem.p();
  std::vector<Triplet> poly;
  std::vector<double> poly_h;
  std::vector<std::string> poly_names;
  for (Index i = 0; i < problem.N(); ++i) {
    const auto& a = problem.agents[static_cast<std::size_t>(i)];
    gne::QuadraticAgent qa;
    qa.K = omega * a.Kbar;  // eq:controller with the light-touch family K_i = omega Kbar_i
    qa.Q = a.Q;
    qa.xbar = a.xbar;
    if (const auto* c = std::get_if<QuadraticCost>(&a.cost)) {  // an ExpressionCost's f_i is added by ExpressionGame
      qa.R = c->R;
      qa.r = c->r;
    }
    qa.local = resolved_set(a.local, a.p());
    qa.name = a.name.empty() ? "agent " + std::to_string(i) : a.name;
    if (a.polyhedron) {
      const Index off = problem.offset(i);
      const auto& P = *a.polyhedron;
      for (Index r = 0; r < P.G.rows(); ++r) {
        const int row = static_cast<int>(poly_h.size());
        for (Index j = 0; j < P.G.cols(); ++j)
          if (P.G(r, j) != 0.0) poly.emplace_back(row, static_cast<int>(off + j), P.G(r, j));
        poly_h.push_back(P.h(r));
        poly_names.push_back(qa.name + ": polyhedron row " + std::to_string(r));
      }
    }
    game.add_agent(std::move(qa));
  }
  if (!poly_h.empty()) {
    SpMat C(static_cast<Index>(poly_h.size()), p);
    C.setFromTriplets(poly.begin(), poly.end());
    game.add_shared_rows(C, Eigen::Map<const Vec>(poly_h.data(), static_cast<Index>(poly_h.size())), {},
                         std::move(poly_names));
  }
  for (const auto& s : problem.shared)  // Omega(x) = {C y <= d + E x}, eq:single_prob
    if (s.C.rows() > 0) game.add_shared_rows(s.C, s.d, s.E, s.names);
  if (problem.next_state_bounds)  // rem:state_constraints
    game.set_next_state_bounds(problem.next_state_bounds->lower, problem.next_state_bounds->upper);
  return game;
}

}  // namespace detail
}  // namespace coevo::problem
