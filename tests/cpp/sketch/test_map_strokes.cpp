// Stroke-to-element mapping (§5.3, Fig. 5.6): every fixture in every stroke order, the tool
// (not closedness) deciding, each diagnostic on the right stroke, hand-drawn variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "front_test_util.h"
#include "skelform/core/errors.h"
#include "skelform/sketch/map_strokes.h"
#include "skelform/sketch/refine_stroke.h"

namespace skelform::sketch {
namespace {

using test::circle_points;
using test::line_points;
using test::rectangle;
using test::sample_polygon;

SketchStroke contour(Polyline2 p) { return {StrokeKind::Contour, std::move(p)}; }
SketchStroke skeleton(Polyline2 p) { return {StrokeKind::Skeleton, std::move(p)}; }
SketchStroke ellipse(Polyline2 p) { return {StrokeKind::Ellipse, std::move(p)}; }

Polyline2 offset(Polyline2 p, Vec2 d) {
  for (Vec2& q : p) q += d;
  return p;
}

Polyline2 star(Vec2 c, double r_out, double r_in, int spikes, double step) {
  Polyline2 corners;
  for (int i = 0; i < 2 * spikes; ++i) {
    const double a = test::kPi * i / spikes + test::kPi / 2;
    corners.push_back(c + (i % 2 ? r_in : r_out) * Vec2(std::cos(a), std::sin(a)));
  }
  return sample_polygon(corners, step);
}

// The five fixtures of Fig. 5.6, each placed at `at`.
std::vector<SketchStroke> open_tube(Vec2 at) {
  return {contour(sample_polygon(offset(rectangle(0, 0, 100, 20), at), 0.5)),
          skeleton(line_points(at + Vec2(5, 10), at + Vec2(95, 10), 200))};
}
std::vector<SketchStroke> closed_tube(Vec2 at) {
  return {contour(circle_points(at, 50, 400)), contour(circle_points(at, 30, 300)),
          skeleton(circle_points(at, 40, 350))};
}
std::vector<SketchStroke> ellipsoid(Vec2 at) {
  Polyline2 p;
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * test::kPi * i / 300;
    p.push_back(at + Vec2(30 * std::cos(a), 50 * std::sin(a)));
  }
  return {ellipse(p)};
}
std::vector<SketchStroke> prism(Vec2 at) { return {contour(star(at, 50, 20, 5, 0.5))}; }
std::vector<SketchStroke> complex_prism(Vec2 at) {
  return {contour(sample_polygon(offset(rectangle(-50, -50, 50, 50), at), 0.5)),
          contour(sample_polygon(offset(rectangle(-20, -20, 20, 20), at), 0.5))};
}

// Refines like build_sketch (one unit for the sketch; contours and ellipses closed) and maps.
MappingResult map_raw(const std::vector<SketchStroke>& strokes) {
  Polyline2 all;
  for (const auto& s : strokes) all.insert(all.end(), s.points.begin(), s.points.end());
  Vec2 lo = all[0], hi = all[0];
  for (const Vec2& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  StrokeRefineOptions r;
  r.unit = (hi - lo).norm() / 300;
  std::vector<SketchStroke> refined;
  for (const auto& s : strokes)
    refined.push_back({s.kind, refine_stroke(s.points, s.kind != StrokeKind::Skeleton, r).points});
  MappingOptions m;
  m.unit = r.unit;
  return map_strokes(refined, m);
}

std::multiset<ElementKind> kinds(const MappingResult& r) {
  std::multiset<ElementKind> k;
  for (const auto& e : r.elements) k.insert(e.kind);
  return k;
}

// Every permutation of `strokes` maps to one element of `kind` using all strokes.
void expect_every_order(const std::vector<SketchStroke>& strokes, ElementKind kind) {
  std::vector<int> order(strokes.size());
  std::iota(order.begin(), order.end(), 0);
  do {
    std::vector<SketchStroke> s;
    for (int i : order) s.push_back(strokes[std::size_t(i)]);
    const MappingResult r = map_raw(s);
    ASSERT_EQ(r.elements.size(), 1u) << to_string(kind);
    EXPECT_EQ(r.elements[0].kind, kind);
    EXPECT_EQ(r.elements[0].strokes().size(), strokes.size());
    EXPECT_TRUE(r.diagnostics.empty()) << r.diagnostics[0].message;
  } while (std::next_permutation(order.begin(), order.end()));
}

TEST(SketchMapStrokes, EachFigure56FixtureInEveryStrokeOrder) {
  expect_every_order(open_tube(Vec2(0, 0)), ElementKind::OpenTube);
  expect_every_order(closed_tube(Vec2(0, 0)), ElementKind::ClosedTube);
  expect_every_order(ellipsoid(Vec2(0, 0)), ElementKind::Ellipsoid);
  expect_every_order(prism(Vec2(0, 0)), ElementKind::Prism);
  expect_every_order(complex_prism(Vec2(0, 0)), ElementKind::ComplexPrism);
}

TEST(SketchMapStrokes, AllFiveFixturesInOneSketchInShuffledOrders) {
  std::vector<SketchStroke> all;
  for (auto part : {open_tube(Vec2(0, 0)), closed_tube(Vec2(200, 0)), ellipsoid(Vec2(400, 0)), prism(Vec2(0, 200)),
                    complex_prism(Vec2(200, 200))})
    all.insert(all.end(), part.begin(), part.end());
  const std::multiset<ElementKind> expected{ElementKind::OpenTube, ElementKind::ClosedTube, ElementKind::Ellipsoid,
                                            ElementKind::Prism, ElementKind::ComplexPrism};
  test::Noise rng;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<int> order(all.size());
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[std::size_t((rng.next() + 1) * 0.5 * double(i)) % i]);
    if (trial == 1) std::reverse(order.begin(), order.end());
    std::vector<SketchStroke> s;
    for (int i : order) s.push_back(all[std::size_t(i)]);
    const MappingResult r = map_raw(s);
    EXPECT_EQ(kinds(r), expected) << "trial " << trial;
    EXPECT_TRUE(r.diagnostics.empty());
    // Every stroke used exactly once.
    std::vector<int> used;
    for (const auto& e : r.elements)
      for (int i : e.strokes()) used.push_back(i);
    std::sort(used.begin(), used.end());
    std::vector<int> want(all.size());
    std::iota(want.begin(), want.end(), 0);
    EXPECT_EQ(used, want);
  }
}

