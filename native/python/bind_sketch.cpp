// Sketch classes and build_sketch of the `_native` module (Pipeline B, dissertation ch. 5). The
// C++ types are bound once: Frame (sk::PlaneFrame), the option structs (by the options macro),
// MirrorRequest, Element / SegmentFrames / Diagnostic / SketchResult (read straight from the
// C++ result, arrays made on access). Only argument conversion, GIL handling and array packing
// live here; projection into the plane and every check of the strokes and options happen in
// native/src/sketch (build_sketch.cpp).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>  // cross product
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "docstrings.h"
#include "skelform/sketch/build_sketch.h"

namespace skelform::python {

namespace {

namespace sk = skelform::sketch;

// The sketch FitOptions is bound under a name of its own (thumbnail fitting has a FitOptions).
using CurveFitOptions = sk::FitOptions;
using StrokeRefineOptions = sk::StrokeRefineOptions;
using MappingOptions = sk::MappingOptions;
using ElementOptions = sk::ElementOptions;
using SketchOptions = sk::SketchOptions;

sk::StrokeKind stroke_kind(const std::string& name, std::size_t index) {
  for (sk::StrokeKind k : {sk::StrokeKind::Contour, sk::StrokeKind::Skeleton, sk::StrokeKind::Ellipse})
    if (name == sk::to_string(k)) return k;
  throw InvalidInputError("stroke " + std::to_string(index) + " has unknown kind '" + name +
                          "': use 'contour', 'skeleton' or 'ellipse'");
}

sk::Vec3 vec3(py::handle obj, const std::string& what) {
  py::array_t<double> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 3) throw InvalidInputError(what + " must be 3 numbers");
  return sk::Vec3(a.at(0), a.at(1), a.at(2));
}

py::array_t<double> array3(const sk::Vec3& v) { return to_array(std::vector<double>{v.x(), v.y(), v.z()}, {3}); }

py::array_t<double> points3(const std::vector<sk::Vec3>& v) {
  std::vector<double> flat;
  flat.reserve(3 * v.size());
  for (const sk::Vec3& p : v) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  return to_array(std::move(flat), {py::ssize_t(v.size()), 3});
}

py::array_t<double> points2(const sk::Polyline2& c) {
  std::vector<double> flat;
  flat.reserve(2 * c.size());
  for (const sk::Vec2& p : c) flat.insert(flat.end(), {p.x(), p.y()});
  return to_array(std::move(flat), {py::ssize_t(c.size()), 2});
}

sk::PlaneFrame make_frame(py::handle origin, py::handle u, py::handle v, py::handle normal) {
  sk::PlaneFrame f;
  f.origin = vec3(origin, "frame origin");
  f.u = vec3(u, "frame u");
  f.v = vec3(v, "frame v");
  f.normal = normal.is_none() ? sk::Vec3(f.u.cross(f.v)) : vec3(normal, "frame normal");
  return f;
}

sk::PlaneFrame frame_from_matrix(py::handle obj) {
  auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!m || m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) throw InvalidInputError("frame matrix must be 4 x 4");
  auto col = [&](int c) { return sk::Vec3(m.at(0, c), m.at(1, c), m.at(2, c)); };
  sk::PlaneFrame f;
  f.u = col(0);
  f.v = col(1);
  f.normal = col(2);
  f.origin = col(3);
  return f;
}

