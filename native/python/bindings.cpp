// The shared pieces of the binding layer (bindings.h): array converters, the progress bridge,
// the exception types and their translation.
#include "bindings.h"

#include <Python.h>

#include <cmath>
#include <sstream>

#include "docstrings.h"

namespace skelform::python {

namespace {

// Python exception types (created once in PYBIND11_MODULE; the module keeps a reference).
PyObject* g_error = nullptr;            // SkelformError(Exception): base of all below
PyObject* g_invalid_input = nullptr;    // InvalidInputError(SkelformError, ValueError)
PyObject* g_format_error = nullptr;     // FormatError(SkelformError, ValueError)
PyObject* g_resource_limit = nullptr;   // ResourceLimitError(SkelformError, MemoryError)
PyObject* g_cancelled = nullptr;        // CancelledError(SkelformError)

}  // namespace

// ---------------------------------------------------------------------------------------------
// Array checks

[[noreturn]] void invalid(const std::string& message) { throw InvalidInputError(message); }

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

std::string shape_string(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s << (d ? ", " : "") << a.shape(d);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// Anything array-like -> ndarray (lists are fine; their dtype is then checked like any other).
py::array as_ndarray(py::handle obj, const char* name) {
  if (obj.is_none()) invalid(std::string(name) + " is None: pass a numpy array");
  try {
    return py::reinterpret_borrow<py::array>(py::module_::import("numpy").attr("asarray")(obj));
  } catch (py::error_already_set& e) {
    invalid(std::string(name) + " cannot be converted to a numpy array (" + e.what() +
            "): pass a rectangular numpy array");
  }
}

char dtype_kind(const py::array& a) { return a.dtype().kind(); }

// ---------------------------------------------------------------------------------------------
// Input arrays

std::vector<double> convert_vertices(py::handle obj, const char* name) {
  py::array a = as_ndarray(obj, name);
  const char kind = dtype_kind(a);
  if (kind != 'f' || (a.itemsize() != 4 && a.itemsize() != 8))
    invalid(std::string(name) + " must be a float32 or float64 array, got dtype " + dtype_name(a) +
            ": convert with numpy.asarray(" + name + ", dtype=numpy.float64)");
  if (a.ndim() != 2 || a.shape(1) != 3)
    invalid(std::string(name) + " must have shape (N, 3), got " + shape_string(a) +
            (a.ndim() == 1 && a.shape(0) % 3 == 0 ? ": reshape a flat buffer with .reshape(-1, 3)" : ""));
  if (a.shape(0) == 0) invalid(std::string(name) + " is empty: the mesh needs at least 3 vertices");
  // forcecast converts float32 -> float64 and fixes byte order; c_style copies strided views.
  auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!c) throw py::error_already_set();
  const double* p = c.data();
  const std::size_t n = std::size_t(c.size());
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i]))
      invalid(std::string(name) + " row " + std::to_string(i / 3) +
              " has a non-finite coordinate (NaN or Inf): fix or delete that vertex");
  return std::vector<double>(p, p + n);
}

std::vector<int32_t> convert_index_array(py::handle obj, const char* name, int columns, std::size_t num_vertices,
                                         bool allow_empty) {
  py::array a = as_ndarray(obj, name);
  const char kind = dtype_kind(a);
  if (kind != 'i' && kind != 'u')
    invalid(std::string(name) + " must be an integer array, got dtype " + dtype_name(a) +
            ": convert with numpy.asarray(" + name + ", dtype=numpy.int32)");
  if (columns > 0 && (a.ndim() != 2 || a.shape(1) != columns))
    invalid(std::string(name) + " must have shape (M, " + std::to_string(columns) + "), got " + shape_string(a) +
            (columns == 3 ? ": triangulate polygons first (skelform.api.decompose does that for you)" : ""));
  if (columns <= 0 && a.ndim() != 1) invalid(std::string(name) + " must be a 1-D array, got shape " + shape_string(a));
  if (a.size() == 0 && !allow_empty)
    invalid(std::string(name) + " is empty: the mesh needs at least one face");
  // int64 holds every int8..int64 and uint8..uint32 exactly; uint64 values >= 2^63 wrap to
  // negative numbers, which the range check below rejects just the same.
  auto c = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!c) throw py::error_already_set();
  const int64_t* p = c.data();
  const std::size_t n = std::size_t(c.size());
  std::vector<int32_t> out(n);
  const int64_t limit = int64_t(num_vertices);
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] < 0 || p[i] >= limit) {
      std::string where = columns > 0 ? "row " + std::to_string(i / columns) : "entry " + std::to_string(i);
      invalid(std::string(name) + " " + where + " has vertex index " + std::to_string(p[i]) +
              " but there are only " + std::to_string(num_vertices) + " vertices (valid: 0.." +
              std::to_string(limit - 1) + "; indices are 0-based)");
    }
    out[i] = int32_t(p[i]);
  }
  return out;
}

