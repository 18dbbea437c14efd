// Stacked bodies cut at a waist (skelform/parts/solid_waist.h).
#include "skelform/parts/solid_waist.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "detail/voxel_moments.h"
#include "skelform/core/errors.h"

namespace skelform {

namespace {

// Whether the voxels are one 26-connected piece (none: not).
bool connected(std::vector<Voxel> v) {
  if (v.empty()) return false;
  std::sort(v.begin(), v.end());
  std::vector<char> seen(v.size(), 0);
  std::vector<std::size_t> stack{0};
  seen[0] = 1;
  std::size_t reached = 1;
  while (!stack.empty()) {
    const Voxel p = v[stack.back()];
    stack.pop_back();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Voxel q{p[0] + dx, p[1] + dy, p[2] + dz};
          const auto it = std::lower_bound(v.begin(), v.end(), q);
          if (it == v.end() || *it != q) continue;
          const std::size_t k = std::size_t(it - v.begin());
          if (!seen[k]) seen[k] = 1, ++reached, stack.push_back(k);
        }
  }
  return reached == v.size();
}

}  // namespace

SolidWaist find_solid_waist(const std::vector<Voxel>& voxels, const SolidWaistOptions& o) {
  if (!(o.ratio >= 0 && o.ratio <= 1) || !(o.min_side_fraction >= 0 && o.min_side_fraction <= 0.5) ||
      !(o.plate_ratio >= 0 && o.plate_ratio <= 1) || !(o.body_roundness >= 0 && o.body_roundness <= 1) ||
      o.min_voxels < 0)
    throw InvalidInputError(
        "find_solid_waist: ratio, plate_ratio and body_roundness must be in [0, 1], "
        "min_side_fraction in [0, 0.5] and min_voxels >= 0");
  SolidWaist out;
  if (!(o.ratio > 0) || voxels.empty() || int64_t(voxels.size()) < int64_t(o.min_voxels)) return out;
  detail::VoxelMoments m;
  for (const Voxel& v : voxels) m.add(v);
  if (detail::is_plate(m.principal_sd(), o.plate_ratio)) return out;
  const Eigen::Matrix3d axes = m.principal_axes();
  const Eigen::Vector3d centre = m.mean();
  const double total = double(voxels.size());
  // Every slice narrow enough, over the three axes; then the narrowest whose voxels are one
  // piece. A slice across a ring's hole (a wing nut's hub) dips too, but in two pieces.
  struct Candidate {
    double ratio;
    int axis, slice;
    double t0;
    bool far_is_after;
  };
  std::vector<Candidate> cand;
  std::array<std::vector<double>, 3> t;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d along = axes.col(a);
    t[a].resize(voxels.size());
    double tmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      t[a][i] = (Eigen::Vector3d(voxels[i][0], voxels[i][1], voxels[i][2]) - centre).dot(along);
      tmin = std::min(tmin, t[a][i]);
    }
    const double t0 = std::floor(tmin);
    int slices = 0;
    for (double ti : t[a]) slices = std::max(slices, int(ti - t0) + 1);
    if (slices < 5) continue;
    std::vector<int64_t> count(slices, 0);
    for (double ti : t[a]) ++count[int(ti - t0)];
    std::vector<double> area(slices, 0.0);
    for (int b = 0; b < slices; ++b) area[b] = double(count[b]);
    for (int b = 1; b + 1 < slices; ++b)
      area[b] = detail::median_of({double(count[b - 1]), double(count[b]), double(count[b + 1])});
    std::vector<double> largest_before(slices, 0.0), largest_after(slices, 0.0);
    for (int b = 1; b < slices; ++b) largest_before[b] = std::max(largest_before[b - 1], area[b - 1]);
    for (int b = slices - 2; b >= 0; --b) largest_after[b] = std::max(largest_after[b + 1], area[b + 1]);
    double before = 0;  // voxels in slices < b
    for (int b = 0; b < slices; ++b) {
      const double after = total - before - double(count[b]);
      const double lobe = std::min(largest_before[b], largest_after[b]);
      if (before >= o.min_side_fraction * total && after >= o.min_side_fraction * total && lobe > 0 &&
          area[b] <= o.ratio * lobe)
        cand.push_back({area[b] / lobe, a, b, t0, after <= before});
      before += double(count[b]);
    }
  }
  std::stable_sort(cand.begin(), cand.end(), [](const Candidate& x, const Candidate& y) { return x.ratio < y.ratio; });
  for (const Candidate& c : cand) {
    std::vector<Voxel> slice;
    for (std::size_t i = 0; i < voxels.size(); ++i)
      if (int(t[c.axis][i] - c.t0) == c.slice) slice.push_back(voxels[i]);
    if (!connected(slice)) continue;
    // The larger side must be a round body, as thick as it is wide across its thinnest
    // directions: a piece of a ring's wall or of a shell also narrows where it is sliced (a
    // wing nut's hub, a shoe's upper), with no crease between bodies there.
    detail::VoxelMoments near;
    for (std::size_t i = 0; i < voxels.size(); ++i) {
      const int b = int(t[c.axis][i] - c.t0);
      if (c.far_is_after ? b <= c.slice : b >= c.slice) near.add(voxels[i]);
    }
    const auto sd = near.principal_sd();
    if (!(sd[2] >= o.body_roundness * sd[1])) continue;
    const Eigen::Vector3d along = axes.col(c.axis);
    const Eigen::Vector3d origin = centre + along * (c.t0 + c.slice + 0.5);
    const Eigen::Vector3d normal = c.far_is_after ? along : Eigen::Vector3d(-along);
    out.found = true;
    out.origin = {origin[0], origin[1], origin[2]};
    out.normal = {normal[0], normal[1], normal[2]};
    out.area_ratio = c.ratio;
    out.axis = c.axis;
    break;
  }
  return out;
}

}  // namespace skelform
