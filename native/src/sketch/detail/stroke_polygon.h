// The few 2D polygon helpers of the sketch front half (refinement, mapping, part tree) that differ
// from the shared ones in detail/polygon2d.h (bounding box, point-in-polygon, distance to a
// contour live there only). What stays here genuinely differs: a shoelace area taken relative to
// the first point, a segment crossing that returns both parameters, a self-intersection test
// without is_simple's zero-edge / fold-back rules, and the length of an open or closed polyline.
// Polygons are closed point lists without the repeated first point.
#pragma once

#include <optional>
#include <vector>

#include "polygon2d.h"
#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch::front_detail {

// Signed area (shoelace, relative to the first point so large coordinates do not cancel),
// positive for counter-clockwise polygons; 0 below 3 points. Not detail::signed_area, which sums
// absolute cross products (results may differ in the last bits).
double signed_area(const Polyline2& polygon);

// Distance from p to the segment ab.
double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b);

// Proper or touching crossing of segments ab and cd: the parameter t along ab (0..1) and u
// along cd; nullopt when they do not meet or are parallel.
struct SegmentHit {
  double t = 0;
  double u = 0;
};
std::optional<SegmentHit> segment_intersection(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

// True when two non-adjacent edges of the closed polygon cross or touch (sweep over the edges
// sorted by their left end, so typical strokes cost far less than all pairs).
bool polygon_self_intersects(const Polyline2& polygon);

// Arc length of a polyline (closed adds the closing edge).
double polyline_length(const Polyline2& points, bool closed);

}  // namespace skelform::sketch::front_detail
