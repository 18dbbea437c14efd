// OFF / OBJ parsing + triangulation + validation on arbitrary bytes (see fuzz_mesh_io.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "skelform/core/errors.h"
#include "skelform/core/mesh.h"
#include "skelform/io/mesh_io.h"

namespace skelform::fuzz {

// Byte 0 selects the format (even: OFF, odd: OBJ) so one corpus drives both parsers; the rest
// is the file text. Reader limits are lowered so a header that claims millions of vertices
// cannot make the fuzzer spend its time in huge allocations (the default caps are covered by
// tests/cpp/test_bad_inputs.cpp). Any input may be rejected with FormatError (reader) or
// InvalidInputError (validation); everything else is a bug.
inline void mesh_io_one_input(const uint8_t* data, std::size_t size) {
  if (size < 1) return;
  const bool obj = (data[0] & 1) != 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  MeshReadOptions limits;
  limits.max_vertices = 100000;
  limits.max_faces = 100000;
  PolygonMesh poly;
  try {
    poly = obj ? read_obj(text, limits) : read_off(text, limits);
  } catch (const FormatError&) {
    return;  // rejected with a clear error: fine
  }
  // A mesh the reader accepted must be internally consistent...
  SKELFORM_FUZZ_CHECK(poly.vertices.size() % 3 == 0);
  SKELFORM_FUZZ_CHECK(poly.num_vertices() <= limits.max_vertices && poly.num_faces() <= limits.max_faces);
  SKELFORM_FUZZ_CHECK(!poly.face_offsets.empty() && poly.face_offsets.front() == 0);
  SKELFORM_FUZZ_CHECK(std::size_t(poly.face_offsets.back()) == poly.face_indices.size());
  for (std::size_t f = 0; f + 1 < poly.face_offsets.size(); ++f)
    SKELFORM_FUZZ_CHECK(poly.face_offsets[f + 1] - poly.face_offsets[f] >= 3);
  for (int32_t idx : poly.face_indices) SKELFORM_FUZZ_CHECK(idx >= 0 && std::size_t(idx) < poly.num_vertices());
  for (double c : poly.vertices) SKELFORM_FUZZ_CHECK(c == c);  // no NaN gets through the reader

  // ...so triangulation must accept it (an exception here is a bug, so none is caught).
  const TriangleMesh tri = triangulate(poly);
  std::size_t expected_triangles = 0;
  for (std::size_t f = 0; f + 1 < poly.face_offsets.size(); ++f)
    expected_triangles += std::size_t(poly.face_offsets[f + 1] - poly.face_offsets[f]) - 2;
  SKELFORM_FUZZ_CHECK(tri.triangulation.triangle_face.size() == expected_triangles);
  SKELFORM_FUZZ_CHECK(tri.triangulation.triangles.size() == 3 * expected_triangles);
  SKELFORM_FUZZ_CHECK(tri.num_faces == poly.num_faces());
  for (std::size_t t = 0; t < expected_triangles; ++t) {
    const int32_t f = tri.triangulation.triangle_face[t];
    SKELFORM_FUZZ_CHECK(f >= 0 && std::size_t(f) < poly.num_faces());
    SKELFORM_FUZZ_CHECK(t == 0 || f >= tri.triangulation.triangle_face[t - 1]);  // face order kept (.seg)
  }
  try {
    validate_mesh(tri.view());
    const Bounds b = mesh_bounds(tri.view());
    for (int a = 0; a < 3; ++a) SKELFORM_FUZZ_CHECK(b.min[a] <= b.max[a]);
  } catch (const InvalidInputError&) {
    // no faces, all-degenerate, or coordinates beyond 1e15: a clear error
  }
}

}  // namespace skelform::fuzz
