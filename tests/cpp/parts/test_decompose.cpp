// Stage 6 tests (§4.4): base part (Eq. 4.5), invalidation/merging at the boundary, turning
// point splits, tiny-part rule, determinism. Skeletons are built by hand on synthetic solids
// so these tests do not depend on thinning; the pipeline tests cover the real chain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "skelform/parts/decompose.h"
#include "skelform/skeleton/surface_radii.h"
#include "test_common.h"

namespace skelform {
namespace {

using test::Point;

// Skeleton graph from polylines given by waypoints; consecutive waypoints are joined by
// 26-connected digital lines; equal voxels are one SV (that is how groups share joints).
// Every polyline becomes one group; turning points are given as waypoint indices.
struct GraphBuilder {
  SkeletonGraph g;
  std::map<Voxel, int> index;

  int sv(const Voxel& v) {
    auto it = index.find(v);
    if (it != index.end()) return it->second;
    const int i = int(g.positions.size());
    g.positions.push_back(v);
    index[v] = i;
    return i;
  }

  void add_path(const std::vector<Point>& way, const std::vector<int>& turning_waypoints = {}) {
    SkeletonGroup grp;
    std::vector<int> waypoint_pos;
    for (std::size_t w = 0; w < way.size(); ++w) {
      const Voxel a{int(std::lround(way[w][0])), int(std::lround(way[w][1])), int(std::lround(way[w][2]))};
      if (w == 0) {
        grp.svs.push_back(sv(a));
        waypoint_pos.push_back(0);
        continue;
      }
      const Voxel p = g.positions[grp.svs.back()];
      const int steps = std::max({std::abs(a[0] - p[0]), std::abs(a[1] - p[1]), std::abs(a[2] - p[2])});
      for (int s = 1; s <= steps; ++s) {
        const Voxel v{int(std::lround(p[0] + double(a[0] - p[0]) * s / steps)),
                      int(std::lround(p[1] + double(a[1] - p[1]) * s / steps)),
                      int(std::lround(p[2] + double(a[2] - p[2]) * s / steps))};
        grp.svs.push_back(sv(v));
      }
      waypoint_pos.push_back(int(grp.svs.size()) - 1);
    }
    for (int t : turning_waypoints) grp.turning_points.push_back(waypoint_pos[t]);
    g.groups.push_back(grp);
  }

