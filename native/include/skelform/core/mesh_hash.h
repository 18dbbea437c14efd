// Identity of a source mesh for the shape descriptor (its "mesh_hash", docs/formats.md), so a cached
// shape.json can be matched to the mesh it was measured from.
#pragma once

#include <cstdint>
#include <string>

#include "skelform/core/mesh.h"

namespace skelform {

// FNV-1a 64 over: num_vertices and num_triangles (uint64, little endian), then the vertex
// coordinates (IEEE doubles, little endian) and the triangle indices (int32, little endian).
// Endian-independent and deterministic; not cryptographic.
uint64_t mesh_hash(const MeshView& mesh);

// 16 lower-case hex digits.
std::string mesh_hash_hex(const MeshView& mesh);

}  // namespace skelform
