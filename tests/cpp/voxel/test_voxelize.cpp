// Tests of stage 1, mesh voxelization (voxelize.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "skelform/voxel/voxelize.h"
#include "test_common.h"

namespace {

using namespace skelform;
using skelform::test::box_mesh;
using skelform::test::Point;

// Appends mesh b to a.
void append(TriangleMesh& a, const TriangleMesh& b) {
  const int32_t base = int32_t(a.vertices.size() / 3);
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (int32_t i : b.triangulation.triangles) a.triangulation.triangles.push_back(i + base);
  a.triangulation.triangle_face.insert(a.triangulation.triangle_face.end(), b.triangulation.triangle_face.begin(),
                                       b.triangulation.triangle_face.end());
  a.num_faces += b.num_faces;
}

// Drops the two triangles of box face f (box_mesh emits faces in order, 2 triangles each).
TriangleMesh without_face(TriangleMesh m, int f) {
  auto& t = m.triangulation.triangles;
  t.erase(t.begin() + 6 * f, t.begin() + 6 * f + 6);
  auto& tf = m.triangulation.triangle_face;
  tf.erase(tf.begin() + 2 * f, tf.begin() + 2 * f + 2);
  return m;
}

// Icosphere with `levels` subdivisions, projected to radius r around c, outward oriented.
TriangleMesh icosphere(Point c, double r, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2});
      return mid[key] = int(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> nf;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), d = midpoint(tri[2], tri[0]);
      nf.push_back({tri[0], a, d});
      nf.push_back({tri[1], b, a});
      nf.push_back({tri[2], d, b});
      nf.push_back({a, b, d});
    }
    f = nf;
  }
  TriangleMesh m;
  for (const auto& p : v) {
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int a = 0; a < 3; ++a) m.vertices.push_back(c[a] + r * p[a] / n);
  }
  for (const auto& tri : f) {
    m.triangulation.triangles.insert(m.triangulation.triangles.end(), {tri[0], tri[1], tri[2]});
    m.triangulation.triangle_face.push_back(int(m.triangulation.triangle_face.size()));
  }
  m.num_faces = f.size();
  return m;
}

VoxelizeOptions at(int resolution) {
  VoxelizeOptions o;
  o.resolution = resolution;
  return o;
}

int components26(const VoxelGrid& g) {
  VoxelGrid seen(g.geometry);
  int n = 0;
  for (const Voxel& s : g.object_voxels()) {
    if (seen.at(s)) continue;
    ++n;
    std::vector<Voxel> stack{s};
    seen.set(s, true);
    while (!stack.empty()) {
      const Voxel v = stack.back();
      stack.pop_back();
      for (const Voxel& d : neighbour_offsets_26()) {
        const Voxel q{v[0] + d[0], v[1] + d[1], v[2] + d[2]};
        if (g.at(q) && !seen.at(q)) {
          seen.set(q, true);
          stack.push_back(q);
        }
      }
    }
  }
  return n;
}

// Background 6-components (the outside plus any cavities); the grid's border is empty.
int background_components(const VoxelGrid& g) {
  VoxelGrid inv(g.geometry);
  for (std::size_t i = 0; i < g.cells.size(); ++i) inv.cells[i] = !g.cells[i];
  VoxelGrid seen(g.geometry);
  int n = 0;
  for (const Voxel& s : inv.object_voxels()) {
    if (seen.at(s)) continue;
    ++n;
    std::vector<Voxel> stack{s};
    seen.set(s, true);
    while (!stack.empty()) {
      const Voxel v = stack.back();
      stack.pop_back();
      for (const Voxel& d : neighbour_offsets_26()) {
        if (std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]) != 1) continue;
        const Voxel q{v[0] + d[0], v[1] + d[1], v[2] + d[2]};
        if (inv.at(q) && !seen.at(q)) {
          seen.set(q, true);
          stack.push_back(q);
        }
      }
    }
  }
  return n;
}

