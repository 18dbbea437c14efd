// Stroke-to-element mapping of §5.3 (Fig. 5.6): which strokes form which element. The text
// pairs strokes "by detecting the relationship among them" without saying how; the rule used
// here (choices in map_strokes.cpp):
//   - a stroke belongs to the smallest-area contour that holds >= 90 % of its points
//     (contours only hold contours of smaller area; ellipses hold nothing);
//   - contours nest even-odd: a contour inside an outer contour is its hole, a contour inside
//     a hole is a new outer contour;
//   - outer contour + hole + skeleton between them -> closed tube; contour + skeleton inside ->
//     open tube; lone contour -> prism; outer + hole, no skeleton -> complex prism; ellipse-tool
//     stroke -> ellipsoid. The tool decides a stroke's kind, never whether it is closed.
// Problems are reported per stroke (SketchDiagnostic); everything else is still mapped.
#pragma once

#include <string>
#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

// One stroke as drawn: its tool and its points in plane coordinates.
struct SketchStroke {
  StrokeKind kind = StrokeKind::Contour;
  Polyline2 points;
};

// A stroke-level problem: the stroke's index in the input and a message a person can act on.
struct SketchDiagnostic {
  int stroke = -1;
  std::string message;
};

// Mapping refined strokes to elements by containment (§5.3, Fig. 5.6).
struct MappingOptions {
  // Sketch unit s (L/300); must be > 0.
  double unit = 0;
  // A stroke belongs to a contour that holds at least this fraction of its points.
  double containment = 0.9;
  // Skeletons are paired with a contour holding this fraction of their points (the smaller of
  // the two fractions is used): the tube builder clips a skeleton that leaves its contour a
  // little, e.g. a spine drawn on into a fish's tail.
  double skeleton_containment = 0.6;
  // Contours and ellipses whose bounding box is narrower than this are too small to build.
  // 0 = 5 s.
  double min_size = 0;
};

// Strokes of one element (indices into the input; -1 = none). Ellipsoids use `outer` for the
// ellipse stroke.
struct MappedElement {
  ElementKind kind = ElementKind::Prism;
  int outer = -1;
  int inner = -1;
  int skeleton = -1;
  std::vector<int> strokes() const;  // the used strokes, increasing
};

struct MappingResult {
  std::vector<MappedElement> elements;  // ordered by their outer stroke's index
  std::vector<SketchDiagnostic> diagnostics;  // ordered by stroke index
};

// Maps refined strokes (contours and ellipses closed, as point lists without the repeated
// first point) to elements. Throws InvalidInputError for a non-positive unit or a containment
// fraction outside (0, 1]. Deterministic, independent of the stroke order up to the order of
// the output.
MappingResult map_strokes(const std::vector<SketchStroke>& strokes, const MappingOptions& options);

}  // namespace skelform::sketch
