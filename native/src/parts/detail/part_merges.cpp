// Stage 6 (§4.4), after the walk (detail/decomposer.h): voxels labelled by their SV's part, then
// tiny parts merged (noise), cuts the shape does not justify merged (parts/cut_justification.h),
// joint stubs merged into their limb, and plates cut at a waist (parts/plate_waist.h).
#include <array>
#include <cstdint>
#include <vector>

#include "decomposer.h"
#include "voxel_moments.h"
#include "skelform/core/vec3.h"
#include "skelform/parts/cut_justification.h"
#include "skelform/parts/plate_waist.h"

namespace skelform {
namespace detail {

// Voxel -> SV -> part (invalidated SVs hand their voxels to the part that owns them): the
// internal part of every object voxel into part_of_cell, a grid-sized buffer that is -1 at the
// background (its object voxels are overwritten). Returns the voxels per part.
std::vector<int64_t> Decomposer::label_voxels_by_owner(std::vector<int32_t>& part_of_cell) const {
  std::vector<int64_t> count(parts_.size(), 0);
  for_each_object_voxel([&](std::size_t c, const Voxel&) {
    const int s = (*voxel_sv_ptr_)[c];
    const int p = s >= 0 ? owner_[s] : -1;
    part_of_cell[c] = p;
    if (p >= 0) ++count[p];
  });
  return count;
}

// Choice: a part's size for the tiny-part rule is its number of surface voxels (what the eye
// and the per-face labels see: a thin leg has little volume but a fair share of the surface).
// Returns the surface voxels per part into `per_part` and all surface voxels.
int64_t Decomposer::count_surface_voxels(const std::vector<int32_t>& part_of_cell,
                                         std::vector<int64_t>& per_part) const {
  const GridGeometry& g = solid_.geometry;
  per_part.assign(parts_.size(), 0);
  int64_t total = 0;
  auto add_surface = [&](const Voxel& v) {
    const int p = part_of_cell[g.index(v)];
    if (p >= 0) ++per_part[p];
    ++total;
  };
  if (!surface_.surface_voxels.empty()) {
    for (const Voxel& v : surface_.surface_voxels)
      if (solid_.at(v)) add_surface(v);
  } else {
    for (std::size_t i = 0; i < object_.size(); ++i)
      if (object_.surface()[i]) add_surface(object_.voxels()[i]);
  }
  return total;
}

// The base of the largest component (most voxels; ties: the lower id), -1 without a base.
int Decomposer::largest_base_part(const std::vector<int64_t>& count) const {
  int main_base = -1;
  for (int p = 0; p < int(parts_.size()); ++p)
    if (parts_[p].is_base && (main_base < 0 || count[p] > count[main_base])) main_base = p;
  return main_base;
}

// Where tiny part `victim` goes: its skeleton neighbour (through SV graph edges) with the most
// voxels (ties: the lower id); for an isolated component, the part with the nearest SV. -1 when
// it is the only part.
int Decomposer::merge_target(int victim, PartMerges& merges, const std::vector<int64_t>& count) const {
  int best = -1;
  for (int s = 0; s < n_; ++s) {
    if (owner_[s] < 0 || merges.find(owner_[s]) != victim) continue;
    for (auto& e : adj_[s]) {
      if (owner_[e.first] < 0) continue;
      const int q = merges.find(owner_[e.first]);
      if (q == victim) continue;
      if (best < 0 || count[q] > count[best] || (count[q] == count[best] && q < best)) best = q;
    }
  }
  if (best >= 0) return best;
  double bd = kInf;
  for (int s = 0; s < n_; ++s) {
    if (owner_[s] < 0 || merges.find(owner_[s]) != victim) continue;
    for (int t = 0; t < n_; ++t) {
      if (owner_[t] < 0) continue;
      const int q = merges.find(owner_[t]);
      if (q == victim) continue;
      const double d = dist(sk_.positions[s], sk_.positions[t]);
      if (d < bd) {
        bd = d;
        best = q;
      }
    }
  }
  return best;
}

// Tiny parts are noise: each part below min_part_fraction of the surface voxels merges into
// merge_target(), smallest first, until none is left (the main base is never merged away).
void Decomposer::merge_tiny_parts(PartMerges& merges, std::vector<int64_t>& count, std::vector<int64_t>& surface_count,
                                  int64_t surface_total, int main_base) const {
  const int np = int(parts_.size());
  const double min_count = opt_.min_part_fraction * double(surface_total);
  for (;;) {
    int victim = -1;
    for (int p = 0; p < np; ++p) {
      if (merges.find(p) != p || p == main_base) continue;
      if (double(surface_count[p]) >= min_count) continue;
      if (victim < 0 || surface_count[p] < surface_count[victim]) victim = p;
    }
    if (victim < 0) break;
    const int best = merge_target(victim, merges, count);
    if (best < 0) break;  // the only part
    merges.merge_into(victim, best);
    count[best] += count[victim];
    count[victim] = 0;
    surface_count[best] += surface_count[victim];
    surface_count[victim] = 0;
  }
}

// Leftovers at a joint: when Step 2.C cuts a limb at a turning point right where it leaves the
// body, its body-side piece is a stub (the biped's hip in its own frame: 175 voxels against the
// thigh's 1347) that shows as a wedge between body and limb. A limb root piece with one
// turning-point piece cut from it, below joint_stub_ratio of that piece's voxels, joins it.
void Decomposer::merge_joint_stubs(PartMerges& merges, std::vector<int64_t>& count, int main_base) const {
  if (!(opt_.joint_stub_ratio > 0.0)) return;
  const int np = int(parts_.size());
  for (int p = 0; p < np; ++p) {
    if (merges.find(p) != p || p == main_base || parts_[p].turning_piece || parts_[p].parent < 0) continue;
    int child = -1, children = 0;
    for (int q = 0; q < np; ++q)
      if (merges.find(q) == q && q != p && parts_[q].turning_piece && parts_[q].parent >= 0 &&
          merges.find(parts_[q].parent) == p) {
        child = q;
        ++children;
      }
    if (children != 1 || !(double(count[p]) < opt_.joint_stub_ratio * double(count[child]))) continue;
    merges.merge_into(p, child);
    count[child] += count[p];
    count[p] = 0;
    joint_stubs_.push_back(p);
  }
}

// Every object cell's part relabelled to the part's current root, in place (no grid-sized copy).
void Decomposer::relabel_cells_to_roots(std::vector<int32_t>& part_of_cell, PartMerges& merges) const {
  const std::vector<int> root = merges.roots();
  for_each_object_voxel([&](std::size_t c, const Voxel&) {
    if (part_of_cell[c] >= 0) part_of_cell[c] = root[std::size_t(part_of_cell[c])];
  });
}

// Cuts the shape does not justify (parts/cut_justification.h) are removed by merging their two
// sides, after the tiny parts are gone (their cuts are noise, not evidence). The cells are
// relabelled to their part's current root in place (no grid-sized copy): every later step
// reads them through merges.find(), which gives a root the same answer as any part merged
// into it.
void Decomposer::merge_unjustified_cuts(std::vector<int32_t>& part_of_cell, PartMerges& merges, int main_base,
                                        const std::vector<char>* judged) const {
  if (!opt_.merge_unjustified_cuts) return;
  const int np = int(parts_.size());
  relabel_cells_to_roots(part_of_cell, merges);
  CutJustificationInput in;
  in.solid = &solid_;
  in.part_of_cell = &part_of_cell;
  in.object_voxels = &object_;
  in.num_parts = np;
  in.part_svs.assign(np, {});
  for (int s = 0; s < n_; ++s)
    if (owner_[s] >= 0 && !invalid_[s]) in.part_svs[merges.find(owner_[s])].push_back(s);
  in.sv_positions = &sk_.positions;
  in.sv_radius = &radius_;
  in.sv_adjacency = &adj_;
  in.keep_part = main_base >= 0 ? merges.find(main_base) : -1;
  in.part_parent.assign(np, -1);
  for (int q = 0; q < np; ++q) {  // the pieces merged into a part bring their parents
    if (parts_[q].parent < 0) continue;
    const int p = merges.find(q), par = merges.find(parts_[q].parent);
    if (par != p) in.part_parent[p] = par;
  }
  if (judged) in.judged = *judged;
  for (const PartMerge& m : plan_unjustified_cut_merges(in, opt_.cut_justification))
    merges.merge_into(m.victim, m.target);
}

// Plates with a waist between two lobes (skelform/parts/plate_waist.h: two lenses joined by a
// bridge) become two parts after cut justification: the waist's far side (the smaller lobe) is
// a new part protruding from the rest, its voxels and skeleton SVs moved to it. One pass: the
// lobes are not searched again.
void Decomposer::split_plate_waists(std::vector<int32_t>& part_of_cell, PartMerges& merges) {
  if (opt_.plate_waist.ratio <= 0) return;
  const int np = int(parts_.size());
  const PlateWaistOptions& wo = opt_.plate_waist;
  // find_plate_waist looks no further than a part's moments unless it is a plate of at least
  // min_voxels voxels: one pass of moments picks those, and only their voxels are gathered.
  const std::vector<int> root = merges.roots();
  // A cell's part is its SV's owner (label_voxels_by_owner; the merges since only relabelled
  // cells to roots), so a part's moments are the sums of its SVs' (exact in any order: sums of
  // whole numbers far below 2^53).
  std::vector<detail::VoxelMoments> moments(np);
  const std::vector<detail::VoxelMoments>& sv_moments = sv_voxel_moments();
  for (int s = 0; s < n_; ++s)
    if (owner_[s] >= 0) moments[root[owner_[s]]].add(sv_moments[s]);
  std::vector<char> plate(np, 0);
  bool any_plate = false;
  for (int r = 0; r < np; ++r) {
    plate[r] = moments[r].n > 0 && moments[r].n >= double(wo.min_voxels) &&
               detail::is_plate(moments[r].principal_sd(), wo.thickness_ratio);
    any_plate |= plate[r] != 0;
  }
  if (!any_plate) return;
  std::vector<std::vector<Voxel>> voxels(np);
  for_each_object_voxel([&](std::size_t c, const Voxel& v) {
    if (part_of_cell[c] >= 0 && plate[root[part_of_cell[c]]]) voxels[root[part_of_cell[c]]].push_back(v);
  });
  for (int r = 0; r < np; ++r) {
    if (voxels[r].empty()) continue;
    const PlateWaist waist = find_plate_waist(voxels[r], opt_.plate_waist);
    if (!waist.found) continue;
    // voxels[r] are the cells whose root is r: the merges have not changed since they were
    // gathered, and the new parts of earlier waists took cells of their own lobe only.
    split_by_plane(r, voxels[r], waist.origin, waist.normal, part_of_cell, merges);
  }
}

// The voxels of part r (its root) on the far side of the plane (dot(v - origin, normal) > 0)
// and its skeleton SVs there become a new part protruding from r; returns its id.
int Decomposer::split_by_plane(int r, const std::vector<Voxel>& voxels, const std::array<double, 3>& origin,
                               const std::array<double, 3>& normal, std::vector<int32_t>& part_of_cell,
                               PartMerges& merges) {
  const auto far_side = [&](const Voxel& v) {
    return (v[0] - origin[0]) * normal[0] + (v[1] - origin[1]) * normal[1] + (v[2] - origin[2]) * normal[2] > 0;
  };
  const int q = int(parts_.size());
  parts_.push_back(Part{});
  parts_[q].parent = r;
  merges.add_part();
  const GridGeometry& g = solid_.geometry;
  for (const Voxel& v : voxels)
    if (far_side(v)) part_of_cell[g.index(v)] = q;
  for (int s = 0; s < n_; ++s) {
    if (owner_[s] < 0 || invalid_[s] || merges.find(owner_[s]) != r) continue;
    if (far_side(sk_.positions[s])) owner_[s] = q;
  }
  return q;
}

}  // namespace detail
}  // namespace skelform