// Fraction of solid voxels that are not surface voxels: a shell gives ~0, a filled solid a lot.
double interior_fraction(const VoxelGrid& g) {
  std::size_t solid = 0, interior = 0;
  for (const Voxel& v : g.object_voxels()) {
    ++solid;
    interior += !is_surface_voxel(g, v);
  }
  return solid ? double(interior) / double(solid) : 0.0;
}

TEST(VoxelGridGeometry, PlacesTheMeshCentredWithABorder) {
  const TriangleMesh m = box_mesh({1, 2, 3}, {3, 3, 3.5});  // 2 x 1 x 0.5
  VoxelizeOptions o = at(40);
  o.border = 3;
  const GridGeometry g = voxel_grid_geometry(m.view(), o);
  EXPECT_DOUBLE_EQ(g.voxel_size, 2.0 / 40);
  EXPECT_EQ(g.dims[0], 40 + 6);
  EXPECT_EQ(g.dims[1], 20 + 6);
  EXPECT_EQ(g.dims[2], 10 + 6);
  // First cell inside the bounds is centred half a voxel in.
  EXPECT_NEAR(g.world({3, 3, 3})[0], 1.0 + 0.025, 1e-12);
  EXPECT_NEAR(g.world({3, 3, 3})[1], 2.0 + 0.025, 1e-12);
  EXPECT_NEAR(g.world({3, 3, 3})[2], 3.0 + 0.025, 1e-12);
  EXPECT_THROW(voxel_grid_geometry(m.view(), at(15)), InvalidInputError);
}

TEST(Voxelize, ClosedCubeIsExact) {
  const TriangleMesh m = box_mesh({0, 0, 0}, {1, 1, 1});
  const VoxelizeResult r = voxelize_mesh(m.view(), at(20));
  EXPECT_TRUE(r.watertight);
  EXPECT_EQ(r.solid.geometry.dims, (std::array<int, 3>{24, 24, 24}));
  EXPECT_EQ(r.object_voxel_count, 8000u);
  EXPECT_EQ(r.solid.count(), 8000u);
  for (const Voxel& v : r.solid.object_voxels())
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(v[a], 2);
      EXPECT_LE(v[a], 21);
    }
}

TEST(Voxelize, ClosedBoxOfOtherProportionsIsExact) {
  const TriangleMesh m = box_mesh({-1, 0, 5}, {0, 0.5, 5.3});
  const VoxelizeResult r = voxelize_mesh(m.view(), at(20));
  EXPECT_TRUE(r.watertight);
  EXPECT_EQ(r.object_voxel_count, 20u * 10u * 6u);
}

TEST(Voxelize, InvertedOrOverlappingClosedMeshes) {
  // Inverted orientation: still the same solid.
  TriangleMesh inv = box_mesh({0, 0, 0}, {1, 1, 1});
  for (std::size_t t = 0; t < inv.triangulation.triangles.size(); t += 3)
    std::swap(inv.triangulation.triangles[t + 1], inv.triangulation.triangles[t + 2]);
  const VoxelizeResult a = voxelize_mesh(inv.view(), at(20));
  EXPECT_TRUE(a.watertight);
  EXPECT_EQ(a.object_voxel_count, 8000u);
  // Two overlapping closed cubes: their union (not the parity XOR).
  TriangleMesh two = box_mesh({0, 0, 0}, {1, 1, 1});
  append(two, box_mesh({0.5, 0, 0}, {1.5, 1, 1}));
  const VoxelizeResult b = voxelize_mesh(two.view(), at(30));  // voxel = 0.05
  EXPECT_TRUE(b.watertight);
  EXPECT_EQ(b.object_voxel_count, 30u * 20u * 20u);
}

TEST(Voxelize, SphereVolumeWithinThreePercent) {
  const double radius = 1.0;
  const TriangleMesh m = icosphere({0.2, -0.1, 0.3}, radius, 4);
  const VoxelizeResult r = voxelize_mesh(m.view(), at(40));
  EXPECT_TRUE(r.watertight);
  const double h = r.solid.geometry.voxel_size;
  const double volume = double(r.object_voxel_count) * h * h * h;
  const double analytic = 4.0 / 3.0 * M_PI * radius * radius * radius;
  EXPECT_NEAR(volume / analytic, 1.0, 0.03);
  EXPECT_EQ(components26(r.solid), 1);
  EXPECT_EQ(background_components(r.solid), 1);
}

