// Stroke refinement of §5.2 ("Basic Sketch Refinement", Fig. 5.2): down-sample, close gaps,
// close contours, turning points by recursive maximum-distance split, start-point
// rearrangement. The text gives no number for any step; every threshold is an option whose
// 0 means a default relative to the sketch unit s (the choices are written where they are
// coded, in refine_stroke.cpp):
//   s   = L / 300, L the bounding-box diagonal of the whole sketch (build_sketch sets it);
//         refine_stroke alone uses the stroke's own diagonal.
//   down-sample: drop a point closer than s to the last point kept;
//   gaps: a gap g > 2s is split into floor(g / s) equal parts, so spacing ends in [s, 2s];
//   knots: a self-crossing loop at most 0.25 of the rest (area; length when open) or at most
//         3 s across is cut out, a larger one (a figure-eight) is kept for the mapping to refuse;
//   turning points: tau = max(2s, 0.02 x the stroke's bounding-box diagonal).
#pragma once

#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

// Stroke refinement (dissertation §5.2, Fig. 5.2): down-sampling, gap splitting, trimming, turning
// points and rearrangement. Lengths are in sketch units s; a length of 0 is the default relative
// to s given with the field.
struct StrokeRefineOptions {
  // Sketch unit s. 0 = the stroke's own bounding-box diagonal / 300 (build_sketch always
  // passes the whole sketch's unit, so all strokes share one scale).
  double unit = 0;
  // Step 1: a point closer than this to the last point kept is dropped. 0 = s.
  double min_spacing = 0;
  // Step 2: a gap longer than this is split into floor(gap / min_spacing) equal parts. 0 = 2s.
  double max_gap = 0;
  // Step 4: the split tolerance tau. 0 = max(2s, relative_tolerance x stroke diagonal).
  double tolerance = 0;
  // Step 4: tau as a fraction of the stroke's bounding-box diagonal, used when tolerance is 0.
  double relative_tolerance = 0.02;
  // Step 3: trim an overshoot past the start (at its self-crossing or closest approach) and
  // ends that double back over the stroke.
  bool trim_ends = true;
  // Step 5 (Fig. 5.2): a closed list starts at its first turning point; the span across the
  // old start is re-tested against tau.
  bool rearrange = true;
  // Knots: a small self-crossing loop (at most knot_ratio of the rest of the stroke by area on
  // closed strokes, by length on open ones, or at most 3 s across) is cut out at its crossing;
  // larger crossings (a figure-eight) are left as drawn.
  bool cut_knots = true;
  // Knots: the largest loop cut out, as a fraction of the rest of the stroke (by area when
  // closed, by length when open).
  double knot_ratio = 0.25;
};

// A refined stroke. Closed curves do not repeat their first point.
struct RefinedCurve {
  Polyline2 points;
  // Increasing indices into points: the control points K_1..K_n of §5.2. Open curves: both
  // ends plus the turning points. Closed curves: index 0 (a turning point after
  // rearrangement) plus the others.
  std::vector<int> turning;
  bool closed = false;
  double unit = 0;       // the s used
  double tolerance = 0;  // the tau used
  int knots = 0;         // small self-crossing loops cut out
};

// Steps 1-5 for one stroke. `closed` comes from the tool (contours, ellipses and closed-tube
// skeletons are closed), never from the shape. Needs >= 1 point; a stroke whose points all
// coincide comes back as one point with no turning points beyond index 0. Deterministic.
RefinedCurve refine_stroke(const Polyline2& points, bool closed, const StrokeRefineOptions& options = {});

// Steps 1-2 alone on an open point list (keeps the first and last point).
Polyline2 resample_stroke(const Polyline2& points, double min_spacing, double max_gap);

// Step 4 alone: control-point indices of `points` by the recursive maximum-distance split
// (Douglas-Peucker), without rearrangement. Open: includes both ends. Closed: includes 0 and
// the point farthest from it, where the degenerate closed chord is first split.
std::vector<int> turning_points(const Polyline2& points, bool closed, double tolerance);

}  // namespace skelform::sketch
