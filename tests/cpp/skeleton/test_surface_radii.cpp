// Stage 5 tests: line of sight (Eq. 4.2), nearest visible SV, Radius(K) (Eq. 4.4).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "skelform/skeleton/surface_radii.h"
#include "skelform/voxel/voxel_grid.h"

namespace skelform {
namespace {

VoxelGrid grid(int nx, int ny, int nz) {
  GridGeometry g;
  g.dims = {nx, ny, nz};
  return VoxelGrid(g);
}

void box(VoxelGrid& g, Voxel lo, Voxel hi) {
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) g.set({i, j, k}, true);
}

// Solid cylinder along x, axis at (y, z) = (c, c).
VoxelGrid cylinder(int length, double r, int* centre) {
  const int c = int(std::ceil(r)) + 2;
  VoxelGrid g = grid(length + 4, 2 * c + 1, 2 * c + 1);
  for (int k = 0; k < 2 * c + 1; ++k)
    for (int j = 0; j < 2 * c + 1; ++j)
      if ((j - c) * (j - c) + (k - c) * (k - c) <= r * r)
        for (int i = 2; i < length + 2; ++i) g.set({i, j, k}, true);
  *centre = c;
  return g;
}

TEST(StraightObjectPath, InsideABoxIsClear) {
  VoxelGrid g = grid(20, 20, 20);
  box(g, {2, 2, 2}, {17, 17, 17});
  EXPECT_TRUE(straight_object_path(g, {2, 2, 2}, {17, 17, 17}));
  EXPECT_TRUE(straight_object_path(g, {2, 17, 5}, {17, 3, 16}));
  EXPECT_TRUE(straight_object_path(g, {9, 9, 9}, {9, 9, 9}));
  // Symmetric for this segment and endpoint-sensitive: a background endpoint fails.
  EXPECT_FALSE(straight_object_path(g, {1, 2, 2}, {17, 17, 17}));
  EXPECT_FALSE(straight_object_path(g, {2, 2, 2}, {18, 17, 17}));
}

TEST(StraightObjectPath, BlockedAcrossAUGap) {
  // U shape in the x-y plane: two prongs joined at the bottom, a background gap between.
  VoxelGrid g = grid(30, 30, 5);
  box(g, {2, 2, 1}, {27, 8, 3});    // bottom bar
  box(g, {2, 2, 1}, {8, 27, 3});    // left prong
  box(g, {21, 2, 1}, {27, 27, 3});  // right prong
  EXPECT_FALSE(straight_object_path(g, {5, 25, 2}, {24, 25, 2}));   // across the gap
  EXPECT_FALSE(straight_object_path(g, {5, 20, 2}, {24, 24, 2}));
  EXPECT_TRUE(straight_object_path(g, {5, 5, 2}, {24, 5, 2}));      // along the bottom bar
  EXPECT_TRUE(straight_object_path(g, {5, 25, 2}, {5, 5, 2}));      // down the left prong
}

TEST(AssignSurfaceVoxels, CylinderRadiusMatches) {
  for (double r : {5.0, 7.0, 10.0, 14.0}) {
    int c = 0;
    const int length = 40;
    VoxelGrid g = cylinder(length, r, &c);
    std::vector<Voxel> axis;
    for (int i = 2; i < length + 2; ++i) axis.push_back({i, c, c});
    SurfaceAssignment sa = assign_surface_voxels(g, axis);
    ASSERT_EQ(sa.sv_radius.size(), axis.size());
    ASSERT_EQ(sa.nearest_sv.size(), sa.surface_voxels.size());
    ASSERT_GT(sa.surface_voxels.size(), 0u);
    // Away from the caps (whose flat faces map to the end SVs), Radius ~ r.
    for (int s = 8; s < length - 8; ++s) {
      EXPECT_GT(sa.sv_surface_count[s], 0);
      EXPECT_NEAR(sa.sv_radius[s], r, 0.15 * r) << "r=" << r << " sv " << s;
    }
    for (std::size_t i = 0; i < sa.surface_voxels.size(); ++i) {
      EXPECT_GE(sa.nearest_sv[i], 0);
      EXPECT_TRUE(is_surface_voxel(g, sa.surface_voxels[i]));
    }
  }
}

TEST(AssignSurfaceVoxels, NearestIsExactAndVisible) {
  // Brute force Eq. 4.2 on a U solid with SVs on both prongs: the hidden nearer prong must
  // not win.
  VoxelGrid g = grid(30, 30, 7);
  box(g, {2, 2, 1}, {27, 8, 5});
  box(g, {2, 2, 1}, {8, 27, 5});
  box(g, {21, 2, 1}, {27, 27, 5});
  std::vector<Voxel> svs;
  for (int j = 5; j <= 25; ++j) svs.push_back({5, j, 3});
  for (int j = 5; j <= 25; ++j) svs.push_back({24, j, 3});
  for (int i = 6; i <= 23; ++i) svs.push_back({i, 5, 3});
  SurfaceAssignment sa = assign_surface_voxels(g, svs);
  for (std::size_t i = 0; i < sa.surface_voxels.size(); ++i) {
    const Voxel& v = sa.surface_voxels[i];
    double best = std::numeric_limits<double>::infinity();
    for (const Voxel& s : svs) {
      if (!straight_object_path(g, v, s)) continue;
      const double d = std::sqrt(double((v[0] - s[0]) * (v[0] - s[0]) + (v[1] - s[1]) * (v[1] - s[1]) +
                                        (v[2] - s[2]) * (v[2] - s[2])));
      best = std::min(best, d);
    }
    ASSERT_GE(sa.nearest_sv[i], 0);
    EXPECT_NEAR(sa.distance[i], best, 1e-9);
    EXPECT_TRUE(straight_object_path(g, v, svs[sa.nearest_sv[i]]));
  }
  // Inner faces of the left prong (x = 8) belong to left-prong SVs (x = 5), not the right.
  for (std::size_t i = 0; i < sa.surface_voxels.size(); ++i) {
    const Voxel& v = sa.surface_voxels[i];
    if (v[0] == 8 && v[1] > 12) {
      EXPECT_EQ(svs[sa.nearest_sv[i]][0], 5);
    }
  }
}

TEST(AssignSurfaceVoxels, AllObjectVoxelsAndDeterminism) {
  int c = 0;
  VoxelGrid g = cylinder(30, 6.0, &c);
  std::vector<Voxel> axis;
  for (int i = 2; i < 32; ++i) axis.push_back({i, c, c});
  SurfaceRadiiOptions o;
  o.assign_all_object_voxels = true;
  SurfaceAssignment a = assign_surface_voxels(g, axis, o);
  SurfaceAssignment b = assign_surface_voxels(g, axis, o);
  ASSERT_EQ(a.voxel_sv.size(), g.cells.size());
  EXPECT_EQ(a.voxel_sv, b.voxel_sv);
  EXPECT_EQ(a.nearest_sv, b.nearest_sv);
  EXPECT_EQ(a.sv_radius, b.sv_radius);
  for (std::size_t cidx = 0; cidx < g.cells.size(); ++cidx) {
    if (!g.cells[cidx]) {
      EXPECT_EQ(a.voxel_sv[cidx], -1);
      continue;
    }
    const Voxel v = g.geometry.voxel(cidx);
    ASSERT_GE(a.voxel_sv[cidx], 0);
    // Nearest axis SV of an interior voxel of a cylinder is the one with the same x (clamped).
    const int expect_x = std::min(std::max(v[0], 2), 31);
    EXPECT_EQ(axis[a.voxel_sv[cidx]][0], expect_x);
  }
}

TEST(AssignSurfaceVoxels, SearchLimitAndEmptySkeleton) {
  int c = 0;
  VoxelGrid g = cylinder(20, 8.0, &c);
  std::vector<Voxel> axis;
  for (int i = 2; i < 22; ++i) axis.push_back({i, c, c});
  SurfaceRadiiOptions o;
  o.max_search_distance = 3.0;  // the surface is ~8 away: nothing may be found
  SurfaceAssignment sa = assign_surface_voxels(g, axis, o);
  int assigned = 0;
  for (int s : sa.nearest_sv) assigned += s >= 0;
  EXPECT_LT(assigned, int(sa.nearest_sv.size()) / 4);  // only the cap faces are within 3
  SurfaceAssignment none = assign_surface_voxels(g, {});
  for (int s : none.nearest_sv) EXPECT_EQ(s, -1);
  EXPECT_TRUE(none.sv_radius.empty());
}

// The U solid of NearestIsExactAndVisible with SVs on both prongs and the bridge.
VoxelGrid u_solid(std::vector<Voxel>* svs) {
  VoxelGrid g = grid(30, 30, 7);
  box(g, {2, 2, 1}, {27, 8, 5});
  box(g, {2, 2, 1}, {8, 27, 5});
  box(g, {21, 2, 1}, {27, 27, 5});
  for (int j = 5; j <= 25; ++j) svs->push_back({5, j, 3});
  for (int j = 5; j <= 25; ++j) svs->push_back({24, j, 3});
  for (int i = 6; i <= 23; ++i) svs->push_back({i, 5, 3});
  return g;
}

void expect_same(const SurfaceAssignment& a, const SurfaceAssignment& b) {
  EXPECT_EQ(a.surface_voxels, b.surface_voxels);
  EXPECT_EQ(a.nearest_sv, b.nearest_sv);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.sv_radius, b.sv_radius);
  EXPECT_EQ(a.sv_surface_count, b.sv_surface_count);
  EXPECT_EQ(a.voxel_sv, b.voxel_sv);
}

