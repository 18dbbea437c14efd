#include "skelform/core/mesh_hash.h"

#include <cstdio>
#include <cstring>

namespace skelform {
namespace {

constexpr uint64_t kFnvOffset = 1469598103934665603ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

inline void feed(uint64_t& h, uint64_t bits, int bytes) {
  for (int b = 0; b < bytes; ++b) {
    h ^= (bits >> (8 * b)) & 0xffu;
    h *= kFnvPrime;
  }
}

}  // namespace

uint64_t mesh_hash(const MeshView& mesh) {
  uint64_t h = kFnvOffset;
  feed(h, uint64_t(mesh.num_vertices), 8);
  feed(h, uint64_t(mesh.num_triangles), 8);
  for (std::size_t i = 0; mesh.vertices != nullptr && i < mesh.num_vertices * 3; ++i) {
    uint64_t bits;
    std::memcpy(&bits, &mesh.vertices[i], 8);
    feed(h, bits, 8);
  }
  for (std::size_t i = 0; mesh.triangles != nullptr && i < mesh.num_triangles * 3; ++i)
    feed(h, uint64_t(uint32_t(mesh.triangles[i])), 4);
  return h;
}

std::string mesh_hash_hex(const MeshView& mesh) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(mesh_hash(mesh)));
  return buf;
}

}  // namespace skelform
