// Replacing filter (§4.3.2 A, Fig. 4.6 b-c): two joints joined by a path shorter than a
// threshold are replaced by the middle SV of that path.
#pragma once

#include "skelform/core/progress.h"
#include "skelform/skeleton/skeleton_graph.h"

namespace skelform {

struct ReplaceJointsOptions {
  double max_distance = 5.0;  // path length (voxels, along the SVs) below which two joints merge ("e.g. 5 voxels")
};

struct ReplaceJointsResult {
  SkeletonGraph graph;
  int replacements = 0;
};

// Repeatedly takes the shortest group whose two ends are distinct Joint SVs and whose arc
// length is < max_distance (ties: lowest group index), makes its middle SV (the one nearest to
// half the arc length, ties to the first half) the new Joint and removes the group. Each half
// of its path is appended to every other group that ended at the old joint on that side, so
// those groups now end at the new joint. The old joints and the path SVs thereby shared by
// several groups become RedundantJoint, like the members of a re-classified cluster: no SV is
// deleted. Turning points of changed groups are cleared (refresh_turning_points recomputes them).
ReplaceJointsResult replace_close_joints(const SkeletonGraph& graph, const ReplaceJointsOptions& options = {},
                                         const Progress& progress = {});

}  // namespace skelform
