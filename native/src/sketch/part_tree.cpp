// Automatic part tree (part_tree.h, §5.4).
#include "skelform/sketch/part_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "detail/stroke_polygon.h"

namespace skelform::sketch {

std::vector<int> build_part_tree(const std::vector<PartTreeNode>& nodes) {
  const std::size_t n = nodes.size();
  std::vector<int> parent(n, -1);
  if (n < 2) return parent;
  std::vector<double> area(n);
  for (std::size_t i = 0; i < n; ++i) area[i] = std::abs(front_detail::signed_area(nodes[i].outline));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return area[a] > area[b]; });
  for (std::size_t r = 1; r < n; ++r) {
    const std::size_t e = order[r];
    const Vec2& root = nodes[e].root;
    int holder = -1, nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t q = 0; q < r; ++q) {  // only elements earlier in the order: larger ones
      const std::size_t c = order[q];
      const Polyline2& outline = nodes[c].outline;
      if (outline.size() < 3) continue;
      if (detail::point_in_polygon(outline, root)) {
        if (holder < 0 || area[c] < area[std::size_t(holder)]) holder = int(c);
      }
      const double d = detail::distance_to_boundary(outline, root);
      if (d < best) {
        best = d;
        nearest = int(c);
      }
    }
    parent[e] = holder >= 0 ? holder : (nearest >= 0 ? nearest : int(order[0]));
  }
  return parent;
}

}  // namespace skelform::sketch
