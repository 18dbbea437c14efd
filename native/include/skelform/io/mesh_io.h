// Mesh file reading the project does itself: OFF (Blender 3.4 has no OFF importer) and OBJ
// (so face order is exactly the file's, which the per-face .seg output depends on).
// Polygons are kept as polygons; triangulate_polygons gives triangles with a map back.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "skelform/core/mesh.h"

namespace skelform {

struct PolygonMesh {
  std::vector<double> vertices;       // num_vertices x 3
  std::vector<int32_t> face_offsets;  // num_faces + 1; face f uses face_indices[face_offsets[f] .. face_offsets[f+1])
  std::vector<int32_t> face_indices;  // 0-based vertex indices

  std::size_t num_vertices() const { return vertices.size() / 3; }
  std::size_t num_faces() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
};

struct MeshReadOptions {
  std::size_t max_vertices = 50'000'000;  // refuse absurd headers before allocating
  std::size_t max_faces = 50'000'000;
};

// Parse OFF / OBJ text. Throws FormatError naming the line and what is wrong (truncated file,
// bad number, index out of range, face with fewer than 3 vertices...).
PolygonMesh read_off(const std::string& text, const MeshReadOptions& options = {});
PolygonMesh read_obj(const std::string& text, const MeshReadOptions& options = {});
// By extension (.off / .obj, case-insensitive). Throws InvalidInputError for an unreadable
// path or unsupported extension, FormatError for bad content.
PolygonMesh read_mesh_file(const std::string& path, const MeshReadOptions& options = {});

struct Triangulation {
  std::vector<int32_t> triangles;      // num_triangles x 3
  std::vector<int32_t> triangle_face;  // face of every triangle
};

// Fan triangulation of every face (faces with repeated vertices are kept; degenerate
// triangles are harmless downstream). Throws InvalidInputError for inconsistent offsets or
// out-of-range indices.
Triangulation triangulate_polygons(const std::vector<int32_t>& face_offsets, const std::vector<int32_t>& face_indices,
                                   std::size_t num_vertices);

// Owning triangle mesh made from a PolygonMesh, with a view for the core.
struct TriangleMesh {
  std::vector<double> vertices;
  Triangulation triangulation;
  std::size_t num_faces = 0;
  MeshView view() const {
    return MeshView{vertices.data(), vertices.size() / 3, triangulation.triangles.data(),
                    triangulation.triangles.size() / 3};
  }
};
TriangleMesh triangulate(const PolygonMesh& mesh);

}  // namespace skelform
