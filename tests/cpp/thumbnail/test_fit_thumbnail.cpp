// Stage 8 (§3.2.3.3, §3.3): d-cylinder fit from the shape descriptor.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "skelform/io/descriptor_io.h"
#include "skelform/core/errors.h"
#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/thumbnail/measure_parts.h"
#include "thumbnail_test_util.h"

using namespace skelform;
using namespace skelform::test;

namespace {

ShapeDescriptor measure(const TestMesh& m) { return measure_parts(m.view(), m.labels, 1.0); }

P3 ring_world(const ThumbnailPart& p, const Ring& r) {
  const auto w = p.frame.to_world(r.x, r.cy, r.cz);
  return {w[0], w[1], w[2]};
}

FitResult fit(const ShapeDescriptor& s, int budget, double tolerance = 0.0) {
  ThumbnailFitOptions o;
  o.budget = budget;
  o.tolerance = tolerance;
  return fit_thumbnail(s, o);
}

}  // namespace

TEST(FitThumbnail, StraightCylinderBudgetOne) {
  TestMesh m;
  const P3 a{-4, 1, 2}, dir = unit3({0.3, -1, 0.8});
  const P3 b = add3(a, mul3(dir, 50));
  add_frustum(m, a, b, 8, 8, 0);
  const FitResult r = fit(measure(m), 1);
  ASSERT_EQ(r.thumbnail.parts.size(), 1u);
  const ThumbnailPart& p = r.thumbnail.parts[0];
  ASSERT_EQ(p.rings.size(), 2u);
  EXPECT_EQ(r.thumbnail.num_dcylinders(), 1);
  for (const Ring& ring : p.rings) {
    EXPECT_NEAR(ring.ry, 8.0, 0.05 * 8.0);
    EXPECT_NEAR(ring.rz, 8.0, 0.05 * 8.0);
  }
  // The rings sit at the two ends of the cylinder (world), in either order.
  const P3 w0 = ring_world(p, p.rings[0]), w1 = ring_world(p, p.rings[1]);
  const double d00 = norm3(sub3(w0, a)) + norm3(sub3(w1, b)), d01 = norm3(sub3(w0, b)) + norm3(sub3(w1, a));
  EXPECT_LT(std::min(d00, d01), 1.0);
}

TEST(FitThumbnail, ConeRadiiFallLinearly) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 10, 2, 0);
  const ShapeDescriptor s = measure(m);
  // Budget 1: the end radii of the cone.
  {
    // Keep the FitResult alive: a reference into the temporary was a heap-use-after-free
    // under ASan (scripts/sanitize.sh).
    const FitResult r1 = fit(s, 1);
    const ThumbnailPart& p = r1.thumbnail.parts[0];
    EXPECT_NEAR(p.rings.front().ry, 10.0, 0.5);
    EXPECT_NEAR(p.rings.back().ry, 2.0, 0.2);
  }
  // Budget 5: every ring on the line r(x) = 10 - 8 (x - x_min) / 40.
  const ThumbnailPart p = fit(s, 5).thumbnail.parts[0];
  ASSERT_EQ(p.rings.size(), 6u);
  for (const Ring& ring : p.rings) {
    const double t = (ring.x - p.rings.front().x) / (p.rings.back().x - p.rings.front().x);
    const double truth = 10.0 - 8.0 * t;
    EXPECT_NEAR(ring.ry, truth, 0.05 * truth + 0.1) << "x=" << ring.x;
    EXPECT_NEAR(ring.rz, truth, 0.05 * truth + 0.1) << "x=" << ring.x;
  }
}

TEST(FitThumbnail, BentLimbSplitsNearTheBend) {
  const P3 hip{0, 0, 0}, knee{30, 0, 0}, foot{30 + 30 * std::cos(1.0), 30 * std::sin(1.0), 0};
  const TestMesh m = bent_limb(hip, knee, foot, 3);
  const FitResult r = fit(measure(m), 2);
  const ThumbnailPart& p = r.thumbnail.parts[0];
  ASSERT_EQ(p.rings.size(), 3u);
  const P3 split = ring_world(p, p.rings[1]);
  EXPECT_LT(norm3(sub3(split, knee)), 4.0) << "split at " << split[0] << "," << split[1] << "," << split[2];
  // The two d-cylinders follow the two segments: the end rings near hip and foot.
  const P3 e0 = ring_world(p, p.rings[0]), e1 = ring_world(p, p.rings[2]);
  EXPECT_LT(std::min(norm3(sub3(e0, hip)) + norm3(sub3(e1, foot)), norm3(sub3(e0, foot)) + norm3(sub3(e1, hip))), 8.0);
  // The error fell with the split.
  EXPECT_LT(r.total_error, fit(measure(m), 1).total_error);
}

TEST(FitThumbnail, BudgetMetNeverExceededEveryPartKept) {
  const ShapeDescriptor s = measure(stick_figure());
  ASSERT_EQ(s.parts.size(), 6u);
  for (int budget = 6; budget <= 60; budget += 3) {
    const FitResult r = fit(s, budget);
    EXPECT_EQ(r.thumbnail.num_dcylinders(), budget);
    EXPECT_EQ(r.thumbnail.parts.size(), 6u);
    EXPECT_TRUE(r.thumbnail.dropped_parts.empty());
    for (const auto& p : r.thumbnail.parts) EXPECT_GE(p.rings.size(), 2u);
  }
  // Coarse to fine: far less error at 60 than at 6 (single splits may raise the mean a little).
  EXPECT_LT(fit(s, 60).total_error, 0.5 * fit(s, 6).total_error);
  // Splits are chosen globally: at 12 the bent legs (4, 5) get them, the straight arms (2, 3)
  // keep one d-cylinder.
  const FitResult r = fit(s, 12);
  EXPECT_GE(r.thumbnail.parts[4].rings.size(), 3u);
  EXPECT_GE(r.thumbnail.parts[5].rings.size(), 3u);
  EXPECT_EQ(r.thumbnail.parts[2].rings.size(), 2u);
  EXPECT_EQ(r.thumbnail.parts[3].rings.size(), 2u);
}