TEST(AssignSurfaceVoxels, SharedTransformGivesTheSameAnswers) {
  // The refinement's Radius(K) (surface only) then stage 5 (every object voxel) on one
  // transform: the same answers as computing each alone; the first call keeps the transform,
  // the second uses it up; a transform of other SVs is replaced, not used.
  std::vector<Voxel> svs;
  VoxelGrid g = u_solid(&svs);
  SurfaceRadiiOptions all;
  all.assign_all_object_voxels = true;
  const SurfaceAssignment surface_alone = assign_surface_voxels(g, svs);
  const SurfaceAssignment all_alone = assign_surface_voxels(g, svs, all);
  SvFeatureTransform t;
  expect_same(assign_surface_voxels(g, svs, {}, {}, t), surface_alone);
  EXPECT_EQ(t.sites, svs);
  // Held by the solid's columns: one entry per cell between a column's lowest and highest
  // object voxel, not one per grid cell.
  EXPECT_EQ(t.column_start.size(), std::size_t(g.geometry.dims[0] * g.geometry.dims[1]));
  EXPECT_GE(t.sv.size(), g.count());
  EXPECT_LT(t.sv.size(), g.cells.size());
  EXPECT_TRUE(t.surface_known);  // kept for the next call, with the transform
  EXPECT_EQ(t.surface_voxels, surface_alone.surface_voxels);
  expect_same(assign_surface_voxels(g, svs, {}, {}, t), surface_alone);  // reused as it is
  EXPECT_TRUE(t.surface_answered);  // and the surface voxels' answers with it
  EXPECT_EQ(t.surface_sv, surface_alone.nearest_sv);
  expect_same(assign_surface_voxels(g, svs, all, {}, t), all_alone);
  EXPECT_TRUE(t.sv.empty());
  // Surface answers found without a search limit are not taken by a call with one: the voxels
  // beyond it get no SV there.
  SurfaceRadiiOptions near = all;
  near.max_search_distance = 3.0;
  const SurfaceAssignment near_alone = assign_surface_voxels(g, svs, near);
  EXPECT_NE(near_alone.nearest_sv, all_alone.nearest_sv);
  SvFeatureTransform unlimited;
  assign_surface_voxels(g, svs, {}, {}, unlimited);
  expect_same(assign_surface_voxels(g, svs, near, {}, unlimited), near_alone);
  std::vector<Voxel> fewer(svs.begin(), svs.begin() + 30);
  SvFeatureTransform stale;
  assign_surface_voxels(g, svs, {}, {}, stale);
  expect_same(assign_surface_voxels(g, fewer, all, {}, stale), assign_surface_voxels(g, fewer, all));
}

