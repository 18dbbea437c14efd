// Thumbnail functions of the `_native` module (pipeline stages 7-9): measure parts into a shape
// descriptor, fit d-cylinders under a budget, d-cylinder mesh arrays, descriptor JSON. Only
// argument conversion, GIL handling and array packing live here; the algorithms are in
// native/src (measure_parts, fit_thumbnail, dcylinder, descriptor_io).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "docstrings.h"
#include "skelform/io/descriptor_io.h"
#include "skelform/thumbnail/dcylinder.h"
#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/thumbnail/measure_parts.h"
#include "skelform/thumbnail/thumbnail_binary.h"

namespace skelform::python {

namespace {

py::array_t<double> frame_rotation(const PartFrame& f) {
  std::vector<double> r;
  for (const auto& row : f.rotation) r.insert(r.end(), row.begin(), row.end());
  return to_array(std::move(r), {3, 3});
}

py::array_t<double> frame_origin(const PartFrame& f) {
  return to_array(std::vector<double>(f.origin.begin(), f.origin.end()), {3});
}

// The keys every part dict starts with: id, color, origin, rotation.
py::dict part_dict(int id, const std::array<int, 3>& color, const PartFrame& frame) {
  py::dict d;
  d["id"] = id;
  d["color"] = py::make_tuple(color[0], color[1], color[2]);
  d["origin"] = frame_origin(frame);
  d["rotation"] = frame_rotation(frame);
  return d;
}

py::dict shape_part_dict(const PartShape& p) {
  py::dict d = part_dict(p.id, p.color, p.frame);
  d["x_min"] = p.x_min;
  d["x_max"] = p.x_max;
  d["area"] = p.area;
  d["samples"] = p.samples;
  std::vector<double> sk;
  for (const auto& q : p.skeleton) sk.insert(sk.end(), q.begin(), q.end());
  d["skeleton"] = to_array(std::move(sk), {py::ssize_t(p.skeleton.size()), 3});
  const py::ssize_t n = py::ssize_t(p.slices.size());
  const py::ssize_t k = n ? py::ssize_t(p.slices[0].profile.size()) : 0;
  std::vector<double> x, center, rw, rh, profile;
  std::vector<int32_t> count;
  for (const auto& s : p.slices) {
    x.push_back(s.x);
    center.insert(center.end(), {s.cy, s.cz});
    rw.push_back(s.rw);
    rh.push_back(s.rh);
    count.push_back(s.samples);
    for (py::ssize_t i = 0; i < k; ++i)
      profile.push_back(i < py::ssize_t(s.profile.size()) ? s.profile[std::size_t(i)] : 0.0);
  }
  if (!p.members.empty()) d["members"] = p.members;
  d["slice_x"] = to_array(std::move(x), {n});
  d["slice_center"] = to_array(std::move(center), {n, 2});
  d["slice_rw"] = to_array(std::move(rw), {n});
  d["slice_rh"] = to_array(std::move(rh), {n});
  d["slice_samples"] = to_array(std::move(count), {n});
  d["slice_profile"] = to_array(std::move(profile), {n, k});
  return d;
}

py::dict thumb_part_dict(const ThumbnailPart& p) {
  py::dict d = part_dict(p.id, p.color, p.frame);
  std::vector<double> rings;
  for (const Ring& r : p.rings) rings.insert(rings.end(), {r.x, r.cy, r.cz, r.ry, r.rz});
  d["rings"] = to_array(std::move(rings), {py::ssize_t(p.rings.size()), 5});
  d["caps"] = py::make_tuple(p.caps[0], p.caps[1]);  // dome depths at the first / last ring (0 = flat)
  return d;
}

py::dict options_dict(const MeasureOptions& o) {
  py::dict d;
  d["slice_spacing"] = o.slice_spacing;
  d["sample_density"] = o.sample_density;
  d["min_samples_per_part"] = o.min_samples_per_part;
  d["max_samples"] = o.max_samples;
  d["profile_sectors"] = o.profile_sectors;
  d["seed"] = o.seed;
  return d;
}

MeasureOptions make_measure_options(double slice_spacing, double sample_density, int min_samples_per_part,
                                    int64_t max_samples, int profile_sectors, uint64_t seed) {
  MeasureOptions o;
  o.slice_spacing = slice_spacing;
  o.sample_density = sample_density;
  o.min_samples_per_part = min_samples_per_part;
  o.max_samples = max_samples;
  o.profile_sectors = profile_sectors;
  o.seed = seed;
  return o;
}

// part_skeletons: None, or a sequence indexed by part id of (K, 3) world polylines (or None).
std::vector<std::vector<std::array<double, 3>>> convert_skeletons(py::handle obj) {
  std::vector<std::vector<std::array<double, 3>>> out;
  if (obj.is_none()) return out;
  if (!py::isinstance<py::sequence>(obj))
    throw InvalidInputError("part_skeletons must be a list (indexed by part id) of (K, 3) arrays or None");
  for (py::handle item : obj) {
    out.emplace_back();
    if (item.is_none()) continue;
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(item);
    if (!a || (a.size() > 0 && (a.ndim() != 2 || a.shape(1) != 3)))
      throw InvalidInputError("part_skeletons[" + std::to_string(out.size() - 1) + "] must be a (K, 3) float array");
    for (py::ssize_t i = 0; a.size() > 0 && i < a.shape(0); ++i) {
      const std::array<double, 3> p{a.at(i, 0), a.at(i, 1), a.at(i, 2)};
      for (double c : p)
        if (!std::isfinite(c)) throw InvalidInputError("part_skeletons holds a non-finite coordinate");
      out.back().push_back(p);
    }
  }
  return out;
}

py::dict mesh_dict(DCylinderMesh&& m) {
  py::dict d;
  const py::ssize_t nv = py::ssize_t(m.num_vertices()), nt = py::ssize_t(m.num_triangles()),
                    nq = py::ssize_t(m.num_quads());
  d["vertices"] = to_array(std::move(m.vertices), {nv, 3});
  d["triangles"] = to_array(std::move(m.triangles), {nt, 3});
  d["triangle_part"] = to_array(std::move(m.triangle_part), {nt});
  d["triangle_dcylinder"] = to_array(std::move(m.triangle_dcylinder), {nt});
  d["quads"] = to_array(std::move(m.quads), {nq, 4});
  d["quad_part"] = to_array(std::move(m.quad_part), {nq});
  d["quad_dcylinder"] = to_array(std::move(m.quad_dcylinder), {nq});
  d["vertex_colors"] = to_array(std::move(m.vertex_colors), {nv, 3});
  d["vertex_part"] = to_array(std::move(m.vertex_part), {nv});
  return d;
}

// [to_dict(item) for item in items], as a Python list.
template <class Items, class ToDict>
py::list dict_list(const Items& items, ToDict to_dict) {
  py::list l;
  for (const auto& item : items) l.append(to_dict(item));
  return l;
}

std::string shape_repr(const ShapeDescriptor& s) {
  return "ShapeDescriptor(parts=" + std::to_string(s.parts.size()) +
         ", voxel_size=" + std::to_string(s.voxel_size) + ", mesh_hash='" + s.mesh_hash + "')";
}

std::string thumbnail_repr(const Thumbnail& t) {
  return "Thumbnail(budget=" + std::to_string(t.budget) + ", parts=" + std::to_string(t.parts.size()) +
         ", dcylinders=" + std::to_string(t.num_dcylinders()) +
         ", dropped=" + std::to_string(t.dropped_parts.size()) + ")";
}

// to_json / from_json / __eq__ (equal when the JSON texts are) and __repr__ of a class with a JSON
// writer and reader; returns the class for further chaining.
template <class T>
py::class_<T>& def_json(py::class_<T>& cls, std::string (*write)(const T&), T (*read)(const std::string&),
                        const char* to_json_doc, const char* from_json_doc, std::string (*repr)(const T&)) {
  return cls.def("to_json", [write](const T& v) { return write(v); }, to_json_doc)
      .def_static("from_json", [read](const std::string& text) { return read(text); }, py::arg("text"), from_json_doc)
      .def("__eq__", [write](const T& a, const T& b) { return write(a) == write(b); })
      .def("__repr__", repr);
}

}  // namespace

void bind_thumbnail(py::module_& m) {
  const MeasureOptions md;
  const ThumbnailFitOptions fd;
  py::enum_<RingRadii>(m, "RingRadii", doc::thumbnail::kRingRadii)
      .value("least_squares", RingRadii::LeastSquares)
      .value("measured", RingRadii::Measured);
  // The functions below take these fields as keyword arguments, with these structs' defaults.
  SKELFORM_BIND_OPTIONS(m, MeasureOptions, measure_options, slice_spacing, sample_density, min_samples_per_part,
                        max_samples, profile_sectors, seed);
  SKELFORM_BIND_OPTIONS(m, ThumbnailFitOptions, thumbnail_fit_options, budget, weights, tolerance, ring_radii,
                        merge_into_parents, pull_flat_ends, continue_joint_ends, close_joint_gaps,
                        join_touching_parts);

  py::class_<ShapeDescriptor> shape_class(m, "ShapeDescriptor", doc::thumbnail::kShapeDescriptor);
  shape_class.def_readonly("voxel_size", &ShapeDescriptor::voxel_size)
      .def_readonly("quantum", &ShapeDescriptor::quantum)
      .def_readonly("mesh_hash", &ShapeDescriptor::mesh_hash)
      .def_property_readonly("options", [](const ShapeDescriptor& s) { return options_dict(s.options); })
      .def_property_readonly("num_parts", [](const ShapeDescriptor& s) { return s.parts.size(); })
      .def_property_readonly("part_ids",
                             [](const ShapeDescriptor& s) {
                               std::vector<int> ids;
                               for (const auto& p : s.parts) ids.push_back(p.id);
                               return ids;
                             })
      .def_property_readonly("limbs",
                             [](const ShapeDescriptor& s) { return dict_list(s.limbs, shape_part_dict); },
                             doc::thumbnail::kShapeDescriptorLimbs)
      .def_property_readonly("parts",
                             [](const ShapeDescriptor& s) { return dict_list(s.parts, shape_part_dict); },
                             doc::thumbnail::kShapeDescriptorParts);
  def_json(shape_class, &write_shape_json, &read_shape_json, doc::thumbnail::kShapeDescriptorToJson,
           doc::thumbnail::kShapeDescriptorFromJson, &shape_repr);

  py::class_<Thumbnail> thumbnail_class(m, "Thumbnail", doc::thumbnail::kThumbnail);
  thumbnail_class.def_readonly("budget", &Thumbnail::budget)
      .def_readonly("dropped_parts", &Thumbnail::dropped_parts)
      .def_property_readonly("num_dcylinders", &Thumbnail::num_dcylinders)
      .def_property_readonly("parts",
                             [](const Thumbnail& t) { return dict_list(t.parts, thumb_part_dict); },
                             doc::thumbnail::kThumbnailParts);
  def_json(thumbnail_class, &write_thumbnail_json, &read_thumbnail_json, doc::thumbnail::kThumbnailToJson,
           doc::thumbnail::kThumbnailFromJson, &thumbnail_repr);

  py::class_<FitResult>(m, "FitResult", doc::thumbnail::kFitResult)
      .def_readonly("thumbnail", &FitResult::thumbnail)
      .def_readonly("total_error", &FitResult::total_error)
      .def_readonly("max_error", &FitResult::max_error)
      .def_readonly("splits", &FitResult::splits)
      .def_property_readonly("merged_parts",
                             [](const FitResult& r) {
                               std::vector<std::pair<int, int>> v;
                               for (const auto& m : r.merged_parts) v.push_back({m[0], m[1]});
                               return v;
                             },
                             doc::thumbnail::kFitResultMergedParts)
      .def_property_readonly("slice_errors",
                             [](const FitResult& r) {
                               py::list l;
                               for (const auto& part : r.slice_errors) {
                                 std::vector<double> v;
                                 for (const SliceDistortion& e : part)
                                   v.insert(v.end(), {e.psi1, e.psi2, e.psi3, e.error});
                                 l.append(to_array(std::move(v), {py::ssize_t(part.size()), 4}));
                               }
                               return l;
                             },
                             doc::thumbnail::kFitResultSliceErrors);

  m.def(
      "measure_parts",
      [](py::object vertices, py::object triangles, py::object triangle_labels, double voxel_size,
         py::object part_skeletons, int base_part, double slice_spacing, double sample_density,
         int min_samples_per_part, int64_t max_samples, int profile_sectors, uint64_t seed, py::object progress,
         py::object cancel) {
        auto mesh = std::make_shared<MeshArrays>(convert_mesh(vertices, triangles));
        std::vector<int32_t> labels = convert_int_vector(triangle_labels, "triangle_labels", -1, INT32_MAX);
        auto skeletons = convert_skeletons(part_skeletons);
        const MeasureOptions o = make_measure_options(slice_spacing, sample_density, min_samples_per_part, max_samples,
                                                      profile_sectors, seed);
        ProgressBridge bridge(progress, cancel);
        return bridge.run([&](const Progress& p) {
          return measure_parts(mesh->view(), labels, voxel_size, skeletons, base_part, o, p);
        });
      },
      py::arg("vertices"), py::arg("triangles"), py::arg("triangle_labels"), py::arg("voxel_size"),
      py::arg("part_skeletons") = py::none(), py::arg("base_part") = -1, py::kw_only(),
      py::arg("slice_spacing") = md.slice_spacing, py::arg("sample_density") = md.sample_density,
      py::arg("min_samples_per_part") = md.min_samples_per_part, py::arg("max_samples") = md.max_samples,
      py::arg("profile_sectors") = md.profile_sectors, py::arg("seed") = md.seed, py::arg("progress") = py::none(),
      py::arg("cancel") = py::none(), doc::thumbnail::kMeasureParts);

  m.def(
      "measure_decomposition",
      [](const PyDecomposeResult& r, double slice_spacing, double sample_density, int min_samples_per_part,
         int64_t max_samples, int profile_sectors, uint64_t seed, py::object progress, py::object cancel) {
        const MeasureOptions o = make_measure_options(slice_spacing, sample_density, min_samples_per_part, max_samples,
                                                      profile_sectors, seed);
        std::shared_ptr<const MeshArrays> mesh = r.mesh;
        std::shared_ptr<const DecomposeResult> native = r.native;
        if (!mesh || !native) throw InvalidInputError("empty DecomposeResult");
        ProgressBridge bridge(progress, cancel);
        return bridge.run([&](const Progress& p) { return measure_parts(mesh->view(), *native, o, p); });
      },
      py::arg("result"), py::kw_only(), py::arg("slice_spacing") = md.slice_spacing,
      py::arg("sample_density") = md.sample_density, py::arg("min_samples_per_part") = md.min_samples_per_part,
      py::arg("max_samples") = md.max_samples, py::arg("profile_sectors") = md.profile_sectors,
      py::arg("seed") = md.seed, py::arg("progress") = py::none(), py::arg("cancel") = py::none(),
      doc::thumbnail::kMeasureDecomposition);

  m.def(
      "fit_thumbnail",
      [](const ShapeDescriptor& shape, int budget, std::array<double, 3> weights, double tolerance,
         const std::string& ring_radii, bool merge_into_parents, bool pull_flat_ends,
         bool continue_joint_ends, bool close_joint_gaps, bool join_touching_parts) {
        ThumbnailFitOptions o;
        o.budget = budget;
        o.weights = weights;
        o.tolerance = tolerance;
        o.merge_into_parents = merge_into_parents;
        o.pull_flat_ends = pull_flat_ends;
        o.continue_joint_ends = continue_joint_ends;
        o.close_joint_gaps = close_joint_gaps;
        o.join_touching_parts = join_touching_parts;
        if (ring_radii == "least_squares") {
          o.ring_radii = RingRadii::LeastSquares;
        } else if (ring_radii == "measured") {
          o.ring_radii = RingRadii::Measured;
        } else {
          throw InvalidInputError("ring_radii must be 'least_squares' (default) or 'measured', got '" + ring_radii +
                                  "'");
        }
        py::gil_scoped_release release;
        return fit_thumbnail(shape, o);
      },
      py::arg("shape"), py::arg("budget"), py::arg("weights") = fd.weights, py::arg("tolerance") = fd.tolerance,
      py::arg("ring_radii") = std::string("least_squares"), py::kw_only(),
      py::arg("merge_into_parents") = fd.merge_into_parents, py::arg("pull_flat_ends") = fd.pull_flat_ends,
      py::arg("continue_joint_ends") = fd.continue_joint_ends, py::arg("close_joint_gaps") = fd.close_joint_gaps,
      py::arg("join_touching_parts") = fd.join_touching_parts, doc::thumbnail::kFitThumbnail);

  m.def(
      "thumbnail_mesh",
      [](const Thumbnail& t, int n_seg, bool quads, bool merge_part_rings) {
        DCylinderMeshOptions o;
        o.n_seg = n_seg;
        o.quads = quads;
        o.merge_part_rings = merge_part_rings;
        DCylinderMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = thumbnail_mesh(t, o);
        }
        return mesh_dict(std::move(mesh));
      },
      py::arg("thumbnail"), py::kw_only(), py::arg("n_seg") = DCylinderMeshOptions{}.n_seg, py::arg("quads") = false,
      py::arg("merge_part_rings") = true,
      doc::thumbnail::kThumbnailMesh);

