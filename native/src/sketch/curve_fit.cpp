// Curve fits of §5.2 (Figs. 5.3-5.5). Choices (the text gives none of these):
// - Quadratic Bezier: one piece per control pair; the middle control point 2M - (K_i+K_{i+1})/2
//   with M the refined point at mid-arc, so the piece interpolates M (a control point at M
//   itself would only reach halfway to it).
// - Natural cubic: chord-length parameterisation (uniform parameters overshoot on uneven
//   spacing); closed curves are the open spline K_1..K_n, K_1, so S'' = 0 at K_1 on both sides.
// - Feature-preserving: key-point threshold 120 degrees (an option); indices wrap on closed
//   curves, ends of open curves are key, a closed curve without key points is one closed cubic;
//   a cubic span farther than max_deviation (default: the curve's turning tolerance tau, which
//   the line fit through the control points already meets) from the drawn stroke gets its
//   sharpest regular point as an extra key point (see fit_feature_preserving).
// - Output density: curved pieces sampled at spacing s; straight pieces keep only their ends,
//   so a polygon stays the same polygon (areas and corners exact).
#include "skelform/sketch/curve_fit.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "detail/stroke_polygon.h"
#include "skelform/core/errors.h"

namespace skelform::sketch {

namespace {

constexpr double kPi = 3.14159265358979323846;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Control points of a refined curve as a list (closed: without repetition).
Polyline2 control_points(const RefinedCurve& c) {
  Polyline2 k;
  for (int i : c.turning) k.push_back(c.points[std::size_t(i)]);
  return k;
}

// Appends the spline's samples over [t_0, t_m), or through t_m when `include_end`.
void sample_spline(const CubicSpline2& s, double spacing, bool include_end, Polyline2& out) {
  for (std::size_t i = 0; i + 1 < s.knots.size(); ++i) {
    const double h = s.knots[i + 1] - s.knots[i];
    const int steps = std::max(1, int(std::ceil(h / spacing)));
    out.push_back(s.points[i]);  // the knot itself, exactly (every control point is a vertex)
    for (int j = 1; j < steps; ++j) out.push_back(s.evaluate(s.knots[i] + h * double(j) / steps));
  }
  if (include_end && !s.points.empty()) out.push_back(s.points.back());
}

// Natural cubic through `control`, appended without its last point (the caller adds it).
void append_cubic(const Polyline2& control, double spacing, Polyline2& out) {
  const CubicSpline2 s = natural_cubic_spline(control);
  if (s.points.size() < 2) {
    if (!s.points.empty()) out.push_back(s.points.front());
    return;
  }
  sample_spline(s, spacing, false, out);
}

// Point at arc fraction 1/2 of the refined points from index a to b (b may pass n; wraps).
Vec2 mid_arc_point(const Polyline2& p, long a, long b) {
  const long n = long(p.size());
  double total = 0;
  for (long k = a; k < b; ++k) total += (p[std::size_t((k + 1) % n)] - p[std::size_t(k % n)]).norm();
  double walked = 0;
  for (long k = a; k < b; ++k) {
    const Vec2& u = p[std::size_t(k % n)];
    const Vec2& v = p[std::size_t((k + 1) % n)];
    const double len = (v - u).norm();
    if (walked + len >= 0.5 * total && len > 0) return u + (v - u) * ((0.5 * total - walked) / len);
    walked += len;
  }
  return p[std::size_t(a % n)];
}

Polyline2 fit_bezier(const RefinedCurve& c, double spacing) {
  const Polyline2& p = c.points;
  const long n = long(p.size());
  const std::vector<int>& t = c.turning;
  const std::size_t pieces = c.closed ? t.size() : t.size() - 1;
  Polyline2 out;
  for (std::size_t i = 0; i < pieces; ++i) {
    const long a = t[i];
    const long b = i + 1 < t.size() ? long(t[i + 1]) : long(t[0]) + n;
    const Vec2 k0 = p[std::size_t(a % n)], k1 = p[std::size_t(b % n)];
    const Vec2 m = mid_arc_point(p, a, b);
    const Vec2 ctrl = 2.0 * m - 0.5 * (k0 + k1);
    const double len = (m - k0).norm() + (k1 - m).norm();
    const int steps = std::max(1, int(std::ceil(len / spacing)));
    for (int j = 0; j < steps; ++j) {
      const double u = double(j) / steps;
      out.push_back((1 - u) * (1 - u) * k0 + 2 * u * (1 - u) * ctrl + u * u * k1);
    }
  }
  if (!c.closed) out.push_back(p[std::size_t(t.back())]);
  return out;
}

Polyline2 fit_natural_cubic(const Polyline2& k, bool closed, double spacing) {
  Polyline2 control = k;
  if (closed) control.push_back(k.front());
  Polyline2 out;
  append_cubic(control, spacing, out);
  if (!closed) out.push_back(k.back());
  return out;
}

// Largest distance between the refined points of the span (indices ra..rb of `raw`, wrapping)
// and the fitted samples, both ways: a fitted point far from every drawn point is an overshoot
// (a cubic bulging past a straight edge), a drawn point far from the fit is a cut corner.
double span_deviation(const Polyline2& raw, long ra, long rb, const Polyline2& fitted) {
  const long n = long(raw.size());
  Polyline2 drawn;
  for (long j = ra; j <= rb; ++j) drawn.push_back(raw[std::size_t(j % n)]);
  auto to_polyline = [](const Vec2& p, const Polyline2& line) {
    double best = line.empty() ? 0 : (p - line.front()).norm();
    for (std::size_t i = 0; i + 1 < line.size(); ++i)
      best = std::min(best, front_detail::distance_to_segment(p, line[i], line[i + 1]));
    return best;
  };
  double worst = 0;
  for (const Vec2& q : fitted) worst = std::max(worst, to_polyline(q, drawn));
  for (const Vec2& q : drawn) worst = std::max(worst, to_polyline(q, fitted));
  return worst;
}

// Interior angle at control point i (pi on a straight run).
double control_angle(const Polyline2& k, int i) {
  const int m = int(k.size());
  const Vec2& p = k[std::size_t(i % m)];
  const Vec2 a = k[std::size_t(((i - 1) % m + m) % m)] - p, b = k[std::size_t((i + 1) % m)] - p;
  if (a.norm() == 0 || b.norm() == 0) return kPi;
  return std::atan2(std::abs(cross(a, b)), a.dot(b));
}

// The feature-preserving fit with a guard the text does not have: a cubic span that departs
// from the drawn stroke by more than `max_deviation` promotes its sharpest regular point to a
// key point and is fitted again. A hand-drawn rectangle with a chamfered corner has two 135-degree
// turns there, neither below the key angle, and one natural cubic through its four corners
// bulges far outside the drawing; with the guard it stays a rectangle, while a circle (no key
// points, the cubic within tolerance) stays one smooth curve.
Polyline2 fit_feature_preserving(const RefinedCurve& curve, const Polyline2& k, double spacing, double angle,
                                 double max_deviation) {
  const bool closed = curve.closed;
  const int m = int(k.size());
  const long n = long(curve.points.size());
  const bool guarded = max_deviation > 0;
  std::vector<int> keys = feature_key_points(k, closed, angle);
  auto raw_index = [&](int control) { return long(curve.turning[std::size_t(control % m)]) + (control >= m ? n : 0); };
  auto sharpest_between = [&](int a, int b) {  // regular control point with the smallest angle in (a, b)
    int sharpest = a + 1;
    for (int j = a + 2; j < b; ++j)
      if (control_angle(k, j) < control_angle(k, sharpest)) sharpest = j;
    return sharpest;
  };
  if (keys.empty()) {  // closed curve, no key point: one closed cubic if it follows the drawing
    const Polyline2 out = fit_natural_cubic(k, true, spacing);
    Polyline2 loop = out;
    loop.push_back(out.front());
    if (!guarded || span_deviation(curve.points, 0, n, loop) <= max_deviation) return out;
    keys = {sharpest_between(-1, m)};
  }
  // Each span between consecutive key points is fitted once; one that leaves the drawing is
  // split at its sharpest regular point and its two halves fitted in turn (a span's fit
  // depends only on its own control points).
  Polyline2 out;
  std::function<void(int, int)> fit_span = [&](int a, int b) {
    if (b - a < 2) {  // no regular point between: a line
      out.push_back(k[std::size_t(a % m)]);
      return;
    }
    Polyline2 control;
    for (int j = a; j <= b; ++j) control.push_back(k[std::size_t(j % m)]);
    Polyline2 piece;
    append_cubic(control, spacing, piece);
    piece.push_back(control.back());
    if (guarded && span_deviation(curve.points, raw_index(a), raw_index(b), piece) > max_deviation) {
      const int j = sharpest_between(a, b);
      fit_span(a, j);
      fit_span(j, b);
      return;
    }
    piece.pop_back();
    out.insert(out.end(), piece.begin(), piece.end());
  };
  const std::size_t spans = closed ? keys.size() : keys.size() - 1;
  for (std::size_t i = 0; i < spans; ++i) fit_span(keys[i], i + 1 < keys.size() ? keys[i + 1] : keys[0] + m);
  if (!closed) out.push_back(k.back());
  // A closed curve may begin at a key point other than K_1; rotate so the output starts at K_1
  // like every other fit.
  if (closed) {
    auto it = std::find_if(out.begin(), out.end(), [&](const Vec2& q) { return q == k.front(); });
    if (it != out.end()) std::rotate(out.begin(), it, out.end());
  }
  return out;
}

}  // namespace

const char* to_string(FitMethod method) {
  switch (method) {
    case FitMethod::None: return "none";
    case FitMethod::QuadraticBezier: return "bezier";
    case FitMethod::NaturalCubic: return "cubic";
    case FitMethod::Line: return "line";
    case FitMethod::FeaturePreserving: return "feature";
  }
  return "unknown";
}

Vec2 CubicSpline2::evaluate(double t) const {
  const std::size_t m = knots.size();
  if (m == 0) return Vec2::Zero();
  if (m == 1) return points[0];
  std::size_t i = std::size_t(std::upper_bound(knots.begin(), knots.end(), t) - knots.begin());
  i = std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, m - 2);
  const double h = knots[i + 1] - knots[i];
  const double a = knots[i + 1] - t, b = t - knots[i];
  return second[i] * (a * a * a / (6 * h)) + second[i + 1] * (b * b * b / (6 * h)) +
         (points[i] / h - second[i] * (h / 6)) * a + (points[i + 1] / h - second[i + 1] * (h / 6)) * b;
}

