// The `_native` extension module: numpy arrays in, numpy arrays out. Only array checks, type
// conversion, GIL handling and error mapping live here; the algorithms are in native/src.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <sstream>

#include "bindings.h"
#include "skelform/io/mesh_io.h"
#include "skelform/voxel/thinning.h"
#include "skelform/voxel/voxelize.h"

namespace skelform::python {

namespace {

// Python exception types (created once in PYBIND11_MODULE; the module keeps a reference).
PyObject* g_error = nullptr;            // SkelformError(Exception): base of all below
PyObject* g_invalid_input = nullptr;    // InvalidInputError(SkelformError, ValueError)
PyObject* g_format_error = nullptr;     // FormatError(SkelformError, ValueError)
PyObject* g_resource_limit = nullptr;   // ResourceLimitError(SkelformError, MemoryError)
PyObject* g_cancelled = nullptr;        // CancelledError(SkelformError)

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

}  // namespace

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
  // long run in a plain Python session.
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

namespace {

// ---------------------------------------------------------------------------------------------
// Option structs: def_readwrite per field, plus a `_fields` tuple, keyword construction,
// __repr__ and copying, so Python code (skelform.api) can introspect them.

template <class T>
class OptionClass {
 public:
  OptionClass(py::module_& m, const char* name, const char* doc) : cls_(m, name, doc) {}

  template <class M>
  OptionClass& field(const char* name, M T::*member, const char* doc) {
    cls_.def_readwrite(name, member, doc);
    names_.push_back(name);
    return *this;
  }

  py::class_<T> finish() {
    const std::vector<std::string> names = names_;
    cls_.attr("_fields") = py::tuple(py::cast(names));
    cls_.def(py::init([names](py::kwargs kwargs) {
               py::object obj = py::cast(T{});
               for (auto item : kwargs) {
                 const std::string key = py::str(item.first);
                 if (std::find(names.begin(), names.end(), key) == names.end())
                   throw py::type_error("unknown option '" + key + "'; valid options: " +
                                        py::str(py::cast(names)).cast<std::string>());
                 obj.attr(key.c_str()) = item.second;
               }
               return obj.cast<T>();
             }),
             "Construct with defaults; keyword arguments set fields.");
    cls_.def("__repr__", [names](py::object self) {
      std::string s = py::str(self.get_type().attr("__name__")).cast<std::string>() + "(";
      for (std::size_t i = 0; i < names.size(); ++i)
        s += (i ? ", " : "") + names[i] + "=" + py::repr(self.attr(names[i].c_str())).cast<std::string>();
      return s + ")";
    });
    cls_.def("__copy__", [](const T& self) { return T(self); });
    cls_.def("__deepcopy__", [](const T& self, py::dict) { return T(self); }, py::arg("memo"));
    cls_.def("copy", [](const T& self) { return T(self); }, "An independent copy.");
    cls_.def(
        "__eq__",
        [names](py::object a, py::object b) {
          if (!py::isinstance(b, a.get_type())) return false;
          for (const auto& n : names)
            if (!a.attr(n.c_str()).equal(b.attr(n.c_str()))) return false;
          return true;
        },
        py::is_operator());
    return cls_;
  }

