// Curved plates (skelform/parts/shell_merge.h): the pieces of a dome join into one part; two
// plates at a right angle, a dome standing on a slab (a shoe's upper on its sole), and pieces of
// a rod, do not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/parts/shell_merge.h"

namespace skelform {
namespace {

struct Labelled {
  VoxelGrid solid;
  std::vector<int32_t> label;
};

// A 64^3 grid; label(x, y, z) >= 0 marks an object voxel of that part.
Labelled labelled(const std::function<int(int, int, int)>& label) {
  GridGeometry g;
  g.dims = {64, 64, 64};
  Labelled l{VoxelGrid(g), std::vector<int32_t>(g.size(), -1)};
  for (int z = 0; z < 64; ++z)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const int p = label(x, y, z);
        if (p < 0) continue;
        l.solid.set({x, y, z}, true);
        l.label[g.index(x, y, z)] = p;
      }
  return l;
}

// A mushroom's cap: the part of a spherical shell (radii 22..28 round (32, 32, 20)) above
// z = 30, cut into four quarters by the planes x = 32 and y = 32.
Labelled dome_in_quarters() {
  return labelled([](int x, int y, int z) {
    const double r = std::sqrt((x - 32.0) * (x - 32.0) + (y - 32.0) * (y - 32.0) + (z - 20.0) * (z - 20.0));
    if (r < 22 || r > 28 || z < 30) return -1;
    return (x >= 32 ? 1 : 0) + (y >= 32 ? 2 : 0);
  });
}

int distinct_after(const Labelled& l, int parts, const std::vector<PartMerge>& merges) {
  std::vector<int> root(parts);
  for (int p = 0; p < parts; ++p) root[p] = p;
  for (const PartMerge& m : merges) root[m.victim] = m.target;
  auto find = [&](int p) {
    while (root[p] != p) p = root[p];
    return p;
  };
  std::set<int> out;
  for (int32_t p : l.label)
    if (p >= 0) out.insert(find(p));
  return int(out.size());
}

TEST(ShellMerge, TheQuartersOfADomeAreOnePart) {
  const Labelled dome = dome_in_quarters();
  const auto merges = plan_shell_merges(dome.solid, dome.label, 4, -1);
  EXPECT_EQ(distinct_after(dome, 4, merges), 1);
}

TEST(ShellMerge, TheRuleOffJoinsNothing) {
  const Labelled dome = dome_in_quarters();
  ShellMergeOptions off;
  off.shell_thickness_ratio = 0.0;
  EXPECT_TRUE(plan_shell_merges(dome.solid, dome.label, 4, -1, off).empty());
  // A strict angle keeps the quarters apart too: their normals differ by about 35 degrees.
  ShellMergeOptions strict;
  strict.max_normal_angle_deg = 10.0;
  EXPECT_EQ(distinct_after(dome, 4, plan_shell_merges(dome.solid, dome.label, 4, -1, strict)), 4);
}

TEST(ShellMerge, ASeatAndItsBackStayApart) {
  // Two plates 4 thick and 40 x 40 meeting at a right angle along an edge.
  const Labelled chair = labelled([](int x, int y, int z) {
    if (x < 10 || x >= 50) return -1;
    if (z >= 10 && z < 14 && y >= 10 && y < 50) return 0;   // seat
    if (y >= 46 && y < 50 && z >= 14 && z < 54) return 1;   // back
    return -1;
  });
  EXPECT_TRUE(plan_shell_merges(chair.solid, chair.label, 2, -1).empty());
}

// A slab 4 thick (z 10..13) under a hemispherical shell (radii 15.5..20 round (32, 32, 14), z >= 14)
// standing on it: both shells, their overall thin directions both vertical, but the shell's wall
// meets the slab at a right angle along its rim.
Labelled dome_on_a_slab() {
  return labelled([](int x, int y, int z) {
    if (z >= 10 && z < 14 && x >= 6 && x < 58 && y >= 6 && y < 58) return 0;
    const double r = std::sqrt((x - 32.0) * (x - 32.0) + (y - 32.0) * (y - 32.0) + (z - 14.0) * (z - 14.0));
    if (z >= 14 && r >= 15.5 && r <= 20) return 1;
    return -1;
  });
}

TEST(ShellMerge, ADomeStandingOnASlabStaysApart) {
  const Labelled shoe = dome_on_a_slab();
  EXPECT_TRUE(plan_shell_merges(shoe.solid, shoe.label, 2, -1).empty());
}

TEST(ShellMerge, WithoutTheBendRuleTheDomeJoinsTheSlab) {
  // The counter-test: only the bend keeps them apart.
  const Labelled shoe = dome_on_a_slab();
  ShellMergeOptions off;
  off.max_bend_deg = 90.0;
  EXPECT_EQ(distinct_after(shoe, 2, plan_shell_merges(shoe.solid, shoe.label, 2, -1, off)), 1);
}

TEST(ShellMerge, PiecesOfARodAreNoShells) {
  const Labelled rod = labelled([](int x, int y, int z) {
    if (std::hypot(y - 32.0, z - 32.0) > 5 || x < 4 || x >= 60) return -1;
    return x < 32 ? 0 : 1;
  });
  EXPECT_TRUE(plan_shell_merges(rod.solid, rod.label, 2, -1).empty());
}

TEST(ShellMerge, TheKeptPartIsNeverAVictim) {
  const Labelled dome = dome_in_quarters();
  for (int keep = 0; keep < 4; ++keep)
    for (const PartMerge& m : plan_shell_merges(dome.solid, dome.label, 4, keep)) EXPECT_NE(m.victim, keep);
}

TEST(ShellMerge, TheObjectVoxelListGivesTheSameJoins) {
  // The sweep over the listed object voxels instead of the grid: the same joins in the same
  // order, also where the labels leave object voxels out (-1) or label background cells.
  Labelled dome = dome_in_quarters();
  const ObjectVoxels object(dome.solid);
  ShellMergeOptions strict;
  strict.max_normal_angle_deg = 10.0;
  for (const ShellMergeOptions& o : {ShellMergeOptions{}, strict}) {
    const auto whole = plan_shell_merges(dome.solid, dome.label, 4, -1, o);
    const auto listed = plan_shell_merges(dome.solid, dome.label, 4, -1, o, &object);
    ASSERT_EQ(whole.size(), listed.size());
    for (std::size_t i = 0; i < whole.size(); ++i) {
      EXPECT_EQ(whole[i].victim, listed[i].victim);
      EXPECT_EQ(whole[i].target, listed[i].target);
    }
  }
  EXPECT_FALSE(plan_shell_merges(dome.solid, dome.label, 4, -1, {}, &object).empty());
  dome.label[0] = 2;  // a background cell labelled: not an object voxel, not counted
  EXPECT_EQ(distinct_after(dome, 4, plan_shell_merges(dome.solid, dome.label, 4, -1, {}, &object)), 1);
  GridGeometry other;
  other.dims = {64, 64, 63};
  const ObjectVoxels elsewhere{VoxelGrid(other)};
  EXPECT_THROW(plan_shell_merges(dome.solid, dome.label, 4, -1, {}, &elsewhere), InvalidInputError);
}

TEST(ShellMerge, DegenerateAndBadInput) {
  const Labelled empty = labelled([](int, int, int) { return -1; });
  EXPECT_TRUE(plan_shell_merges(empty.solid, empty.label, 3, -1).empty());
  EXPECT_TRUE(plan_shell_merges(empty.solid, empty.label, 0, -1).empty());
  EXPECT_THROW(plan_shell_merges(empty.solid, std::vector<int32_t>(3, 0), 1, -1), InvalidInputError);
  ShellMergeOptions bad;
  bad.max_normal_angle_deg = std::nan("");
  EXPECT_THROW(plan_shell_merges(empty.solid, empty.label, 1, -1, bad), InvalidInputError);
  ShellMergeOptions bad_bend;
  bad_bend.max_bend_deg = 91.0;
  EXPECT_THROW(plan_shell_merges(empty.solid, empty.label, 1, -1, bad_bend), InvalidInputError);
  ShellMergeOptions bad_radius;
  bad_radius.bend_radius = 0.0;
  EXPECT_THROW(plan_shell_merges(empty.solid, empty.label, 1, -1, bad_radius), InvalidInputError);
}

}  // namespace
}  // namespace skelform