  m.def(
      "dcylinder_mesh",
      [](py::object origin, py::object rotation, std::array<double, 5> lower, std::array<double, 5> upper,
         std::array<int, 3> color, int n_seg, bool quads) {
        DCylinder d;
        if (!origin.is_none()) {
          auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(origin);
          if (!a || a.size() != 3) throw InvalidInputError("origin must have 3 values");
          for (int i = 0; i < 3; ++i) d.frame.origin[std::size_t(i)] = a.data()[i];
        }
        if (!rotation.is_none()) {
          auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rotation);
          if (!a || a.size() != 9) throw InvalidInputError("rotation must be a 3x3 matrix");
          for (int i = 0; i < 9; ++i) d.frame.rotation[std::size_t(i / 3)][std::size_t(i % 3)] = a.data()[i];
        }
        d.lower = {lower[0], lower[1], lower[2], lower[3], lower[4]};
        d.upper = {upper[0], upper[1], upper[2], upper[3], upper[4]};
        d.color = color;
        DCylinderMeshOptions o;
        o.n_seg = n_seg;
        o.quads = quads;
        return mesh_dict(dcylinder_mesh(d, o));
      },
      py::arg("origin") = py::none(), py::arg("rotation") = py::none(),
      py::arg("lower") = std::array<double, 5>{0, 0, 0, 1, 1}, py::arg("upper") = std::array<double, 5>{1, 0, 0, 1, 1},
      py::arg("color") = std::array<int, 3>{200, 200, 200}, py::arg("n_seg") = DCylinderMeshOptions{}.n_seg,
      py::arg("quads") = false, doc::thumbnail::kDCylinderMesh);

  m.def("shape_from_json", [](const std::string& text) { return read_shape_json(text); }, py::arg("text"));
  m.def("thumbnail_from_json", [](const std::string& text) { return read_thumbnail_json(text); }, py::arg("text"));
  m.def(
      "thumbnail_to_binary",
      [](const Thumbnail& t, int version, int precision_bits) {
        if (version == 0 && precision_bits == 0) return py::bytes(write_thumbnail_binary(t));
        ThumbnailBinaryEncoding enc = thumbnail_binary_encoding(t, version == 0 ? kThumbnailBinaryVersion : version);
        if (precision_bits != 0) {
          if (enc.version != 3) throw InvalidInputError("binary thumbnail: precision_bits is a version-3 setting");
          enc = thumbnail_binary_encoding_with_precision(t, precision_bits);
        }
        return py::bytes(write_thumbnail_binary(t, enc));
      },
      py::arg("thumbnail"), py::arg("version") = 0, py::arg("precision_bits") = 0, doc::thumbnail::kThumbnailToBinary);
  m.def(
      "thumbnail_from_binary",
      [](const py::bytes& data) {
        std::string bytes = data;
        py::gil_scoped_release release;
        return read_thumbnail_binary(bytes).thumbnail;
      },
      py::arg("data"), doc::thumbnail::kThumbnailFromBinary);
}

}  // namespace skelform::python
