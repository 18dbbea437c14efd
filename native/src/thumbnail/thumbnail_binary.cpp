// Compact binary thumbnail descriptor: layout in thumbnail_binary.h.
#include "skelform/thumbnail/thumbnail_binary.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "skelform/io/descriptor_io.h"
#include "skelform/core/errors.h"

namespace skelform {
namespace {

constexpr char kMagic[4] = {'S', 'K', 'T', 'H'};
constexpr std::size_t kHeaderBytes = 38;
constexpr double kQuatScale = 32767.0;
constexpr double kMaxUnits = 16000.0;  // unit choice: every length within this many units
constexpr int kMaxOffsetUnitsLog2 = 40;  // |offset| <= 2^40 units

// --- little-endian writer / reader ---------------------------------------------------------

struct Writer {
  std::string s;
  void u8(unsigned v) { s.push_back(char(uint8_t(v))); }
  void u16(unsigned v) {
    u8(v & 0xFF);
    u8((v >> 8) & 0xFF);
  }
  void i16(int v) { u16(unsigned(uint16_t(int16_t(v)))); }
  void u32(uint32_t v) {
    u16(v & 0xFFFF);
    u16(v >> 16);
  }
  void f64(double v) {
    uint64_t b;
    std::memcpy(&b, &v, 8);
    u32(uint32_t(b & 0xFFFFFFFFu));
    u32(uint32_t(b >> 32));
  }
};

struct Reader {
  const std::string& s;
  std::size_t pos = 0;
  void need(std::size_t n, const char* what) const {
    if (s.size() - pos < n)
      throw FormatError(std::string("binary thumbnail descriptor: truncated (") + what + " at byte " + std::to_string(pos) +
                        " of " + std::to_string(s.size()) + ")");
  }
  unsigned u8(const char* what) {
    need(1, what);
    return uint8_t(s[pos++]);
  }
  unsigned u16(const char* what) {
    need(2, what);
    const unsigned v = unsigned(uint8_t(s[pos])) | (unsigned(uint8_t(s[pos + 1])) << 8);
    pos += 2;
    return v;
  }
  int i16(const char* what) { return int(int16_t(uint16_t(u16(what)))); }
  uint32_t u32(const char* what) {
    const uint32_t lo = u16(what);
    return lo | (uint32_t(u16(what)) << 16);
  }
  double f64(const char* what) {
    const uint64_t lo = u32(what);
    const uint64_t b = lo | (uint64_t(u32(what)) << 32);
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
};

[[noreturn]] void bad(const std::string& msg) { throw FormatError("binary thumbnail descriptor: " + msg); }

// --- frames <-> quaternions ----------------------------------------------------------------

// Unit quaternion (x, y, z, w), w >= 0, of the rotation matrix (Shepperd's method: pivot on the
// largest of the four squared components for accuracy). A thumbnail's matrix is rounded to 3
// decimals, so it is re-orthonormalised implicitly by the normalisation.
std::array<double, 4> quaternion_of(const std::array<std::array<double, 3>, 3>& m) {
  const double tr = m[0][0] + m[1][1] + m[2][2];
  std::array<double, 4> q;  // x, y, z, w
  if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
    const double w = std::sqrt(std::max(0.0, 1.0 + tr)) * 0.5;
    const double f = 0.25 / std::max(w, 1e-300);
    q = {(m[2][1] - m[1][2]) * f, (m[0][2] - m[2][0]) * f, (m[1][0] - m[0][1]) * f, w};
  } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const double x = std::sqrt(std::max(0.0, 1.0 + m[0][0] - m[1][1] - m[2][2])) * 0.5;
    const double f = 0.25 / std::max(x, 1e-300);
    q = {x, (m[0][1] + m[1][0]) * f, (m[0][2] + m[2][0]) * f, (m[2][1] - m[1][2]) * f};
  } else if (m[1][1] >= m[2][2]) {
    const double y = std::sqrt(std::max(0.0, 1.0 - m[0][0] + m[1][1] - m[2][2])) * 0.5;
    const double f = 0.25 / std::max(y, 1e-300);
    q = {(m[0][1] + m[1][0]) * f, y, (m[1][2] + m[2][1]) * f, (m[0][2] - m[2][0]) * f};
  } else {
    const double z = std::sqrt(std::max(0.0, 1.0 - m[0][0] - m[1][1] + m[2][2])) * 0.5;
    const double f = 0.25 / std::max(z, 1e-300);
    q = {(m[0][2] + m[2][0]) * f, (m[1][2] + m[2][1]) * f, z, (m[1][0] - m[0][1]) * f};
  }
  double n = 0;
  for (double v : q) n += v * v;
  n = std::sqrt(n);
  if (!(n > 0)) return {0, 0, 0, 1};
  for (double& v : q) v /= n;
  if (q[3] < 0)
    for (double& v : q) v = -v;
  return q;
}

std::array<std::array<double, 3>, 3> matrix_of(double x, double y, double z, double w) {
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

// Stored quaternion components -> the decoded (normalised) quaternion.
std::array<double, 4> decode_quaternion(int qx, int qy, int qz) {
  const double x = qx / kQuatScale, y = qy / kQuatScale, z = qz / kQuatScale;
  const double w = std::sqrt(std::max(0.0, 1.0 - x * x - y * y - z * z));
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  return {x / n, y / n, z / n, w / n};
}

// Values are refused above kMaxDescriptorMagnitude less one unit, so that even rounded up they
// stay within what the readers (this one and the JSON's) accept.
bool too_large(double v, double unit) { return !(std::abs(v) <= kMaxDescriptorMagnitude - unit); }

// The stored x, y, z of a frame's quaternion, canonical so that decoding and encoding again
// gives the same integers: x^2 + y^2 + z^2 <= 32767^2 (the largest component is pulled in when
// rounding overshoots; otherwise the decoded w would be clamped to 0 and the decoded axis
// renormalised), and when w decodes to 0 (a half turn, q and -q alike) the largest component is
// positive, as quaternion_of picks it (found by fuzzing with a non-rotation "rotation").
std::array<int, 3> stored_quaternion(const std::array<std::array<double, 3>, 3>& rotation) {
  const auto q = quaternion_of(rotation);
  std::array<long long, 3> v;
  for (int c = 0; c < 3; ++c) v[std::size_t(c)] = std::lround(std::clamp(q[std::size_t(c)], -1.0, 1.0) * kQuatScale);
  const long long s2 = (long long)kQuatScale * (long long)kQuatScale;
  auto largest = [&v] {
    std::size_t k = 0;
    for (std::size_t c = 1; c < 3; ++c)
      if (std::llabs(v[c]) > std::llabs(v[k])) k = c;
    return k;
  };
  while (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > s2) {
    const std::size_t k = largest();
    v[k] += v[k] > 0 ? -1 : 1;
  }
  if (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] == s2 && v[largest()] < 0)
    for (auto& c : v) c = -c;
  return {int(v[0]), int(v[1]), int(v[2])};
}

int to_units(double v, double unit, const char* what) {
  const double u = std::round(v / unit);
  if (!std::isfinite(v) || u < -32768.0 || u > 32767.0 || too_large(v, unit))
    throw InvalidInputError(std::string("binary thumbnail: ") + what + " " + std::to_string(v) +
                            " does not fit 16 bits at this encoding's unit");
  return int(u);
}

unsigned to_unsigned_units(double v, double unit, const char* what) {
  const double u = std::round(v / unit);
  if (!std::isfinite(v) || u < 0.0 || u > 65535.0 || too_large(v, unit))
    throw InvalidInputError(std::string("binary thumbnail: ") + what + " " + std::to_string(v) +
                            " does not fit 16 bits unsigned at this encoding's unit");
  return unsigned(u);
}

unsigned check_u16(long long v, const char* what) {
  if (v < 0 || v > 65535)
    throw InvalidInputError(std::string("binary thumbnail: ") + what + " " + std::to_string(v) + " is outside 0..65535");
  return unsigned(v);
}

}  // namespace

