// Stage 6 (§4.4), Skelform additions (detail/decomposer.h): cuts the surface proposes along one
// skeleton line (parts/profile_cuts.h), and the pieces of a curved plate joined
// (parts/shell_merge.h). docs/algorithms.md "Profile cuts" and "Curved plates".
#include <algorithm>
#include <cstdint>
#include <deque>
#include <vector>

#include "decomposer.h"
#include "skelform/parts/profile_cuts.h"
#include "skelform/parts/shell_merge.h"
#include "skelform/parts/solid_waist.h"
#include "voxel_moments.h"

namespace skelform {
namespace detail {

// Skelform addition (parts/profile_cuts.h, docs/algorithms.md "Profile cuts"): a part that is
// not a plate is cut where the radius profile of its own voxels along its skeleton turns
// concave (a crease round one skeleton line). A protruding part keeps its piece next to its
// parent, a base its thickest piece; the other pieces chain outward from it. Cut justification
// keeps or merges each cut.
// `label` is a grid-sized buffer, -1 at the background; its object voxels are overwritten
// (finish() writes them again).
void Decomposer::split_profile_cuts(std::vector<int32_t>& label) {
  if (!(opt_.profile_kink_deg > 0)) return;
  for_each_object_voxel([&](std::size_t c, const Voxel&) {
    const int s = (*voxel_sv_ptr_)[c];
    label[c] = s >= 0 ? owner_[s] : -1;
  });
  const std::vector<detail::VoxelMoments>& sv_moments = sv_voxel_moments();
  ProfileCutOptions po;
  po.kink_deg = opt_.profile_kink_deg;
  po.slope_svs = opt_.profile_slope_svs;
  po.min_piece_svs = std::max(3, opt_.min_split_svs);
  const int np = int(parts_.size());
  for (int p = 0; p < np; ++p) {
    progress_.check_cancel();
    const std::vector<int> pl = parts_[p].polyline;
    if (pl.size() < 2 || pl.front() == pl.back()) continue;
    detail::VoxelMoments m;
    for (int s : pl) m.add(sv_moments[s]);
    if (detail::is_plate(m.principal_sd(), opt_.step_plate_ratio)) continue;
    std::vector<Voxel> at;
    for (int s : pl) at.push_back(sk_.positions[s]);
    std::vector<char> on_line(n_, 0), attached(pl.size(), 0);
    for (int s : pl) on_line[s] = 1;
    for (std::size_t i = 0; i < pl.size(); ++i)
      for (const auto& e : adj_[pl[i]]) attached[i] |= !on_line[e.first];
    const ProfileCuts pc = find_profile_cuts(solid_, label, p, at, po, attached);
    if (pc.cuts.empty()) continue;
    std::vector<int> bounds{0};
    bounds.insert(bounds.end(), pc.cuts.begin(), pc.cuts.end());
    bounds.push_back(int(pl.size()));
    const int pieces = int(bounds.size()) - 1;
    int keep = 0;  // the piece that stays p
    if (parts_[p].is_base) {
      double best = -1;  // the largest piece: the sum of its slices' areas
      for (int k = 0; k < pieces; ++k) {
        double volume = 0;
        for (int i = bounds[k]; i < bounds[k + 1]; ++i) volume += pc.radius[i] * pc.radius[i];
        if (volume > best) best = volume, keep = k;
      }
    }
    std::vector<int> id(pieces, p);
    for (int k = 0; k < pieces; ++k)
      if (k != keep) id[k] = int(parts_.size()), parts_.push_back(Part{});
    for (int k = 0; k < pieces; ++k) {
      parts_[id[k]].polyline.assign(pl.begin() + bounds[k], pl.begin() + bounds[k + 1]);
      // The pieces continue the kept one's limb, as Step 2.C's turning-point pieces do
      // (thumbnails fit a limb whole below its part count).
      parts_[id[k]].turning_piece = k != keep;
      if (k > keep) parts_[id[k]].parent = id[k - 1];
      if (k < keep) {  // runs toward the kept piece: outward from it
        parts_[id[k]].parent = id[k + 1];
        std::reverse(parts_[id[k]].polyline.begin(), parts_[id[k]].polyline.end());
      }
    }
    parts_[p].turning.clear();
    // Every SV of p (spurs and invalidated ones too) goes with its nearest polyline SV's piece.
    std::deque<int> queue;
    std::vector<int> piece_of(n_, -1);
    for (int k = 0; k < pieces; ++k)
      for (int i = bounds[k]; i < bounds[k + 1]; ++i) piece_of[pl[i]] = id[k], queue.push_back(pl[i]);
    while (!queue.empty()) {
      const int s = queue.front();
      queue.pop_front();
      owner_[s] = piece_of[s];
      for (const auto& e : adj_[s])
        if (piece_of[e.first] < 0 && owner_[e.first] == p) piece_of[e.first] = piece_of[s], queue.push_back(e.first);
    }
  }
}

// Pieces of one curved plate (a cap, a dome, a shell: skelform/parts/shell_merge.h) join.
// The cells are relabelled to their part's current root in place, as merge_unjustified_cuts
// does (later steps read them through merges.find()).
void Decomposer::merge_curved_plates(std::vector<int32_t>& part_of_cell, PartMerges& merges, int main_base) const {
  if (!(opt_.shell_thickness_ratio > 0)) return;
  relabel_cells_to_roots(part_of_cell, merges);
  ShellMergeOptions so;
  so.shell_thickness_ratio = opt_.shell_thickness_ratio;
  so.max_normal_angle_deg = opt_.shell_normal_angle_deg;
  so.max_bend_deg = opt_.shell_bend_deg;
  const int keep = main_base >= 0 ? merges.find(main_base) : -1;
  for (const PartMerge& m : plan_shell_merges(solid_, part_of_cell, int(parts_.size()), keep, so, &object_))
    merges.merge_into(m.victim, m.target);
}

// Parts that are two bodies stacked along an axis, narrower where they meet (a vase's foot under
// its body, a bust's plinth under its shoulders: skelform/parts/solid_waist.h), are cut across
// the waist: its far side (the smaller body) becomes a new part protruding from the rest, its
// voxels and skeleton SVs moved to it. Returns per part whether a cut was made next to it (both
// sides flagged; empty when none), for cut justification to judge those cuts.
std::vector<char> Decomposer::split_solid_waists(std::vector<int32_t>& part_of_cell, PartMerges& merges) {
  std::vector<char> judged;
  const SolidWaistOptions& wo = opt_.solid_waist;
  if (!(wo.ratio > 0)) return judged;
  const int np = int(parts_.size());
  const std::vector<int> root = merges.roots();
  std::vector<std::vector<Voxel>> voxels(np);
  std::vector<std::vector<char>> surface(np);  // per gathered voxel: a surface voxel
  int64_t surface_total = 0;
  const std::vector<uint8_t>& is_surface = object_.surface();
  const std::vector<std::size_t>& cells = object_.cells();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    surface_total += is_surface[i] ? 1 : 0;
    const int32_t p = part_of_cell[cells[i]];
    if (p < 0) continue;
    voxels[root[p]].push_back(object_.voxels()[i]);
    surface[root[p]].push_back(is_surface[i]);
  }
  // Bases only: a limb's waists lie across its own skeleton, where the profile cuts read them.
  std::vector<char> base(np, 0);
  for (int p = 0; p < np; ++p) base[root[p]] |= parts_[p].is_base ? 1 : 0;
  for (int r = 0; r < np; ++r) {
    if (root[r] != r || !base[r] || int64_t(voxels[r].size()) < int64_t(wo.min_voxels)) continue;
    const SolidWaist waist = find_solid_waist(voxels[r], wo);
    if (!waist.found) continue;
    // No new part below the tiny-part rule's share of the surface (merge_tiny_parts).
    int64_t far_surface = 0;
    for (std::size_t i = 0; i < voxels[r].size(); ++i) {
      const Voxel& v = voxels[r][i];
      const double d = (v[0] - waist.origin[0]) * waist.normal[0] + (v[1] - waist.origin[1]) * waist.normal[1] +
                       (v[2] - waist.origin[2]) * waist.normal[2];
      far_surface += surface[r][i] && d > 0 ? 1 : 0;
    }
    if (double(far_surface) < opt_.min_part_fraction * double(surface_total)) continue;
    const int q = split_by_plane(r, voxels[r], waist.origin, waist.normal, part_of_cell, merges);
    judged.resize(parts_.size(), 0);
    judged[r] = judged[q] = 1;
  }
  if (!judged.empty()) judged.resize(parts_.size(), 0);
  return judged;
}

}  // namespace detail
}  // namespace skelform
