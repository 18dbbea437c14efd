// Ring-chain meshing (ring_mesh.h). With rings advancing along D and turning counter-clockwise
// about D, the triangle (k,j) (k,j+1) (k+1,j+1) has edges along the ring tangent and along D,
// so its normal is tangent x D, which points away from the ring centre: outward.
#include "ring_mesh.h"

namespace skelform::sketch::detail {

RingMesh ring_chain_mesh(const RingChain& chain) {
  RingMesh mesh;
  const int rings = int(chain.rings.size());
  if (rings == 0) return mesh;
  const int n = int(chain.rings[0].size());
  for (const auto& ring : chain.rings)
    for (const Vec3& p : ring) mesh.vertices.push_back(p);
  auto id = [&](int k, int j) { return int32_t(k * n + ((j % n) + n) % n); };
  auto quad = [&](int32_t a, int32_t b, int32_t c, int32_t d) {
    mesh.faces.push_back({a, b, c});
    mesh.faces.push_back({a, c, d});
  };
  const int spans = chain.closed ? rings : rings - 1;
  for (int k = 0; k < spans; ++k) {
    const int k1 = (k + 1) % rings;
    for (int j = 0; j < n; ++j) quad(id(k, j), id(k, j + 1), id(k1, j + 1), id(k1, j));
  }
  if (!chain.closed && chain.start_pole) {
    mesh.start_pole = int32_t(mesh.vertices.size());
    mesh.vertices.push_back(*chain.start_pole);
    for (int j = 0; j < n; ++j) mesh.faces.push_back({mesh.start_pole, id(0, j + 1), id(0, j)});
  }
  if (!chain.closed && chain.end_pole) {
    mesh.end_pole = int32_t(mesh.vertices.size());
    mesh.vertices.push_back(*chain.end_pole);
    for (int j = 0; j < n; ++j) mesh.faces.push_back({id(rings - 1, j), id(rings - 1, j + 1), mesh.end_pole});
  }
  return mesh;
}

}  // namespace skelform::sketch::detail