// Everything the API takes as a frame: None (the plane z = 0), a Frame, a dict with keys origin,
// u, v[, normal], an (origin, u, v[, normal]) sequence or a 4 x 4 matrix.
sk::PlaneFrame to_frame(py::handle obj) {
  if (obj.is_none()) return {};
  if (py::isinstance<sk::PlaneFrame>(obj)) return obj.cast<sk::PlaneFrame>();
  py::object zero = py::make_tuple(0.0, 0.0, 0.0), x = py::make_tuple(1.0, 0.0, 0.0), y = py::make_tuple(0.0, 1.0, 0.0);
  if (py::isinstance<py::dict>(obj)) {
    py::dict d = py::reinterpret_borrow<py::dict>(obj);
    std::string unknown;
    for (auto item : d) {
      const std::string key = py::str(item.first);
      if (key != "origin" && key != "u" && key != "v" && key != "normal")
        unknown += (unknown.empty() ? "" : ", ") + key;
    }
    if (!unknown.empty()) throw InvalidInputError("unknown frame key(s) " + unknown + "; valid: origin, u, v, normal");
    auto get = [&](const char* k, py::object def) { return d.contains(k) ? py::object(d[k]) : def; };
    return make_frame(get("origin", zero), get("u", x), get("v", y), get("normal", py::none()));
  }
  auto a = py::module_::import("numpy").attr("asarray");
  if (py::isinstance<py::sequence>(obj) && !py::isinstance<py::str>(obj)) {
    py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
    if (s.size() == 4) {
      py::object arr;
      try {
        arr = a(obj, py::arg("dtype") = "float64");
      } catch (py::error_already_set&) {
      }
      if (arr && py::cast<py::array>(arr).ndim() == 2 && py::cast<py::array>(arr).shape(1) == 4)
        return frame_from_matrix(arr);
    }
    if (s.size() == 3 || s.size() == 4)
      return make_frame(s[0], s[1], s[2], s.size() == 4 ? py::object(s[3]) : py::none());
  } else if (py::isinstance<py::array>(obj) && py::cast<py::array>(obj).ndim() == 2) {
    return frame_from_matrix(obj);
  }
  throw InvalidInputError("frame must be None, a sketch.Frame, (origin, u, v[, normal]), a dict or a 4 x 4 matrix");
}

// (kind, points) pairs; points (N, 2) plane coordinates or (N, 3) world points, projected into
// the frame's plane by the engine's own projection. An empty point list is an empty stroke (the
// engine drops it with a note). Finiteness is the engine's check (a NaN stays a NaN through the
// projection).
std::vector<sk::SketchStroke> convert_strokes(py::handle obj, const sk::PlaneFrame& frame) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw InvalidInputError("strokes must be a list of (kind, points) pairs");
  std::vector<sk::SketchStroke> out;
  std::size_t index = 0;
  auto asarray = py::module_::import("numpy").attr("asarray");
  for (py::handle item : obj) {
    const std::string where = "stroke " + std::to_string(index);
    if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item) || py::len(item) != 2)
      throw InvalidInputError(where + " must be a (kind, points) pair");
    py::sequence pair = py::reinterpret_borrow<py::sequence>(item);
    if (!py::isinstance<py::str>(pair[0])) throw InvalidInputError(where + ": kind must be a string");
    sk::SketchStroke s;
    s.kind = stroke_kind(pair[0].cast<std::string>(), index);
    py::array a;
    try {
      a = py::reinterpret_borrow<py::array>(asarray(pair[1]));
    } catch (py::error_already_set&) {
      throw InvalidInputError(where + ": points cannot be converted to an array");
    }
    if (a.size() > 0) {
      const char kind = a.dtype().kind();
      if (kind != 'f' && kind != 'i' && kind != 'u')
        throw InvalidInputError(where + ": points must be numbers, got dtype " +
                                py::str(a.dtype()).cast<std::string>());
      if (a.ndim() != 2 || (a.shape(1) != 2 && a.shape(1) != 3))
        throw InvalidInputError(where + ": points must have shape (N, 2) or (N, 3), got " +
                                py::str(a.attr("shape")).cast<std::string>());
      auto c = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
      if (!c) throw py::error_already_set();
      const double* p = c.data();
      const py::ssize_t n = c.shape(0);
      if (c.shape(1) == 2) {
        for (py::ssize_t i = 0; i < n; ++i) s.points.emplace_back(p[2 * i], p[2 * i + 1]);
      } else {
        std::vector<sk::Vec3> world;
        world.reserve(std::size_t(n));
        for (py::ssize_t i = 0; i < n; ++i) world.emplace_back(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
        s.points = sk::project_to_plane(world, frame);
      }
    }
    out.push_back(std::move(s));
    ++index;
  }
  return out;
}

// Element segment frames as arrays (a view made on access).
struct SegmentFramesArrays {
  py::array_t<double> origin, axis, side, length;
};

SegmentFramesArrays segment_frames(const sk::ElementGeometry& g) {
  std::vector<sk::Vec3> origin, axis, side;
  std::vector<double> length;
  for (const auto& f : g.segment_frames) {
    origin.push_back(f.origin);
    axis.push_back(f.axis);
    side.push_back(f.side);
    length.push_back(f.length);
  }
  return {points3(origin), points3(axis), points3(side), to_array(std::move(length))};
}

