// §4.3.2 orchestration: replacing filter -> feature-preserving smoothing -> sub-branch removal
// (with merging) -> turning points on the final groups.
#include "skelform/skeleton/skeleton_refine.h"

#include "skelform/skeleton/remove_sub_branches.h"
#include "skelform/skeleton/replace_close_joints.h"
#include "skelform/skeleton/skeleton_graph_edit.h"
#include "skelform/skeleton/smooth_skeleton.h"

namespace skelform {

SkeletonGraph refine_skeleton(const SkeletonGraph& graph, const VoxelGrid& solid, const RefineOptions& options,
                              const SkeletonGraphOptions& graph_options, const SvRadiusFunction& sv_radius,
                              const Progress& progress) {
  progress.update("refine", 0.0);
  SkeletonGraph g = graph;
  if (options.replace_close_joints) {
    ReplaceJointsOptions ro;
    ro.max_distance = options.replace_joint_distance;
    g = replace_close_joints(g, ro, progress).graph;
  }
  progress.update("refine", 0.25);
  if (options.smooth) {
    SmoothOptions so;
    so.max_iterations = options.smoothing_max_iterations;
    so.max_offset = options.smoothing_max_offset;
    so.max_half_window = options.smoothing_max_half_window;
    g = smooth_skeleton(g, solid, so, graph_options, progress).graph;
  }
  progress.update("refine", 0.5);
  if (options.remove_sub_branches && sv_radius) {
    SubBranchOptions sb;
    sb.min_angle_deg = options.sub_branch_min_angle_deg;
    sb.max_angle_deg = options.sub_branch_max_angle_deg;
    sb.angle_svs = options.sub_branch_angle_svs;
    // Radius (Eq. 4.4) is by far the most expensive input; only compute it when conditions I
    // and II leave something for condition III to decide.
    if (has_sub_branch_candidate(g, sb)) g = remove_sub_branches(g, sv_radius(g.positions), sb, progress).graph;
  }
  progress.update("refine", 0.9);
  merge_groups_at_degree_two_joints(g);
  refresh_turning_points(g, graph_options);
  progress.update("refine", 1.0);
  return g;
}

SkeletonGraph refine_skeleton(const SkeletonGraph& graph, const VoxelGrid& solid, const RefineOptions& options,
                              const SkeletonGraphOptions& graph_options, const Progress& progress) {
  SvRadiusFunction radii = [&solid, &progress](const std::vector<Voxel>& positions) {
    return assign_surface_voxels(solid, positions, SurfaceRadiiOptions{}, progress).sv_radius;
  };
  return refine_skeleton(graph, solid, options, graph_options, radii, progress);
}

}  // namespace skelform
