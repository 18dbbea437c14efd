// Stage 6 (§4.4): skeleton-guided shape decomposition.
//
// Step 1   every object voxel goes to its nearest visible SV (Eq. 4.2; interior voxels too,
//          see nearest_visible_sv_field) and so to that SV's skeleton group.
// Step 2.A the base part is the group of minimal weighted accumulated distance (Eq. 4.5) with
//          path distances along the skeleton (Eq. 4.6); one base per skeleton component.
// Step 2.B from the base outward (breadth first over joints) every protruding group is
//          trimmed at its boundary: the segment joint..boundary is invalidated (its voxels
//          go to the parent part) or, for the nearly parallel continuation of the base,
//          merged into the base skeleton. The remainder is a protruding part.
// Step 2.C protruding parts are split at their turning points.
// Then parts below min_part_fraction of the surface are merged into their largest skeleton
// neighbour (noise), and ids are made contiguous: base 0, the others by lowest SV index.
// This file checks the inputs and runs the steps; each step has its source in detail/
// (detail/decomposer.h lists them).
//
// Where the dissertation is vague, the choices made (each also marked "Choice:" in the steps):
//  - Interior voxels use the same nearest-visible-SV rule as surface voxels; voxels with no
//    visible SV take the label of their nearest labelled 26-neighbour (breadth-first fill).
//  - Joint SVs (shared by several groups) count for no group in Eq. 4.5; one base per
//    skeleton component; the base of the largest component is part 0.
//  - A base group that runs from a joint to an End-SV is trimmed at a radius jump, or
//    without one where it leaves the joint's radius (a star: the body is the joint region
//    and every group an arm).
//  - Boundary search window: delta1/delta2 are the mean/max radius of the parent SVs that
//    are nearest to the protruding group's SVs (the base radii where the group attaches).
//    The lower bound is search_lower_ratio x delta1 - eps, not delta1 - eps: bodies are not
//    round, and a leg leaves a flat trunk well inside the trunk's mean radius. The jump is
//    searched out to jump_search_factor x (delta2 + eps) (the parent skeleton stops short of
//    its body's rounded ends); without a jump the boundary is K_e, the last SV within
//    delta2 + eps. A jump: Radius(K_i) >= (1 + radius_jump_ratio) x the median radius of the
//    next 3 SVs outward, and by at least min_radius_jump voxels; the outermost one counts.
//    A joint-to-joint group that never leaves delta2 + eps of the parent is the parent's.
//  - Merging needs, besides the angle >= merge_angle_deg at an end of the base skeleton, a
//    protruding group at least merge_min_radius_ratio as thick as the base there and a base
//    direction at least merge_min_base_length x delta1 long (a plier's short hinge has no
//    direction to continue). At most one group merges per base end. Measured on the PSB
//    models, looser merging swallows limbs (plier handles, ant bodies, a teddy's head).
//  - Below the base the same trimming (invalidation) applies at every joint against the
//    parent part (a finger's skeleton intrudes into the palm as a leg's into the trunk).
//  - Step 2.C splits only parts at most split_max_radius_ratio as thick as their parent,
//    never leaving a piece shorter than min_split_svs SVs.
//  - Tiny parts: below min_part_fraction of the surface voxels (what the per-face labels see;
//    a thin leg has little volume but a fair share of surface), merged smallest first into
//    their skeleton neighbour with the most voxels (an isolated component: into the part of
//    the nearest SV).
#include "skelform/parts/decompose.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "detail/decomposer.h"
#include "skelform/core/errors.h"

