// Private helpers of the skeleton stages (graph, refinement filters): small vector maths on
// voxel coordinates. Not installed, not part of the API.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "skelform/voxel/voxel_grid.h"

namespace skelform {
namespace detail {

using Vec3 = std::array<double, 3>;

inline Vec3 to_vec(const Voxel& v) { return {double(v[0]), double(v[1]), double(v[2])}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline double dist(const Voxel& a, const Voxel& b) { return norm(sub(to_vec(a), to_vec(b))); }

// Angle between two vectors in degrees; 0 if either is (almost) zero.
inline double angle_deg(const Vec3& a, const Vec3& b) {
  double na = norm(a), nb = norm(b);
  if (na < 1e-12 || nb < 1e-12) return 0.0;
  double c = std::clamp(dot(a, b) / (na * nb), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

// 26-adjacent or equal (Chebyshev distance <= 1).
inline bool touching(const Voxel& a, const Voxel& b) {
  return std::abs(a[0] - b[0]) <= 1 && std::abs(a[1] - b[1]) <= 1 && std::abs(a[2] - b[2]) <= 1;
}

// Hashable key of a voxel that works for any coordinates (also outside the grid).
inline uint64_t voxel_key(const Voxel& v) {
  auto u = [](int c) { return uint64_t(uint32_t(c + (1 << 20))) & 0x1FFFFFu; };
  return u(v[0]) | (u(v[1]) << 21) | (u(v[2]) << 42);
}

// (z, y, x) lexicographic: the linear index order of VoxelGrid for in-grid voxels.
inline bool zyx_less(const Voxel& a, const Voxel& b) {
  if (a[2] != b[2]) return a[2] < b[2];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[0] < b[0];
}

// Arc length of the polyline through positions[path[0..]].
inline double arc_length(const std::vector<Voxel>& positions, const std::vector<int>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) s += dist(positions[path[i - 1]], positions[path[i]]);
  return s;
}

}  // namespace detail
}  // namespace skelform