 private:
  py::class_<T> cls_;
  std::vector<std::string> names_;
};

void bind_options(py::module_& m) {
  OptionClass<VoxelizeOptions>(m, "VoxelizeOptions", "Stage 1 (voxelization, dissertation §4.2).")
      .field("resolution", &VoxelizeOptions::resolution, "cells along the longest side of the mesh bounds (16..512)")
      .field("border", &VoxelizeOptions::border, "empty cells added on every side")
      .field("memory_limit_bytes", &VoxelizeOptions::memory_limit_bytes,
             "refuse grids whose working set would exceed this (ResourceLimitError)")
      .finish();
  OptionClass<ThinningOptions>(m, "ThinningOptions", "Stage 2 (Palágyi-Kuba curve thinning, §2.2.2).")
      .field("max_passes", &ThinningOptions::max_passes, "safety bound on full 8-subiteration passes")
      .finish();
  OptionClass<SkeletonGraphOptions>(m, "SkeletonGraphOptions", "Stage 3 (classification, groups, turning points, §4.3.1).")
      .field("turning_distance", &SkeletonGraphOptions::turning_distance,
             "min perpendicular distance to the chord for a turning point (voxels at resolution 80)")
      .field("turning_angle_deg", &SkeletonGraphOptions::turning_angle_deg,
             "max angle end-SV-end at a turning-point candidate (180 = straight)")
      .field("curvature_window", &SkeletonGraphOptions::curvature_window,
             "+-SVs searched for the local curvature maximum")
      .field("curvature_step", &SkeletonGraphOptions::curvature_step,
             "discrete curvature at SV i uses the SVs i-s and i+s (hides the voxel staircase)")
      .field("tiny_loop_max_svs", &SkeletonGraphOptions::tiny_loop_max_svs,
             "re-classifying filter: loops leaving and re-entering a joint cluster through at most this many SVs are absorbed")
      .finish();
  OptionClass<RefineOptions>(m, "RefineOptions", "Stage 4 (skeleton refinement filters, §4.3.2).")
      .field("replace_joint_distance", &RefineOptions::replace_joint_distance,
             "replacing filter: joints closer than this (voxels at resolution 80) merge")
      .field("smoothing_max_iterations", &RefineOptions::smoothing_max_iterations, "bound of the smoothing loop")
      .field("smoothing_max_offset", &RefineOptions::smoothing_max_offset,
             "constraint II: max distance an SV may move (voxels)")
      .field("sub_branch_min_angle_deg", &RefineOptions::sub_branch_min_angle_deg, "sub-branch removal, condition II")
      .field("sub_branch_max_angle_deg", &RefineOptions::sub_branch_max_angle_deg, "sub-branch removal, condition II")
      .field("replace_close_joints", &RefineOptions::replace_close_joints, "run the replacing filter")
      .field("smooth", &RefineOptions::smooth, "run the feature-preserving smoothing")
      .field("remove_sub_branches", &RefineOptions::remove_sub_branches, "run sub-branch removal")
      .field("smoothing_max_half_window", &RefineOptions::smoothing_max_half_window,
             "smoothing window bound (SVs each side); 0 = grows up to the path length")
      .field("sub_branch_angle_svs", &RefineOptions::sub_branch_angle_svs,
             "SVs after the joint that define a branch direction (condition II)")
      .finish();
  OptionClass<SurfaceRadiiOptions>(m, "SurfaceRadiiOptions", "Stage 5 (surface voxels to skeleton, Eq. 4.2-4.4).")
      .field("max_search_distance", &SurfaceRadiiOptions::max_search_distance,
             "candidate search radius in voxels; 0 = no limit")
      .field("assign_all_object_voxels", &SurfaceRadiiOptions::assign_all_object_voxels,
             "also find the nearest visible SV of interior object voxels")
      .finish();
  OptionClass<DecompositionOptions>(m, "DecompositionOptions", "Stage 6 (part decomposition, §4.4).")
      .field("radius_jump_ratio", &DecompositionOptions::radius_jump_ratio,
             "boundary search: relative radius growth that marks a part boundary")
      .field("search_offset", &DecompositionOptions::search_offset, "epsilon of the delta1-eps..delta2+eps window (voxels)")
      .field("merge_angle_deg", &DecompositionOptions::merge_angle_deg,
             "protruding/base angle at or above which groups merge")
      .field("split_at_turning_points", &DecompositionOptions::split_at_turning_points, "Step 2.C")
      .field("min_radius_jump", &DecompositionOptions::min_radius_jump,
             "a radius jump must also exceed this many voxels (digitisation noise)")
      .field("search_lower_ratio", &DecompositionOptions::search_lower_ratio,
             "boundary window lower bound = this x delta1 - eps (the dissertation: delta1 - eps)")
      .field("jump_search_factor", &DecompositionOptions::jump_search_factor,
             "jump searched out to this multiple of delta2 + eps from the parent skeleton")
      .field("merge_min_radius_ratio", &DecompositionOptions::merge_min_radius_ratio,
             "merging also needs the protruding radius >= this x delta1")
      .field("merge_min_base_length", &DecompositionOptions::merge_min_base_length,
             "merging also needs a base skeleton direction at least this x delta1 long")
      .field("merge_below_base", &DecompositionOptions::merge_below_base,
             "also merge a parallel, equally thick continuation into a protruding parent")
      .field("split_max_radius_ratio", &DecompositionOptions::split_max_radius_ratio,
             "Step 2.C only splits parts at most this x as thick as their parent (0 = always)")
      .field("min_split_svs", &DecompositionOptions::min_split_svs,
             "Step 2.C never cuts off a piece shorter than this many SVs")
      .field("min_part_fraction", &DecompositionOptions::min_part_fraction,
             "parts below this fraction of the surface voxels merge into their largest skeleton neighbour")
      .finish();
  OptionClass<DecomposeOptions>(m, "DecomposeOptions", "All options of the decomposition pipeline (stages 1-6).")
      .field("voxelize", &DecomposeOptions::voxelize, "VoxelizeOptions")
      .field("thinning", &DecomposeOptions::thinning, "ThinningOptions")
      .field("graph", &DecomposeOptions::graph, "SkeletonGraphOptions")
      .field("refine", &DecomposeOptions::refine, "RefineOptions")
      .field("radii", &DecomposeOptions::radii, "SurfaceRadiiOptions")
      .field("decomposition", &DecomposeOptions::decomposition, "DecompositionOptions")
      .field("scale_thresholds_with_resolution", &DecomposeOptions::scale_thresholds_with_resolution,
             "voxel-unit thresholds are given for resolution 80 and scaled by resolution / 80")
      .finish();
}

// ---------------------------------------------------------------------------------------------
// decompose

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
    "sv_voxels",        "sv_positions",   "sv_kinds",       "sv_radius",    "sv_radius_world", "sv_part",
    "edges",            "groups",         "turning_points", "part_skeletons", "triangle_labels", "face_labels",
    "part_voxel_counts", "num_parts",     "base_part",      "voxel_labels", "origin",          "voxel_size",
    "dims",             "object_voxel_count", "watertight", "timings",      "pipeline_ms",     "part_limb",     "part_parent",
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
    const auto w = geo.world(v);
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
  for (const auto& ps : d.parts.part_skeletons) part_skeletons.append(to_array(std::vector<int32_t>(ps.begin(), ps.end())));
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
  a["origin"] = to_array(std::vector<double>(geo.origin.begin(), geo.origin.end()));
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
    if (have_faces) face_labels = face_labels_from_triangles(view, result->triangle_labels, r.triangle_face, r.num_faces);
    return result;
  });
  r.native = native;
  r.pipeline_ms = elapsed_ms(t0);
  fill_result_arrays(r, std::move(face_labels), have_faces);
  return r;
}

