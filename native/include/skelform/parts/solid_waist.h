// Stage 6, after cut justification (Skelform addition to §4.4): a part that is not a plate but
// a stack of two bodies, narrower where they meet (a vase's foot under its body, a bust's plinth
// under its shoulders), is cut across the narrowing. The walk cannot see it when the skeleton
// runs along the crease instead of across it (the bust's skeleton runs along its shoulders, and
// the plinth's top meets them in a crease parallel to that line), and the profile cuts
// (parts/profile_cuts.h) read slices normal to the skeleton only.
//
// The part's voxels are read in one-voxel slices along each of its three principal axes: per
// slice its voxel count (its cross-section's area), median of 3 slices against digitisation
// noise. A waist is a slice whose area is at most ratio x the smaller of the largest areas on
// either side, with at least min_side_fraction of the part's voxels on each side; over the
// three axes the narrowest (relative to its sides) is the cut. Cut justification then judges
// the cut as any other (decompose.h: it must be creased, or change the radius). docs/
// algorithms.md "Stacked bodies" has the measurements.
#pragma once

#include <array>
#include <vector>

#include "skelform/voxel/voxel_grid.h"

namespace skelform {

// When a part is cut across a waist between two stacked bodies (the rule above).
struct SolidWaistOptions {
  // A waist: its slice area at most this x the smaller of the largest areas on either side
  // (0: no part is cut).
  double ratio = 0.7;
  double min_side_fraction = 0.08;  // each side holds at least this share of the part's voxels
  // Plates are left to the plate waists (parts/plate_waist.h): smallest spread at most this x the
  // middle one.
  double plate_ratio = 0.45;
  int min_voxels = 200;  // smaller parts are not searched
  // The larger side is a round body: its smallest spread at least this x its middle one (a
  // piece of a ring's wall or of a shell narrows where it is sliced too; 0: any side).
  double body_roundness = 0.75;
};

// The cut: voxels v with dot(v - origin, normal) > 0 lie on the far side, the side with fewer
// voxels.
struct SolidWaist {
  bool found = false;
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> normal{1, 0, 0};
  double area_ratio = 1.0;  // waist area / the smaller side's largest area
  int axis = -1;            // 0, 1, 2: the principal axis (largest spread first) it was found along
};

// Throws InvalidInputError for options outside their ranges. Deterministic for a given voxel
// order.
SolidWaist find_solid_waist(const std::vector<Voxel>& voxels, const SolidWaistOptions& options = {});

}  // namespace skelform
