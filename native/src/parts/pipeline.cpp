// Pipeline A stages 1-6 (dissertation ch. 4): mesh -> solid -> curve skeleton -> skeleton graph ->
// refined skeleton -> radii -> parts -> a label per input triangle.
#include "skelform/parts/pipeline.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "skelform/core/errors.h"
#include "skelform/core/ordered_parallel.h"
#include "skelform/core/triangle_area.h"

namespace skelform {

namespace {

// Thresholds in voxels are given for resolution 80 (§4.5) and scale linearly with it.
DecomposeOptions scaled_options(const DecomposeOptions& in) {
  DecomposeOptions o = in;
  if (!in.scale_thresholds_with_resolution) return o;
  const double f = double(in.voxelize.resolution) / 80.0;
  auto scale_int = [f](int v) { return std::max(1, int(std::lround(v * f))); };
  o.graph.turning_distance *= f;
  o.graph.curvature_window = scale_int(in.graph.curvature_window);
  o.refine.replace_joint_distance *= f;
  o.refine.smoothing_max_offset *= f;
  o.refine.sub_branch_angle_svs = scale_int(in.refine.sub_branch_angle_svs);
  o.radii.max_search_distance *= f;
  o.decomposition.search_offset *= f;
  o.decomposition.cut_justification.crease_ball_radius *= f;
  o.decomposition.min_radius_jump *= f;  // a shape-level radius difference: radii grow with the resolution
  o.decomposition.min_split_svs = scale_int(in.decomposition.min_split_svs);
  // Not scaled: angles, ratios, fractions, curvature_step and tiny_loop_max_svs (voxel-level staircase/cluster
  // artefacts, not shape sizes).
  return o;
}

class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>* out) : out_(out) {}
  template <typename F>
  auto run(const std::string& stage, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    auto finish = [&] {
      const auto t1 = std::chrono::steady_clock::now();
      out_->push_back({stage, std::chrono::duration<double, std::milli>(t1 - t0).count()});
    };
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      finish();
    } else {
      auto r = f();
      finish();
      return r;
    }
  }

 private:
  std::vector<StageTiming>* out_;
};

// Label of the object voxel nearest to an arbitrary cell. Surface samples land in object
// voxels or at most a couple of cells outside them, so a breadth-first field (26-neighbour
// steps, labels copied from the first labelled cell reaching a cell, in linear order) is
// grown around the labelled cells one layer at a time, as far as a sample needs it: most
// samples are answered after one layer, a few need up to kShell, and a sample further out (a
// mesh part the voxelization dropped) grows the field over the whole grid. Layers grown later
// are those a single growth would have made, so the answers do not depend on when a sample
// asked. The field is grown in the labels themselves (a grid-sized copy costs more than the
// lookups at 256^3) and every cell it labelled is set back to -1 when the lookup ends.
class VoxelLabelLookup {
 public:
  VoxelLabelLookup(const VoxelGrid& solid, std::vector<int32_t>& labels)
      : solid_(solid), field_(labels), lin_(linear_offsets(solid.geometry)) {
    // The growth starts from the labelled cells with an unlabelled neighbour, in linear order.
    // A labelled object voxel has one only if it is a surface voxel or next to an unlabelled
    // object voxel (a hole): the sweep tests the surface and collects the holes, and the holes'
    // labelled neighbours join afterwards. Cells with no unlabelled neighbour in the list label
    // nothing, so the list may hold more than the frontier.
    // The sweep runs by z slabs in parallel; a cell is listed as 2c + 1 when a hole, 2c when a
    // seed, and the slabs' lists are joined in linear order.
    const GridGeometry& g = solid_.geometry;
    const std::size_t plane = std::size_t(g.dims[0]) * g.dims[1];
    const std::vector<std::size_t> found = gather_in_order<std::size_t>(
        std::size_t(g.dims[2]), 1, [&](std::size_t z0, std::size_t z1, std::vector<std::size_t>& out) {
          std::size_t c = z0 * plane;
          for (int z = int(z0); z < int(z1); ++z)
            for (int y = 0; y < g.dims[1]; ++y)
              for (int x = 0; x < g.dims[0]; ++x, ++c) {
                if (field_[c] < 0) {
                  if (solid_.cells[c]) out.push_back(2 * c + 1);
                } else if (!solid_.cells[c] || is_surface_cell(solid_, c, Voxel{x, y, z})) {
                  out.push_back(2 * c);
                }
              }
        });
    std::vector<std::size_t> holes;
    for (std::size_t f : found) (f & 1 ? holes : seed_).push_back(f >> 1);
    if (holes.empty()) return;
    std::vector<std::size_t> near_holes;
    for (std::size_t h : holes)
      for_each_neighbour(h, [&](std::size_t n) {
        if (field_[n] >= 0) near_holes.push_back(n);
      });
    std::sort(near_holes.begin(), near_holes.end());
    std::vector<std::size_t> merged;
    merged.reserve(seed_.size() + near_holes.size());
    std::set_union(seed_.begin(), seed_.end(), near_holes.begin(), near_holes.end(), std::back_inserter(merged));
    seed_.swap(merged);
  }
  ~VoxelLabelLookup() {
    for (std::size_t c : grown_) field_[c] = -1;
  }
  VoxelLabelLookup(const VoxelLabelLookup&) = delete;
  VoxelLabelLookup& operator=(const VoxelLabelLookup&) = delete;

