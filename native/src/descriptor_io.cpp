// Descriptor files (SPEC "File formats"). The writers build the text by hand (not through a
// JSON library's number printer) so the bytes are fixed by compact_number.h alone; the readers
// use nlohmann::json and validate every field they use.
#include "skelform/descriptor_io.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelform/compact_number.h"
#include "skelform/errors.h"

namespace skelform {
namespace {

using nlohmann::json;

// ---- writing ----

struct Out {
  std::string s;
  Out& raw(const char* t) {
    s += t;
    return *this;
  }
  Out& num(double v) {
    s += format_compact(v);
    return *this;
  }
  Out& integer(long long v) {
    s += std::to_string(v);
    return *this;
  }
  Out& key(const char* k) {
    s += '"';
    s += k;
    s += "\":";
    return *this;
  }
  Out& str(const std::string& v) {
    s += '"';
    for (char c : v) {
      if (c == '"' || c == '\\') s += '\\';
      if (static_cast<unsigned char>(c) < 0x20) continue;  // never produced by Skelform
      s += c;
    }
    s += '"';
    return *this;
  }
};

void write_color(Out& o, const std::array<int, 3>& c) {
  o.raw("[").integer(c[0]).raw(",").integer(c[1]).raw(",").integer(c[2]).raw("]");
}

void write_frame(Out& o, const PartFrame& f) {
  o.key("frame").raw("{").key("origin").raw("[").num(f.origin[0]).raw(",").num(f.origin[1]).raw(",").num(f.origin[2]);
  o.raw("],").key("rotation").raw("[");
  for (int r = 0; r < 3; ++r) {
    if (r) o.raw(",");
    o.raw("[").num(f.rotation[r][0]).raw(",").num(f.rotation[r][1]).raw(",").num(f.rotation[r][2]).raw("]");
  }
  o.raw("]}");
}

// ---- reading ----

[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& what) {
  throw FormatError(file + ": " + (where.empty() ? "" : where + ": ") + what);
}

const json& field(const json& obj, const char* k, const std::string& file, const std::string& where) {
  if (!obj.is_object()) fail(file, where, "expected a JSON object");
  auto it = obj.find(k);
  if (it == obj.end()) fail(file, where, std::string("missing field \"") + k + "\"");
  return *it;
}

std::string sub(const std::string& where, const char* k) { return where.empty() ? std::string(k) : where + "." + k; }
std::string idx(const std::string& where, std::size_t i) { return where + "[" + std::to_string(i) + "]"; }

// kMaxDescriptorMagnitude (descriptor_io.h): a fuzzed profile of 1e307 made the fit's
// distortion NaN. The surface area (a square of lengths) is read with max_abs = infinity.

double number(const json& v, const std::string& file, const std::string& where,
              double max_abs = kMaxDescriptorMagnitude) {
  if (!v.is_number()) fail(file, where, "expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(file, where, "expected a finite number");
  if (std::abs(d) > max_abs) fail(file, where, "magnitude above 1e15");
  return d;
}

long long integer(const json& v, const std::string& file, const std::string& where, long long lo, long long hi) {
  if (!v.is_number_integer()) fail(file, where, "expected an integer");
  long long i = 0;
  if (v.is_number_unsigned()) {
    const unsigned long long u = v.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(std::numeric_limits<long long>::max())) fail(file, where, "integer out of range");
    i = static_cast<long long>(u);
  } else {
    i = v.get<long long>();
  }
  if (i < lo || i > hi) fail(file, where, "integer " + std::to_string(i) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return i;
}

const json& array(const json& v, const std::string& file, const std::string& where, std::size_t min_size,
                  std::size_t exact = std::size_t(-1)) {
  if (!v.is_array()) fail(file, where, "expected an array");
  if (exact != std::size_t(-1) && v.size() != exact) fail(file, where, "expected " + std::to_string(exact) + " elements, got " + std::to_string(v.size()));
  if (v.size() < min_size) fail(file, where, "expected at least " + std::to_string(min_size) + " elements");
  return v;
}

template <std::size_t N>
std::array<double, N> numbers(const json& v, const std::string& file, const std::string& where) {
  array(v, file, where, N, N);
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = number(v[i], file, idx(where, i));
  return out;
}

json parse(const std::string& text, const std::string& file, const char* format, int major) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(file, "", std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(file, "", "expected a JSON object at the top level");
  const json& f = field(j, "format", file, "");
  if (!f.is_string() || f.get<std::string>() != format)
    fail(file, "format", std::string("expected \"") + format + "\", got " + f.dump() + " — is this the right file?");
  const json& v = field(j, "version", file, "");
  if (!v.is_number()) fail(file, "version", "expected a number");
  const double ver = v.get<double>();
  if (!std::isfinite(ver) || std::floor(ver) != major)
    fail(file, "version", "unsupported major version " + v.dump() + " (this Skelform reads version " + std::to_string(major) +
                              "); re-create the file or update Skelform");
  return j;
}

std::array<int, 3> read_color(const json& v, const std::string& file, const std::string& where) {
  array(v, file, where, 3, 3);
  std::array<int, 3> c{};
  for (std::size_t i = 0; i < 3; ++i) c[i] = int(integer(v[i], file, idx(where, i), 0, 255));
  return c;
}

PartFrame read_frame(const json& part, const std::string& file, const std::string& where) {
  const std::string w = sub(where, "frame");
  const json& f = field(part, "frame", file, where);
  PartFrame frame;
  frame.origin = numbers<3>(field(f, "origin", file, w), file, sub(w, "origin"));
  const json& rot = array(field(f, "rotation", file, w), file, sub(w, "rotation"), 3, 3);
  for (std::size_t r = 0; r < 3; ++r) frame.rotation[r] = numbers<3>(rot[r], file, idx(sub(w, "rotation"), r));
  return frame;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw InvalidInputError("cannot write " + path + ": check that the folder exists and is writable");
  f.write(text.data(), std::streamsize(text.size()));
  if (!f) throw InvalidInputError("failed writing " + path);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InvalidInputError("cannot open " + path);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

std::string write_thumbnail_json(const Thumbnail& t) {
  Out o;
  o.raw("{").key("format").str("skelform.thumbnail").raw(",").key("version").integer(kThumbnailFormatVersion);
  o.raw(",").key("budget").integer(t.budget).raw(",").key("parts").raw("[");
  for (std::size_t p = 0; p < t.parts.size(); ++p) {
    const ThumbnailPart& part = t.parts[p];
    if (p) o.raw(",");
    o.raw("{").key("id").integer(part.id).raw(",").key("color");
    write_color(o, part.color);
    o.raw(",");
    write_frame(o, part.frame);
    o.raw(",").key("rings").raw("[");
    for (std::size_t r = 0; r < part.rings.size(); ++r) {
      const Ring& ring = part.rings[r];
      if (r) o.raw(",");
      o.raw("{").key("x").num(ring.x).raw(",").key("center").raw("[").num(ring.cy).raw(",").num(ring.cz).raw("],");
      o.key("radii").raw("[").num(ring.ry).raw(",").num(ring.rz).raw("]}");
    }
    o.raw("]}");
  }
  o.raw("]");
  if (!t.dropped_parts.empty()) {
    o.raw(",").key("dropped_parts").raw("[");
    for (std::size_t i = 0; i < t.dropped_parts.size(); ++i) {
      if (i) o.raw(",");
      o.integer(t.dropped_parts[i]);
    }
    o.raw("]");
  }
  o.raw("}");
  return o.s;
}

Thumbnail read_thumbnail_json(const std::string& text) {
  const std::string file = "thumbnail descriptor";
  const json j = parse(text, file, "skelform.thumbnail", kThumbnailFormatVersion);
  Thumbnail t;
  t.budget = int(integer(field(j, "budget", file, ""), file, "budget", 1, std::numeric_limits<int>::max()));
  const json& parts = array(field(j, "parts", file, ""), file, "parts", 0);
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::string w = idx("parts", p);
    const json& pj = parts[p];
    ThumbnailPart part;
    part.id = int(integer(field(pj, "id", file, w), file, sub(w, "id"), 0, std::numeric_limits<int>::max()));
    part.color = read_color(field(pj, "color", file, w), file, sub(w, "color"));
    part.frame = read_frame(pj, file, w);
    const std::string wr = sub(w, "rings");
    const json& rings = array(field(pj, "rings", file, w), file, wr, 2);
    for (std::size_t r = 0; r < rings.size(); ++r) {
      const std::string wi = idx(wr, r);
      Ring ring;
      ring.x = number(field(rings[r], "x", file, wi), file, sub(wi, "x"));
      const auto c = numbers<2>(field(rings[r], "center", file, wi), file, sub(wi, "center"));
      const auto rad = numbers<2>(field(rings[r], "radii", file, wi), file, sub(wi, "radii"));
      if (rad[0] < 0 || rad[1] < 0) fail(file, sub(wi, "radii"), "radii must be >= 0");
      ring.cy = c[0];
      ring.cz = c[1];
      ring.ry = rad[0];
      ring.rz = rad[1];
      if (r > 0 && ring.x < part.rings.back().x) fail(file, wi, "rings must be in ascending x");
      part.rings.push_back(ring);
    }
    t.parts.push_back(std::move(part));
  }
  if (j.contains("dropped_parts")) {
    const json& d = array(j["dropped_parts"], file, "dropped_parts", 0);
    for (std::size_t i = 0; i < d.size(); ++i)
      t.dropped_parts.push_back(int(integer(d[i], file, idx("dropped_parts", i), 0, std::numeric_limits<int>::max())));
  }
  return t;
}

namespace {
// One entry of "parts" or "limbs" (limbs add "members").
void write_part_shape(Out& o, const PartShape& part) {
  o.raw("{").key("id").integer(part.id).raw(",").key("color");
  write_color(o, part.color);
  o.raw(",");
  write_frame(o, part.frame);
  o.raw(",").key("extent").raw("[").num(part.x_min).raw(",").num(part.x_max).raw("]");
  o.raw(",").key("area").num(part.area).raw(",").key("samples").integer(part.samples);
  o.raw(",").key("skeleton").raw("[");
  for (std::size_t i = 0; i < part.skeleton.size(); ++i) {
    if (i) o.raw(",");
    o.raw("[").num(part.skeleton[i][0]).raw(",").num(part.skeleton[i][1]).raw(",").num(part.skeleton[i][2]).raw("]");
  }
  o.raw("],").key("slices").raw("[");
  for (std::size_t i = 0; i < part.slices.size(); ++i) {
    const BodySlice& s = part.slices[i];
    if (i) o.raw(",");
    o.raw("{").key("x").num(s.x).raw(",").key("center").raw("[").num(s.cy).raw(",").num(s.cz).raw("],");
    o.key("rw").num(s.rw).raw(",").key("rh").num(s.rh).raw(",").key("n").integer(s.samples).raw(",");
    o.key("profile").raw("[");
    for (std::size_t k = 0; k < s.profile.size(); ++k) {
      if (k) o.raw(",");
      o.num(s.profile[k]);
    }
    o.raw("]}");
  }
  o.raw("]");
  if (part.parent >= 0) o.raw(",").key("parent").integer(part.parent);
  if (!part.members.empty()) {
    o.raw(",").key("members").raw("[");
    for (std::size_t i = 0; i < part.members.size(); ++i) {
      if (i) o.raw(",");
      o.integer(part.members[i]);
    }
    o.raw("]");
  }
  o.raw("}");
}

// One entry of "parts" or "limbs" at `w` (e.g. "parts[3]").
PartShape read_part_shape(const json& pj, const std::string& file, const std::string& w, int profile_sectors) {
  PartShape part;
  part.id = int(integer(field(pj, "id", file, w), file, sub(w, "id"), 0, std::numeric_limits<int>::max()));
  part.color = read_color(field(pj, "color", file, w), file, sub(w, "color"));
  part.frame = read_frame(pj, file, w);
  const auto ext = numbers<2>(field(pj, "extent", file, w), file, sub(w, "extent"));
  if (ext[1] < ext[0]) fail(file, sub(w, "extent"), "x_max < x_min");
  part.x_min = ext[0];
  part.x_max = ext[1];
  part.area = number(field(pj, "area", file, w), file, sub(w, "area"), std::numeric_limits<double>::infinity());
  part.samples = int(integer(field(pj, "samples", file, w), file, sub(w, "samples"), 0, std::numeric_limits<int>::max()));
  const std::string wsk = sub(w, "skeleton");
  const json& sk = array(field(pj, "skeleton", file, w), file, wsk, 0);
  for (std::size_t i = 0; i < sk.size(); ++i) part.skeleton.push_back(numbers<3>(sk[i], file, idx(wsk, i)));
  const std::string wsl = sub(w, "slices");
  const json& sl = array(field(pj, "slices", file, w), file, wsl, 0);
  for (std::size_t i = 0; i < sl.size(); ++i) {
    const std::string wi = idx(wsl, i);
    BodySlice s;
    s.x = number(field(sl[i], "x", file, wi), file, sub(wi, "x"));
    const auto c = numbers<2>(field(sl[i], "center", file, wi), file, sub(wi, "center"));
    s.cy = c[0];
    s.cz = c[1];
    s.rw = number(field(sl[i], "rw", file, wi), file, sub(wi, "rw"));
    s.rh = number(field(sl[i], "rh", file, wi), file, sub(wi, "rh"));
    if (s.rw < 0 || s.rh < 0) fail(file, wi, "rw and rh must be >= 0");
    s.samples = int(integer(field(sl[i], "n", file, wi), file, sub(wi, "n"), 0, std::numeric_limits<int>::max()));
    const json& prof = array(field(sl[i], "profile", file, wi), file, sub(wi, "profile"), 0);
    if (!prof.empty() && prof.size() != std::size_t(profile_sectors))
      fail(file, sub(wi, "profile"), "expected options.profile_sectors = " + std::to_string(profile_sectors) +
                                        " entries, got " + std::to_string(prof.size()));
    for (std::size_t k = 0; k < prof.size(); ++k) s.profile.push_back(number(prof[k], file, idx(sub(wi, "profile"), k)));
    if (i > 0 && s.x < part.slices.back().x) fail(file, wi, "slices must be in ascending x");
    part.slices.push_back(std::move(s));
  }
  if (pj.contains("parent"))
    part.parent = int(integer(pj["parent"], file, sub(w, "parent"), -1, std::numeric_limits<int>::max()));
  if (pj.contains("members")) {
    const std::string wm = sub(w, "members");
    const json& mem = array(pj["members"], file, wm, 0);
    for (std::size_t i = 0; i < mem.size(); ++i)
      part.members.push_back(int(integer(mem[i], file, idx(wm, i), 0, std::numeric_limits<int>::max())));
  }
  return part;
}
}  // namespace

std::string write_shape_json(const ShapeDescriptor& shape) {
  Out o;
  o.raw("{").key("format").str("skelform.shape").raw(",").key("version").integer(kShapeFormatVersion);
  o.raw(",").key("mesh_hash").str(shape.mesh_hash).raw(",").key("voxel_size").num(shape.voxel_size);
  o.raw(",").key("quantum").num(shape.quantum);
  const MeasureOptions& m = shape.options;
  o.raw(",").key("options").raw("{").key("slice_spacing").num(m.slice_spacing);
  o.raw(",").key("sample_density").num(m.sample_density);
  o.raw(",").key("min_samples_per_part").integer(m.min_samples_per_part);
  o.raw(",").key("max_samples").integer(m.max_samples);
  o.raw(",").key("profile_sectors").integer(m.profile_sectors);
  o.raw(",").key("seed").raw(std::to_string(m.seed).c_str()).raw("}");
  o.raw(",").key("parts").raw("[");
  for (std::size_t p = 0; p < shape.parts.size(); ++p) {
    if (p) o.raw(",");
    write_part_shape(o, shape.parts[p]);
  }
  o.raw("]");
  if (!shape.limbs.empty()) {
    o.raw(",").key("limbs").raw("[");
    for (std::size_t p = 0; p < shape.limbs.size(); ++p) {
      if (p) o.raw(",");
      write_part_shape(o, shape.limbs[p]);
    }
    o.raw("]");
  }
  o.raw("}");
  return o.s;
}

ShapeDescriptor read_shape_json(const std::string& text) {
  const std::string file = "shape descriptor";
  const json j = parse(text, file, "skelform.shape", kShapeFormatVersion);
  ShapeDescriptor shape;
  const json& hash = field(j, "mesh_hash", file, "");
  if (!hash.is_string()) fail(file, "mesh_hash", "expected a string");
  shape.mesh_hash = hash.get<std::string>();
  shape.voxel_size = number(field(j, "voxel_size", file, ""), file, "voxel_size");
  shape.quantum = number(field(j, "quantum", file, ""), file, "quantum");
  if (!(shape.voxel_size > 0)) fail(file, "voxel_size", "must be positive");
  if (!(shape.quantum > 0)) fail(file, "quantum", "must be positive");
  const json& opt = field(j, "options", file, "");
  const std::string wo = "options";
  MeasureOptions& m = shape.options;
  m.slice_spacing = number(field(opt, "slice_spacing", file, wo), file, sub(wo, "slice_spacing"));
  m.sample_density = number(field(opt, "sample_density", file, wo), file, sub(wo, "sample_density"));
  m.min_samples_per_part = int(integer(field(opt, "min_samples_per_part", file, wo), file, sub(wo, "min_samples_per_part"), 1, std::numeric_limits<int>::max()));
  m.max_samples = integer(field(opt, "max_samples", file, wo), file, sub(wo, "max_samples"), 1, std::numeric_limits<long long>::max());
  m.profile_sectors = int(integer(field(opt, "profile_sectors", file, wo), file, sub(wo, "profile_sectors"), 4, 64));
  const json& seed = field(opt, "seed", file, wo);
  if (!seed.is_number_integer() || (seed.is_number_integer() && !seed.is_number_unsigned() && seed.get<long long>() < 0))
    fail(file, sub(wo, "seed"), "expected a non-negative integer");
  m.seed = seed.get<uint64_t>();

  const json& parts = array(field(j, "parts", file, ""), file, "parts", 0);
  for (std::size_t p = 0; p < parts.size(); ++p)
    shape.parts.push_back(read_part_shape(parts[p], file, idx("parts", p), m.profile_sectors));
  if (j.contains("limbs")) {
    const json& limbs = array(j["limbs"], file, "limbs", 0);
    for (std::size_t p = 0; p < limbs.size(); ++p) {
      shape.limbs.push_back(read_part_shape(limbs[p], file, idx("limbs", p), m.profile_sectors));
      if (shape.limbs.back().members.size() < 2) fail(file, idx("limbs", p), "a limb needs \"members\" with two or more part ids");
    }
  }
  return shape;
}

void save_thumbnail(const Thumbnail& thumbnail, const std::string& path) { write_file(path, write_thumbnail_json(thumbnail)); }
Thumbnail load_thumbnail(const std::string& path) { return read_thumbnail_json(read_file(path)); }
void save_shape(const ShapeDescriptor& shape, const std::string& path) { write_file(path, write_shape_json(shape)); }
ShapeDescriptor load_shape(const std::string& path) { return read_shape_json(read_file(path)); }

}  // namespace skelform
