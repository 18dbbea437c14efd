// Curved plates are one part (header: the method and why).
#include "skelform/parts/shell_merge.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "detail/voxel_moments.h"
#include "skelform/core/errors.h"

namespace skelform {

namespace {

struct ShellStats {
  detail::VoxelMoments moments;
  double surface = 0;  // surface voxels
  void add(const ShellStats& o) {
    moments.add(o.moments);
    surface += o.surface;
  }
  double thickness() const { return surface > 0 ? 2.0 * moments.n / surface : 0.0; }
  bool is_shell(double ratio) const {
    if (moments.n < 8 || surface <= 0) return false;
    const auto sd = moments.principal_sd();
    return sd[1] > 0 && thickness() <= ratio * sd[1] * std::sqrt(12.0);
  }
  Eigen::Vector3d normal() const { return moments.principal_axes().col(2); }
};

void check(const ShellMergeOptions& o) {
  auto fail = [](const std::string& what) { throw InvalidInputError("shell merge option " + what); };
  if (!(o.shell_thickness_ratio >= 0.0 && o.shell_thickness_ratio <= 10.0))
    fail("shell_thickness_ratio must be in [0, 10]");
  if (!(o.union_thickness >= 0.0 && o.union_thickness <= 100.0)) fail("union_thickness must be in [0, 100]");
  if (!(o.max_normal_angle_deg >= 0.0 && o.max_normal_angle_deg <= 90.0))
    fail("max_normal_angle_deg must be in [0, 90]");
  if (o.min_contact < 0) fail("min_contact must be at least 0");
  if (!(o.similar_thickness >= 0.0 && o.similar_thickness <= 1.0)) fail("similar_thickness must be in [0, 1]");
  if (!(o.max_bend_deg >= 0.0 && o.max_bend_deg <= 90.0)) fail("max_bend_deg must be in [0, 90]");
  // The ball is enumerated voxel by voxel at every sample: 10 x a shell's thickness is already
  // wider than the shell.
  if (!(o.bend_radius >= 0.5 && o.bend_radius <= 10.0)) fail("bend_radius must be in [0.5, 10]");
}

// Voxel faces shared by two parts, the cells on one side of them (either side, in index order),
// and the contact's bend once measured (reset when either side changes).
struct Contact {
  int64_t faces = 0;
  std::vector<std::size_t> cells;
  std::optional<double> bend;
};

// Points of a contact at which its bend is read (evenly spaced over its cells in index order).
constexpr int kBendSamples = 32;

// Whether the surface bends along the contact between parts a and b (header: the bend): at up
// to kBendSamples of its cells, the angle between the smallest principal axes of a's and of b's
// voxels within `radius`; the median. A ball holding fewer than 8 voxels of either side gives
// no sample; no sample: 0.
double contact_bend_deg(const VoxelGrid& solid, const std::vector<int32_t>& part_of_cell, const std::vector<int>& root,
                        int a, int b, const std::vector<std::size_t>& cells, double radius) {
  const GridGeometry& g = solid.geometry;
  if (cells.empty()) return 0.0;
  const std::size_t step = std::max<std::size_t>(1, cells.size() / std::size_t(kBendSamples));
  const int r = int(std::ceil(radius));
  const double r2 = radius * radius;
  std::vector<double> angles;
  for (std::size_t i = step / 2; i < cells.size(); i += step) {
    const Voxel v = g.voxel(cells[i]);
    detail::VoxelMoments ma, mb;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if (double(dx * dx + dy * dy + dz * dz) > r2) continue;
          const int x = v[0] + dx, y = v[1] + dy, z = v[2] + dz;
          if (!g.contains(x, y, z)) continue;
          const int q = part_of_cell[g.index(x, y, z)];
          if (q < 0) continue;
          const int rq = root[std::size_t(q)];
          if (rq == a)
            ma.add(Voxel{x, y, z});
          else if (rq == b)
            mb.add(Voxel{x, y, z});
        }
    if (ma.n < 8 || mb.n < 8) continue;
    const double cosine = std::min(1.0, std::fabs(ma.principal_axes().col(2).dot(mb.principal_axes().col(2))));
    angles.push_back(std::acos(cosine) * 180.0 / M_PI);
  }
  return detail::median_of(angles);
}

}  // namespace

