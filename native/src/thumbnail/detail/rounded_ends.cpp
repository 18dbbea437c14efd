// Stage 8 (§3.2.3.2-3.2.3.3 and beyond the text): the ends of a part's d-cylinder chain. A free
// end whose slices round off gets a half-ellipsoid dome; an end that meets the part it protrudes
// from is tucked into that part; any other flat end is kept inside the source's cross-section.
#include "rounded_ends.h"

#include "skelform/thumbnail/ellipse_measurements.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace skelform {
namespace detail {

// Rounded free ends (docs/thumbnails.md, "Rounded free ends"). The slices reach the part's
// tips (they span the part's samples, part_slices.cpp), but a d-cylinder cannot be round: the
// least-squares end ring of a round cap ends at about half the cap's radius, a flat-topped
// cone on a head. A free end whose slices round off gets a cap instead — its end ring at a
// shoulder slice, a half-ellipsoid dome on that ring reaching the part's extent
// (ThumbnailPart::caps; dcylinder.h draws it):
//  * Free: the end's point (the end slice's centre at the part's extent) lies outside every
//    other kept part's slice ellipses widened by max(2 voxels, half the end slice's radius) —
//    from the descriptor alone, so a re-fit needs no mesh — and it is not the end nearer to the
//    part it protrudes from (PartShape::parent). A leg's top inside the hip, the torso's top
//    under the head are joined: a cut end stays flat (the other part covers it).
//  * Shoulder, by measurement: over the end's window (walking in from the end while the
//    distance stays within kCapWindow of the largest radius met, and at most half the part's
//    slices), every slice s is a candidate: a line through the window's slices from s inward
//    (the end d-cylinder) whose value at s also scales the dome over the slices beyond s, fitted
//    by least squares per semi-axis; the candidate with the least squared error wins. The flat
//    alternative is the line through the whole window with its ring at the extent.
//  * Round: capped when the best dome's error is below kCapGain of the flat alternative's
//    (a flat-ended leg, a table foot: the line fits, the dome cannot; a cone's tip: the line
//    fits exactly), the dome's own RMS error over its slices is at most kCapRms of its ring's
//    radius (a blunt end — a paw, a snout that stays wide to the tip — is not a dome: capped,
//    such ends covered a four-legged model's smallest parts much worse), and the end slice is at most kRoundedEnd of
//    the shoulder's radius (0.75 left the sample hand's finger tips flat, whose end slices are ~0.8 of the shoulder's).
// The three constants were chosen on the models that moved most (docs/thumbnails.md,
// "Rounded free ends").
constexpr double kRoundedEnd = 0.9;
constexpr double kCapWindow = 2.0;
constexpr double kCapGain = 0.5;
constexpr double kCapRms = 0.1;

// World point p in the coordinates of frame f (the transpose of its rotation).
std::array<double, 3> to_part_frame(const std::array<double, 3>& p, const PartFrame& f) {
  std::array<double, 3> q{};
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t r = 0; r < 3; ++r) q[c] += f.rotation[r][c] * (p[r] - f.origin[r]);
  return q;
}

bool end_point_joined(const std::array<double, 3>& p, const PartState& other, double margin) {
  const std::array<double, 3> q = to_part_frame(p, other.shape->frame);
  if (other.slices.empty() || q[0] < other.ring_x.front() - margin || q[0] > other.ring_x.back() + margin) return false;
  std::size_t best = 0;
  for (std::size_t j = 1; j < other.slices.size(); ++j)
    if (std::abs(other.slices[j].x - q[0]) < std::abs(other.slices[best].x - q[0])) best = j;
  const SliceGeom& g = other.slices[best];
  return std::hypot((q[1] - g.cy) / (g.a + margin), (q[2] - g.cz) / (g.b + margin)) <= 1.0;
}

// Least-squares error of the cap model at window position s (slices w[0] = the end slice ..
// w[m - 1], distances d[] from the extent): the line r = p + q d through w[s..m-1] and the dome
// (p + q d[s]) sqrt(1 - ((d[s] - d[k]) / d[s])^2) over w[0..s-1]; s = 0 is the flat end (the
// line over the whole window, its ring at the extent). Summed over both semi-axes.
struct CapModelError {
  double total = 0.0;     // squared error over the window, both semi-axes
  double dome_rms = 0.0;  // largest over the semi-axes: RMS error over the dome's slices / the ring's radius
};