  // The label at v, or kGrowFirst when the field must first be grown further (grow()): a
  // read, safe from several threads at once.
  static constexpr int kGrowFirst = -2;
  int peek(Voxel v) const { return peek_cell(cell_of(v)); }
  // The cell peek(v) reads: v clamped to the grid.
  std::size_t cell_of(Voxel v) const {
    const auto& d = solid_.geometry.dims;
    for (int a = 0; a < 3; ++a) v[a] = std::max(0, std::min(d[a] - 1, v[a]));
    return solid_.geometry.index(v);
  }
  int peek_cell(std::size_t c) const {
    if (field_[c] < 0 && !frontier_empty()) return kGrowFirst;
    return field_[c];
  }
  // One more layer while fewer than kShell are grown, then the rest of the grid: false when
  // the field is already complete.
  bool grow() {
    if (frontier_empty()) return false;
    grow_layers(layers_ < kShell ? 1 : -1);
    return true;
  }

 private:
  static constexpr int kShell = 3;

  // neighbour_offsets_26() as linear index offsets, in the same order.
  static std::array<std::ptrdiff_t, 26> linear_offsets(const GridGeometry& g) {
    const auto& offs = neighbour_offsets_26();
    std::array<std::ptrdiff_t, 26> lin{};
    for (std::size_t i = 0; i < offs.size(); ++i)
      lin[i] = offs[i][0] + std::ptrdiff_t(g.dims[0]) * (offs[i][1] + std::ptrdiff_t(g.dims[1]) * offs[i][2]);
    return lin;
  }
  // f(n) for the in-grid 26-neighbours n of cell c, in the order of neighbour_offsets_26(): by
  // linear offsets away from the grid's outer layer.
  template <typename F>
  void for_each_neighbour(std::size_t c, F&& f) const {
    const GridGeometry& g = solid_.geometry;
    const Voxel v = g.voxel(c);
    const auto& d = g.dims;
    if (v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] < d[0] - 1 && v[1] < d[1] - 1 && v[2] < d[2] - 1) {
      for (std::ptrdiff_t o : lin_) f(std::size_t(std::ptrdiff_t(c) + o));
      return;
    }
    for (const Voxel& o : neighbour_offsets_26()) {
      const int x = v[0] + o[0], y = v[1] + o[1], z = v[2] + o[2];
      if (g.contains(x, y, z)) f(g.index(x, y, z));
    }
  }

  // The cells the next layer grows from: the seed, then the last layer grown.
  bool frontier_empty() const { return layers_ == 0 ? seed_.empty() : front_ == grown_.size(); }

  // Breadth-first growth by `layers` cells (-1: until the grid is full). Each layer is appended
  // to grown_ and is the next layer's frontier (read by index: grown_ grows meanwhile). Serial:
  // a parallel layer (claim the neighbours, then label them in frontier order) doubles its work,
  // and the frame votes, two at once, have no idle core to spend it on.
  void grow_layers(int layers) {
    for (int layer = 0; (layers < 0 || layer < layers) && !frontier_empty(); ++layer, ++layers_) {
      const std::size_t begin = layers_ == 0 ? 0 : front_, end = layers_ == 0 ? seed_.size() : grown_.size();
      const std::vector<std::size_t>& from = layers_ == 0 ? seed_ : grown_;
      front_ = grown_.size();
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t c = from[i];
        const int32_t label = field_[c];
        for_each_neighbour(c, [&](std::size_t n) {
          if (field_[n] >= 0) return;
          field_[n] = label;
          grown_.push_back(n);
        });
      }
      if (layers_ == 0) seed_ = {};
    }
  }

  const VoxelGrid& solid_;
  std::vector<int32_t>& field_;
  const std::array<std::ptrdiff_t, 26> lin_;
  std::vector<std::size_t> seed_;   // the first layer's frontier
  std::vector<std::size_t> grown_;  // the cells grow_layers() labelled, layer by layer
  std::size_t front_ = 0;           // where the last layer grown begins in grown_
  int layers_ = 0;                  // layers grown so far
};

