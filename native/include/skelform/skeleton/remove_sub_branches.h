// Sub-branch removal (§4.3.2 C, conditions I-III, Eq. 4.1, Fig. 4.8-4.9) and the merging of the
// groups a removed branch had split.
#pragma once

#include <vector>

#include "skelform/core/progress.h"
#include "skelform/skeleton/skeleton_graph.h"

namespace skelform {

struct SubBranchOptions {
  double min_angle_deg = 50.0;   // condition II
  double max_angle_deg = 130.0;
  // Joint angle theta (Skelform's definition; the dissertation does not say how it is
  // measured): the angle at the joint J between d1 and d2, where d_k is the vector from J to the
  // mean position of the first `angle_svs` SVs of group k after J (fewer if the group is
  // shorter). Averaging a few SVs makes it robust to the 1-voxel jags next to a junction.
  int angle_svs = 4;
};

struct SubBranchResult {
  SkeletonGraph graph;                     // SVs of removed branches deleted, indices renumbered
  int removed_branches = 0;
  std::vector<std::vector<int>> removed;   // per removed branch: its deleted SVs (input indices)
  std::vector<int> old_to_new;             // input SV index -> index in graph (-1 if deleted)
};

// Joint angle theta of condition II between groups a and b at their common end SV `joint`
// (see SubBranchOptions::angle_svs), in degrees.
double joint_angle_deg(const SkeletonGraph& graph, int joint, const SkeletonGroup& a, const SkeletonGroup& b,
                       int angle_svs);

// Radius values along one group's path where Eq. 4.4 is undefined (<= 0: the SV got no surface
// voxel) are replaced by the value of the nearest SV along the path that has one (ties: the
// earlier one). All undefined -> unchanged.
void fill_undefined_radii(std::vector<double>& radius_along_path);

// True when some group pair at a joint passes conditions I and II (the cheap ones), i.e. when
// the radii are needed at all; refine_skeleton skips computing them otherwise.
bool has_sub_branch_candidate(const SkeletonGraph& graph, const SubBranchOptions& options = {});

// Removal with the radii given: sv_radius[i] = Radius(K_i) of Eq. 4.4 for every SV of graph
// (e.g. SurfaceAssignment::sv_radius). Process (the dissertation's steps I-III): the groups
// ending at one Joint form a cluster; joints are visited in SV order, a cluster's groups from
// the smallest (fewest SVs; ties: lower group index) up. G1 is removed when its other end is an
// End SV (a branch tip) and some other group G2 of the cluster (tried largest first) satisfies
//   I.  |G1| < |G2|,
//   II. min_angle_deg <= theta(G1, G2) <= max_angle_deg,
//   III. d(K_i, K_j) < Radius(K_j) for every K_i of G1 except the joint, K_j the SV of G2
//        nearest to K_i (Euclidean, ties to the lower SV index; the joint is an SV of G2).
//        Radius(K_j) undefined (0: empty List, typical for joints whose surface voxels all
//        went to their branches) -> the nearest defined value along G2 (fill_undefined_radii).
//        d is Euclidean; the line-of-sight part of Eq. 4.2 is not applied between SVs.
// After a removal the joint's remaining groups are re-examined; a joint left with two groups is
// dissolved and they are merged into one (step III), with one group it becomes an End.
// Turning points of merged groups are cleared (refresh_turning_points recomputes them).
SubBranchResult remove_sub_branches(const SkeletonGraph& graph, const std::vector<double>& sv_radius,
                                    const SubBranchOptions& options = {}, const Progress& progress = {});

}  // namespace skelform
