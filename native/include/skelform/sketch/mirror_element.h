// Mirrored copy of an element across an in-plane line (the "duplicate" of §5.4 is meant for
// symmetric parts, Fig. 5.18, but does no mirroring; this adds it). Works in drawing-plane
// coordinates: (x, y) reflected across the line, z kept.
#pragma once

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

// Reflection of p across the line through axis_point with direction axis_direction.
Vec2 mirror_point(const Vec2& p, const Vec2& axis_point, const Vec2& axis_direction);

// The reflected element: vertices, skeleton, root and curves reflected; face winding flipped
// so the mesh stays outward-oriented; segment frames keep their origin and axis reflected and
// their side recomputed as normal x axis, so they stay right-handed bone frames; weights
// unchanged (vertex i still follows segment j). Throws InvalidInputError when axis_direction
// is zero or not finite.
ElementGeometry mirror_element(const ElementGeometry& element, const Vec2& axis_point, const Vec2& axis_direction);

}  // namespace skelform::sketch
