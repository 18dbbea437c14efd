// The four curve fits of §5.2 ("User Specified Curve- and Line-Fitting", Figs. 5.3-5.5), all
// driven by the control points of a refined curve (refine_stroke.h). Contours get the chosen
// fit; skeletons only steps 1-4 of the refinement.
#pragma once

#include <vector>

#include "skelform/sketch/refine_stroke.h"
#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

enum class FitMethod {
  // The refined points as they are (no fit).
  None = 0,
  // One quadratic Bezier piece per consecutive control pair (K_i, K_{i+1}) [4]; its control
  // point 2M - (K_i + K_{i+1})/2, M the refined point at mid-arc, makes it pass through M.
  QuadraticBezier = 1,
  // Natural cubic spline [8] through all control points: chord-length parameter, S'' = 0 at
  // both ends; a closed curve runs K_1..K_n, K_1, so its ends meet at K_1.
  NaturalCubic = 2,
  // Straight segments between consecutive control points.
  Line = 3,
  // Key points (inflection or sharp angle) keep corners; a natural cubic through the control
  // points from one key point to the next when regular points lie between, a line otherwise.
  FeaturePreserving = 4,
};

const char* to_string(FitMethod method);

// Curve fit of the refined contours (§5.2, Figs. 5.3-5.5); skeletons get no fit.
struct FitOptions {
  // The fit through the control points: feature-preserving (the default), quadratic Bezier,
  // natural cubic, straight lines or none (the refined points as they are); in Python
  // FitMethod.feature, bezier, cubic, line and none.
  FitMethod method = FitMethod::FeaturePreserving;
  // Sample spacing of the curved pieces of the output. 0 = the curve's unit s.
  double spacing = 0;
  // Feature-preserving fit, criterion (2): K_i is a key point when the angle
  // K_{i-1} K_i K_{i+1} is below this (degrees, in (0, 180]). The text gives no value.
  double key_angle_degrees = 120.0;
  // Feature-preserving fit: a cubic span may depart from the drawn stroke by at most this much
  // before its sharpest regular point becomes a key point. 0 = the curve's tolerance tau.
  double max_deviation = 0;
};

// The dense polyline of the chosen fit. Closed curves do not repeat their first point; every
// control point is a vertex of the output; straight pieces contribute only their ends.
// Throws InvalidInputError for bad options. Deterministic.
Polyline2 fit_curve(const RefinedCurve& curve, const FitOptions& options = {});

// Key points of the feature-preserving fit, as indices into `control` (increasing).
// (1) K_{i-2} and K_{i+1} lie strictly on opposite sides of the line K_{i-1}K_i (the text's
// "C2 discontinuity"; it marks an inflection on the edge K_{i-1}K_i, tagged at K_i as the text
// does), or (2) the angle at K_i is below key_angle_degrees. Indices wrap on closed curves; the
// ends of open curves are key points.
std::vector<int> feature_key_points(const Polyline2& control, bool closed, double key_angle_degrees);

// Natural cubic spline through open control points (consecutive duplicates are skipped),
// parameterised by chord length t_0 = 0 < t_1 < ... < t_m.
struct CubicSpline2 {
  std::vector<double> knots;  // t_i
  Polyline2 points;           // S(t_i)
  Polyline2 second;           // S''(t_i); zero at both ends
  Vec2 evaluate(double t) const;
  Vec2 second_derivative(double t) const;
};
CubicSpline2 natural_cubic_spline(const Polyline2& control);

}  // namespace skelform::sketch