Vec2 CubicSpline2::second_derivative(double t) const {
  const std::size_t m = knots.size();
  if (m < 2) return Vec2::Zero();
  std::size_t i = std::size_t(std::upper_bound(knots.begin(), knots.end(), t) - knots.begin());
  i = std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, m - 2);
  const double h = knots[i + 1] - knots[i];
  return second[i] * ((knots[i + 1] - t) / h) + second[i + 1] * ((t - knots[i]) / h);
}

CubicSpline2 natural_cubic_spline(const Polyline2& control) {
  CubicSpline2 s;
  for (const Vec2& q : control)
    if (s.points.empty() || (q - s.points.back()).norm() > 0) s.points.push_back(q);
  const std::size_t m = s.points.size();
  s.knots.assign(m, 0.0);
  for (std::size_t i = 1; i < m; ++i) s.knots[i] = s.knots[i - 1] + (s.points[i] - s.points[i - 1]).norm();
  s.second.assign(m, Vec2::Zero());
  if (m < 3) return s;
  // Tridiagonal system for the interior second derivatives (S'' = 0 at both ends), Thomas.
  const std::size_t k = m - 2;
  std::vector<double> diag(k), upper(k);
  std::vector<Vec2> rhs(k);
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = j + 1;
    const double h0 = s.knots[i] - s.knots[i - 1], h1 = s.knots[i + 1] - s.knots[i];
    diag[j] = 2 * (h0 + h1);
    upper[j] = h1;
    rhs[j] = 6 * ((s.points[i + 1] - s.points[i]) / h1 - (s.points[i] - s.points[i - 1]) / h0);
  }
  for (std::size_t j = 1; j < k; ++j) {
    const double lower = s.knots[j + 1] - s.knots[j];  // h_{i-1} of row j
    const double w = lower / diag[j - 1];
    diag[j] -= w * upper[j - 1];
    rhs[j] -= w * rhs[j - 1];
  }
  std::vector<Vec2> x(k);
  x[k - 1] = rhs[k - 1] / diag[k - 1];
  for (std::size_t j = k - 1; j-- > 0;) x[j] = (rhs[j] - upper[j] * x[j + 1]) / diag[j];
  for (std::size_t j = 0; j < k; ++j) s.second[j + 1] = x[j];
  return s;
}

