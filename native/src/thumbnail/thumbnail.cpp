// The thumbnail: its d-cylinder count, its numbers rounded, its ring twist bounded, its mesh.
#include "skelform/thumbnail/thumbnail.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "skelform/io/compact_number.h"

namespace skelform {

int Thumbnail::num_dcylinders() const {
  int n = 0;
  for (const auto& p : parts) n += std::max(0, int(p.rings.size()) - 1);
  return n;
}

void quantize_thumbnail(Thumbnail& thumbnail, double quantum) {
  for (auto& p : thumbnail.parts) {
    for (auto& c : p.color) c = std::clamp(c, 0, 255);
    for (auto& o : p.frame.origin) o = quantize(o, quantum);
    for (auto& row : p.frame.rotation)
      for (auto& v : row) v = quantize(v, 1e-3);
    for (auto& r : p.rings)
      for (double* v : {&r.x, &r.cy, &r.cz, &r.ry, &r.rz}) *v = quantize(*v, quantum);
    for (auto& c : p.caps) c = std::max(0.0, quantize(c, quantum));
  }
}

double ring_twist(const Ring& a, const Ring& b) {
  if (!(a.ry > 0 && a.rz > 0 && b.ry > 0 && b.rz > 0)) return 0.0;
  const double sa = std::log(a.ry / a.rz), sb = std::log(b.ry / b.rz);
  if (sa * sb >= 0.0) return 0.0;
  return std::min(std::abs(sa), std::abs(sb));
}

// Twist bound (docs/thumbnails.md, "No twisted sheets"): one forward pass; making the less
// elongated ring of a pair rounder only lowers the twist with its other neighbour.
void bound_ring_twist(std::vector<Ring>& rings, double max_twist) {
  bound_ring_twist(rings, std::vector<double>(rings.size(), max_twist));
}

void bound_ring_twist(std::vector<Ring>& rings, const std::vector<double>& max_twists) {
  for (std::size_t k = 0; k + 1 < rings.size(); ++k) {
    const double max_twist = k < max_twists.size() ? std::max(0.0, max_twists[k]) : kMaxRingTwist;
    if (!(ring_twist(rings[k], rings[k + 1]) > max_twist)) continue;
    Ring& a = rings[k];
    Ring& b = rings[k + 1];
    Ring& round = std::abs(std::log(a.ry / a.rz)) <= std::abs(std::log(b.ry / b.rz)) ? a : b;
    // It is made rounder, to max_twist, keeping its area ry * rz: the longer semi-axis comes
    // down, the shorter goes up, never past the longer one's old length. Shrinking the longer
    // axis alone cost the proxies volume once the slices bound most pairs to about 0 (mean IoU
    // at 7 d-cylinders 0.684 -> 0.677 over the evaluation models).
    const double area = round.ry * round.rz, f = std::exp(0.5 * max_twist);
    const double longer = std::sqrt(area) * f, shorter = std::sqrt(area) / f;
    if (round.ry > round.rz) {
      round.ry = longer;
      round.rz = shorter;
    } else {
      round.rz = longer;
      round.ry = shorter;
    }
  }
}

DCylinderMesh thumbnail_mesh(const Thumbnail& thumbnail, const DCylinderMeshOptions& options) {
  DCylinderMesh mesh;
  int base = 0;
  for (const auto& p : thumbnail.parts) {
    if (p.rings.size() < 2) continue;
    append_ring_chain(mesh, p.frame, p.rings, p.id, p.color, base, options, p.caps);
    base += int(p.rings.size()) - 1;
  }
  return mesh;
}

}  // namespace skelform
