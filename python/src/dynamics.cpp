// coevo._coevo.dynamics: the follower/influencer network (eq:LTI_network) from edge lists or a
// scipy.sparse adjacency, the market generator, market instances and their game constants.
#include <filesystem>

#include "coevo/dynamics/case_study.hpp"
#include "coevo/dynamics/instance_io.hpp"
#include "coevo/dynamics/market_generator.hpp"
#include "coevo/dynamics/network.hpp"
#include "coevo/dynamics/spectral.hpp"
#include "common.hpp"

namespace coevo::python {

namespace {

namespace dyn = dynamics;

/// An (E, 2) or (E, 3) array / sequence of (i, j[, w]) -> edges.
std::vector<dyn::Edge> to_edges(const py::handle& obj) {
  const Mat e = to_mat(obj, "edges");
  if (e.cols() != 2 && e.cols() != 3)
    throw invalid_input("edges: expected an (E, 2) or (E, 3) array of (i, j[, w]), got " +
                        std::to_string(e.cols()) + " columns");
  std::vector<dyn::Edge> out;
  out.reserve(static_cast<std::size_t>(e.rows()));
  for (Index k = 0; k < e.rows(); ++k) {
    for (int c = 0; c < 2; ++c)
      if (e(k, c) != std::floor(e(k, c)))
        throw invalid_input("edges: row " + std::to_string(k) + ": node index " + std::to_string(e(k, c)) +
                            " is not an integer");
    out.push_back({static_cast<Index>(e(k, 0)), static_cast<Index>(e(k, 1)), e.cols() == 3 ? e(k, 2) : 1.0});
  }
  return out;
}

std::vector<std::pair<Index, Index>> to_pairs(const py::handle& obj) {
  std::vector<std::pair<Index, Index>> out;
  for (const auto& e : to_edges(obj)) out.emplace_back(e.i, e.j);
  return out;
}

py::array_t<Index> pairs_array(const std::vector<std::pair<Index, Index>>& e) {
  py::array_t<Index> a({static_cast<py::ssize_t>(e.size()), py::ssize_t{2}});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t k = 0; k < e.size(); ++k) {
    v(static_cast<py::ssize_t>(k), 0) = e[k].first;
    v(static_cast<py::ssize_t>(k), 1) = e[k].second;
  }
  return a;
}

}  // namespace

