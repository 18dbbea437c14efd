// Stage 7 (§3.2.2): PCA frames, slices and body measurements on procedural meshes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/thumbnail/measure_parts.h"
#include "thumbnail_test_util.h"

using namespace skelform;
using namespace skelform::test;

namespace {

P3 axis_of(const PartFrame& f) { return {f.rotation[0][0], f.rotation[1][0], f.rotation[2][0]}; }

double det(const PartFrame& f) {
  const auto& m = f.rotation;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

}  // namespace

TEST(MeasureParts, TiltedCylinderFrameAndRadii) {
  TestMesh m;
  const P3 a{3, -2, 1}, dir = unit3({1, 2, 0.5});
  const P3 b = add3(a, mul3(dir, 60));
  add_frustum(m, a, b, 10, 10, 0);
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_EQ(s.parts.size(), 1u);
  const PartShape& p = s.parts[0];
  EXPECT_EQ(p.id, 0);
  // First principal axis along the cylinder, sign rule: largest component (y) positive.
  const P3 ax = axis_of(p.frame);
  EXPECT_GT(dot3(ax, dir), 0.999);
  EXPECT_GT(ax[1], 0);
  EXPECT_NEAR(det(p.frame), 1.0, 1e-3);
  // Extent = the length; slices about one voxel apart.
  EXPECT_NEAR(p.x_max - p.x_min, 60.0, 0.3);
  EXPECT_GE(p.slices.size(), 58u);
  EXPECT_LE(p.slices.size(), 62u);
  // Every slice, the end slices with their cap included: centre on the axis, radius 10.
  // (Without the cap weighting the end slices' RW would fall towards 0.42 * 10.)
  for (const BodySlice& sl : p.slices) {
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    EXPECT_NEAR(r[0], 10.0, 0.3) << "slice x=" << sl.x;
    EXPECT_NEAR(r[1], 10.0, 0.3) << "slice x=" << sl.x;
    EXPECT_NEAR(sl.cy, 0.0, 0.2);
    EXPECT_NEAR(sl.cz, 0.0, 0.2);
    ASSERT_EQ(sl.profile.size(), 8u);
    for (double pr : sl.profile) EXPECT_NEAR(pr, 10.0, 0.3);
  }
  // Frame origin = centroid of the surface = middle of the axis.
  const P3 mid = add3(a, mul3(dir, 30));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p.frame.origin[std::size_t(c)], mid[std::size_t(c)], 0.2);
}

TEST(MeasureParts, ConeRadiiFallLinearly) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 0, 40}, 12, 2, 0);
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_EQ(s.parts.size(), 1u);
  const PartShape& p = s.parts[0];
  // Local X is +z (sign rule), so the radius falls from 12 at x_min to 2 at x_max.
  for (const BodySlice& sl : p.slices) {
    const double t = (sl.x - p.x_min) / (p.x_max - p.x_min);
    const double truth = 12.0 + t * (2.0 - 12.0);
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    EXPECT_NEAR(r[0], truth, 0.05 * truth + 0.15) << "x=" << sl.x;
    EXPECT_NEAR(r[1], truth, 0.05 * truth + 0.15) << "x=" << sl.x;
  }
}

TEST(MeasureParts, EllipticSectionInvertsExactly) {
  // An elliptic cylinder 8 x 4: the arc-length weighting plus the inversion give the semi-axes.
  TestMesh m;
  const int around = 128, along = 20;
  for (int k = 0; k <= along; ++k)
    for (int j = 0; j < around; ++j) {
      const double phi = 2 * M_PI * j / around;
      m.vertices.insert(m.vertices.end(), {50.0 * k / along, 8 * std::cos(phi), 4 * std::sin(phi)});
    }
  for (int k = 0; k < along; ++k)
    for (int j = 0; j < around; ++j) {
      const int jn = (j + 1) % around;
      const int32_t p0 = k * around + j, p1 = k * around + jn, q0 = p0 + around, q1 = p1 + around;
      m.triangles.insert(m.triangles.end(), {p0, q1, p1, p0, q0, q1});
      m.labels.insert(m.labels.end(), {3, 3});
    }
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_EQ(s.parts.size(), 1u);
  EXPECT_EQ(s.parts[0].id, 3);
  for (const BodySlice& sl : s.parts[0].slices) {
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    EXPECT_NEAR(std::max(r[0], r[1]), 8.0, 0.25);
    EXPECT_NEAR(std::min(r[0], r[1]), 4.0, 0.15);
  }
}

