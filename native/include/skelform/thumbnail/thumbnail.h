// The thumbnail of one budget (thumb_<B>.json, thumb_<B>.skt): parts as chains of rings in their
// frames (§3.2.3), and what every writer and viewer does with one: count its d-cylinders, round
// its numbers, bound the twist between its rings, mesh it. fit_thumbnail.h makes one.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "skelform/thumbnail/dcylinder.h"
#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {

// Part of a thumbnail (thumb_<B>.json): consecutive rings bound one d-cylinder.
struct ThumbnailPart {
  int id = 0;
  std::array<int, 3> color{0, 0, 0};
  PartFrame frame;
  std::vector<Ring> rings;  // ascending x, >= 2
  // Rounded free ends (docs/thumbnails.md, "Rounded free ends"): the depth, in local X units,
  // of a half-ellipsoid dome on the first ring (towards -X) and on the last ring (towards +X);
  // its semi-axes are the ring's radii and the depth. 0 = the end is closed flat (§3.2.3.2).
  // Finite and >= 0; thumb_<B>.json writes "caps" only when one is non-zero.
  std::array<double, 2> caps{0.0, 0.0};
};

// How thumb_<B>.skt stores lengths (thumbnail_binary.h).
struct ThumbnailBinaryEncoding {
  int version = 3;                         // layout: 2 (fixed fields) or 3 (entropy-coded)
  int unit_exponent = 0;                   // unit = 2^unit_exponent, in -126..127 (v3: the offset's unit)
  std::array<double, 3> offset{0, 0, 0};   // world point the origins are stored from (multiple of unit)
  int precision_bits = 8;                  // v3: a part's lengths within +-2^bits of its own unit
  std::vector<int> part_unit_exponents;    // v3: unit of each part (in part order) = 2^e
  std::vector<int> part_rotation_axes;     // v3, from a file: each part's implied quaternion axis (or empty)
};

struct Thumbnail {
  int budget = 0;                      // requested number of d-cylinders
  std::vector<ThumbnailPart> parts;    // ascending id
  std::vector<int> dropped_parts;      // ids dropped because budget < number of parts (ascending)
  // Set by read_thumbnail_binary: the file's encoding, which write_thumbnail_binary then reuses
  // so a thumbnail read from a .skt file is written back byte for byte. Not part of the JSON.
  std::optional<ThumbnailBinaryEncoding> binary_encoding;

  int num_dcylinders() const;
};

// All d-cylinders of a thumbnail as one mesh (one chain per part).
DCylinderMesh thumbnail_mesh(const Thumbnail& thumbnail, const DCylinderMeshOptions& options = {});

// Twist between two consecutive rings of one part (docs/thumbnails.md, "No twisted sheets"):
// the rings share the part's frame, so a twist is the ellipse's long axis swapping between Y
// and Z; a sheet shows when both rings are elongated, the other way round. With s = ln(ry/rz)
// of each: min(|s_a|, |s_b|) when the signs differ, else 0 (0 also for a degenerate ring).
double ring_twist(const Ring& a, const Ring& b);
// fit_thumbnail keeps every pair of consecutive rings at most this twisted: one of two rings
// whose long axes cross is at most 1.5 : 1.
constexpr double kMaxRingTwist = 0.405465108108164;  // ln 1.5
// Bring the twist of every consecutive pair to at most max_twist by making the rounder ring of
// the pair rounder at its own area (ry * rz kept).
void bound_ring_twist(std::vector<Ring>& rings, double max_twist = kMaxRingTwist);
// The same with a bound per pair: rings k and k + 1 at most max_twist[k] (missing = kMaxRingTwist).
// fit_thumbnail bounds each pair by the twist of the slices at its two rings as well: rings
// whose slices do not cross do not cross either.
void bound_ring_twist(std::vector<Ring>& rings, const std::vector<double>& max_twist);

// Re-round a thumbnail's numbers the way fit_thumbnail does (lengths to `quantum`, a power of
// ten; rotation to 3 decimals; colours clamped to 0..255). Idempotent.
void quantize_thumbnail(Thumbnail& thumbnail, double quantum);

}  // namespace skelform