py::array_t<double> weights(const sk::ElementGeometry& g) {
  const py::ssize_t nv = py::ssize_t(g.vertices.size());
  const py::ssize_t ns = g.num_segments;
  std::vector<double> w = g.weights;
  if (w.size() != std::size_t(nv * ns)) w.assign(std::size_t(nv * ns), ns > 0 ? 1.0 / double(ns) : 0.0);
  return to_array(std::move(w), {nv, ns});
}

std::array<double, 2> pair2(const sk::Vec2& v) { return {v.x(), v.y()}; }

void bind_frame(py::module_& m) {
  auto vec = [](sk::Vec3 sk::PlaneFrame::*member, const char* name) {
    return std::make_pair(
        [member](const sk::PlaneFrame& f) { return array3(f.*member); },
        [member, name](sk::PlaneFrame& f, py::handle v) { f.*member = vec3(v, std::string("frame ") + name); });
  };
  py::class_<sk::PlaneFrame> cls(m, "Frame", doc::sketch::kFrame);
  cls.def(py::init([](py::object origin, py::object u, py::object v, py::object normal) {
            return make_frame(origin, u, v, normal);
          }),
          py::arg("origin") = py::make_tuple(0.0, 0.0, 0.0), py::arg("u") = py::make_tuple(1.0, 0.0, 0.0),
          py::arg("v") = py::make_tuple(0.0, 1.0, 0.0), py::arg("normal") = py::none());
  for (auto [member, name] : {std::pair{&sk::PlaneFrame::origin, "origin"}, std::pair{&sk::PlaneFrame::u, "u"},
                              std::pair{&sk::PlaneFrame::v, "v"}, std::pair{&sk::PlaneFrame::normal, "normal"}}) {
    auto [get, set] = vec(member, name);
    cls.def_property(name, get, set);
  }
  cls.def_static("from_matrix", &frame_from_matrix, py::arg("matrix"), doc::sketch::kFromMatrix)
      .def_static("of", &to_frame, py::arg("frame"), "The Frame of anything build() takes as a frame.")
      .def(
          "to_plane",
          [](const sk::PlaneFrame& f, py::handle points) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
            if (!a || a.size() % 3 != 0) throw InvalidInputError("to_plane takes (N, 3) world points");
            std::vector<sk::Vec3> world;
            for (py::ssize_t i = 0; i < a.size() / 3; ++i)
              world.emplace_back(a.data()[3 * i], a.data()[3 * i + 1], a.data()[3 * i + 2]);
            return points2(sk::project_to_plane(world, f));
          },
          py::arg("points"), doc::sketch::kToPlane)
      .def(
          "to_world",
          [](const sk::PlaneFrame& f, py::handle points) {
            auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
            if (!a || a.ndim() < 1 || (a.shape(a.ndim() - 1) != 2 && a.shape(a.ndim() - 1) != 3))
              throw InvalidInputError("to_world takes (N, 2) or (N, 3) plane coordinates");
            const py::ssize_t d = a.shape(a.ndim() - 1);
            std::vector<sk::Vec3> out;
            for (py::ssize_t i = 0; i < a.size() / d; ++i) {
              const double* p = a.data() + d * i;
              out.push_back(sk::plane_to_world(sk::Vec3(p[0], p[1], d == 3 ? p[2] : 0.0), f));
            }
            return points3(out);
          },
          py::arg("points"), doc::sketch::kToWorld)
      .def("__repr__", [](const sk::PlaneFrame& f) {
        auto s = [](const sk::Vec3& v) {
          return "(" + py::repr(py::float_(v.x())).cast<std::string>() + ", " +
                 py::repr(py::float_(v.y())).cast<std::string>() + ", " +
                 py::repr(py::float_(v.z())).cast<std::string>() + ")";
        };
        return "Frame(origin=" + s(f.origin) + ", u=" + s(f.u) + ", v=" + s(f.v) + ", normal=" + s(f.normal) + ")";
      });
}

