#include "skelform/skeleton/smooth_skeleton.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "detail/skeleton_internal.h"

namespace skelform {

SmoothResult smooth_skeleton(const SkeletonGraph& input, const VoxelGrid& solid, const SmoothOptions& options,
                             const SkeletonGraphOptions& graph_options, const Progress& progress) {
  SmoothResult res;
  res.graph = input;
  SkeletonGraph& g = res.graph;
  const std::vector<Voxel> original = g.positions;
  const int n = int(g.size());

  // Fixed SVs.
  std::vector<int> membership(n, 0);
  for (const SkeletonGroup& grp : g.groups) {
    std::vector<int> s = grp.svs;
    std::sort(s.begin(), s.end());
    s.erase(std::unique(s.begin(), s.end()), s.end());
    for (int v : s) ++membership[v];
  }
  std::vector<bool> fixed(n, false);
  for (int i = 0; i < n; ++i) {
    SvKind k = g.kinds[i];
    fixed[i] = membership[i] != 1 || !(k == SvKind::Normal || k == SvKind::Peak);
  }
  for (const SkeletonGroup& grp : g.groups) {
    if (grp.svs.empty()) continue;
    fixed[grp.svs.front()] = true;
    fixed[grp.svs.back()] = true;
    std::vector<Voxel> path(grp.svs.size());
    for (std::size_t i = 0; i < path.size(); ++i) path[i] = g.positions[grp.svs[i]];
    for (int t : find_turning_points(path, graph_options)) fixed[grp.svs[t]] = true;
    for (int t : grp.turning_points) fixed[grp.svs[t]] = true;
  }

  std::unordered_map<uint64_t, int> occupied;  // voxel -> number of SVs on it
  for (const Voxel& p : g.positions) ++occupied[detail::voxel_key(p)];

  // Widest useful half-window: half the longest run between fixed SVs.
  int widest = 1;
  for (const SkeletonGroup& grp : g.groups) widest = std::max(widest, int(grp.svs.size()) / 2);
  if (options.max_half_window > 0) widest = std::min(widest, options.max_half_window);

  for (int it = 1; it <= options.max_iterations; ++it) {
    progress.check_cancel();
    const int w = std::min(it, widest);
    const std::vector<Voxel> snapshot = g.positions;
    int moved = 0;
    for (const SkeletonGroup& grp : g.groups) {
      const std::vector<int>& s = grp.svs;
      const int len = int(s.size());
      // Distance (in SVs) to the previous / next fixed SV along the path.
      std::vector<int> back(len, 0), fwd(len, 0);
      for (int i = 1; i < len; ++i) back[i] = fixed[s[i]] ? 0 : back[i - 1] + 1;
      for (int i = len - 2; i >= 0; --i) fwd[i] = fixed[s[i]] ? 0 : fwd[i + 1] + 1;
      // Window sums from prefix sums of the snapshot's coordinates: integers, so the sum is the
      // one adding the window's coordinates one by one gives, exactly.
      std::vector<std::array<int64_t, 3>> prefix(len + 1, {0, 0, 0});
      for (int k = 0; k < len; ++k)
        for (int a = 0; a < 3; ++a) prefix[k + 1][a] = prefix[k][a] + snapshot[s[k]][a];
      for (int i = 1; i + 1 < len; ++i) {
        const int sv = s[i];
        if (fixed[sv]) continue;
        const int h = std::min({w, back[i], fwd[i]});
        if (h < 1) continue;
        detail::Vec3 mean{0, 0, 0};
        for (int a = 0; a < 3; ++a) mean[a] = double(prefix[i + h + 1][a] - prefix[i - h][a]);
        const Voxel cur = g.positions[sv];
        Voxel step{0, 0, 0};
        std::array<double, 3> off{};
        for (int a = 0; a < 3; ++a) {
          off[a] = mean[a] / double(2 * h + 1) - cur[a];
          step[a] = off[a] > 0.5 ? 1 : off[a] < -0.5 ? -1 : 0;
        }
        if (step == Voxel{0, 0, 0}) continue;
        std::vector<Voxel> candidates{step};
        std::array<int, 3> axes{0, 1, 2};
        std::stable_sort(axes.begin(), axes.end(), [&](int a, int b) { return std::abs(off[a]) > std::abs(off[b]); });
        int nonzero = (step[0] != 0) + (step[1] != 0) + (step[2] != 0);
        if (nonzero > 1)
          for (int a : axes)
            if (step[a] != 0) {
              Voxel single{0, 0, 0};
              single[a] = step[a];
              candidates.push_back(single);
            }
        for (const Voxel& d : candidates) {
          Voxel np{cur[0] + d[0], cur[1] + d[1], cur[2] + d[2]};
          if (!solid.at(np)) continue;                                                   // constraint I
          if (detail::dist(np, original[sv]) > options.max_offset + 1e-9) continue;      // constraint II
          if (occupied.count(detail::voxel_key(np)) && occupied[detail::voxel_key(np)] > 0) continue;
          if (!detail::touching(np, g.positions[s[i - 1]]) || !detail::touching(np, g.positions[s[i + 1]])) continue;
          --occupied[detail::voxel_key(cur)];
          ++occupied[detail::voxel_key(np)];
          g.positions[sv] = np;
          ++moved;
          break;
        }
      }
    }
    res.iterations = it;
    res.moves += moved;
    if (moved == 0 && w >= widest) break;
  }
  return res;
}

}  // namespace skelform
