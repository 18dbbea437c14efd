// Parts family of the `_native` module: the decomposition pipeline (stages 1-6), its options
// and its result as numpy arrays.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.h"
#include "docstrings.h"
#include "skelform/parts/pipeline.h"

namespace skelform::python {

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Read-only numpy view of memory owned by a shared native result (no copy of big grids).
template <class T>
py::array_t<T> shared_view(const std::shared_ptr<const DecomposeResult>& owner, const T* data,
                           std::vector<py::ssize_t> shape) {
  auto* keep = new std::shared_ptr<const DecomposeResult>(owner);
  py::capsule capsule(keep, [](void* p) { delete static_cast<std::shared_ptr<const DecomposeResult>*>(p); });
  py::array_t<T> a(shape, data, capsule);
  a.attr("flags").attr("writeable") = false;
  return a;
}

const char* kResultFields[] = {
    "sv_voxels",
    "sv_positions",
    "sv_kinds",
    "sv_radius",
    "sv_radius_world",
    "sv_part",
    "edges",
    "groups",
    "turning_points",
    "part_skeletons",
    "triangle_labels",
    "face_labels",
    "part_voxel_counts",
    "num_parts",
    "base_part",
    "voxel_labels",
    "origin",
    "voxel_size",
    "dims",
    "object_voxel_count",
    "watertight",
    "timings",
    "pipeline_ms",
    "part_limb",
    "part_parent",
    "grid_axes",
};

void fill_result_arrays(PyDecomposeResult& r, std::vector<int32_t>&& face_labels, bool have_faces) {
  const DecomposeResult& d = *r.native;
  const SkeletonGraph& g = d.skeleton;
  const GridGeometry& geo = d.voxels.solid.geometry;
  const py::ssize_t k = py::ssize_t(g.size());
  py::dict a;

  std::vector<int32_t> voxels(std::size_t(k) * 3);
  std::vector<double> world(std::size_t(k) * 3);
  std::vector<uint8_t> kinds(static_cast<std::size_t>(k));
  for (py::ssize_t i = 0; i < k; ++i) {
    const Voxel& v = g.positions[i];
    const auto w = d.frame.to_world(geo.world(v));
    for (int c = 0; c < 3; ++c) {
      voxels[3 * i + c] = v[c];
      world[3 * i + c] = w[c];
    }
    kinds[i] = uint8_t(g.kinds[i]);
  }
  a["sv_voxels"] = to_array(std::move(voxels), {k, 3});
  a["sv_positions"] = to_array(std::move(world), {k, 3});
  a["sv_kinds"] = to_array(std::move(kinds));
  std::vector<double> radius = d.surface.sv_radius;
  radius.resize(std::size_t(k), 0.0);
  std::vector<double> radius_world(radius);
  for (double& x : radius_world) x *= geo.voxel_size;
  a["sv_radius"] = to_array(std::move(radius));
  a["sv_radius_world"] = to_array(std::move(radius_world));
  std::vector<int32_t> sv_part = d.parts.sv_part;
  sv_part.resize(std::size_t(k), -1);
  a["sv_part"] = to_array(std::move(sv_part));

  std::vector<int32_t> edges;
  edges.reserve(g.edges.size() * 2);
  for (const auto& e : g.edges) {
    edges.push_back(e.first);
    edges.push_back(e.second);
  }
  a["edges"] = to_array(std::move(edges), {py::ssize_t(g.edges.size()), 2});

  py::list groups, turning;
  for (const SkeletonGroup& grp : g.groups) {
    groups.append(to_array(std::vector<int32_t>(grp.svs.begin(), grp.svs.end())));
    std::vector<int32_t> tp;
    for (int pos : grp.turning_points)
      if (pos >= 0 && std::size_t(pos) < grp.svs.size()) tp.push_back(grp.svs[pos]);
    turning.append(to_array(std::move(tp)));
  }
  a["groups"] = groups;
  a["turning_points"] = turning;
  py::list part_skeletons;
  for (const auto& ps : d.parts.part_skeletons)
    part_skeletons.append(to_array(std::vector<int32_t>(ps.begin(), ps.end())));
  a["part_skeletons"] = part_skeletons;

  a["triangle_labels"] = to_array(std::vector<int32_t>(d.triangle_labels));
  a["face_labels"] = have_faces ? py::object(to_array(std::move(face_labels))) : py::none();
  a["part_voxel_counts"] = to_array(std::vector<int64_t>(d.parts.part_voxel_counts));
  a["part_limb"] = to_array(std::vector<int32_t>(d.parts.part_limb));
  a["part_parent"] = to_array(std::vector<int32_t>(d.parts.part_parent));
  a["num_parts"] = d.parts.num_parts;
  a["base_part"] = d.parts.base_part;

  const py::ssize_t nx = geo.dims[0], ny = geo.dims[1], nz = geo.dims[2];
  if (d.parts.voxel_labels.size() == geo.size() && geo.size() > 0)
    a["voxel_labels"] = shared_view<int32_t>(r.native, d.parts.voxel_labels.data(), {nz, ny, nx});
  else
    a["voxel_labels"] = to_array(std::vector<int32_t>(geo.size(), -1), {nz, ny, nx});
  // The grid lives in the shape's frame: its origin and axes in world space.
  const auto origin_world = d.frame.to_world(geo.origin);
  a["origin"] = to_array(std::vector<double>(origin_world.begin(), origin_world.end()));
  std::vector<double> axes;
  for (const auto& row : d.frame.axes) axes.insert(axes.end(), row.begin(), row.end());
  a["grid_axes"] = to_array(std::move(axes), {3, 3});
  a["voxel_size"] = geo.voxel_size;
  a["dims"] = py::make_tuple(geo.dims[0], geo.dims[1], geo.dims[2]);
  a["object_voxel_count"] = d.voxels.object_voxel_count;
  a["watertight"] = d.voxels.watertight;
  py::dict timings;
  for (const StageTiming& t : d.timings) timings[py::str(t.stage)] = t.ms;
  a["timings"] = timings;
  a["pipeline_ms"] = r.pipeline_ms;
  r.arrays = a;
}

PyDecomposeResult py_decompose(py::object vertices, py::object triangles, py::object options, py::object triangle_face,
                               py::object num_faces, py::object progress, py::object cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  auto mesh = std::make_shared<MeshArrays>(convert_mesh(vertices, triangles));
  DecomposeOptions opts;
  if (!options.is_none()) {
    if (!py::isinstance<DecomposeOptions>(options)) invalid("options must be a DecomposeOptions or None");
    opts = options.cast<DecomposeOptions>();
  }
  const std::size_t m = mesh->triangles.size() / 3;
  PyDecomposeResult r;
  r.mesh = mesh;
  const bool have_faces = !triangle_face.is_none();
  if (have_faces) {
    int64_t nf = -1;
    if (!num_faces.is_none()) {
      nf = num_faces.cast<int64_t>();
      if (nf < 1 || nf > std::numeric_limits<int32_t>::max()) invalid("num_faces must be a positive 32-bit integer");
    }
    r.triangle_face = convert_int_vector(triangle_face, "triangle_face", 0,
                                         nf > 0 ? nf - 1 : std::numeric_limits<int32_t>::max() - 1);
    if (r.triangle_face.size() != m)
      invalid("triangle_face has " + std::to_string(r.triangle_face.size()) + " entries but there are " +
              std::to_string(m) + " triangles: pass the face of every triangle");
    if (nf < 0) {
      int32_t mx = -1;
      for (int32_t f : r.triangle_face) mx = std::max(mx, f);
      nf = int64_t(mx) + 1;
    }
    r.num_faces = int(nf);
  } else {
    if (!num_faces.is_none()) invalid("num_faces needs triangle_face (the face of every triangle)");
    r.num_faces = int(m);
  }
  // Cheap O(N) checks while the GIL is still held: errors come back as ValueError before any
  // heavy work starts.
  const MeshView view = mesh->view();
  validate_mesh(view);

  ProgressBridge bridge(progress, cancel);
  std::vector<int32_t> face_labels;
  auto native = bridge.run([&](const Progress& p) {
    auto result = std::make_shared<DecomposeResult>(decompose_mesh(view, opts, p));
    if (have_faces)
      face_labels = face_labels_from_triangles(view, result->triangle_labels, r.triangle_face, r.num_faces);
    return result;
  });
  r.native = native;
  r.pipeline_ms = elapsed_ms(t0);
  fill_result_arrays(r, std::move(face_labels), have_faces);
  return r;
}

}  // namespace

