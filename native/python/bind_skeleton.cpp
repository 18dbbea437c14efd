// Skeleton family of the `_native` module: the SV kinds and the options of the skeleton graph,
// its refinement and the surface radii (stages 3-5).
#include "bindings.h"
#include "docstrings.h"
#include "skelform/skeleton/skeleton_graph.h"
#include "skelform/skeleton/skeleton_refine.h"
#include "skelform/skeleton/surface_radii.h"

namespace skelform::python {

void bind_skeleton(py::module_& m) {
  py::enum_<SvKind>(m, "SvKind", doc::skeleton::kSvKind)
      .value("ORPHAN", SvKind::Orphan)
      .value("END", SvKind::End)
      .value("NORMAL", SvKind::Normal)
      .value("JOINT", SvKind::Joint)
      .value("PEAK", SvKind::Peak)
      .value("REDUNDANT_JOINT", SvKind::RedundantJoint);

  SKELFORM_BIND_OPTIONS(m, SkeletonGraphOptions, skeleton_graph_options,
      turning_distance, turning_angle_deg, curvature_window, curvature_step, tiny_loop_max_svs);
  SKELFORM_BIND_OPTIONS(m, RefineOptions, refine_options,
      replace_joint_distance, smoothing_max_iterations, smoothing_max_offset, sub_branch_min_angle_deg,
      sub_branch_max_angle_deg, replace_close_joints, smooth, remove_sub_branches, smoothing_max_half_window,
      sub_branch_angle_svs);
  SKELFORM_BIND_OPTIONS(m, SurfaceRadiiOptions, surface_radii_options,
      max_search_distance, assign_all_object_voxels);
}

}  // namespace skelform::python
