// Cross-sections (tube_cross_section.h).
#include "tube_cross_section.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skelform::sketch::detail {
namespace {

Vec2 left_of(const Vec2& n) { return Vec2(-n.y(), n.x()); }  // z x n

// Smallest |q| over q in segment [a, b] (local coordinates: x along the tangent, y across)
// restricted to the wedge y >= |x| and, when end_side != 0, to end_side * x <= 0; infinity when
// the segment misses that region.
double wedge_distance(const Vec2& a, const Vec2& b, int end_side) {
  double lo = 0, hi = 1;
  const Vec2 d = b - a;
  // Half-planes y - x >= 0, y + x >= 0 and -end_side x >= 0, each as f0 + t df >= 0.
  for (int h = 0; h < 3; ++h) {
    if (h == 2 && end_side == 0) break;
    const double sx = h == 0 ? -1.0 : 1.0;
    const double f0 = h == 2 ? -end_side * a.x() : a.y() + sx * a.x();
    const double df = h == 2 ? -end_side * d.x() : d.y() + sx * d.x();
    if (std::abs(df) < 1e-300) {
      if (f0 < 0) return std::numeric_limits<double>::infinity();
      continue;
    }
    const double t = -f0 / df;
    if (df > 0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
  }
  if (lo > hi) return std::numeric_limits<double>::infinity();
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp(-a.dot(d) / len2, lo, hi) : lo;
  return (a + t * d).norm();
}

}  // namespace

bool TubeBoundary::inside(const Vec2& p) const {
  if (contours.empty() || !point_in_polygon(contours[0], p)) return false;
  for (std::size_t i = 1; i < contours.size(); ++i)
    if (point_in_polygon(contours[i], p)) return false;
  return true;
}

std::optional<TubeBoundary::Hit> TubeBoundary::first_hit(const Vec2& p, const Vec2& dir) const {
  std::optional<Hit> best;
  for (std::size_t c = 0; c < contours.size(); ++c) {
    const auto h = first_ray_hit(contours[c], p, dir, 0.0);
    if (h && (!best || h->t < best->t)) best = Hit{h->t, int(c), h->position};
  }
  return best;
}

double TubeBoundary::side_distance(const Vec2& p, const Vec2& tangent, double bound, int end_side) const {
  const Vec2 across = left_of(tangent);
  double best = bound;
  for (const Polyline2& poly : contours) {
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = poly[i] - p, b = poly[(i + 1) % n] - p;
      // Cheap reject: the edge's box is farther than the best distance so far.
      const double bx = std::max({0.0, std::min(a.x(), b.x()), -std::max(a.x(), b.x())});
      const double by = std::max({0.0, std::min(a.y(), b.y()), -std::max(a.y(), b.y())});
      if (bx * bx + by * by >= best * best) continue;
      const Vec2 la(a.dot(tangent), a.dot(across)), lb(b.dot(tangent), b.dot(across));
      best = std::min(best, wedge_distance(la, lb, end_side));
      best = std::min(best, wedge_distance(Vec2(la.x(), -la.y()), Vec2(lb.x(), -lb.y()), end_side));
    }
  }
  return best;
}

Chord perpendicular_chord(const TubeBoundary& boundary, const Vec2& p, const Vec2& n) {
  Chord chord;
  const Vec2 side = left_of(n);
  chord.left = boundary.first_hit(p, side);
  chord.right = boundary.first_hit(p, -side);
  if (chord.left) chord.left_point = p + chord.left->t * side;
  if (chord.right) chord.right_point = p - chord.right->t * side;
  return chord;
}

RadiusEstimate estimate_radius(const TubeBoundary& boundary, const Vec2& p, const Vec2& n, double turning_angle,
                               double unit, int end_side) {
  RadiusEstimate r;
  r.chord = perpendicular_chord(boundary, p, n);
  // A perpendicular crossing lies in the cone, so the chord bounds d_min from above.
  double bound = std::numeric_limits<double>::infinity();
  if (r.chord.left) bound = std::min(bound, r.chord.left->t);
  if (r.chord.right) bound = std::min(bound, r.chord.right->t);
  const double d_min = boundary.side_distance(p, n, bound * (1 + 1e-12), end_side);
  const double theta = std::clamp(turning_angle, 0.0, 2.0 * M_PI / 3.0);
  const double c = std::max(0.5, std::cos(0.5 * theta));
  double half = r.chord.complete() ? r.chord.half_length() : std::numeric_limits<double>::infinity();
  if (std::isfinite(d_min)) {
    const double dr = std::max(unit, 0.05 * d_min);
    half = std::min(half, (d_min + dr) / c);
  }
  if (!std::isfinite(half)) half = 0;  // no wall anywhere: the caller refuses the ring
  r.in_plane = half;
  r.depth = half * c;
  return r;
}

}  // namespace skelform::sketch::detail
