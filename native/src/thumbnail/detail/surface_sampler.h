// Private helper of the thumbnail family: stratified, area-proportional, deterministic samples
// on a mesh's triangles (the surface samples of measure_parts, §3.2.2). Not installed, not part
// of the API.
//
// Triangle t gets floor(area * density + u_t) samples, one in each of that many distinct
// sub-triangles of a regular subdivision, with u_t, the choice and the jitter drawn from a
// splitmix64 stream seeded by (seed, t) — independent of the part order and of the other
// triangles.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "skelform/core/mesh.h"

namespace skelform {
namespace detail {

struct SurfaceSample {
  Eigen::Vector3d p;  // position
  Eigen::Vector3d n;  // unit normal of its triangle
};

// Vertex i of the mesh.
inline Eigen::Vector3d mesh_vertex(const MeshView& m, int32_t i) {
  return Eigen::Vector3d(m.vertices[3 * std::size_t(i)], m.vertices[3 * std::size_t(i) + 1],
                         m.vertices[3 * std::size_t(i) + 2]);
}

// Samples on the triangles `triangles` of `mesh` (triangle_area[t] the area of triangle t),
// `density` per unit area, in triangle order. When the expected count is below one on every
// triangle (so no sample falls), one sample at each triangle's centroid instead.
std::vector<SurfaceSample> sample_surface(const MeshView& mesh, const std::vector<std::size_t>& triangles,
                                          const std::vector<double>& triangle_area, double density, uint64_t seed);

}  // namespace detail
}  // namespace skelform