void bind_dynamics(py::module_& m) {
  py::class_<dyn::Network>(
      m, "Network", "Follower/influencer graph on M = n_F + m nodes (followers 0..n_F-1, influencers after).")
      .def(py::init([](Index n_F, Index mm, const py::object& edges) {
             return dyn::Network(n_F, mm, to_edges(edges));
           }),
           py::arg("n_F"), py::arg("m"), py::arg("edges"),
           "edges: an (E, 2) or (E, 3) array or sequence of (i, j[, weight]) (weight 1 when absent).")
      .def_static(
          "from_adjacency",
          [](const py::object& adj, Index n_F) {
            const SpMat W = to_spmat(adj, "adjacency");
            if (W.rows() != W.cols())
              throw invalid_input("adjacency: expected a square matrix, got (" + std::to_string(W.rows()) +
                                  ", " + std::to_string(W.cols()) + ")");
            std::vector<dyn::Edge> e;
            for (Index j = 0; j < W.outerSize(); ++j)
              for (SpMat::InnerIterator it(W, j); it; ++it)
                if (it.row() < j && it.value() != 0.0) e.push_back({it.row(), j, it.value()});
            return dyn::Network(n_F, W.rows() - n_F, std::move(e));
          },
          py::arg("adjacency"), py::arg("n_F"),
          "From a symmetric weighted adjacency (scipy.sparse or dense, M x M): the edges of its strict\n"
          "upper triangle; nodes n_F..M-1 are the influencers.")
      .def_property_readonly("num_followers", &dyn::Network::num_followers)
      .def_property_readonly("num_influencers", &dyn::Network::num_influencers)
      .def_property_readonly("num_nodes", &dyn::Network::num_nodes)
      .def_property_readonly(
          "edges",
          [](const dyn::Network& n) {
            Mat e(static_cast<Index>(n.edges().size()), 3);
            for (std::size_t k = 0; k < n.edges().size(); ++k)
              e.row(static_cast<Index>(k)) << static_cast<double>(n.edges()[k].i),
                  static_cast<double>(n.edges()[k].j), n.edges()[k].w;
            return e;
          },
          "(E, 3) array of (i, j, w).")
      .def("incidence", [](const dyn::Network& n) { return from_spmat(n.incidence()); })
      .def("edge_weights", [](const dyn::Network& n) { return from_spmat(n.edge_weights()); })
      .def("laplacian", [](const dyn::Network& n) { return from_spmat(n.laplacian()); })
      .def("follower_laplacian", [](const dyn::Network& n) { return from_spmat(n.follower_laplacian()); })
      .def("follower_influencer_weights",
           [](const dyn::Network& n) { return from_spmat(n.follower_influencer_weights()); })
      .def("connected", &dyn::Network::connected);
  m.def(
      "follower_matrix",
      [](const dyn::Network& n, const py::object& alpha, double tau) {
        const Vec a = py::isinstance<py::float_>(alpha) || py::isinstance<py::int_>(alpha)
                          ? Vec::Constant(n.num_followers(), alpha.cast<double>())
                          : to_vec(alpha, "alpha", n.num_followers());
        return from_spmat(dyn::follower_matrix(n, a, tau));
      },
      py::arg("network"), py::arg("alpha"), py::arg("tau"), "A_F = diag(alpha) - tau L_F (eq:LTI_network).");
  m.def(
      "influencer_matrix",
      [](const dyn::Network& n, double tau) { return from_spmat(dyn::influencer_matrix(n, tau)); },
      py::arg("network"), py::arg("tau"), "B_F = -tau D_F W D_I' (eq:LTI_network).");
  m.def(
      "sampling_time",
      [](const dyn::Network& n, double factor, const std::string& rule) {
        return dyn::sampling_time(n, factor, dyn::tau_rule_from_string(rule));
      },
      py::arg("network"), py::arg("factor") = 1.75, py::arg("rule") = "full",
      "tau = factor / lambda_max(L), L the whole graph's Laplacian ('full') or L_F ('follower').");
  m.def(
      "spectral_radius", [](const py::object& A) { return dyn::spectral_radius(to_spmat(A, "A")); },
      py::arg("A"));

  auto ms = py::class_<dyn::MarketSettings>(
      m, "MarketSettings", "The influencer-market generator's parameters (paper sec:case_study).");
  kw_init(ms);
  ms.def_readwrite("N", &dyn::MarketSettings::N)
      .def_readwrite("m", &dyn::MarketSettings::m)
      .def_readwrite("n_F", &dyn::MarketSettings::n_F)
      .def_readwrite("num_edges", &dyn::MarketSettings::num_edges)
      .def_readwrite("alpha", &dyn::MarketSettings::alpha)
      .def_readwrite("tau_factor", &dyn::MarketSettings::tau_factor)
      .def_property(
          "tau_rule", [](const dyn::MarketSettings& s) { return dyn::to_string(s.tau_rule); },
          [](dyn::MarketSettings& s, const std::string& r) { s.tau_rule = dyn::tau_rule_from_string(r); })
      .def_readwrite("seed", &dyn::MarketSettings::seed);

  py::class_<dyn::MarketInstance>(
      m, "MarketInstance",
      "One influencer-market instance. Vectors are read-only views (keeping the instance\n"
      "alive); sparse matrices are scipy.sparse copies.")
      .def_readonly("N", &dyn::MarketInstance::N)
      .def_readonly("m", &dyn::MarketInstance::m)
      .def_readonly("n_F", &dyn::MarketInstance::n_F)
      .def_readonly("alpha", &dyn::MarketInstance::alpha)
      .def_readonly("tau", &dyn::MarketInstance::tau)
      .def_readonly("tau_rule", &dyn::MarketInstance::tau_rule)
      .def_readonly("seed", &dyn::MarketInstance::seed)
      .def_property_readonly(
          "edges", [](const dyn::MarketInstance& i) { return pairs_array(i.edges); },
          "(E, 2) follower-follower edges.")
      .def_readonly("influencer_type", &dyn::MarketInstance::influencer_type)
      .def_property_readonly("W_FI", [](const dyn::MarketInstance& i) { return from_spmat(i.W_FI); })
      .def_property_readonly("A_F", [](const dyn::MarketInstance& i) { return from_spmat(i.A_F); })
      .def_property_readonly("B_F", [](const dyn::MarketInstance& i) { return from_spmat(i.B_F); })
      .def_readonly("r", &dyn::MarketInstance::r)
      .def_readonly("q", &dyn::MarketInstance::q)
      .def_readonly("p", &dyn::MarketInstance::p)
      .def_readonly("upsilon", &dyn::MarketInstance::upsilon)
      .def_readonly("varrho", &dyn::MarketInstance::varrho)
      .def_readonly("budget", &dyn::MarketInstance::budget)
      .def_readonly("iota", &dyn::MarketInstance::iota)
      .def_readonly("xbar", &dyn::MarketInstance::xbar, "N x n_F: row i is firm i's target.")
      .def_readonly("xmax", &dyn::MarketInstance::xmax)
      .def_property_readonly("num_edges", &dyn::MarketInstance::num_edges)
      .def_property_readonly("num_decisions", &dyn::MarketInstance::num_decisions)
      .def("validate", &dyn::MarketInstance::validate)
      .def("__repr__", [](const dyn::MarketInstance& i) {
        return "<coevo.dynamics.MarketInstance N=" + std::to_string(i.N) + " m=" + std::to_string(i.m) +
               " n_F=" + std::to_string(i.n_F) + " |E|=" + std::to_string(i.num_edges()) + ">";
      });

  m.def(
      "generate_market",
      [](const dyn::MarketSettings& s, const py::object& follower_edges) {
        if (follower_edges.is_none()) {
          py::gil_scoped_release release;
          return dyn::generate_market(s);
        }
        const auto e = to_pairs(follower_edges);
        py::gil_scoped_release release;
        return dyn::generate_market(s, e);
      },
      py::arg("settings") = dyn::MarketSettings{}, py::arg("follower_edges") = py::none(),
      "A fresh random market (bit-for-bit reproducible from the seed); with follower_edges, on that\n"
      "follower graph ((E, 2), 0-based; settings.num_edges ignored).");
  m.def("default_instance", &dyn::default_instance,
        "The embedded instance of Figures fig:co_evol and fig:convergence (N = 10, m = 5, n_F = 100).");
  m.def(
      "read_instance",
      [](const std::string& path) {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) require_file(path, "read_instance");
        return dyn::read_instance(path);
      },
      py::arg("path"), "Reads an instance directory or .json file (docs/instance-format.md).");
  m.def("write_instance", &dyn::write_instance, py::arg("instance"), py::arg("dir"));
  m.def("network_of", &dyn::network_of, py::arg("instance"));
  m.def("theta_hat", py::overload_cast<const dyn::MarketInstance&>(&dyn::theta_hat), py::arg("instance"),
        "theta_hat = ||q|| ||A_F|| ||B_F|| (prop:controller-omega-BMI).");
  m.def("eta", &dyn::eta, py::arg("instance"), py::arg("omega"),
        "eta(omega), the exact strong-monotonicity constant.");
  m.def(
      "game_constants",
      [](const dyn::MarketInstance& inst, double omega) {
        const auto c = dyn::game_constants(inst, omega);
        py::dict d;
        d["omega"] = c.omega;
        d["theta_hat"] = c.theta_hat;
        d["eta"] = c.eta;
        d["ell"] = c.ell;
        d["norm_A"] = c.norm_A;
        d["norm_B"] = c.norm_B;
        return d;
      },
      py::arg("instance"), py::arg("omega"));
}

}  // namespace coevo::python