CapModelError cap_model_error(const PartState& st, const std::vector<std::size_t>& win, const std::vector<double>& d,
                              std::size_t s) {
  CapModelError out;
  double& total = out.total;
  for (int axis = 0; axis < 2; ++axis) {
    // Basis per slice: (b0, b1) with prediction p b0 + q b1.
    double a00 = 0, a01 = 0, a11 = 0, r0 = 0, r1 = 0, rr = 0;
    for (std::size_t k = 0; k < win.size(); ++k) {
      double b0 = 1.0, b1 = d[k];
      if (k < s) {
        const double f = dome_factor(d[k], d[s], 0.0);  // the dome from the ring at d[s] to the tip at 0
        b0 = f;
        b1 = f * d[s];
      }
      const double r = slice_component(st.slices[win[k]], axis);
      a00 += b0 * b0; a01 += b0 * b1; a11 += b1 * b1;
      r0 += b0 * r; r1 += b1 * r; rr += r * r;
    }
    const double det = a00 * a11 - a01 * a01;
    double p = 0, q = 0;
    if (std::abs(det) > 1e-18 * std::max(1.0, a00 * a11)) {
      p = (r0 * a11 - r1 * a01) / det;
      q = (a00 * r1 - a01 * r0) / det;
    } else if (a00 > 0) {
      p = r0 / a00;
    }
    // Residual sum of squares of the fitted model.
    total += std::max(0.0, rr - 2 * (p * r0 + q * r1) + p * p * a00 + 2 * p * q * a01 + q * q * a11);
    if (s > 0) {
      const double R = p + q * d[s];
      double sq = 0.0;
      for (std::size_t k = 0; k < s; ++k) {
        const double e = slice_component(st.slices[win[k]], axis) - R * dome_factor(d[k], d[s], 0.0);
        sq += e * e;
      }
      out.dome_rms =
          std::max(out.dome_rms, R > 0 ? std::sqrt(sq / double(s)) / R : std::numeric_limits<double>::infinity());
    }
  }
  return out;
}

// Distance from world point p to the surface of a part, estimated by its slices as spheres
// (centre distance less the larger semi-axis); infinite without slices.
double distance_to_part(const std::array<double, 3>& p, const PartState& other) {
  double best = std::numeric_limits<double>::infinity();
  for (const SliceGeom& g : other.slices) {
    const auto c = other.shape->frame.to_world(g.x, g.cy, g.cz);
    best = std::min(best, std::hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]) - std::max(g.a, g.b));
  }
  return best;
}

// The end of a part that meets the part it protrudes from (PartShape::parent, a limb or merged
// unit holding it included): the end nearer to that part; -1 without a parent among `parts`.
int end_at_parent(const PartState& st, const std::vector<PartState*>& parts) {
  const int par = st.shape->parent;
  if (par < 0) return -1;
  for (const PartState* other : parts) {
    if (other == &st) continue;
    const std::vector<int>& m = other->shape->members;
    if (other->shape->id != par && std::find(m.begin(), m.end(), par) == m.end()) continue;
    std::array<double, 2> d{};
    for (int end = 0; end < 2; ++end) {
      const SliceGeom& e = st.slices[end == 0 ? 0 : st.slices.size() - 1];
      d[std::size_t(end)] = distance_to_part(
          st.shape->frame.to_world(end == 0 ? st.ring_x.front() : st.ring_x.back(), e.cy, e.cz), *other);
    }
    return d[0] <= d[1] ? 0 : 1;
  }
  return -1;
}

// The unit holding part st's parent (PartShape::parent, as a part or a member); null without.
const PartState* parent_state(const PartState& st, const std::vector<PartState*>& parts) {
  const int par = st.shape->parent;
  if (par < 0) return nullptr;
  for (const PartState* other : parts) {
    if (other == &st) continue;
    const std::vector<int>& m = other->shape->members;
    if (other->shape->id == par || std::find(m.begin(), m.end(), par) != m.end()) return other;
  }
  return nullptr;
}

// Joint ends continued into a plate (docs/thumbnails.md, "Proxies inside their source"). A
// part's slices at the end that meets its parent (end_at_parent) can hold some of the parent's
// surface: the sample table's legs took a piece of the top's corner, so their end d-cylinders
// flared into it and the flared rings stood out of the top's rounded edge. When the parent is a
// plate (its median slice flatter than kPlateFlatness), the run of slices at that end whose
// centres lie inside the plate (its slices widened by a voxel, or its box in its own frame: its
// ellipses do not reach its corners) are covered by it: each takes the centre of the first slice
// outside and its semi-axes where they are smaller (the part continues as itself into the plate,
// as drop_partial_end_slices continues a partial end; never wider), at most half the part's
// slices. The fit then spends no d-cylinder on the flare, and keep_joint_ends_inside_parents
// tucks the continued end ring in. Not for round parents: there an end that tapers and bends
// into its parent grew out of it (PSB Chair 105 at 20: 0.020 -> 0.036 of the diagonal beyond
// the model), and no flare was seen.
constexpr double kPlateFlatness = 1.0 / 3.0;  // a parent whose median slice is flatter is a plate

