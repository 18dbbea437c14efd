// Cut justification (skelform/parts/cut_justification.h): the cut through a rod of one
// thickness is not justified (its two parts merge), the cut where a rod steps from thick to
// thin is; the sweep over a list of object voxels plans the same merges as the grid sweep.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/parts/cut_justification.h"

namespace skelform {
namespace {

// A rod along x (4 <= x < 60) round the line y = z = 12 of a 64 x 24 x 24 grid, radius
// `thick` for x < 32 and `thin` beyond: part 0 and part 1 (protruding from part 0), one SV per
// x on the axis with the radius of its side.
struct Rod {
  VoxelGrid solid;
  std::vector<int32_t> label;
  std::vector<Voxel> sv_positions;
  std::vector<double> sv_radius;
  std::vector<std::vector<std::pair<int, double>>> adjacency;
  CutJustificationInput input;

  Rod(double thick, double thin) {
    GridGeometry g;
    g.dims = {64, 24, 24};
    solid = VoxelGrid(g);
    label.assign(g.size(), -1);
    for (int z = 0; z < 24; ++z)
      for (int y = 0; y < 24; ++y)
        for (int x = 4; x < 60; ++x) {
          const double r = x < 32 ? thick : thin;
          if (std::hypot(y - 12.0, z - 12.0) > r) continue;
          solid.set({x, y, z}, true);
          label[g.index(x, y, z)] = x < 32 ? 0 : 1;
        }
    input.part_svs.assign(2, {});
    for (int x = 4; x < 60; ++x) {
      const int s = int(sv_positions.size());
      sv_positions.push_back({x, 12, 12});
      sv_radius.push_back(x < 32 ? thick : thin);
      input.part_svs[x < 32 ? 0 : 1].push_back(s);
    }
    adjacency.assign(sv_positions.size(), {});
    for (std::size_t s = 1; s < sv_positions.size(); ++s) {
      adjacency[s - 1].push_back({int(s), 1.0});
      adjacency[s].push_back({int(s) - 1, 1.0});
    }
    input.solid = &solid;
    input.part_of_cell = &label;
    input.num_parts = 2;
    input.sv_positions = &sv_positions;
    input.sv_radius = &sv_radius;
    input.sv_adjacency = &adjacency;
    input.part_parent = {-1, 0};
  }
};

void expect_same(const std::vector<PartMerge>& a, const std::vector<PartMerge>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].victim, b[i].victim);
    EXPECT_EQ(a[i].target, b[i].target);
  }
}

TEST(CutJustification, ACutThroughARodOfOneThicknessIsMerged) {
  Rod rod(6.0, 6.0);
  const auto whole = plan_unjustified_cut_merges(rod.input, {});
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_NE(whole[0].victim, whole[0].target);
  const ObjectVoxels object(rod.solid);
  rod.input.object_voxels = &object;
  expect_same(whole, plan_unjustified_cut_merges(rod.input, {}));
}

TEST(CutJustification, ACutWhereTheRodStepsIsKept) {
  Rod rod(8.0, 3.0);
  EXPECT_TRUE(plan_unjustified_cut_merges(rod.input, {}).empty());
  const ObjectVoxels object(rod.solid);
  rod.input.object_voxels = &object;
  EXPECT_TRUE(plan_unjustified_cut_merges(rod.input, {}).empty());
}

TEST(CutJustification, ObjectVoxelsOfAnotherGridAreRefused) {
  Rod rod(6.0, 6.0);
  GridGeometry other;
  other.dims = {64, 24, 25};
  const ObjectVoxels elsewhere{VoxelGrid(other)};
  rod.input.object_voxels = &elsewhere;
  EXPECT_THROW(plan_unjustified_cut_merges(rod.input, {}), InvalidInputError);
}

// A second pass over new cuts only (the stacked bodies' cuts after the plate waists): a cut
// with neither side judged stays, however unjustified.
TEST(CutJustification, OnlyCutsWithAJudgedSideMerge) {
  Rod rod(6.0, 6.0);
  rod.input.judged = {0, 0};
  EXPECT_TRUE(plan_unjustified_cut_merges(rod.input, {}).empty());
  rod.input.judged = {0, 1};
  EXPECT_EQ(plan_unjustified_cut_merges(rod.input, {}).size(), 1u);
}

}  // namespace
}  // namespace skelform
