// Stage 8 (§3.2.3.3, §3.3): coarse-to-fine approximation of every part by d-cylinders under a
// primitive budget, from the shape descriptor alone (no mesh, no voxels), so any budget and any
// weights can be re-fitted in milliseconds.
#pragma once

#include <array>
#include <vector>

#include "skelform/thumbnail/ellipse_measurements.h"
#include "skelform/thumbnail/shape_descriptor.h"
#include "skelform/thumbnail/thumbnail.h"

namespace skelform {

// How the radii of the rings are chosen (their positions and centres are always the slices').
enum class RingRadii {
  // Piecewise-linear least-squares fit of each part's radius profile through its rings, and of
  // the two end rings' centres (default: keeps the bulk and the axis of parts with tapering
  // ends at low budgets). Interior rings stay centred on their slices' skeleton points.
  LeastSquares = 0,
  // The body measurements and centres at the ring slices, as §3.2.3.3 describes.
  Measured = 1,
};

// Stage 8 (the d-cylinder fit under a budget, §3.2.3, §3.3).
struct ThumbnailFitOptions {
  int budget = 7;  // d-cylinders in total (> 0)
  // w1 surface, w2 location, w3 volume of Eq. 3.5 (normalised to sum 1).
  std::array<double, 3> weights{1.0 / 3, 1.0 / 3, 1.0 / 3};
  // Stop splitting when the total distortion (mean E over all slices of the kept parts) falls
  // below this (§3.2.3.3: "or the total distortion error is sufficiently small"). 0 = use the
  // whole budget whenever a split is possible.
  double tolerance = 1e-4;
  RingRadii ring_radii = RingRadii::LeastSquares;  // how the rings' radii are chosen (RingRadii)
  // Budget below the number of parts (after limbs): merge the smallest part into its parent
  // (PartShape::parent, merge_part_shapes) until the budget is met, instead of dropping it; a
  // part that cannot join its parent shares a d-cylinder with a neighbour, and only a part that
  // nothing can cover is dropped, smallest first (docs/thumbnails.md, "What a budget keeps").
  bool merge_into_parents = true;
  // Least-squares rings only: a flat end ring (not capped, not at the joint with the parent)
  // wider than the source's cross-section there is moved in along its d-cylinder and then
  // shrunk until it lies inside (docs/thumbnails.md, "Proxies inside their source").
  bool pull_flat_ends = true;
  // Least-squares rings only: at the end where a part meets its parent, the slices inside the
  // parent (a plate's box for a flat parent) continue the part's first slice outside it, so no
  // d-cylinder flares into the parent (docs/thumbnails.md, "Proxies inside their source").
  bool continue_joint_ends = true;
  // Least-squares rings only: an end ring at the joint with its parent that lies wholly outside
  // the parent's d-cylinders, a gap of at most its own radius away, is moved onto the parent
  // (docs/thumbnails.md, "Proxies inside their source"). On by default: a limb floating beside
  // its parent looks broken, and closing it cost under 0.001 mean IoU on 28 evaluation models.
  bool close_joint_gaps = true;
  // Least-squares rings only: with close_joint_gaps, an end ring at the joint with its parent
  // whose end touches the parent in the source (its end slice's centre within the parent's
  // measured slices) is moved onto the parent's d-cylinders across a wider gap, up to a fifth
  // of its end d-cylinder's length (a chair's leg at the seat's corner, which the seat's
  // ellipse does not reach; docs/thumbnails.md, "Proxies inside their source").
  bool join_touching_parts = true;
};

// The distortion terms of one slice against the d-cylinder that covers it (Eq. 3.1-3.5).
struct SliceDistortion {
  double psi1 = 0.0;   // surface distortion (Eq. 3.1-3.2), normalised by the largest radius
  double psi2 = 0.0;   // location distortion (Eq. 3.3)
  double psi3 = 0.0;   // volume distortion (Eq. 3.4)
  double error = 0.0;  // E = w1 psi1 + w2 psi2 + w3 psi3 (Eq. 3.5)
};

struct FitResult {
  Thumbnail thumbnail;
  double total_error = 0.0;   // mean E over the slices of the kept parts, after the last split
  double max_error = 0.0;     // max E over those slices
  int splits = 0;             // d-cylinders added after the one-per-part start
  // Distortion terms of every slice of every kept part, in part order — for inspection, tests
  // and reports.
  std::vector<std::vector<SliceDistortion>> slice_errors;
  // Budget below the number of parts (after limbs): parts merged into the part they protrude
  // from instead of being dropped, as (part id, id of the thumbnail part that now covers it).
  std::vector<std::array<int, 2>> merged_parts;
};

// The d-cylinder fit. Throws InvalidInputError for budget <= 0, bad weights (negative,
// non-finite, all zero) or an empty descriptor. Deterministic.
FitResult fit_thumbnail(const ShapeDescriptor& shape, const ThumbnailFitOptions& options = {});

}  // namespace skelform
