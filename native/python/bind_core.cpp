// Core family of the `_native` module: the error types, cancellation, the mesh hash.
#include <string>

#include "bindings.h"
#include "docstrings.h"
#include "skelform/core/mesh_hash.h"

namespace skelform::python {

void bind_core(py::module_& m) {
  register_exceptions(m);

  py::class_<CancelToken>(m, "CancelToken", doc::core::kCancelToken)
      .def(py::init<>())
      .def("cancel", &CancelToken::cancel)
      .def("reset", &CancelToken::reset)
      .def("cancelled", &CancelToken::is_cancelled)
      .def_property_readonly("is_cancelled", &CancelToken::is_cancelled)
      .def("__repr__", [](const CancelToken& t) {
        return std::string("CancelToken(cancelled=") + (t.is_cancelled() ? "True" : "False") + ")";
      });

  m.def(
      "mesh_hash",
      [](py::object vertices, py::object triangles) {
        const MeshArrays mesh = convert_mesh(vertices, triangles);
        return mesh_hash_hex(mesh.view());
      },
      py::arg("vertices"), py::arg("triangles"), doc::core::kMeshHash);
}

}  // namespace skelform::python