TEST(FitThumbnail, BudgetBelowPartCountDropsSmallestParts) {
  const ShapeDescriptor s = measure(stick_figure());
  const FitResult r = fit(s, 3);
  EXPECT_EQ(r.thumbnail.num_dcylinders(), 3);
  ASSERT_EQ(r.thumbnail.parts.size(), 3u);
  // By area the arms go first; nothing covers them (the torso is a body over 3x their area;
  // one d-cylinder with the other arm or a leg would run across the torso and cover neither),
  // so they are dropped. Then a leg, which continues the torso downwards: one d-cylinder
  // through both covers both, so the leg shares it instead of vanishing; the head keeps its own
  // (docs/thumbnails.md, "What a budget keeps"; no parents are set here).
  ASSERT_EQ(r.thumbnail.parts.size(), 3u);
  EXPECT_EQ(r.thumbnail.parts[0].id, 0);
  EXPECT_EQ(r.thumbnail.parts[1].id, 1);
  EXPECT_EQ(r.thumbnail.parts[2].id, 5);
  EXPECT_EQ(r.merged_parts, (std::vector<std::array<int, 2>>{{4, 0}}));
  EXPECT_EQ(r.thumbnail.dropped_parts, (std::vector<int>{2, 3}));
  const FitResult one = fit(s, 1);
  ASSERT_EQ(one.thumbnail.parts.size(), 1u);
  EXPECT_EQ(one.thumbnail.parts[0].id, 0);
}

// A limb cut at a turning point (two parts) plus its measurement as one limb: below the part
// count the limb is fitted whole instead of losing a piece; at or above it, piece by piece.
TEST(FitThumbnail, BudgetBelowPartCountFitsLimbsWhole) {
  TestMesh pieces;
  add_frustum(pieces, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);     // body
  add_frustum(pieces, {40, 0, 0}, {60, 0, 0}, 3, 3, 1);    // limb, upper piece
  add_frustum(pieces, {60, 0, 0}, {60, 25, 0}, 3, 3, 2);   // limb, lower piece (bent 90 degrees)
  ShapeDescriptor s = measure(pieces);
  TestMesh whole = pieces;
  for (auto& l : whole.labels) l = l == 2 ? 1 : l;
  const ShapeDescriptor merged = measure_parts(whole.view(), whole.labels, 1.0);
  PartShape limb = merged.parts[1];
  limb.members = {1, 2};
  s.limbs.push_back(limb);
  quantize_shape(s);
  const FitResult two = fit(s, 2);
  EXPECT_TRUE(two.thumbnail.dropped_parts.empty());
  ASSERT_EQ(two.thumbnail.parts.size(), 2u);
  EXPECT_EQ(two.thumbnail.parts[1].id, 1);
  // The limb's d-cylinder reaches from the elbow region to the hand (world x ~ 40..60, y up to 25).
  double max_y = -1e9;
  for (const Ring& r : two.thumbnail.parts[1].rings) max_y = std::max(max_y, ring_world(two.thumbnail.parts[1], r)[1]);
  EXPECT_GT(max_y, 8.0);
  // Without the limb a piece of it is lost: the smaller one (the upper, 20 long).
  ShapeDescriptor no_limbs = s;
  no_limbs.limbs.clear();
  EXPECT_EQ(fit(no_limbs, 2).thumbnail.dropped_parts, (std::vector<int>{1}));
  // Budget 1: the limb (no parent set here, under 3x smaller than the body) shares the body's
  // one d-cylinder, which covers both: nothing is dropped.
  const FitResult one = fit(s, 1);
  EXPECT_TRUE(one.thumbnail.dropped_parts.empty());
  EXPECT_EQ(one.merged_parts, (std::vector<std::array<int, 2>>{{1, 0}, {2, 0}}));
  // A limb far fatter than its pieces (slab + leg measured whole) is not used: a piece is dropped.
  ShapeDescriptor fat = s;
  for (auto& sl : fat.limbs[0].slices) {
    sl.rw *= 2;
    sl.rh *= 2;
  }
  EXPECT_EQ(fit(fat, 2).thumbnail.dropped_parts, (std::vector<int>{1}));
  // Budget >= parts: the pieces, each with its own frame.
  const FitResult three = fit(s, 3);
  ASSERT_EQ(three.thumbnail.parts.size(), 3u);
  EXPECT_TRUE(three.thumbnail.dropped_parts.empty());
  // The limb survives a shape.json round trip.
  const ShapeDescriptor back = read_shape_json(write_shape_json(s));
  ASSERT_EQ(back.limbs.size(), 1u);
  EXPECT_EQ(back.limbs[0].members, (std::vector<int>{1, 2}));
  EXPECT_EQ(write_shape_json(back), write_shape_json(s));
  EXPECT_EQ(write_thumbnail_json(fit(back, 2).thumbnail), write_thumbnail_json(two.thumbnail));
}