std::vector<int32_t> convert_int_vector(py::handle obj, const char* name, int64_t lo, int64_t hi) {
  py::array a = as_ndarray(obj, name);
  const char kind = dtype_kind(a);
  if (kind != 'i' && kind != 'u')
    invalid(std::string(name) + " must be an integer array, got dtype " + dtype_name(a));
  if (a.ndim() != 1) invalid(std::string(name) + " must be a 1-D array, got shape " + shape_string(a));
  auto c = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!c) throw py::error_already_set();
  const int64_t* p = c.data();
  std::vector<int32_t> out(std::size_t(c.size()));
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (p[i] < lo || p[i] > hi)
      invalid(std::string(name) + " entry " + std::to_string(i) + " is " + std::to_string(p[i]) + ", outside " +
              std::to_string(lo) + ".." + std::to_string(hi));
    out[i] = int32_t(p[i]);
  }
  return out;
}

MeshArrays convert_mesh(py::handle vertices, py::handle triangles) {
  MeshArrays m;
  m.vertices = convert_vertices(vertices, "vertices");
  m.triangles = convert_index_array(triangles, "triangles", 3, m.vertices.size() / 3);
  return m;
}

// ---------------------------------------------------------------------------------------------
// ProgressBridge

ProgressBridge::ProgressBridge(py::object callback, py::object cancel)
    : callback_(std::move(callback)), cancel_object_(std::move(cancel)) {
  if (!callback_.is_none() && !PyCallable_Check(callback_.ptr()))
    invalid("progress must be a callable progress(stage: str, fraction: float) or None");
  if (!cancel_object_.is_none()) {
    if (!py::isinstance<CancelToken>(cancel_object_))
      invalid("cancel must be a skelform CancelToken or None");
    progress_.cancel = &cancel_object_.cast<const CancelToken&>();
  }
  // Always installed, even without a Python callback, so Ctrl-C (KeyboardInterrupt) stops a
  // long run in a plain Python interpreter.
  progress_.callback = [this](const std::string& stage, double fraction) { on_update(stage, fraction); };
}

ProgressBridge::~ProgressBridge() {
  // Destroyed with the GIL held (it lives in the binding's frame).
  python_error_.reset();
}

void ProgressBridge::on_update(const std::string& stage, double fraction) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failed_) throw CancelledError();
    if (!(fraction >= 0.0)) fraction = 0.0;  // also catches NaN
    if (fraction > 1.0) fraction = 1.0;
    const bool new_stage = stage != last_stage_;
    if (!new_stage) {
      if (fraction <= last_fraction_) return;  // never report going backwards within a stage
      if (fraction < 1.0 && fraction - last_fraction_ < 0.01) return;
    }
    last_stage_ = stage;
    last_fraction_ = fraction;
  }
  bool raised = false;
  {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback_.is_none()) callback_(stage, fraction);
    } catch (py::error_already_set& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!python_error_) python_error_ = std::make_unique<py::error_already_set>(std::move(e));
      failed_ = true;
      raised = true;
    }
  }
  // Unwind the native stage as a cancellation; run() re-raises the Python error instead.
  if (raised) throw CancelledError();
}

void ProgressBridge::finish(std::exception_ptr native_error) {
  if (python_error_) {
    py::error_already_set e = std::move(*python_error_);
    python_error_.reset();
    throw e;
  }
  if (native_error) std::rethrow_exception(native_error);
}

// ---------------------------------------------------------------------------------------------
// Exceptions

namespace {

void translate_exception(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const CancelledError& e) {
    PyErr_SetString(g_cancelled, e.what());
  } catch (const InvalidInputError& e) {
    PyErr_SetString(g_invalid_input, e.what());
  } catch (const FormatError& e) {
    PyErr_SetString(g_format_error, e.what());
  } catch (const ResourceLimitError& e) {
    PyErr_SetString(g_resource_limit, e.what());
  } catch (const Error& e) {
    PyErr_SetString(g_error, e.what());
  } catch (const py::builtin_exception& e) {
    e.set_error();  // pybind11's own TypeError/ValueError/... raised in binding code
  } catch (const std::bad_alloc&) {
    PyErr_SetString(PyExc_MemoryError,
                    "skelform ran out of memory: lower the resolution or free memory and try again");
  } catch (const std::exception& e) {
    // py::error_already_set never reaches here (pybind11 restores it before translators run);
    // anything else that is not a skelform::Error is a bug in the core.
    PyErr_SetString(PyExc_RuntimeError,
                    (std::string("skelform internal error (please report it with the input that caused it): ") +
                     e.what())
                        .c_str());
  }
}

PyObject* new_exception(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("skelform._native.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.attr(name) = py::handle(type);  // the module holds a reference; `type` keeps ours forever
  return type;
}

}  // namespace

void register_exceptions(py::module_& m) {
  g_error = new_exception(m, "SkelformError", PyExc_Exception, doc::errors::kSkelformError);
  {
    py::tuple value_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
    g_invalid_input = new_exception(m, "InvalidInputError", value_bases.ptr(), doc::errors::kInvalidInputError);
    g_format_error = new_exception(m, "FormatError", value_bases.ptr(), doc::errors::kFormatError);
    py::tuple memory_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_MemoryError));
    g_resource_limit = new_exception(m, "ResourceLimitError", memory_bases.ptr(), doc::errors::kResourceLimitError);
  }
  g_cancelled = new_exception(m, "CancelledError", g_error, doc::errors::kCancelledError);
  py::register_local_exception_translator(&translate_exception);
}

}  // namespace skelform::python