void bind_options(py::module_& m) {
  py::enum_<sk::FitMethod>(m, "FitMethod",
                           "Contour fits (§5.2, Figs. 5.3-5.5); names as in skelform.sketch.FIT_METHODS.")
      .value("feature", sk::FitMethod::FeaturePreserving)
      .value("bezier", sk::FitMethod::QuadraticBezier)
      .value("cubic", sk::FitMethod::NaturalCubic)
      .value("line", sk::FitMethod::Line)
      .value("none", sk::FitMethod::None);
  SKELFORM_BIND_OPTIONS(m, StrokeRefineOptions, stroke_refine_options, unit, min_spacing, max_gap, tolerance,
                        relative_tolerance, trim_ends, rearrange, cut_knots, knot_ratio);
  SKELFORM_BIND_OPTIONS(m, CurveFitOptions, curve_fit_options, method, spacing, key_angle_degrees, max_deviation);
  SKELFORM_BIND_OPTIONS(m, MappingOptions, mapping_options, unit, containment, skeleton_containment, min_size);
  SKELFORM_BIND_OPTIONS(m, ElementOptions, element_options, unit, n_seg, prism_thickness, prism_centered,
                        correct_skeleton, extend_ends, ellipsoid_stacks, tube_ring_spacing);
  py::class_<sk::MirrorRequest>(m, "MirrorRequest", doc::mirror_request::kClass)
      .def(py::init([](int stroke, std::array<double, 2> point, std::array<double, 2> direction) {
             sk::MirrorRequest r;
             r.stroke = stroke;
             r.axis_point = sk::Vec2(point[0], point[1]);
             r.axis_direction = sk::Vec2(direction[0], direction[1]);
             return r;
           }),
           py::arg("stroke"), py::arg("axis_point") = std::array<double, 2>{0, 0},
           py::arg("axis_direction") = std::array<double, 2>{0, 1})
      .def_readwrite("stroke", &sk::MirrorRequest::stroke, doc::mirror_request::stroke)
      .def_property(
          "axis_point", [](const sk::MirrorRequest& r) { return pair2(r.axis_point); },
          [](sk::MirrorRequest& r, std::array<double, 2> p) { r.axis_point = sk::Vec2(p[0], p[1]); },
          doc::mirror_request::axis_point)
      .def_property(
          "axis_direction", [](const sk::MirrorRequest& r) { return pair2(r.axis_direction); },
          [](sk::MirrorRequest& r, std::array<double, 2> p) { r.axis_direction = sk::Vec2(p[0], p[1]); },
          doc::mirror_request::axis_direction)
      .def("__eq__",
           [](const sk::MirrorRequest& a, const sk::MirrorRequest& b) {
             return a.stroke == b.stroke && a.axis_point == b.axis_point && a.axis_direction == b.axis_direction;
           })
      .def("__repr__", [](const sk::MirrorRequest& r) {
        return "MirrorRequest(" + std::to_string(r.stroke) + ", " +
               py::repr(py::cast(pair2(r.axis_point))).cast<std::string>() + ", " +
               py::repr(py::cast(pair2(r.axis_direction))).cast<std::string>() + ")";
      });
  SKELFORM_BIND_OPTIONS(m, SketchOptions, sketch_options, refine, fit, mapping, element, stray_length, part_tree,
                        mirrors);
}

