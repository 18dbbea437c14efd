// D-cylinder geometry (§3.2.3.2, Fig. 3.5): an upper and a lower ellipse joined by n_seg
// quadrangles that divide both ellipses uniformly, with a colour. Skelform places d-cylinders
// in a part's PCA frame (fit_thumbnail.h): ellipse planes are perpendicular to local X, the
// alpha radius runs along local Y and the beta radius along local Z. One mesh generator serves
// Blender, glTF export and the web viewer alike.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {

// One ellipse ("ring") of a d-cylinder chain, in a part's local frame.
struct Ring {
  double x = 0.0;          // plane X = x
  double cy = 0.0;         // centre (x, cy, cz)
  double cz = 0.0;
  double ry = 0.0;         // radius along local Y (alpha)
  double rz = 0.0;         // radius along local Z (beta)
};

// A single d-cylinder in world space terms of the dissertation: Center upper/lower, Radius
// upper/lower (alpha, beta), n_seg, colour — here with the frame that orients its ellipses.
struct DCylinder {
  PartFrame frame;
  Ring lower;  // (x1, y1, z1), (alpha1, beta1)
  Ring upper;  // (x2, y2, z2), (alpha2, beta2)
  std::array<int, 3> color{200, 200, 200};
};

struct DCylinderMeshOptions {
  int n_seg = 36;           // quadrangles around the body (§3.2.3.2 default 36); 3..1024
  bool quads = false;       // body and dome bands as quads (the fans at the ends stay triangles)
  // One closed tube per part through all its rings (no inner caps between consecutive
  // d-cylinders that share a ring) instead of one closed mesh per d-cylinder.
  bool merge_part_rings = true;
};

// Mesh arrays ready for numpy / Blender foreach_set / glTF: vertices V x 3; triangles T x 3 and
// (with quads) quads Q x 4, indices into vertices. Per face: part id and d-cylinder index
// (global, in thumbnail order). Per vertex and per part: colours. Every closed component is
// consistently oriented with outward normals (counter-clockwise seen from outside).
struct DCylinderMesh {
  std::vector<double> vertices;          // V*3
  std::vector<int32_t> triangles;        // T*3
  std::vector<int32_t> triangle_part;    // T
  std::vector<int32_t> triangle_dcylinder;  // T
  std::vector<int32_t> quads;            // Q*4 (only with options.quads)
  std::vector<int32_t> quad_part;        // Q
  std::vector<int32_t> quad_dcylinder;   // Q
  std::vector<uint8_t> vertex_colors;    // V*3, 0..255
  std::vector<int32_t> vertex_part;      // V

  std::size_t num_vertices() const { return vertices.size() / 3; }
  std::size_t num_triangles() const { return triangles.size() / 3; }
  std::size_t num_quads() const { return quads.size() / 4; }
};

// Append a chain of rings (ascending x; >= 2) of one part to `mesh`: a closed tube through all
// rings closed at each end — flat (a fan round the ring's centre) where caps[e] is 0, else by a
// half-ellipsoid dome of depth caps[e] on the end ring (caps[0] towards -X on the first ring,
// caps[1] towards +X on the last; ThumbnailPart::caps). dcylinder_base is the global index of
// its first d-cylinder; a dome's faces belong to its end d-cylinder. Radii below zero are
// treated as zero. Throws InvalidInputError on bad options, rings or caps (negative, non-finite).
void append_ring_chain(DCylinderMesh& mesh, const PartFrame& frame, const std::vector<Ring>& rings, int part_id,
                       const std::array<int, 3>& color, int dcylinder_base, const DCylinderMeshOptions& options = {},
                       const std::array<double, 2>& caps = {0.0, 0.0});

// Latitude steps of a dome for n_seg segments round a ring: n_seg / 4 rounded up, within 2..16
// (9 at the default 36: its volume is 1.3 % under the half-ellipsoid's 2/3 pi ry rz depth).
int dome_latitudes(int n_seg);

// The one check of a ring chain's cap depths (ThumbnailPart::caps), for the mesh generator and
// both thumbnail writers: InvalidInputError "<where>: cap depths must be finite and >= 0, ..."
// unless both are finite and >= 0.
void check_cap_depths(const std::array<double, 2>& caps, const std::string& where);

// One d-cylinder alone: a closed mesh with two caps.
DCylinderMesh dcylinder_mesh(const DCylinder& cylinder, const DCylinderMeshOptions& options = {});

// Signed volume of the triangles and quads (quads split along their first diagonal): positive
// for closed outward-oriented meshes. For tests and sanity checks.
double signed_volume(const DCylinderMesh& mesh);

}  // namespace skelform