// int(std::floor(x)) for the |x| < 2^31 of grid coordinates, without the rounding call: the
// truncation, one less where it rounded a negative non-integer up.
inline int floor_to_int(double x) {
  const int t = int(x);
  return t - int(double(t) > x);
}

// Vote with ties to the lowest id. votes: (label, weight) accumulated in a small vector.
int majority(const std::vector<std::pair<int, double>>& votes) {
  int best = -1;
  double best_w = -1.0;
  for (const auto& [l, w] : votes)
    if (w > best_w || (w == best_w && l < best)) {
      best = l;
      best_w = w;
    }
  return best;
}

void add_vote(std::vector<std::pair<int, double>>& votes, int label, double w) {
  for (auto& v : votes)
    if (v.first == label) {
      v.second += w;
      return;
    }
  votes.push_back({label, w});
}

}  // namespace

std::vector<int32_t> label_triangles(const MeshView& mesh, const VoxelGrid& solid,
                                     const std::vector<int32_t>& voxel_labels) {
  std::vector<int32_t> field = voxel_labels;
  return label_triangles_in_place(mesh, solid, field);
}

std::vector<int32_t> label_triangles_in_place(const MeshView& mesh, const VoxelGrid& solid,
                                              std::vector<int32_t>& voxel_labels) {
  const GridGeometry& g = solid.geometry;
  if (voxel_labels.size() != g.size())
    throw InvalidInputError("label_triangles: voxel_labels must have one entry per grid cell");
  if (solid.cells.size() != g.size())
    throw InvalidInputError("label_triangles: the solid's cells do not match its dimensions");
  std::vector<int32_t> out(mesh.num_triangles, -1);
  bool any = false;
  for (int32_t l : voxel_labels)
    if (l >= 0) {
      any = true;
      break;
    }
  if (!any || mesh.num_triangles == 0) return out;
  VoxelLabelLookup lookup(solid, voxel_labels);
  const double inv = 1.0 / g.voxel_size;
  // The label of triangle t by its samples' vote; false when a sample needs the field grown
  // further first.
  auto label_of = [&](std::size_t t, std::vector<std::pair<int, double>>& votes, int32_t& label) {
    const int32_t* tri = mesh.triangles + 3 * t;
    const double* a = mesh.vertices + 3 * tri[0];
    const double* b = mesh.vertices + 3 * tri[1];
    const double* c = mesh.vertices + 3 * tri[2];
    // Subdivision count: about two samples per voxel along the longest edge, at most 16 per
    // edge (256 samples); the samples are the centroids of the n^2 sub-triangles.
    double longest = 0;
    for (int e = 0; e < 3; ++e) {
      const double* p = e == 0 ? a : e == 1 ? b : c;
      const double* q = e == 0 ? b : e == 1 ? c : a;
      const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
      longest = std::max(longest, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    constexpr int kMaxSubdivision = 16;
    const int n = std::max(1, std::min(kMaxSubdivision, int(std::ceil(2.0 * longest * inv))));
    votes.clear();
    // Neighbouring samples mostly fall in one cell: the last cell's answer and the last vote's
    // entry are kept, so a repeat costs neither a lookup nor a search (the same votes).
    std::size_t last_cell = std::size_t(-1), last_vote = 0;
    int last_label = -1;
    // The corners and the origin copied out of the mesh: held in registers across the samples.
    const double A[3] = {a[0], a[1], a[2]}, B[3] = {b[0], b[1], b[2]}, C[3] = {c[0], c[1], c[2]};
    const double O[3] = {g.origin[0], g.origin[1], g.origin[2]};
    auto sample = [&](double u, double v) {
      const double w = 1.0 - u - v;
      Voxel vox;
      for (int k = 0; k < 3; ++k) {
        const double p = w * A[k] + u * B[k] + v * C[k];
        vox[k] = floor_to_int((p - O[k]) * inv + 0.5);
      }
      const std::size_t cell = lookup.cell_of(vox);
      if (cell != last_cell) {
        last_cell = cell;
        last_label = lookup.peek_cell(cell);
        if (last_label >= 0) {  // add_vote, keeping the entry's place
          for (last_vote = 0; last_vote < votes.size() && votes[last_vote].first != last_label; ++last_vote) {
          }
          if (last_vote == votes.size()) votes.push_back({last_label, 0.0});
        }
      }
      if (last_label >= 0) votes[last_vote].second += 1.0;
      return last_label != VoxelLabelLookup::kGrowFirst;
    };
    // The sample parameters (i + 1/3) / n and (i + 2/3) / n, once per triangle.
    std::array<double, kMaxSubdivision> third{}, two_thirds{};
    for (int i = 0; i < n; ++i) {
      third[i] = (i + 1.0 / 3.0) / n;
      two_thirds[i] = (i + 2.0 / 3.0) / n;
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        if (!sample(third[i], third[j])) return false;
        if (i + j <= n - 2 && !sample(two_thirds[i], two_thirds[j])) return false;
      }
    label = majority(votes);
    return true;
  };
  // Triangles are independent once the field is grown: they vote in parallel, each writing its
  // own label; the few with a sample beyond the grown layers vote again after the next growth
  // (a layer gives every cell the same label whenever it is grown, so the answers are those of
  // one-by-one voting).
  std::vector<char> later(mesh.num_triangles, 0);
  auto vote_all = [&](bool only_later) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.num_triangles, 512),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        std::vector<std::pair<int, double>> votes;
                        for (std::size_t t = r.begin(); t != r.end(); ++t)
                          if (!only_later || later[t]) later[t] = !label_of(t, votes, out[t]);
                      });
  };
  lookup.grow();
  vote_all(false);
  while (std::find(later.begin(), later.end(), 1) != later.end() && lookup.grow()) vote_all(true);
  return out;
}