namespace skelform {

namespace {

// A number for a message: "%g", the shortest that still reads as the value given.
std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The options a caller can get wrong in a way that would hang or mislead, refused with the
// range they must lie in (NaN fails every comparison, so it is refused too).
void check_options(const DecompositionOptions& o) {
  auto in_range = [](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      throw InvalidInputError(std::string("decomposition option ") + name + " must be in [" + format_number(lo) +
                              ", " + format_number(hi) + "], got " + format_number(v));
  };
  // Named as Python names them (cut_justification's fields under their own names, plate_waist's
  // as plate_waist_<field>).
  const CutJustificationOptions& c = o.cut_justification;
  in_range("cut_radius_ratio", c.cut_radius_ratio, 0.0, 1.0);
  in_range("crease_concavity", c.crease_concavity, -1.0, 1.0);
  in_range("crease_share", c.crease_share, 0.0, 1.0);
  // The ball is enumerated voxel by voxel for every rim voxel: 32 voxels (137,000 offsets)
  // already covers the default 3 at resolution 512 with room to spare.
  in_range("crease_ball_radius (voxels, after scaling with the resolution)", c.crease_ball_radius, 0.5, 32.0);
  in_range("crease_min_sectors", c.crease_min_sectors, 0, 8);
  in_range("plate_thickness_ratio", c.plate_thickness_ratio, 0.0, 1.0);
  in_range("plate_union_thickness", c.plate_union_thickness, 0.0, 100.0);
  in_range("min_cycle_svs", c.min_cycle_svs, 1, 1e9);
  in_range("step_plate_ratio", o.step_plate_ratio, 0.0, 1.0);
  in_range("radius_step_ratio", o.radius_step_ratio, 1.0, 1e9);
  in_range("min_part_fraction", o.min_part_fraction, 0.0, 1.0);
  in_range("joint_stub_ratio", o.joint_stub_ratio, 0.0, 1.0);
  in_range("leave_radius_ratio", o.leave_radius_ratio, 0.0, 1.0);
  in_range("plate_waist_ratio", o.plate_waist.ratio, 0.0, 1.0);
  in_range("plate_waist_thickness_ratio", o.plate_waist.thickness_ratio, 0.0, 1.0);
  in_range("plate_waist_min_side_fraction", o.plate_waist.min_side_fraction, 0.0, 0.5);
  in_range("plate_waist_min_voxels", o.plate_waist.min_voxels, 0, 1e9);
  in_range("solid_waist_ratio", o.solid_waist.ratio, 0.0, 1.0);
  in_range("solid_waist_min_side_fraction", o.solid_waist.min_side_fraction, 0.0, 0.5);
  in_range("solid_waist_plate_ratio", o.solid_waist.plate_ratio, 0.0, 1.0);
  in_range("solid_waist_min_voxels", o.solid_waist.min_voxels, 0, 1e9);
  in_range("solid_waist_body_roundness", o.solid_waist.body_roundness, 0.0, 1.0);
  in_range("profile_kink_deg", o.profile_kink_deg, 0.0, 180.0);
  in_range("profile_slope_svs", o.profile_slope_svs, 1, 1000);
  in_range("shell_thickness_ratio", o.shell_thickness_ratio, 0.0, 10.0);
  in_range("shell_normal_angle_deg", o.shell_normal_angle_deg, 0.0, 90.0);
  in_range("shell_bend_deg", o.shell_bend_deg, 0.0, 90.0);
}


}  // namespace

namespace detail {

void Decomposer::validate_inputs() const {
  check_options(opt_);
  if (solid_.cells.size() != solid_.geometry.size())
    throw InvalidInputError("decompose_parts: voxel grid cells do not match its dimensions");
  if (sk_.positions.size() != sk_.kinds.size() && !sk_.kinds.empty())
    throw InvalidInputError("decompose_parts: skeleton kinds and positions differ in length");
  for (const auto& grp : sk_.groups)
    for (int s : grp.svs)
      if (s < 0 || s >= n_)
        throw InvalidInputError("decompose_parts: a skeleton group refers to an SV index out of range");
}

// No skeleton: the whole object (`total` voxels) is one part.
void Decomposer::fill_single_part(PartDecomposition& out, int64_t total) const {
  out.num_parts = 1;
  out.base_part = 0;
  out.part_voxel_counts = {total};
  out.part_skeletons = {{}};
  out.part_limb = {0};
  out.part_parent = {-1};
  for_each_object_voxel([&](std::size_t c, const Voxel&) { out.voxel_labels[c] = 0; });
}


PartDecomposition Decomposer::run() {
  validate_inputs();
  progress_.update("decompose", 0.0);
  PartDecomposition out;
  // The output's labels are the decomposition's one grid-sized buffer: -1 at the background
  // throughout, the steps write the object voxels only (split_profile_cuts, then finish()).
  out.voxel_labels.assign(solid_.geometry.size(), -1);
  out.sv_part.assign(n_, -1);
  object_ = ObjectVoxels(solid_);
  const int64_t total = int64_t(object_.size());
  if (total == 0) return out;
  if (n_ == 0) {
    fill_single_part(out, total);
    return out;
  }
  build_graph();
  assign_voxels_to_svs();  // Step 1
  progress_.update("decompose", 0.3);
  smooth_radii();
  measure_groups(total);
  decompose_components();  // Steps 2.A, 2.B
  progress_.update("decompose", 0.7);
  assign_svs_outside_groups();
  split_turning_points();  // Step 2.C
  split_radius_steps();
  split_profile_cuts(out.voxel_labels);
  finish(out);
  progress_.update("decompose", 1.0);
  return out;
}


}  // namespace detail

PartDecomposition decompose_parts(const VoxelGrid& solid, const SkeletonGraph& skeleton,
                                  const SurfaceAssignment& surface, const DecompositionOptions& options,
                                  const Progress& progress) {
  detail::Decomposer d(solid, skeleton, surface, options, progress);
  return d.run();
}

}  // namespace skelform