ThumbnailBinaryEncoding thumbnail_binary_encoding(const Thumbnail& thumbnail) {
  ThumbnailBinaryEncoding enc;
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  bool first = true;
  for (const auto& p : thumbnail.parts) {
    const auto& o = p.frame.origin;
    if (!std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2])) continue;  // the writer reports it
    for (std::size_t c = 0; c < 3; ++c) {
      lo[c] = first ? o[c] : std::min(lo[c], o[c]);
      hi[c] = first ? o[c] : std::max(hi[c], o[c]);
    }
    first = false;
  }
  std::array<double, 3> centre;
  for (int c = 0; c < 3; ++c) centre[std::size_t(c)] = 0.5 * (lo[std::size_t(c)] + hi[std::size_t(c)]);
  double max_abs = 0;
  for (const auto& p : thumbnail.parts) {
    for (int c = 0; c < 3; ++c) max_abs = std::max(max_abs, std::abs(p.frame.origin[std::size_t(c)] - centre[std::size_t(c)]));
    for (const Ring& r : p.rings)
      max_abs = std::max({max_abs, std::abs(r.x), std::abs(r.cy), std::abs(r.cz), std::abs(r.ry), std::abs(r.rz)});
    for (double c : p.caps) max_abs = std::max(max_abs, std::abs(c));
  }
  if (!std::isfinite(max_abs)) max_abs = 0;  // the writer reports the non-finite value
  // Smallest e with max_abs <= kMaxUnits * 2^e (and one unit of headroom for the offset's rounding).
  int e = 0;
  if (max_abs > 0) {
    e = int(std::ceil(std::log2(max_abs / kMaxUnits)));
    while (e > -126 && max_abs <= kMaxUnits * std::ldexp(1.0, e - 1)) --e;
    while (e < 127 && max_abs > kMaxUnits * std::ldexp(1.0, e)) ++e;
  }
  // And no finer than 2^-40 of the offset: offset = k unit with |k| <= 2^40 keeps every decoded
  // origin, offset + i unit, exact in a double (finer steps than that are below the double
  // precision of the origin itself).
  double centre_abs = 0;
  for (double c : centre) centre_abs = std::max(centre_abs, std::abs(c));
  while (e < 127 && centre_abs > std::ldexp(1.0, e + kMaxOffsetUnitsLog2)) ++e;
  enc.unit_exponent = std::clamp(e, -126, 127);
  const double unit = std::ldexp(1.0, enc.unit_exponent);
  for (int c = 0; c < 3; ++c) enc.offset[std::size_t(c)] = std::round(centre[std::size_t(c)] / unit) * unit;
  return enc;
}