  SkeletonGraph build(const GridGeometry& geo) {
    g.geometry = geo;
    std::set<std::pair<int, int>> e;
    for (const auto& grp : g.groups)
      for (std::size_t i = 1; i < grp.svs.size(); ++i)
        e.insert({std::min(grp.svs[i - 1], grp.svs[i]), std::max(grp.svs[i - 1], grp.svs[i])});
    g.edges.assign(e.begin(), e.end());
    std::vector<int> deg(g.positions.size(), 0);
    for (auto& p : g.edges) ++deg[p.first], ++deg[p.second];
    g.kinds.clear();
    for (int d : deg)
      g.kinds.push_back(d == 0 ? SvKind::Orphan : d == 1 ? SvKind::End : d == 2 ? SvKind::Normal : SvKind::Joint);
    for (const auto& grp : g.groups)
      for (int t : grp.turning_points) g.kinds[grp.svs[t]] = SvKind::Peak;
    return g;
  }
};

struct Decomposed {
  SurfaceAssignment surface;
  PartDecomposition parts;
};

Decomposed run(const VoxelGrid& solid, const SkeletonGraph& sk, const DecompositionOptions& o = {}) {
  SurfaceRadiiOptions ro;
  ro.assign_all_object_voxels = true;
  Decomposed d;
  d.surface = assign_surface_voxels(solid, sk.positions, ro);
  d.parts = decompose_parts(solid, sk, d.surface, o);
  return d;
}

int label_at(const VoxelGrid& solid, const PartDecomposition& p, Point x) {
  const Voxel v{int(std::lround(x[0])), int(std::lround(x[1])), int(std::lround(x[2]))};
  EXPECT_TRUE(solid.at(v)) << "sample not in the solid";
  return p.voxel_labels[solid.geometry.index(v)];
}

void check_consistent(const VoxelGrid& solid, const PartDecomposition& p) {
  ASSERT_EQ(p.voxel_labels.size(), solid.cells.size());
  ASSERT_EQ(int(p.part_voxel_counts.size()), p.num_parts);
  ASSERT_EQ(int(p.part_skeletons.size()), p.num_parts);
  std::vector<int64_t> count(p.num_parts, 0);
  for (std::size_t c = 0; c < solid.cells.size(); ++c) {
    if (!solid.cells[c]) {
      ASSERT_EQ(p.voxel_labels[c], -1);
      continue;
    }
    ASSERT_GE(p.voxel_labels[c], 0);
    ASSERT_LT(p.voxel_labels[c], p.num_parts);
    ++count[p.voxel_labels[c]];
  }
  for (int i = 0; i < p.num_parts; ++i) {
    EXPECT_EQ(count[i], p.part_voxel_counts[i]);
    EXPECT_GT(count[i], 0) << "empty part " << i;
  }
}

// Quadruped skeleton as thinning draws it: trunk axis split by the leg joints, the trunk ends
// continuing into tail and neck/head, each leg leaving the axis with a short kink.
SkeletonGraph quadruped_skeleton(const VoxelGrid& solid, const test::QuadrupedLayout& q) {
  GraphBuilder b;
  const Point jh{26, 20, 30}, jf{54, 20, 30};
  b.add_path({jh, jf});                                  // trunk between the leg joints
  b.add_path({jh, {22, 20, 30}, q.tail_a, q.tail_b});    // trunk end + tail
  b.add_path({jf, {58, 20, 30}, q.neck_a, q.head_c});    // trunk end + neck + head
  for (int l = 0; l < 4; ++l) {
    const Point j = l < 2 ? jh : jf;
    b.add_path({j, {q.leg_top[l][0], q.leg_top[l][1], 27}, {q.leg_foot[l][0], q.leg_foot[l][1], 5}}, {1});
  }
  return b.build(solid.geometry);
}

TEST(Decompose, QuadrupedHasSevenParts) {
  const test::QuadrupedLayout q;
  const VoxelGrid solid = test::quadruped_solid(q);
  const SkeletonGraph sk = quadruped_skeleton(solid, q);
  const Decomposed d = run(solid, sk);
  check_consistent(solid, d.parts);
  EXPECT_EQ(d.parts.num_parts, 7);
  EXPECT_EQ(d.parts.base_part, 0);
  const int torso = label_at(solid, d.parts, {40, 20, 30});
  EXPECT_EQ(torso, d.parts.base_part);
  // The trunk is one part from end to end, not split at the leg joints.
  EXPECT_EQ(label_at(solid, d.parts, {20, 20, 30}), torso);
  EXPECT_EQ(label_at(solid, d.parts, {60, 20, 28}), torso);
  EXPECT_EQ(label_at(solid, d.parts, {26, 20, 30}), torso);
  EXPECT_EQ(label_at(solid, d.parts, {54, 20, 24}), torso);  // belly between the front legs
  std::set<int> labels{torso};
  for (int l = 0; l < 4; ++l) labels.insert(label_at(solid, d.parts, {q.leg_top[l][0], q.leg_top[l][1], 14}));
  labels.insert(label_at(solid, d.parts, q.head_c));
  labels.insert(label_at(solid, d.parts, {8, 20, 36}));  // tail middle
  EXPECT_EQ(labels.size(), 7u) << "torso, 4 legs, head, tail must all differ";
  // Feet belong to their legs, the head top to the head.
  for (int l = 0; l < 4; ++l)
    EXPECT_EQ(label_at(solid, d.parts, {q.leg_foot[l][0], q.leg_foot[l][1], 5}),
              label_at(solid, d.parts, {q.leg_top[l][0], q.leg_top[l][1], 14}));
  EXPECT_EQ(label_at(solid, d.parts, {70, 20, 46}), label_at(solid, d.parts, q.head_c));
}

TEST(Decompose, StarBaseIsTheCentre) {
  VoxelGrid solid = test::star_solid();
  GraphBuilder b;
  const Point c{32, 32, 12};
  for (int a = 0; a < 5; ++a) {
    const double t = 2.0 * M_PI * a / 5.0;
    b.add_path({c, {c[0] + 27 * std::cos(t), c[1] + 27 * std::sin(t), c[2]}});
  }
  const SkeletonGraph sk = b.build(solid.geometry);
  const Decomposed d = run(solid, sk);
  check_consistent(solid, d.parts);
  EXPECT_EQ(label_at(solid, d.parts, c), d.parts.base_part);
  EXPECT_EQ(label_at(solid, d.parts, {c[0], c[1] + 5, c[2] + 5}), d.parts.base_part);
  EXPECT_EQ(d.parts.num_parts, 6);
  std::set<int> arms;
  for (int a = 0; a < 5; ++a) {
    const double t = 2.0 * M_PI * a / 5.0;
    const int l = label_at(solid, d.parts, {c[0] + 20 * std::cos(t), c[1] + 20 * std::sin(t), c[2]});
    EXPECT_NE(l, d.parts.base_part) << "arm " << a;
    arms.insert(l);
  }
  EXPECT_EQ(arms.size(), 5u);
}

TEST(Decompose, BaseByWeightedAccumulatedDistance) {
  // A chain thick-thin: a long thick trunk between two joints with short arms is the base
  // even though it is not in the middle of the index order.
  VoxelGrid solid = test::make_grid(90, 40, 30);
  test::fill_capsule(solid, {25, 20, 15}, {65, 20, 15}, 8);
  test::fill_capsule(solid, {25, 20, 15}, {5, 20, 15}, 3);
  test::fill_capsule(solid, {65, 20, 15}, {85, 20, 15}, 3);
  test::fill_capsule(solid, {65, 20, 15}, {65, 38, 15}, 2.5);
  GraphBuilder b;
  b.add_path({{65, 20, 15}, {85, 20, 15}});
  b.add_path({{25, 20, 15}, {5, 20, 15}});
  b.add_path({{65, 20, 15}, {65, 37, 15}});
  b.add_path({{25, 20, 15}, {25, 20, 15}});  // placeholder replaced below
  b.g.groups.pop_back();
  b.add_path({{25, 20, 15}, {65, 20, 15}});
  b.add_path({{25, 20, 15}, {25, 36, 15}});
  test::fill_capsule(solid, {25, 20, 15}, {25, 37, 15}, 2.5);
  const SkeletonGraph sk = b.build(solid.geometry);
  const Decomposed d = run(solid, sk);
  check_consistent(solid, d.parts);
  EXPECT_EQ(label_at(solid, d.parts, {45, 20, 15}), d.parts.base_part);
  EXPECT_EQ(d.parts.num_parts, 5);
}

TEST(Decompose, BentLimbSplitsAtTheBend) {
  VoxelGrid solid = test::make_grid(70, 60, 30);
  test::fill_capsule(solid, {10, 15, 15}, {40, 15, 15}, 8);          // body
  test::fill_capsule(solid, {40, 15, 15}, {60, 15, 15}, 3);          // limb, first segment
  test::fill_capsule(solid, {60, 15, 15}, {60, 50, 15}, 3);          // bent 90 degrees
  test::fill_capsule(solid, {10, 15, 15}, {10, 50, 15}, 3);          // a straight limb
  GraphBuilder b;
  b.add_path({{10, 15, 15}, {40, 15, 15}});
  b.add_path({{40, 15, 15}, {60, 15, 15}, {60, 49, 15}}, {1});
  b.add_path({{10, 15, 15}, {10, 49, 15}});
  b.add_path({{10, 15, 15}, {3, 15, 15}});
  b.add_path({{40, 15, 15}, {47, 15, 15}});
  // Joint at the body's far end with a short stub to make both body ends joints.
  b.g.groups.pop_back();
  const SkeletonGraph sk = b.build(solid.geometry);
  const Decomposed d = run(solid, sk);
  check_consistent(solid, d.parts);
  const int upper = label_at(solid, d.parts, {54, 15, 15});
  const int lower = label_at(solid, d.parts, {60, 35, 15});
  EXPECT_NE(upper, lower);
  EXPECT_NE(upper, d.parts.base_part);
  EXPECT_NE(lower, d.parts.base_part);
  EXPECT_EQ(label_at(solid, d.parts, {10, 40, 15}), label_at(solid, d.parts, {10, 30, 15}));  // straight: one part
  // Both pieces of the bent limb belong to one limb, named by the body-side piece; every other
  // part is its own limb.
  ASSERT_EQ(d.parts.part_limb.size(), std::size_t(d.parts.num_parts));
  EXPECT_EQ(d.parts.part_limb[std::size_t(upper)], upper);
  EXPECT_EQ(d.parts.part_limb[std::size_t(lower)], upper);
  ASSERT_EQ(d.parts.part_parent.size(), std::size_t(d.parts.num_parts));
  EXPECT_EQ(d.parts.part_parent[std::size_t(lower)], upper);
  EXPECT_EQ(d.parts.part_parent[std::size_t(upper)], d.parts.base_part);
  EXPECT_EQ(d.parts.part_parent[std::size_t(d.parts.base_part)], -1);
  for (int p = 0; p < d.parts.num_parts; ++p)
    if (p != lower) EXPECT_EQ(d.parts.part_limb[std::size_t(p)], p) << p;
  DecompositionOptions no_split;
  no_split.split_at_turning_points = false;
  const Decomposed d2 = run(solid, sk, no_split);
  EXPECT_EQ(label_at(solid, d2.parts, {54, 15, 15}), label_at(solid, d2.parts, {60, 35, 15}));
  EXPECT_EQ(d2.parts.num_parts + 1, d.parts.num_parts);
  for (int p = 0; p < d2.parts.num_parts; ++p) EXPECT_EQ(d2.parts.part_limb[std::size_t(p)], p);
}

TEST(Decompose, TinyPartsMergeIntoTheirNeighbour) {
  const test::QuadrupedLayout q;
  const VoxelGrid solid = test::quadruped_solid(q);
  const SkeletonGraph sk = quadruped_skeleton(solid, q);
  DecompositionOptions o;
  o.min_part_fraction = 0.08;  // legs (~5 % each) are now "tiny"
  const Decomposed d = run(solid, sk, o);
  check_consistent(solid, d.parts);
  EXPECT_LT(d.parts.num_parts, 7);
  // The rule counts surface voxels: every surviving part has >= 8 % of them.
  std::vector<int64_t> surf(d.parts.num_parts, 0);
  for (const Voxel& v : d.surface.surface_voxels) ++surf[d.parts.voxel_labels[solid.geometry.index(v)]];
  for (int64_t c : surf) EXPECT_GE(double(c), 0.08 * double(d.surface.surface_voxels.size()));
  EXPECT_EQ(label_at(solid, d.parts, {40, 20, 30}), d.parts.base_part);
}

TEST(Decompose, DeterministicAndSkeletonsConsistent) {
  const test::QuadrupedLayout q;
  const VoxelGrid solid = test::quadruped_solid(q);
  const SkeletonGraph sk = quadruped_skeleton(solid, q);
  const Decomposed a = run(solid, sk), b = run(solid, sk);
  EXPECT_EQ(a.parts.voxel_labels, b.parts.voxel_labels);
  EXPECT_EQ(a.parts.part_skeletons, b.parts.part_skeletons);
  EXPECT_EQ(a.parts.sv_part, b.parts.sv_part);
  ASSERT_EQ(a.parts.sv_part.size(), sk.size());
  for (int p = 0; p < a.parts.num_parts; ++p) {
    EXPECT_FALSE(a.parts.part_skeletons[p].empty()) << "part " << p;
    for (int s : a.parts.part_skeletons[p]) EXPECT_EQ(a.parts.sv_part[s], p);
  }
  // Without the precomputed voxel field the result is the same.
  SurfaceAssignment plain = assign_surface_voxels(solid, sk.positions);
  const PartDecomposition c = decompose_parts(solid, sk, plain);
  EXPECT_EQ(c.voxel_labels, a.parts.voxel_labels);
}

TEST(Decompose, TheFieldIsReadAtObjectVoxelsOnly) {
  // The caller's voxel -> SV field is used in place; what it holds at the background (here
  // SV indices, even out-of-range ones) changes nothing, and a missing entry at an object
  // voxel is repaired from its neighbours as before.
  const test::QuadrupedLayout q;
  const VoxelGrid solid = test::quadruped_solid(q);
  const SkeletonGraph sk = quadruped_skeleton(solid, q);
  const Decomposed a = run(solid, sk);
  SurfaceAssignment noisy = a.surface;
  for (std::size_t c = 0; c < solid.cells.size(); ++c)
    if (!solid.cells[c]) noisy.voxel_sv[c] = int32_t(c % (sk.size() + 3));
  const PartDecomposition b = decompose_parts(solid, sk, noisy);
  EXPECT_EQ(b.voxel_labels, a.parts.voxel_labels);
  EXPECT_EQ(b.sv_part, a.parts.sv_part);
  EXPECT_EQ(b.part_skeletons, a.parts.part_skeletons);
  // One object voxel without an SV takes a neighbour's: every object voxel is still labelled.
  std::size_t first = 0;
  while (!solid.cells[first]) ++first;
  noisy.voxel_sv[first] = -1;
  const PartDecomposition c = decompose_parts(solid, sk, noisy);
  check_consistent(solid, c);
  EXPECT_EQ(c.num_parts, a.parts.num_parts);
}

TEST(Decompose, DegenerateInputs) {
  VoxelGrid solid = test::box_solid();
  // No skeleton: one part.
  SkeletonGraph empty;
  empty.geometry = solid.geometry;
  const PartDecomposition p = decompose_parts(solid, empty, SurfaceAssignment{});
  EXPECT_EQ(p.num_parts, 1);
  EXPECT_EQ(p.part_voxel_counts[0], int64_t(solid.count()));
  // Single group: one part, the base.
  GraphBuilder b;
  b.add_path({{4, 7, 6}, {39, 7, 6}});
  const SkeletonGraph sk = b.build(solid.geometry);
  const Decomposed d = run(solid, sk);
  check_consistent(solid, d.parts);
  EXPECT_EQ(d.parts.num_parts, 1);
  EXPECT_EQ(d.parts.base_part, 0);
  // Empty solid.
  VoxelGrid none = test::make_grid(5, 5, 5);
  const PartDecomposition z = decompose_parts(none, empty, SurfaceAssignment{});
  EXPECT_EQ(z.num_parts, 0);
}

}  // namespace
}  // namespace skelform
