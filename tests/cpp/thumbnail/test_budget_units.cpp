// Stage 8 below the part count (docs/thumbnails.md, "What a budget keeps"): which siblings may
// share a d-cylinder, and the budget order a limb fitted whole must not break.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/thumbnail/measure_parts.h"
#include "thumbnail_test_util.h"

using namespace skelform;
using namespace skelform::test;

namespace {

FitResult fit(const ShapeDescriptor& s, int budget) {
  ThumbnailFitOptions o;
  o.budget = budget;
  return fit_thumbnail(s, o);
}

// A body and two equal collinear siblings along x, [0, 20] and [20 + gap, 40 + gap], hanging
// from it (parents set by hand: the body lies apart, 30 away in y, so nothing but the
// siblings' own space is between them).
ShapeDescriptor collinear_siblings(double gap) {
  TestMesh m;
  add_frustum(m, {0, 30, 0}, {70, 30, 0}, 8, 8, 0);
  add_frustum(m, {0, 0, 0}, {20, 0, 0}, 2, 2, 1);
  add_frustum(m, {20 + gap, 0, 0}, {40 + gap, 0, 0}, 2, 2, 2);
  ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  s.parts[1].parent = 0;
  s.parts[2].parent = 0;
  return s;
}

// World x range of a thumbnail part's rings.
std::array<double, 2> ring_x_range(const ThumbnailPart& p) {
  std::array<double, 2> r{1e300, -1e300};
  for (const Ring& ring : p.rings) {
    const double x = p.frame.to_world(ring.x, ring.cy, ring.cz)[0];
    r = {std::min(r[0], x), std::max(r[1], x)};
  }
  return r;
}

}  // namespace

// Far apart (a gap of 25, more than the siblings' own length): one frustum for both would run
// through the empty space between them, most of it outside the source, though the merge's
// volume stays within the share's 2x (its slices in the gap are interpolated from the two
// tubes). The smaller sibling is dropped instead, and the other keeps its own extent.
TEST(BudgetUnits, FarApartSiblingsDoNotShareOneDCylinder) {
  const ShapeDescriptor s = collinear_siblings(25.0);
  const FitResult r = fit(s, 2);
  EXPECT_TRUE(r.merged_parts.empty());
  EXPECT_EQ(r.thumbnail.dropped_parts, (std::vector<int>{1}));
  ASSERT_EQ(r.thumbnail.parts.size(), 2u);
  ASSERT_EQ(r.thumbnail.parts[1].id, 2);
  const auto range = ring_x_range(r.thumbnail.parts[1]);
  EXPECT_GT(range[0], 40.0);  // no ring in the gap [20, 45]
  EXPECT_LT(range[1], 70.0);
}

// Counter-test: the same siblings 2 apart share one d-cylinder, which covers both.
TEST(BudgetUnits, NearSiblingsStillShareOneDCylinder) {
  const ShapeDescriptor s = collinear_siblings(2.0);
  const FitResult r = fit(s, 2);
  EXPECT_TRUE(r.thumbnail.dropped_parts.empty());
  EXPECT_EQ(r.merged_parts, (std::vector<std::array<int, 2>>{{1, 2}}));
  ASSERT_EQ(r.thumbnail.parts.size(), 2u);
  ASSERT_EQ(r.thumbnail.parts[1].id, 2);
  const auto range = ring_x_range(r.thumbnail.parts[1]);
  EXPECT_LT(range[0], 3.0);
  EXPECT_GT(range[1], 39.0);
}

