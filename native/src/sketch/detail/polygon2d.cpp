// Polygon utilities (polygon2d.h). Ray and segment tests use exact orientation signs with a
// relative tolerance only where a degenerate answer would be worse than a slightly loose one
// (touching counts as intersecting, so a contour that only touches itself is refused).
#include "polygon2d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "skelform/sketch/element_builders.h"

namespace skelform::sketch::detail {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double v = cross(b - a, c - a);
  const double scale = (b - a).norm() * (c - a).norm();
  if (std::abs(v) <= 1e-12 * scale) return 0;
  return v > 0 ? 1 : -1;
}

bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

struct Edge {
  double xmin, xmax, ymin, ymax;
  int polygon, index;
};

std::vector<Edge> sorted_edges(const Polyline2& p, int polygon) {
  std::vector<Edge> edges;
  const int n = int(p.size());
  edges.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Vec2& a = p[std::size_t(i)];
    const Vec2& b = p[std::size_t((i + 1) % n)];
    edges.push_back({std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.y(), b.y()),
                     polygon, i});
  }
  return edges;
}

// Calls visit(e, f) for every pair of edges whose boxes overlap (sweep over sorted xmin).
template <typename Visit>
bool any_overlapping_pair(std::vector<Edge> edges, const Visit& visit) {
  std::sort(edges.begin(), edges.end(), [](const Edge& a, const Edge& b) {
    if (a.xmin != b.xmin) return a.xmin < b.xmin;
    if (a.polygon != b.polygon) return a.polygon < b.polygon;
    return a.index < b.index;
  });
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size() && edges[j].xmin <= edges[i].xmax; ++j)
      if (edges[j].ymin <= edges[i].ymax && edges[i].ymin <= edges[j].ymax && visit(edges[i], edges[j])) return true;
  return false;
}

}  // namespace

double signed_area(const Polyline2& polygon) {
  const std::size_t n = polygon.size();
  double a = 0;
  for (std::size_t i = 0; i < n; ++i) a += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * a;
}

Polyline2 counter_clockwise(const Polyline2& polygon) {
  if (signed_area(polygon) >= 0 || polygon.empty()) return polygon;
  Polyline2 out;
  out.reserve(polygon.size());
  out.push_back(polygon[0]);
  for (std::size_t i = polygon.size() - 1; i >= 1; --i) out.push_back(polygon[i]);
  return out;
}

bool point_in_polygon(const Polyline2& polygon, const Vec2& p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

BoundaryPosition closest_boundary_position(const Polyline2& polygon, const Vec2& p) {
  BoundaryPosition best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const int n = int(polygon.size());
  for (int i = 0; i < n; ++i) {
    const Vec2& a = polygon[std::size_t(i)];
    const Vec2& b = polygon[std::size_t((i + 1) % n)];
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + t * ab;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = {i, t, q};
    }
  }
  return best;
}

double distance_to_boundary(const Polyline2& polygon, const Vec2& p) {
  return (closest_boundary_position(polygon, p).point - p).norm();
}

std::optional<RayHit> first_ray_hit(const Polyline2& polygon, const Vec2& origin, const Vec2& dir, double t_min) {
  std::optional<RayHit> best;
  const int n = int(polygon.size());
  if (n == 0) return best;
  // Side of the ray's line for each vertex, computed once: an edge whose ends are strictly on
  // the same side cannot cross, which rejects almost every edge for two multiplications.
  double side_a = cross(dir, polygon[0] - origin);
  for (int i = 0; i < n; ++i) {
    const Vec2& a = polygon[std::size_t(i)];
    const Vec2& b = polygon[std::size_t((i + 1) % n)];
    const double side_b = cross(dir, b - origin);
    const bool same_side = (side_a > 0 && side_b > 0) || (side_a < 0 && side_b < 0);
    side_a = side_b;
    if (same_side) continue;
    const Vec2 e = b - a;
    const double denom = cross(dir, e);
    if (std::abs(denom) <= 1e-14 * e.norm() * dir.norm()) continue;  // parallel: no single crossing
    const Vec2 ao = a - origin;
    const double t = cross(ao, e) / denom;
    const double u = cross(ao, dir) / denom;
    if (t <= t_min || u < 0.0 || u > 1.0) continue;
    if (!best || t < best->t) best = RayHit{t, {i, u, a + u * e}};
  }
  return best;
}

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orientation(a, b, c), o2 = orientation(a, b, d);
  const int o3 = orientation(c, d, a), o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

bool is_simple(const Polyline2& polygon) {
  const int n = int(polygon.size());
  if (n < 3) return false;
  for (int i = 0; i < n; ++i)
    if (polygon[std::size_t(i)] == polygon[std::size_t((i + 1) % n)]) return false;
  auto pt = [&](int i) -> const Vec2& { return polygon[std::size_t(((i % n) + n) % n)]; };
  const bool crossing = any_overlapping_pair(sorted_edges(polygon, 0), [&](const Edge& e, const Edge& f) {
    const int i = e.index, j = f.index;
    const bool adjacent = (i + 1) % n == j || (j + 1) % n == i;
    if (adjacent) {
      // Neighbours share a vertex; they are bad only if they fold back onto each other.
      const int shared = (i + 1) % n == j ? j : i;
      const Vec2& s = pt(shared);
      const Vec2 u = pt(shared - 1) - s, v = pt(shared + 1) - s;
      return n > 3 && std::abs(cross(u, v)) <= 1e-12 * u.norm() * v.norm() && u.dot(v) > 0;
    }
    return segments_intersect(pt(i), pt(i + 1), pt(j), pt(j + 1));
  });
  return !crossing;
}

