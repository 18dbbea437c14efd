// Pipeline B entry point (dissertation ch. 5): strokes in the drawing plane -> refined curves
// (§5.2) -> elements (§5.3, Fig. 5.6) -> geometry from the element builders -> optional
// mirrored copies and automatic part tree (§5.4) -> world space through the PlaneFrame.
// Stroke-level problems never throw: they come back as diagnostics and the rest is built.
#pragma once

#include <vector>

#include "skelform/core/progress.h"
#include "skelform/sketch/curve_fit.h"
#include "skelform/sketch/element_builders.h"
#include "skelform/sketch/map_strokes.h"
#include "skelform/sketch/refine_stroke.h"
#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

// A mirrored copy of the element that uses `stroke`, across the in-plane line through
// axis_point along axis_direction (plane coordinates). The default direction (0, 1) is the
// vertical line x = axis_point.x.
struct MirrorRequest {
  int stroke = -1;            // index of any stroke of the element to mirror
  Vec2 axis_point{0, 0};      // a point of the mirror line (plane coordinates)
  Vec2 axis_direction{0, 1};  // the mirror line's direction (plane coordinates, not zero)
};

// Everything build_sketch takes besides the strokes and the frame (§5.2-§5.4).
struct SketchOptions {
  // Refinement (§5.2). refine.unit = 0: the unit s is L/300, L the bounding-box diagonal of
  // all strokes; the same s is passed to the mapping and to the element builders.
  StrokeRefineOptions refine;
  // Fit of the contours (skeletons get no fit; ellipse strokes are used as refined).
  FitOptions fit;
  // Containment and size thresholds (mapping.unit is overwritten with s).
  MappingOptions mapping;
  // Element geometry (element.unit is overwritten with s).
  ElementOptions element;
  // Strokes whose extent and length are both under this are strays (a click, a flick): they are
  // dropped with a diagnostic and never reach refinement. 0 = 4 s.
  double stray_length = 0;
  // Automatic part tree (§5.4): an element's parent is the smallest larger element whose outline
  // holds its root (else the larger one passing nearest); off, every element is a root (parent -1).
  bool part_tree = true;
  // Mirrored copies (MirrorRequest), appended after the drawn elements in request order. From
  // Python assign a new list: the list read is a copy, appending to it changes nothing.
  std::vector<MirrorRequest> mirrors;
};

struct SketchElement {
  ElementGeometry geometry;  // world space (curves stay in plane coordinates)
  std::vector<int> strokes;  // source stroke indices, increasing
  int parent = -1;           // index into SketchResult::elements; -1 = root (or no part tree)
  int mirror_of = -1;        // the element this one mirrors; -1 = drawn
};

struct SketchResult {
  std::vector<SketchElement> elements;  // drawn elements ordered by their first contour/ellipse stroke
  std::vector<SketchDiagnostic> diagnostics;  // ordered by stroke index
  double unit = 0;                      // the sketch unit s used
  PlaneFrame frame;                     // the drawing plane the elements were mapped out of
};

// Throws InvalidInputError unless the frame is finite, orthonormal and right-handed
// (u x v = normal), within 1e-6.
void validate_frame(const PlaneFrame& frame);

// Plane coordinates ((p - origin) . u, (p - origin) . v) of world points (the component along
// the normal is dropped: points are projected into the plane).
Polyline2 project_to_plane(const std::vector<Vec3>& points, const PlaneFrame& frame);

// World point of plane coordinates (x, y, z): origin + x u + y v + z normal.
Vec3 plane_to_world(const Vec3& p, const PlaneFrame& frame);

// Builds the sketch. Throws InvalidInputError for argument-level errors (a non-finite point, a
// bad frame, a bad option, a mirror request naming no stroke); strokes with fewer than 2 points
// or too short to mean anything (stray_length) are dropped with a diagnostic, never an error; CancelledError through
// `progress`. Stroke-level problems (and SketchElementError, or any InvalidInputError, from a builder) become
// diagnostics. Deterministic.
SketchResult build_sketch(const std::vector<SketchStroke>& strokes, const PlaneFrame& frame = {},
                          const SketchOptions& options = {}, const Progress& progress = {});

}  // namespace skelform::sketch