TEST(Voxelize, OpenBoxStillFills) {
  const TriangleMesh m = without_face(box_mesh({0, 0, 0}, {1, 1, 1}), 3);
  const VoxelizeResult r = voxelize_mesh(m.view(), at(20));
  EXPECT_FALSE(r.watertight);
  // The closed cube's 8000 voxels plus at most one shell layer around them.
  EXPECT_GE(r.object_voxel_count, 8000u);
  EXPECT_LE(r.object_voxel_count, 22u * 22u * 22u);
  for (int k = 2; k <= 21; ++k)
    for (int j = 2; j <= 21; ++j)
      for (int i = 2; i <= 21; ++i) ASSERT_TRUE(r.solid.at(i, j, k)) << i << " " << j << " " << k;
  EXPECT_EQ(background_components(r.solid), 1);
  EXPECT_EQ(components26(r.solid), 1);
}

TEST(Voxelize, SoupOfOpenPiecesWithGapsFills) {
  // Each face of the cube a separate piece, slightly shrunk so the edges leave cracks.
  TriangleMesh soup;
  const double e = 0.02;
  soup = without_face(without_face(without_face(box_mesh({e, e, 0}, {1 - e, 1 - e, 1}), 5), 4), 3);
  soup = without_face(without_face(soup, 2), 1);  // keeps face 0 (z = 0)
  TriangleMesh top = without_face(without_face(without_face(box_mesh({e, e, 0}, {1 - e, 1 - e, 1}), 5), 4), 3);
  top = without_face(without_face(top, 2), 0);  // keeps face 1 (z = 1)
  append(soup, top);
  TriangleMesh sides_y = without_face(without_face(without_face(box_mesh({e, 0, e}, {1 - e, 1, 1 - e}), 5), 4), 1);
  sides_y = without_face(sides_y, 0);  // faces 2, 3 (y = 0, y = 1)
  append(soup, sides_y);
  TriangleMesh sides_x = without_face(without_face(without_face(box_mesh({0, e, e}, {1, 1 - e, 1 - e}), 3), 2), 1);
  sides_x = without_face(sides_x, 0);  // faces 4, 5 (x = 0, x = 1)
  append(soup, sides_x);
  const VoxelizeResult r = voxelize_mesh(soup.view(), at(40));
  EXPECT_FALSE(r.watertight);
  EXPECT_TRUE(r.solid.at(21, 21, 21));
  EXPECT_GE(r.object_voxel_count, 40u * 40u * 40u * 9 / 10);
  EXPECT_EQ(background_components(r.solid), 1);
}

TEST(Voxelize, NarrowGapBetweenOpenPiecesStaysOpen) {
  // Two open boxes (bottom face missing) side by side with a 3-voxel gap: the closing must not
  // weld them into one block (crevice release).
  TriangleMesh m = without_face(box_mesh({0, 0, 0}, {1, 3, 3}), 0);
  append(m, without_face(box_mesh({1.3, 0, 0}, {2.3, 3, 3}), 0));
  const VoxelizeResult r = voxelize_mesh(m.view(), at(30));  // voxel 0.1: gap of 3 voxels
  EXPECT_FALSE(r.watertight);
  EXPECT_EQ(components26(r.solid), 2);
  EXPECT_EQ(background_components(r.solid), 1);
  // Both boxes filled.
  const GridGeometry& g = r.solid.geometry;
  auto solid_at = [&](double x, double y, double z) {
    const int i = int(std::lround((x - g.origin[0]) / g.voxel_size)),
              j = int(std::lround((y - g.origin[1]) / g.voxel_size)),
              k = int(std::lround((z - g.origin[2]) / g.voxel_size));
    return r.solid.at(i, j, k);
  };
  EXPECT_TRUE(solid_at(0.5, 1.5, 1.5));
  EXPECT_TRUE(solid_at(1.8, 1.5, 1.5));
  EXPECT_FALSE(solid_at(1.15, 1.5, 1.5));
}

