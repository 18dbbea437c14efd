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

  OptionClass<SkeletonGraphOptions>(m, "SkeletonGraphOptions", doc::skeleton_graph_options::kClass)
      .field("turning_distance", &SkeletonGraphOptions::turning_distance, doc::skeleton_graph_options::turning_distance)
      .field("turning_angle_deg", &SkeletonGraphOptions::turning_angle_deg, doc::skeleton_graph_options::turning_angle_deg)
      .field("curvature_window", &SkeletonGraphOptions::curvature_window, doc::skeleton_graph_options::curvature_window)
      .field("curvature_step", &SkeletonGraphOptions::curvature_step, doc::skeleton_graph_options::curvature_step)
      .field("tiny_loop_max_svs", &SkeletonGraphOptions::tiny_loop_max_svs, doc::skeleton_graph_options::tiny_loop_max_svs)
      .finish();
  OptionClass<RefineOptions>(m, "RefineOptions", doc::refine_options::kClass)
      .field("replace_joint_distance", &RefineOptions::replace_joint_distance, doc::refine_options::replace_joint_distance)
      .field("smoothing_max_iterations", &RefineOptions::smoothing_max_iterations, doc::refine_options::smoothing_max_iterations)
      .field("smoothing_max_offset", &RefineOptions::smoothing_max_offset, doc::refine_options::smoothing_max_offset)
      .field("sub_branch_min_angle_deg", &RefineOptions::sub_branch_min_angle_deg, doc::refine_options::sub_branch_min_angle_deg)
      .field("sub_branch_max_angle_deg", &RefineOptions::sub_branch_max_angle_deg, doc::refine_options::sub_branch_max_angle_deg)
      .field("replace_close_joints", &RefineOptions::replace_close_joints, doc::refine_options::replace_close_joints)
      .field("smooth", &RefineOptions::smooth, doc::refine_options::smooth)
      .field("remove_sub_branches", &RefineOptions::remove_sub_branches, doc::refine_options::remove_sub_branches)
      .field("smoothing_max_half_window", &RefineOptions::smoothing_max_half_window, doc::refine_options::smoothing_max_half_window)
      .field("sub_branch_angle_svs", &RefineOptions::sub_branch_angle_svs, doc::refine_options::sub_branch_angle_svs)
      .finish();
  OptionClass<SurfaceRadiiOptions>(m, "SurfaceRadiiOptions", doc::surface_radii_options::kClass)
      .field("max_search_distance", &SurfaceRadiiOptions::max_search_distance, doc::surface_radii_options::max_search_distance)
      .field("assign_all_object_voxels", &SurfaceRadiiOptions::assign_all_object_voxels, doc::surface_radii_options::assign_all_object_voxels)
      .finish();
}

}  // namespace skelform::python