std::vector<int32_t> face_labels_from_triangles(const MeshView& mesh, const std::vector<int32_t>& triangle_labels,
                                                const std::vector<int32_t>& triangle_face, int num_faces) {
  if (triangle_labels.size() != mesh.num_triangles || triangle_face.size() != mesh.num_triangles)
    throw InvalidInputError("face_labels_from_triangles: need one label and one face index per triangle");
  if (num_faces < 0) throw InvalidInputError("face_labels_from_triangles: num_faces must be >= 0");
  std::vector<std::vector<std::pair<int, double>>> votes(num_faces);
  std::vector<std::vector<std::pair<int, double>>> counts(num_faces);
  for (std::size_t t = 0; t < mesh.num_triangles; ++t) {
    const int f = triangle_face[t];
    if (f < 0 || f >= num_faces)
      throw InvalidInputError("face_labels_from_triangles: triangle " + std::to_string(t) + " maps to face " +
                              std::to_string(f) + " outside [0, " + std::to_string(num_faces) + ")");
    const int l = triangle_labels[t];
    if (l < 0) continue;
    add_vote(votes[f], l, mesh.vertices && mesh.triangles ? triangle_area(mesh, t) : 0.0);
    add_vote(counts[f], l, 1.0);
  }
  std::vector<int32_t> out(num_faces, -1);
  for (int f = 0; f < num_faces; ++f) {
    double total = 0;
    for (auto& v : votes[f]) total += v.second;
    // Area vote; a face of zero area (degenerate polygon) falls back to counting triangles.
    out[f] = total > 0 ? majority(votes[f]) : majority(counts[f]);
  }
  return out;
}

