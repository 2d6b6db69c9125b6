// coevo._coevo.sdp: the interior-point SDP solver on SDPA files and on problems given as NumPy /
// SciPy data (SDPA sign convention: (P) min c'x s.t. sum_i x_i F_i - F_0 >= 0, (D) max <F_0, Y>).
#include "coevo/sdp/sdpa_io.hpp"
#include "coevo/sdp/solver.hpp"
#include "common.hpp"

namespace coevo::python {

namespace {

/// The blocks of a BlockMatrix as a list of arrays (dense blocks n x n, diagonal blocks 1-D).
py::list block_list(const sdp::BlockMatrix& M, const std::vector<sdp::BlockSpec>& spec) {
  py::list out;
  for (std::size_t k = 0; k < M.blocks.size(); ++k) {
    if (k < spec.size() && spec[k].kind == sdp::BlockKind::Diagonal)
      out.append(py::cast(Vec(M.blocks[k].col(0))));
    else
      out.append(py::cast(M.blocks[k]));
  }
  return out;
}

py::dict iteration_dict(const sdp::IterationInfo& it) {
  py::dict d;
  d["iteration"] = it.iteration;
  d["primal_objective"] = it.primal_objective;
  d["dual_objective"] = it.dual_objective;
  d["rel_gap"] = it.rel_gap;
  d["primal_infeasibility"] = it.primal_infeasibility;
  d["dual_infeasibility"] = it.dual_infeasibility;
  d["mu"] = it.mu;
  d["time_s"] = it.time_s;
  return d;
}

/// Result::facial_reduction as a dict (None when the answer did not come through facial reduction).
py::object facial_reduction_dict(const sdp::FacialReductionRecord& r) {
  if (r.reductions == 0) return py::none();
  using namespace pybind11::literals;
  return py::dict("reductions"_a = r.reductions, "original_dims"_a = r.original_dims, "face_dims"_a = r.face_dims,
                  "V"_a = r.V, "exposing_y"_a = r.exposing_y,
                  "certificate_lambda_min"_a = r.certificate_lambda_min,
                  "certificate_c_dot_y"_a = r.certificate_c_dot_y, "face_residual_bound"_a = r.face_residual_bound,
                  "constraints_kept"_a = r.constraints_kept, "implied_residual"_a = r.implied_residual,
                  "reduced_primal_cone_violation"_a = r.reduced_primal_cone_violation,
                  "reduced_rel_gap"_a = r.reduced_rel_gap, "reduced_slack_residual"_a = r.reduced_slack_residual,
                  "trace_bound"_a = r.trace_bound, "off_face_mass_bound"_a = r.off_face_mass_bound,
                  "face_angle_bound"_a = r.face_angle_bound, "value_miss_bound"_a = r.value_miss_bound,
                  "auxiliary_iterations"_a = r.auxiliary_iterations, "reduced_iterations"_a = r.reduced_iterations);
}

/// One block of one F_i from a dense or sparse matrix (dense block; upper triangle, symmetric
/// required) or a vector (diagonal block).
void add_block(sdp::Problem& p, Index i, Index k, const py::handle& obj) {
  const auto& b = p.blocks[static_cast<std::size_t>(k)];
  const std::string name = "F[" + std::to_string(i) + "][" + std::to_string(k) + "]";
  if (b.kind == sdp::BlockKind::Diagonal) {
    const Vec v = to_vec(obj, name, b.size);
    for (Index r = 0; r < b.size; ++r)
      if (v(r) != 0.0) p.add_entry(i, k, r, r, v(r));
    return;
  }
  const SpMat S = to_spmat(obj, name, b.size, b.size);
  const SpMat St = S.transpose();
  if ((S - St).norm() > 1e-14 * std::max(1.0, S.norm()))
    throw invalid_input(name + ": expected a symmetric matrix (the block of a symmetric F_i)");
  for (Index j = 0; j < S.outerSize(); ++j)
    for (SpMat::InnerIterator it(S, j); it; ++it)
      if (it.row() <= j && it.value() != 0.0) p.add_entry(i, k, it.row(), j, it.value());
}

}  // namespace

void bind_sdp(py::module_& m) {
  py::class_<sdp::Problem>(m, "Problem", "An SDP in SDPA form over a block-diagonal space (docs/sdp.md).")
      .def_static(
          "from_matrices",
          [](const py::object& c, const py::list& F, const std::vector<long>& blocks) {
            sdp::Problem p;
            for (long s : blocks) {
              if (s == 0) throw invalid_input("blocks: a block size must be nonzero (negative: diagonal)");
              p.add_block(s > 0 ? sdp::BlockKind::Dense : sdp::BlockKind::Diagonal, s > 0 ? s : -s);
            }
            const Vec cv = to_vec(c, "c");
            p.resize_variables(cv.size());
            p.c = cv;
            if (static_cast<Index>(F.size()) != cv.size() + 1)
              throw invalid_input("F: expected m + 1 = " + std::to_string(cv.size() + 1) +
                                  " matrices (F_0..F_m), got " + std::to_string(F.size()));
            for (std::size_t i = 0; i < F.size(); ++i) {
              py::object Fi = F[i];
              if (Fi.is_none()) continue;
              py::list per_block;
              if (p.num_blocks() == 1 && !py::isinstance<py::list>(Fi) && !py::isinstance<py::tuple>(Fi))
                per_block.append(Fi);
              else
                per_block = py::list(Fi);
              if (static_cast<Index>(per_block.size()) != p.num_blocks())
                throw invalid_input("F[" + std::to_string(i) + "]: expected one entry per block (" +
                                    std::to_string(p.num_blocks()) + "), got " +
                                    std::to_string(per_block.size()));
              for (std::size_t k = 0; k < per_block.size(); ++k)
                if (!per_block[k].is_none())
                  add_block(p, static_cast<Index>(i), static_cast<Index>(k), per_block[k]);
            }
            p.validate();
            return p;
          },
          py::arg("c"), py::arg("F"), py::arg("blocks"),
          "c: the m costs; blocks: SDPA block sizes (negative: a diagonal / LP block); F: F_0..F_m, each a\n"
          "list with one entry per block (None: zero; a symmetric dense or scipy.sparse matrix for a dense\n"
          "block, a 1-D array for a diagonal block; with one block the list may be left out).")
      .def_property_readonly("num_variables", &sdp::Problem::num_variables)
      .def_property_readonly("num_blocks", &sdp::Problem::num_blocks)
      .def_readonly("c", &sdp::Problem::c)
      .def_property_readonly(
          "blocks",
          [](const sdp::Problem& p) {
            std::vector<long> out;
            for (const auto& b : p.blocks)
              out.push_back(b.kind == sdp::BlockKind::Dense ? static_cast<long>(b.size)
                                                            : -static_cast<long>(b.size));
            return out;
          },
          "SDPA block sizes (negative: diagonal).")
      .def(
          "entries",
          [](const sdp::Problem& p, Index i) {
            if (i < 0 || i > p.num_variables())
              throw invalid_input("entries: i must lie in [0, " + std::to_string(p.num_variables()) + "]");
            Mat e(static_cast<Index>(p.F[static_cast<std::size_t>(i)].size()), 4);
            Index r = 0;
            for (const auto& x : p.F[static_cast<std::size_t>(i)])
              e.row(r++) << static_cast<double>(x.block), static_cast<double>(x.row),
                  static_cast<double>(x.col), x.value;
            return e;
          },
          py::arg("i"), "F_i's stored entries as rows (block, row, col, value), 0-based, row <= col.")
      .def(
          "primal_slack",
          [](const sdp::Problem& p, const py::object& x) {
            return block_list(sdp::primal_slack(p, to_vec(x, "x", p.num_variables())), p.blocks);
          },
          py::arg("x"), "sum_i x_i F_i - F_0, block by block.")
      .def(
          "write_sdpa", [](const sdp::Problem& p, const std::string& path) { sdp::write_sdpa(p, path); },
          py::arg("path"));
  m.def(
      "read_sdpa",
      [](const std::string& path) {
        require_file(path, "read_sdpa");
        return sdp::read_sdpa(path);
      },
      py::arg("path"), "Reads an SDPA sparse (.dat-s) file (ParseError naming the line).");

  py::enum_<sdp::FacialReduction>(m, "FacialReduction",
                                  "Settings.facial_reduction: Auto (default) runs facial reduction when the runs end "
                                  "without an optimal pair; Off never (docs/sdp.md \"Facial reduction\").")
      .value("Auto", sdp::FacialReduction::Auto)
      .value("Off", sdp::FacialReduction::Off);

  auto st =
      py::class_<sdp::Settings>(m, "Settings", "Settings of the interior-point SDP solver (docs/sdp.md).");
  kw_init(st);
  st.def_readwrite("eps_feas", &sdp::Settings::eps_feas)
      .def_readwrite("eps_gap", &sdp::Settings::eps_gap)
      .def_readwrite("eps_infeas", &sdp::Settings::eps_infeas)
      .def_readwrite("reduced_factor", &sdp::Settings::reduced_factor)
      .def_readwrite("step_to_boundary", &sdp::Settings::step_to_boundary)
      .def_readwrite("dual_projection", &sdp::Settings::dual_projection)
      .def_readwrite("rescale_on_failure", &sdp::Settings::rescale_on_failure)
      .def_readwrite("restart_on_growth", &sdp::Settings::restart_on_growth)
      .def_readwrite("quad_precision_on_failure", &sdp::Settings::quad_precision_on_failure)
      .def_readwrite("facial_reduction", &sdp::Settings::facial_reduction)
      .def_readwrite("facial_reduction_max", &sdp::Settings::facial_reduction_max)
      .def_readwrite("max_iter", &sdp::Settings::max_iter)
      .def_readwrite("time_limit_s", &sdp::Settings::time_limit_s)
      .def_readwrite("verbose", &sdp::Settings::verbose);

  struct SdpResult {
    sdp::Result r;
    std::vector<sdp::BlockSpec> spec;
  };
  py::class_<SdpResult>(m, "Result",
                        "Result of an SDP solve. x is a read-only view; X, Y are lists of arrays (copies).")
      .def_property_readonly("status", [](const SdpResult& s) { return s.r.status; })
      .def_property_readonly(
          "status_code", [](const SdpResult& s) { return std::string(sdp::status_code(s.r.status)); },
          "The CLI's status word: optimal, reduced_accuracy, primal_infeasible, ...")
      .def_property_readonly("message", [](const SdpResult& s) { return s.r.message; })
      .def_property_readonly(
          "x", [](const SdpResult& s) -> const Vec& { return s.r.x; },
          py::return_value_policy::reference_internal)
      .def_property_readonly("X", [](const SdpResult& s) { return block_list(s.r.X, s.spec); })
      .def_property_readonly("Y", [](const SdpResult& s) { return block_list(s.r.Y, s.spec); })
      .def_property_readonly("certificate_x", [](const SdpResult& s) { return s.r.certificate_x; })
      .def_property_readonly("certificate_Y",
                             [](const SdpResult& s) { return block_list(s.r.certificate_Y, s.spec); })
      .def_property_readonly("iterations", [](const SdpResult& s) { return s.r.info.iterations; })
      .def_property_readonly("primal_objective", [](const SdpResult& s) { return s.r.info.primal_objective; })
      .def_property_readonly("dual_objective", [](const SdpResult& s) { return s.r.info.dual_objective; })
      .def_property_readonly("rel_gap", [](const SdpResult& s) { return s.r.info.rel_gap; })
      .def_property_readonly("primal_infeasibility",
                             [](const SdpResult& s) { return s.r.info.primal_infeasibility; })
      .def_property_readonly("dual_infeasibility",
                             [](const SdpResult& s) { return s.r.info.dual_infeasibility; })
      .def_property_readonly("time_s",
                             [](const SdpResult& s) { return s.r.info.setup_time_s + s.r.info.solve_time_s; })
      .def_property_readonly(
          "facial_reduction", [](const SdpResult& s) { return facial_reduction_dict(s.r.facial_reduction); },
          "None, or when the answer came through facial reduction a dict of Result::facial_reduction\n"
          "(include/coevo/sdp/result.hpp): reductions, original_dims, face_dims, V, exposing_y, the\n"
          "certificate numbers and the acceptance bounds (trace_bound, off_face_mass_bound,\n"
          "face_angle_bound, value_miss_bound), auxiliary_iterations and reduced_iterations.")
      .def("__repr__", [](const SdpResult& s) {
        return "<coevo.sdp.Result " + std::string(sdp::status_code(s.r.status)) + ", " +
               std::to_string(s.r.info.iterations) + " iterations>";
      });
  m.def(
      "solve",
      [](const sdp::Problem& p, sdp::Settings s, const py::object& cb) {
        CallbackGuard guard(cb);
        s.callback = [&guard](const sdp::IterationInfo& it) { return guard.call(it, iteration_dict); };
        SdpResult out;
        out.spec = p.blocks;
        {
          py::gil_scoped_release release;
          out.r = sdp::solve(p, s);
        }
        guard.rethrow();
        return out;
      },
      py::arg("problem"), py::arg("settings") = sdp::Settings{}, py::arg("callback") = py::none(),
      "Solves the SDP. callback(info: dict) once per iteration; returning False stops with\n"
      "Status.Interrupted; Ctrl-C stops it and raises KeyboardInterrupt. The GIL is released.");
}

}  // namespace coevo::python