// ---------------------------------------------------------------------------------------------
// voxelize / thin / mesh files

py::tuple py_voxelize(py::object vertices, py::object triangles, int resolution, int border, py::object progress,
                      py::object cancel) {
  MeshArrays mesh = convert_mesh(vertices, triangles);
  const MeshView view = mesh.view();
  validate_mesh(view);
  VoxelizeOptions opts;
  opts.resolution = resolution;
  opts.border = border;
  ProgressBridge bridge(progress, cancel);
  VoxelizeResult res = bridge.run([&](const Progress& p) { return voxelize_mesh(view, opts, p); });
  const GridGeometry geo = res.solid.geometry;
  py::array occ = to_array(std::move(res.solid.cells), {geo.dims[2], geo.dims[1], geo.dims[0]});
  return py::make_tuple(occ, to_array(std::vector<double>(geo.origin.begin(), geo.origin.end())), geo.voxel_size);
}

py::array py_thin(py::object occupancy, int max_passes, py::object progress, py::object cancel) {
  py::array a = as_ndarray(occupancy, "occupancy");
  const char kind = dtype_kind(a);
  if (kind != 'u' && kind != 'i' && kind != 'b')
    invalid("occupancy must be a uint8 or bool array (nonzero = object), got dtype " + dtype_name(a));
  if (a.ndim() != 3) invalid("occupancy must be a 3-D array indexed [z, y, x], got shape " + shape_string(a));
  if (a.size() == 0) invalid("occupancy is empty");
  for (int d = 0; d < 3; ++d)
    if (a.shape(d) > 4096) invalid("occupancy dimensions above 4096 are not supported");
  VoxelGrid grid;
  grid.geometry.dims = {int(a.shape(2)), int(a.shape(1)), int(a.shape(0))};
  {
    // Any integer/bool dtype: nonzero means object (numpy does the comparison, any layout).
    py::array nonzero = py::module_::import("numpy").attr("not_equal")(a, 0);
    auto c = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(nonzero);
    if (!c) throw py::error_already_set();
    grid.cells.resize(std::size_t(c.size()));
    const bool* p = c.data();
    for (std::size_t i = 0; i < grid.cells.size(); ++i) grid.cells[i] = p[i] ? 1 : 0;
  }
  ThinningOptions opts;
  opts.max_passes = max_passes;
  ProgressBridge bridge(progress, cancel);
  ThinningResult res = bridge.run([&](const Progress& p) { return thin_curve_skeleton(grid, opts, p); });
  const GridGeometry geo = res.skeleton.geometry;
  return to_array(std::move(res.skeleton.cells), {geo.dims[2], geo.dims[1], geo.dims[0]});
}

