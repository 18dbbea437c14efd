// Extrusion of a triangulated planar region into a closed prism mesh (§5.3.2C-D): a top face
// (the region's triangles), a bottom face (the same triangles reversed) and one quad per
// boundary edge. Shared by the prism and the complex prism, which differ only in how the top is
// triangulated. Also the rigid-bone bookkeeping both prisms share.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Geometry>  // cross products

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch::detail {

struct PlanarRegion {
  Polyline2 points;                          // every boundary vertex once
  std::vector<std::array<int, 3>> top;       // counter-clockwise triangles, indices into points
  std::vector<std::vector<int>> boundaries;  // loops with the region on their left (outer ccw, holes cw)
};

// Appends the prism between z_bottom < z_top to g: top vertex i at index i, bottom vertex i at
// points.size() + i; outward faces.
void extrude_region(const PlanarRegion& region, double z_top, double z_bottom, ElementGeometry& g);

// One rigid bone (§5.4: prisms cannot be animated): num_segments 1, weights all 1, root = the
// first contour point (plane z = 0), empty skeleton, and the bone frame along the region's
// principal (longest) axis: the eigenvector of the larger eigenvalue of the region's area
// second-moment matrix, oriented so that more of the shape lies ahead of the root than behind
// it; origin = root, length = the region's extent ahead of the root along that axis.
void set_rigid_bone(const PlanarRegion& region, const Vec2& first_contour_point, ElementGeometry& g);

// Prism thickness: options' value, or 0.25 * min(w, h) of the outer contour's bounding box.
double prism_thickness(double option_thickness, const Polyline2& outer);

}  // namespace skelform::sketch::detail