namespace {

// The whole pipeline's peak, not only the voxelizer's: the grids alive at once (solid,
// skeleton, the feature transform's distance + site, voxel -> SV field, part labels, the
// labelling field) come to ~14 bytes a cell measured (quadruped at 512: 21 M cells, 342 MB
// peak RSS with Python); 24 bytes a cell leaves headroom for the per-SV and per-voxel lists.
constexpr std::size_t kPipelineBytesPerCell = 24;

// The memory limit covers the whole pipeline (kPipelineBytesPerCell): refused before any work.
void refuse_over_memory_limit(const MeshView& local, const DecomposeOptions& o) {
  const std::size_t cells = voxel_grid_geometry(local, o.voxelize).size();
  if (cells > o.voxelize.memory_limit_bytes / kPipelineBytesPerCell)
    throw ResourceLimitError("decomposing at resolution " + std::to_string(o.voxelize.resolution) + " needs about " +
                             std::to_string((cells * kPipelineBytesPerCell) >> 20) + " MB, above the limit of " +
                             std::to_string(o.voxelize.memory_limit_bytes >> 20) +
                             " MB: lower the resolution or raise memory_limit_bytes");
}

// Stages 1-6 on the mesh expressed in `frame` (validated by the caller): fills r.frame,
// r.voxels .. r.triangle_labels and their timings.
void run_in_frame(const MeshView& mesh, const ShapeFrame& frame, const DecomposeOptions& o, const Progress& progress,
                  DecomposeResult& r, StageClock& clock) {
  r.frame = frame;
  std::vector<double> local_vertices;
  MeshView local = mesh;
  if (!frame.is_identity()) {
    local_vertices = vertices_in_frame(mesh, frame);
    local.vertices = local_vertices.data();
  }
  refuse_over_memory_limit(local, o);
  r.voxels = clock.run("voxelize", [&] { return voxelize_mesh(local, o.voxelize, progress); });
  const VoxelGrid& solid = r.voxels.solid;
  ThinningResult thin = clock.run("thin", [&] { return thin_curve_skeleton(solid, o.thinning, progress); });
  SkeletonGraph graph = clock.run("graph", [&] {
    progress.update("graph", 0.0);
    SkeletonGraph gr = build_skeleton_graph(thin.skeleton_voxels, solid.geometry, o.graph, progress);
    progress.update("graph", 1.0);
    return gr;
  });
  thin = ThinningResult{};  // the skeleton voxels live on in the graph
  // The refinement's Radius(K) (sub-branch removal) and stage 5 search the same SVs unless a
  // sub-branch was removed: the feature transform of the first is kept for the second.
  SvFeatureTransform transform;
  SurfaceRadiiOptions refine_radii;  // what refine_skeleton's own Radius(K) uses
  const SvRadiusFunction sv_radius = [&](const std::vector<Voxel>& positions) {
    return assign_surface_voxels(solid, positions, refine_radii, progress, transform).sv_radius;
  };
  r.skeleton =
      clock.run("refine", [&] { return refine_skeleton(graph, solid, o.refine, o.graph, sv_radius, progress); });
  graph = SkeletonGraph{};
  SurfaceRadiiOptions ro = o.radii;
  ro.assign_all_object_voxels = true;  // Step 1 of §4.4 labels every object voxel
  r.surface =
      clock.run("radii", [&] { return assign_surface_voxels(solid, r.skeleton.positions, ro, progress, transform); });
  r.parts =
      clock.run("decompose", [&] { return decompose_parts(solid, r.skeleton, r.surface, o.decomposition, progress); });
  // The per-voxel SV field has served its purpose; the result keeps the per-surface lists.
  r.surface.voxel_sv = {};
  r.triangle_labels = clock.run("label", [&] {
    progress.update("label", 0.0);
    auto l = label_triangles_in_place(local, solid, r.parts.voxel_labels);
    progress.update("label", 1.0);
    return l;
  });
}

// The six right-handed orderings of the principal axes used for the vote: the three cyclic
// ones, and each with its first two axes swapped and the third reversed.
std::vector<ShapeFrame> vote_frames(const ShapeFrame& base, int count) {
  static constexpr int kOrder[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {1, 0, 2}, {2, 1, 0}, {0, 2, 1}};
  std::vector<ShapeFrame> out;
  for (int k = 0; k < count && k < 6; ++k) {
    ShapeFrame f;
    for (int a = 0; a < 3; ++a) {
      const double sign = (k >= 3 && a == 2) ? -1.0 : 1.0;
      for (int c = 0; c < 3; ++c) f.axes[a][c] = sign * base.axes[kOrder[k][a]][c];
    }
    out.push_back(f);
  }
  return out;
}

// Area-weighted Rand-index error between two labellings of the same triangles
// (docs/algorithms.md, "Segmentation scores: Rand-index error"), both ways round: {a against
// b, b against a}. The labels are -1 (none) or part ids, so a dense contingency table serves,
// built once for both; each error is summed in the order of its own labels (a's sizes, b's
// sizes, then the table by a's label, then b's), the same sum to the last bit as two separate
// computations would give.
std::array<double, 2> rand_index_errors(const std::vector<int32_t>& a, const std::vector<int32_t>& b,
                                        const std::vector<double>& w) {
  int32_t max_a = -1, max_b = -1;
  for (std::size_t t = 0; t < a.size(); ++t) {
    max_a = std::max(max_a, a[t]);
    max_b = std::max(max_b, b[t]);
  }
  const std::size_t na = std::size_t(max_a) + 2, nb = std::size_t(max_b) + 2;  // index: label + 1
  std::vector<double> both(na * nb, 0.0), in_a(na, 0.0), in_b(nb, 0.0);
  double total = 0;
  for (std::size_t t = 0; t < a.size(); ++t) {
    const std::size_t i = std::size_t(a[t] + 1), j = std::size_t(b[t] + 1);
    both[i * nb + j] += w[t];
    in_a[i] += w[t];
    in_b[j] += w[t];
    total += w[t];
  }
  if (!(total > 0)) return {0.0, 0.0};
  // Labels no triangle has add 0 to the sums: the same as leaving them out.
  double ab = 0, ba = 0;
  for (double v : in_a) ab += v * v;
  for (double v : in_b) {
    ab += v * v;
    ba += v * v;
  }
  for (double v : in_a) ba += v * v;
  for (std::size_t i = 0; i < na; ++i)
    for (std::size_t j = 0; j < nb; ++j) ab -= 2.0 * both[i * nb + j] * both[i * nb + j];
  for (std::size_t j = 0; j < nb; ++j)
    for (std::size_t i = 0; i < na; ++i) ba -= 2.0 * both[i * nb + j] * both[i * nb + j];
  return {std::max(0.0, ab / (total * total)), std::max(0.0, ba / (total * total))};
}

// The decompositions of the vote: per ordering its triangle labels, and its whole result when
// it is kept (the votes ran at the requested resolution and their grids are small).
struct VoteResults {
  std::vector<std::vector<int32_t>> labels;
  std::vector<std::unique_ptr<DecomposeResult>> kept;
};

// One run of the votes, shared by the threads doing them. A vote's result is stored by its
// index, so the outcome does not depend on which thread ran it. Progress of stage "orient" is
// reported from the calling thread only (the Python callback takes the GIL there): every vote
// records its share in an atomic and the calling thread sums them, during its own votes'
// callbacks and, once it has none left, whenever a vote ends or every few milliseconds. A
// cancel (the caller's token, an error in the caller's callback or in any vote) sets `stop_`,
// which every vote checks at its next progress update.
class VoteRun {
 public:
  VoteRun(const MeshView& mesh, const std::vector<ShapeFrame>& frames, const DecomposeOptions& o, bool keep,
          const Progress& progress)
      : mesh_(mesh), frames_(frames), o_(o), keep_(keep), progress_(progress), done_(frames.size()),
        errors_(frames.size()) {
    out_.labels.resize(frames.size());
    out_.kept.resize(frames.size());
    for (auto& d : done_) d.store(0.0);
  }

