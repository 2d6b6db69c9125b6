// coevo._coevo.designs: the light-touch designs. On a market instance, the method registry of
// coevolution/certificates.hpp (exact, reduced, full): design() (Algorithm alg:bisection) and the
// (omega, rho) frontier. On any LightTouchProblem (a market's, a general Problem's, or one from
// arrays): the exact KYP designer (certificate/exact_design.hpp), eq:LMI_test certificates, the
// searches largest_omega / smallest_rho / frontier, Algorithm 2 and the improved search.
#include <chrono>
#include <memory>

#include "coevo/certificate/exact_design.hpp"
#include "coevo/certificate/light_touch.hpp"
#include "coevo/coevolution/certificates.hpp"
#include "coevo/core/timer.hpp"
#include "coevo/dynamics/case_study.hpp"
#include "common.hpp"

namespace coevo::python {

namespace {

namespace cert = certificate;
namespace co = coevolution;

/// A Python callable as a std::function that may be copied, called and destroyed with the GIL
/// released (it takes the GIL for each call and for the final release of the callable).
std::function<double(double)> python_function(const py::object& f, const std::string& name) {
  if (py::isinstance<py::float_>(f) || py::isinstance<py::int_>(f))
    return cert::constant_eta(f.cast<double>());
  if (!PyCallable_Check(f.ptr())) type_error(name + ": expected a number or a callable omega -> float");
  std::shared_ptr<py::object> fn(new py::object(f), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [fn](double w) {
    py::gil_scoped_acquire gil;
    return (*fn)(w).cast<double>();
  };
}

cert::Search search_of(const std::string& s) {
  if (s == "exact") return cert::Search::Exact;
  if (s == "bounded-real" || s == "bounded_real") return cert::Search::BoundedReal;
  if (s == "bisection") return cert::Search::Bisection;
  throw invalid_input("search: expected 'exact', 'bounded-real' or 'bisection', got '" + s + "'");
}

/// Certificate settings whose per-LMI-solve callback calls Python (and checks Ctrl-C).
cert::Settings lmi_settings(CallbackGuard& guard) {
  cert::Settings s;
  s.callback = [&guard](const cert::Certificate& c) {
    return guard.call(c, [](const cert::Certificate& x) { return py::cast(x); });
  };
  return s;
}

const co::CertificateMethod& find_method(const co::CertificateRegistry& reg, const std::string& name) {
  const auto* m = reg.find(name);
  if (!m) {
    std::string avail;
    for (const auto& n : reg.names()) avail += (avail.empty() ? "" : ", ") + n;
    throw invalid_input("method: unknown certificate method '" + name +
                        "' (available: " + (avail.empty() ? "none in this build" : avail) + ")");
  }
  return *m;
}

const co::CertificateRegistry& registry() {
  static const co::CertificateRegistry reg = co::builtin_certificate_methods();
  return reg;
}

/// A method set up for one market instance; holds its own copy of the instance (the set-up may
/// refer to it).
struct Prepared {
  std::string method;
  std::shared_ptr<const dynamics::MarketInstance> instance;
  co::PreparedMethod prepared;
  double setup_s = 0.0;
};

Prepared prepare(const dynamics::MarketInstance& inst, const std::string& method) {
  const auto& m = find_method(registry(), method);
  Prepared p{method, std::make_shared<const dynamics::MarketInstance>(inst), {}, 0.0};
  py::gil_scoped_release release;
  Timer t;
  p.prepared = m.for_instance(*p.instance);
  p.setup_s = t.seconds();
  return p;
}

co::DesignSettings design_settings(double rho_start, double rho_step, double omega_min, bool at_sr) {
  co::DesignSettings s;
  s.rho_start = rho_start;
  s.rho_step = rho_step;
  s.omega_min = omega_min;
  s.start_at_spectral_radius = at_sr;
  return s;
}

/// Settings whose per-test callback calls Python (when given) and checks for Ctrl-C.
co::DesignSettings with_callback(co::DesignSettings s, CallbackGuard& guard) {
  s.callback = [&guard](const cert::DesignInfo& info) {
    return guard.call(info, [](const cert::DesignInfo& x) { return py::cast(x); });
  };
  return s;
}

co::Design design_prepared(const Prepared& p, const std::optional<double>& rho, const co::DesignSettings& settings,
                           const py::object& callback) {
  CallbackGuard guard(callback);
  const co::DesignSettings s = with_callback(settings, guard);
  co::Design d;
  {
    py::gil_scoped_release release;
    d = co::design(p.prepared, p.method, *p.instance, s, rho);
  }
  guard.rethrow();  // KeyboardInterrupt for Ctrl-C, or what the callback raised
  return d;
}

std::vector<co::CertifiedGain> frontier_prepared(const Prepared& p, const std::vector<double>& rhos,
                                                 const py::object& callback) {
  CallbackGuard guard(callback);
  const co::DesignSettings s = with_callback({}, guard);
  std::vector<co::CertifiedGain> f;
  {
    py::gil_scoped_release release;
    f = co::frontier(p.prepared, rhos, s, p.method);
  }
  guard.rethrow();
  return f;
}

const char* const kDesignCallbackDoc =
    "callback: f(info: DesignInfo) called after each test (one rho tested) with method, rho, omega,\n"
    "verified, status, tests (the count so far) and elapsed_s; returning False stops with\n"
    "Status.Interrupted (a design keeps only a point certified before the stop). Ctrl-C stops the\n"
    "run and raises KeyboardInterrupt; an exception the callback raises is raised.";

py::dict h_dict(const cert::HEvaluation& h) {
  py::dict d;
  d["rho"] = h.rho;
  d["h"] = h.h;
  d["h_lower"] = h.h_lower;
  d["h_upper"] = h.h_upper;
  d["method"] = cert::to_string(h.method);
  d["solve_method"] = cert::to_string(h.solve_method);
  d["stable"] = h.stable;
  d["iterations"] = h.iterations;
  d["residual"] = h.residual;
  d["seconds"] = h.seconds;
  return d;
}

py::dict spectral_dict(const cert::SpectralInfo& s) {
  py::dict d;
  d["spectral_radius"] = s.spectral_radius;
  d["lambda_max"] = s.lambda_max;
  d["lambda_min"] = s.lambda_min;
  d["estimated"] = s.estimated;
  d["lambda_min_lower"] = s.lambda_min_lower;
  d["lambda_max_upper"] = s.lambda_max_upper;
  d["symmetric"] = s.symmetric;
  d["nonnegative"] = s.nonnegative;
  d["seconds"] = s.seconds;
  return d;
}

}  // namespace

void bind_designs(py::module_& m) {
  // ---- results
  py::class_<co::CertifiedGain>(m, "CertifiedGain",
                                "A method's answer at one rho: the largest certified omega.")
      .def_readonly("rho", &co::CertifiedGain::rho)
      .def_readonly("omega", &co::CertifiedGain::omega)
      .def_readonly("verified", &co::CertifiedGain::verified)
      .def_readonly("status", &co::CertifiedGain::status)
      .def_readonly("message", &co::CertifiedGain::message)
      .def_readonly("time_s", &co::CertifiedGain::time_s)
      .def("__repr__", [](const co::CertifiedGain& g) {
        return "<CertifiedGain rho=" + std::to_string(g.rho) + " omega=" + std::to_string(g.omega) +
               (g.verified ? " verified>" : " not verified>");
      });
  py::class_<cert::DesignInfo>(m, "DesignInfo", "What a design's callback sees after each test.")
      .def_readonly("method", &cert::DesignInfo::method)
      .def_readonly("rho", &cert::DesignInfo::rho, "the rho just tested")
      .def_readonly("omega", &cert::DesignInfo::omega, "the omega certified there (0: none)")
      .def_readonly("verified", &cert::DesignInfo::verified)
      .def_readonly("status", &cert::DesignInfo::status)
      .def_readonly("tests", &cert::DesignInfo::tests, "tests so far, this one included")
      .def_readonly("elapsed_s", &cert::DesignInfo::elapsed_s)
      .def("__repr__", [](const cert::DesignInfo& i) {
        return "<DesignInfo " + i.method + " test " + std::to_string(i.tests) + ": rho=" + std::to_string(i.rho) +
               " omega=" + std::to_string(i.omega) + ">";
      });
  py::class_<co::Design>(m, "Design",
                         "One (omega, rho) design (Algorithm alg:bisection) with its verification.")
      .def_readonly("method", &co::Design::method)
      .def_readonly("omega", &co::Design::omega)
      .def_readonly("rho", &co::Design::rho)
      .def_readonly("verified", &co::Design::verified)
      .def_readonly("found", &co::Design::found)
      .def_readonly("status", &co::Design::status)
      .def_readonly("message", &co::Design::message)
      .def_readonly("time_s", &co::Design::time_s,
                    "seconds, the method's set-up included (as coevo-market reports)")
      .def_readonly("evaluations", &co::Design::evaluations)
      .def_readonly("spectral_radius", &co::Design::spectral_radius)
      .def("__repr__", [](const co::Design& d) {
        return "<Design " + d.method + ": omega=" + std::to_string(d.omega) +
               " rho=" + std::to_string(d.rho) + (d.verified ? " verified" : " not verified") + ">";
      });

  // ---- the registry on market instances
  m.def(
      "methods",
      [] {
        std::vector<std::pair<std::string, std::string>> out;
        for (const auto& x : registry().methods()) out.emplace_back(x.name, x.description);
        return out;
      },
      "The certificate methods compiled in: a list of (name, description).");
  py::class_<Prepared>(m, "PreparedMethod",
                       "A certificate method set up for one market instance (paid once).")
      .def_readonly("method", &Prepared::method)
      .def_readonly("setup_s", &Prepared::setup_s)
      .def_property_readonly("spectral_radius", [](const Prepared& p) { return p.prepared.spectral_radius; })
      .def(
          "largest_omega",
          [](const Prepared& p, double rho) {
            py::gil_scoped_release release;
            return p.prepared.largest_omega(rho);
          },
          py::arg("rho"))
      .def(
          "design",
          [](const Prepared& p, std::optional<double> rho, double rho_start, double rho_step,
             double omega_min, bool at_sr, const py::object& cb) {
            return design_prepared(p, rho, design_settings(rho_start, rho_step, omega_min, at_sr), cb);
          },
          py::arg("rho") = py::none(), py::arg("rho_start") = 0.01, py::arg("rho_step") = 0.01,
          py::arg("omega_min") = 0.01, py::arg("start_at_spectral_radius") = true,
          py::arg("callback") = py::none(), kDesignCallbackDoc)
      .def("frontier", &frontier_prepared, py::arg("rhos"), py::arg("callback") = py::none(),
           (std::string("largest_omega at each rho; rhos not tested after a stop: Status.Interrupted.\n") +
            kDesignCallbackDoc)
               .c_str());
  m.def("prepare", &prepare, py::arg("instance"), py::arg("method") = "exact",
        "Sets a method up for an instance (the exact method's spectral information, ...).");
  m.def(
      "design",
      [](const dynamics::MarketInstance& inst, const std::string& method, std::optional<double> rho,
         double rho_start, double rho_step, double omega_min, bool at_sr, const py::object& cb) {
        Timer t;  // as coevo-market: the design's time includes the method's set-up
        const Prepared p = prepare(inst, method);
        co::Design d = design_prepared(p, rho, design_settings(rho_start, rho_step, omega_min, at_sr), cb);
        d.time_s = t.seconds();
        return d;
      },
      py::arg("instance"), py::arg("method") = "exact", py::arg("rho") = py::none(),
      py::arg("rho_start") = 0.01, py::arg("rho_step") = 0.01, py::arg("omega_min") = 0.01,
      py::arg("start_at_spectral_radius") = true, py::arg("callback") = py::none(),
      (std::string("Algorithm alg:bisection with a registry method ('exact', 'reduced', 'full'): the smallest rho on\n"
                   "the grid rho_start, rho_start + rho_step, ... (from the spectral radius of A_F) certifying\n"
                   "omega >= omega_min, and that omega; with rho given, the largest verified omega at rho.\n") +
       kDesignCallbackDoc)
          .c_str());
  m.def(
      "frontier",
      [](const dynamics::MarketInstance& inst, const std::string& method, const std::vector<double>& rhos,
         const py::object& cb) { return frontier_prepared(prepare(inst, method), rhos, cb); },
      py::arg("instance"), py::arg("method"), py::arg("rhos"), py::arg("callback") = py::none(),
      (std::string("The (omega, rho) frontier: largest_omega at each rho; rhos not tested after a stop:\n"
                   "Status.Interrupted.\n") +
       kDesignCallbackDoc)
          .c_str());
  m.def(
      "_bench_exact_design",
      [](const dynamics::MarketInstance& inst, int repeats) {
        // the C++ side of bench/python_exact_design.py: the same call as design(inst, 'exact'),
        // timed in C++ (no Python between the calls)
        py::gil_scoped_release release;
        const auto& method = find_method(registry(), "exact");
        std::vector<double> times;
        double omega = 0.0;
        for (int k = 0; k < repeats; ++k) {
          Timer t;
          const auto prepared = method.for_instance(inst);
          const auto d = co::design(prepared, "exact", inst, {}, std::nullopt);
          times.push_back(t.seconds());
          omega = d.omega;
        }
        return std::make_pair(times, omega);
      },
      py::arg("instance"), py::arg("repeats"));

  // ---- the light-touch problem and the exact designer
  py::class_<cert::LightTouchProblem>(
      m, "LightTouchProblem",
      "The data of eq:LMI_test: x+ = A x + omega Bbar y, Bbar = [B ... B] (N copies),\n"
      "theta_hat and eta(omega).")
      .def(py::init([](const py::object& A, const py::object& B, Index N, double theta_hat,
                       const py::object& eta) {
             cert::LightTouchProblem p;
             p.A = to_mat(A, "A");
             p.B = to_mat(B, "B", p.A.rows());
             p.N = N;
             p.theta_hat = theta_hat;
             p.eta = python_function(eta, "eta");
             p.validate();
             return p;
           }),
           py::arg("A"), py::arg("B"), py::arg("N"), py::arg("theta_hat"), py::arg("eta"),
           "eta: a number (constant) or a callable omega -> eta(omega) (called with the GIL taken).")
      .def_static("from_market", &cert::LightTouchProblem::from, py::arg("instance"))
      .def_readonly("A", &cert::LightTouchProblem::A)
      .def_readonly("B", &cert::LightTouchProblem::B)
      .def_readonly("N", &cert::LightTouchProblem::N)
      .def_readonly("theta_hat", &cert::LightTouchProblem::theta_hat)
      .def_readonly("constants_source", &cert::LightTouchProblem::constants_source)
      .def(
          "eta", [](const cert::LightTouchProblem& p, double w) { return p.eta(w); }, py::arg("omega"))
      .def("c", &cert::LightTouchProblem::c, py::arg("omega"))
      .def("Bbar", &cert::LightTouchProblem::Bbar);

  py::class_<cert::Certificate>(m, "Certificate",
                                "One eq:LMI_test certificate and its independent verification.")
      .def_readonly("label", &cert::Certificate::label)
      .def_readonly("status", &cert::Certificate::status)
      .def_readonly("message", &cert::Certificate::message)
      .def_readonly("verified", &cert::Certificate::verified)
      .def_readonly("margin", &cert::Certificate::margin)
      .def_readonly("rho", &cert::Certificate::rho)
      .def_readonly("omega", &cert::Certificate::omega)
      .def_readonly("X", &cert::Certificate::X)
      .def_readonly("lambda_", &cert::Certificate::lambda)
      .def_readonly("cond_X", &cert::Certificate::cond_X)
      .def_readonly("time_s", &cert::Certificate::time_s);
  py::class_<cert::OmegaResult>(m, "OmegaResult")
      .def_readonly("rho", &cert::OmegaResult::rho)
      .def_readonly("omega", &cert::OmegaResult::omega)
      .def_readonly("certified", &cert::OmegaResult::certified)
      .def_readonly("certificate", &cert::OmegaResult::certificate)
      .def_readonly("lmi_solves", &cert::OmegaResult::lmi_solves)
      .def_readonly("time_s", &cert::OmegaResult::time_s);
  py::class_<cert::Algorithm2Result>(m, "Algorithm2Result")
      .def_readonly("certified", &cert::Algorithm2Result::certified)
      .def_readonly("omega", &cert::Algorithm2Result::omega)
      .def_readonly("rho", &cert::Algorithm2Result::rho)
      .def_readonly("certificate", &cert::Algorithm2Result::certificate)
      .def_readonly("lmi_solves", &cert::Algorithm2Result::lmi_solves)
      .def_readonly("hit_max_solves", &cert::Algorithm2Result::hit_max_solves)
      .def_readonly("time_s", &cert::Algorithm2Result::time_s);
  py::class_<cert::ImprovedResult>(m, "ImprovedResult")
      .def_readonly("certified", &cert::ImprovedResult::certified)
      .def_readonly("grid_rho", &cert::ImprovedResult::grid_rho)
      .def_readonly("grid_omega", &cert::ImprovedResult::grid_omega)
      .def_readonly("omega", &cert::ImprovedResult::omega)
      .def_readonly("certificate", &cert::ImprovedResult::certificate)
      .def_readonly("lmi_solves", &cert::ImprovedResult::lmi_solves)
      .def_readonly("time_s", &cert::ImprovedResult::time_s);

  const char* cb_doc =
      "callback(certificate) is called once per LMI solve; returning False stops the search "
      "(the best verified answer so far is returned); Ctrl-C stops it and raises KeyboardInterrupt.";
  m.def(
      "certify",
      [](const cert::LightTouchProblem& p, double omega, double rho) {
        py::gil_scoped_release release;
        return cert::certify_light_touch(p, omega, rho);
      },
      py::arg("problem"), py::arg("omega"), py::arg("rho"),
      "eq:LMI_test at (omega, rho) by the SDP solver, verified.");
  m.def(
      "largest_omega",
      [](const cert::LightTouchProblem& p, double rho, double tol, const std::string& search,
         const py::object& cb) {
        CallbackGuard guard(cb);
        const cert::Settings s = lmi_settings(guard);
        cert::OmegaResult r;
        {
          py::gil_scoped_release release;
          r = cert::largest_omega(p, rho, s, tol, search_of(search));
        }
        guard.rethrow();
        return r;
      },
      py::arg("problem"), py::arg("rho"), py::arg("tol") = 1e-6, py::arg("search") = "exact",
      py::arg("callback") = py::none(),
      (std::string("Largest omega with eq:LMI_test verified at rho (the full design). ") + cb_doc).c_str());
  m.def(
      "smallest_rho",
      [](const cert::LightTouchProblem& p, double omega, double tol, const std::string& search,
         const py::object& cb) {
        CallbackGuard guard(cb);
        const cert::Settings s = lmi_settings(guard);
        cert::OmegaResult r;
        {
          py::gil_scoped_release release;
          r = cert::smallest_rho(p, omega, s, tol, search_of(search));
        }
        guard.rethrow();
        return r;
      },
      py::arg("problem"), py::arg("omega"), py::arg("tol") = 1e-6, py::arg("search") = "exact",
      py::arg("callback") = py::none(), (std::string("Smallest verified rho at omega. ") + cb_doc).c_str());
  m.def(
      "lmi_frontier",
      [](const cert::LightTouchProblem& p, const std::vector<double>& rhos, double tol,
         const std::string& search, const py::object& cb) {
        CallbackGuard guard(cb);
        const cert::Settings s = lmi_settings(guard);
        std::vector<cert::OmegaResult> r;
        {
          py::gil_scoped_release release;
          r = cert::frontier(p, rhos, s, tol, search_of(search));
        }
        guard.rethrow();
        return r;
      },
      py::arg("problem"), py::arg("rhos"), py::arg("tol") = 1e-6, py::arg("search") = "exact",
      py::arg("callback") = py::none(),
      "The frontier by eq:LMI_test certificates (one largest_omega per rho).");
  m.def(
      "algorithm2",
      [](const cert::LightTouchProblem& p, double eps, double varsigma, int max_solves,
         const py::object& cb) {
        CallbackGuard guard(cb);
        const cert::Settings s = lmi_settings(guard);
        cert::Algorithm2Result r;
        {
          py::gil_scoped_release release;
          r = cert::algorithm2(p, eps, varsigma, s, max_solves);
        }
        guard.rethrow();
        return r;
      },
      py::arg("problem"), py::arg("epsilon") = 0.01, py::arg("varsigma") = 0.01,
      py::arg("max_solves") = 1000000, py::arg("callback") = py::none(),
      "Algorithm alg:bisection exactly as printed (one LMI per grid point).");
  m.def(
      "improved_search",
      [](const cert::LightTouchProblem& p, double eps, double varsigma, double tol, const py::object& cb) {
        CallbackGuard guard(cb);
        const cert::Settings s = lmi_settings(guard);
        cert::ImprovedResult r;
        {
          py::gil_scoped_release release;
          r = cert::improved_search(p, eps, varsigma, s, tol);
        }
        guard.rethrow();
        return r;
      },
      py::arg("problem"), py::arg("epsilon") = 0.01, py::arg("varsigma") = 0.01, py::arg("tol") = 1e-6,
      py::arg("callback") = py::none(),
      "Algorithm 2's answer (grid_rho, grid_omega) in O(log) LMI solves, refined.");

  auto es = py::class_<cert::ExactSettings>(m, "ExactSettings", "Settings of the exact (KYP) designer.");
  kw_init(es);
  es.def_readwrite("fill_ratio_max", &cert::ExactSettings::fill_ratio_max)
      .def_readwrite("cg_tol", &cert::ExactSettings::cg_tol)
      .def_readwrite("level_set_tol", &cert::ExactSettings::level_set_tol)
      .def_readwrite("root_tol", &cert::ExactSettings::root_tol)
      .def_readwrite("certify", &cert::ExactSettings::certify)
      .def_readwrite("riccati_max_n", &cert::ExactSettings::riccati_max_n)
      .def_readwrite("certificate_margin", &cert::ExactSettings::certificate_margin)
      .def_readwrite("krylov_frontier", &cert::ExactSettings::krylov_frontier);

  py::class_<cert::ExactResult>(m, "ExactResult", "omega*(rho) of the exact design and what backs it.")
      .def_readonly("status", &cert::ExactResult::status)
      .def_readonly("message", &cert::ExactResult::message)
      .def_readonly("rho", &cert::ExactResult::rho)
      .def_readonly("omega", &cert::ExactResult::omega, "omega*(rho), the exact frequency-domain answer")
      .def_readonly("omega_certified", &cert::ExactResult::omega_certified,
                    "the omega backed by the certificate")
      .def_readonly("h", &cert::ExactResult::h)
      .def_property_readonly("backing", [](const cert::ExactResult& r) { return cert::to_string(r.backing); })
      .def_readonly("verified", &cert::ExactResult::verified)
      .def_readonly("X", &cert::ExactResult::X, "eq:LMI_test's X (Riccati backing), else empty")
      .def_readonly("lmi_max_eigenvalue", &cert::ExactResult::lmi_max_eigenvalue)
      .def_property_readonly("h_method",
                             [](const cert::ExactResult& r) { return cert::to_string(r.h_eval.method); })
      .def_property_readonly("timings", [](const cert::ExactResult& r) {
        py::dict d;
        d["spectral_s"] = r.info.spectral_s;
        d["solves_s"] = r.info.solves_s;
        d["omega_s"] = r.info.omega_s;
        d["certificate_s"] = r.info.certificate_s;
        d["total_s"] = r.info.total_s;
        return d;
      });
  py::class_<cert::FrontierPoint>(m, "FrontierPoint")
      .def_readonly("rho", &cert::FrontierPoint::rho)
      .def_readonly("omega", &cert::FrontierPoint::omega)
      .def_readonly("h", &cert::FrontierPoint::h)
      .def("__repr__", [](const cert::FrontierPoint& p) {
        return "<FrontierPoint rho=" + std::to_string(p.rho) + " omega=" + std::to_string(p.omega) + ">";
      });
  py::class_<cert::FrontierResult>(m, "FrontierResult")
      .def_readonly("status", &cert::FrontierResult::status)
      .def_readonly("message", &cert::FrontierResult::message)
      .def_readonly("points", &cert::FrontierResult::points)
      .def_readonly("rho_min_at_omega_1", &cert::FrontierResult::rho_min_at_omega_1)
      .def_readonly("h_evaluations", &cert::FrontierResult::h_evaluations)
      .def_readonly("seconds", &cert::FrontierResult::seconds)
      .def_property_readonly("rho",
                             [](const cert::FrontierResult& f) {
                               Vec v(static_cast<Index>(f.points.size()));
                               for (std::size_t k = 0; k < f.points.size(); ++k)
                                 v(static_cast<Index>(k)) = f.points[k].rho;
                               return v;
                             })
      .def_property_readonly("omega", [](const cert::FrontierResult& f) {
        Vec v(static_cast<Index>(f.points.size()));
        for (std::size_t k = 0; k < f.points.size(); ++k) v(static_cast<Index>(k)) = f.points[k].omega;
        return v;
      });
  py::class_<cert::RhoMinResult>(m, "RhoMinResult")
      .def_readonly("status", &cert::RhoMinResult::status)
      .def_readonly("message", &cert::RhoMinResult::message)
      .def_readonly("omega", &cert::RhoMinResult::omega)
      .def_readonly("rho", &cert::RhoMinResult::rho)
      .def_readonly("h", &cert::RhoMinResult::h)
      .def_readonly("at_spectral_radius", &cert::RhoMinResult::at_spectral_radius);

  py::class_<cert::ExactDesigner>(
      m, "ExactDesigner",
      "The exact frequency-domain (KYP) light-touch design for one (A, B, N, theta_hat, eta).")
      .def(py::init([](const cert::LightTouchProblem& p, const cert::ExactSettings& s) {
             auto d = std::make_unique<cert::ExactDesigner>(s);
             py::gil_scoped_release release;
             d->setup(p.A, p.B, static_cast<int>(p.N), p.theta_hat, p.eta);
             return d;
           }),
           py::arg("problem"), py::arg("settings") = cert::ExactSettings{},
           "Set up on a LightTouchProblem (validates; spectral information of A).")
      .def(
          "h", [](cert::ExactDesigner& d, double rho) { return h_dict(d.h(rho)); }, py::arg("rho"),
          "h(rho) = sup_|z|=1 ||(rho z I - A)^{-1} Bbar||.")
      .def("solve", &cert::ExactDesigner::solve, py::arg("rho"), py::call_guard<py::gil_scoped_release>(),
           "omega*(rho) with its certificate.")
      .def("rho_min", &cert::ExactDesigner::rho_min, py::arg("omega") = 1.0,
           py::call_guard<py::gil_scoped_release>())
      .def("frontier", py::overload_cast<std::vector<double>>(&cert::ExactDesigner::frontier),
           py::arg("rhos"), py::call_guard<py::gil_scoped_release>(), "omega*(rho) at the given rho values.")
      .def("frontier", py::overload_cast<int>(&cert::ExactDesigner::frontier), py::arg("points"),
           py::call_guard<py::gil_scoped_release>(),
           "`points` rho values from the spectral radius to rho_min(1).")
      .def("spectral", [](const cert::ExactDesigner& d) { return spectral_dict(d.spectral()); })
      .def_property_readonly("theta_hat", &cert::ExactDesigner::theta_hat);
}

}  // namespace coevo::python