bool is_plate(const PartState& st) {
  std::vector<double> flatness;
  for (const SliceGeom& g : st.slices)
    if (std::max(g.a, g.b) > 0.0) flatness.push_back(std::min(g.a, g.b) / std::max(g.a, g.b));
  if (flatness.empty()) return false;
  std::nth_element(flatness.begin(), flatness.begin() + std::ptrdiff_t(flatness.size() / 2), flatness.end());
  return flatness[flatness.size() / 2] < kPlateFlatness;
}

// World point p in plate `par`'s box in its own frame (every slice's cy +- a, cz +- b, its
// extent along X), widened by margin.
bool in_plate_box(const std::array<double, 3>& p, const PartState& par, double margin) {
  std::array<double, 4> box{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const SliceGeom& g : par.slices)
    box = {std::min(box[0], g.cy - g.a), std::max(box[1], g.cy + g.a), std::min(box[2], g.cz - g.b),
           std::max(box[3], g.cz + g.b)};
  const std::array<double, 3> q = to_part_frame(p, par.shape->frame);
  return !par.slices.empty() && q[0] >= par.ring_x.front() - margin && q[0] <= par.ring_x.back() + margin &&
         q[1] >= box[0] - margin && q[1] <= box[1] + margin && q[2] >= box[2] - margin && q[2] <= box[3] + margin;
}

void continue_joint_ends_into_parents(const std::vector<PartState*>& parts, double voxel_size) {
  const double margin = std::max(voxel_size, 0.0);
  for (PartState* st : parts) {
    const std::size_t n = st->slices.size();
    const PartState* par = parent_state(*st, parts);
    if (n < 4 || par == nullptr) continue;
    const int end = end_at_parent(*st, parts);
    if (end < 0) continue;
    const PartFrame& f = st->shape->frame;
    // A plate's (a table top's) slice ellipses do not reach its corners, where such legs join:
    // there the plate's box in its own frame (every slice's cy +- a, cz +- b) is its body.
    if (!is_plate(*par)) continue;
    auto in_parent = [&](const std::array<double, 3>& w) {
      return end_point_joined(w, *par, margin) || in_plate_box(w, *par, margin);
    };
    std::size_t inside = 0;  // slices from the joint end whose centre is in the parent
    for (; inside < n / 2; ++inside) {
      const SliceGeom& g = st->slices[end == 0 ? inside : n - 1 - inside];
      if (!in_parent(f.to_world(g.x, g.cy, g.cz))) break;
    }
    if (inside == 0 || inside >= n / 2) continue;
    const SliceGeom out = st->slices[end == 0 ? inside : n - 1 - inside];
    st->continued.assign(n, false);
    for (std::size_t k = 0; k < inside; ++k) {
      SliceGeom& g = st->slices[end == 0 ? k : n - 1 - k];
      g = {g.x, out.cy, out.cz, std::min(g.a, out.a), std::min(g.b, out.b)};  // never wider than it was
      st->continued[end == 0 ? k : n - 1 - k] = true;
    }
  }
}

// Where world point p lies against the fitted d-cylinders of `other` (its rings, linear between
// them, the surface the proxy draws without caps): its ellipse radius ratio at p's place (<= 1:
// inside; infinite beyond the ends), each ellipse widened by `margin`, or by `thin_share` of
// its smaller semi-axis where that is less (a voxel is most of a thin plate's thickness: a leg's
// top ring a voxel above a table top's surface shows as a disc on it).
double fitted_part_level(const std::array<double, 3>& p, const PartState& other, double margin,
                         double thin_share = std::numeric_limits<double>::infinity()) {
  constexpr double kOut = std::numeric_limits<double>::infinity();
  const std::size_t R = other.ring_pos.size();
  if (R == 0 || other.ring_shapes.size() != R) return kOut;
  const std::array<double, 3> q = to_part_frame(p, other.shape->frame);
  if (q[0] < other.ring_pos.front() - margin || q[0] > other.ring_pos.back() + margin) return kOut;
  std::size_t k = 0;
  while (k + 2 < R && q[0] > other.ring_pos[k + 1]) ++k;
  const RingShape& a = other.ring_shapes[k];
  const RingShape& b = other.ring_shapes[std::min(k + 1, R - 1)];
  const double x0 = other.ring_pos[k], x1 = other.ring_pos[std::min(k + 1, R - 1)];
  const double t = x1 > x0 ? std::clamp((q[0] - x0) / (x1 - x0), 0.0, 1.0) : 0.0;
  const double al = a.alpha + t * (b.alpha - a.alpha), be = a.beta + t * (b.beta - a.beta);
  const double cy = a.cy + t * (b.cy - a.cy), cz = a.cz + t * (b.cz - a.cz);
  if (std::min(al, be) > 0.0) margin = std::min(margin, thin_share * std::min(al, be));
  if (!(al + margin > 0.0 && be + margin > 0.0)) return kOut;
  return std::hypot((q[1] - cy) / (al + margin), (q[2] - cz) / (be + margin));
}