py::tuple polygon_mesh_tuple(PolygonMesh&& pm) {
  const py::ssize_t n = py::ssize_t(pm.num_vertices());
  return py::make_tuple(to_array(std::move(pm.vertices), {n, 3}), to_array(std::move(pm.face_offsets)),
                        to_array(std::move(pm.face_indices)));
}

py::tuple py_read_mesh(const std::string& path) {
  PolygonMesh pm;
  {
    py::gil_scoped_release release;
    pm = read_mesh_file(path);
  }
  return polygon_mesh_tuple(std::move(pm));
}

py::tuple py_parse_mesh(const std::string& text, const std::string& format) {
  PolygonMesh pm;
  std::string f = format;
  for (char& ch : f) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (!f.empty() && f[0] == '.') f = f.substr(1);
  if (f != "off" && f != "obj") invalid("format must be 'off' or 'obj', got '" + format + "'");
  {
    py::gil_scoped_release release;
    pm = f == "off" ? read_off(text) : read_obj(text);
  }
  return polygon_mesh_tuple(std::move(pm));
}

py::tuple py_triangulate(py::object face_offsets, py::object face_indices, py::object num_vertices) {
  const int64_t int_max = std::numeric_limits<int32_t>::max();
  std::vector<int32_t> indices = convert_int_vector(face_indices, "face_indices", 0, int_max - 1);
  std::vector<int32_t> offsets = convert_int_vector(face_offsets, "face_offsets", 0, int64_t(indices.size()));
  if (offsets.size() < 2) invalid("face_offsets must have num_faces + 1 >= 2 entries (it starts with 0)");
  std::size_t nv = 0;
  if (num_vertices.is_none()) {
    for (int32_t i : indices) nv = std::max<std::size_t>(nv, std::size_t(i) + 1);
  } else {
    const int64_t v = num_vertices.cast<int64_t>();
    if (v < 1 || v > int_max) invalid("num_vertices must be a positive 32-bit integer");
    nv = std::size_t(v);
  }
  Triangulation t = triangulate_polygons(offsets, indices, nv);
  const py::ssize_t m = py::ssize_t(t.triangle_face.size());
  return py::make_tuple(to_array(std::move(t.triangles), {m, 3}), to_array(std::move(t.triangle_face)));
}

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

}  // namespace skelform::python

