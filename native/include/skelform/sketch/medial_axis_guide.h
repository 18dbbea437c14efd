// The optional medial-axis guide of §5.3.1 E (Fig. 5.12): a distance transform of the contour's
// raster (the "depth map" [12]) and its creases, the points where the depth is a ridge. It only
// guides the user drawing a skeleton: it branches (a rectangle's axis forks to its corners) and
// its depth underestimates the tube radius at bottlenecks, so no builder uses it.
#pragma once

#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

struct MedialAxisGuide {
  // The raster: width x height cells of size `cell`, cell (i, j) centred at
  // origin + ((i + 0.5) cell, (j + 0.5) cell). depth[j * width + i] is the Euclidean distance
  // from the cell centre to the nearest cell centre outside the contour (0 outside).
  Vec2 origin{0, 0};
  double cell = 0;
  int width = 0;
  int height = 0;
  std::vector<double> depth;
  // Crease cells (centres) and the exact distance from each to the contour: the guide to draw.
  std::vector<Vec2> crease_points;
  std::vector<double> crease_depth;
};

// contour: closed polygon without the repeated first point. cell: raster cell size; 0 = 1/128
// of the contour's bounding-box diagonal. The raster is capped at 1024 x 1024 cells (the cell
// grows if needed). A cell is a crease when, along one of the 4 grid directions, its depth is at
// least both neighbours' and greater than one of them (ridges two cells wide count), and it is
// at least one cell deep. Throws SketchElementError for an unusable contour (as the builders).
MedialAxisGuide medial_axis_guide(const Polyline2& contour, double cell = 0);

}  // namespace skelform::sketch