std::vector<int> feature_key_points(const Polyline2& k, bool closed, double key_angle_degrees) {
  const int m = int(k.size());
  std::vector<int> keys;
  if (m == 0) return keys;
  const double threshold = key_angle_degrees * kPi / 180.0;
  auto at = [&](int i) -> const Vec2& { return k[std::size_t(((i % m) + m) % m)]; };
  for (int i = 0; i < m; ++i) {
    if (!closed && (i == 0 || i == m - 1)) {
      keys.push_back(i);
      continue;
    }
    if (closed && m < 3) continue;
    bool key = false;
    // (1) inflection: K_{i-2} and K_{i+1} strictly on opposite sides of the line K_{i-1}K_i.
    if (closed ? m >= 4 : i >= 2) {
      const Vec2 edge = at(i) - at(i - 1);
      const double c0 = cross(edge, at(i - 2) - at(i - 1));
      const double c1 = cross(edge, at(i + 1) - at(i - 1));
      key = (c0 > 0 && c1 < 0) || (c0 < 0 && c1 > 0);
    }
    // (2) sharp angle at K_i.
    if (!key) {
      const Vec2 a = at(i - 1) - at(i), b = at(i + 1) - at(i);
      if (a.norm() > 0 && b.norm() > 0) {
        const double angle = std::atan2(std::abs(cross(a, b)), a.dot(b));
        key = angle < threshold;
      }
    }
    if (key) keys.push_back(i);
  }
  return keys;
}