PYBIND11_MODULE(_native, m) {
  using namespace skelform::python;
  namespace sk = skelform;
  m.doc() =
      "Skelform native core: voxel skeletons and part decomposition (numpy in, numpy out). "
      "Use skelform.api for the friendly interface.";

  g_error = new_exception(m, "SkelformError", PyExc_Exception, "Base of every Skelform error.");
  {
    py::tuple value_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
    g_invalid_input = new_exception(m, "InvalidInputError", value_bases.ptr(),
                                    "Unusable input (empty mesh, NaN, index out of range, bad option...).");
    g_format_error = new_exception(m, "FormatError", value_bases.ptr(),
                                   "A file or string could not be parsed, or has an unknown major version.");
    py::tuple memory_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_MemoryError));
    g_resource_limit = new_exception(m, "ResourceLimitError", memory_bases.ptr(),
                                     "The work would exceed the configured memory cap: lower the resolution.");
  }
  g_cancelled = new_exception(m, "CancelledError", g_error, "The operation was cancelled through its CancelToken.");
  py::register_local_exception_translator(&translate_exception);

  py::class_<sk::CancelToken>(m, "CancelToken",
                              "Cooperative cancellation: call cancel() from any thread; the running native "
                              "call raises CancelledError at its next check.")
      .def(py::init<>())
      .def("cancel", &sk::CancelToken::cancel)
      .def("reset", &sk::CancelToken::reset)
      .def("cancelled", &sk::CancelToken::is_cancelled)
      .def_property_readonly("is_cancelled", &sk::CancelToken::is_cancelled)
      .def("__repr__", [](const sk::CancelToken& t) {
        return std::string("CancelToken(cancelled=") + (t.is_cancelled() ? "True" : "False") + ")";
      });

  py::enum_<sk::SvKind>(m, "SvKind", "Skeleton voxel kinds (values of DecomposeResult.sv_kinds).")
      .value("ORPHAN", sk::SvKind::Orphan)
      .value("END", sk::SvKind::End)
      .value("NORMAL", sk::SvKind::Normal)
      .value("JOINT", sk::SvKind::Joint)
      .value("PEAK", sk::SvKind::Peak)
      .value("REDUNDANT_JOINT", sk::SvKind::RedundantJoint);

  bind_options(m);

  auto result = py::class_<PyDecomposeResult>(m, "DecomposeResult",
                                              "Result of decompose(): numpy arrays (see the README).");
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
             "All fields as a new dict (name -> value).");

  m.def("decompose", &py_decompose, py::arg("vertices"), py::arg("triangles"), py::arg("options") = py::none(),
        py::kw_only(), py::arg("triangle_face") = py::none(), py::arg("num_faces") = py::none(),
        py::arg("progress") = py::none(), py::arg("cancel") = py::none(),
        "Decompose a triangle mesh into parts (pipeline stages 1-6).\n\n"
        "vertices: (N, 3) float32/float64; triangles: (M, 3) integer, 0-based.\n"
        "triangle_face: optional (M,) face of every triangle (when polygons were triangulated) -> face_labels.\n"
        "progress: optional callable(stage: str, fraction: float); raising in it cancels and re-raises.\n"
        "cancel: optional CancelToken. The GIL is released while the core runs.");
  m.def("voxelize", &py_voxelize, py::arg("vertices"), py::arg("triangles"), py::arg("resolution") = 80,
        py::arg("border") = 2, py::kw_only(), py::arg("progress") = py::none(), py::arg("cancel") = py::none(),
        "Solid voxelization -> (occupancy (nz, ny, nx) uint8, origin (3,), voxel_size). Voxel [k, j, i] is centred "
        "at origin + voxel_size * (i, j, k).");
  m.def("thin", &py_thin, py::arg("occupancy"), py::kw_only(), py::arg("max_passes") = sk::ThinningOptions{}.max_passes,
        py::arg("progress") = py::none(), py::arg("cancel") = py::none(),
        "Palágyi-Kuba curve thinning of a 3-D occupancy array (nonzero = object) -> uint8 skeleton, same shape.");
  m.def("read_mesh", &py_read_mesh, py::arg("path"),
        "Read an .off or .obj file -> (vertices (N, 3) float64, face_offsets (F + 1,) int32, face_indices int32), "
        "faces in file order.");
  m.def("parse_mesh", &py_parse_mesh, py::arg("text"), py::arg("format"),
        "Parse OFF or OBJ text (format 'off' or 'obj') -> like read_mesh.");
  m.def("triangulate", &py_triangulate, py::arg("face_offsets"), py::arg("face_indices"), py::kw_only(),
        py::arg("num_vertices") = py::none(),
        "Fan-triangulate polygons -> (triangles (M, 3) int32, triangle_face (M,) int32).");
  bind_thumbnail(m);  // thumbnail functions (native/python/bind_thumbnail.cpp, engineer E)
  bind_sketch(m);     // sketch to elements, Pipeline B (native/python/bind_sketch.cpp)
  m.attr("__version__") = "0.1.0";
}