// Below the part count (after limbs) a part whose parent is a limb is merged into it, measured
// anew from both parts' slices; a part hanging from a body is dropped, never merged into it.
TEST(FitThumbnail, BudgetBelowPartCountMergesIntoParentLimbs) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);     // body
  add_frustum(m, {40, 0, 0}, {70, 0, 0}, 4, 3, 1);    // limb (parent: body)
  add_frustum(m, {70, 0, 0}, {80, 4, 0}, 2, 1.5, 2);  // finger (parent: limb)
  add_frustum(m, {0, 0, 0}, {0, 0, 20}, 3, 3, 3);     // tail (parent: body)
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 4u);
  s.parts[1].parent = 0;
  s.parts[2].parent = 1;
  s.parts[3].parent = 0;
  const FitResult three = fit(s, 3);
  EXPECT_TRUE(three.thumbnail.dropped_parts.empty());
  EXPECT_EQ(three.merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));
  ASSERT_EQ(three.thumbnail.parts.size(), 3u);
  // The merged limb reaches from the body to the fingertip (world x 40..80).
  const ThumbnailPart& limb = three.thumbnail.parts[1];
  ASSERT_EQ(limb.id, 1);
  double lo = 1e9, hi = -1e9;
  for (const Ring& r : limb.rings) {
    lo = std::min(lo, ring_world(limb, r)[0]);
    hi = std::max(hi, ring_world(limb, r)[0]);
  }
  EXPECT_LT(lo, 43.0);
  // Past the limb's end (70) well into the finger; its flat end ring is pulled in where it was
  // wider than the finger's tip (docs/thumbnails.md, "Proxies inside their source").
  EXPECT_GT(hi, 75.0);
  // Budget 2: nothing else has a limb for a parent; the smaller of limb+finger and tail, the
  // tail, cannot join the body, and one d-cylinder with its sibling (the limb, at the body's
  // other end and at right angles to it) would run from the tail's root to the fingertip and
  // cover little of the tail: it is dropped.
  const FitResult two = fit(s, 2);
  EXPECT_EQ(two.thumbnail.parts.size(), 2u);
  EXPECT_EQ(two.thumbnail.dropped_parts, (std::vector<int>{3}));
  EXPECT_EQ(two.merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));
  // Re-fit from shape.json (parents are stored) gives the same thumbnail.
  const ShapeDescriptor back = read_shape_json(write_shape_json(s));
  EXPECT_EQ(back.parts[2].parent, 1);
  EXPECT_EQ(write_thumbnail_json(fit(back, 3).thumbnail), write_thumbnail_json(three.thumbnail));
  // Without parents: the smallest parts are dropped as before.
  ThumbnailFitOptions o;
  o.budget = 3;
  o.merge_into_parents = false;
  EXPECT_EQ(fit_thumbnail(s, o).thumbnail.dropped_parts, (std::vector<int>{2}));
}

// Split selection follows the measured slices (Fig. 3.6): on a sphere the first splits go to the
// bulk, not to the tips one slice at a time (which least-squares end rings would invite).
TEST(FitThumbnail, SplitsOfARoundPartSpreadOverIt) {
  const ShapeDescriptor s = measure(ellipsoid(20, 20, 20));
  const ThumbnailPart p = fit(s, 3).thumbnail.parts[0];
  ASSERT_EQ(p.rings.size(), 4u);
  const double lo = p.rings.front().x, hi = p.rings.back().x;
  for (std::size_t k = 1; k + 1 < p.rings.size(); ++k) {
    const double t = (p.rings[k].x - lo) / (hi - lo);
    EXPECT_GT(t, 0.15) << k;
    EXPECT_LT(t, 0.85) << k;
  }
}

TEST(FitThumbnail, ToleranceStopsEarlyOnPerfectShapes) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 40, 0}, 5, 5, 0);
  const ShapeDescriptor s = measure(m);
  EXPECT_EQ(fit(s, 10, 0.05).thumbnail.num_dcylinders(), 1);
  EXPECT_EQ(fit(s, 10, 0.0).thumbnail.num_dcylinders(), 10);
}

TEST(FitThumbnail, WeightsValidatedAndNormalised) {
  const ShapeDescriptor s = measure(stick_figure());
  ThumbnailFitOptions o;
  o.budget = 12;
  o.tolerance = 0;
  const std::string base = write_thumbnail_json(fit_thumbnail(s, o).thumbnail);
  o.weights = {2, 2, 2};
  EXPECT_EQ(write_thumbnail_json(fit_thumbnail(s, o).thumbnail), base);
  o.weights = {0, 0, 1};  // volume only: a different choice of splits
  EXPECT_NE(write_thumbnail_json(fit_thumbnail(s, o).thumbnail), base);
  for (std::array<double, 3> bad : {std::array<double, 3>{-1, 1, 1}, {0, 0, 0}, {std::nan(""), 1, 1}}) {
    o.weights = bad;
    EXPECT_THROW(fit_thumbnail(s, o), InvalidInputError);
  }
  o.weights = {1, 1, 1};
  o.budget = 0;
  EXPECT_THROW(fit_thumbnail(s, o), InvalidInputError);
  o.budget = -3;
  EXPECT_THROW(fit_thumbnail(s, o), InvalidInputError);
  EXPECT_THROW(fit_thumbnail(ShapeDescriptor{}, ThumbnailFitOptions{}), InvalidInputError);
}

TEST(FitThumbnail, RefitFromShapeJsonEqualsInMemoryFit) {
  const ShapeDescriptor s = measure(stick_figure());
  const ShapeDescriptor back = read_shape_json(write_shape_json(s));
  for (int budget : {4, 7, 20, 50}) {
    ThumbnailFitOptions o;
    o.budget = budget;
    o.weights = {0.5, 0.3, 0.2};
    const FitResult a = fit_thumbnail(s, o), b = fit_thumbnail(back, o);
    EXPECT_EQ(write_thumbnail_json(a.thumbnail), write_thumbnail_json(b.thumbnail));
    EXPECT_EQ(a.total_error, b.total_error);
  }
}

