// Stage 6 (§4.4): skeleton-guided decomposition of the voxel model into parts.
#pragma once

#include <cstdint>
#include <vector>

#include "skelform/core/progress.h"
#include "skelform/parts/cut_justification.h"
#include "skelform/parts/plate_waist.h"
#include "skelform/parts/solid_waist.h"
#include "skelform/skeleton/skeleton_graph.h"
#include "skelform/skeleton/surface_radii.h"
#include "skelform/voxel/voxel_grid.h"

namespace skelform {

// Stage 6 (part decomposition, §4.4).
struct DecompositionOptions {
  // Boundary search (Step 2.B): relative radius growth that marks a part boundary; walking in
  // from the protruding part, an SV is a boundary point when its radius exceeds the median
  // radius of the next 3 SVs outward by this ratio.
  double radius_jump_ratio = 0.5;
  double search_offset = 1.0;           // epsilon of the delta1-eps..delta2+eps window (voxels)
  double merge_angle_deg = 150.0;       // protruding/base angle at or above which groups merge (nearly parallel)
  bool split_at_turning_points = true;  // Step 2.C: split protruding parts at their turning points

  // Skelform additions (the dissertation gives no numbers for these):

  double min_radius_jump = 1.5;  // a radius jump must also exceed this many voxels (above digitisation noise)
  // Boundary window lower bound = this x delta1 - eps (the dissertation: delta1 - eps; bodies are
  // not round).
  double search_lower_ratio = 0.5;
  double jump_search_factor = 2.0;  // the jump is searched out to this x (delta2 + eps) from the parent skeleton
  // Boundary search: the protruding part has left its parent where, beyond delta1 - eps, its
  // radius stays at most this x delta1 over 5 skeleton voxels; neither K_e nor a radius jump lies
  // farther out (0: off).
  double leave_radius_ratio = 0.65;
  // Merging also needs the protruding radius >= this x delta1 (a trunk continuation, not a thin tail).
  double merge_min_radius_ratio = 0.8;
  // Merging also needs a base skeleton direction at least this x delta1 long.
  double merge_min_base_length = 4.0;
  bool merge_below_base = false;  // also merge a parallel, equally thick continuation into a protruding parent
  // Step 2.C only splits parts at most this x as thick as their parent (0 = always).
  double split_max_radius_ratio = 0.8;
  int min_split_svs = 3;  // Step 2.C never cuts off a piece shorter than this many SVs
  // Parts below this fraction of the surface voxels merge into their largest skeleton neighbour.
  double min_part_fraction = 0.005;

  // Shapes other than limbs (parts/cut_justification.h, docs/algorithms.md "Cut justification"):

  // Cut a part's skeleton where its radius steps (a leg under a table top, a handle off a loop).
  bool split_at_radius_steps = true;
  double radius_step_ratio = 2.0;  // a radius step: the runs of SVs on either side differ by at least this factor
  // No radius-step cut in a part that is a plate this thin (thinnest spread / middle one): a
  // tapering wing.
  double step_plate_ratio = 0.25;
  // Merge neighbouring parts whose cut has neither a radius change, a concave crease nor a loop
  // behind it (cut_justification).
  bool merge_unjustified_cuts = true;
  // A limb's body-side piece with fewer voxels than this share of the turning-point piece cut
  // from it joins that piece (0: off).
  double joint_stub_ratio = 0.2;
  // A part is cut where its radius profile along the skeleton (the cross-section normal to it)
  // turns concave by at least this many degrees, a crease round one skeleton line (a vase's
  // neck, a bust's neck); cut justification keeps or merges the cut (parts/profile_cuts.h; 0: off).
  double profile_kink_deg = 20.0;
  // The slopes of that radius profile are taken over this many skeleton voxels on either side.
  int profile_slope_svs = 3;
  // After cut justification, two touching parts that are shells (thickness 2 x voxels / surface
  // voxels at most this x the middle extent) join when their union is one, however curved (a
  // mushroom's cap, a dome; parts/shell_merge.h; 0: off).
  double shell_thickness_ratio = 0.3;
  // ... and when their thin directions differ by at most this many degrees (a seat and its back
  // stay apart).
  double shell_normal_angle_deg = 65.0;
  // ... and when the surface bends along their contact by at most this many degrees, the angle
  // between the two pieces' local thin directions near it (a shoe's upper on its sole stays
  // apart, a dome's pieces join; 90: off).
  double shell_bend_deg = 50.0;
  // When a cut is justified. Python: its fields under their own names.
  CutJustificationOptions cut_justification;
  // Plates cut in two across a waist after cut justification (plate_waist.ratio = 0: off).
  // Python: its fields as plate_waist_<field>.
  PlateWaistOptions plate_waist;
  // Parts that are stacks of two bodies cut across the narrowing between them after the plate
  // waists, the cut then judged by cut justification (solid_waist.ratio = 0: off).
  // Python: its fields as solid_waist_<field>.
  SolidWaistOptions solid_waist;
};


struct PartDecomposition {
  std::vector<int32_t> voxel_labels;           // per grid cell: part id, -1 for background
  int num_parts = 0;
  int base_part = -1;                           // Step 2.A
  std::vector<int64_t> part_voxel_counts;       // per part
  std::vector<std::vector<int>> part_skeletons; // per part: ordered SV indices of its skeleton polyline
  std::vector<int32_t> sv_part;                 // per SV: its part (-1 for invalidated SVs)
  // Per part: the limb it belongs to. Step 2.C cuts one protruding part into pieces at its
  // turning points (upper arm, forearm, hand); every piece gets the id of the piece nearest
  // the body as its limb, every other part its own id. Thumbnails use it to fit a whole limb
  // with one d-cylinder chain when the budget is below the number of parts (fit_thumbnail.h).
  std::vector<int32_t> part_limb;
  // Per part: the part it protrudes from (Step 2.B) or was cut from (Step 2.C); -1 for the base
  // parts and when that part was merged into this one.
  std::vector<int32_t> part_parent;
};

PartDecomposition decompose_parts(const VoxelGrid& solid, const SkeletonGraph& skeleton,
                                  const SurfaceAssignment& surface, const DecompositionOptions& options = {},
                                  const Progress& progress = {});

}  // namespace skelform
