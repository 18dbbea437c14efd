// Compact binary thumbnail descriptor (thumb_<B>.skt): the content of thumb_<B>.json in a
// fixed little-endian layout, for shipping thumbnails where bytes count (a web gallery, an
// asset-library index). Why a second encoding: the JSON format spends its bytes on key names —
// even a single part with 7 d-cylinders needs ~590 B of JSON at 3 significant digits — so the
// size targets of the thumbnails (<= 450 / 850 / 2048 B at 7 / 20 / 50 d-cylinders) are out
// of reach for it; this layout stores 23 B per part and 10 B per ring.
//
// Layout (all integers little-endian):
//   header   "SKTH" | u8 version (2; 1 is read) | i8 e | u32 budget | u16 parts | u16 dropped |
//            f64 offset[3]                                               (38 bytes)
//            lengths are stored as integer multiples of unit = 2^e, part origins relative
//            to offset (a multiple of unit)
//   dropped  u16 id, `dropped` times
//   part     u16 id | u8 r, g, b | i16 origin[3] | i16 q[3] | u16 rings |
//            u16 cap lo | u16 cap hi  (version 2 only; ThumbnailPart::caps in units; v1 = 0) |
//            rings x (i16 x | i16 center y | i16 center z | u16 radius y | u16 radius z)
//            q = x, y, z of the frame's unit quaternion (w >= 0 implied), scaled by 32767
//            (<= 3e-5 per component, ~0.004 degrees); ring x ascending, >= 2 rings.
// Precision: unit is the smallest power of two with every stored length <= 16000 units, i.e.
// better than 1/16000 of the largest coordinate (the JSON stores 1e-3..1e-4 of the model), and
// with |offset| <= 2^40 units (so offset + i unit is exact in a double; readers check it).
// Reading rejects a wrong magic, an unknown version, truncation, trailing bytes, counts or
// rings that break the rules above and values beyond kMaxDescriptorMagnitude (1e15, as the JSON
// readers) with FormatError. Writing then reading and writing again
// gives the same bytes.
#pragma once

#include <array>
#include <string>

#include "skelform/thumbnail/fit_thumbnail.h"

namespace skelform {

// Written version; the reader accepts 1 (no cap depths: flat ends) and 2.
constexpr int kThumbnailBinaryVersion = 2;

// The encoding write_thumbnail_binary(thumbnail) uses when the thumbnail does not carry one
// (Thumbnail::binary_encoding, set by the reader): unit as above; offset = the centre of the
// part origins' bounding box rounded to the unit.
ThumbnailBinaryEncoding thumbnail_binary_encoding(const Thumbnail& thumbnail);

// Throws InvalidInputError when a value does not fit the layout (a part id or a count above
// 65535, a length beyond 32767 units, a non-finite number, fewer than 2 rings, a negative cap).
std::string write_thumbnail_binary(const Thumbnail& thumbnail, const ThumbnailBinaryEncoding& encoding);
std::string write_thumbnail_binary(const Thumbnail& thumbnail);

struct ThumbnailBinary {
  Thumbnail thumbnail;              // lengths and rotation decoded; binary_encoding = encoding
  ThumbnailBinaryEncoding encoding;  // as stored, so the same bytes can be written again
};
ThumbnailBinary read_thumbnail_binary(const std::string& bytes);  // throws FormatError

}  // namespace skelform