// A limb (upper piece 1, small tip 2) measured whole, and a loose part 3 (no parent: nothing to
// share with) that budget 2 must drop. When part 3 is over twice the tip's area, keeping the
// limb whole would keep the tip while a part over twice its size goes: the limb is refused,
// fitted piece by piece (the tip then merges into the upper piece). When part 3 is smaller,
// the limb stays whole.
TEST(BudgetUnits, LimbFittedWholeNeverKeepsAPieceUnderHalfADroppedPart) {
  auto shape = [](double loose_radius, double loose_length) {
    TestMesh pieces;
    add_frustum(pieces, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);                // body
    add_frustum(pieces, {40, 0, 0}, {60, 0, 0}, 3, 3, 1);               // upper piece
    add_frustum(pieces, {60, 0, 0}, {64, 0, 0}, 2, 2, 2);               // tip
    add_frustum(pieces, {0, 0, -20}, {0, 0, -20 - loose_length}, loose_radius, loose_radius, 3);  // loose
    ShapeDescriptor s = measure_parts(pieces.view(), pieces.labels, 1.0);
    s.parts[1].parent = 0;
    s.parts[2].parent = 1;
    TestMesh whole = pieces;
    for (auto& l : whole.labels) l = l == 2 ? 1 : l;
    PartShape limb = measure_parts(whole.view(), whole.labels, 1.0).parts[1];
    limb.members = {1, 2};
    limb.parent = 0;
    s.limbs.push_back(limb);
    quantize_shape(s);
    return s;
  };
  const ShapeDescriptor big_loose = shape(2.0, 15.0);
  ASSERT_GT(big_loose.parts[3].area, 2.0 * big_loose.parts[2].area);
  ASSERT_LT(big_loose.parts[3].area, big_loose.parts[1].area);
  const FitResult refused = fit(big_loose, 2);
  EXPECT_EQ(refused.thumbnail.dropped_parts, (std::vector<int>{3}));
  EXPECT_EQ(refused.merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));

  const ShapeDescriptor small_loose = shape(1.0, 8.0);
  ASSERT_LT(small_loose.parts[3].area, 2.0 * small_loose.parts[2].area);
  const FitResult whole = fit(small_loose, 2);
  EXPECT_EQ(whole.thumbnail.dropped_parts, (std::vector<int>{3}));
  EXPECT_TRUE(whole.merged_parts.empty());  // the limb's pieces are its members, not merges
  ASSERT_EQ(whole.thumbnail.parts.size(), 2u);
  EXPECT_EQ(whole.thumbnail.parts[1].id, 1);
}

// A leg (part 1) hanging from a body (part 0) can neither merge (its parent is a body) nor share
// (its one sibling, part 2, stands up at the body's other end: one d-cylinder for both would
// run diagonally out of the source), so budget 3 of 4 parts would drop it,
// while part 3, a little larger than the leg but under twice its area, continues its parent
// (part 2) straight on and merges into it. Merging part 3 leaves nothing out: it is merged in
// the leg's place and the leg keeps its d-cylinder (PSB Chair 105 at 7 dropped a front leg that
// way). When part 3 is over twice the leg's area, the leg goes as before.
TEST(BudgetUnits, MergesASlightlyLargerPartRatherThanDropOne) {
  auto shape = [](double tip_length) {
    TestMesh m;
    add_frustum(m, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);              // body
    add_frustum(m, {4, 0, -8}, {4, 0, -22}, 2, 2, 1);                // leg, down at one end
    add_frustum(m, {36, 0, 8}, {36, 0, 28}, 3, 3, 2);                // neck, up at the other
    add_frustum(m, {36, 0, 28}, {36, 0, 28 + tip_length}, 2.5, 2.5, 3);  // head, on the neck's line
    ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
    s.parts[1].parent = 0;
    s.parts[2].parent = 0;
    s.parts[3].parent = 2;
    quantize_shape(s);
    return s;
  };
  const ShapeDescriptor near_size = shape(15.0);
  ASSERT_GT(near_size.parts[3].area, near_size.parts[1].area);
  ASSERT_LT(near_size.parts[3].area, 2.0 * near_size.parts[1].area);
  ASSERT_LT(near_size.parts[1].area, near_size.parts[2].area);
  const FitResult kept = fit(near_size, 3);
  EXPECT_TRUE(kept.thumbnail.dropped_parts.empty());
  EXPECT_EQ(kept.merged_parts, (std::vector<std::array<int, 2>>{{3, 2}}));
  ASSERT_EQ(kept.thumbnail.parts.size(), 3u);
  EXPECT_EQ(kept.thumbnail.parts[1].id, 1);

  const ShapeDescriptor much_larger = shape(40.0);
  ASSERT_GT(much_larger.parts[3].area, 2.0 * much_larger.parts[1].area);
  const FitResult dropped = fit(much_larger, 3);
  EXPECT_EQ(dropped.thumbnail.dropped_parts, (std::vector<int>{1}));
  EXPECT_TRUE(dropped.merged_parts.empty());
}