  // Runs votes until none is left or the run is stopped; never throws (errors are kept).
  void work(bool caller) {
    while (!stop_.is_cancelled()) {
      const std::size_t k = next_.fetch_add(1);
      if (k >= frames_.size()) return;
      try {
        vote(k, caller);
      } catch (...) {
        errors_[k] = std::current_exception();
        stop_.cancel();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++ended_;
      }
      wake_.notify_all();
    }
  }

  // Calling thread, its own votes done: reports and passes a cancel on until every vote
  // begun has ended.
  void report_until_done() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (ended_ < std::min(next_.load(), frames_.size())) {
      wake_.wait_for(lock, std::chrono::milliseconds(20));
      if (caller_error_) continue;
      lock.unlock();
      try {
        if (progress_.is_cancelled()) throw CancelledError();
        if (!stop_.is_cancelled()) report();
      } catch (...) {
        caller_error_ = std::current_exception();
        stop_.cancel();
      }
      lock.lock();
    }
  }

  // The results, or one error for the caller: the first (by vote) that is not a cancel, else
  // the first cancel.
  VoteResults results() {
    std::exception_ptr first_cancel = caller_error_;
    for (const std::exception_ptr& e : errors_) {
      if (!e) continue;
      try {
        std::rethrow_exception(e);
      } catch (const CancelledError&) {
        if (!first_cancel) first_cancel = e;
      }
    }
    if (first_cancel) std::rethrow_exception(first_cancel);
    return std::move(out_);
  }

 private:
  void report() {  // calling thread only
    double sum = 0.0;
    for (const auto& d : done_) sum += d.load();
    reported_ = std::max(reported_, sum / double(done_.size()));
    progress_.update("orient", reported_);
  }

  void vote(std::size_t k, bool caller) {
    Progress quiet;
    quiet.cancel = caller ? progress_.cancel : &stop_;
    double last = 0.0;
    quiet.callback = [&](const std::string&, double f) {
      // A vote's stages each run 0 -> 1: its share grows with the furthest fraction seen.
      last = std::max(last, std::min(1.0, f));
      done_[k].store(0.9 * last);
      if (!caller) {
        if (progress_.is_cancelled()) throw CancelledError();
        return;
      }
      if (stop_.is_cancelled()) throw CancelledError();
      report();
    };
    auto result = std::make_unique<DecomposeResult>();
    StageClock clock(&result->timings);
    run_in_frame(mesh_, frames_[k], o_, quiet, *result, clock);
    out_.labels[k] = keep_ ? result->triangle_labels : std::move(result->triangle_labels);
    if (keep_) out_.kept[k] = std::move(result);
    done_[k].store(1.0);
    if (caller) report();
  }