// The SV nearest to v by brute force, ties by the transform's documented rule: the lowest z,
// then y, then x, then index.
int nearest_by_tie_rule(const std::vector<Voxel>& svs, const Voxel& v) {
  int best = -1;
  long long bd = 0;
  for (int s = 0; s < int(svs.size()); ++s) {
    const long long dx = v[0] - svs[s][0], dy = v[1] - svs[s][1], dz = v[2] - svs[s][2];
    const long long d = dx * dx + dy * dy + dz * dz;
    auto key = [&](int i) { return std::array<int, 3>{svs[i][2], svs[i][1], svs[i][0]}; };
    if (best < 0 || d < bd || (d == bd && key(s) < key(best))) {
      best = s;
      bd = d;
    }
  }
  return best;
}

TEST(AssignSurfaceVoxels, TransformTiesGoToLowestZThenYThenX) {
  // The documented tie rule of SvFeatureTransform, checked through a grid whose every cell is
  // an object voxel (every nearest SV visible): among equally near SVs the lowest z, then y,
  // then x wins; two SVs in one cell: the lower index.
  VoxelGrid g = grid(9, 9, 9);
  box(g, {0, 0, 0}, {8, 8, 8});
  const std::vector<Voxel> svs = {{6, 4, 4}, {2, 4, 4}, {4, 6, 4}, {4, 2, 4}, {4, 4, 6}, {4, 4, 2}, {4, 4, 2}};
  SurfaceRadiiOptions all;
  all.assign_all_object_voxels = true;
  const SurfaceAssignment a = assign_surface_voxels(g, svs, all);
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    const Voxel v = g.geometry.voxel(c);
    ASSERT_EQ(a.voxel_sv[c], nearest_by_tie_rule(svs, v)) << v[0] << " " << v[1] << " " << v[2];
  }
}

