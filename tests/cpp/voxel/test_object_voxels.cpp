// ObjectVoxels (skelform/voxel/voxel_grid.h): the object voxels in linear order with their
// indices and surface flags, the same as VoxelGrid::object_voxels() and is_surface_voxel, on
// grids whose rows are not a multiple of eight cells and whose object touches every border.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "skelform/voxel/voxel_grid.h"

namespace skelform {
namespace {

VoxelGrid random_grid(int nx, int ny, int nz, uint32_t seed, int percent) {
  GridGeometry g;
  g.dims = {nx, ny, nz};
  VoxelGrid grid(g);
  uint32_t state = seed;
  for (uint8_t& c : grid.cells) {
    state = state * 1664525u + 1013904223u;
    c = int((state >> 8) % 100) < percent ? 1 : 0;
  }
  return grid;
}

void expect_listed(const VoxelGrid& grid) {
  const ObjectVoxels o(grid);
  EXPECT_EQ(o.dims(), grid.geometry.dims);
  EXPECT_EQ(o.voxels(), grid.object_voxels());
  ASSERT_EQ(o.cells().size(), o.size());
  ASSERT_EQ(o.surface().size(), o.size());
  std::size_t surface = 0;
  for (std::size_t i = 0; i < o.size(); ++i) {
    const Voxel& v = o.voxels()[i];
    EXPECT_EQ(o.cells()[i], grid.geometry.index(v));
    EXPECT_EQ(o.surface()[i] != 0, is_surface_voxel(grid, v)) << v[0] << " " << v[1] << " " << v[2];
    surface += o.surface()[i];
  }
  if (o.size() > 0) EXPECT_GT(surface, 0u);
}

TEST(ObjectVoxels, SameAsTheGridsOwnListAndSurfaceTest) {
  for (int percent : {3, 50, 95, 100}) {
    expect_listed(random_grid(13, 7, 9, 7u + uint32_t(percent), percent));
    expect_listed(random_grid(17, 11, 5, 11u + uint32_t(percent), percent));
    expect_listed(random_grid(8, 8, 8, 5u + uint32_t(percent), percent));
  }
  // Cells other than 1 count as object voxels too.
  VoxelGrid grid = random_grid(21, 6, 6, 3u, 90);
  for (uint8_t& c : grid.cells)
    if (c) c = 7;
  expect_listed(grid);
}

TEST(ObjectVoxels, InteriorVoxelsOfASolidBlock) {
  GridGeometry g;
  g.dims = {20, 10, 10};
  VoxelGrid grid(g);
  for (int z = 2; z < 8; ++z)
    for (int y = 2; y < 8; ++y)
      for (int x = 2; x < 18; ++x) grid.set({x, y, z}, true);
  const ObjectVoxels o(grid);
  ASSERT_EQ(o.size(), std::size_t(16 * 6 * 6));
  std::size_t interior = 0;
  for (uint8_t s : o.surface()) interior += s ? 0 : 1;
  EXPECT_EQ(interior, std::size_t(14 * 4 * 4));
  expect_listed(grid);
}

TEST(ObjectVoxels, EmptyGrids) {
  GridGeometry g;
  g.dims = {9, 3, 2};
  const ObjectVoxels none{VoxelGrid(g)};
  EXPECT_EQ(none.size(), 0u);
  EXPECT_EQ(none.dims(), g.dims);
  EXPECT_EQ(ObjectVoxels().size(), 0u);
  g.dims = {0, 0, 0};
  EXPECT_EQ(ObjectVoxels(VoxelGrid(g)).size(), 0u);
}

}  // namespace
}  // namespace skelform
