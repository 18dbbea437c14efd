// Automatic part tree of a sketch (§5.4): the text attaches parts by hand, one child to one
// parent; this proposes the attachment from the drawing so the user only corrects it. Rule:
// the element with the largest area is the root; every other element becomes the child of the
// smallest strictly-larger element whose outline holds its root point (§5.4 default roots:
// first skeleton point, first contour point), or, when none holds it, of the larger element
// whose outline passes nearest to that root. Parents are always larger, so no cycles.
#pragma once

#include <vector>

#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

struct PartTreeNode {
  Polyline2 outline;  // the element's outer contour (ellipse stroke for ellipsoids), plane coords
  Vec2 root{0, 0};    // its root in plane coordinates
};

// Parent index per node (-1 for the root; all -1 when there is at most one node). Ties in
// area go to the lower index. Deterministic.
std::vector<int> build_part_tree(const std::vector<PartTreeNode>& nodes);

}  // namespace skelform::sketch
