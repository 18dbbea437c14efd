// Non-owning triangle mesh view: the one way meshes enter the core (numpy arrays and
// Blender foreach_get buffers map onto it without copies).
#pragma once

#include <cstddef>
#include <cstdint>

namespace skelform {

struct MeshView {
  const double* vertices = nullptr;    // num_vertices x 3, row-major (x, y, z)
  std::size_t num_vertices = 0;
  const int32_t* triangles = nullptr;  // num_triangles x 3, row-major vertex indices
  std::size_t num_triangles = 0;
};

// Throws InvalidInputError with an actionable message unless: at least one vertex and one
// triangle, every coordinate finite and |c| <= 1e15, every index in [0, num_vertices), and
// at least one triangle of non-zero area. Degenerate triangles are otherwise tolerated.
void validate_mesh(const MeshView& mesh);

// Axis-aligned bounds of the vertices referenced by triangles.
struct Bounds {
  double min[3];
  double max[3];
};
Bounds mesh_bounds(const MeshView& mesh);

}  // namespace skelform
