// coevo._coevo.coevolution: the co-evolution loop of Algorithm alg:two_layer on a quadratic game
// (a market game or a Problem's game), with a per-step Python callback, results as arrays.
#include "coevo/coevolution/coevolution.hpp"

#include "coevo/coevolution/market_game.hpp"
#include "coevo/gne/extragradient.hpp"
#include "coevo/gne/forward_backward.hpp"
#include "coevo/gne/quadratic_game.hpp"
#include "coevo/gne/solve.hpp"
#include "games.hpp"

namespace coevo::python {

namespace {

namespace co = coevolution;
using Game = gne::QuadraticGame;

template <class Solver>
co::Result run_loop(const Game& game, const gne::Settings& gs, co::Settings cs, const Vec& x0, const Vec& y0,
                    CallbackGuard& guard) {
  cs.callback = [&guard](const co::StepRecord& r) {
    return guard.call(r, [](const co::StepRecord& rec) { return py::cast(rec); });
  };
  py::gil_scoped_release release;
  return co::CoEvolution(game, Solver(gs), std::move(cs)).run(x0, y0);
}

/// Rows of the trajectory with a vector of the given kind, stacked (a copy).
Mat stack(const co::Result& r, bool states) {
  Index rows = 0, cols = 0;
  for (const auto& s : r.trajectory) {
    const Vec& v = states ? s.x : s.y;
    if (v.size() == 0) continue;
    cols = v.size();
    ++rows;
  }
  Mat out(rows, cols);
  Index k = 0;
  for (const auto& s : r.trajectory) {
    const Vec& v = states ? s.x : s.y;
    if (v.size() == 0) continue;
    out.row(k++) = v.transpose();
  }
  return out;
}

template <class F>
py::array_t<double> per_step(const co::Result& r, F&& f) {
  py::array_t<double> a(static_cast<py::ssize_t>(r.trajectory.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) v(static_cast<py::ssize_t>(k)) = f(r.trajectory[k]);
  return a;
}

}  // namespace

void bind_coevolution(py::module_& m) {
  auto st =
      py::class_<co::Settings>(m, "Settings", "Settings of the co-evolution loop (docs/coevolution.md).");
  kw_init(st);
  st.def_readwrite("eps", &co::Settings::eps, "stop when ||x_{k+1} - x_k|| <= eps")
      .def_readwrite("max_iter", &co::Settings::max_iter)
      .def_readwrite("time_limit_s", &co::Settings::time_limit_s)
      .def_readwrite("active_tol", &co::Settings::active_tol)
      .def_readwrite("record_trajectory", &co::Settings::record_trajectory)
      .def_readwrite("check_equilibrium", &co::Settings::check_equilibrium)
      .def_readwrite("verbose", &co::Settings::verbose);

  py::class_<co::StepRecord>(m, "StepRecord",
                             "One step k of the loop: x_k, y_k = GNE(x_k) and the GNE solve's outcome.")
      .def_readonly("k", &co::StepRecord::k)
      .def_readonly("x", &co::StepRecord::x)
      .def_readonly("y", &co::StepRecord::y)
      .def_readonly("gne_status", &co::StepRecord::gne_status)
      .def_readonly("gne_iterations", &co::StepRecord::gne_iterations)
      .def_readonly("gne_residual", &co::StepRecord::gne_residual)
      .def_readonly("step_norm", &co::StepRecord::step_norm)
      .def_readonly("state_constraint_active", &co::StepRecord::state_constraint_active)
      .def("__repr__", [](const co::StepRecord& r) {
        return "<coevo.coevolution.StepRecord k=" + std::to_string(r.k) +
               " step_norm=" + std::to_string(r.step_norm) +
               " gne_iterations=" + std::to_string(r.gne_iterations) + ">";
      });

  py::class_<co::EquilibriumCheck>(m, "EquilibriumCheck",
                                   "Definition def:e_GNEP checked at x* = (I - A)^{-1} B K y_K.")
      .def_readonly("done", &co::EquilibriumCheck::done)
      .def_readonly("x_star", &co::EquilibriumCheck::x_star)
      .def_readonly("y_star", &co::EquilibriumCheck::y_star)
      .def_readonly("steady_state_residual", &co::EquilibriumCheck::steady_state_residual)
      .def_readonly("gne_residual", &co::EquilibriumCheck::gne_residual)
      .def_readonly("best_response_decrease", &co::EquilibriumCheck::best_response_decrease)
      .def_readonly("residual", &co::EquilibriumCheck::residual)
      .def_readonly("steady_state_method", &co::EquilibriumCheck::steady_state_method);

  py::class_<co::Result>(
      m, "Result",
      "Result of a run. x_final, y_final and the equilibrium's vectors are read-only views that\n"
      "keep the result alive; states, decisions and the per-step arrays are copies.")
      .def_readonly("status", &co::Result::status)
      .def_readonly("message", &co::Result::message)
      .def_readonly("converged", &co::Result::converged)
      .def_readonly("steps", &co::Result::steps)
      .def_readonly("x_final", &co::Result::x_final)
      .def_readonly("y_final", &co::Result::y_final)
      .def_readonly("observed_rate", &co::Result::observed_rate)
      .def_readonly("max_step_ratio", &co::Result::max_step_ratio)
      .def_readonly("state_constraint_active", &co::Result::state_constraint_active)
      .def_readonly("first_active_step", &co::Result::first_active_step)
      .def_readonly("total_gne_iterations", &co::Result::total_gne_iterations)
      .def_readonly("equilibrium", &co::Result::equilibrium)
      .def_readonly("time_s", &co::Result::time_s)
      .def_readonly("trajectory", &co::Result::trajectory, "The step records (a list of copies).")
      .def_property_readonly(
          "states", [](const co::Result& r) { return stack(r, true); },
          "(steps + 1) x n array: row k is x_k.")
      .def_property_readonly(
          "decisions", [](const co::Result& r) { return stack(r, false); },
          "rows y_k (steps with a GNE solve).")
      .def_property_readonly(
          "gne_iterations",
          [](const co::Result& r) { return per_step(r, [](const auto& s) { return s.gne_iterations; }); })
      .def_property_readonly(
          "gne_residuals",
          [](const co::Result& r) { return per_step(r, [](const auto& s) { return s.gne_residual; }); })
      .def_property_readonly(
          "step_norms",
          [](const co::Result& r) { return per_step(r, [](const auto& s) { return s.step_norm; }); })
      .def_property_readonly("active_steps", [](const co::Result& r) {
        return per_step(r, [](const auto& s) { return s.state_constraint_active ? 1.0 : 0.0; });
      });

  m.def(
      "make_market_game",
      [](const dynamics::MarketInstance& inst, double omega, bool income, bool bounds) {
        return co::make_market_game(inst, omega, {.income_limits = income, .state_bounds = bounds});
      },
      py::arg("instance"), py::arg("omega"), py::arg("income_limits") = true, py::arg("state_bounds") = true,
      "The influencer-market game at gain omega (K_i = omega I_m, eq:single_prob_example_schematic).");

  m.def(
      "run",
      [](const Game& game, const py::object& x0, const py::object& y0, const std::string& solver,
         const gne::Settings& gs, const co::Settings& cs, const py::object& callback) {
        const Vec x =
            x0.is_none() ? Vec::Zero(game.state_dimension()) : to_vec(x0, "x0", game.state_dimension());
        const Vec y = y0.is_none() ? Vec() : to_vec(y0, "y0", game.dimension());
        const auto method = gne::method_from_string(solver);
        if (!method)
          throw invalid_input("solver: expected 'solodov-tseng', 'extragradient' or 'pfb', got '" + solver +
                              "'");
        CallbackGuard guard(callback);
        co::Result r;
        switch (*method) {
          case gne::Method::SolodovTseng:
            r = run_loop<gne::SolodovTseng<Game>>(game, gs, cs, x, y, guard);
            break;
          case gne::Method::Extragradient:
            r = run_loop<gne::Extragradient<Game>>(game, gs, cs, x, y, guard);
            break;
          case gne::Method::ForwardBackward:
            r = run_loop<gne::ForwardBackward<Game>>(game, gs, cs, x, y, guard);
            break;
        }
        guard.rethrow();
        return r;
      },
      py::arg("game"), py::arg("x0") = py::none(), py::arg("y0") = py::none(),
      py::arg("solver") = "solodov-tseng", py::arg("gne_settings") = gne::Settings{},
      py::arg("settings") = co::Settings{}, py::arg("callback") = py::none(),
      "Algorithm alg:two_layer: y_k = GNE(x_k) (warm-started), x_{k+1} = A x_k + B K y_k, from x0 (None:\n"
      "zero) until ||x_{k+1} - x_k|| <= settings.eps, then the def:e_GNEP check. The game is copied into\n"
      "the loop. callback(step: StepRecord) once per step; returning False stops with\n"
      "Status.Interrupted; Ctrl-C stops the run and raises KeyboardInterrupt. The GIL is released.");
}

}  // namespace coevo::python
