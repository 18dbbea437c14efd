// Private helper of the thumbnail family: the world bounding box of a slice ellipse or ring in
// a part's frame, and the scale that keeps it inside a box. Both the slice measurement
// (part_slices.cpp, slices inside the part's points) and the fit (fit_thumbnail.cpp, rings
// inside the part's slices) keep proxies inside their source this way (docs/thumbnails.md,
// "Proxies inside their source").
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {
namespace detail {

// World half-widths of an ellipse with semi-axes a along the frame's local Y and b along Z.
inline std::array<double, 3> ellipse_world_half_widths(const PartFrame& f, double a, double b) {
  std::array<double, 3> hw{};
  for (int i = 0; i < 3; ++i)
    hw[std::size_t(i)] = std::hypot(a * f.rotation[std::size_t(i)][1], b * f.rotation[std::size_t(i)][2]);
  return hw;
}

// Largest factor <= 1 on the semi-axes of an ellipse centred at c (world half-widths hw) that
// keeps its box within [lo, hi]; 0 when the centre itself is outside on some axis.
inline double box_fit_scale(const std::array<double, 3>& c, const std::array<double, 3>& hw,
                            const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  double scale = 1.0;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(hw[i] > 0.0)) continue;
    scale = std::min({scale, std::max(0.0, (hi[i] - c[i]) / hw[i]), std::max(0.0, (c[i] - lo[i]) / hw[i])});
  }
  return scale;
}

}  // namespace detail
}  // namespace skelform
