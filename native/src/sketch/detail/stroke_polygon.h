// Private 2D polygon helpers of the sketch front half (refinement, mapping, part tree): area,
// bounding box, point-in-polygon, segment crossings and the self-intersection test. Polygons are
// closed point lists without the repeated first point. Own namespace (front_detail) so these
// never clash with the element builders' private helpers.
#pragma once

#include <optional>
#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch::front_detail {

struct Box2 {
  Vec2 lo{0, 0};
  Vec2 hi{0, 0};
  double diagonal() const { return (hi - lo).norm(); }
  bool contains(const Vec2& p) const { return p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y(); }
};

Box2 bounding_box(const Polyline2& points);

// Signed area (shoelace), positive for counter-clockwise polygons.
double signed_area(const Polyline2& polygon);

// Even-odd rule; points on the boundary may go either way.
bool point_in_polygon(const Vec2& p, const Polyline2& polygon);

// Distance from p to the closed polygon's boundary.
double distance_to_polygon(const Vec2& p, const Polyline2& polygon);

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