bool inside_fitted_part(const std::array<double, 3>& p, const PartState& other, double margin,
                        double thin_share = std::numeric_limits<double>::infinity()) {
  return fitted_part_level(p, other, margin, thin_share) <= 1.0;
}

// Joint ends inside their parent (docs/thumbnails.md, "Proxies inside their source"): the end
// ring of a part at the end that meets its parent (end_at_parent) was placed from the part's
// own slices, so where the parent is thin (a table top over a leg) it stood out through the
// parent's far side (the sample table's leg tops through the top's corners). When points of
// that ring lie outside the parent's fitted d-cylinders (widened by a voxel), the ring is moved
// inwards along its end d-cylinder (towards the next ring, at most kJointPullBack of the way) to
// the first position where it is inside; where none is, to where the fewest points are out,
// and its semi-axes are then scaled (down to kJointMinScale) until it is inside. The parent
// covers the joint, so nothing shows a gap; a ring that cannot get inside keeps its place.
constexpr double kJointPullBack = 0.5;
constexpr double kJointMinScale = 0.5;
constexpr int kJointSamples = 16;
constexpr int kJointSteps = 16;
// Positions tried along the end d-cylinder into a plate: fine enough to find its few voxels.
constexpr int kJointPullSteps = 64;
// The ring's points count as in a plate within this share of its smaller semi-axis
// (inside_fitted_part), not a whole voxel.
constexpr double kJointThinShare = 0.25;

// Joint gaps closed (docs/thumbnails.md, "Proxies inside their source"): an end ring at the
// joint with its parent of which no point lies in the parent's fitted d-cylinders floats beside
// it (a teddy's ear above the head's one frustum, which does not reach the crown the ear sits
// on). When the gap (the least distance from the ring's points to the parent's fitted surface,
// sampled) is at most kJointGapMax of the ring's mean radius, the ring alone — not its whole
// d-cylinder — moves by the vector between the two nearest points, so it touches the parent;
// its d-cylinder leans by at most that much. Wider gaps are left: the part's parent in the
// descriptor is not always what it stands beside (a human's arm hanging from the hips' part),
// and bridging those sheared whole limbs off their source.
constexpr double kJointGapMax = 1.0;
constexpr int kGapSurfaceSteps = 8;  // interpolated rings per parent d-cylinder

bool close_joint_gap(PartState& st, std::size_t k, std::size_t nb, const PartState& par, double max_gap) {
  const std::size_t PR = par.ring_pos.size();
  if (PR < 2 || par.ring_shapes.size() != PR) return false;
  const PartFrame& f = st.shape->frame;
  const PartFrame& pf = par.shape->frame;
  RingShape& r = st.ring_shapes[k];
  const double x = st.ring_pos[k];
  std::vector<std::array<double, 3>> ring;
  for (const auto& d : sector_directions(kJointSamples))
    ring.push_back(f.to_world(x, r.cy + r.alpha * d[0], r.cz + r.beta * d[1]));
  double best = std::numeric_limits<double>::infinity();
  std::array<double, 3> from{}, to{};
  for (std::size_t s = 0; s + 1 < PR; ++s)
    for (int i = 0; i <= kGapSurfaceSteps; ++i) {
      const double t = double(i) / kGapSurfaceSteps;
      const RingShape& a = par.ring_shapes[s];
      const RingShape& b = par.ring_shapes[s + 1];
      const double px = par.ring_pos[s] + t * (par.ring_pos[s + 1] - par.ring_pos[s]);
      const double al = a.alpha + t * (b.alpha - a.alpha), be = a.beta + t * (b.beta - a.beta);
      const double cy = a.cy + t * (b.cy - a.cy), cz = a.cz + t * (b.cz - a.cz);
      for (const auto& d : sector_directions(2 * kJointSamples)) {
        const auto q = pf.to_world(px, cy + al * d[0], cz + be * d[1]);
        for (const auto& p : ring) {
          const double dist = std::hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]);
          if (dist < best) {
            best = dist;
            from = p;
            to = q;
          }
        }
      }
    }
  if (!(best <= std::max(kJointGapMax * 0.5 * (r.alpha + r.beta), max_gap))) return false;
  // The move in the part's frame: along its axis and in the ring's plane.
  std::array<double, 3> v{};
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < 3; ++i) v[c] += f.rotation[i][c] * (to[i] - from[i]);
  const double nx = x + v[0];
  if (k < nb ? nx > st.ring_pos[nb] : nx < st.ring_pos[nb]) return false;  // rings stay in order
  st.ring_pos[k] = nx;
  r.cy += v[1];
  r.cz += v[2];
  return true;
}