TEST(Voxelize, TwoDisjointCubesAreTwoComponents) {
  TriangleMesh m = box_mesh({0, 0, 0}, {1, 1, 1});
  append(m, box_mesh({2, 0, 0}, {3, 1, 1}));
  const VoxelizeResult r = voxelize_mesh(m.view(), at(30));
  EXPECT_TRUE(r.watertight);
  EXPECT_EQ(components26(r.solid), 2);
  EXPECT_EQ(r.object_voxel_count, 2u * 1000u);
  // Same with both cubes open.
  TriangleMesh open = without_face(box_mesh({0, 0, 0}, {1, 1, 1}), 2);
  append(open, without_face(box_mesh({2, 0, 0}, {3, 1, 1}), 3));
  const VoxelizeResult o = voxelize_mesh(open.view(), at(30));
  EXPECT_FALSE(o.watertight);
  EXPECT_EQ(components26(o.solid), 2);
}

TEST(Voxelize, FlatAndSingleTriangleMeshesGiveTheirShell) {
  TriangleMesh tri;
  tri.vertices = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  tri.triangulation.triangles = {0, 1, 2};
  tri.triangulation.triangle_face = {0};
  tri.num_faces = 1;
  const VoxelizeResult a = voxelize_mesh(tri.view(), at(16));
  EXPECT_FALSE(a.watertight);
  EXPECT_GE(a.object_voxel_count, 16u * 17u / 2u);
  EXPECT_EQ(a.solid.count(), a.object_voxel_count);
  // Closed by the edge test (both sides) but flat: falls back to the shell.
  TriangleMesh two = tri;
  two.triangulation.triangles = {0, 1, 2, 0, 2, 1};
  two.triangulation.triangle_face = {0, 1};
  const VoxelizeResult b = voxelize_mesh(two.view(), at(16));
  EXPECT_FALSE(b.watertight);
  EXPECT_GT(b.object_voxel_count, 0u);
}

TEST(Voxelize, BadInputThrows) {
  TriangleMesh ok = box_mesh({0, 0, 0}, {1, 1, 1});
  TriangleMesh empty;
  EXPECT_THROW(voxelize_mesh(empty.view(), at(20)), InvalidInputError);
  TriangleMesh no_faces = ok;
  no_faces.triangulation.triangles.clear();
  EXPECT_THROW(voxelize_mesh(no_faces.view(), at(20)), InvalidInputError);
  TriangleMesh nan = ok;
  nan.vertices[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(voxelize_mesh(nan.view(), at(20)), InvalidInputError);
  TriangleMesh bad_index = ok;
  bad_index.triangulation.triangles[5] = 8;
  EXPECT_THROW(voxelize_mesh(bad_index.view(), at(20)), InvalidInputError);
  bad_index.triangulation.triangles[5] = -1;
  EXPECT_THROW(voxelize_mesh(bad_index.view(), at(20)), InvalidInputError);
  TriangleMesh degenerate = ok;
  for (std::size_t t = 0; t < degenerate.triangulation.triangles.size(); t += 3)
    degenerate.triangulation.triangles[t + 1] = degenerate.triangulation.triangles[t];
  EXPECT_THROW(voxelize_mesh(degenerate.view(), at(20)), InvalidInputError);
  EXPECT_THROW(voxelize_mesh(ok.view(), at(8)), InvalidInputError);
  EXPECT_THROW(voxelize_mesh(ok.view(), at(1000)), InvalidInputError);
  try {
    voxelize_mesh(ok.view(), at(1000));
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("16..512"), std::string::npos) << e.what();
  }
  VoxelizeOptions neg = at(20);
  neg.border = -1;
  EXPECT_THROW(voxelize_mesh(ok.view(), neg), InvalidInputError);
  EXPECT_NO_THROW(voxelize_mesh(ok.view(), at(16)));
  const TriangleMesh rod = box_mesh({0, 0, 0}, {1, 0.02, 0.02});
  EXPECT_NO_THROW(voxelize_mesh(rod.view(), at(512)));
}

