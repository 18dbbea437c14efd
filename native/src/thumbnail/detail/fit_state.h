// Private to the thumbnail family: what the d-cylinder fit (fit_thumbnail.cpp, §3.2.3.3) keeps
// per part while it runs: the slices as the fit sees them, the rings and their ellipses, the
// per-slice distortion, the rounded free ends. The steps of the fit, one source each:
//   detail/ring_fit.cpp       ring radii and centres (least squares), rings kept inside the part
//   detail/distortion.cpp     psi1..psi3 and E of every slice (Eq. 3.1-3.5)
//   detail/rounded_ends.cpp   domes on rounded free ends; joint ends tucked into their parent
//   detail/budget_units.cpp   the units under a small budget: whole limbs, merges, drops
// Not installed, not part of the API.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "skelform/thumbnail/fit_thumbnail.h"

namespace skelform {
namespace detail {

// A slice as the fit sees it: its position, skeleton point and ellipse semi-axes.
struct SliceGeom {
  double x, cy, cz, a, b;
};

// The ellipse of one ring in the part frame: semi-axes along y and z, and its centre.
struct RingShape {
  double alpha, beta, cy, cz;
};

// The four quantities a ring's least-squares fit solves for, one at a time.
inline constexpr double RingShape::*kRingComponents[4] = {&RingShape::alpha, &RingShape::beta, &RingShape::cy,
                                                          &RingShape::cz};

// The slice's measured value of ring component `component` (order of kRingComponents).
inline double slice_component(const SliceGeom& g, int component) {
  return component == 0 ? g.a : component == 1 ? g.b : component == 2 ? g.cy : g.cz;
}

// A free end of a part (joined to no other part of the thumbnail) whose measured cross-sections
// round off towards it: a head's crown, a finger tip, a snout (docs/thumbnails.md, "Rounded
// free ends"). The end ring sits at the shoulder slice and a half-ellipsoid dome on it reaches
// x_tip, the part's extent (find_rounded_free_ends); the slices beyond the shoulder are the
// dome's (dome_factor).
struct RoundedEnd {
  bool capped = false;
  double x_tip = 0.0;   // the part's extent at this end (x_min or x_max)
};

struct PartState {
  const PartShape* shape = nullptr;
  std::vector<SliceGeom> slices;
  std::vector<double> ring_x;            // ring position when slice i becomes a ring
  std::vector<int> rings;                // slice indices of the rings, ascending
  std::vector<RingShape> ring_shapes;    // per ring
  std::vector<double> ring_pos;          // per ring: its x (ring_x of its slice, or moved in
                                         // by keep_rings_inside_part_box)
  std::vector<SliceDistortion> err;      // per slice
  // How far a least-squares ring may leave the part's box (keep_rings_inside_part_box);
  // infinite = not checked (set by fit_thumbnail).
  double box_margin = std::numeric_limits<double>::infinity();
  // part_slice_box widened by box_margin (set_box_margins; the slices do not change after).
  std::array<std::array<double, 3>, 2> box{};
  // Per end (0 = x_min, 1 = x_max): a capped free end (find_rounded_free_ends).
  std::array<RoundedEnd, 2> ends{};
  // Per slice: inside the parent at the joint end, its ellipse replaced by the part's first
  // slice outside (continue_joint_ends_into_parents); psi1 then measures that ellipse, not the
  // slice's sector profile. Empty = none.
  std::vector<bool> continued;
};

// The dome's cross-section at x as a fraction of its ring's: sqrt(1 - ((x - x_ring) / depth)^2)
// with depth = x_tip - x_ring (signed), 0 beyond the tip.
inline double dome_factor(double x, double x_ring, double x_tip) {
  const double depth = x_tip - x_ring;
  if (!(std::abs(depth) > 0.0)) return 0.0;
  const double u = std::clamp((x - x_ring) / depth, 0.0, 1.0);
  return std::sqrt(std::max(0.0, 1.0 - u * u));
}

// The slices beyond end `end`'s ring (the dome's), as [first, last); empty without a cap.
inline std::pair<int, int> cap_slices(const PartState& st, int end) {
  const RoundedEnd& e = st.ends[std::size_t(end)];
  if (!e.capped) return {0, 0};
  return end == 0 ? std::pair<int, int>{0, st.rings.front()}
                  : std::pair<int, int>{st.rings.back() + 1, int(st.slices.size())};
}

// Radius of the ellipse (semi-axes a along y, b along z) in the direction (dy, dz), |(dy, dz)| = rho.
inline double ellipse_radius(double a, double b, double dy, double dz, double rho) {
  if (rho <= 0.0) return std::min(a, b);
  const double den = std::sqrt(b * b * dy * dy + a * a * dz * dz);
  return den > 0.0 ? a * b * rho / den : 0.0;
}

struct Normalisers {
  double n1 = 1, n2 = 1, n3 = 1;
};

// Unit directions of the profile sectors' mid-angles (k + 1/2) * 2 pi / K, cached per K.
inline const std::vector<std::array<double, 2>>& sector_directions(int K) {
  static const std::vector<std::vector<std::array<double, 2>>> table = [] {
    std::vector<std::vector<std::array<double, 2>>> t(65);
    for (int n = 1; n <= 64; ++n)
      for (int k = 0; k < n; ++k) {
        const double phi = 2.0 * M_PI * (k + 0.5) / n;
        t[std::size_t(n)].push_back({std::cos(phi), std::sin(phi)});
      }
    return t;
  }();
  return table[std::size_t(std::clamp(K, 1, 64))];
}

}  // namespace detail
}  // namespace skelform