// Parts that touch (docs/thumbnails.md, "Proxies inside their source"): the gap above can be
// wider than the ring's radius where the parent's fitted d-cylinders do not reach the part's
// end although the source does — the seat of PSB Chair 105 at 7 d-cylinders is one elliptic
// slab and its front leg stood 0.068 of the diagonal beside the slab's rim, under the seat's
// corner. When the part's end touches the parent in the source (the end's point, its end
// slice's centre at its extent, within the parent's measured slices widened by max(2 voxels,
// half the end slice's radius), or in a plate's box: its ellipses do not reach its corners),
// the ring moves onto the parent across a gap of up to kJoinLean of its end d-cylinder's
// length, so the d-cylinder leans by at most atan(kJoinLean) = 11 degrees. A part whose parent
// in the descriptor is not what it stands against (an arm hanging from the hips' part) does not
// touch it there, and keeps its place.
constexpr double kJoinLean = 0.2;

bool end_touches_parent(const PartState& st, int end, const PartState& par, double voxel_size) {
  const SliceGeom& e = st.slices[end == 0 ? 0 : st.slices.size() - 1];
  const double margin = std::max(2.0 * voxel_size, 0.5 * std::sqrt(e.a * e.b));
  const auto p = st.shape->frame.to_world(end == 0 ? st.ring_x.front() : st.ring_x.back(), e.cy, e.cz);
  return end_point_joined(p, par, margin) || (is_plate(par) && in_plate_box(p, par, margin));
}

void keep_joint_ends_inside_parents(const std::vector<PartState*>& parts, double voxel_size,
                                    const ThumbnailFitOptions& options) {
  for (PartState* st : parts) {
    const std::size_t R = st->rings.size();
    if (R < 2 || st->ring_shapes.size() != R || st->ring_pos.size() != R) continue;
    const PartState* par = parent_state(*st, parts);
    const int end = end_at_parent(*st, parts);
    if (par == nullptr || end < 0) continue;
    const std::size_t k = end == 0 ? 0 : R - 1, nb = end == 0 ? 1 : R - 2;
    const PartFrame& f = st->shape->frame;
    const double margin = std::max(voxel_size, 0.0);
    // A plate is thin where legs join it: its ring points count within kJointThinShare of its
    // smaller semi-axis, over kJointPullSteps positions (round parents: a voxel, kJointSteps).
    const bool plate = is_plate(*par);
    const double thin = plate ? kJointThinShare : std::numeric_limits<double>::infinity();
    const int steps = plate ? kJointPullSteps : kJointSteps;
    // Points of ring r at x, semi-axes scaled by s, outside the parent.
    auto outside = [&](double x, const RingShape& r, double s) {
      int n = 0;
      for (const auto& d : sector_directions(kJointSamples))
        if (!inside_fitted_part(f.to_world(x, r.cy + s * r.alpha * d[0], r.cz + s * r.beta * d[1]), *par, margin, thin))
          ++n;
      return n;
    };
    const RingShape r0 = st->ring_shapes[k], rn = st->ring_shapes[nb];
    const double x0 = st->ring_pos[k], xn = st->ring_pos[nb];
    const int out0 = outside(x0, r0, 1.0);
    if (out0 == 0) continue;
    auto at = [&](double t) {
      RingShape r = r0;
      r.cy += t * (rn.cy - r0.cy);
      r.cz += t * (rn.cz - r0.cz);
      r.alpha += t * (rn.alpha - r0.alpha);
      r.beta += t * (rn.beta - r0.beta);
      return r;
    };
    // The first position with the fewest points out; among equals (none gets all in: a leg at
    // a plate's corner, which the plate's ellipse does not reach), the one whose centre is
    // deepest in the parent — inside the plate, not a disc on its surface. Only a plate moves
    // such a ring there: a limb at 7 d-cylinders whose joint ring went half its length into a
    // round parent lost its smallest part's coverage (PSB Bird 245 at 7: 0.51 -> 0.26).
    double best_t = 0.0, best_level = std::numeric_limits<double>::infinity();
    int best_out = out0;
    for (int i = 1; i <= steps && best_out > 0; ++i) {
      const double t = kJointPullBack * double(i) / steps;
      const RingShape r = at(t);
      const double x = x0 + t * (xn - x0);
      const double level = fitted_part_level(f.to_world(x, r.cy, r.cz), *par, margin);
      if (!(level <= 1.0)) continue;
      const int n = outside(x, r, 1.0);
      if (n < best_out || (n == best_out && plate && level < best_level)) {
        best_out = n;
        best_t = t;
        best_level = level;
      }
    }
    RingShape r = at(best_t);
    const double x = x0 + best_t * (xn - x0);
    // Only a ring whose centre gets into the parent is tucked in. An end beside it with no
    // point in it is a gap, closed when it is small; other ends beside it are left.
    if (!inside_fitted_part(f.to_world(x, r.cy, r.cz), *par, margin)) {
      if (out0 == kJointSamples && options.close_joint_gaps)
        close_joint_gap(*st, k, nb, *par,
                        options.join_touching_parts && end_touches_parent(*st, end, *par, voxel_size)
                            ? kJoinLean * std::abs(st->ring_pos[nb] - x0)
                            : 0.0);
      continue;
    }
    double s = 1.0;
    if (best_out > 0) {
      if (outside(x, r, kJointMinScale) > 0) {  // cannot get inside: keep its place, or in a plate
        if (plate) {                              // its centre deepest in it, not a disc on it
          st->ring_shapes[k] = r;
          st->ring_pos[k] = x;
        }
        continue;
      }
      double lo = kJointMinScale, hi = 1.0;  // bisection: lo inside, hi outside
      for (int it = 0; it < 20; ++it) {
        const double m = 0.5 * (lo + hi);
        if (outside(x, r, m) == 0) lo = m; else hi = m;
      }
      s = lo;
    }
    r.alpha *= s;
    r.beta *= s;
    st->ring_shapes[k] = r;
    st->ring_pos[k] = x;
  }
}

