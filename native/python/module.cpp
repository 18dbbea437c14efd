// The `_native` extension module: numpy arrays in, numpy arrays out. This file only declares
// the module and binds one family after the other (bind_<family>.cpp); the shared converters,
// progress bridge and exception translation are bindings.h/.cpp, every docstring docstrings.h.
#include "bindings.h"
#include "docstrings.h"

PYBIND11_MODULE(_native, m) {
  using namespace skelform::python;
  m.doc() = doc::module::kModule;
  bind_core(m);  // first: the error types every other family raises
  bind_voxel(m);
  bind_skeleton(m);
  bind_parts(m);
  bind_io(m);
  bind_thumbnail(m);  // after parts: its functions take a DecomposeResult
  bind_sketch(m);  // Pipeline B: sketch to elements
  m.attr("__version__") = "0.1.0";
}
