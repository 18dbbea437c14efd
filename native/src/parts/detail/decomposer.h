// Private to the parts family: the state of one decomposition (decompose.cpp, §4.4) and its
// steps, one source per step:
//   detail/initial_parts.cpp   Step 1 (voxels to SVs, Eq. 4.2), radii (Eq. 4.4), Step 2.A base (Eq. 4.5)
//   detail/boundary_walk.cpp   Step 2.B: the breadth-first walk from the base, boundary search, merging
//   detail/part_splits.cpp     Step 2.C turning points; radius steps (cut justification)
//   detail/part_merges.cpp     tiny parts, unjustified cuts, joint stubs, plate waists
//   detail/surface_cuts.cpp    profile cuts along a skeleton line, curved plates joined
//   detail/part_result.cpp     contiguous ids, limbs, parents, skeleton polylines
// Not installed, not part of the API.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "shortest_paths.h"
#include "voxel_moments.h"
#include "skelform/core/progress.h"
#include "skelform/parts/decompose.h"

namespace skelform {
namespace detail {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// Boundary search, "left the parent" (find_boundary): the radius must stay low over this many
// SVs (a dip two or three SVs long at a scale or a crease is not the end of the body), and a
// jump this many SVs past that point is still the one that made the radius fall.
inline constexpr int kLeaveWindowSvs = 5;
inline constexpr int kLeaveJumpMarginSvs = 3;

struct Part {
  std::vector<int> polyline;       // protruding parts: ordered SVs (outward from the parent)
  std::vector<int> turning;        // positions in polyline of turning points
  int parent = -1;
  bool is_base = false;
  bool turning_piece = false;      // cut from `parent` at a turning point (Step 2.C): same limb
};

// Union-find over internal part ids: the tiny-part merges of finish().
class PartMerges {
 public:
  explicit PartMerges(int num_parts) : root_(std::size_t(num_parts)) { std::iota(root_.begin(), root_.end(), 0); }
  int find(int p) {
    while (root_[p] != p) p = root_[p] = root_[root_[p]];
    return p;
  }
  void merge_into(int victim, int target) { root_[victim] = target; }
  void add_part() { root_.push_back(int(root_.size())); }  // a new part, its own root
  // Every part's current root, by part id (one find per part, for sweeps over many cells).
  std::vector<int> roots() {
    std::vector<int> out(root_.size());
    for (std::size_t p = 0; p < out.size(); ++p) out[p] = find(int(p));
    return out;
  }

 private:
  std::vector<int> root_;
};

class Decomposer {
 public:
  Decomposer(const VoxelGrid& solid, const SkeletonGraph& sk, const SurfaceAssignment& surface,
             const DecompositionOptions& opt, const Progress& progress)
      : solid_(solid), sk_(sk), surface_(surface), opt_(opt), progress_(progress), n_(int(sk.size())) {}

  PartDecomposition run();  // decompose.cpp

 private:
  // decompose.cpp: inputs and the degenerate case.
  void validate_inputs() const;
  void fill_single_part(PartDecomposition& out, int64_t total) const;

  // initial_parts.cpp: Step 1 and Step 2.A.
  void build_graph();
  void assign_voxels_to_svs();
  void smooth_radii();
  void measure_groups(int64_t total);
  int choose_base(const std::vector<int>& comp_groups) const;

  // boundary_walk.cpp: Step 2.B.
  void decompose_components();
  void process_component(int base_group);
  std::vector<int> oriented(int g, int j) const;
  enum class Mode { Invalidate, Merge, JumpOnly };
  int find_boundary(const std::vector<int>& k, const std::vector<int>& parent_svs, Mode mode, int first_turn,
                    double* delta1, double* child_radius) const;
  int left_parent_at(const std::vector<double>& d, const std::vector<double>& r, double delta1) const;
  std::vector<int> skeleton_svs_of(int part) const;
  void run_frontier();
  int merge_candidate(int j, int parent, const std::vector<int>& cand, const std::vector<int>& parent_svs) const;
  void trim_group(int g, int j, int parent, bool merge, const std::vector<int>& parent_svs);
  void assign_svs_outside_groups();

  // part_splits.cpp: Step 2.C and radius steps.
  void split_turning_points();
  void split_radius_steps();
  int split_open_polyline(int p);
  void split_closed_polyline(int p);
  const std::vector<detail::VoxelMoments>& sv_voxel_moments() const;