TEST(FitThumbnail, EllipseInversion) {
  // Circle: RW = 2r/pi exactly.
  const auto c = ellipse_radii_from_measurements(2 * 5 / M_PI, 2 * 5 / M_PI);
  EXPECT_NEAR(c[0], 5, 1e-6);
  EXPECT_NEAR(c[1], 5, 1e-6);
  const auto z = ellipse_radii_from_measurements(0, 1);
  EXPECT_EQ(z[0], 0);
}

TEST(FitThumbnail, LeastSquaresRingsKeepTheBulkOfTaperingParts) {
  // An ellipsoid 20 x 8 x 8: its end slices are tips. Measured radii (§3.2.3.3 literally) give a
  // spindle between the tips at budget 1; least-squares rings give a d-cylinder of about the
  // ellipsoid's volume.
  const TestMesh m = ellipsoid(20, 8, 8);
  const ShapeDescriptor s = measure(m);
  ThumbnailFitOptions o;
  o.budget = 1;
  const double truth = 4.0 / 3.0 * M_PI * 20 * 8 * 8;
  auto volume = [&](RingRadii mode) {
    o.ring_radii = mode;
    const Thumbnail t = fit_thumbnail(s, o).thumbnail;
    DCylinderMeshOptions mo;
    mo.n_seg = 72;
    return signed_volume(thumbnail_mesh(t, mo));
  };
  const double lsq = volume(RingRadii::LeastSquares), measured = volume(RingRadii::Measured);
  EXPECT_LT(measured, 0.3 * truth);
  EXPECT_NEAR(lsq, truth, 0.2 * truth);
  // More d-cylinders approach the ellipsoid in both modes.
  o.budget = 12;
  for (RingRadii mode : {RingRadii::LeastSquares, RingRadii::Measured}) {
    o.ring_radii = mode;
    DCylinderMeshOptions mo;
    mo.n_seg = 72;
    EXPECT_NEAR(signed_volume(thumbnail_mesh(fit_thumbnail(s, o).thumbnail, mo)), truth, 0.08 * truth);
  }
}

TEST(FitThumbnail, RoundedFreeEndsGetDomesToTheirTips) {
  // An ellipsoid 20 x 8 x 8 alone: both ends are free and round (docs/thumbnails.md, "Rounded
  // free ends"). At any budget each end ring sits at a shoulder inside the part with a dome on
  // it that reaches the part's extent, instead of the flat disc a d-cylinder ends in.
  const ShapeDescriptor s = measure(ellipsoid(20, 8, 8));
  const PartShape& part = s.parts.at(0);
  for (int budget : {1, 2, 6}) {
    const ThumbnailPart p = fit(s, budget).thumbnail.parts.at(0);
    double widest = 0;
    for (const Ring& r : p.rings) widest = std::max({widest, r.ry, r.rz});
    EXPECT_NEAR(widest, 8.0, 0.8) << budget;
    // Splits may go into a dome (its slice becomes the end ring, the dome shrinks): at 6 they do.
    const double deep = budget <= 2 ? 2.0 : 0.5;
    EXPECT_GT(p.caps[0], deep) << budget;
    EXPECT_GT(p.caps[1], deep) << budget;
    EXPECT_GT(p.rings.front().x, part.x_min + deep) << "the end ring is inside, not at the tip";
    EXPECT_NEAR(p.rings.front().x - p.caps[0], part.x_min, 2e-3) << budget;
    EXPECT_NEAR(p.rings.back().x + p.caps[1], part.x_max, 2e-3) << budget;
    // The shoulder ring is wide (a dome on a tip-sized ring would be a spike).
    if (budget <= 2) EXPECT_GE(std::max(p.rings.front().ry, p.rings.front().rz), 0.5 * widest) << budget;
  }
  // ring_radii = Measured stays the dissertation's fit: flat end rings at the end slices.
  ThumbnailFitOptions o;
  o.budget = 6;
  o.ring_radii = RingRadii::Measured;
  const ThumbnailPart m = fit_thumbnail(s, o).thumbnail.parts.at(0);
  EXPECT_EQ(m.caps, (std::array<double, 2>{0.0, 0.0}));
  const auto tip = ellipse_radii_from_measurements(part.slices.back().rw, part.slices.back().rh);
  EXPECT_NEAR(m.rings.back().ry, tip[0], 0.01);  // thumbnail numbers are rounded (quantize_thumbnail)
  EXPECT_NEAR(m.rings.back().rz, tip[1], 0.01);
}

// What a budget keeps (docs/thumbnails.md): the least visible part — by surface area, not by
// volume — goes first; an ear merges into its head before the head could go.
TEST(FitThumbnail, BudgetLeavesOutTheSmallestAreaFirst) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);      // body
  add_frustum(m, {40, 0, 0}, {140, 0, 0}, 0.8, 0.8, 1);  // long thin tail: area ~507, volume ~201
  add_frustum(m, {0, 0, 0}, {0, 0, -5}, 4, 4, 2);         // short fat stump: area ~226, volume ~251
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 3u);
  s.parts[1].parent = 0;
  s.parts[2].parent = 0;
  ASSERT_GT(s.parts[1].area, 2.0 * s.parts[2].area);
  // By volume the tail would have gone first (the rule before). The stump goes: it cannot
  // join the body, and a d-cylinder shared with the tail (100 long, at right angles to it)
  // would not cover it.
  const FitResult two = fit(s, 2);
  EXPECT_EQ(two.thumbnail.dropped_parts, (std::vector<int>{2}));
  EXPECT_TRUE(two.merged_parts.empty());
  ASSERT_EQ(two.thumbnail.parts.size(), 2u);
  EXPECT_EQ(two.thumbnail.parts[1].id, 1);
  // Without merges it is dropped.
  ThumbnailFitOptions no_merge;
  no_merge.budget = 2;
  no_merge.merge_into_parents = false;
  EXPECT_EQ(fit_thumbnail(s, no_merge).thumbnail.dropped_parts, (std::vector<int>{2}));
  // Whatever the budget, nothing left out is larger than a part that stays.
  for (int budget = 1; budget <= 3; ++budget) {
    const FitResult r = fit(s, budget);
    double smallest_kept = 1e300;
    for (const auto& p : r.thumbnail.parts)
      for (const auto& q : s.parts)
        if (q.id == p.id) smallest_kept = std::min(smallest_kept, q.area);
    for (int d : r.thumbnail.dropped_parts)
      for (const auto& q : s.parts)
        if (q.id == d) EXPECT_LE(q.area, smallest_kept) << "budget " << budget << ", dropped " << d;
  }
}

