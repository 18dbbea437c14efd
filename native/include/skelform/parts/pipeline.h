// Pipeline A stages 1-6 in one call: mesh -> solid -> skeleton -> refined skeleton -> radii ->
// parts -> a label per input triangle. The thumbnail stages (7-9) start from its result.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skelform/parts/decompose.h"
#include "skelform/parts/shape_frame.h"
#include "skelform/core/mesh.h"
#include "skelform/core/progress.h"
#include "skelform/skeleton/skeleton_graph.h"
#include "skelform/skeleton/skeleton_refine.h"
#include "skelform/skeleton/surface_radii.h"
#include "skelform/voxel/thinning.h"
#include "skelform/voxel/voxelize.h"

namespace skelform {

// All options of the decomposition pipeline (stages 1-6).
struct DecomposeOptions {
  VoxelizeOptions voxelize;            // VoxelizeOptions
  ThinningOptions thinning;            // ThinningOptions
  SkeletonGraphOptions graph;          // SkeletonGraphOptions
  RefineOptions refine;                // RefineOptions
  SurfaceRadiiOptions radii;           // SurfaceRadiiOptions
  DecompositionOptions decomposition;  // DecompositionOptions
  // Voxel-unit thresholds above are given for resolution 80 and scaled by resolution / 80.
  bool scale_thresholds_with_resolution = true;
  // Voxelize and thin in the mesh's own frame (shape_frame.h) rather than the world's axes, so
  // the parts do not change when the object is turned. false: the world axes (the grid is then
  // axis-aligned in world space).
  bool align_to_shape = true;
  // With align_to_shape: how many orderings of the principal axes (1..6) to decompose in; the
  // labelling that agrees best with the others is kept (docs/algorithms.md, "Rotation
  // invariance"). 1 = the principal frame alone (a sixth of the work).
  int frame_votes = 6;
  // With frame_votes > 1: the votes decompose at min(resolution, vote_resolution) (16..512)
  // and the chosen ordering then runs at the requested resolution; the choice depends on the
  // shape alone, so a turned copy still picks the same one. When the votes ran at the requested
  // resolution the winner's result is kept (no extra run). 512: always vote at the resolution.
  // 128: up to 128 (where the vote's gain was measured) nothing changes; above, the vote's
  // ordering chosen on 128 did as well as on 256 at a fraction of the cost.
  int vote_resolution = 128;
  // With frame_votes > 1: how many votes run at once (1..6; the calling thread is one of them,
  // the others are TBB tasks, so no more than TBB has threads). The result does not depend on
  // it; each vote running at once holds its own grids.
  int vote_threads = 2;
};

struct StageTiming {
  std::string stage;
  double ms = 0.0;
};

struct DecomposeResult {
  // The frame the grid is built in: voxels, skeleton positions and grid geometry below are in
  // its local coordinates; frame.to_world maps them to the mesh's (identity when
  // align_to_shape is off).
  ShapeFrame frame;
  VoxelizeResult voxels;
  SkeletonGraph skeleton;            // refined
  SurfaceAssignment surface;         // radii on the refined skeleton
  PartDecomposition parts;
  std::vector<int32_t> triangle_labels;  // per input triangle: part id (majority of the voxels it lies on)
  std::vector<StageTiming> timings;      // in pipeline order
};

DecomposeResult decompose_mesh(const MeshView& mesh, const DecomposeOptions& options = {},
                               const Progress& progress = {});

// Part id per triangle: votes of the object voxels its surface samples fall in (nearest object
// voxel when a sample lies in background), ties to the lowest id. Deterministic.
std::vector<int32_t> label_triangles(const MeshView& mesh, const VoxelGrid& solid,
                                     const std::vector<int32_t>& voxel_labels);
// The same, working in voxel_labels itself (no grid-sized copy): it is changed while the call
// runs; when it returns, the entries it filled in (those < 0: no label) are -1 again.
std::vector<int32_t> label_triangles_in_place(const MeshView& mesh, const VoxelGrid& solid,
                                              std::vector<int32_t>& voxel_labels);

// Polygon faces triangulated by the caller: face of every triangle -> label per face by
// area-weighted vote of its triangles.
std::vector<int32_t> face_labels_from_triangles(const MeshView& mesh, const std::vector<int32_t>& triangle_labels,
                                                const std::vector<int32_t>& triangle_face, int num_faces);

}  // namespace skelform