TEST(Voxelize, MemoryLimit) {
  VoxelizeOptions o = at(64);
  o.memory_limit_bytes = 10000;
  const TriangleMesh closed = box_mesh({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(voxelize_mesh(closed.view(), o), ResourceLimitError);
  const TriangleMesh open = without_face(closed, 1);
  EXPECT_THROW(voxelize_mesh(open.view(), o), ResourceLimitError);
  o.memory_limit_bytes = std::size_t(64) << 20;
  EXPECT_NO_THROW(voxelize_mesh(open.view(), o));
}

TEST(Voxelize, CancelAndProgress) {
  CancelToken token;
  token.cancel();
  Progress p;
  p.cancel = &token;
  const TriangleMesh closed = box_mesh({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(voxelize_mesh(closed.view(), at(20), p), CancelledError);
  EXPECT_THROW(voxelize_mesh(without_face(closed, 0).view(), at(20), p), CancelledError);
  // Cancel in the middle of the open path.
  CancelToken mid;
  Progress q;
  q.cancel = &mid;
  q.callback = [&](const std::string&, double f) {
    if (f >= 0.3) mid.cancel();
  };
  EXPECT_THROW(voxelize_mesh(without_face(closed, 0).view(), at(40), q), CancelledError);
  // Progress reports one stage with non-decreasing fractions ending at 1.
  std::vector<double> seen;
  Progress r;
  r.callback = [&](const std::string& stage, double f) {
    EXPECT_EQ(stage, "voxelize");
    seen.push_back(f);
  };
  voxelize_mesh(without_face(closed, 0).view(), at(20), r);
  ASSERT_GE(seen.size(), 3u);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  EXPECT_EQ(seen.back(), 1.0);
}

TEST(Voxelize, Deterministic) {
  TriangleMesh m = without_face(icosphere({0, 0, 0}, 1, 3), 0);
  append(m, without_face(box_mesh({0.5, 0.5, 0.5}, {1.6, 1.2, 1.1}), 2));
  const VoxelizeResult a = voxelize_mesh(m.view(), at(48)), b = voxelize_mesh(m.view(), at(48));
  EXPECT_EQ(a.solid.cells, b.solid.cells);
  const TriangleMesh s = icosphere({0, 0, 0}, 1, 3);
  EXPECT_EQ(voxelize_mesh(s.view(), at(48)).solid.cells, voxelize_mesh(s.view(), at(48)).solid.cells);
}

// ---- shared test meshes: every robustness mesh gives a filled solid -------------------------

class RobustnessMeshes : public ::testing::TestWithParam<const char*> {};

TEST_P(RobustnessMeshes, GiveAFilledSolid) {
  const std::string path = skelform::test::shared_data(std::string("robustness/") + GetParam());
  SKIP_IF_NO_SHARED_DATA(path);
  const TriangleMesh m = skelform::test::load_test_mesh(path);
  const VoxelizeResult r = voxelize_mesh(m.view(), at(48));
  EXPECT_GT(r.object_voxel_count, 500u);
  EXPECT_EQ(r.solid.count(), r.object_voxel_count);
  // A shell would have almost no interior voxels; a filled 48^3 solid has many.
  EXPECT_GT(interior_fraction(r.solid), 0.15) << GetParam();
  // Nothing touches the grid edge: the shell (centres within 0.87 voxel of the surface) may
  // reach one cell into the 2-cell border, never the outer layer.
  const auto& d = r.solid.geometry.dims;
  for (const Voxel& v : r.solid.object_voxels())
    for (int a = 0; a < 3; ++a) {
      ASSERT_GE(v[a], 1);
      ASSERT_LT(v[a], d[a] - 1);
    }
}

INSTANTIATE_TEST_SUITE_P(Shared, RobustnessMeshes,
                         ::testing::Values("1347_ori.obj", "8210_ori.obj", "horse-gallop.obj", "ogre.obj",
                                           "smith_ori.obj", "stanford-bunny.obj", "suzanne.obj", "teapot.obj",
                                           "truck.obj"));

TEST(Voxelize, OpenTeapotAndBunnyAreFilledAtTheirCentre) {
  for (const char* name : {"robustness/teapot.obj", "robustness/stanford-bunny.obj"}) {
    const std::string path = skelform::test::shared_data(name);
    SKIP_IF_NO_SHARED_DATA(path);
    const TriangleMesh m = skelform::test::load_test_mesh(path);
    const VoxelizeResult r = voxelize_mesh(m.view(), at(64));
    EXPECT_FALSE(r.watertight) << name;
    const auto& d = r.solid.geometry.dims;
    EXPECT_TRUE(r.solid.at(d[0] / 2, d[1] / 2, d[2] / 2)) << name;
    EXPECT_EQ(background_components(r.solid), 1) << name;
  }
}

TEST(Voxelize, ClosedPsbMeshesTakeTheExactPath) {
  for (const char* name : {"psb/Human/1.off", "psb/FourLeg/381.off", "psb/Airplane/61.off"}) {
    const std::string path = skelform::test::shared_data(name);
    SKIP_IF_NO_SHARED_DATA(path);
    const TriangleMesh m = skelform::test::load_test_mesh(path);
    const VoxelizeResult r = voxelize_mesh(m.view(), at(80));
    EXPECT_TRUE(r.watertight) << name;
    EXPECT_EQ(components26(r.solid), 1) << name;
    EXPECT_EQ(background_components(r.solid), 1) << name;
  }
}

TEST(VoxelGridSweep, ObjectCellsInLinearOrderWithTheirVoxels) {
  // for_each_object_cell skips background eight cells at a time: it must still visit exactly
  // the object cells, in linear order, with their voxels, for rows whose width is not a
  // multiple of 8, and only the z slices asked for.
  GridGeometry geo;
  geo.dims = {21, 5, 4};
  VoxelGrid g(geo);
  for (std::size_t c = 0; c < g.cells.size(); ++c) g.cells[c] = (c * 7 + c / 13) % 11 == 0 || c % 21 == 20;
  std::vector<std::size_t> expected, visited;
  for_each_cell(geo, [&](std::size_t c, const Voxel& v) {
    if (g.cells[c] && v[2] >= 1 && v[2] < 3) expected.push_back(c);
  });
  for_each_object_cell(g, 1, 3, [&](std::size_t c, const Voxel& v) {
    EXPECT_EQ(geo.index(v), c);
    visited.push_back(c);
  });
  EXPECT_EQ(visited, expected);
  std::size_t all = 0;
  for_each_object_cell(g, [&](std::size_t, const Voxel&) { ++all; });
  EXPECT_EQ(all, g.count());
}

TEST(VoxelGridSweep, ObjectRowsWithTheirFirstAndLastObjectCells) {
  // for_each_object_row skips background from both ends of a row eight cells at a time: rows
  // of 5, 8, 19 and 33 cells, with object cells at either end, in one cell only or nowhere.
  for (int nx : {5, 8, 19, 33}) {
    GridGeometry geo;
    geo.dims = {nx, 6, 3};
    VoxelGrid g(geo);
    for (std::size_t c = 0; c < g.cells.size(); ++c) g.cells[c] = (c * 5 + c / 7) % 13 == 0 || c % std::size_t(nx) == 0;
    for (int x = 0; x < nx; ++x) g.cells[geo.index(x, 2, 1)] = 0;  // an empty row
    g.cells[geo.index(nx - 1, 3, 1)] = 1;
    struct Row {
      std::size_t row;
      int y, z, x0, x1;
      bool operator==(const Row& o) const { return row == o.row && y == o.y && z == o.z && x0 == o.x0 && x1 == o.x1; }
    };
    std::vector<Row> expected, visited;
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 6; ++y) {
        int x0 = -1, x1 = -1;
        for (int x = 0; x < nx; ++x)
          if (g.cells[geo.index(x, y, z)]) {
            if (x0 < 0) x0 = x;
            x1 = x;
          }
        if (x0 >= 0) expected.push_back({geo.index(0, y, z), y, z, x0, x1});
      }
    for_each_object_row(g, 0, 3, [&](std::size_t row, int y, int z, int x0, int x1) {
      visited.push_back({row, y, z, x0, x1});
    });
    EXPECT_TRUE(visited == expected) << nx;
  }
}

}  // namespace
