// A chain of rings (d-cylinder cross-sections, §3.2.3.2 / Eq. 5.1) joined into one welded,
// closed triangle mesh: the body of tubes (§5.3.1, §5.3.2A) and of the ellipsoid (§5.3.2B).
// Every ring has the same vertex count n; consecutive rings share their vertices (one vertex
// ring per cross-section, no cracks, Fig. 5.8b). The chain is closed by a pole (single apex
// vertex) at either end, or by joining the last ring to the first (closed tube, a torus).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>  // cross products

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch::detail {

struct RingChain {
  // rings[k][j]: vertex j of ring k. Rings must progress along the chain direction D and each
  // ring must turn counter-clockwise about D (j -> j+1 seen from the tip of D), the case for
  // E = C + a cos(alpha) u + b sin(alpha) z with u = z x D: then faces point outward.
  std::vector<std::vector<Vec3>> rings;
  std::optional<Vec3> start_pole;  // before rings.front()
  std::optional<Vec3> end_pole;    // after rings.back()
  bool closed = false;             // rings.back() joins rings.front() (no poles)
};

struct RingMesh {
  std::vector<Vec3> vertices;  // ring k, vertex j at k * n + j; then start pole, then end pole
  std::vector<std::array<int32_t, 3>> faces;
  int32_t start_pole = -1;
  int32_t end_pole = -1;
};

// Quad (k, j), (k, j+1), (k+1, j+1), (k+1, j) split along its first diagonal; pole fans.
RingMesh ring_chain_mesh(const RingChain& chain);

}  // namespace skelform::sketch::detail
