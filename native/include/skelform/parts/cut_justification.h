// Stage 6, last step (Skelform addition to §4.4): a cut between two neighbouring parts stays
// only where the shape justifies it; otherwise the two parts are merged. The dissertation's
// walk cuts wherever the skeleton branches or turns, which is right for limbs and wrong for
// plates (a table top whose curve skeleton branches at every leg), smooth bodies (a vessel
// cut into rings) and loops. docs/algorithms.md "Cut justification" has the measurements
// behind every threshold.
//
// A cut between parts A and B is justified, and kept, when any of these holds:
//  - radius: the thinner side's radius Radius(K) (Eq. 4.4, median over the half of its
//    skeleton nearest the cut) is below cut_radius_ratio x the thicker side's;
//  - crease: the surface along the cut is concave (the minima rule): at least crease_share of
//    the surface voxels on the cut are concave, their integral-volume fraction (the share of a
//    ball of crease_ball_radius voxels that lies inside the solid: about 1/2 on a plane, 3/4
//    in a right-angled concave crease, less on convex edges) at least crease_concavity above
//    the model's median over its surface voxels (its flat surface at this digitisation);
//  - loops: A and B lie on different skeleton cycles, or one on a cycle and the other not (a
//    handle, the rim of a lens frame is one part; what hangs off it is another);
// and, when either side is a plate (a part thin in one direction: the smallest standard
// deviation of its voxels at most plate_thickness_ratio x the middle one), instead of the
// radius rule: the cut is justified unless the union of the two is a plate no thicker than
// plate_union_thickness x the plate side(s) (two pieces of one table top, or a corner of it
// the skeleton gave to a leg). A plate meeting a non-plate (a wing on a body) or a plate at an
// angle (a seat and its back) keeps its cut: Radius(K) on a plate measures the width of the
// strip of plate an SV sees, not a thickness.
// The radius rule only removes cuts the walk made, between a part and the part it protrudes
// from or was cut from: two sibling parts that touch (the front legs of a cow, two fingers)
// are not one part because they are equally thick. Pieces of a plate merge whatever their
// relation.
// Unjustified cuts are removed one at a time, the most clearly unjustified first (highest
// radius ratio), the statistics of the merged part updated after each merge.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "skelform/voxel/voxel_grid.h"

namespace skelform {

// When a cut between two parts is justified (the rules above).
struct CutJustificationOptions {
  // A cut is justified when the thinner side's radius is below this x the thicker side's.
  double cut_radius_ratio = 0.7;
  // A surface voxel lies in a concave crease when its integral-volume fraction exceeds the
  // model's median by this.
  double crease_concavity = 0.08;
  double crease_share = 0.3;  // a cut is justified when at least this share of its surface voxels lie in a crease
  // Radius in voxels of the ball of the integral-volume concavity (scaled with the resolution).
  double crease_ball_radius = 3.0;
  // A crease justifies a cut only when at least this many of the 8 angular sectors round it have
  // most of their surface voxels creased (0: off).
  int crease_min_sectors = 1;
  double plate_thickness_ratio = 0.35;  // a part is a plate when its thinnest spread is at most this x its middle one
  // Two plates side by side are one plate when their union is at most this x as thick as the
  // thicker.
  double plate_union_thickness = 1.3;
  // A skeleton cycle (a handle, a ring) needs at least this many skeleton voxels to count as a
  // loop; shorter ones are noise.
  int min_cycle_svs = 8;
};



struct CutJustificationInput {
  const VoxelGrid* solid = nullptr;
  const std::vector<int32_t>* part_of_cell = nullptr;  // per cell: part id in [0, num_parts), -1 background
  int num_parts = 0;
  std::vector<std::vector<int>> part_svs;              // per part: its skeleton SVs
  const std::vector<Voxel>* sv_positions = nullptr;    // voxel coordinates
  const std::vector<double>* sv_radius = nullptr;      // Radius(K), voxels
  const std::vector<std::vector<std::pair<int, double>>>* sv_adjacency = nullptr;  // SV graph
  int keep_part = -1;                                  // never merged into another (the main base)
  std::vector<int> part_parent;                        // per part: the part it protrudes from or was cut from, -1
  // When the caller has it: the solid's ObjectVoxels, which the sweeps then visit
  // instead of every cell of the grid (the same result when part_of_cell is -1 at the
  // background, at the cost of the object).
  const ObjectVoxels* object_voxels = nullptr;
  // When not empty, per part: only a cut with a judged side may be merged (a second pass over
  // new cuts leaves the cuts judged before alone). A part merged into another makes it judged.
  std::vector<char> judged;
};

// One merge: `victim` joins `target` (both ids of the input; later merges may name a target
// that has itself absorbed others, never a victim of an earlier merge).
struct PartMerge {
  int victim = -1;
  int target = -1;
};

// The merges that remove every unjustified cut, in the order they were made. Deterministic.
std::vector<PartMerge> plan_unjustified_cut_merges(const CutJustificationInput& input,
                                                   const CutJustificationOptions& options);

}  // namespace skelform