std::string write_thumbnail_binary(const Thumbnail& thumbnail) {
  return write_thumbnail_binary(thumbnail, thumbnail.binary_encoding ? *thumbnail.binary_encoding
                                                                     : thumbnail_binary_encoding(thumbnail));
}

std::string write_thumbnail_binary(const Thumbnail& t, const ThumbnailBinaryEncoding& enc) {
  if (enc.unit_exponent < -126 || enc.unit_exponent > 127)
    throw InvalidInputError("binary thumbnail: unit exponent must be in -126..127");
  for (double o : enc.offset)
    if (!std::isfinite(o) || std::abs(o) > std::ldexp(1.0, enc.unit_exponent + kMaxOffsetUnitsLog2))
      throw InvalidInputError("binary thumbnail: the encoding offset must be finite and within 2^40 units");
  if (t.budget < 1) throw InvalidInputError("binary thumbnail: the budget must be at least 1");
  const double unit = std::ldexp(1.0, enc.unit_exponent);
  Writer w;
  w.s.append(kMagic, 4);
  w.u8(kThumbnailBinaryVersion);
  w.u8(unsigned(uint8_t(int8_t(enc.unit_exponent))));
  w.u32(uint32_t(t.budget));
  w.u16(check_u16((long long)t.parts.size(), "part count"));
  w.u16(check_u16((long long)t.dropped_parts.size(), "dropped part count"));
  for (double o : enc.offset) w.f64(o);
  for (int id : t.dropped_parts) w.u16(check_u16(id, "dropped part id"));
  for (const auto& p : t.parts) {
    w.u16(check_u16(p.id, "part id"));
    for (int c : p.color) w.u8(unsigned(std::clamp(c, 0, 255)));
    for (int c = 0; c < 3; ++c) {
      if (too_large(p.frame.origin[std::size_t(c)], unit))
        throw InvalidInputError("binary thumbnail: part origin beyond " + std::to_string(kMaxDescriptorMagnitude));
      w.i16(to_units(p.frame.origin[std::size_t(c)] - enc.offset[std::size_t(c)], unit, "part origin"));
    }
    for (const auto& row : p.frame.rotation)
      for (double v : row)
        if (!std::isfinite(v)) throw InvalidInputError("binary thumbnail: non-finite rotation entry");
    for (int c : stored_quaternion(p.frame.rotation)) w.i16(c);
    if (p.rings.size() < 2) throw InvalidInputError("binary thumbnail: part " + std::to_string(p.id) + " has fewer than 2 rings");
    w.u16(check_u16((long long)p.rings.size(), "ring count"));
    check_cap_depths(p.caps, "binary thumbnail: part " + std::to_string(p.id));
    for (double c : p.caps) w.u16(to_unsigned_units(c, unit, "cap depth"));
    for (const Ring& r : p.rings) {
      w.i16(to_units(r.x, unit, "ring x"));
      w.i16(to_units(r.cy, unit, "ring centre"));
      w.i16(to_units(r.cz, unit, "ring centre"));
      w.u16(to_unsigned_units(r.ry, unit, "ring radius"));
      w.u16(to_unsigned_units(r.rz, unit, "ring radius"));
    }
  }
  return w.s;
}

