// Re-classifying filter (§4.3.2 A, Fig. 4.5): every cluster of 26-adjacent Joint SVs keeps one
// representative Joint; the others become RedundantJoint. Runs inside build_skeleton_graph
// before linking; exposed so it can be tested on its own.
#pragma once

#include <vector>

#include "skelform/skeleton/skeleton_graph.h"

namespace skelform {

struct JointClusters {
  std::vector<int> cluster_of;             // per SV: its cluster, -1 for non-joints
  std::vector<int> representative;         // per cluster: the representative SV
  std::vector<std::vector<int>> members;   // per cluster: its SVs, ascending (representative included)
};

// positions: SV voxels; neighbours[i]: indices of the SVs 26-adjacent to SV i; kinds: the
// neighbour-count classification (Joint = more than two neighbours), updated in place.
// Representative = the joint with the most adjacent joints; tie -> closest to the cluster
// centroid; tie -> lowest SV index. A lone joint is a cluster of one. Clusters are numbered by
// their lowest SV index, so the result depends only on the SV order.
JointClusters reclassify_joint_clusters(const std::vector<Voxel>& positions,
                                        const std::vector<std::vector<int>>& neighbours, std::vector<SvKind>& kinds);

}  // namespace skelform
