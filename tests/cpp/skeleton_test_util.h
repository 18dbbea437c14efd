// Helpers for tests that build skeletons voxel by voxel (graph and refinement tests).
#pragma once

#include <algorithm>
#include <vector>

#include "skelform/skeleton/skeleton_graph.h"

namespace skelform::test {

inline int count_kind(const SkeletonGraph& g, SvKind k) { return int(std::count(g.kinds.begin(), g.kinds.end(), k)); }

// Voxels p0 + k * step for k = 0..n-1.
inline std::vector<Voxel> ray(Voxel p0, Voxel step, int n) {
  std::vector<Voxel> out;
  for (int k = 0; k < n; ++k) out.push_back({p0[0] + k * step[0], p0[1] + k * step[1], p0[2] + k * step[2]});
  return out;
}

inline void append(std::vector<Voxel>& a, const std::vector<Voxel>& b) { a.insert(a.end(), b.begin(), b.end()); }

// Index of the SV at voxel v, -1 if none.
inline int sv_at(const SkeletonGraph& g, Voxel v) {
  auto it = std::find(g.positions.begin(), g.positions.end(), v);
  return it == g.positions.end() ? -1 : int(it - g.positions.begin());
}

}  // namespace skelform::test