TEST(SketchMapStrokes, NestedContoursAlternateOuterHoleIsland) {
  // A frame with a window (complex prism), and inside the window an island with its own
  // skeleton (open tube): each stroke belongs to the smallest contour holding it, in any order.
  const std::vector<SketchStroke> all{contour(sample_polygon(rectangle(0, 0, 200, 200), 0.5)),
                                      contour(sample_polygon(rectangle(20, 20, 180, 180), 0.5)),
                                      contour(sample_polygon(rectangle(50, 90, 150, 110), 0.5)),
                                      skeleton(line_points(Vec2(55, 100), Vec2(145, 100), 100))};
  std::vector<int> order{0, 1, 2, 3};
  do {
    std::vector<SketchStroke> s;
    for (int i : order) s.push_back(all[std::size_t(i)]);
    const MappingResult r = map_raw(s);
    ASSERT_EQ(r.elements.size(), 2u);
    EXPECT_TRUE(r.diagnostics.empty());
    std::map<ElementKind, std::vector<int>> used;  // kind -> original stroke indices
    for (const auto& e : r.elements) {
      std::vector<int> orig;
      for (int i : e.strokes()) orig.push_back(order[std::size_t(i)]);
      std::sort(orig.begin(), orig.end());
      used[e.kind] = orig;
    }
    EXPECT_EQ(used[ElementKind::ComplexPrism], (std::vector<int>{0, 1}));
    EXPECT_EQ(used[ElementKind::OpenTube], (std::vector<int>{2, 3}));
  } while (std::next_permutation(order.begin(), order.end()));
}

