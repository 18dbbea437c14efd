// Stage 6 (§4.4), the result of the decomposition (detail/decomposer.h): contiguous part ids,
// limbs and parents, and every part's skeleton polyline.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "decomposer.h"

namespace skelform {
namespace detail {

// Contiguous ids for the surviving parts: the main base first, then by lowest SV index.
// Returns the final id of every internal part (merged parts take their root's) and sets
// num_parts.
std::vector<int> Decomposer::final_part_ids(PartMerges& merges, int main_base, int& num_parts) const {
  const int np = int(parts_.size());
  std::vector<int> roots;
  for (int p = 0; p < np; ++p)
    if (merges.find(p) == p) roots.push_back(p);
  std::vector<int> lowest_sv(np, std::numeric_limits<int>::max());
  for (int s = n_ - 1; s >= 0; --s)
    if (owner_[s] >= 0) lowest_sv[merges.find(owner_[s])] = s;
  std::sort(roots.begin(), roots.end(), [&](int a, int b) {
    if ((a == main_base) != (b == main_base)) return a == main_base;
    if (lowest_sv[a] != lowest_sv[b]) return lowest_sv[a] < lowest_sv[b];
    return a < b;
  });
  std::vector<int> final_id(np, -1);
  for (std::size_t i = 0; i < roots.size(); ++i) final_id[roots[i]] = int(i);
  for (int p = 0; p < np; ++p) final_id[p] = final_id[merges.find(p)];
  num_parts = int(roots.size());
  return final_id;
}

// Limbs: follow turning-point cuts back to the first piece. A piece whose chain reaches a part
// merged into the base (or into another limb's piece) keeps its own id: a limb never contains
// the body. Parents: the part each one protrudes from or was cut from.
void Decomposer::link_limbs_and_parents(PartDecomposition& out, PartMerges& merges,
                                        const std::vector<int>& final_id) const {
  const int np = int(parts_.size());
  out.part_limb.assign(out.num_parts, -1);
  for (int p = 0; p < np; ++p) {
    if (merges.find(p) != p) continue;
    int root = p;
    while (parts_[root].turning_piece && parts_[root].parent >= 0) root = parts_[root].parent;
    int limb = final_id[root];
    if (limb == out.base_part && final_id[p] != out.base_part) limb = final_id[p];
    out.part_limb[final_id[p]] = limb;
  }
  out.part_parent.assign(out.num_parts, -1);
  for (int p = 0; p < np; ++p) {
    if (merges.find(p) != p || parts_[p].parent < 0) continue;
    const int q = final_id[p], par = final_id[merges.find(parts_[p].parent)];
    if (par != q) out.part_parent[q] = par;
  }
  // A stub merged into its limb's next piece hands that piece its own parent (the body).
  for (int p : joint_stubs_) {
    if (parts_[p].parent < 0) continue;
    const int q = final_id[merges.find(p)], par = final_id[merges.find(parts_[p].parent)];
    if (par != q) out.part_parent[q] = par;
  }
  for (int q = 0; q < out.num_parts; ++q) {
    const int l = out.part_limb[q];
    if (l < 0 || out.part_limb[l] != l) out.part_limb[q] = q;  // the limb's root piece was merged away
  }
}

// Part skeleton polyline: the longest path (Euclidean, along the SV graph) through the part's
// skeleton SVs, found by two farthest-vertex searches.
std::vector<int> Decomposer::longest_path_in_part(const std::vector<int32_t>& sv_part, int part) const {
  std::vector<char> in(n_, 0);
  int first = -1;
  for (int s = 0; s < n_; ++s)
    if (sv_part[s] == part) {
      in[s] = 1;
      if (first < 0) first = s;
    }
  if (first < 0) return {};
  const int a = detail::farthest_vertex(detail::shortest_paths(adj_, first, &in), first);
  const detail::ShortestPaths from_a = detail::shortest_paths(adj_, a, &in);
  const int b = detail::farthest_vertex(from_a, a);
  std::vector<int> path;
  for (int s = b; s >= 0; s = from_a.previous[s]) path.push_back(s);
  return path;
}

// Every part's skeleton polyline; protruding parts run outward (first SV nearest the parent).
void Decomposer::trace_part_skeletons(PartDecomposition& out, PartMerges& merges,
                                      const std::vector<int>& final_id) const {
  out.part_skeletons.assign(out.num_parts, {});
  for (int p = 0; p < out.num_parts; ++p) out.part_skeletons[p] = longest_path_in_part(out.sv_part, p);
  for (int p = 0; p < int(parts_.size()); ++p) {
    if (merges.find(p) != p || parts_[p].polyline.empty() || parts_[p].is_base) continue;
    auto& path = out.part_skeletons[final_id[p]];
    if (path.size() >= 2) {
      const int start = parts_[p].polyline.front();
      if (path.back() == start) std::reverse(path.begin(), path.end());
    }
  }
}

// From the walk's parts to the result: voxel labels, tiny parts merged, contiguous ids, limbs,
// parents and skeleton polylines.
void Decomposer::finish(PartDecomposition& out) {
  // Internal part per cell, written straight into the output and renumbered below.
  std::vector<int32_t>& part_of_cell = out.voxel_labels;
  std::vector<int64_t> count = label_voxels_by_owner(part_of_cell);
  std::vector<int64_t> surface_count;
  const int64_t surface_total = count_surface_voxels(part_of_cell, surface_count);
  PartMerges merges(int(parts_.size()));
  const int main_base = largest_base_part(count);
  merge_tiny_parts(merges, count, surface_count, surface_total, main_base);
  merge_unjustified_cuts(part_of_cell, merges, main_base);
  merge_joint_stubs(merges, count, main_base);
  merge_curved_plates(part_of_cell, merges, main_base);
  split_plate_waists(part_of_cell, merges);
  // The stacked bodies' cuts are new: cut justification judges them, and them only.
  const std::vector<char> waist_parts = split_solid_waists(part_of_cell, merges);
  if (std::find(waist_parts.begin(), waist_parts.end(), 1) != waist_parts.end())
    merge_unjustified_cuts(part_of_cell, merges, main_base, &waist_parts);
  const std::vector<int> final_id = final_part_ids(merges, main_base, out.num_parts);

  out.base_part = main_base >= 0 ? 0 : -1;
  out.part_voxel_counts.assign(out.num_parts, 0);
  for_each_object_voxel([&](std::size_t c, const Voxel&) {
    const int p = part_of_cell[c];
    if (p < 0) return;
    out.voxel_labels[c] = final_id[p];
    ++out.part_voxel_counts[final_id[p]];
  });
  out.sv_part.assign(n_, -1);
  for (int s = 0; s < n_; ++s)
    if (owner_[s] >= 0 && !invalid_[s]) out.sv_part[s] = final_id[owner_[s]];
  link_limbs_and_parents(out, merges, final_id);
  trace_part_skeletons(out, merges, final_id);
}

}  // namespace detail
}  // namespace skelform