  const MeshView& mesh_;
  const std::vector<ShapeFrame>& frames_;
  const DecomposeOptions& o_;
  const bool keep_;
  const Progress& progress_;
  VoteResults out_;
  std::vector<std::atomic<double>> done_;  // per vote: its share of the stage, 0..1
  std::vector<std::exception_ptr> errors_;
  std::exception_ptr caller_error_;
  double reported_ = 0.0;
  std::atomic<std::size_t> next_{0};  // the next vote to begin
  std::size_t ended_ = 0;             // votes ended (guarded by mutex_)
  CancelToken stop_;
  std::mutex mutex_;
  std::condition_variable wake_;
};

// Runs the votes, up to `threads` at once: the calling thread and threads - 1 TBB tasks (fewer
// when TBB has fewer workers). Each runs its votes isolated, so a thread waiting inside a
// vote's own parallel loops never picks up another vote: a thread holds one vote's grids.
VoteResults run_votes(const MeshView& mesh, const std::vector<ShapeFrame>& frames, const DecomposeOptions& o,
                      bool keep, int threads, const Progress& progress) {
  VoteRun run(mesh, frames, o, keep, progress);
  tbb::task_group helpers;
  for (int t = 1; t < std::min(threads, int(frames.size())); ++t)
    helpers.run([&run] { tbb::this_task_arena::isolate([&run] { run.work(false); }); });
  tbb::this_task_arena::isolate([&run] { run.work(true); });
  run.report_until_done();
  helpers.wait();
  return run.results();
}

// Keeping every vote's whole result (to hand the winner on without running it again) holds
// about this much per grid cell: the solid (1 byte), the part labels (4) and the surface lists.
constexpr std::size_t kKeptBytesPerCell = 6;
// ... and is done only when the votes' results together stay below this: always at the default
// 80, up to about 128 for most shapes. Above, the winner runs again: at 256, votes one at a time,
// a 96 MB limit raised the peak from 88-154 MB to 130-210 MB (PSB, six models) for one frame of
// seven saved.
constexpr std::size_t kKeptBytesLimit = std::size_t(48) << 20;

// The frame vote: its frames, the options its runs use (at min(resolution, vote_resolution)),
// whether their whole results are kept and how many run at once.
struct VotePlan {
  std::vector<ShapeFrame> frames;
  DecomposeOptions options;
  bool keep = false;
  int threads = 1;
};

// options: as the caller gave them; o: scaled to the final resolution.
VotePlan plan_votes(const MeshView& mesh, const ShapeFrame& frame, const DecomposeOptions& options,
                    const DecomposeOptions& o) {
  VotePlan plan;
  plan.frames = vote_frames(frame, o.frame_votes);
  const int vote_resolution = std::min(options.voxelize.resolution, options.vote_resolution);
  DecomposeOptions vote_options = options;
  vote_options.voxelize.resolution = vote_resolution;
  plan.options = scaled_options(vote_options);
  std::size_t cells = 0;
  {
    MeshView local = mesh;
    const std::vector<double> local_vertices = vertices_in_frame(mesh, plan.frames[0]);
    local.vertices = local_vertices.data();
    // Every ordering's box is the same box with its sides permuted: the same number of cells,
    // so a final run over the limit is refused here, before the votes do any work.
    refuse_over_memory_limit(local, o);
    cells = std::max<std::size_t>(1, voxel_grid_geometry(local, plan.options.voxelize).size());
  }
  plan.keep = vote_resolution == options.voxelize.resolution &&
              cells <= kKeptBytesLimit / (kKeptBytesPerCell * plan.frames.size());
  // Votes running at once each hold a pipeline's grids: no more of them than the memory
  // limit admits (one always runs; a single vote above the limit is refused by run_in_frame).
  const std::size_t admitted = o.voxelize.memory_limit_bytes / (cells * kPipelineBytesPerCell);
  plan.threads = int(std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(o.vote_threads), admitted)));
  return plan;
}

std::vector<double> triangle_areas(const MeshView& mesh) {
  std::vector<double> area(mesh.num_triangles);
  for (std::size_t t = 0; t < mesh.num_triangles; ++t) area[t] = triangle_area(mesh, t);
  return area;
}

