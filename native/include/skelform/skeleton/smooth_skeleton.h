// Feature-preserving smoothing of jagged and skewed skeletons (§4.3.2 B, Fig. 4.7).
#pragma once

#include "skelform/core/progress.h"
#include "skelform/skeleton/skeleton_graph.h"
#include "skelform/voxel/voxel_grid.h"

namespace skelform {

struct SmoothOptions {
  int max_iterations = 50;   // "a maximum number of iteration is also set"
  double max_offset = 2.0;   // constraint II: at most this far (voxels, Euclidean) from the original position
  // Largest half-width of the averaging window; 0 = unbounded, i.e. it grows up to the path
  // length as in the dissertation (it is clipped anyway, see below).
  int max_half_window = 0;
};

struct SmoothResult {
  SkeletonGraph graph;
  int iterations = 0;   // iterations run
  int moves = 0;        // single-voxel moves applied in total
};

// Fixed SVs: group ends (End/Joint), SVs in more than one group (junction SVs), Orphans, and the
// features of every group: its turning points by the global-distance criterion
// (find_turning_points with graph_options) plus the group's stored turning points.
// Iteration t (t = 1, 2, ...) uses the half-window w = t: every free SV i of a group looks at
// the SVs i-h..i+h with h = min(w, distance in SVs to the nearest fixed SV on either side), so
// the window is symmetric (a straight run is not pulled towards either end) and never reaches
// across a feature (a corner is not rounded off). Targets come from the positions at the start
// of the iteration; the SV then steps at most one voxel per axis towards the window mean (axes
// with |mean - position| <= 0.5 do not move), trying the full step first, then single-axis
// steps in order of decreasing offset. A step is taken only to an object voxel of `solid`
// (constraint I), within max_offset of the SV's original position (constraint II), not onto
// another SV, and staying 26-adjacent to its neighbours on the path, so groups stay connected.
// Stops when an iteration with the widest window moves nothing, or after max_iterations.
// Positions stay integer voxels; kinds, groups and edges are unchanged.
SmoothResult smooth_skeleton(const SkeletonGraph& graph, const VoxelGrid& solid, const SmoothOptions& options,
                             const SkeletonGraphOptions& graph_options, const Progress& progress = {});

}  // namespace skelform
