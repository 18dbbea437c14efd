// Stacked bodies (skelform/parts/solid_waist.h): a ball on a disc, a flattened ball on a block
// are cut where they meet; a ball, a cylinder, a plate and two flat blocks joined by a neck are
// not.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/parts/solid_waist.h"

namespace skelform {
namespace {

std::vector<Voxel> voxels_where(int n, const std::function<bool(double, double, double)>& inside) {
  std::vector<Voxel> out;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        if (inside(x + 0.5, y + 0.5, z + 0.5)) out.push_back({x, y, z});
  return out;
}

double sq(double v) { return v * v; }

// A vase's foot: a disc of radius 13, 7 high, under a ball of radius 18 whose bottom dips into
// it (the ball's cross-section at the disc's top has radius about 6).
std::vector<Voxel> ball_on_disc() {
  return voxels_where(64, [](double x, double y, double z) {
    const double r2 = sq(x - 32) + sq(y - 32);
    return (z >= 2 && z <= 9 && r2 <= 13 * 13) || r2 + sq(z - 26) <= 18 * 18;
  });
}

int far_count(const std::vector<Voxel>& v, const SolidWaist& w) {
  int far = 0;
  for (const Voxel& p : v)
    far +=
        (p[0] - w.origin[0]) * w.normal[0] + (p[1] - w.origin[1]) * w.normal[1] + (p[2] - w.origin[2]) * w.normal[2] > 0
            ? 1
            : 0;
  return far;
}

TEST(SolidWaist, ABallOnADiscIsCutAboveTheDisc) {
  const std::vector<Voxel> v = ball_on_disc();
  const SolidWaist w = find_solid_waist(v);
  ASSERT_TRUE(w.found);
  EXPECT_NEAR(std::abs(w.normal[2]), 1.0, 1e-6);  // across the vertical axis
  EXPECT_NEAR(w.origin[2], 10.0, 2.0);            // just above the disc's top (z = 9)
  EXPECT_LE(w.area_ratio, 0.65);
  const int far = far_count(v, w);  // the disc, the smaller side
  EXPECT_GT(far, int(0.8 * M_PI * 13 * 13 * 7));
  EXPECT_LT(far, int(1.3 * M_PI * 13 * 13 * 8));
}

// A bust's plinth under its shoulders: a block 48 x 28 x 12 under a flattened ball wider than it
// along x and as deep along y; their crease runs along the shoulders' long axis.
TEST(SolidWaist, ShouldersOnAPlinthAreCutAlongTheirCrease) {
  const std::vector<Voxel> v = voxels_where(96, [](double x, double y, double z) {
    const bool plinth = x >= 24 && x <= 72 && y >= 34 && y <= 62 && z >= 4 && z <= 16;
    return plinth || sq((x - 48) / 36) + sq((y - 48) / 14) + sq((z - 28) / 15) <= 1;
  });
  const SolidWaist w = find_solid_waist(v);
  ASSERT_TRUE(w.found);
  EXPECT_NEAR(std::abs(w.normal[2]), 1.0, 1e-3);
  EXPECT_NEAR(w.origin[2], 17.0, 2.0);
}

TEST(SolidWaist, ABallACylinderAndAPlateAreNotCut) {
  EXPECT_FALSE(find_solid_waist(voxels_where(48, [](double x, double y, double z) {
                 return sq(x - 24) + sq(y - 24) + sq(z - 24) <= 20 * 20;
               })).found);
  EXPECT_FALSE(find_solid_waist(voxels_where(64, [](double x, double y, double z) {
                 return sq(x - 32) + sq(y - 32) <= 10 * 10 && z >= 4 && z <= 60;
               })).found);
  // Two lenses joined by a bridge: a plate, left to the plate waists.
  EXPECT_FALSE(find_solid_waist(voxels_where(64, [](double x, double y, double z) {
                 const bool lens = std::hypot(x - 18, y - 32) <= 12 || std::hypot(x - 46, y - 32) <= 12;
                 return z < 3 && (lens || (std::abs(y - 32) <= 1.5 && x >= 18 && x <= 46));
               })).found);
}

// Two flat blocks, 12 thick and 20 wide, joined by a neck 6 wide: a waist, but the larger side
// is flat, not a round body (as a piece of a ring's wall or of a shell sliced through): not cut,
// unless any side will do.
TEST(SolidWaist, FlatBlocksJoinedByANeckAreNotCutUnlessAnySideWillDo) {
  const std::vector<Voxel> v = voxels_where(80, [](double x, double y, double z) {
    const bool blocks = ((x >= 4 && x <= 34) || (x >= 42 && x <= 76)) && y >= 30 && y <= 50;
    const bool neck = x >= 30 && x <= 46 && y >= 37 && y <= 43;
    return z >= 30 && z <= 42 && (blocks || neck);
  });
  EXPECT_FALSE(find_solid_waist(v).found);
  SolidWaistOptions any;
  any.body_roundness = 0;
  const SolidWaist w = find_solid_waist(v, any);
  ASSERT_TRUE(w.found);
  EXPECT_NEAR(std::abs(w.normal[0]), 1.0, 1e-3);
  EXPECT_NEAR(w.origin[0], 38.0, 4.5);
}

TEST(SolidWaist, OffAndBadOptions) {
  SolidWaistOptions off;
  off.ratio = 0;
  EXPECT_FALSE(find_solid_waist(ball_on_disc(), off).found);
  SolidWaistOptions bad;
  bad.body_roundness = 2;
  EXPECT_THROW(find_solid_waist(ball_on_disc(), bad), InvalidInputError);
  bad = {};
  bad.min_side_fraction = 0.7;
  EXPECT_THROW(find_solid_waist(ball_on_disc(), bad), InvalidInputError);
}

}  // namespace
}  // namespace skelform