// The labelling that agrees best with the others: the least sum of its Rand-index errors
// against them (ties: the first).
std::size_t medoid(const std::vector<std::vector<int32_t>>& labels, const std::vector<double>& area) {
  const std::size_t n = labels.size();
  std::vector<double> error(n * n, 0.0);  // [k * n + q]: k's labelling against q's
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t q = k + 1; q < n; ++q) {
      const std::array<double, 2> e = rand_index_errors(labels[k], labels[q], area);
      error[k * n + q] = e[0];
      error[q * n + k] = e[1];
    }
  std::size_t best = 0;
  double best_sum = -1.0;
  for (std::size_t k = 0; k < n; ++k) {
    double sum = 0.0;
    for (std::size_t q = 0; q < n; ++q)
      if (q != k) sum += error[k * n + q];
    if (best_sum < 0.0 || sum < best_sum - 1e-12) {
      best_sum = sum;
      best = k;
    }
  }
  return best;
}

// The winner ran with exactly the options of the final run: its result is the result. Its
// stage timings (measured inside "orient") follow validate and orient, and "orient" keeps only
// what the vote cost beyond them, so the stages stay disjoint and sum to the call's time (a
// report's per-stage figures add up; the frame is the winner's stages).
void take_kept_winner(std::unique_ptr<DecomposeResult> winner, DecomposeResult& r) {
  std::vector<StageTiming> timings = std::move(r.timings);
  r = std::move(*winner);
  double winner_ms = 0.0;
  for (const StageTiming& t : r.timings) winner_ms += t.ms;
  for (StageTiming& t : timings)
    if (t.stage == "orient") t.ms = std::max(0.0, t.ms - winner_ms);
  timings.insert(timings.end(), r.timings.begin(), r.timings.end());
  r.timings = std::move(timings);
}

}  // namespace

DecomposeResult decompose_mesh(const MeshView& mesh, const DecomposeOptions& options, const Progress& progress) {
  DecomposeResult r;
  StageClock clock(&r.timings);
  const DecomposeOptions o = scaled_options(options);
  if (o.frame_votes < 1 || o.frame_votes > 6)
    throw InvalidInputError("frame_votes must be 1..6 (orderings of the principal axes to decompose in), got " +
                            std::to_string(o.frame_votes));
  if (o.vote_resolution < 16 || o.vote_resolution > 512)
    throw InvalidInputError("vote_resolution must be 16..512 (the resolution the frame votes decompose at), got " +
                            std::to_string(o.vote_resolution));
  if (o.vote_threads < 1 || o.vote_threads > 6)
    throw InvalidInputError("vote_threads must be 1..6 (frame votes running at once), got " +
                            std::to_string(o.vote_threads));

  // Everything after validation runs on the mesh expressed in its own frame (§4.2;
  // docs/algorithms.md, *Rotation invariance*): same triangles, so the labels map back to the
  // input one to one. The frame is part of the "validate" stage (a pass over the triangles).
  ShapeFrame frame;
  clock.run("validate", [&] {
    progress.update("validate", 0.0);
    validate_mesh(mesh);
    if (o.align_to_shape) frame = mesh_shape_frame(mesh);
    progress.update("validate", 1.0);
  });
  if (o.align_to_shape && o.frame_votes > 1) {
    // The thinning's templates and sub-iteration order are not symmetric under permutations
    // of the grid axes, so which principal axis runs along which grid axis changes the
    // skeleton of thin or diagonal parts (PSB, 28 models: Rand-index error against the humans
    // 0.143 to 0.156 between orderings). Every ordering is decomposed and the labelling that
    // agrees best with the others (the medoid under the area-weighted Rand-index error; ties:
    // the first) is kept: the same choice for a turned copy, and less dependence on the
    // thinning's directions (docs/algorithms.md, "Rotation invariance"). The votes run at
    // min(resolution, vote_resolution): the choice is still the shape's alone (a turned copy
    // picks the same), for a fraction of the cost; how much of the segmentation gain carries
    // over to a finer final run is measured there ("the vote's cost").
    const VotePlan plan = plan_votes(mesh, frame, options, o);
    VoteResults votes = clock.run("orient", [&] {
      progress.update("orient", 0.0);
      VoteResults v = run_votes(mesh, plan.frames, plan.options, plan.keep, plan.threads, progress);
      progress.update("orient", 1.0);
      return v;
    });
    const std::size_t best = medoid(votes.labels, triangle_areas(mesh));
    frame = plan.frames[best];
    if (plan.keep) {
      take_kept_winner(std::move(votes.kept[best]), r);
      return r;
    }
  }
  run_in_frame(mesh, frame, o, progress, r, clock);
  return r;
}

}  // namespace skelform