void bind_result(py::module_& m) {
  py::class_<SegmentFramesArrays>(m, "SegmentFrames", doc::sketch::kSegmentFrames)
      .def_readonly("origin", &SegmentFramesArrays::origin)
      .def_readonly("axis", &SegmentFramesArrays::axis)
      .def_readonly("side", &SegmentFramesArrays::side)
      .def_readonly("length", &SegmentFramesArrays::length)
      .def("__len__", [](const SegmentFramesArrays& f) { return f.length.size(); })
      .def("__repr__",
           [](const SegmentFramesArrays& f) { return "SegmentFrames(" + std::to_string(f.length.size()) + ")"; });
  using E = sk::SketchElement;
  py::class_<E>(m, "Element", doc::sketch::kElement)
      .def_property_readonly("kind", [](const E& e) { return std::string(sk::to_string(e.geometry.kind)); })
      .def_property_readonly("vertices", [](const E& e) { return points3(e.geometry.vertices); })
      .def_property_readonly("faces",
                             [](const E& e) {
                               std::vector<int32_t> f;
                               f.reserve(3 * e.geometry.faces.size());
                               for (const auto& t : e.geometry.faces) f.insert(f.end(), t.begin(), t.end());
                               return to_array(std::move(f), {py::ssize_t(e.geometry.faces.size()), 3});
                             })
      .def_property_readonly("skeleton", [](const E& e) { return points3(e.geometry.skeleton); })
      .def_property_readonly("segment_frames", [](const E& e) { return segment_frames(e.geometry); })
      .def_property_readonly("weights", [](const E& e) { return weights(e.geometry); })
      .def_property_readonly("root", [](const E& e) { return array3(e.geometry.root); })
      .def_property_readonly("curves",
                             [](const E& e) {
                               py::list l;
                               for (const auto& c : e.geometry.curves) l.append(points2(c));
                               return l;
                             })
      .def_property_readonly("strokes", [](const E& e) { return py::tuple(py::cast(e.strokes)); })
      .def_readonly("parent", &E::parent)
      .def_readonly("mirror_of", &E::mirror_of)
      .def("__repr__", [](const E& e) {
        return "Element(" + std::string(sk::to_string(e.geometry.kind)) +
               ", strokes=" + py::repr(py::tuple(py::cast(e.strokes))).cast<std::string>() +
               ", vertices=" + std::to_string(e.geometry.vertices.size()) +
               ", faces=" + std::to_string(e.geometry.faces.size()) + ", parent=" + std::to_string(e.parent) +
               (e.mirror_of >= 0 ? ", mirror_of=" + std::to_string(e.mirror_of) : std::string()) + ")";
      });
  py::class_<sk::SketchDiagnostic>(m, "Diagnostic", doc::sketch::kDiagnostic)
      .def_readonly("stroke", &sk::SketchDiagnostic::stroke)
      .def_readonly("message", &sk::SketchDiagnostic::message)
      .def("__str__",
           [](const sk::SketchDiagnostic& d) { return "stroke " + std::to_string(d.stroke) + ": " + d.message; })
      .def("__repr__", [](const sk::SketchDiagnostic& d) {
        return "Diagnostic(stroke=" + std::to_string(d.stroke) + ", " +
               py::repr(py::str(d.message)).cast<std::string>() + ")";
      });
  py::class_<sk::SketchResult>(m, "SketchResult", doc::sketch::kResult)
      .def_property_readonly("elements",
                             [](py::object self) {  // references into the result, kept alive by it
                               py::list l;
                               for (auto& e : self.cast<sk::SketchResult&>().elements)
                                 l.append(py::cast(&e, py::return_value_policy::reference_internal, self));
                               return l;
                             })
      .def_property_readonly("diagnostics",
                             [](py::object self) {
                               py::list l;
                               for (auto& d : self.cast<sk::SketchResult&>().diagnostics)
                                 l.append(py::cast(&d, py::return_value_policy::reference_internal, self));
                               return l;
                             })
      .def_readonly("unit", &sk::SketchResult::unit)
      .def_readonly("frame", &sk::SketchResult::frame)
      .def("__repr__", [](const sk::SketchResult& r) {
        return "SketchResult(elements=" + std::to_string(r.elements.size()) +
               ", diagnostics=" + std::to_string(r.diagnostics.size()) +
               ", unit=" + py::repr(py::float_(r.unit)).cast<std::string>() + ")";
      });
}

}  // namespace

void bind_sketch(py::module_& m) {
  bind_frame(m);
  bind_options(m);
  bind_result(m);
  m.def(
      "build_sketch",
      [](py::object strokes, py::object frame_arg, py::object options, py::object progress, py::object cancel) {
        const sk::PlaneFrame frame = to_frame(frame_arg);
        sk::validate_frame(frame);  // before projecting 3D points with it
        const std::vector<sk::SketchStroke> input = convert_strokes(strokes, frame);
        const sk::SketchOptions o = options.is_none() ? sk::SketchOptions{} : options.cast<sk::SketchOptions>();
        ProgressBridge bridge(progress, cancel);
        return bridge.run([&](const Progress& p) { return sk::build_sketch(input, frame, o, p); });
      },
      py::arg("strokes"), py::arg("frame") = py::none(), py::arg("options") = py::none(), py::kw_only(),
      py::arg("progress") = py::none(), py::arg("cancel") = py::none(), doc::sketch::kBuild);
}

}  // namespace skelform::python
