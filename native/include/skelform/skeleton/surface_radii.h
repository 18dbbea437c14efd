// Stage 5 (Eq. 4.2-4.4): each surface voxel goes to its nearest skeleton voxel along a straight
// path made only of object voxels; Radius(K) is the mean distance of K's surface voxels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "skelform/core/progress.h"
#include "skelform/voxel/voxel_grid.h"

namespace skelform {

// Stage 5 (surface voxels to skeleton, Eq. 4.2-4.4).
struct SurfaceRadiiOptions {
  // Only SVs within this many voxels are tried for a surface voxel (candidate search radius);
  // beyond it the straight path is considered absent. 0 = no limit.
  double max_search_distance = 0.0;
  // Also answer Eq. 4.2 for interior object voxels and return it in SurfaceAssignment::voxel_sv
  // (Step 1 of §4.4 needs a nearest SV for every object voxel). Off for the refinement's calls.
  bool assign_all_object_voxels = false;
};

struct SurfaceAssignment {
  std::vector<Voxel> surface_voxels;  // increasing linear index order
  std::vector<int> nearest_sv;        // per surface voxel: SV index, or -1 when no straight path exists
  std::vector<double> distance;       // per surface voxel: distance in voxels to nearest_sv (inf if none)
  std::vector<double> sv_radius;      // per SV: Radius(K_i) in voxels (Eq. 4.4); 0 when List(K_i) is empty
  std::vector<int> sv_surface_count;  // per SV: |List(K_i)|
  // Only with SurfaceRadiiOptions::assign_all_object_voxels: per grid cell (linear index) the
  // nearest visible SV of every object voxel, -1 for background or when none is visible.
  std::vector<int32_t> voxel_sv;
};

// Eq. 4.2's search with visibility ignored: the nearest SV of every object voxel of one solid
// and its squared distance (an exact Euclidean feature transform; ties between equally near SVs
// go to the one of lowest z, then y, then x, then index), for the SVs `sites`. It is most of the
// cost of the functions below; a caller asking twice for the same SVs in the same solid (the
// refinement's Radius(K), then stage 5) passes one transform to both, and it is computed once.
// Stored by the solid's columns, not per grid cell (no grid-sized arrays): the cells of column
// (x, y) from its lowest to its highest object voxel (column_lo .. column_hi) are the entries
// from column_start[x + nx y], in increasing z; column_start is -1 for a column without object voxels.
struct SvFeatureTransform {
  std::vector<Voxel> sites;
  std::vector<int32_t> column_start;  // per column (x + nx y): its first entry, or -1
  std::vector<int32_t> column_lo;     // per column: z of its first entry
  std::vector<int32_t> column_hi;     // per column: z of its last entry
  std::vector<int32_t> sv;            // per entry: nearest SV (-1: none)
  std::vector<int32_t> dist2;         // per entry: its squared distance
  // The solid's surface voxels (increasing linear index), found by the first call that needs
  // them and reused by the next (they depend on the solid alone).
  std::vector<Voxel> surface_voxels;
  bool surface_known = false;
  // Eq. 4.2 answered for those surface voxels (nearest visible SV or -1, squared distance) by a
  // surface-only call for `sites` with the search limit surface_max_d2: a call for every object
  // voxel with the same SVs and limit (stage 5 after the refinement's Radius(K)) takes them
  // instead of testing those lines of sight again. Cleared whenever the transform is recomputed.
  std::vector<int32_t> surface_sv;
  std::vector<long long> surface_d2;
  long long surface_max_d2 = 0;
  bool surface_answered = false;
  // The entry of object voxel v.
  std::size_t entry(const GridGeometry& g, const Voxel& v) const {
    const std::size_t col = std::size_t(v[0]) + std::size_t(g.dims[0]) * std::size_t(v[1]);
    return std::size_t(column_start[col]) + std::size_t(v[2] - column_lo[col]);
  }
};

// Per grid cell (linear index): nearest SV with a straight all-object path (Eq. 4.2) and its
// squared distance; -1 / -1 where none (background, not asked, nothing visible). Answers
// surface voxels only, or every object voxel when all_object_voxels. Deterministic.
struct NearestSvField {
  std::vector<int32_t> sv;
  std::vector<int32_t> dist2;
};
NearestSvField nearest_visible_sv_field(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        bool all_object_voxels, const SurfaceRadiiOptions& options = {},
                                        const Progress& progress = {});

// The same, with `transform`: used when it holds the transform of sv_positions (else computed
// in it), and used up (left empty): the answer is written over it.
NearestSvField nearest_visible_sv_field(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        bool all_object_voxels, const SurfaceRadiiOptions& options,
                                        const Progress& progress, SvFeatureTransform& transform);

// Line-of-sight test of Eq. 4.2: every voxel on the segment a..b (interpolated) is an object voxel.
bool straight_object_path(const VoxelGrid& solid, const Voxel& a, const Voxel& b);

SurfaceAssignment assign_surface_voxels(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        const SurfaceRadiiOptions& options = {}, const Progress& progress = {});
// The same, with `transform` as in nearest_visible_sv_field: used up with
// assign_all_object_voxels, kept (holding the transform of sv_positions) without.
SurfaceAssignment assign_surface_voxels(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        const SurfaceRadiiOptions& options, const Progress& progress,
                                        SvFeatureTransform& transform);

}  // namespace skelform