std::vector<PartMerge> plan_shell_merges(const VoxelGrid& solid, const std::vector<int32_t>& part_of_cell,
                                         int num_parts, int keep_part, const ShellMergeOptions& o,
                                         const ObjectVoxels* object) {
  check(o);
  const GridGeometry& g = solid.geometry;
  if (part_of_cell.size() != g.size() || solid.cells.size() != g.size())
    throw InvalidInputError("plan_shell_merges: the labels do not match the grid");
  std::vector<PartMerge> out;
  if (!(o.shell_thickness_ratio > 0.0) || num_parts < 2) return out;
  std::vector<ShellStats> stats(num_parts);
  std::map<std::pair<int, int>, Contact> contact;  // (lower id, higher id)
  const std::size_t step[3] = {1, std::size_t(g.dims[0]), std::size_t(g.dims[0]) * std::size_t(g.dims[1])};
  auto visit = [&](std::size_t c, const Voxel& v, bool surface) {
    const int p = part_of_cell[c];
    if (p < 0 || p >= num_parts || !solid.cells[c]) return;
    stats[p].moments.add(v);
    if (surface) stats[p].surface += 1;
    // The +x, +y and +z neighbours, at linear offsets.
    for (int a = 0; a < 3; ++a) {
      if (v[a] + 1 >= g.dims[a]) continue;
      const int q = part_of_cell[c + step[a]];
      if (q < 0 || q >= num_parts || q == p) continue;
      Contact& k = contact[{std::min(p, q), std::max(p, q)}];
      ++k.faces;
      // Cells come in increasing order (the object voxels are listed in linear order).
      if (k.cells.empty() || k.cells.back() != c) k.cells.push_back(c);
    }
  };
  if (object && object->dims() != g.dims)
    throw InvalidInputError("plan_shell_merges: the object voxels are of a grid of other dimensions");
  const ObjectVoxels listed = object ? ObjectVoxels() : ObjectVoxels(solid);  // one sweep order for every caller
  const ObjectVoxels& objects = object ? *object : listed;
  for (std::size_t i = 0; i < objects.size(); ++i)
    visit(objects.cells()[i], objects.voxels()[i], objects.surface()[i] != 0);
  const bool bend_rule = o.max_bend_deg < 90.0;
  std::vector<int> root(static_cast<std::size_t>(num_parts));
  std::iota(root.begin(), root.end(), 0);
  std::vector<char> alive(num_parts, 1);
  for (;;) {
    // The most nearly parallel pair of touching shells whose union is a shell (ties: lower ids).
    double best_angle = o.max_normal_angle_deg + 1e-9;
    std::pair<int, int> best{-1, -1};
    for (auto& [pair, k] : contact) {
      const auto [a, b] = pair;
      if (k.faces < o.min_contact || !alive[a] || !alive[b]) continue;
      if (!stats[a].is_shell(o.shell_thickness_ratio) || !stats[b].is_shell(o.shell_thickness_ratio)) continue;
      ShellStats u = stats[a];
      u.add(stats[b]);
      if (!u.is_shell(o.shell_thickness_ratio)) continue;
      const double ta = stats[a].thickness(), tb = stats[b].thickness();
      if (u.thickness() > o.union_thickness * std::max(ta, tb) ||
          std::min(ta, tb) < o.similar_thickness * std::max(ta, tb))
        continue;
      const double cosine = std::min(1.0, std::fabs(stats[a].normal().dot(stats[b].normal())));
      const double angle = std::acos(cosine) * 180.0 / M_PI;
      if (!(angle < best_angle)) continue;
      // Measured only for a pair that would otherwise win, once per change of its sides.
      if (bend_rule) {
        if (!k.bend)
          k.bend = contact_bend_deg(solid, part_of_cell, root, a, b, k.cells,
                                    std::max(3.0, o.bend_radius * std::max(ta, tb)));
        if (*k.bend > o.max_bend_deg) continue;
      }
      best_angle = angle, best = pair;
    }
    if (best.first < 0) break;
    auto [target, victim] = best;
    if (victim == keep_part || (target != keep_part && stats[victim].moments.n > stats[target].moments.n))
      std::swap(target, victim);
    out.push_back({victim, target});
    stats[target].add(stats[victim]);
    alive[victim] = 0;
    for (int& r : root)
      if (r == victim) r = target;
    // The victim's contacts move to the target (joining the target's own with that part); the
    // target's contacts are measured again, as its side of them has grown.
    std::map<std::pair<int, int>, Contact> next;
    for (auto& [pair, k] : contact) {
      const int a = pair.first == victim ? target : pair.first, b = pair.second == victim ? target : pair.second;
      if (a == b) continue;
      Contact& n = next[{std::min(a, b), std::max(a, b)}];
      const bool changed = a == target || b == target;
      if (n.cells.empty() && !changed) {
        n = std::move(k);
        continue;
      }
      n.faces += k.faces;
      n.cells.insert(n.cells.end(), k.cells.begin(), k.cells.end());
      n.bend.reset();
    }
    for (auto& [pair, k] : next)
      if (!k.bend) {
        std::sort(k.cells.begin(), k.cells.end());
        k.cells.erase(std::unique(k.cells.begin(), k.cells.end()), k.cells.end());
      }
    contact.swap(next);
  }
  return out;
}

}  // namespace skelform