TEST(MeasureParts, PartsColoursAndSkeletons) {
  TestMesh m = stick_figure();
  std::vector<std::vector<std::array<double, 3>>> skel(6);
  skel[2] = {{5, 0, 27}, {22, 0, 18}};
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0, skel, /*base_part=*/0);
  ASSERT_EQ(s.parts.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.parts[std::size_t(i)].id, i);
  EXPECT_EQ(s.parts[0].color, part_palette_color(0));  // base part red
  EXPECT_NE(s.parts[1].color, s.parts[2].color);
  EXPECT_EQ(s.parts[2].skeleton.size(), 2u);
  EXPECT_TRUE(s.parts[0].skeleton.empty());
  EXPECT_EQ(s.mesh_hash.size(), 16u);
  EXPECT_GT(s.quantum, 0.0);
  // Small parts still get their minimum number of samples.
  for (const auto& p : s.parts) EXPECT_GE(p.samples, 1500);
}

TEST(MeasureParts, Deterministic) {
  TestMesh m = stick_figure();
  const ShapeDescriptor a = measure_parts(m.view(), m.labels, 1.0);
  const ShapeDescriptor b = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_EQ(a.parts.size(), b.parts.size());
  for (std::size_t p = 0; p < a.parts.size(); ++p) {
    ASSERT_EQ(a.parts[p].slices.size(), b.parts[p].slices.size());
    for (std::size_t i = 0; i < a.parts[p].slices.size(); ++i) {
      EXPECT_EQ(a.parts[p].slices[i].rw, b.parts[p].slices[i].rw);
      EXPECT_EQ(a.parts[p].slices[i].cy, b.parts[p].slices[i].cy);
    }
  }
  // A different seed samples differently (the seed is really used).
  MeasureOptions o;
  o.seed = 7;
  const ShapeDescriptor c = measure_parts(m.view(), m.labels, 1.0, {}, -1, o);
  // (Compared over all slices and fields: the conic fit of the radii is exact enough on this
  // 64-gon that a single slice's rw can agree to the quantum.)
  bool differs = false;
  for (std::size_t i = 0; i < a.parts[0].slices.size() && i < c.parts[0].slices.size(); ++i) {
    const BodySlice &s = a.parts[0].slices[i], &t = c.parts[0].slices[i];
    differs = differs || s.samples != t.samples || s.rw != t.rw || s.cy != t.cy || s.profile != t.profile;
  }
  EXPECT_TRUE(differs);
}

TEST(MeasureParts, RejectsBadInput) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 0, 10}, 2, 2, 0);
  EXPECT_THROW(measure_parts(m.view(), std::vector<int32_t>(3, 0), 1.0), InvalidInputError);
  EXPECT_THROW(measure_parts(m.view(), m.labels, 0.0), InvalidInputError);
  EXPECT_THROW(measure_parts(m.view(), m.labels, std::nan("")), InvalidInputError);
  std::vector<int32_t> none(m.labels.size(), -1);
  EXPECT_THROW(measure_parts(m.view(), none, 1.0), InvalidInputError);
  MeasureOptions o;
  o.profile_sectors = 2;
  EXPECT_THROW(measure_parts(m.view(), m.labels, 1.0, {}, -1, o), InvalidInputError);
  EXPECT_THROW(measure_parts(MeshView{}, {}, 1.0), InvalidInputError);
}

TEST(MeasureParts, MaxSamplesCapsTheWork) {
  TestMesh m;
  add_frustum(m, {0, 0, 0}, {0, 0, 200}, 40, 40, 0);
  MeasureOptions o;
  o.max_samples = 20000;
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0, {}, -1, o);
  EXPECT_LE(s.parts[0].samples, 21000);
}