void find_rounded_free_ends(const std::vector<PartState*>& parts, double voxel_size) {
  for (PartState* st : parts) {
    st->ends = {};
    const std::size_t n = st->slices.size();
    if (n < 4) continue;
    std::array<int, 2> shoulder{-1, -1};
    const int at_parent = end_at_parent(*st, parts);
    for (int end = 0; end < 2; ++end) {
      if (end == at_parent) continue;
      const std::size_t i0 = end == 0 ? 0 : n - 1;
      const SliceGeom& e = st->slices[i0];
      const double x_end = end == 0 ? st->ring_x.front() : st->ring_x.back();
      const double r_end = std::sqrt(e.a * e.b);
      // The window: slices from the end inward while their distance from the end is within
      // kCapWindow of the largest radius so far, at most half the part's slices (so the two
      // ends' shoulders never cross).
      std::vector<std::size_t> win;
      std::vector<double> dist;
      double r_max = 0.0;
      for (std::size_t k = 0; k < (n - 1) / 2 + 1; ++k) {
        const std::size_t i = end == 0 ? k : n - 1 - k;
        const double dk = std::abs(x_end - st->slices[i].x);
        r_max = std::max(r_max, std::sqrt(st->slices[i].a * st->slices[i].b));
        if (k > 0 && dk > kCapWindow * r_max) break;
        win.push_back(i);
        dist.push_back(dk);
      }
      if (win.size() < 3) continue;
      const double flat = cap_model_error(*st, win, dist, 0).total;
      double best = std::numeric_limits<double>::infinity(), best_rms = 0.0;
      std::size_t best_s = 0;
      for (std::size_t sidx = 1; sidx + 1 < win.size(); ++sidx) {
        if (!(dist[sidx] > 0.0)) continue;
        const CapModelError err = cap_model_error(*st, win, dist, sidx);
        if (err.total < best) {
          best = err.total;
          best_rms = err.dome_rms;
          best_s = sidx;
        }
      }
      const SliceGeom& sh = st->slices[win[best_s]];
      if (best_s == 0 || !(best < kCapGain * flat) || !(best_rms <= kCapRms)) continue;
      if (!(r_end <= kRoundedEnd * std::sqrt(sh.a * sh.b))) continue;
      const double margin = std::max(2.0 * voxel_size, 0.5 * r_end);
      const std::array<double, 3> p = st->shape->frame.to_world(x_end, e.cy, e.cz);
      bool joined = false;
      for (const PartState* other : parts)
        if (other != st && end_point_joined(p, *other, margin)) joined = true;
      if (joined) continue;
      shoulder[std::size_t(end)] = int(win[best_s]);
      RoundedEnd& out = st->ends[std::size_t(end)];
      out.capped = true;
      out.x_tip = x_end;
    }
    // The fit starts from one d-cylinder between the two end rings (Fig. 3.6a), now at the
    // shoulders of capped ends.
    st->rings = {shoulder[0] >= 0 ? shoulder[0] : 0, shoulder[1] >= 0 ? shoulder[1] : int(n) - 1};
  }
}

