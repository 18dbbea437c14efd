// The sketch front half's own 2D polygon helpers (stroke_polygon.h); the shared ones are in
// polygon2d.cpp.
#include "stroke_polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace skelform::sketch::front_detail {

namespace {
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

double signed_area(const Polyline2& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return 0.0;
  // Relative to the first point, so large coordinates do not cancel catastrophically.
  double twice = 0.0;
  const Vec2& o = polygon[0];
  for (std::size_t i = 1; i + 1 < n; ++i) twice += cross(polygon[i] - o, polygon[i + 1] - o);
  return 0.5 * twice;
}

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

std::optional<SegmentHit> segment_intersection(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Vec2 r = b - a, s = d - c;
  const double denom = cross(r, s);
  const double scale = r.norm() * s.norm();
  if (scale == 0.0 || std::abs(denom) <= 1e-12 * scale) return std::nullopt;
  const double t = cross(c - a, s) / denom;
  const double u = cross(c - a, r) / denom;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return SegmentHit{t, u};
}

bool polygon_self_intersects(const Polyline2& polygon) {
  const std::size_t n = polygon.size();
  if (n < 4) return false;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  auto left = [&](std::size_t e) { return std::min(polygon[e].x(), polygon[(e + 1) % n].x()); };
  auto right = [&](std::size_t e) { return std::max(polygon[e].x(), polygon[(e + 1) % n].x()); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double la = left(a), lb = left(b);
    return la != lb ? la < lb : a < b;
  });
  for (std::size_t oi = 0; oi < n; ++oi) {
    const std::size_t e = order[oi];
    const double re = right(e);
    const double ylo = std::min(polygon[e].y(), polygon[(e + 1) % n].y());
    const double yhi = std::max(polygon[e].y(), polygon[(e + 1) % n].y());
    for (std::size_t oj = oi + 1; oj < n && left(order[oj]) <= re; ++oj) {
      const std::size_t f = order[oj];
      // Adjacent edges share a vertex by construction; that is not a crossing.
      if (f == (e + 1) % n || e == (f + 1) % n) continue;
      const double flo = std::min(polygon[f].y(), polygon[(f + 1) % n].y());
      const double fhi = std::max(polygon[f].y(), polygon[(f + 1) % n].y());
      if (fhi < ylo || flo > yhi) continue;
      if (segment_intersection(polygon[e], polygon[(e + 1) % n], polygon[f], polygon[(f + 1) % n])) return true;
    }
  }
  return false;
}

double polyline_length(const Polyline2& points, bool closed) {
  double len = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) len += (points[i] - points[i - 1]).norm();
  if (closed && points.size() > 2) len += (points.front() - points.back()).norm();
  return len;
}

}  // namespace skelform::sketch::front_detail
