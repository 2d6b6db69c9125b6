// The extension module coevo._coevo: exceptions, Status, the conversion helpers, and one
// submodule per part of the library (games.cpp, dynamics.cpp, problem.cpp, coevolution.cpp,
// designs.cpp, sdp.cpp). The Python package coevo/__init__.py re-exports them.
#include <filesystem>
#include <stdexcept>

#include "coevo/config.hpp"
#include "coevo/core/version.hpp"
#include "common.hpp"

namespace coevo::python {

void type_error(const std::string& what) {
  PyErr_SetString(PyExc_TypeError, what.c_str());
  throw py::error_already_set();
}

void require_file(const std::string& path, const std::string& name) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    const std::string msg = name + ": no such file: '" + path + "'";
    PyErr_SetObject(PyExc_FileNotFoundError, py::make_tuple(2, msg, path).ptr());
    throw py::error_already_set();
  }
}

namespace {

/// obj as a float64 NumPy array (a copy only when the dtype or layout requires it), refusing
/// dtypes that are not real numbers.
py::array_t<double, py::array::f_style | py::array::forcecast> real_array(const py::handle& obj,
                                                                          const std::string& name) {
  py::module_ np = py::module_::import("numpy");
  py::array a;
  try {
    a = np.attr("asarray")(obj);
  } catch (py::error_already_set&) {
    type_error(name + ": expected an array of real numbers, got " + std::string(py::str(py::type::of(obj))));
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    type_error(name + ": expected real numbers (a float or integer dtype), got dtype " +
               std::string(py::str(a.dtype())) + " (" + std::string(py::str(py::type::of(obj))) + ")");
  return py::array_t<double, py::array::f_style | py::array::forcecast>::ensure(a);
}

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

Vec to_vec(const py::handle& obj, const std::string& name, Index size) {
  auto a = real_array(obj, name);
  const bool column = a.ndim() == 2 && (a.shape(1) == 1 || a.shape(0) == 1);
  if (a.ndim() != 1 && !column && !(a.ndim() == 0 && size <= 1))
    throw invalid_input(name + ": expected a 1-D array, got shape " + shape_of(a));
  const Index n = static_cast<Index>(a.size());
  if (size >= 0 && n != size)
    throw invalid_input(name + ": expected " + std::to_string(size) + " entries, got shape " + shape_of(a));
  return Eigen::Map<const Vec>(a.data(), n);
}

Mat to_mat(const py::handle& obj, const std::string& name, Index rows, Index cols) {
  if (py::hasattr(obj, "toarray") && py::hasattr(obj, "nnz"))  // scipy.sparse given for a dense argument
    return to_mat(obj.attr("toarray")(), name, rows, cols);
  auto a = real_array(obj, name);
  if (a.ndim() != 2) throw invalid_input(name + ": expected a 2-D array, got shape " + shape_of(a));
  if ((rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols))
    throw invalid_input(name + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : "any") + ", " +
                        (cols >= 0 ? std::to_string(cols) : "any") + "), got " + shape_of(a));
  return Eigen::Map<const Mat>(a.data(), a.shape(0), a.shape(1));  // f_style: column-major like Mat
}

SpMat to_spmat(const py::handle& obj, const std::string& name, Index rows, Index cols) {
  SpMat out;
  if (py::hasattr(obj, "tocsc") && py::hasattr(obj, "nnz")) {
    py::object csc = obj.attr("tocsc")(true);  // a copy: sum_duplicates sorts it in place
    csc.attr("sum_duplicates")();               // Eigen's compressed format: sorted, unique inner indices
    const char kind = py::array(csc.attr("data")).dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
      type_error(name + ": expected a real sparse matrix, got dtype " +
                 std::string(py::str(csc.attr("dtype"))));
    auto shape = csc.attr("shape").cast<std::pair<Index, Index>>();
    auto data = py::array_t<double, py::array::forcecast>::ensure(csc.attr("data"));
    auto indices = py::array_t<int, py::array::forcecast>::ensure(csc.attr("indices"));
    auto indptr = py::array_t<int, py::array::forcecast>::ensure(csc.attr("indptr"));
    out = Eigen::Map<const SpMat>(shape.first, shape.second, static_cast<Index>(data.size()), indptr.data(),
                                  indices.data(), data.data());
    out.makeCompressed();
  } else {
    out = to_mat(obj, name).sparseView(0.0, 0.0);  // exact zeros dropped, nothing else
  }
  if ((rows >= 0 && out.rows() != rows) || (cols >= 0 && out.cols() != cols))
    throw invalid_input(name + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : "any") + ", " +
                        (cols >= 0 ? std::to_string(cols) : "any") + "), got (" + std::to_string(out.rows()) +
                        ", " + std::to_string(out.cols()) + ")");
  return out;
}