TEST(FitThumbnail, BudgetMergesAnEarIntoItsHeadBeforeTheHeadGoes) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);      // body
  add_frustum(m, {40, 0, 0}, {56, 0, 0}, 5, 5, 1);     // head (parent: body)
  add_frustum(m, {50, 0, 5}, {50, 0, 12}, 1.5, 1, 2);  // ear (parent: head)
  add_frustum(m, {0, 0, 0}, {0, 0, -30}, 2, 2, 3);     // leg (parent: body)
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 4u);
  s.parts[1].parent = 0;
  s.parts[2].parent = 1;
  s.parts[3].parent = 0;
  const FitResult three = fit(s, 3);
  EXPECT_TRUE(three.thumbnail.dropped_parts.empty());
  EXPECT_EQ(three.merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));
  // Two: the head (with its ear) outranks the leg, which goes: one d-cylinder with the head
  // would run across the body and cover neither, and the head is not folded into the leg's
  // instead (a share must cover both).
  const FitResult two = fit(s, 2);
  EXPECT_EQ(two.thumbnail.dropped_parts, (std::vector<int>{3}));
  EXPECT_EQ(two.merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));
  ASSERT_EQ(two.thumbnail.parts.size(), 2u);
  EXPECT_EQ(two.thumbnail.parts[1].id, 1);
}

// No twisted sheets (docs/thumbnails.md): consecutive rings of one part never have long axes
// crossing by more than kMaxRingTwist.
TEST(RingTwist, MeasureAndBound) {
  const Ring flat_y{0, 0, 0, 6, 1}, flat_z{1, 0, 0, 1, 6}, thinner_y{2, 0, 0, 3, 1}, round{3, 0, 0, 2, 2};
  EXPECT_NEAR(ring_twist(flat_y, flat_z), std::log(6.0), 1e-12);
  EXPECT_EQ(ring_twist(flat_y, thinner_y), 0.0);  // tapering the same way is no twist
  EXPECT_EQ(ring_twist(flat_y, round), 0.0);
  std::vector<Ring> rings{flat_y, flat_z, thinner_y};
  bound_ring_twist(rings);
  for (std::size_t k = 0; k + 1 < rings.size(); ++k)
    EXPECT_LE(ring_twist(rings[k], rings[k + 1]), kMaxRingTwist + 1e-12);
  // Only the rounder ring of a pair changes, keeping its area; no semi-axis grows past the
  // ring's old longer one.
  const std::vector<Ring> before{flat_y, flat_z, thinner_y};
  for (std::size_t k = 0; k < rings.size(); ++k) {
    EXPECT_NEAR(rings[k].ry * rings[k].rz, before[k].ry * before[k].rz, 1e-12);
    EXPECT_LE(std::max(rings[k].ry, rings[k].rz), std::max(before[k].ry, before[k].rz));
  }
  std::vector<Ring> taper{flat_y, thinner_y, round};
  bound_ring_twist(taper);
  EXPECT_EQ(taper[0].ry, 6.0);
  EXPECT_EQ(taper[1].ry, 3.0);
}

TEST(RingTwist, BoundPerPair) {
  const Ring y2{0, 0, 0, 4, 2}, z3{1, 0, 0, 1, 3}, y4{2, 0, 0, 4, 1};
  std::vector<Ring> rings{y2, z3, y4};
  bound_ring_twist(rings, std::vector<double>{0.0});  // pair 0 may not cross; pair 1: kMaxRingTwist
  EXPECT_EQ(ring_twist(rings[0], rings[1]), 0.0);
  EXPECT_DOUBLE_EQ(rings[0].ry, std::sqrt(8.0));  // the rounder ring of the pair made round, at its area
  EXPECT_DOUBLE_EQ(rings[0].rz, std::sqrt(8.0));
  EXPECT_NEAR(ring_twist(rings[1], rings[2]), kMaxRingTwist, 1e-12);
  EXPECT_DOUBLE_EQ(rings[1].rz, std::sqrt(3.0 * 1.5));  // 1.5 : 1 along Z at area 3
  EXPECT_DOUBLE_EQ(rings[1].ry, std::sqrt(3.0 / 1.5));
  EXPECT_EQ(rings[2].ry, 4.0);
}

