// Conversions shared by the game, problem and co-evolution bindings, and bind_game_methods: the
// methods every bound game has (dimensions, F, costs, constants, the GNE solvers, the
// best-response check), written once for QuadraticGame-like games (AffineGame, ExpressionGame).
#pragma once
#include "coevo/gne/best_response.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/gne/result.hpp"
#include "coevo/gne/sets.hpp"
#include "coevo/gne/solve.hpp"
#include "common.hpp"

namespace coevo::python {

/// A number (scalar q I), a 1-D array (diagonal) or an n x n array (dense), or a coevo.gne.Weight.
gne::Weight to_weight(const py::handle& obj, const std::string& name, Index n);
/// A coevo.gne set object; None gives the orthant of dimension p.
gne::Set to_set(const py::handle& obj, const std::string& name, Index p);
/// What a GNE solver's per-iteration callback receives.
py::dict iteration_dict(const gne::IterationInfo& it);
/// The docstring of every game's solve().
extern const char* const kSolveDoc;

inline gne::Method method_of(const std::string& s) {
  const auto m = gne::method_from_string(s);
  if (!m) throw invalid_input("method: expected 'solodov-tseng', 'extragradient' or 'pfb', got '" + s + "'");
  return *m;
}

/// gne::solve with the GIL released, the Python per-iteration callback and Ctrl-C (CallbackGuard).
template <class G>
gne::Result solve_game(const G& game, const Vec& x, const std::string& method, gne::Settings s, const Vec& y0,
                       const py::object& callback) {
  const gne::Method m = method_of(method);
  CallbackGuard guard(callback);
  s.callback = [&guard](const gne::IterationInfo& it) { return guard.call(it, iteration_dict); };
  gne::Result r;
  {
    py::gil_scoped_release release;
    r = gne::solve(game, x, m, s, y0);
  }
  guard.rethrow();
  return r;
}

inline Vec state_or_zero(const py::object& x, Index n) { return x.is_none() ? Vec::Zero(n) : to_vec(x, "x", n); }

template <class G>
Vec start_or_empty(const G& game, const py::object& y0) {
  return y0.is_none() ? Vec() : to_vec(y0, "y0", game.dimension());
}

inline py::dict constants_dict(const gne::MonotonicityConstants& c) {
  py::dict d;
  d["eta"] = c.eta;
  d["ell"] = c.ell;
  d["theta"] = c.theta;
  d["exact"] = c.exact;
  return d;
}

template <class G>
py::dict best_response_dict(const G& game, const py::object& y, const py::object& x) {
  const Vec yv = to_vec(y, "y", game.dimension());
  const Vec xv = state_or_zero(x, game.state_dimension());
  gne::BestResponseReport br;
  {
    py::gil_scoped_release release;
    br = gne::best_response_check(game, yv, xv);
  }
  raise_pending_error();  // a ConvexSet's Python function raised inside Ipopt
  py::dict d;
  d["status"] = br.status;
  d["message"] = br.message;
  d["best_response"] = br.best_response;
  d["max_decrease"] = br.max_decrease;
  d["max_relative_decrease"] = br.max_relative_decrease;
  return d;
}

/// The methods of a game G with state x (x None: zero): num_agents, dimension, state_dimension,
/// block_offset/size, pseudo_gradient, cost, constants, solve, best_response_check.
template <class G, class... Extra>
void bind_game_methods(py::class_<G, Extra...>& c) {
  c.def_property_readonly("num_agents", &G::num_agents)
      .def_property_readonly("dimension", &G::dimension, "p = sum_i p_i")
      .def_property_readonly("state_dimension", &G::state_dimension, "n (0: no state)")
      .def("block_offset", &G::block_offset, py::arg("i"))
      .def("block_size", &G::block_size, py::arg("i"))
      .def(
          "pseudo_gradient",
          [](const G& g, const py::object& y, const py::object& x) {
            Vec out(g.dimension());
            g.pseudo_gradient(to_vec(y, "y", g.dimension()), state_or_zero(x, g.state_dimension()), out);
            return out;
          },
          py::arg("y"), py::arg("x") = py::none(), "F(y, x) (paper eq:vGNE).")
      .def(
          "cost",
          [](const G& g, Index i, const py::object& y, const py::object& x) {
            if (i < 0 || i >= g.num_agents())
              throw invalid_input("cost: agent index " + std::to_string(i) + " out of range [0, " +
                                  std::to_string(g.num_agents()) + ")");
            return g.cost(i, to_vec(y, "y", g.dimension()), state_or_zero(x, g.state_dimension()));
          },
          py::arg("i"), py::arg("y"), py::arg("x") = py::none(), "J_i(y, x).")
      .def(
          "constants", [](const G& g) { return constants_dict(g.constants()); },
          "eta (strong monotonicity), ell (Lipschitz), theta of F, and whether they are exact.")
      .def(
          "solve",
          [](const G& g, const py::object& x, const std::string& method, const gne::Settings& s,
             const py::object& y0, const py::object& cb) {
            return solve_game(g, state_or_zero(x, g.state_dimension()), method, s, start_or_empty(g, y0), cb);
          },
          py::arg("x") = py::none(), py::arg("method") = "solodov-tseng", py::arg("settings") = gne::Settings{},
          py::arg("y0") = py::none(), py::arg("callback") = py::none(), kSolveDoc)
      .def("best_response_check", &best_response_dict<G>, py::arg("y"), py::arg("x") = py::none(),
           "Each agent's best response to y_{-i}: the largest cost decrease a unilateral deviation achieves.");
}

}  // namespace coevo::python