// Flat ends inside their part's cross-section (docs/thumbnails.md, "Proxies inside their
// source"). An end ring that is neither capped (a dome follows the source to its tip) nor at the
// joint with its parent (keep_joint_ends_inside_parents) is the least-squares line through the
// end's slices taken to the part's extent, so where the source rounds off without being a dome
// (a horse's chest, a teddy's crown under its ears) the line's ring is wider than the last
// slices and its flat disc stands out of the source. The measured slice ellipse at the ring's
// position (the nearest slice's, widened by a voxel) is the source's cross-section there; when
// points of the ring leave it, the ring's semi-axes are scaled down (to kFlatMinScale at most)
// until it is inside; where that is not enough, the shrunk ring moves inwards along its end
// d-cylinder (at most kFlatPullBack of the way, as keep_rings_inside_part_box moves end rings).
// Shrinking first keeps a tip's length (a merged finger: moving in cut 5 of its 10 units).
constexpr double kFlatPullBack = 0.25;
constexpr double kFlatMinScale = 0.5;
// How far past the measured end slice a flat ring may reach before it counts as out: the
// ellipse's semi-axes times kFlatSlack (then a voxel). Without slack every rounded finger tip
// was cut back to where its slices are full width (PSB Hand 185 at 7: IoU 0.73 -> 0.61; 1.25
// still -0.009); the rule is for the disc that stands far out of a blunt end (a horse's chest).
constexpr double kFlatSlack = 1.5;

// World point p inside descriptor part `part`'s measured slices: the slice nearest its local x
// (within the part's extent and a margin), its ellipse widened by `margin`.
bool inside_measured_part(const std::array<double, 3>& p, const PartShape& part, double margin) {
  if (part.slices.empty()) return false;
  const std::array<double, 3> q = to_part_frame(p, part.frame);
  if (q[0] < part.x_min - margin || q[0] > part.x_max + margin) return false;
  const BodySlice* best = &part.slices.front();
  for (const BodySlice& sl : part.slices)
    if (std::abs(sl.x - q[0]) < std::abs(best->x - q[0])) best = &sl;
  const auto ab = ellipse_radii_from_measurements(best->rw, best->rh);
  return std::hypot((q[1] - best->cy) / (ab[0] + margin), (q[2] - best->cz) / (ab[1] + margin)) <= 1.0;
}