TEST(SketchMapStrokes, TheToolNotClosednessDecidesTheKind) {
  // A contour drawn open (a "C" missing a quarter) is still a prism; an ellipse-tool rectangle
  // is an ellipsoid; an elliptic contour is a prism; a closed skeleton loop in a contour with no
  // hole is an open tube's skeleton.
  Polyline2 c = sample_polygon(rectangle(0, 0, 100, 60), 0.5);
  c.resize(c.size() * 3 / 4);
  EXPECT_EQ(kinds(map_raw({contour(c)})), std::multiset<ElementKind>{ElementKind::Prism});
  EXPECT_EQ(kinds(map_raw({ellipse(sample_polygon(rectangle(0, 0, 100, 60), 0.5))})),
            std::multiset<ElementKind>{ElementKind::Ellipsoid});
  EXPECT_EQ(kinds(map_raw({contour(ellipsoid(Vec2(0, 0))[0].points)})), std::multiset<ElementKind>{ElementKind::Prism});
  EXPECT_EQ(kinds(map_raw({contour(circle_points(Vec2(0, 0), 50, 400)), skeleton(circle_points(Vec2(0, 0), 30, 300))})),
            std::multiset<ElementKind>{ElementKind::OpenTube});
  // Ellipses contain nothing: a skeleton inside only an ellipse is an orphan.
  const MappingResult r =
      map_raw({ellipse(circle_points(Vec2(0, 0), 50, 400)), skeleton(line_points(Vec2(-20, 0), Vec2(20, 0), 50))});
  EXPECT_EQ(kinds(r), std::multiset<ElementKind>{ElementKind::Ellipsoid});
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].stroke, 1);
}

// The sketch of `extra` strokes appended to a prism and an open tube that must still map.
MappingResult with_bystanders(std::vector<SketchStroke> extra, int& first_extra) {
  std::vector<SketchStroke> s = open_tube(Vec2(300, 300));
  auto p = prism(Vec2(300, 0));
  s.insert(s.end(), p.begin(), p.end());
  first_extra = int(s.size());
  s.insert(s.end(), extra.begin(), extra.end());
  return map_raw(s);
}

void expect_bystanders(const MappingResult& r) {
  int tubes = 0, prisms = 0;
  for (const auto& e : r.elements) {
    if (e.outer == 0 && e.kind == ElementKind::OpenTube) ++tubes;
    if (e.outer == 2 && e.kind == ElementKind::Prism) ++prisms;
  }
  EXPECT_EQ(tubes, 1);
  EXPECT_EQ(prisms, 1);
}

// The bystanders mapped, and exactly one diagnostic: on `stroke`, with `text` in its message
// (any message when text is empty).
void expect_one_diagnostic(const MappingResult& r, int stroke, const std::string& text = {}) {
  expect_bystanders(r);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].stroke, stroke);
  EXPECT_NE(r.diagnostics[0].message.find(text), std::string::npos) << r.diagnostics[0].message;
}

TEST(SketchMapStrokes, SkeletonOutsideEveryContour) {
  int k = 0;
  const MappingResult r = with_bystanders({skeleton(line_points(Vec2(-200, -200), Vec2(-100, -150), 100))}, k);
  expect_one_diagnostic(r, k, "outside every contour");
}

TEST(SketchMapStrokes, TwoSkeletonsInOneContour) {
  int k = 0;
  const MappingResult r = with_bystanders({contour(sample_polygon(rectangle(-200, -100, -50, -20), 0.5)),
                                           skeleton(line_points(Vec2(-190, -40), Vec2(-60, -40), 100)),
                                           skeleton(line_points(Vec2(-190, -80), Vec2(-100, -80), 100))},
                                          k);
  expect_one_diagnostic(r, k + 2, "only one");  // the shorter one is ignored
  int tubes = 0;
  for (const auto& e : r.elements) tubes += (e.outer == k && e.kind == ElementKind::OpenTube && e.skeleton == k + 1);
  EXPECT_EQ(tubes, 1);
}

TEST(SketchMapStrokes, TwoHolesInOneContour) {
  int k = 0;
  const MappingResult r = with_bystanders({contour(sample_polygon(rectangle(-300, -100, -50, 0), 0.5)),
                                           contour(sample_polygon(rectangle(-280, -80, -200, -20), 0.5)),
                                           contour(sample_polygon(rectangle(-150, -80, -100, -20), 0.5))},
                                          k);
  expect_one_diagnostic(r, k + 2, "hole");  // the smaller hole is ignored
}

TEST(SketchMapStrokes, SelfIntersectingContour) {
  // A figure-eight (bow tie) drawn as one contour.
  int k = 0;
  const MappingResult r = with_bystanders(
      {contour(sample_polygon({Vec2(-200, -100), Vec2(-100, 0), Vec2(-100, -100), Vec2(-200, 0)}, 0.5))}, k);
  expect_one_diagnostic(r, k, "crosses itself");
}

