#include "surface_sampler.h"

#include <algorithm>
#include <cmath>

namespace skelform {
namespace detail {

namespace {

using Vec3 = Eigen::Vector3d;

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline double unit_double(uint64_t& state) { return double(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0); }

// Stratified samples of one triangle (a, b, c): the triangle is cut into m^2 >= expect
// congruent sub-triangles (m = ceil of sqrt of the count) and `count` = floor(expect + u)
// distinct sub-triangles, drawn without replacement, get one jittered sample each. The expected
// count stays area-proportional while the samples cover the triangle evenly, so slice centres
// and RW/RH carry far less sampling noise than with independent uniform samples. `pick` is a
// scratch buffer reused across triangles.
void sample_triangle(const Vec3& a, const Vec3& b, const Vec3& c, double expect, uint64_t& state,
                     std::vector<int>& pick, std::vector<SurfaceSample>& out) {
  const Vec3 normal = (b - a).cross(c - a).normalized();
  const int count = int(std::floor(expect + unit_double(state)));
  if (count <= 0) return;
  const int m_grid = std::max(1, int(std::ceil(std::sqrt(double(count)))));
  const Vec3 du = (b - a) / m_grid, dv = (c - a) / m_grid;
  const int cells = m_grid * m_grid;
  pick.resize(std::size_t(cells));
  for (int q = 0; q < cells; ++q) pick[std::size_t(q)] = q;
  for (int q = 0; q < count; ++q) {  // partial Fisher-Yates
    const int r = q + int(splitmix64(state) % uint64_t(cells - q));
    std::swap(pick[std::size_t(q)], pick[std::size_t(r)]);
  }
  for (int q = 0; q < count; ++q) {
    // Sub-triangle index -> lattice cell: row i has 2 (m - i) - 1 sub-triangles.
    int cell = pick[std::size_t(q)], i = 0;
    while (cell >= 2 * (m_grid - i) - 1) {
      cell -= 2 * (m_grid - i) - 1;
      ++i;
    }
    const int j = cell / 2;
    const bool down = (cell % 2) == 1;
    const Vec3 p00 = a + double(i) * du + double(j) * dv;
    const Vec3 p0 = down ? Vec3(p00 + du) : p00, p1 = down ? Vec3(p00 + du + dv) : Vec3(p00 + du), p2 = p00 + dv;
    const double r1 = std::sqrt(unit_double(state)), r2 = unit_double(state);
    out.push_back({(1.0 - r1) * p0 + r1 * (1.0 - r2) * p1 + r1 * r2 * p2, normal});
  }
}

}  // namespace

std::vector<SurfaceSample> sample_surface(const MeshView& mesh, const std::vector<std::size_t>& triangles,
                                          const std::vector<double>& triangle_area, double density, uint64_t seed) {
  std::vector<SurfaceSample> samples;
  double area = 0.0;
  for (std::size_t t : triangles) area += triangle_area[t];
  samples.reserve(std::size_t(area * density + double(triangles.size())) + 16);
  std::vector<int> pick;
  for (std::size_t t : triangles) {
    const int32_t* tri = mesh.triangles + 3 * t;
    uint64_t state = seed ^ (0xD1B54A32D192ED03ull * (uint64_t(t) + 1));
    sample_triangle(mesh_vertex(mesh, tri[0]), mesh_vertex(mesh, tri[1]), mesh_vertex(mesh, tri[2]),
                    triangle_area[t] * density, state, pick, samples);
  }
  if (samples.empty()) {
    for (std::size_t t : triangles) {
      const int32_t* tri = mesh.triangles + 3 * t;
      const Vec3 a = mesh_vertex(mesh, tri[0]), b = mesh_vertex(mesh, tri[1]), c = mesh_vertex(mesh, tri[2]);
      samples.push_back({(a + b + c) / 3.0, (b - a).cross(c - a).normalized()});
    }
  }
  return samples;
}

}  // namespace detail
}  // namespace skelform