ThumbnailBinary read_thumbnail_binary(const std::string& bytes) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0)
    bad("not a Skelform binary thumbnail (expected the magic bytes \"SKTH\")");
  Reader r{bytes, 4};
  const unsigned version = r.u8("version");
  // Version 1 has no cap depths (every end flat); version 2 adds them after the ring count.
  if (version < 1 || version > unsigned(kThumbnailBinaryVersion))
    bad("unsupported major version " + std::to_string(version) + " (this Skelform reads versions 1 to " +
        std::to_string(kThumbnailBinaryVersion) + ")");
  const bool has_caps = version >= 2;
  r.need(kHeaderBytes - 5, "header");
  ThumbnailBinary out;
  out.encoding.unit_exponent = int(int8_t(uint8_t(r.u8("unit exponent"))));
  if (out.encoding.unit_exponent < -126) bad("unit exponent " + std::to_string(out.encoding.unit_exponent) + " below -126");
  const uint32_t budget = r.u32("budget");
  if (budget < 1 || budget > uint32_t(std::numeric_limits<int>::max()))
    bad("budget " + std::to_string(budget) + " out of range [1, 2147483647]");
  out.thumbnail.budget = int(budget);
  const unsigned parts = r.u16("part count"), dropped = r.u16("dropped count");
  for (double& o : out.encoding.offset) {
    o = r.f64("offset");
    if (!std::isfinite(o)) bad("non-finite offset");
  }
  const double unit = std::ldexp(1.0, out.encoding.unit_exponent);
  for (double o : out.encoding.offset)
    if (std::abs(o) > std::ldexp(unit, kMaxOffsetUnitsLog2)) bad("offset beyond 2^40 units");
  // Each part needs at least 19 (+ 4 caps in v2) + 2 * 10 bytes: reject impossible counts before reserving.
  if ((bytes.size() - r.pos) / (has_caps ? 43 : 39) < parts) bad("part count " + std::to_string(parts) + " exceeds the file's size");
  // Ids are taken as they are (like the JSON reader): fit writes them ascending, but a
  // thumbnail re-fitted from a hand-edited shape.json may repeat one.
  for (unsigned i = 0; i < dropped; ++i) out.thumbnail.dropped_parts.push_back(int(r.u16("dropped part id")));
  out.thumbnail.parts.reserve(parts);
  for (unsigned p = 0; p < parts; ++p) {
    ThumbnailPart part;
    part.id = int(r.u16("part id"));
    for (int& c : part.color) c = int(r.u8("colour"));
    for (int c = 0; c < 3; ++c) {
      part.frame.origin[std::size_t(c)] = out.encoding.offset[std::size_t(c)] + r.i16("origin") * unit;
      if (!(std::abs(part.frame.origin[std::size_t(c)]) <= kMaxDescriptorMagnitude))
        bad("part " + std::to_string(part.id) + ": origin beyond 1e15");
    }
    const int qx = r.i16("rotation"), qy = r.i16("rotation"), qz = r.i16("rotation");
    const double sq = double(qx) * qx + double(qy) * qy + double(qz) * qz;
    if (sq > kQuatScale * kQuatScale * (1.0 + 1e-3)) bad("part " + std::to_string(part.id) + ": rotation is not a unit quaternion");
    const auto q = decode_quaternion(qx, qy, qz);
    part.frame.rotation = matrix_of(q[0], q[1], q[2], q[3]);
    const unsigned rings = r.u16("ring count");
    if (rings < 2) bad("part " + std::to_string(part.id) + ": fewer than 2 rings");
    if (has_caps)
      for (double& c : part.caps) c = r.u16("cap depth") * unit;  // unsigned: never negative
    for (double c : part.caps)
      if (!(c <= kMaxDescriptorMagnitude)) bad("part " + std::to_string(part.id) + ": a cap depth beyond 1e15");
    r.need(std::size_t(rings) * 10, "rings");
    part.rings.reserve(rings);
    for (unsigned k = 0; k < rings; ++k) {
      Ring ring;
      ring.x = r.i16("ring") * unit;
      ring.cy = r.i16("ring") * unit;
      ring.cz = r.i16("ring") * unit;
      ring.ry = r.u16("ring") * unit;
      ring.rz = r.u16("ring") * unit;
      for (double v : {ring.x, ring.cy, ring.cz, ring.ry, ring.rz})
        if (!(std::abs(v) <= kMaxDescriptorMagnitude)) bad("part " + std::to_string(part.id) + ": a ring value beyond 1e15");
      if (k > 0 && ring.x < part.rings.back().x) bad("part " + std::to_string(part.id) + ": rings must be in ascending x");
      part.rings.push_back(ring);
    }
    out.thumbnail.parts.push_back(std::move(part));
  }
  if (r.pos != bytes.size()) bad(std::to_string(bytes.size() - r.pos) + " trailing bytes after the last part");
  out.thumbnail.binary_encoding = out.encoding;
  return out;
}

}  // namespace skelform
