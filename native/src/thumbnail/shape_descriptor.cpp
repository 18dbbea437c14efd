#include "skelform/thumbnail/shape_descriptor.h"

#include <algorithm>

#include "skelform/io/compact_number.h"

namespace skelform {

std::array<double, 3> PartFrame::to_world(double x, double y, double z) const {
  std::array<double, 3> w{};
  for (int r = 0; r < 3; ++r) w[r] = origin[r] + rotation[r][0] * x + rotation[r][1] * y + rotation[r][2] * z;
  return w;
}

std::array<int, 3> part_palette_color(int rank) {
  // 20 well-separated colours; entry 0 is red for the base part (Fig. 3.2 shows the main body red).
  static const int kPalette[20][3] = {
      {230, 25, 75},   {60, 180, 75},  {255, 225, 25}, {0, 130, 200},   {245, 130, 48},
      {145, 30, 180},  {70, 240, 240}, {240, 50, 230}, {210, 245, 60},  {250, 190, 212},
      {0, 128, 128},   {220, 190, 255}, {170, 110, 40}, {255, 250, 200}, {128, 0, 0},
      {170, 255, 195}, {128, 128, 0},  {255, 215, 180}, {0, 0, 128},    {128, 128, 128}};
  const int i = ((rank % 20) + 20) % 20;
  return {kPalette[i][0], kPalette[i][1], kPalette[i][2]};
}

void quantize_shape(ShapeDescriptor& shape) {
  if (!(shape.quantum > 0.0)) {
    double extent = 0.0;
    for (const auto& p : shape.parts) {
      extent = std::max(extent, p.x_max - p.x_min);
      for (const auto& s : p.slices) extent = std::max({extent, 4.0 * s.rw, 4.0 * s.rh});
    }
    if (!(extent > 0.0)) extent = shape.voxel_size > 0 ? 80.0 * shape.voxel_size : 1.0;
    shape.quantum = decimal_quantum(extent, 4);
  }
  const double q = shape.quantum;
  shape.voxel_size = round_compact(shape.voxel_size);
  std::vector<PartShape*> all;
  for (auto& p : shape.parts) all.push_back(&p);
  for (auto& p : shape.limbs) all.push_back(&p);
  for (PartShape* pp : all) {
    PartShape& p = *pp;
    for (auto& o : p.frame.origin) o = quantize(o, q);
    for (auto& row : p.frame.rotation)
      for (auto& v : row) v = quantize(v, 1e-5);
    p.x_min = quantize(p.x_min, q);
    p.x_max = quantize(p.x_max, q);
    p.area = round_compact(p.area);
    for (auto& pt : p.skeleton)
      for (auto& c : pt) c = quantize(c, q);
    for (auto& s : p.slices) {
      s.x = quantize(s.x, q);
      s.cy = quantize(s.cy, q);
      s.cz = quantize(s.cz, q);
      s.rw = quantize(s.rw, q);
      s.rh = quantize(s.rh, q);
      for (auto& r : s.profile) r = quantize(r, q);
    }
  }
  shape.options.slice_spacing = round_compact(shape.options.slice_spacing);
  shape.options.sample_density = round_compact(shape.options.sample_density);
}

}  // namespace skelform