bool boundaries_touch(const Polyline2& a, const Polyline2& b) {
  std::vector<Edge> edges = sorted_edges(a, 0);
  const std::vector<Edge> eb = sorted_edges(b, 1);
  edges.insert(edges.end(), eb.begin(), eb.end());
  const int na = int(a.size()), nb = int(b.size());
  return any_overlapping_pair(std::move(edges), [&](const Edge& e, const Edge& f) {
    if (e.polygon == f.polygon) return false;
    const Edge& ea = e.polygon == 0 ? e : f;
    const Edge& eb2 = e.polygon == 0 ? f : e;
    return segments_intersect(a[std::size_t(ea.index)], a[std::size_t((ea.index + 1) % na)],
                              b[std::size_t(eb2.index)], b[std::size_t((eb2.index + 1) % nb)]);
  });
}

bool polyline_touches(const Polyline2& line, const Polyline2& polygon) {
  std::vector<Edge> edges = sorted_edges(line, 0);
  if (!edges.empty()) edges.pop_back();  // open: no closing edge
  const std::vector<Edge> ep = sorted_edges(polygon, 1);
  edges.insert(edges.end(), ep.begin(), ep.end());
  const int np = int(polygon.size());
  return any_overlapping_pair(std::move(edges), [&](const Edge& e, const Edge& f) {
    if (e.polygon == f.polygon) return false;
    const Edge& el = e.polygon == 0 ? e : f;
    const Edge& eg = e.polygon == 0 ? f : e;
    return segments_intersect(line[std::size_t(el.index)], line[std::size_t(el.index + 1)],
                              polygon[std::size_t(eg.index)], polygon[std::size_t((eg.index + 1) % np)]);
  });
}

ArcLength arc_length(const Polyline2& polygon) {
  ArcLength arc;
  const std::size_t n = polygon.size();
  arc.cumulative.resize(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    arc.cumulative[i + 1] = arc.cumulative[i] + (polygon[(i + 1) % n] - polygon[i]).norm();
  arc.total = arc.cumulative[n];
  return arc;
}

double arc_position(const ArcLength& arc, const BoundaryPosition& pos) {
  const std::size_t e = std::size_t(pos.edge);
  return arc.cumulative[e] + pos.param * (arc.cumulative[e + 1] - arc.cumulative[e]);
}

Vec2 point_at_arc(const Polyline2& polygon, const ArcLength& arc, double s) {
  const std::size_t n = polygon.size();
  if (arc.total <= 0) return polygon[0];
  s = std::fmod(s, arc.total);
  if (s < 0) s += arc.total;
  const auto it = std::upper_bound(arc.cumulative.begin(), arc.cumulative.end(), s);
  std::size_t e = std::size_t(std::max<std::ptrdiff_t>(0, (it - arc.cumulative.begin()) - 1));
  e = std::min(e, n - 1);
  const double len = arc.cumulative[e + 1] - arc.cumulative[e];
  const double t = len > 0 ? (s - arc.cumulative[e]) / len : 0.0;
  return polygon[e] + t * (polygon[(e + 1) % n] - polygon[e]);
}

Polyline2 without_duplicates(const Polyline2& polygon, double eps) {
  Polyline2 out;
  out.reserve(polygon.size());
  for (const Vec2& p : polygon)
    if (out.empty() || (p - out.back()).norm() > eps) out.push_back(p);
  while (out.size() > 1 && (out.back() - out.front()).norm() <= eps) out.pop_back();
  return out;
}

Box2 bounding_box(const Polyline2& points) {
  Box2 box;
  if (points.empty()) return box;
  box.lo = box.hi = points[0];
  for (const Vec2& p : points) {
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  }
  return box;
}

Polyline2 checked_contour(const Polyline2& polygon, const std::string& what, double min_size) {
  for (const Vec2& p : polygon)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw SketchElementError("the " + what + " has a non-finite coordinate; redraw it");
  const Box2 box0 = bounding_box(polygon);
  Polyline2 clean = without_duplicates(polygon, 1e-9 * std::max(1.0, box0.diagonal()));
  if (clean.size() < 3)
    throw SketchElementError("the " + what + " has fewer than 3 distinct points; draw a larger closed outline");
  const Box2 box = bounding_box(clean);
  const double small = std::max(min_size, 1e-9 * std::max(1.0, box.hi.cwiseAbs().maxCoeff()));
  if (box.width() < small || box.height() < small || std::abs(signed_area(clean)) < small * small * 0.5)
    throw SketchElementError("the " + what + " is too small or flat (" + std::to_string(box.width()) + " x " +
                             std::to_string(box.height()) + "); draw it at least " + std::to_string(small) +
                             " across in both directions");
  if (!is_simple(clean))
    throw SketchElementError("the " + what + " crosses itself; redraw it as one loop that does not overlap");
  return counter_clockwise(clean);
}

void require_finite(const ElementGeometry& g, const char* element) {
  bool ok = true;
  for (const Vec3& p : g.vertices) ok = ok && p.allFinite();
  for (const Vec3& p : g.skeleton) ok = ok && p.allFinite();
  for (double w : g.weights) ok = ok && std::isfinite(w);
  if (!ok)
    throw SketchElementError(std::string("the ") + element +
                             " came out with non-finite coordinates; redraw the strokes larger or smoother");
}

double sampling_unit(double option_unit, const Box2& reference) {
  if (option_unit > 0 && std::isfinite(option_unit)) return option_unit;
  return std::max(reference.diagonal(), 1e-12) / 300.0;
}

}  // namespace skelform::sketch::detail
