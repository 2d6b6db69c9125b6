// Shared helpers of the coevo Python extension: argument conversion with house-style messages,
// and the guard that lets a C++ callback (run with the GIL released) call Python, check for
// Ctrl-C, and hand a Python exception back to the caller once the C++ call has returned.
#pragma once
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "coevo/core/errors.hpp"
#include "coevo/core/status.hpp"
#include "coevo/core/types.hpp"

namespace coevo::python {

namespace py = pybind11;

void bind_core(py::module_& m);
void bind_games(py::module_& m);
void bind_dynamics(py::module_& m);
void bind_problem(py::module_& m);
void bind_coevolution(py::module_& m);
void bind_designs(py::module_& m);
void bind_sdp(py::module_& m);

// ---- conversions: NumPy / SciPy / sequences -> Eigen, with a TypeError for a wrong dtype and a
// ValueError (coevo::invalid_input) for a wrong shape, each naming the argument.

/// A real vector (float or integer dtype, 1-D; a (n, 1) or (1, n) array is accepted as well).
/// size >= 0 requires that length.
Vec to_vec(const py::handle& obj, const std::string& name, Index size = -1);
/// A real dense matrix (2-D); rows / cols >= 0 require them.
Mat to_mat(const py::handle& obj, const std::string& name, Index rows = -1, Index cols = -1);
/// A scipy.sparse matrix (any format) or a dense 2-D array -> column-major sparse (a copy).
SpMat to_spmat(const py::handle& obj, const std::string& name, Index rows = -1, Index cols = -1);
/// SpMat -> scipy.sparse.csc_matrix (a copy: SciPy owns its arrays).
py::object from_spmat(const SpMat& A);

/// Raises TypeError with the message (the house text for a wrong type or dtype).
[[noreturn]] void type_error(const std::string& what);
/// Raises FileNotFoundError unless `path` names an existing file.
void require_file(const std::string& path, const std::string& name);

// ---- callbacks across the GIL

/// A Python callable held by C++ code that may copy and destroy it with the GIL released (the
/// last owner takes the GIL to drop the reference). Call it with the GIL taken.
inline std::shared_ptr<py::object> hold(const py::object& f) {
  return {new py::object(f), [](py::object* p) {
            py::gil_scoped_acquire gil;
            delete p;
          }};
}

/// Python errors raised inside a Python function that C++ calls where an exception cannot be
/// relied on to pass (the constraint functions of a ConvexSet run inside Ipopt, which catches
/// foreign exceptions): the wrapper stores the error here (GIL held) and throws
/// python_callback_error; CallbackGuard stops its C++ loop while an error is pending and
/// rethrow() raises it, as does the translator of python_callback_error (module.cpp).
struct python_callback_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
namespace detail {
inline std::optional<py::error_already_set>& pending_error_slot() {
  // leaked on purpose: destroying a Python exception at exit needs the GIL
  static auto* slot = new std::optional<py::error_already_set>();
  return *slot;
}
}  // namespace detail
/// GIL held. The first error wins (later ones are consequences of it).
inline void set_pending_error(py::error_already_set&& e) {
  auto& slot = detail::pending_error_slot();
  if (!slot) slot.emplace(std::move(e));
}
/// GIL held: the Python error currently set (PyErr_Occurred) is fetched into the slot; a C++
/// exception becomes ValueError (invalid_input) or RuntimeError with its message.
inline void set_pending_error_from(const std::exception& e) {
  PyErr_SetString(dynamic_cast<const invalid_input*>(&e) ? PyExc_ValueError : PyExc_RuntimeError, e.what());
  set_pending_error(py::error_already_set());
}
/// GIL held.
[[nodiscard]] inline bool has_pending_error() { return detail::pending_error_slot().has_value(); }
/// GIL held: raises the pending error (and clears it), if any.
inline void raise_pending_error() {
  auto& slot = detail::pending_error_slot();
  if (slot) {
    py::error_already_set e = std::move(*slot);
    slot.reset();
    throw e;
  }
}

/// One C++ call that runs with the GIL released and calls back into Python. wrap(fn) makes a
/// std::function-compatible callable that, per call: takes the GIL, checks for a pending signal
/// (Ctrl-C: PyErr_CheckSignals), calls `fn` if given (a Python callable; None / True continue,
/// False stops) and returns false — stopping the C++ loop with Status::Interrupted — on a signal,
/// on False, or when `fn` raised. After the C++ call, rethrow() (with the GIL held) raises the
/// stored exception (KeyboardInterrupt for Ctrl-C).
class CallbackGuard {
 public:
  explicit CallbackGuard(py::object fn = py::none()) : m_fn(std::move(fn)) {}
  /// Called with the GIL released; `convert` turns the C++ argument into a Python object.
  template <typename Arg, typename Convert>
  bool call(const Arg& arg, Convert&& convert) {
    py::gil_scoped_acquire gil;
    if (m_error || has_pending_error()) return false;
    if (PyErr_CheckSignals() != 0) {
      m_error.emplace();  // fetches KeyboardInterrupt (or what the signal handler raised)
      return false;
    }
    if (m_fn.is_none()) return true;
    try {
      py::object r = m_fn(convert(arg));
      return r.is_none() || py::bool_(r);
    } catch (py::error_already_set& e) {
      m_error.emplace(std::move(e));
      return false;
    }
  }
  /// Raises the stored exception, if any, else a pending one (GIL held).
  void rethrow() {
    if (m_error) {
      py::error_already_set e = std::move(*m_error);
      m_error.reset();
      throw e;
    }
    raise_pending_error();
  }
  [[nodiscard]] bool has_python_function() const { return !m_fn.is_none(); }

 private:
  py::object m_fn;
  std::optional<py::error_already_set> m_error;
};

/// Keyword construction for a settings struct: T(eps=1e-10, max_iter=50). Every keyword must
/// name an attribute (TypeError otherwise, listing the name).
template <typename T>
void kw_init(py::class_<T>& c) {
  c.def(py::init([](const py::kwargs& kw) {
          py::object self = py::cast(T{});
          for (const auto& item : kw) {
            const std::string key = py::str(item.first);
            if (!py::hasattr(self, key.c_str()))
              type_error(std::string(py::str(py::type::of(self).attr("__qualname__"))) +
                         "() got an unexpected keyword argument '" + key + "'");
            py::setattr(self, key.c_str(), item.second);
          }
          return self.cast<T>();
        }),
        "Keyword arguments set the fields of the same names; the rest keep their defaults.");
  c.def("__repr__", [](const py::object& self) {
    std::string out = std::string(py::str(py::type::of(self).attr("__qualname__"))) + "(";
    bool first = true;
    for (const auto& name : py::module_::import("builtins").attr("dir")(self)) {
      const std::string k = py::str(name);
      if (k.empty() || k[0] == '_') continue;
      py::object v = self.attr(name);
      if (PyCallable_Check(v.ptr())) continue;
      out += (first ? "" : ", ") + k + "=" + std::string(py::repr(v));
      first = false;
    }
    return out + ")";
  });
}

/// A Python status value for coevo::Status.
inline std::string status_name(Status s) { return std::string(to_string(s)); }

}  // namespace coevo::python
