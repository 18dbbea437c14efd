// The cross-section of a tube at one skeleton point (§5.3.1 C, Eq. 5.2, Fig. 5.9): the line
// through K perpendicular to the tangent, its first crossing with the contour on each side
// (constraint II holds by construction: the segment from K to a first crossing never leaves the
// contour), and the distance d_min that constraint I clamps the radius with.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "polygon2d.h"

namespace skelform::sketch::detail {

// The region a tube lives in: inside contours[0], outside every further contour (the inner
// contour of a closed tube, §5.3.2A). Contours are checked and counter-clockwise.
struct TubeBoundary {
  std::vector<Polyline2> contours;

  bool inside(const Vec2& p) const;
  // First crossing of the ray p + t*dir (t > 0, |dir| = 1) with any contour.
  struct Hit {
    double t = 0;
    int contour = 0;
    BoundaryPosition position;
  };
  std::optional<Hit> first_hit(const Vec2& p, const Vec2& dir) const;
  // Distance from p to the boundary counting only boundary points within 45 degrees of the
  // direction perpendicular to `tangent`. Constraint I guards against chords made oblique by a
  // rough tangent; the walls beside the skeleton matter for that, the wall ahead of a tube's end
  // does not (otherwise every end ring would shrink to its distance from the end of the
  // contour). Infinity when no boundary point lies in the cone.
  // `bound`: a known upper bound (edges farther away are skipped). end_side = +1 / -1 at the
  // last / first ring of an open tube: only boundary points behind the end (on the tube's side
  // of the perpendicular) count, because the wall ahead of an end is the cap's business, and
  // it would otherwise shrink an end ring that sits closer than r/sqrt2 to the end of the contour.
  double side_distance(const Vec2& p, const Vec2& tangent, double bound = std::numeric_limits<double>::infinity(),
                       int end_side = 0) const;
};

// Eq. 5.2 at point p with unit tangent n: chord ends on the left (z x n side) and right.
struct Chord {
  std::optional<TubeBoundary::Hit> left;
  std::optional<TubeBoundary::Hit> right;
  Vec2 left_point{0, 0};
  Vec2 right_point{0, 0};
  bool complete() const { return left && right; }
  double half_length() const { return 0.5 * (left_point - right_point).norm(); }
};
Chord perpendicular_chord(const TubeBoundary& boundary, const Vec2& p, const Vec2& n);

// The in-plane radius at p (tangent n, |n| = 1): half the chord, clamped by constraint I to
// (d_min + dr) / cos(theta/2) with dr = max(unit, 0.05 d_min). theta is the skeleton's turning
// angle at p (0 on straight runs); cos(theta/2) is clamped to >= 0.5. See tube_core.cpp for why
// the clamp is divided by cos(theta/2) (the L-bend mitre).
struct RadiusEstimate {
  double in_plane = 0;   // a
  double depth = 0;      // b = a * cos(theta/2)
  Chord chord;
};
RadiusEstimate estimate_radius(const TubeBoundary& boundary, const Vec2& p, const Vec2& n, double turning_angle,
                               double unit, int end_side = 0);

}  // namespace skelform::sketch::detail