TEST(MeasureParts, PartialRingsAtAnEndContinueTheFullSlice) {
  // A tube of radius 10 along +x (x 0..60), and beyond it (x 60..66) only the half z >= 0 of
  // the tube: the cross-section a part keeps where its junction with another part cuts it
  // obliquely (docs/thumbnails.md, "Junction ends"). Those end slices hold half a ring; clamped
  // to their samples' box they would be a flat ellipse at z = 5 (a slab sticking out of the
  // proxy); as partial end slices they continue the last full slice instead.
  TestMesh m;
  const int around = 96;
  auto ring_strip = [&](double x0, double x1, int steps, int arc) {  // arc = number of quads around
    const int32_t base = int32_t(m.vertices.size() / 3);
    const int cols = arc == around ? around : arc + 1;
    for (int k = 0; k <= steps; ++k)
      for (int j = 0; j < cols; ++j) {
        const double phi = 2 * M_PI * j / around;
        m.vertices.insert(m.vertices.end(), {x0 + (x1 - x0) * k / steps, 10 * std::cos(phi), 10 * std::sin(phi)});
      }
    for (int k = 0; k < steps; ++k)
      for (int j = 0; j < arc; ++j) {
        const int jn = arc == around ? (j + 1) % around : j + 1;
        const int32_t p0 = base + k * cols + j, p1 = base + k * cols + jn, q0 = p0 + cols, q1 = p1 + cols;
        m.triangles.insert(m.triangles.end(), {p0, q1, p1, p0, q0, q1});
        m.labels.insert(m.labels.end(), {0, 0});
      }
  };
  ring_strip(0, 60, 30, around);
  ring_strip(60, 66, 3, around / 2);
  const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
  ASSERT_EQ(s.parts.size(), 1u);
  const PartShape& p = s.parts[0];
  ASSERT_GT(p.slices.size(), 60u);
  int continued = 0;
  for (const BodySlice& sl : p.slices) {
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    // The slicing axis is along the tube; its local y/z are some rotation of world y/z, so
    // check the centre's distance from the axis and the two semi-axes.
    EXPECT_LT(std::hypot(sl.cy, sl.cz), 1.5) << "slice x=" << sl.x;
    EXPECT_NEAR(r[0], 10.0, 1.0) << "slice x=" << sl.x;
    EXPECT_NEAR(r[1], 10.0, 1.0) << "slice x=" << sl.x;
    continued += sl.samples == 0 ? 1 : 0;
  }
  EXPECT_GE(continued, 4);  // the half-ring slices (about 6) were continued, not measured
}

TEST(MeasureParts, DetachedClumpOfAPartIsNotMeasured) {
  // A tube (radius 5, length 40) whose label also covers a small closed piece 15 voxels beyond
  // its end and 12 to the side (1.8 % of its area): a few faces far from a part that took its
  // label (docs/thumbnails.md, "Detached clumps"). Measured with it, the part's extent ran out to
  // the piece and the empty slices between them were interpolated towards it: a spike.
  auto tube_with = [](P3 a, P3 b, double r) {
    TestMesh m;
    add_frustum(m, {0, 0, 0}, {0, 0, 40}, 5, 5, 0);
    add_frustum(m, a, b, r, r, 0, 16, 4);
    return m;
  };
  {
    const TestMesh m = tube_with({0, 12, 54}, {0, 12, 57}, 1.0);
    const ShapeDescriptor s = measure_parts(m.view(), m.labels, 1.0);
    ASSERT_EQ(s.parts.size(), 1u);
    const PartShape& p = s.parts[0];
    EXPECT_NEAR(p.x_max - p.x_min, 40.0, 0.5);
    EXPECT_GT(std::abs(axis_of(p.frame)[2]), 0.9999);
    for (const BodySlice& sl : p.slices) {
      const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
      EXPECT_NEAR(r[0], 5.0, 0.3) << "slice x=" << sl.x;
      EXPECT_NEAR(r[1], 5.0, 0.3) << "slice x=" << sl.x;
      EXPECT_LT(std::hypot(sl.cy, sl.cz), 0.3) << "slice x=" << sl.x;
    }
  }
  {  // Near the part (2 voxels beyond its end, under max(3 voxels, 2 radii)): measured.
    const TestMesh m = tube_with({0, 0, 42}, {0, 0, 45}, 1.0);
    const PartShape p = measure_parts(m.view(), m.labels, 1.0).parts.at(0);
    EXPECT_GT(p.x_max - p.x_min, 44.5);
  }
  {  // Far, but a fifth of the part (a part in two pieces): measured.
    const TestMesh m = tube_with({0, 40, 0}, {0, 40, 15}, 5.0);
    const PartShape p = measure_parts(m.view(), m.labels, 1.0).parts.at(0);
    double y_min = 1e9, y_max = -1e9;
    for (const BodySlice& sl : p.slices) {
      const auto w = p.frame.to_world(sl.x, sl.cy, sl.cz);
      y_min = std::min(y_min, w[1]);
      y_max = std::max(y_max, w[1]);
    }
    EXPECT_GT(y_max - y_min, 30.0);
  }
}