TEST(RingTwist, FittedPartWhoseSectionTurnsIsNoSheet) {
  // One part: a tube flat along Y for its first half and flat along Z for its second.
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 1, 1, 0, 64, 40);
  for (std::size_t v = 0; v < m.vertices.size(); v += 3) {
    if (m.vertices[v] < 19.9)
      m.vertices[v + 1] *= 6;
    else
      m.vertices[v + 2] *= 6;
  }
  const ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 1u);
  for (int budget : {1, 2, 3, 5, 8}) {
    const FitResult r = fit(s, budget);
    ASSERT_EQ(r.thumbnail.parts.size(), 1u);
    const auto& rings = r.thumbnail.parts[0].rings;
    for (std::size_t k = 0; k + 1 < rings.size(); ++k)
      EXPECT_LE(ring_twist(rings[k], rings[k + 1]), kMaxRingTwist + 1e-3) << "budget " << budget << ", ring " << k;
  }
}

// Rings whose slices do not cross do not cross either (docs/thumbnails.md, "No twisted
// sheets"): a round leg with a knee (Y bulges to 2 : 1 at x = 25) that flattens into a foot
// (Z falls to 1 : 3 from x = 40). Its true sections are never longer along Z than along Y, yet
// the two semi-axes fitted apart gave rings 1.42 : 1 along Z next to 1.8 : 1 along Y at 3
// d-cylinders (a twist of 0.35 under the old bound ln 1.5 alone: a folded fin).
TEST(RingTwist, RingsDoNotCrossWhereTheirSlicesDoNot) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {50, 0, 0}, 3, 3, 0, 64, 100);
  auto lerp = [](double x, double x0, double x1, double v0, double v1) {
    return v0 + (v1 - v0) * std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
  };
  for (std::size_t v = 0; v < m.vertices.size(); v += 3) {
    const double x = m.vertices[v];
    const double ry = x < 25 ? lerp(x, 15, 25, 3, 6) : lerp(x, 25, 35, 6, 3);
    const double rz = lerp(x, 40, 45, 3, 1);
    m.vertices[v + 1] *= ry / 3;
    m.vertices[v + 2] *= rz / 3;
  }
  const ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 1u);
  double worst = 0.0;
  for (int budget : {2, 3, 4, 5, 6}) {
    const FitResult r = fit(s, budget);
    ASSERT_EQ(r.thumbnail.parts.size(), 1u);
    const auto& rings = r.thumbnail.parts[0].rings;
    for (std::size_t k = 0; k + 1 < rings.size(); ++k) {
      const double t = ring_twist(rings[k], rings[k + 1]);
      worst = std::max(worst, t);
      // The measured slices of a round section differ from round by a few hundredths.
      EXPECT_LE(t, 0.03) << "budget " << budget << ", rings " << k << " and " << k + 1;
    }
  }
  EXPECT_LE(worst, 0.03);
}

// A part's end ring at the joint with its parent stays inside the parent's d-cylinders: a leg
// measured up through a thin top (its slices reach z = 5, the top's upper face is at z = 2) had
// its top ring stand out above the top, the sample table's leg tops through its corners.
TEST(FitThumbnail, JointEndRingStaysInsideTheParent) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 0, 2}, 20, 20, 0);      // thin round top (body), z in [0, 2]
  add_frustum(m, {15, 0, 5}, {15, 0, -30}, 2.5, 2.5, 1);  // leg near its rim, poking 3 above it
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 2u);
  s.parts[1].parent = 0;
  for (int budget : {2, 4}) {
    const FitResult r = fit(s, budget);
    ASSERT_EQ(r.thumbnail.parts.size(), 2u);
    const ThumbnailPart& leg = r.thumbnail.parts[1];
    ASSERT_EQ(leg.id, 1);
    // The ring nearer the top: its centre and every point on it at most a voxel above the top.
    const Ring& a = leg.rings.front();
    const Ring& b = leg.rings.back();
    const Ring& top = ring_world(leg, a)[2] > ring_world(leg, b)[2] ? a : b;
    double highest = -1e300, farthest = 0.0;
    for (int k = 0; k < 32; ++k) {
      const double t = 2.0 * M_PI * k / 32;
      const auto w = leg.frame.to_world(top.x, top.cy + top.ry * std::cos(t), top.cz + top.rz * std::sin(t));
      highest = std::max(highest, w[2]);
      farthest = std::max(farthest, std::hypot(w[0], w[1]));
    }
    EXPECT_LE(highest, 2.0 + 1.0 + 1e-3) << "budget " << budget;
    EXPECT_GE(highest, 0.0) << "budget " << budget;  // still in the top: no gap below it
    EXPECT_LE(farthest, 20.0 + 1.0) << "budget " << budget;
    // The free end (the foot) is where it was: at the leg's bottom.
    const Ring& foot = &top == &a ? b : a;
    EXPECT_NEAR(ring_world(leg, foot)[2], -30.0, 1.5) << "budget " << budget;
  }
}