py::object from_spmat(const SpMat& A) {
  py::module_ sp = py::module_::import("scipy.sparse");
  SpMat C = A;
  C.makeCompressed();
  const Index nnz = C.nonZeros();
  py::array_t<double> data(nnz);
  py::array_t<int> indices(nnz), indptr(C.cols() + 1);
  std::copy(C.valuePtr(), C.valuePtr() + nnz, data.mutable_data());
  std::copy(C.innerIndexPtr(), C.innerIndexPtr() + nnz, indices.mutable_data());
  std::copy(C.outerIndexPtr(), C.outerIndexPtr() + C.cols() + 1, indptr.mutable_data());
  return sp.attr("csc_matrix")(py::make_tuple(data, indices, indptr), py::make_tuple(C.rows(), C.cols()));
}

void bind_core(py::module_& m) {
  // coevo::invalid_input -> InvalidInput (a ValueError), parse_error -> ParseError (an
  // InvalidInput), backend_unavailable -> BackendUnavailable (a RuntimeError); any other C++
  // exception -> RuntimeError (pybind11's default) with its message.
  static py::exception<coevo::invalid_input> invalid(m, "InvalidInput", PyExc_ValueError);
  static py::exception<coevo::parse_error> parse(m, "ParseError", invalid.ptr());
  static py::exception<coevo::backend_unavailable> backend(m, "BackendUnavailable", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const coevo::parse_error& e) {
      parse(e.what());
    } catch (const coevo::invalid_input& e) {
      invalid(e.what());
    } catch (const coevo::backend_unavailable& e) {
      backend(e.what());
    } catch (const python_callback_error& e) {
      // a Python function called inside C++ raised (common.hpp): that exception, as raised
      if (has_pending_error()) {
        try {
          raise_pending_error();
        } catch (py::error_already_set& err) {
          err.restore();
          return;
        }
      }
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::enum_<Status>(m, "Status", "What an iterative solver found (core/status.hpp).")
      .value("Unsolved", Status::Unsolved)
      .value("Solved", Status::Solved)
      .value("AlmostSolved", Status::AlmostSolved)
      .value("PrimalInfeasible", Status::PrimalInfeasible)
      .value("DualInfeasible", Status::DualInfeasible)
      .value("MaxIterations", Status::MaxIterations)
      .value("TimeLimit", Status::TimeLimit)
      .value("Stalled", Status::Stalled)
      .value("NumericalError", Status::NumericalError)
      .value("Interrupted", Status::Interrupted)
      .def_property_readonly(
          "text", [](Status s) { return std::string(to_string(s)); },
          "The house text of the status ('solved', 'stopped by the callback', ...).")
      .def_property_readonly(
          "usable", [](Status s) { return is_usable(s); },
          "Solved or AlmostSolved: the returned iterate may be used as an answer.");

  m.attr("__version__") = coevo::library_version();
  m.attr("has_cholmod") = coevo::config::has_cholmod;
  m.attr("has_ipopt") = coevo::config::has_ipopt;
  m.def(
      "_to_vec",
      [](const py::object& o, const std::string& name, Index size) { return to_vec(o, name, size); },
      py::arg("obj"), py::arg("name") = "x", py::arg("size") = -1,
      "Conversion used by every argument (tests).");
  m.def(
      "_throw",
      [](const std::string& kind, const std::string& what) {
        // tests/python/test_api.py: each C++ exception type reaches Python as documented
        if (kind == "invalid_input") throw coevo::invalid_input(what);
        if (kind == "parse_error") throw coevo::parse_error(what);
        if (kind == "backend_unavailable") throw coevo::backend_unavailable(what);
        if (kind == "runtime_error") throw std::runtime_error(what);
        if (kind == "logic_error") throw std::logic_error(what);
        throw coevo::invalid_input("_throw: unknown kind '" + kind + "'");
      },
      py::arg("kind"), py::arg("what"), "Throws a C++ exception of the given kind (tests).");
  m.def(
      "_to_spmat", [](const py::object& o, const std::string& name) { return from_spmat(to_spmat(o, name)); },
      py::arg("obj"), py::arg("name") = "A");
}

}  // namespace coevo::python

PYBIND11_MODULE(_coevo, m) {
  namespace cp = coevo::python;
  m.doc() = "coevo's C++ library (the extension behind the `coevo` package; see docs/python.md).";
  cp::bind_core(m);
  auto gne = m.def_submodule("gne", "Generalized Nash equilibrium: quadratic and file games, sets, solvers.");
  cp::bind_games(gne);
  auto dyn = m.def_submodule("dynamics", "Networks, the influencer-market generator and instances.");
  cp::bind_dynamics(dyn);
  auto pr = m.def_submodule("problem", "The general co-evolution problem (coevo-problem/1).");
  cp::bind_problem(pr);
  auto co = m.def_submodule("coevolution", "The co-evolution loop (Algorithm alg:two_layer).");
  cp::bind_coevolution(co);
  auto de = m.def_submodule("designs", "Light-touch designs: exact, reduced, full, Algorithm 2, frontier.");
  cp::bind_designs(de);
  auto sd = m.def_submodule("sdp", "The interior-point SDP solver.");
  cp::bind_sdp(sd);
}
