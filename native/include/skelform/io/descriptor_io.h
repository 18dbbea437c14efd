// Stage 9 files (docs/formats.md): the thumbnail descriptor thumb_<B>.json
// (format "skelform.thumbnail") and the shape descriptor shape.json (format "skelform.shape"),
// both version 1. Writers give deterministic bytes: fixed key order, no spaces, compact numbers
// (compact_number.h, <= 5 significant digits). Readers reject a wrong "format", an unknown major
// version, malformed JSON and missing or ill-typed fields with FormatError naming the field;
// unknown extra keys are ignored (minor additions stay readable).
//
// thumb_<B>.json:
//   {"format":"skelform.thumbnail","version":1,"budget":B,
//    "parts":[{"id":k,"color":[r,g,b],"frame":{"origin":[x,y,z],"rotation":[[..],[..],[..]]},
//              "rings":[{"x":x,"center":[y,z],"radii":[ry,rz]},...],
//              "caps":[d_lo,d_hi]},...],   <- only when a cap is non-zero
//    "dropped_parts":[ids]}            <- only when parts were dropped (budget < parts)
//   world = origin + rotation · local; ring planes are perpendicular to local X; consecutive
//   rings of a part bound one d-cylinder (so a part with n d-cylinders stores n + 1 rings).
//   "caps" (an additive optional field, version stays 1; ThumbnailPart::caps): depths of the
//   half-ellipsoid domes on the first ring (towards -X) and the last (towards +X), finite and
//   >= 0; omitted = [0, 0] = flat ends, so thumbnails without caps keep their bytes. The
//   writer throws InvalidInputError on a negative or non-finite cap, the reader FormatError.
//
// shape.json:
//   {"format":"skelform.shape","version":1,"mesh_hash":"16 hex digits","voxel_size":v,
//    "quantum":q,"options":{"slice_spacing","sample_density","min_samples_per_part",
//    "max_samples","profile_sectors","seed"},
//    "parts":[{"id","color","frame":{"origin","rotation"},"extent":[x_min,x_max],"area",
//              "samples","skeleton":[[x,y,z],...],
//              "slices":[{"x","center":[y,z],"rw","rh","n","profile":[...]},...]},...]}
//   (n = samples in the slice, 0 = interpolated; profile = BodySlice::profile).
//   Optional per part (and limb): "parent" (the part it protrudes from or was cut from).
//   Optional (minor addition, readers without it ignore it): "limbs":[{same keys as a part,
//   "members":[part ids, >= 2]},...] — limbs cut at turning points, measured whole
//   (ShapeDescriptor::limbs). A thumbnail part whose id is a limb's id and that was fitted
//   below the part count covers all the limb's members.
#pragma once

#include <string>

#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {

// Largest magnitude of a length or coordinate the readers accept (and the binary writer
// writes): a mesh Skelform accepts has no coordinate beyond it (the input limit), and bounded
// numbers keep the fit's arithmetic finite. Areas are exempt.
constexpr double kMaxDescriptorMagnitude = 1e15;

constexpr int kThumbnailFormatVersion = 1;
constexpr int kShapeFormatVersion = 1;

std::string write_thumbnail_json(const Thumbnail& thumbnail);
Thumbnail read_thumbnail_json(const std::string& text);  // throws FormatError

std::string write_shape_json(const ShapeDescriptor& shape);
ShapeDescriptor read_shape_json(const std::string& text);  // throws FormatError

// File helpers: exact bytes of the writers; I/O failures throw InvalidInputError with the path.
void save_thumbnail(const Thumbnail& thumbnail, const std::string& path);
Thumbnail load_thumbnail(const std::string& path);
void save_shape(const ShapeDescriptor& shape, const std::string& path);
ShapeDescriptor load_shape(const std::string& path);

}  // namespace skelform