TEST(FitThumbnail, FlatEndRingPulledInsideTheSource) {
  // A post of radius 8 and height 30 with a stub of radius 2 on top (3 high, the same part): a
  // step, no dome, and no other part at that end. One d-cylinder's least-squares end ring there
  // is far wider than the stub; it is shrunk and/or moved in along the d-cylinder until it lies
  // within 1.5x the top slice's ellipse and a voxel (docs/thumbnails.md, "Proxies inside their
  // source"). With the rule off it stands out.
  TestMesh m;
  std::vector<std::array<double, 2>> profile;
  for (int k = 0; k <= 30; ++k) profile.push_back({double(k), 8.0});
  for (int k = 0; k <= 6; ++k) profile.push_back({30.0 + 0.5 * k, 2.0});
  add_lathe(m, profile, 0);
  const ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 1u);
  // Widest point of the top ring from the axis, and its height.
  auto top_ring = [&](const ThumbnailPart& p) {
    const Ring& a = p.rings.front();
    const Ring& b = p.rings.back();
    const Ring& top = ring_world(p, a)[2] > ring_world(p, b)[2] ? a : b;
    double widest = 0.0;
    for (int k = 0; k < 32; ++k) {
      const double t = 2.0 * M_PI * k / 32;
      const auto w = p.frame.to_world(top.x, top.cy + top.ry * std::cos(t), top.cz + top.rz * std::sin(t));
      widest = std::max(widest, std::hypot(w[0], w[1]));
    }
    return std::array<double, 2>{widest, ring_world(p, top)[2]};
  };
  ThumbnailFitOptions o;
  o.budget = 1;
  o.tolerance = 0.0;
  o.pull_flat_ends = false;
  const ThumbnailPart off = fit_thumbnail(s, o).thumbnail.parts.at(0);
  ASSERT_EQ(off.caps, (std::array<double, 2>{0.0, 0.0})) << "a step is no dome";
  const auto [off_r, off_z] = top_ring(off);
  o.pull_flat_ends = true;
  const ThumbnailPart on = fit_thumbnail(s, o).thumbnail.parts.at(0);
  const auto [on_r, on_z] = top_ring(on);
  // The source's radius at height z; the end slice's mid-plane is half a voxel below the top,
  // where its samples reach: compared one voxel in.
  auto allowed = [](double z) { return 1.5 * ((z - 1.0) <= 30.0 ? 8.0 : 2.0) + 1.0; };
  EXPECT_GT(off_r, allowed(off_z)) << "without the rule the flat top stands out";
  EXPECT_LE(on_r, allowed(on_z) + 1e-6) << "inside the slack around the source";
  EXPECT_LE(on_z, off_z + 1e-9) << "shrunk in place or moved in, never out";
  EXPECT_GT(on_z, off_z - 0.25 * 33.0 - 1e-6) << "by at most a quarter of the d-cylinder";
  // The bottom (flat in the source, at the ring's full radius) keeps its place and size.
  EXPECT_NEAR(on.rings.front().ry, off.rings.front().ry, 1e-9);
  EXPECT_NEAR(on.rings.front().x, off.rings.front().x, 1e-9);
}

namespace {

// Closed axis-aligned box [lo, hi] (12 triangles, outward), label `label`.
void add_box(TestMesh& m, P3 lo, P3 hi, int label) {
  const int32_t base = int32_t(m.vertices.size() / 3);
  for (int k = 0; k < 8; ++k) {
    m.vertices.push_back(k & 1 ? hi[0] : lo[0]);
    m.vertices.push_back(k & 2 ? hi[1] : lo[1]);
    m.vertices.push_back(k & 4 ? hi[2] : lo[2]);
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads)
    for (const auto& t : {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
      for (int v : t) m.triangles.push_back(base + v);
      m.labels.push_back(label);
    }
}

// The fit at `budget` (tolerance 0) with a rule's option off and on; both keep `parts` parts.
std::array<FitResult, 2> fit_rule_off_on(const ShapeDescriptor& s, int budget, bool ThumbnailFitOptions::*rule,
                                         std::size_t parts) {
  ThumbnailFitOptions o;
  o.budget = budget;
  o.tolerance = 0.0;
  std::array<FitResult, 2> out;
  for (int on = 0; on < 2; ++on) {
    o.*rule = on == 1;
    out[std::size_t(on)] = fit_thumbnail(s, o);
    EXPECT_EQ(out[std::size_t(on)].thumbnail.parts.size(), parts);
  }
  return out;
}

// Largest semi-axis over a part's rings.
double widest_ring(const ThumbnailPart& p) {
  double w = 0.0;
  for (const Ring& r : p.rings) w = std::max({w, r.ry, r.rz});
  return w;
}

}  // namespace

// A leg whose top holds a piece of the plate it joins (the sample table's front legs took the
// top's corners): its slices inside the plate flare to twice its radius, and the fit spent its
// d-cylinders on that flare, whose rings stood out of the plate's rounded edge. Those slices
// continue the leg's first slice below the plate (docs/thumbnails.md, "Proxies inside their
// source"); with the rule off the leg keeps a flared ring.
TEST(FitThumbnail, JointEndSlicesInsideAPlateContinueThePart) {
  TestMesh m;
  add_box(m, {-20, -15, 0}, {20, 15, 2}, 0);  // the plate (body), 2 thick
  std::vector<std::array<double, 2>> profile;
  for (int k = 0; k <= 30; ++k) profile.push_back({-30.0 + k, 2.5});
  for (int k = 1; k <= 4; ++k) profile.push_back({0.5 * k, 5.0});  // the flare inside the plate
  add_lathe(m, profile, 1);
  for (std::size_t v = std::size_t(8 * 3); v < m.vertices.size(); v += 3) {  // the leg near a corner
    m.vertices[v] += 14.0;
    m.vertices[v + 1] += 9.0;
  }
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 2u);
  s.parts[1].parent = 0;
  const auto [off, on] = fit_rule_off_on(s, 5, &ThumbnailFitOptions::continue_joint_ends, 2);
  ASSERT_EQ(on.thumbnail.parts.size(), 2u);
  ASSERT_EQ(off.thumbnail.parts.size(), 2u);
  EXPECT_GT(widest_ring(off.thumbnail.parts[1]), 2.5 + 1.0) << "without the rule the leg flares into the plate";
  EXPECT_LE(widest_ring(on.thumbnail.parts[1]), 2.5 + 1.0) << "the leg continues as itself";
  // Its top ring still reaches the plate (no gap below it) and its foot stays where it was.
  double top = -1e300, foot = 1e300;
  for (const Ring& r : on.thumbnail.parts[1].rings) {
    top = std::max(top, ring_world(on.thumbnail.parts[1], r)[2]);
    foot = std::min(foot, ring_world(on.thumbnail.parts[1], r)[2]);
  }
  EXPECT_GE(top, 0.0 - 1.0);
  EXPECT_LE(top, 2.0 + 1.0);
  EXPECT_NEAR(foot, -30.0, 1.5);
}

