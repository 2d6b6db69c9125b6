// coevo._coevo.problem: the general co-evolution problem (paper sec:problem_description) from
// NumPy / SciPy data or a coevo-problem/1 file, its validation, its game at a gain omega and its
// light-touch design data.
#include "coevo/problem/problem.hpp"

#include <filesystem>

#include "coevo/problem/expression_game.hpp"
#include "coevo/problem/io.hpp"
#include "coevo/problem/light_touch.hpp"
#include "coevo/problem/market.hpp"
#include "games.hpp"

namespace coevo::python {

namespace {

namespace pr = problem;

py::dict properties_dict(const pr::Properties& p) {
  py::dict d;
  d["n"] = p.n;
  d["m"] = p.m;
  d["N"] = p.N;
  d["p"] = p.p;
  d["symmetric_A"] = p.symmetric_A;
  d["spectral_radius"] = p.spectral_radius;
  d["schur"] = p.schur;
  d["kbar_identity"] = p.kbar_identity;
  d["kbar_uniform"] = p.kbar_uniform;
  d["design_ready"] = p.design_ready;
  d["message"] = p.message;
  return d;
}

}  // namespace

void bind_problem(py::module_& m) {
  py::class_<pr::Agent>(
      m, "Agent",
      "One agent of the general problem: J_i = 1/2 ||A x + B K y - xbar_i||^2_{Q_i} + f_i(y_i),\n"
      "f_i = 1/2 y_i' R_i y_i + r_i' y_i (eq:costfun_new), K_i = omega Kbar_i.")
      .def(py::init([](const py::object& Kbar, const py::object& xbar, const py::object& Q,
                       const py::object& R, const py::object& r, const py::object& local, const py::object& G,
                       const py::object& h, const std::string& name, const py::object& cost) {
             pr::Agent a;
             a.name = name;
             a.Kbar = to_mat(Kbar, "Kbar");
             const Index p = a.Kbar.cols();
             a.xbar = to_vec(xbar, "xbar");
             a.Q = to_weight(Q, "Q", a.xbar.size());
             pr::QuadraticCost c;
             if (!R.is_none()) c.R = to_mat(R, "R", p, p);
             if (!r.is_none()) c.r = to_vec(r, "r", p);
             a.cost = c;
             if (!cost.is_none()) {  // an expression cost (docs/problem-format.md, COST)
               if (!R.is_none() || !r.is_none())
                 throw invalid_input("Agent: give either R, r (a quadratic f_i) or cost (an expression f_i), not both");
               if (!py::isinstance<py::dict>(cost))
                 type_error("cost: expected a dict {'f': str, 'gradient': [str], 'mu': float, 'L': float}");
               const auto d = cost.cast<py::dict>();
               for (const char* k : {"f", "gradient", "mu", "L"})
                 if (!d.contains(k)) throw invalid_input(std::string("cost: the key '") + k + "' is missing");
               pr::ExpressionCost e;
               e.f = d["f"].cast<std::string>();
               e.gradient = d["gradient"].cast<std::vector<std::string>>();
               e.mu = d["mu"].cast<double>();
               e.L = d["L"].cast<double>();
               a.cost = std::move(e);
             }
             a.local = to_set(local, "local", p);
             if (!G.is_none()) {
               pr::LocalRows rows{to_mat(G, "G", -1, p), {}};
               rows.h = to_vec(h, "h", rows.G.rows());
               a.polyhedron = std::move(rows);
             }
             return a;
           }),
           py::arg("Kbar"), py::arg("xbar"), py::arg("Q") = 1.0, py::arg("R") = py::none(),
           py::arg("r") = py::none(), py::arg("local") = py::none(), py::arg("G") = py::none(),
           py::arg("h") = py::none(), py::arg("name") = "", py::arg("cost") = py::none(),
           "Kbar (m x p_i), xbar (n), Q (a number, a 1-D diagonal or n x n), R, r (None: zero), local set\n"
           "(None: the orthant), optional polyhedron G y_i <= h; cost: an expression f_i instead of R, r,\n"
           "{'f': 'log(1 + exp(y[0]))', 'gradient': ['1/(1 + exp(-y[0]))'], 'mu': 0, 'L': 0.25}\n"
           "(muparser; checked when the Problem is validated, docs/problem-format.md).")
      .def_readonly("name", &pr::Agent::name)
      .def_readonly("Kbar", &pr::Agent::Kbar)
      .def_readonly("Q", &pr::Agent::Q)
      .def_readonly("xbar", &pr::Agent::xbar)
      .def_property_readonly("p", &pr::Agent::p)
      .def_property_readonly("local", [](const pr::Agent& a) { return py::cast(a.local); })
      .def_property_readonly("R",
                             [](const pr::Agent& a) -> py::object {
                               if (const auto* q = std::get_if<pr::QuadraticCost>(&a.cost))
                                 return py::cast(q->R);
                               return py::none();
                             })
      .def_property_readonly("r",
                             [](const pr::Agent& a) -> py::object {
                               if (const auto* q = std::get_if<pr::QuadraticCost>(&a.cost))
                                 return py::cast(q->r);
                               return py::none();
                             })
      .def_property_readonly("expression_cost", [](const pr::Agent& a) -> py::object {
        if (const auto* e = std::get_if<pr::ExpressionCost>(&a.cost)) {
          py::dict d;
          d["f"] = e->f;
          d["gradient"] = e->gradient;
          d["mu"] = e->mu;
          d["L"] = e->L;
          return d;
        }
        return py::none();
      });

  py::class_<pr::Problem>(
      m, "Problem",
      "The general problem: x+ = A x + B u (eq:linear_dynamics), u = omega Kbar y, the agents,\n"
      "shared rows C y <= d + E x, optional next-state bounds and x0 (docs/problem-format.md).")
      .def(
          py::init([](const py::object& A, const py::object& B, const std::vector<pr::Agent>& agents,
                      const py::list& shared, const py::object& bounds, const py::object& x0,
                      const std::string& name) {
            pr::Problem p;
            p.name = name;
            p.A = to_spmat(A, "A");
            p.B = to_spmat(B, "B", p.A.rows());
            p.agents = agents;
            Index total = 0;
            for (const auto& a : agents) total += a.p();
            for (std::size_t k = 0; k < shared.size(); ++k) {
              const std::string w = "shared[" + std::to_string(k) + "]";
              py::tuple t = shared[k].cast<py::tuple>();
              if (t.size() < 2 || t.size() > 4)
                throw invalid_input(w + ": expected (C, d), (C, d, E) or (C, d, E, names)");
              pr::SharedRows s;
              s.C = to_spmat(t[0], w + ".C", -1, total);
              s.d = to_vec(t[1], w + ".d", s.C.rows());
              if (t.size() > 2 && !t[2].is_none()) s.E = to_spmat(t[2], w + ".E", s.C.rows(), p.A.rows());
              if (t.size() > 3) s.names = t[3].cast<std::vector<std::string>>();
              p.shared.push_back(std::move(s));
            }
            if (!bounds.is_none()) {
              py::tuple t = bounds.cast<py::tuple>();
              if (t.size() != 2) throw invalid_input("next_state_bounds: expected (lower, upper)");
              p.next_state_bounds = pr::StateBounds{to_vec(t[0], "next_state_bounds.lower", p.A.rows()),
                                                    to_vec(t[1], "next_state_bounds.upper", p.A.rows())};
            }
            if (!x0.is_none()) p.x0 = to_vec(x0, "x0", p.A.rows());
            p.check();
            return p;
          }),
          py::arg("A"), py::arg("B"), py::arg("agents"), py::arg("shared") = py::list(),
          py::arg("next_state_bounds") = py::none(), py::arg("x0") = py::none(), py::arg("name") = "",
          "A (n x n), B (n x m): scipy.sparse or dense. shared: a list of (C, d[, E[, names]]) with C l x p\n"
          "(p = sum_i p_i). next_state_bounds: (lower, upper) or None. Checked (ValueError naming the "
          "field).")
      .def_readonly("name", &pr::Problem::name)
      .def_property_readonly("A", [](const pr::Problem& p) { return from_spmat(p.A); })
      .def_property_readonly("B", [](const pr::Problem& p) { return from_spmat(p.B); })
      .def_readonly("agents", &pr::Problem::agents, "The agents (a list of copies).")
      .def_property_readonly("x0", &pr::Problem::initial_state, "The initial state (zero when not given).")
      .def_property_readonly("n", &pr::Problem::n)
      .def_property_readonly("m", &pr::Problem::m)
      .def_property_readonly("N", &pr::Problem::N)
      .def_property_readonly("p", &pr::Problem::p)
      .def_property_readonly("Kbar", &pr::Problem::Kbar)
      .def_property_readonly("has_expression_costs", &pr::Problem::has_expression_costs)
      .def(
          "validate",
          [](const pr::Problem& p) {
            pr::Properties props;
            {
              py::gil_scoped_release release;
              props = p.validate();
            }
            return properties_dict(props);
          },
          "Checks the data (ValueError naming the field) and returns its properties (spectral radius, Schur, "
          "...).");

  py::class_<pr::ReadOptions>(m, "ReadOptions")
      .def(py::init<>())
      .def_readwrite("max_dimension", &pr::ReadOptions::max_dimension)
      .def_readwrite("max_dense_entries", &pr::ReadOptions::max_dense_entries);
  m.def(
      "read_problem",
      [](const std::string& path) {
        require_file(path, "read_problem");
        return pr::read_problem(path);
      },
      py::arg("path"), "Reads a coevo-problem/1 file (ParseError naming the file and the field).");
  m.def("parse_problem", &pr::parse_problem, py::arg("text"), py::arg("source") = "<memory>",
        py::arg("base_dir") = "", py::arg("options") = pr::ReadOptions{},
        "The same over JSON text (file-valued matrices need base_dir).");
  m.def(
      "write_problem",
      [](const pr::Problem& p, const std::string& path, bool external) {
        pr::write_problem(p, path, {.external_matrices = external});
      },
      py::arg("problem"), py::arg("path"), py::arg("external_matrices") = false);
  m.def("format_problem", &pr::format_problem, py::arg("problem"), "The coevo-problem/1 JSON text.");
  m.def("make_game", &pr::make_game, py::arg("problem"), py::arg("omega"),
        "The quadratic game at gain omega (K_i = omega Kbar_i, eq:controller).");
  py::class_<pr::ExpressionGame> expr(
      m, "ExpressionGame",
      "The game of a Problem whose agents may have expression costs f_i (problem/expression_game.hpp):\n"
      "F(y, x) = F_track(y, x) + col(grad f_i(y_i)), the tracking part of eq:costfun_new plus the\n"
      "gradients of the agents' expressions. Its constants() use the user-supplied mu_i, L_i\n"
      "(exact = False when some f_i is an expression).");
  expr.def(py::init([](const pr::Problem& p, double omega) {
             py::gil_scoped_release release;
             return pr::ExpressionGame(p, omega);
           }),
           py::arg("problem"), py::arg("omega"))
      .def("is_expression", &pr::ExpressionGame::is_expression, py::arg("i"),
           "True when agent i's f_i is an expression.")
      .def(
          "input",
          [](const pr::ExpressionGame& g, const py::object& y) { return g.input(to_vec(y, "y", g.dimension())); },
          py::arg("y"), "u = K y.")
      .def(
          "next_state",
          [](const pr::ExpressionGame& g, const py::object& y, const py::object& x) {
            return g.next_state(to_vec(y, "y", g.dimension()), to_vec(x, "x", g.state_dimension()));
          },
          py::arg("y"), py::arg("x"), "A x + B K y.");
  bind_game_methods(expr);
  m.def(
      "make_expression_game",
      [](const pr::Problem& p, double omega) {
        py::gil_scoped_release release;
        return pr::make_expression_game(p, omega);
      },
      py::arg("problem"), py::arg("omega"),
      "The game at gain omega with the agents' expression costs (ExpressionGame; for a purely quadratic\n"
      "problem it equals make_game's).");
  m.def(
      "from_market",
      [](const dynamics::MarketInstance& inst, bool income, bool bounds) {
        return pr::from_market(inst, {.income_limits = income, .state_bounds = bounds});
      },
      py::arg("instance"), py::arg("income_limits") = true, py::arg("state_bounds") = true,
      "The influencer market as a general Problem.");
  m.def(
      "to_light_touch",
      [](const pr::Problem& p, const std::string& theta_hat) {
        pr::LightTouchOptions o;
        if (theta_hat == "paper")
          o.theta_hat = pr::ThetaHat::PaperBound;
        else if (theta_hat == "exact")
          o.theta_hat = pr::ThetaHat::Exact;
        else
          throw invalid_input("theta_hat: expected 'paper' or 'exact', got '" + theta_hat + "'");
        py::gil_scoped_release release;
        return pr::to_light_touch(p, o);
      },
      py::arg("problem"), py::arg("theta_hat") = "paper",
      "The data of eq:LMI_test (A, Bbar, theta_hat, eta(omega)) for the designs.");
}

}  // namespace coevo::python