void pull_flat_ends_inside(const std::vector<PartState*>& parts, const ShapeDescriptor& shape, double voxel_size) {
  const double margin = std::max(voxel_size, 0.0);
  for (PartState* st : parts) {
    const std::size_t R = st->rings.size(), n = st->slices.size();
    if (R < 2 || n == 0 || st->ring_shapes.size() != R || st->ring_pos.size() != R) continue;
    const int at_parent = end_at_parent(*st, parts);
    const std::vector<int>& own = st->shape->members;  // a limb's or a merge's pieces
    // World point w in the measured slices of a descriptor part other than this unit's own.
    auto in_other_part = [&](const std::array<double, 3>& w, double widen) {
      for (const PartShape& other : shape.parts)
        if (other.id != st->shape->id && std::find(own.begin(), own.end(), other.id) == own.end() &&
            inside_measured_part(w, other, widen))
          return true;
      return false;
    };
    for (int end = 0; end < 2; ++end) {
      if (end == at_parent || st->ends[std::size_t(end)].capped) continue;
      const std::size_t k = end == 0 ? 0 : R - 1, nb = end == 0 ? 1 : R - 2;
      // An end at any other part of the descriptor (kept or left out by the budget) is a joint,
      // not the source's outline: there the wide ring covers the neighbour (a palm's end over
      // the fingers a budget of 7 leaves out: shrinking it cost PSB Hand 185 0.12 of IoU).
      {
        const SliceGeom& e = st->slices[end == 0 ? 0 : n - 1];
        const auto p = st->shape->frame.to_world(end == 0 ? st->ring_x.front() : st->ring_x.back(), e.cy, e.cz);
        if (in_other_part(p, std::max(2.0 * margin, 0.5 * std::sqrt(e.a * e.b)))) continue;
      }
      // Points of ring r at x (semi-axes scaled by s) outside the slice ellipse nearest x.
      auto outside = [&](double x, const RingShape& r, double s) {
        std::size_t j = 0;
        for (std::size_t i = 1; i < n; ++i)
          if (std::abs(st->slices[i].x - x) < std::abs(st->slices[j].x - x)) j = i;
        const SliceGeom& g = st->slices[j];
        int out = 0;
        for (const auto& d : sector_directions(kJointSamples)) {
          const double py = r.cy + s * r.alpha * d[0], pz = r.cz + s * r.beta * d[1];
          if (std::hypot((py - g.cy) / (kFlatSlack * g.a + margin), (pz - g.cz) / (kFlatSlack * g.b + margin)) <= 1.0)
            continue;
          // Out of the part's own cross-section, but maybe in the source all the same: in a
          // neighbour (a palm's end ring over the fingers the budget left out).
          if (!in_other_part(st->shape->frame.to_world(x, py, pz), margin)) ++out;
        }
        return out;
      };
      const RingShape r0 = st->ring_shapes[k], rn = st->ring_shapes[nb];
      const double x0 = st->ring_pos[k], xn = st->ring_pos[nb];
      if (outside(x0, r0, 1.0) == 0 || !(std::abs(xn - x0) > 0.0)) continue;
      // A child joined within the stretch the ring may move over holds it: the ring stops short
      // of the child's joint ring and is not shrunk, so keep_joint_ends_inside_parents can still
      // tuck the child in (a table top's rim over its legs).
      double pull_back = kFlatPullBack;
      bool holds_child = false;
      for (const PartState* c : parts) {
        if (c == st || parent_state(*c, parts) != st) continue;
        const int ce = end_at_parent(*c, parts);
        const std::size_t cR = c->ring_pos.size();
        if (ce < 0 || cR == 0 || c->ring_shapes.size() != cR) continue;
        const RingShape& cr = c->ring_shapes[ce == 0 ? 0 : cR - 1];
        const double cx = c->ring_pos[ce == 0 ? 0 : cR - 1];
        const double xj = to_part_frame(c->shape->frame.to_world(cx, cr.cy, cr.cz), st->shape->frame)[0];
        const double room = (std::abs(xj - x0) - std::max(cr.alpha, cr.beta)) / std::abs(xn - x0);
        if (room < pull_back) {
          pull_back = std::max(0.0, room);
          holds_child = true;
        }
      }
      // Every position t along the end d-cylinder (0 .. pull_back of the way) with the largest
      // scale (>= kFlatMinScale, 1 while a child holds the end) that brings the ring inside; of
      // those, the one that keeps the most of the end d-cylinder's volume (a frustum of elliptic
      // ends: L/3 (A0 + A1 + sqrt(A0 A1))). A tip shrinks in place and keeps its length (a merged
      // finger: moving in cut 5 of its 10 units), a blunt end moves in and keeps its girth.
      const double min_scale = holds_child ? 1.0 : kFlatMinScale;
      auto at = [&](double t, double sc) {
        RingShape q = r0;
        q.cy += t * (rn.cy - r0.cy);
        q.cz += t * (rn.cz - r0.cz);
        q.alpha = sc * (r0.alpha + t * (rn.alpha - r0.alpha));
        q.beta = sc * (r0.beta + t * (rn.beta - r0.beta));
        return q;
      };
      auto largest_inside_scale = [&](double t) {
        const double xt = x0 + t * (xn - x0);
        const RingShape q = at(t, 1.0);
        if (outside(xt, q, 1.0) == 0) return 1.0;
        if (min_scale >= 1.0 || outside(xt, q, min_scale) > 0) return 0.0;
        double lo = min_scale, hi = 1.0;  // bisection: lo inside, hi outside
        for (int it = 0; it < 20; ++it) {
          const double m = 0.5 * (lo + hi);
          if (outside(xt, q, m) == 0) lo = m; else hi = m;
        }
        return lo;
      };
      const double an = rn.alpha * rn.beta, length = std::abs(xn - x0);
      double best_t = -1.0, best_s = 1.0, best_volume = -1.0;
      for (int i = 0; i <= kJointSteps; ++i) {
        const double t = pull_back * double(i) / kJointSteps;
        const double sc = largest_inside_scale(t);
        if (!(sc > 0.0)) continue;
        const RingShape q = at(t, sc);
        const double a0 = q.alpha * q.beta;
        const double volume = (1.0 - t) * length / 3.0 * (a0 + an + std::sqrt(std::max(0.0, a0 * an)));
        if (volume > best_volume) {
          best_volume = volume;
          best_t = t;
          best_s = sc;
        }
      }
      RingShape r = r0;
      double x = x0;
      if (best_t >= 0.0) {
        r = at(best_t, best_s);
        x = x0 + best_t * (xn - x0);
      } else {  // nowhere inside: where the fewest points are out, at the smallest scale
        double fewest_t = 0.0;
        int fewest = outside(x0, at(0.0, min_scale), 1.0);
        for (int i = 1; i <= kJointSteps && fewest > 0; ++i) {
          const double t = pull_back * double(i) / kJointSteps;
          const int o = outside(x0 + t * (xn - x0), at(t, min_scale), 1.0);
          if (o < fewest) {
            fewest = o;
            fewest_t = t;
          }
        }
        r = at(fewest_t, min_scale);
        x = x0 + fewest_t * (xn - x0);
      }
      st->ring_shapes[k] = r;
      st->ring_pos[k] = x;
    }
  }
}

}  // namespace detail
}  // namespace skelform