// The merge in the small part's place must stay inside the source: a thin bent antenna (part 3)
// on a fat, short head (part 2) merged into it turns the head's one d-cylinder across the bend,
// mostly outside both (its volume stays tube-like; PSB Ant 85 at 7: its round head became a
// tube). A leg (part 1) on a
// second body (part 4) that nothing can cover is dropped instead, and the head and the antenna
// keep their own d-cylinders.
TEST(BudgetUnits, MergeInAPartsPlaceStaysInsideTheSource) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 8, 8, 0);            // body
  add_frustum(m, {0, 80, 0}, {0, 80, -16}, 2, 2, 1);         // leg of the second body
  add_frustum(m, {36, 0, 8}, {36, 0, 18}, 4.5, 4.5, 2);      // head
  add_frustum(m, {36, 0, 18}, {36, 0, 40}, 1.2, 1.2, 3);     // antenna, up from the head
  add_frustum(m, {36, 0, 40}, {66, 0, 40}, 1.2, 1.2, 3);     // and bent at a right angle
  add_frustum(m, {-20, 80, 8}, {20, 80, 8}, 8, 8, 4);        // second body, 80 away
  ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  s.parts[1].parent = 4;
  s.parts[2].parent = 0;
  s.parts[3].parent = 2;
  quantize_shape(s);
  ASSERT_GT(s.parts[3].area, s.parts[1].area);
  ASSERT_LT(s.parts[3].area, 2.0 * s.parts[1].area);
  ASSERT_LT(s.parts[1].area, s.parts[2].area);
  const FitResult r = fit(s, 4);
  EXPECT_EQ(r.thumbnail.dropped_parts, (std::vector<int>{1}));
  EXPECT_EQ(r.merged_parts, (std::vector<std::array<int, 2>>{}));
}

// A merge must cover the part it takes in (docs/thumbnails.md, "What a budget keeps"): a thin
// leg (part 2) hanging at right angles from a fat limb (part 1, not a body) passes the merge's
// volume guard (the limb hardly changes), but the merge's one d-cylinder runs along the limb
// and covers almost nothing of the leg: it would be listed as merged and shown nowhere. It is
// dropped instead, and listed as such. (PSB Ant 81's leg merged into the abdomen: 0.003 of it
// covered.)
TEST(BudgetUnits, AMergeMustCoverThePartItTakesIn) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {40, 0, 0}, 10, 10, 0);    // body
  add_frustum(m, {40, 0, 0}, {80, 0, 0}, 8, 8, 1);     // fat limb (parent: body)
  add_frustum(m, {60, 0, -8}, {60, 0, -22}, 1, 1, 2);  // thin leg (parent: the limb)
  ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  s.parts[1].parent = 0;
  s.parts[2].parent = 1;
  const FitResult r = fit(s, 2);
  EXPECT_TRUE(r.merged_parts.empty());
  EXPECT_EQ(r.thumbnail.dropped_parts, (std::vector<int>{2}));
  // A leg that continues the limb is covered by the merge, and merged.
  TestMesh straight;
  add_frustum(straight, {0, 0, 0}, {40, 0, 0}, 10, 10, 0);
  add_frustum(straight, {40, 0, 0}, {80, 0, 0}, 8, 8, 1);
  add_frustum(straight, {80, 0, 0}, {90, 0, 0}, 6, 6, 2);
  ShapeDescriptor t = measure_parts(straight.view(), straight.labels, 1.0);
  t.parts[1].parent = 0;
  t.parts[2].parent = 1;
  EXPECT_EQ(fit(t, 2).merged_parts, (std::vector<std::array<int, 2>>{{2, 1}}));
}

// Parts without a parent (PSB Octopus 121's tentacles have none) share a d-cylinder with a
// neighbour rather than vanish: two tubes side by side next to a head over 3x their area share
// one d-cylinder that covers both; neither is dropped, and none is folded into the head (one
// d-cylinder for the head and a tube bends the head towards the tube).
TEST(BudgetUnits, PartsWithoutAParentShareWithANeighbour) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {30, 0, 0}, 8, 8, 0);     // head (no parent)
  add_frustum(m, {30, -3, 0}, {50, -3, 0}, 2, 2, 1);  // tube (no parent)
  add_frustum(m, {30, 3, 0}, {50, 3, 0}, 2, 2, 2);    // tube beside it (no parent)
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_GT(s.parts[0].area, 3.0 * s.parts[1].area);
  const FitResult r = fit(s, 2);
  EXPECT_TRUE(r.thumbnail.dropped_parts.empty());
  ASSERT_EQ(r.merged_parts.size(), 1u);
  EXPECT_NE(r.merged_parts[0][1], 0);  // shared between the tubes, not with the head
  ASSERT_EQ(r.thumbnail.parts.size(), 2u);
  EXPECT_EQ(r.thumbnail.parts[0].id, 0);
}
