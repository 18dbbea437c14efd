// Curved plates are one part (header: the method and why).
#include "skelform/parts/shell_merge.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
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
  std::map<std::pair<int, int>, int64_t> contact;  // (lower id, higher id) -> shared voxel faces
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
      if (q >= 0 && q < num_parts && q != p) ++contact[{std::min(p, q), std::max(p, q)}];
    }
  };
  if (object) {
    if (object->dims() != g.dims)
      throw InvalidInputError("plan_shell_merges: the object voxels are of a grid of other dimensions");
    for (std::size_t i = 0; i < object->size(); ++i)
      visit(object->cells()[i], object->voxels()[i], object->surface()[i] != 0);
  } else {
    for_each_cell(g, [&](std::size_t c, const Voxel& v) { visit(c, v, is_surface_cell(solid, c, v)); });
  }
  std::vector<char> alive(num_parts, 1);
  for (;;) {
    // The most nearly parallel pair of touching shells whose union is a shell (ties: lower ids).
    double best_angle = o.max_normal_angle_deg + 1e-9;
    std::pair<int, int> best{-1, -1};
    for (const auto& [pair, faces] : contact) {
      const auto [a, b] = pair;
      if (faces < o.min_contact || !alive[a] || !alive[b]) continue;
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
      if (angle < best_angle) best_angle = angle, best = pair;
    }
    if (best.first < 0) break;
    auto [target, victim] = best;
    if (victim == keep_part || (target != keep_part && stats[victim].moments.n > stats[target].moments.n))
      std::swap(target, victim);
    out.push_back({victim, target});
    stats[target].add(stats[victim]);
    alive[victim] = 0;
    std::map<std::pair<int, int>, int64_t> next;
    for (const auto& [pair, faces] : contact) {
      int a = pair.first == victim ? target : pair.first, b = pair.second == victim ? target : pair.second;
      if (a == b) continue;
      next[{std::min(a, b), std::max(a, b)}] += faces;
    }
    contact.swap(next);
  }
  return out;
}

}  // namespace skelform