  // surface_cuts.cpp: cuts the surface proposes (profile cuts), curved plates joined.
  void split_profile_cuts(std::vector<int32_t>& scratch_labels);
  // Every object cell's part relabelled to its current root, in place (part_merges.cpp).
  void relabel_cells_to_roots(std::vector<int32_t>& part_of_cell, PartMerges& merges) const;
  void merge_curved_plates(std::vector<int32_t>& part_of_cell, PartMerges& merges, int main_base) const;
  std::vector<char> split_solid_waists(std::vector<int32_t>& part_of_cell, PartMerges& merges);

  // part_merges.cpp: the merges after the walk.
  std::vector<int64_t> label_voxels_by_owner(std::vector<int32_t>& part_of_cell) const;
  int64_t count_surface_voxels(const std::vector<int32_t>& part_of_cell, std::vector<int64_t>& per_part) const;
  int largest_base_part(const std::vector<int64_t>& count) const;
  int merge_target(int victim, PartMerges& merges, const std::vector<int64_t>& count) const;
  void merge_tiny_parts(PartMerges& merges, std::vector<int64_t>& count, std::vector<int64_t>& surface_count,
                        int64_t surface_total, int main_base) const;
  void merge_unjustified_cuts(std::vector<int32_t>& part_of_cell, PartMerges& merges, int main_base,
                              const std::vector<char>* judged = nullptr) const;
  void merge_joint_stubs(PartMerges& merges, std::vector<int64_t>& count, int main_base) const;
  void split_plate_waists(std::vector<int32_t>& part_of_cell, PartMerges& merges);
  int split_by_plane(int r, const std::vector<Voxel>& voxels, const std::array<double, 3>& origin,
                     const std::array<double, 3>& normal, std::vector<int32_t>& part_of_cell, PartMerges& merges);

  // part_result.cpp: from the walk's parts to the result.
  void finish(PartDecomposition& out);
  std::vector<int> final_part_ids(PartMerges& merges, int main_base, int& num_parts) const;
  void link_limbs_and_parents(PartDecomposition& out, PartMerges& merges, const std::vector<int>& final_id) const;
  std::vector<int> longest_path_in_part(const std::vector<int32_t>& sv_part, int part) const;
  void trace_part_skeletons(PartDecomposition& out, PartMerges& merges, const std::vector<int>& final_id) const;

  // f(c, v) for every object voxel in linear order: the sweeps of the decomposition visit the
  // object only (a 256^3 grid holds some 20 cells per object voxel).
  template <typename F>
  void for_each_object_voxel(F&& f) const {
    const std::vector<std::size_t>& cells = object_.cells();
    const std::vector<Voxel>& voxels = object_.voxels();
    for (std::size_t i = 0; i < cells.size(); ++i) f(cells[i], voxels[i]);
  }

  // Inputs.
  const VoxelGrid& solid_;
  const SkeletonGraph& sk_;
  const SurfaceAssignment& surface_;
  const DecompositionOptions& opt_;
  const Progress& progress_;
  const int n_;

  ObjectVoxels object_;  // the solid's (run())

  // Step 1: the SV graph, groups and components, the voxel field, radii, group measures.
  WeightedAdjacency adj_;  // SV graph
  std::vector<std::vector<int>> groups_of_sv_;
  std::vector<int> comp_of_sv_;
  std::vector<int32_t> own_voxel_sv_;         // per cell, when the caller's field needs repairs
  const std::vector<int32_t>* voxel_sv_ptr_ = nullptr;  // per cell: nearest visible SV (-1 background)
  std::vector<double> radius_;     // per SV, smoothed
  std::vector<int64_t> group_size_;
  std::vector<std::array<double, 3>> group_centre_;
  std::array<double, 3> model_centre_{0, 0, 0};

  // Steps 2.A-2.C: the parts of the walk.
  std::vector<Part> parts_;
  std::vector<int> owner_;        // per SV: part, -1 unassigned
  std::vector<char> invalid_;     // per SV: invalidated (Step 2.B)
  std::vector<char> group_done_;
  std::deque<std::pair<int, int>> frontier_;  // (joint SV, owning part)
  std::vector<char> is_base_end_;              // per SV: an end of the base skeleton
  std::vector<std::array<double, 3>> base_end_dir_;
  mutable std::vector<int> joint_stubs_;  // parts merge_joint_stubs merged into their limb's next piece
  mutable std::vector<detail::VoxelMoments> sv_moments_;  // sv_voxel_moments(), once computed
};

}  // namespace detail
}  // namespace skelform
