// Stage 6, after cut justification (Skelform addition to §4.4): a curved plate is still one
// plate. A mushroom's cap, a dome or a shell has a curve skeleton that is a tree (or a net of
// loops) inside the shell, so the walk cuts it into pieces, and cut justification's plate rule
// does not join them: it asks for a union that is flat (its smallest spread at most a little
// more than the pieces'), and a curved union spreads across its thin direction.
//
// Here a part is a shell when its thickness, 2 V / S (V its voxels, S its surface voxels: both
// faces of a plate T voxels thick give 2 surface voxels per column, so 2 V / S = T), is at most
// shell_thickness_ratio x its middle extent (the middle principal spread x sqrt(12), the width
// of a flat piece). Two touching shells join when their union is a shell no thicker than
// union_thickness x the thicker of the two, the thinner at least similar_thickness x as thick
// as the other, and their thin directions (the smallest principal
// axes: the normals of flat pieces) differ by at most max_normal_angle_deg, so a seat and its
// back, plates meeting at a right angle, stay apart. Nor do they join where the surface bends
// along their contact (the bend): two pieces of a smooth dome continue each other there, while
// a shoe's upper standing on its sole meets it at a crease, though the pieces' overall thin
// directions, averaged over a curved upper, differ by less than a seat's and its back's. The
// bend is read at points of the contact: per point the angle between the two pieces' local thin
// directions (the smallest principal axes of each piece's voxels within bend_radius x the
// thicker piece's thickness), the median over the points; a bend over max_bend_deg keeps the
// pieces apart. Pairs are joined most nearly parallel first, the statistics summed after each
// join. docs/algorithms.md "Curved plates" has the measurements.
#pragma once

#include <cstdint>
#include <vector>

#include "skelform/parts/cut_justification.h"
#include "skelform/voxel/voxel_grid.h"

namespace skelform {

struct ShellMergeOptions {
  double shell_thickness_ratio = 0.3;   // a shell: 2 V / S at most this x its middle extent (0 = off)
  double union_thickness = 1.3;         // the union at most this x as thick as the thicker piece
  // The thinner piece at least this x as thick as the other: a fin on a flat fish's body, a
  // wing on a bird's, are thinner than what they leave (PSB at 128 without it: Bird 245 0.115
  // -> 0.351, Fish 221 0.161 -> 0.237).
  double similar_thickness = 0.7;
  double max_normal_angle_deg = 65.0;   // the pieces' thin directions at most this far apart
  int min_contact = 8;                  // voxel faces shared by the two pieces, at least
  // The contact's bend at most this (90: off). Measured at resolutions 80 and 128: a shoe's sole
  // and upper 54-76 degrees, a mushroom cap's pieces 22-31 (the cap's own curvature over the ball).
  double max_bend_deg = 50.0;
  // The ball of the local thin directions: this x the thicker piece's thickness (2 V / S), at
  // least 3 voxels. At 2 the ball is hardly wider than the cap is thick (2 V / S reads 0.6 x
  // the true thickness there), and a half-ball on either side of the contact has no clear thin
  // direction (the cap's pieces read 45-67 degrees).
  double bend_radius = 3.0;
};

// The joins, in the order made (victim into target; a target may have absorbed earlier victims,
// never a victim of an earlier join). `part_of_cell`: per grid cell a part in [0, num_parts) or
// -1. `keep_part` is never a victim (-1: none). `object`, when the caller has it: the solid's
// ObjectVoxels, which the sweep then visits instead of every cell of the grid (the same
// result, at the cost of the object). Deterministic. Throws InvalidInputError on options out of
// range, labels that do not match the grid or object voxels of a grid of other dimensions.
std::vector<PartMerge> plan_shell_merges(const VoxelGrid& solid, const std::vector<int32_t>& part_of_cell,
                                         int num_parts, int keep_part, const ShellMergeOptions& options = {},
                                         const ObjectVoxels* object = nullptr);

}  // namespace skelform
