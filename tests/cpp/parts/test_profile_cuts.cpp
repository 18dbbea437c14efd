// Profile cuts (skelform/parts/profile_cuts.h): a solid of revolution is cut where its radius
// profile turns concave (a neck on a body, a waist); a smooth or tapering one, and a bent
// skeleton, are not. A slice's area is the 8-connected flood of its digital plane, however
// ragged the section.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <utility>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/parts/profile_cuts.h"

namespace skelform {
namespace {

// A solid of revolution about the x axis of a 64 x 40 x 40 grid: radius(x) for x in [4, 60),
// all of it part 0; the skeleton is its axis.
struct Revolution {
  VoxelGrid solid;
  std::vector<int32_t> label;
  std::vector<Voxel> axis;
};

Revolution revolution(const std::function<double(int)>& radius) {
  GridGeometry g;
  g.dims = {64, 40, 40};
  Revolution r{VoxelGrid(g), std::vector<int32_t>(g.size(), -1), {}};
  for (int z = 0; z < 40; ++z)
    for (int y = 0; y < 40; ++y)
      for (int x = 4; x < 60; ++x)
        if (std::hypot(y - 20.0, z - 20.0) <= radius(x)) {
          r.solid.set({x, y, z}, true);
          r.label[g.index(x, y, z)] = 0;
        }
  for (int x = 6; x < 58; ++x) r.axis.push_back({x, 20, 20});
  return r;
}

// The radius of the slice through polyline[i]: the definition (header) by a flood one column
// at a time, the reference the scanline fill must match.
double flooded_radius(const VoxelGrid& solid, const std::vector<int32_t>& label, int part,
                      const std::vector<Voxel>& pl, int i, int cap) {
  const int n = int(pl.size());
  const int a = std::max(0, i - 2), b = std::min(n - 1, i + 2);
  std::array<double, 3> t{double(pl[b][0] - pl[a][0]), double(pl[b][1] - pl[a][1]), double(pl[b][2] - pl[a][2])};
  const double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  for (double& x : t) x /= len;
  int d = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(t[k]) > std::fabs(t[d])) d = k;
  const int u = (d + 1) % 3, v = (d + 2) % 3;
  auto in = [&](int du, int dv) {
    Voxel q = pl[i];
    q[u] += du;
    q[v] += dv;
    q[d] += int(std::lround(-(t[u] * du + t[v] * dv) / t[d]));
    return solid.geometry.contains(q[0], q[1], q[2]) && solid.at(q) && label[solid.geometry.index(q)] == part;
  };
  if (!in(0, 0)) return 0.0;
  std::vector<char> seen(std::size_t(2 * cap + 1) * (2 * cap + 1), 0);
  std::deque<std::pair<int, int>> queue{{0, 0}};
  seen[std::size_t(cap) * (2 * cap + 1) + cap] = 1;
  int64_t count = 0;
  while (!queue.empty()) {
    const auto [du, dv] = queue.front();
    queue.pop_front();
    ++count;
    for (int da = -1; da <= 1; ++da)
      for (int db = -1; db <= 1; ++db) {
        const int nu = du + da, nv = dv + db;
        if (nu * nu + nv * nv > cap * cap) continue;
        char& s = seen[std::size_t(nu + cap) * (2 * cap + 1) + std::size_t(nv + cap)];
        if (s) continue;
        s = 1;
        if (in(nu, nv)) queue.push_back({nu, nv});
      }
  }
  return std::sqrt(double(count) / std::fabs(t[d]) / 3.14159265358979323846);
}

TEST(ProfileCuts, ASliceIsTheFloodOfItsDigitalPlaneOnARaggedSection) {
  // A random solid (half its cells; two parts) sliced along an oblique, wandering polyline:
  // sections with holes, bays and pieces joined at corners only.
  GridGeometry g;
  g.dims = {40, 36, 32};
  VoxelGrid solid(g);
  std::vector<int32_t> label(g.size(), -1);
  uint32_t state = 12345u;
  for (std::size_t c = 0; c < g.size(); ++c) {
    state = state * 1664525u + 1013904223u;
    if ((state >> 8) % 100 < 55) {
      solid.cells[c] = 1;
      label[c] = (state >> 20) % 7 == 0 ? 1 : 0;
    }
  }
  std::vector<Voxel> pl;
  for (int i = 0; i < 24; ++i) pl.push_back({6 + i, 8 + i / 2 + (i % 3), 10 + (i * 2) / 3});
  ProfileCutOptions o;
  o.max_slice_radius = 9;
  const ProfileCuts pc = find_profile_cuts(solid, label, 0, pl, o);
  ASSERT_EQ(pc.radius.size(), pl.size());
  int nonzero = 0;
  for (int i = 0; i < int(pl.size()); ++i) {
    EXPECT_DOUBLE_EQ(pc.radius[i], flooded_radius(solid, label, 0, pl, i, 9)) << i;
    nonzero += pc.radius[i] > 0;
  }
  EXPECT_GT(nonzero, 8);
}

TEST(ProfileCuts, ABodyWithANeckIsCutWhereTheNeckLeaves) {
  // Body radius 14 up to x = 36, then a neck of radius 5: the concave corner is at the foot of
  // the step, where the neck starts.
  const Revolution r = revolution([](int x) { return x < 36 ? 14.0 : 5.0; });
  const ProfileCuts pc = find_profile_cuts(r.solid, r.label, 0, r.axis);
  ASSERT_EQ(pc.cuts.size(), 1u);
  EXPECT_NEAR(r.axis[pc.cuts[0]][0], 36, 3);
  EXPECT_NEAR(pc.radius[5], 14.0, 1.0);   // the slice of a disc of radius 14 reads 14
  EXPECT_NEAR(pc.radius[45], 5.0, 0.8);
}

TEST(ProfileCuts, NoCutWhereABranchJoins) {
  // The same neck, but another part joins the skeleton at the step (a handle's root): no cut
  // within the slice radius of it; one 20 SVs away still counts.
  const Revolution r = revolution([](int x) { return x < 36 ? 14.0 : 5.0; });
  std::vector<char> attached(r.axis.size(), 0);
  attached[36 - 6] = 1;
  EXPECT_TRUE(find_profile_cuts(r.solid, r.label, 0, r.axis, ProfileCutOptions{}, attached).cuts.empty());
  std::fill(attached.begin(), attached.end(), 0);
  attached[50 - 6] = 1;
  EXPECT_EQ(find_profile_cuts(r.solid, r.label, 0, r.axis, ProfileCutOptions{}, attached).cuts.size(), 1u);
}

TEST(ProfileCuts, AWaistIsCut) {
  // Two bulbs (radius 13) joined by a waist of radius 6 with straight flanks.
  const Revolution r = revolution([](int x) { return 6.0 + std::min(7.0, std::abs(x - 32) * 0.9); });
  const ProfileCuts pc = find_profile_cuts(r.solid, r.label, 0, r.axis);
  ASSERT_EQ(pc.cuts.size(), 1u);
  EXPECT_NEAR(r.axis[pc.cuts[0]][0], 32, 2);
}

TEST(ProfileCuts, ASmoothEggAndATaperAreNotCut) {
  const Revolution egg = revolution([](int x) { return 4.0 + 10.0 * std::sin((x - 2) / 60.0 * M_PI); });
  EXPECT_TRUE(find_profile_cuts(egg.solid, egg.label, 0, egg.axis).cuts.empty());
  const Revolution cone = revolution([](int x) { return 14.0 - 0.15 * x; });
  EXPECT_TRUE(find_profile_cuts(cone.solid, cone.label, 0, cone.axis).cuts.empty());
}

TEST(ProfileCuts, TheRuleOffProposesNothing) {
  const Revolution r = revolution([](int x) { return x < 36 ? 14.0 : 5.0; });
  ProfileCutOptions off;
  off.kink_deg = 0.0;
  EXPECT_TRUE(find_profile_cuts(r.solid, r.label, 0, r.axis, off).cuts.empty());
}

TEST(ProfileCuts, OnlyThePartsOwnVoxelsCount) {
  // The neck's voxels belong to another part: the profile of part 0 ends at the body.
  Revolution r = revolution([](int x) { return x < 36 ? 14.0 : 5.0; });
  for (std::size_t c = 0; c < r.label.size(); ++c)
    if (r.label[c] == 0 && r.solid.geometry.voxel(c)[0] >= 36) r.label[c] = 1;
  const ProfileCuts pc = find_profile_cuts(r.solid, r.label, 0, r.axis);
  EXPECT_EQ(pc.radius[40], 0.0);
}

TEST(ProfileCuts, NoCutAtABendOfTheSkeleton) {
  // A profile with a concave corner at SV 20, but the skeleton turns by 90 degrees there.
  std::vector<double> radius(40), arc(40);
  for (int i = 0; i < 40; ++i) radius[i] = i < 20 ? 5.0 : 5.0 + (i - 20), arc[i] = i;
  ProfileCuts pc;
  cut_profile(radius, arc, {}, ProfileCutOptions{}, pc);
  ASSERT_EQ(pc.cuts.size(), 1u);
  EXPECT_EQ(pc.cuts[0], 20);
  EXPECT_GT(pc.turn_deg[20], 40.0);
  std::vector<char> straight(40, 1);
  for (int i = 15; i < 25; ++i) straight[i] = 0;
  cut_profile(radius, arc, straight, ProfileCutOptions{}, pc);
  EXPECT_TRUE(pc.cuts.empty());
}

TEST(ProfileCuts, PiecesAreNeverShorterThanTheMinimum) {
  // Concave corners at 2 and 10 and 37 of 40 SVs: only the one at 10 leaves both pieces long.
  std::vector<double> radius(40), arc(40);
  for (int i = 0; i < 40; ++i) arc[i] = i;
  for (int i = 0; i < 40; ++i)
    radius[i] = 10.0 + (i > 10 ? (i - 10) : 0) + (i < 2 ? 2 - i : 0) + (i > 37 ? 3 * (i - 37) : 0);
  ProfileCutOptions o;
  o.min_piece_svs = 4;
  o.kink_deg = 30.0;  // the slope window reaches the steep end from SV 36 (a turn of 27 degrees there)
  ProfileCuts pc;
  cut_profile(radius, arc, {}, o, pc);
  ASSERT_EQ(pc.cuts.size(), 1u);
  EXPECT_EQ(pc.cuts[0], 10);
}

TEST(ProfileCuts, DegenerateInputIsSafe) {
  ProfileCuts pc;
  cut_profile({}, {}, {}, ProfileCutOptions{}, pc);
  EXPECT_TRUE(pc.cuts.empty());
  cut_profile({3.0}, {0.0}, {}, ProfileCutOptions{}, pc);
  EXPECT_TRUE(pc.cuts.empty());
  // Coinciding SVs: zero arc length, no division by it.
  cut_profile(std::vector<double>(12, 2.0), std::vector<double>(12, 0.0), {}, ProfileCutOptions{}, pc);
  EXPECT_TRUE(pc.cuts.empty());
  const Revolution r = revolution([](int) { return 3.0; });
  const std::vector<Voxel> same(10, Voxel{30, 20, 20});
  EXPECT_TRUE(find_profile_cuts(r.solid, r.label, 0, same).cuts.empty());
  EXPECT_TRUE(find_profile_cuts(r.solid, r.label, 0, {}).cuts.empty());
}

TEST(ProfileCuts, BadInputIsRefused) {
  ProfileCuts pc;
  EXPECT_THROW(cut_profile({1, 2}, {0}, {}, ProfileCutOptions{}, pc), InvalidInputError);
  ProfileCutOptions o;
  o.kink_deg = std::nan("");
  EXPECT_THROW(cut_profile({1, 2}, {0, 1}, {}, o, pc), InvalidInputError);
  const Revolution r = revolution([](int) { return 3.0; });
  EXPECT_THROW(find_profile_cuts(r.solid, std::vector<int32_t>(5, 0), 0, r.axis), InvalidInputError);
}

}  // namespace
}  // namespace skelform
