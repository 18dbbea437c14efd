// Element geometry of §5.3 (Fig. 5.6-5.16): one builder per element kind, all in drawing-plane
// coordinates (sketch_types.h). Inputs are refined curves (refine_stroke.h): contours closed,
// as point lists without the repeated first point; skeletons with their turning points.
// A builder that cannot make valid geometry from its input throws SketchElementError with a
// message a person can act on; build_sketch turns that into a per-stroke diagnostic.
#pragma once

#include <vector>

#include "skelform/core/errors.h"
#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

// The strokes cannot make this element (too small, degenerate, self-intersecting...).
class SketchElementError : public InvalidInputError {
 public:
  using InvalidInputError::InvalidInputError;
};

// Element geometry: tubes (§5.3.1, §5.3.2A), ellipsoids (§5.3.2B) and prisms (§5.3.2C).
struct ElementOptions {
  // Sampling unit s of the whole sketch (L/300, L the sketch's bounding-box diagonal); every
  // length option of this struct that is 0 means "a default relative to s or to the element".
  double unit = 0;
  int n_seg = 36;  // quads around a ring (§3.2.3.2); even, so caps have diametric vertices
  // Prism thickness; 0 = 0.25 * min(w, h) of the contour's bounding box.
  double prism_thickness = 0;
  // Prisms centred on the plane, z in [-t/2, t/2], instead of the literal §5.3.2C reading (top at
  // z = 0, bottom at z = -t).
  bool prism_centered = false;
  // Open/closed tubes: move the skeleton to the contour midpoints before the radii (§5.3.1 D).
  bool correct_skeleton = true;
  // Extend an open tube's skeleton that stops short of its contour to about one radius from the
  // outline before the rings are made, so the caps reach the contour.
  bool extend_ends = true;
  // Stacks of the ellipsoid (§5.3.2B).
  int ellipsoid_stacks = 18;
  // Tubes: regular ring spacing along the skeleton between key points; 0 = 4 * unit. Rings are
  // added beyond it where the radius departs from linear interpolation (Fig. 5.9c).
  double tube_ring_spacing = 0;
};

// A skeleton as the tube builders take it: its points and the indices of its turning points
// (including both ends for open skeletons; for a closed skeleton, index 0 is a turning point and
// the list does not repeat it at the end).
struct SkeletonCurve {
  Polyline2 points;
  std::vector<int> turning;  // increasing indices into points
  bool closed = false;
};

// §5.3.1: contour (closed polygon) with a skeleton inside.
ElementGeometry build_open_tube(const Polyline2& contour, const SkeletonCurve& skeleton,
                                const ElementOptions& options);
// §5.3.2A: outer and inner contour with a closed skeleton between them.
ElementGeometry build_closed_tube(const Polyline2& outer, const Polyline2& inner,
                                  const SkeletonCurve& skeleton, const ElementOptions& options);
// §5.3.2B: an ellipse-tool stroke (any closed-ish polyline).
ElementGeometry build_ellipsoid(const Polyline2& stroke, const ElementOptions& options);
// §5.3.2C: a lone contour (convex or concave simple polygon).
ElementGeometry build_prism(const Polyline2& contour, const ElementOptions& options);
// §5.3.2D: outer contour with one hole.
ElementGeometry build_complex_prism(const Polyline2& outer, const Polyline2& inner,
                                    const ElementOptions& options);

}  // namespace skelform::sketch
