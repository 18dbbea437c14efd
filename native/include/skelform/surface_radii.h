// Stage 5 (Eq. 4.2-4.4): each surface voxel goes to its nearest skeleton voxel along a straight
// path made only of object voxels; Radius(K) is the mean distance of K's surface voxels.
#pragma once

#include <vector>

#include "skelform/progress.h"
#include "skelform/voxel_grid.h"

namespace skelform {

struct SurfaceRadiiOptions {
  // Only SVs within this many voxels are tried for a surface voxel (candidate search radius);
  // beyond it the straight path is considered absent. 0 = no limit.
  double max_search_distance = 0.0;
};

struct SurfaceAssignment {
  std::vector<Voxel> surface_voxels;  // increasing linear index order
  std::vector<int> nearest_sv;        // per surface voxel: SV index, or -1 when no straight path exists
  std::vector<double> distance;       // per surface voxel: distance in voxels to nearest_sv (inf if none)
  std::vector<double> sv_radius;      // per SV: Radius(K_i) in voxels (Eq. 4.4); 0 when List(K_i) is empty
  std::vector<int> sv_surface_count;  // per SV: |List(K_i)|
};

// Line-of-sight test of Eq. 4.2: every voxel on the segment a..b (interpolated) is an object voxel.
bool straight_object_path(const VoxelGrid& solid, const Voxel& a, const Voxel& b);

SurfaceAssignment assign_surface_voxels(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        const SurfaceRadiiOptions& options = {}, const Progress& progress = {});

}  // namespace skelform
