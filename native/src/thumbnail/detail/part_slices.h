// Private helper of the thumbnail family: a part's PCA frame and its slices (§3.2.2) from
// points on its surface — the core of measure_parts (surface samples) and merge_part_shapes
// (points of two parts' cross-sections). Not installed, not part of the API.
//
// Slice weights: a sample with unit normal n gets weight sqrt(1 - (n·X)^2) in its slice
// (X = the slicing axis). On a surface, dA * sqrt(1 - (n·X)^2) = dl * dx (dl = arc length of
// the cross-section curve), so the weighted samples of a slice are uniform in arc length of the
// part's cross-section whatever the surface slope — and faces perpendicular to X (the flat caps
// that close a limb or a cylinder) get weight 0, so they do not drag the end slices' RW/RH
// towards the interior of the cap disc. A slice with no weight is "empty" and interpolated.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {
namespace detail {

// Slices of one part from its local sample coordinates (x, y, z) and weights, `spacing` apart
// along [x_min, x_max], with `sectors` profile sectors. Empty when no slice has weight.
std::vector<BodySlice> measure_slices(const std::vector<Eigen::Vector3d>& local, const std::vector<double>& weight,
                                      double x_min, double x_max, double spacing, int sectors);

// Which points to measure (docs/thumbnails.md, "Detached clumps"): the points grouped by
// 26-connected cells of `cell_size`; false for the points of a group with under a tenth of the
// points that lies farther than max(3 voxels, twice the largest group's radius) from every
// group of a tenth or more (a few faces far from the part that took its label).
std::vector<bool> attached_samples(const std::vector<Eigen::Vector3d>& points, double cell_size, double voxel_size);

// PCA frame (§3.2.2) of the points — mean and covariance, axes by decreasing variance, signs
// fixed, right-handed — quantised to `quantum` before the local coordinates are taken (so the
// stored frame and slices agree exactly), then the slices: part.frame, x_min, x_max and slices
// are set. With normals, a point's slice weight is sqrt(1 - (n . X)^2) (arc length of the
// cross-section; flat caps weigh nothing), else 1. With normals, a part that is a thin sheet
// round an empty core (a collar round a leg's top) is sliced along its third axis instead, the
// frame's columns cycled (docs/thumbnails.md, "Shells"). With normals, the points of detached
// clumps (attached_samples) are left out and part.samples counts the points measured.
void measure_frame_and_slices(PartShape& part, const std::vector<Eigen::Vector3d>& points,
                              const std::vector<Eigen::Vector3d>* normals, double quantum, double voxel_size,
                              const MeasureOptions& options);

}  // namespace detail
}  // namespace skelform
