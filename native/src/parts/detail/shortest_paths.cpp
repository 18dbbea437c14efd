#include "shortest_paths.h"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace skelform {
namespace detail {

ShortestPaths shortest_paths(const WeightedAdjacency& adjacency, int source, const std::vector<char>* allowed) {
  ShortestPaths out;
  out.distance.assign(adjacency.size(), std::numeric_limits<double>::infinity());
  out.previous.assign(adjacency.size(), -1);
  std::vector<double>& d = out.distance;
  using QueueEntry = std::pair<double, int>;
  std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<QueueEntry>> queue;
  d[source] = 0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    auto [du, u] = queue.top();
    queue.pop();
    if (du > d[u]) continue;  // a stale entry
    for (auto& e : adjacency[u]) {
      if (allowed && !(*allowed)[e.first]) continue;
      const double nd = du + e.second;
      if (nd < d[e.first]) {
        d[e.first] = nd;
        out.previous[e.first] = u;
        queue.push({nd, e.first});
      }
    }
  }
  return out;
}

int farthest_vertex(const ShortestPaths& paths, int source) {
  const std::vector<double>& d = paths.distance;
  int far = source;
  for (int u = 0; u < int(d.size()); ++u)
    if (std::isfinite(d[u]) && (d[u] > d[far] || (d[u] == d[far] && u < far))) far = u;
  return far;
}

}  // namespace detail
}  // namespace skelform