// An ear a small gap beside its parent (a teddy's ear above the head's one frustum): its joint
// ring alone moves onto the parent's fitted surface, so the ear touches it; the free end stays.
// With the rule off no point of that ring reaches the parent.
TEST(FitThumbnail, SmallJointGapClosed) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 0, 40}, 10, 10, 0);   // body along z, radius 10
  add_frustum(m, {12, 0, 20}, {24, 0, 20}, 2.5, 2.5, 1);  // ear along x, 2 from the body
  ShapeDescriptor s = measure(m);
  ASSERT_EQ(s.parts.size(), 2u);
  s.parts[1].parent = 0;
  // Least distance of the ear's ring nearer the body to the body's axis, and its far ring's x.
  auto ear_rings = [](const ThumbnailPart& p) {
    const Ring& a = p.rings.front();
    const Ring& b = p.rings.back();
    const bool a_near = std::hypot(ring_world(p, a)[0], ring_world(p, a)[1]) <
                        std::hypot(ring_world(p, b)[0], ring_world(p, b)[1]);
    const Ring& near = a_near ? a : b;
    double closest = 1e300;
    for (int k = 0; k < 32; ++k) {
      const double t = 2.0 * M_PI * k / 32;
      const auto w = p.frame.to_world(near.x, near.cy + near.ry * std::cos(t), near.cz + near.rz * std::sin(t));
      closest = std::min(closest, std::hypot(w[0], w[1]));
    }
    return std::array<double, 2>{closest, ring_world(p, a_near ? b : a)[0]};
  };
  const auto [off, on] = fit_rule_off_on(s, 2, &ThumbnailFitOptions::close_joint_gaps, 2);
  ASSERT_EQ(off.thumbnail.parts.size(), 2u);
  ASSERT_EQ(on.thumbnail.parts.size(), 2u);
  const double body_r = widest_ring(on.thumbnail.parts[0]);
  const auto [off_gap, off_far] = ear_rings(off.thumbnail.parts[1]);
  const auto [on_gap, on_far] = ear_rings(on.thumbnail.parts[1]);
  EXPECT_GT(off_gap, body_r + 1.0) << "without the rule the ear floats beside the body";
  EXPECT_LE(on_gap, body_r + 0.5) << "the ear's joint ring touches the body";
  EXPECT_NEAR(on_far, off_far, 1e-9) << "only the joint ring moves";
}

// A leg whose top touches its parent in the source, where the parent's one d-cylinder does not
// reach: a spindle-shaped body (radius 6 at its ends, 12 at its middle) fitted with one frustum
// of about its mean radius, the leg at its middle. The gap (about 3) is wider than the leg's
// radius (1.5), so only the rule for parts that touch moves the leg's joint ring onto the body
// (docs/thumbnails.md, "Proxies inside their source"); a leg that stands 6 off the source body
// does not touch it and stays where it is.
TEST(FitThumbnail, TouchingPartJoinedAcrossAWiderGap) {
  auto gap_of = [](const ThumbnailPart& leg, const ThumbnailPart& body) {
    // Least distance from the leg's ring nearer the body to the body's fitted surface (the
    // body's rings are circles about the z axis, linear between them).
    const Ring& a = leg.rings.front();
    const Ring& b = leg.rings.back();
    const Ring& near = ring_world(leg, a)[0] < ring_world(leg, b)[0] ? a : b;
    double closest = 1e300;
    for (int k = 0; k < 32; ++k) {
      const double t = 2.0 * M_PI * k / 32;
      const auto w = leg.frame.to_world(near.x, near.cy + near.ry * std::cos(t), near.cz + near.rz * std::sin(t));
      const Ring& r0 = body.rings.front();
      const Ring& r1 = body.rings.back();
      const double z0 = ring_world(body, r0)[2], z1 = ring_world(body, r1)[2];
      const double u = std::clamp((w[2] - z0) / (z1 - z0), 0.0, 1.0);
      const double radius = r0.ry + u * (r1.ry - r0.ry);
      closest = std::min(closest, std::hypot(w[0], w[1]) - radius);
    }
    return closest;
  };
  for (const double start : {12.5, 18.0}) {
    TestMesh m;
    std::vector<std::array<double, 2>> spindle;
    for (int k = 0; k <= 24; ++k) spindle.push_back({-12.0 + k, 12.0 - 0.5 * std::abs(-12.0 + k)});
    add_lathe(m, spindle, 0);
    add_frustum(m, {start, 0, 0}, {start + 20, 0, 0}, 1.5, 1.5, 1);
    ShapeDescriptor s = measure(m);
    ASSERT_EQ(s.parts.size(), 2u);
    s.parts[1].parent = 0;
    const auto [off, on] = fit_rule_off_on(s, 2, &ThumbnailFitOptions::join_touching_parts, 2);
    const double off_gap = gap_of(off.thumbnail.parts[1], off.thumbnail.parts[0]);
    const double on_gap = gap_of(on.thumbnail.parts[1], on.thumbnail.parts[0]);
    EXPECT_GT(off_gap, 1.5 + 0.5) << "leg at " << start << ": without the rule a gap wider than its radius";
    if (start < 13.0)
      EXPECT_LE(on_gap, 0.3) << "the leg touching the body in the source is joined to it";
    else
      EXPECT_NEAR(on_gap, off_gap, 1e-9) << "a leg off the source body is not moved";
  }
}