TEST(SketchMapStrokes, ContourTooSmallToBuild) {
  // The sketch is ~ 500 across, s ~ 2.2: a 5 x 5 contour is under 5 s.
  int k = 0;
  const MappingResult r = with_bystanders({contour(sample_polygon(rectangle(-100, -100, -95, -95), 0.2)),
                                           ellipse(circle_points(Vec2(-150, -150), 2, 30))},
                                          k);
  expect_bystanders(r);
  ASSERT_EQ(r.diagnostics.size(), 2u);
  EXPECT_EQ(r.diagnostics[0].stroke, k);
  EXPECT_EQ(r.diagnostics[1].stroke, k + 1);
  EXPECT_NE(r.diagnostics[0].message.find("too small"), std::string::npos);
}

TEST(SketchMapStrokes, SkeletonInsideAHoleAndSkeletonNotAroundTheHole) {
  int k = 0;
  const MappingResult r = with_bystanders({contour(sample_polygon(rectangle(-300, -100, -50, 0), 0.5)),
                                           contour(sample_polygon(rectangle(-280, -80, -200, -20), 0.5)),
                                           skeleton(line_points(Vec2(-270, -50), Vec2(-210, -50), 50))},
                                          k);
  expect_one_diagnostic(r, k + 2);
  const MappingResult q = with_bystanders({contour(sample_polygon(rectangle(-300, -100, -50, 0), 0.5)),
                                           contour(sample_polygon(rectangle(-280, -80, -200, -20), 0.5)),
                                           skeleton(line_points(Vec2(-180, -50), Vec2(-60, -50), 50))},
                                          k);
  expect_one_diagnostic(q, k + 2);
  int complex = 0;
  for (const auto& e : q.elements) complex += e.outer == k && e.kind == ElementKind::ComplexPrism;
  EXPECT_EQ(complex, 1);
}

TEST(SketchMapStrokes, HandDrawnVariantsMapToTheSameKinds) {
  // Noise, a gap before the start, an overshoot past it and doubled-back ends on every stroke.
  auto hand = [](Polyline2 p, uint64_t seed, bool closed) {
    test::Noise rng;
    rng.state = seed;
    for (Vec2& q : p) q += 0.3 * Vec2(rng.next(), rng.next());
    if (closed) {
      if (seed % 2) {
        p.resize(p.size() * 96 / 100);  // gap
      } else {
        const std::size_t extra = p.size() / 20;  // overshoot along the start
        for (std::size_t i = 0; i < extra; ++i) p.push_back(p[i] + Vec2(0.2, 0.2));
      }
    } else {
      const std::size_t back = p.size() / 15;  // doubled-back end
      for (std::size_t i = 0; i < back; ++i) p.push_back(p[p.size() - 2 - 2 * i] + Vec2(0.1, 0.1));
    }
    return p;
  };
  std::vector<SketchStroke> all;
  for (auto part : {open_tube(Vec2(0, 0)), closed_tube(Vec2(200, 0)), ellipsoid(Vec2(400, 0)), prism(Vec2(0, 200)),
                    complex_prism(Vec2(200, 200))})
    all.insert(all.end(), part.begin(), part.end());
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    std::vector<SketchStroke> drawn;
    for (std::size_t i = 0; i < all.size(); ++i)
      drawn.push_back({all[i].kind, hand(all[i].points, seed * 31 + i, all[i].kind != StrokeKind::Skeleton)});
    const MappingResult r = map_raw(drawn);
    EXPECT_EQ(kinds(r),
              (std::multiset<ElementKind>{ElementKind::OpenTube, ElementKind::ClosedTube, ElementKind::Ellipsoid,
                                          ElementKind::Prism, ElementKind::ComplexPrism}))
        << "seed " << seed;
    for (const auto& d : r.diagnostics) ADD_FAILURE() << "stroke " << d.stroke << ": " << d.message;
  }
}

TEST(SketchMapStrokes, BadOptions) {
  MappingOptions o;
  EXPECT_THROW(map_strokes({}, o), InvalidInputError);  // unit 0
  o.unit = 1;
  o.containment = 1.5;
  EXPECT_THROW(map_strokes({}, o), InvalidInputError);
}

}  // namespace
}  // namespace skelform::sketch
