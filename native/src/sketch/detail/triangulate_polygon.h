// Ear-clipping triangulation of a simple polygon (the prism tops of §5.3.2C, which the text
// leaves untriangulated; concave contours need it). Holes are not handled here: the complex
// prism splits its ring into two simple halves first (§5.3.2D, Fig. 5.15).
#pragma once

#include <array>
#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch::detail {

// Triangles of the counter-clockwise simple polygon `polygon` (n >= 3), as index triples into
// it, each counter-clockwise. n - 2 triangles, none of zero area when the polygon has none of
// its own ears degenerate: collinear vertices are never clipped as ears while a proper ear
// exists, so every contour vertex stays a triangle corner (no T-junction with the side walls).
// Deterministic: ears are taken walking the polygon from vertex 0.
std::vector<std::array<int, 3>> triangulate_polygon(const Polyline2& polygon);

}  // namespace skelform::sketch::detail