void bind_parts(py::module_& m) {
  // Flat in Python: DecompositionOptions' own fields, then cut_justification's under their own
  // names and plate_waist's as plate_waist_<field> (the names the options always had).
  SKELFORM_OPTION_CLASS(m, DecompositionOptions, decomposition_options, radius_jump_ratio, search_offset,
                        merge_angle_deg, split_at_turning_points, min_radius_jump, search_lower_ratio,
                        jump_search_factor, leave_radius_ratio, merge_min_radius_ratio, merge_min_base_length,
                        merge_below_base, split_max_radius_ratio, min_split_svs, min_part_fraction,
                        split_at_radius_steps, radius_step_ratio, step_plate_ratio, merge_unjustified_cuts,
                        joint_stub_ratio, profile_kink_deg, profile_slope_svs, shell_thickness_ratio,
                        shell_normal_angle_deg, shell_bend_deg)
  SKELFORM_OPTION_SECTION(DecompositionOptions, cut_justification, CutJustificationOptions, cut_justification_options,
                          "", cut_radius_ratio, crease_concavity, crease_share, crease_ball_radius,
                          crease_min_sectors, plate_thickness_ratio, plate_union_thickness, min_cycle_svs)
  SKELFORM_OPTION_SECTION(DecompositionOptions, plate_waist, PlateWaistOptions, plate_waist_options, "plate_waist_",
                          thickness_ratio, ratio, min_side_fraction, min_voxels)
  SKELFORM_OPTION_SECTION(DecompositionOptions, solid_waist, SolidWaistOptions, solid_waist_options, "solid_waist_",
                          ratio, min_side_fraction, plate_ratio, min_voxels, body_roundness)
      .finish();
  SKELFORM_BIND_OPTIONS(m, DecomposeOptions, decompose_options, voxelize, thinning, graph, refine, radii,
                        decomposition, scale_thresholds_with_resolution, align_to_shape, frame_votes,
                        vote_resolution, vote_threads);

  auto result = py::class_<PyDecomposeResult>(m, "DecomposeResult", doc::parts::kDecomposeResult);
  py::list names;
  for (const char* name : kResultFields) {
    names.append(name);
    result.def_property_readonly(name, [key = std::string(name)](const PyDecomposeResult& r) {
      return r.arrays[py::str(key)];
    });
  }
  result.attr("_fields") = py::tuple(names);
  result.def("__repr__", [](const PyDecomposeResult& r) {
    std::ostringstream s;
    s << "DecomposeResult(num_parts=" << r.native->parts.num_parts << ", base_part=" << r.native->parts.base_part
      << ", svs=" << r.native->skeleton.size() << ", groups=" << r.native->skeleton.groups.size()
      << ", triangles=" << r.native->triangle_labels.size() << ", pipeline_ms=" << r.pipeline_ms << ")";
    return s.str();
  });
  result.def("as_dict", [](const PyDecomposeResult& r) { return r.arrays.attr("copy")(); },
             doc::parts::kDecomposeResultAsDict);

  m.def("decompose", &py_decompose, py::arg("vertices"), py::arg("triangles"), py::arg("options") = py::none(),
        py::kw_only(), py::arg("triangle_face") = py::none(), py::arg("num_faces") = py::none(),
        py::arg("progress") = py::none(), py::arg("cancel") = py::none(), doc::parts::kDecompose);
}

}  // namespace skelform::python