TEST(AssignSurfaceVoxels, TransformOfAnObjectInPartOfTheGrid) {
  // The transform answers object voxels only and skips the grid's empty columns: a box that
  // leaves most columns (x, y) empty, with SVs in it (a box sees all of itself), still gets
  // every object voxel's nearest SV by the tie rule (lowest z, then y, then x, then index).
  VoxelGrid g = grid(14, 11, 13);
  box(g, {3, 2, 1}, {7, 5, 11});
  const std::vector<Voxel> svs = {{5, 3, 2}, {4, 4, 10}, {7, 2, 6}, {3, 5, 6}, {5, 3, 2}, {6, 4, 8}};
  SurfaceRadiiOptions all;
  all.assign_all_object_voxels = true;
  const SurfaceAssignment a = assign_surface_voxels(g, svs, all);
  int answered = 0;
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    if (!g.cells[c]) {
      ASSERT_EQ(a.voxel_sv[c], -1);
      continue;
    }
    const Voxel v = g.geometry.voxel(c);
    ASSERT_EQ(a.voxel_sv[c], nearest_by_tie_rule(svs, v)) << v[0] << " " << v[1] << " " << v[2];
    ++answered;
  }
  EXPECT_EQ(answered, 5 * 4 * 11);
}

TEST(AssignSurfaceVoxels, TransformOfARandomSolidMatchesBruteForce) {
  // The transform is computed only on the rows, planes and columns holding SVs or object
  // voxels: on a scattered solid (widths not a multiple of 8, empty rows and planes) with SVs
  // in object and background cells, repeated, and outside the grid, every object voxel whose
  // nearest SV (tie rule) is visible gets it, and background cells get -1.
  VoxelGrid g = grid(19, 13, 11);
  uint32_t seed = 12345u;
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return seed >> 8;
  };
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    const Voxel v = g.geometry.voxel(c);
    if (v[2] != 4 && v[1] != 7) g.cells[c] = next() % 4 != 0;  // plane z = 4 and rows y = 7 stay empty
  }
  std::vector<Voxel> svs;
  for (int i = 0; i < 25; ++i) svs.push_back({int(next() % 19), int(next() % 13), int(next() % 11)});
  svs.push_back(svs[3]);
  svs.push_back({-2, 5, 5});
  svs.push_back({4, 20, 5});
  SurfaceRadiiOptions all;
  all.assign_all_object_voxels = true;
  const SurfaceAssignment a = assign_surface_voxels(g, svs, all);
  std::vector<Voxel> in_grid;
  std::vector<int> in_index;
  for (int s = 0; s < int(svs.size()); ++s)
    if (g.geometry.contains(svs[s][0], svs[s][1], svs[s][2])) {
      in_grid.push_back(svs[s]);
      in_index.push_back(s);
    }
  int checked = 0;
  for (std::size_t c = 0; c < g.cells.size(); ++c) {
    if (!g.cells[c]) {
      ASSERT_EQ(a.voxel_sv[c], -1);
      continue;
    }
    const Voxel v = g.geometry.voxel(c);
    const int s = in_index[std::size_t(nearest_by_tie_rule(in_grid, v))];
    if (!straight_object_path(g, v, svs[std::size_t(s)])) continue;  // the fallback's case
    ASSERT_EQ(a.voxel_sv[c], s) << v[0] << " " << v[1] << " " << v[2];
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

}  // namespace
}  // namespace skelform