Polyline2 fit_curve(const RefinedCurve& curve, const FitOptions& options) {
  if (!std::isfinite(options.spacing) || options.spacing < 0)
    throw InvalidInputError("fit spacing must be finite and >= 0 (0 = the sketch unit), got " +
                            std::to_string(options.spacing));
  if (!(options.key_angle_degrees > 0 && options.key_angle_degrees <= 180))
    throw InvalidInputError("key_angle must be in (0, 180] degrees, got " + std::to_string(options.key_angle_degrees));
  const bool too_few = curve.closed ? curve.turning.size() < 3 : curve.turning.size() < 2;
  if (options.method == FitMethod::None || too_few || curve.points.size() < 2) return curve.points;
  double spacing = options.spacing > 0 ? options.spacing : curve.unit;
  if (!(spacing > 0)) spacing = 1.0;
  const Polyline2 k = control_points(curve);
  switch (options.method) {
    case FitMethod::QuadraticBezier: return fit_bezier(curve, spacing);
    case FitMethod::NaturalCubic: return fit_natural_cubic(k, curve.closed, spacing);
    case FitMethod::Line: return k;
    case FitMethod::FeaturePreserving: {
      const double deviation = options.max_deviation > 0 ? options.max_deviation : curve.tolerance;
      return fit_feature_preserving(curve, k, spacing, options.key_angle_degrees, deviation);
    }
    case FitMethod::None: break;
  }
  return curve.points;
}

}  // namespace skelform::sketch
