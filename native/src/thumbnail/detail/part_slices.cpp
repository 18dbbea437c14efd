#include "part_slices.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "ellipse_box.h"
#include "skelform/io/compact_number.h"
#include "skelform/thumbnail/ellipse_measurements.h"

namespace skelform {
namespace detail {

namespace {

using Vec3 = Eigen::Vector3d;

// Shells ("Shells" in docs/thumbnails.md): the core of the annulus is empty when the 5 %
// quantile of the in-plane distances is at least this fraction of their median, and the sheet
// is thin when the spread along its normal is at most this fraction of the annulus's width.
// And at least this fraction of its slices (and 3) across the first axis are split by the hole.
constexpr double kShellHoleFraction = 0.35;
constexpr double kShellThickness = 0.25;
constexpr double kShellSplitSlices = 0.25;

// Index of the angular sector (of `sectors` equal ones, counter-clockwise from +x) that the
// direction (x, y) falls in.
int sector_of(double x, double y, int sectors) {
  const double two_pi = 2.0 * M_PI;
  double ang = std::atan2(y, x);
  if (ang < 0) ang += two_pi;
  return std::min(sectors - 1, int(ang / two_pi * sectors));
}

// Tent membership: a sample between the mid-planes of slices i and i+1 counts for both, with
// weights falling linearly with the distance (beyond the first / last mid-plane: fully for
// that slice). A hard cut makes each slice's sample count jump with every triangle the slab
// boundary crosses, which shows up as a few tenths of a voxel of noise in the centres; the
// tent makes membership continuous and the noise mostly cancels.
class TentSlices {
 public:
  struct Share {
    int i;     // slice
    double f;  // fraction of the sample that counts for it
  };

  TentSlices(double x_min, double x_max, double spacing)
      : x_min_(x_min), n_(std::max(1, int(std::lround((x_max - x_min) / spacing)))) {
    const double length = x_max - x_min;
    h_ = length > 0 ? length / n_ : 1.0;
  }

  int count() const { return n_; }
  double mid_plane(int i) const { return x_min_ + (i + 0.5) * h_; }

  // The slices a sample at x counts for (1 or 2, written to out).
  int shares(double x, Share out[2]) const {
    const double u = (x - x_min_) / h_ - 0.5;  // slice-centre coordinates
    if (u <= 0.0) {
      out[0] = {0, 1.0};
      return 1;
    }
    if (u >= n_ - 1) {
      out[0] = {n_ - 1, 1.0};
      return 1;
    }
    const int i = int(std::floor(u));
    const double f = u - i;
    out[0] = {i, 1.0 - f};
    out[1] = {i + 1, f};
    return 2;
  }

 private:
  double x_min_;
  int n_;
  double h_ = 1.0;
};

// The samples of one part in its local frame, with their slice weights.
struct LocalSamples {
  const std::vector<Vec3>& local;
  const std::vector<double>& weight;
};

struct SliceWeight {
  double w = 0, wy = 0, wz = 0;  // total weight, weighted sums of y and z
  int count = 0;                 // samples that count at least half for the slice
};

// Pass 1: per slice the total weight and the weighted sums of the coordinates.
std::vector<SliceWeight> accumulate_slice_weights(const LocalSamples& in, const TentSlices& tent) {
  std::vector<SliceWeight> acc(static_cast<std::size_t>(tent.count()));
  for (std::size_t s = 0; s < in.local.size(); ++s) {
    TentSlices::Share sh[2];
    const int k = tent.shares(in.local[s].x(), sh);
    for (int q = 0; q < k; ++q) {
      SliceWeight& a = acc[std::size_t(sh[q].i)];
      const double w = in.weight[s] * sh[q].f;
      a.w += w;
      a.wy += w * in.local[s].y();
      a.wz += w * in.local[s].z();
      if (sh[q].f >= 0.5) a.count += 1;
    }
  }
  return acc;
}

// The slices at their mid-planes, centred on their weighted centroids. A slice is valid when
// its weight is at least a small fraction of the mean slice weight: below it the slice has no
// side surface (only caps) and is interpolated instead of trusting a handful of grazing samples.
std::vector<BodySlice> place_slices(const std::vector<SliceWeight>& acc, const TentSlices& tent,
                                    std::vector<bool>& valid) {
  const int n = tent.count();
  double total_w = 0;
  for (const auto& a : acc) total_w += a.w;
  const double min_w = 1e-3 * total_w / n;
  std::vector<BodySlice> slices(static_cast<std::size_t>(n));
  valid.assign(std::size_t(n), false);
  for (int i = 0; i < n; ++i) {
    BodySlice& sl = slices[std::size_t(i)];
    const SliceWeight& a = acc[std::size_t(i)];
    sl.x = tent.mid_plane(i);
    sl.samples = a.count;
    valid[std::size_t(i)] = a.w > min_w && a.w > 0;
    if (valid[std::size_t(i)]) {
      sl.cy = a.wy / a.w;
      sl.cz = a.wz / a.w;
    }
  }
  return slices;
}

// visit(slice, weight, dy, dz, share) for every share of a sample in a valid slice, dy and dz
// relative to that slice's current centre.
template <class Visit>
void for_each_share(const LocalSamples& in, const TentSlices& tent, const std::vector<bool>& valid,
                    const std::vector<BodySlice>& slices, Visit&& visit) {
  for (std::size_t s = 0; s < in.local.size(); ++s) {
    if (in.weight[s] <= 0) continue;
    TentSlices::Share sh[2];
    const int nsh = tent.shares(in.local[s].x(), sh);
    for (int q = 0; q < nsh; ++q) {
      const std::size_t i = std::size_t(sh[q].i);
      if (!valid[i]) continue;
      visit(i, in.weight[s] * sh[q].f, in.local[s].y() - slices[i].cy, in.local[s].z() - slices[i].cz, sh[q].f);
    }
  }
}

// Weighted sums of one slice for its body measurements and its conic fit (pass 2).
struct ConicSums {
  double abs_dy = 0.0, abs_dz = 0.0;                    // sums of w |dy|, w |dz|
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();     // sum of w phi phi^T, phi = (dy^2, dz^2, dy, dz)
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();        // sum of w phi
  std::array<double, 4> extent{0, 0, 0, 0};             // min dy, max dy, min dz, max dz of its own samples
};

// The axis-aligned ellipse of a slice's conic fit, relative to the slice's centroid.
struct FittedEllipse {
  double y0, z0;  // centre offset
  double a, b;    // semi-axes along y and z
};

// The interval [c - a, c + a] shrunk to its overlap with the samples' extent [lo, hi] (both
// relative to the centroid); no overlap: the extent itself. Why both sides: an ellipse centred
// off the middle of its samples (a slice of a partial ring, two pieces of a part in one slice)
// and clamped only to its farther side still reached beyond the nearer one by up to the offset:
// the sample table's top quarters reached 0.29 of the model's diagonal outside the table, the
// biped's torso showed a slab beside its hip (docs/thumbnails.md, "Proxies inside their source").
void clamp_to_extent(double lo, double hi, double& c, double& a) {
  const double l = std::max(c - a, lo), h = std::min(c + a, hi);
  if (h > l) {
    c = 0.5 * (l + h);
    a = 0.5 * (h - l);
  } else {
    c = 0.5 * (lo + hi);
    a = 0.5 * (hi - lo);
  }
}

// Solves A dy^2 + B dz^2 + D dy + E dz = 1 (weighted algebraic least squares). False when the
// fit is no ellipse or its centre lies outside the samples' box. The semi-axes are not clamped
// here (measure_slice_ellipses clamps every slice's ellipse, fitted or not, to the box).
bool fit_axis_aligned_ellipse(const ConicSums& sums, FittedEllipse& out) {
  const Eigen::Vector4d c = sums.normal.ldlt().solve(sums.rhs);
  const double A = c[0], B = c[1];
  if (!c.allFinite() || !(A > 0 && B > 0)) return false;
  const double y0 = -c[2] / (2 * A), z0 = -c[3] / (2 * B);
  const double M = 1 + A * y0 * y0 + B * z0 * z0;
  const auto& e = sums.extent;
  if (!(M > 0) || y0 < e[0] || y0 > e[1] || z0 < e[2] || z0 > e[3]) return false;
  const double a = std::sqrt(M / A), b = std::sqrt(M / B);
  if (!(a > 0 && b > 0) || !std::isfinite(a) || !std::isfinite(b)) return false;
  out = {y0, z0, a, b};
  return true;
}

// Pass 2: RW/RH about the centroid, and the normal equations of the axis-aligned conic
// A dy^2 + B dz^2 + D dy + E dz = 1 through the weighted samples (dy, dz relative to the
// centroid; weighted algebraic least squares).
//
// Why a conic fit: mean |dy|, |dz| (and the centroid) describe an ellipse only when the
// slice's samples go all the way round it. A part's surface is open wherever it meets another
// part: a palm whose sides belong to the fingers leaves two parallel sheets (mean |dy| ~
// mean |dz|, a circle instead of a flat ellipse; the sample hand's palm slices had 2-D IoU
// ~0.57), a limb's slices at its junction keep only part of their ring. Points of any arc of
// an ellipse lie exactly on the conic, so the fit recovers the ellipse from open and closed
// rings alike. Every slice's ellipse, fitted or not, is then shrunk to the overlap of its box
// with the box of the slice's own samples on both sides (clamp_to_extent), which bounds the
// degenerate cases (two parallel lines fit A -> 0, an unbounded semi-axis). The
// ellipse is stored as the RW/RH it would measure (ellipse_measurements_from_radii), so the
// descriptor format and the fit's inversion are unchanged. Measured (IoU vs the solid, 128^3,
// 7 models: biped, hand, PSB Human 1, Teddy 165, FourLeg 381, Hand 185, Armadillo 281), mean
// at 7 / 20 / 50 / 400 d-cylinders: 0.642 / 0.710 / 0.749 / 0.763 -> 0.711 / 0.791 / 0.853 /
// 0.878. A failed fit (not an ellipse, centre outside the samples' box) keeps the ellipse
// of the plain means about the centroid.
// Returns per slice the centre of its ellipse before the clamp (the fitted conic's centre, or
// the centroid when the fit failed): for an arc, the centre of the whole ring, about which the
// angular coverage is measured (measure_sector_profiles).
std::vector<std::array<double, 2>> measure_slice_ellipses(const LocalSamples& in, const TentSlices& tent,
                                                          const std::vector<bool>& valid,
                                                          const std::vector<SliceWeight>& acc,
                                                          std::vector<BodySlice>& slices) {
  const int n = tent.count();
  std::vector<ConicSums> sums(static_cast<std::size_t>(n));
  for_each_share(in, tent, valid, slices, [&](std::size_t i, double w, double dy, double dz, double f) {
    ConicSums& cs = sums[i];
    cs.abs_dy += w * std::abs(dy);
    cs.abs_dz += w * std::abs(dz);
    const Eigen::Vector4d phi(dy * dy, dz * dz, dy, dz);
    cs.normal += w * phi * phi.transpose();
    cs.rhs += w * phi;
    if (f >= 0.5) {  // the slice's own samples (as BodySlice::samples counts them)
      cs.extent[0] = std::min(cs.extent[0], dy);
      cs.extent[1] = std::max(cs.extent[1], dy);
      cs.extent[2] = std::min(cs.extent[2], dz);
      cs.extent[3] = std::max(cs.extent[3], dz);
    }
  });
  std::vector<std::array<double, 2>> ring_centre(std::size_t(n), {0.0, 0.0});
  for (int i = 0; i < n; ++i) {
    if (!valid[std::size_t(i)]) continue;
    BodySlice& sl = slices[std::size_t(i)];
    const double w = acc[std::size_t(i)].w;
    const ConicSums& cs = sums[std::size_t(i)];
    FittedEllipse e;
    if (!fit_axis_aligned_ellipse(cs, e)) {
      // The plain means about the centroid (§3.2.2 as written), as an ellipse.
      const auto r = ellipse_radii_from_measurements(cs.abs_dy / w, cs.abs_dz / w);
      e = {0.0, 0.0, r[0], r[1]};
    }
    ring_centre[std::size_t(i)] = {sl.cy + e.y0, sl.cz + e.z0};
    clamp_to_extent(cs.extent[0], cs.extent[1], e.y0, e.a);
    clamp_to_extent(cs.extent[2], cs.extent[3], e.z0, e.b);
    sl.cy += e.y0;
    sl.cz += e.z0;
    const auto m = ellipse_measurements_from_radii(e.a, e.b);
    sl.rw = m[0];
    sl.rh = m[1];
  }
  return ring_centre;
}

// Per slice and sector: total weight and weighted sum of distances from the slice's centre.
struct SectorSums {
  std::vector<double> w, r;
  double mean(int k) const { return r[std::size_t(k)] / w[std::size_t(k)]; }
  bool empty(int k) const { return !(w[std::size_t(k)] > 0); }
};

// One slice's profile: the sector means; empty sectors (an open mesh, a few samples) take the
// mean of their nearest non-empty sectors on both sides, circularly.
void fill_profile(const SectorSums& sec, int sectors, BodySlice& sl) {
  std::vector<int> have;
  for (int k = 0; k < sectors; ++k)
    if (!sec.empty(k)) have.push_back(k);
  for (int k : have) sl.profile[std::size_t(k)] = sec.mean(k);
  if (have.empty()) return;
  for (int k = 0; k < sectors; ++k) {
    if (!sec.empty(k)) continue;
    int before = -1, after = -1;
    for (int d = 1; d < sectors && (before < 0 || after < 0); ++d) {
      const int kb = ((k - d) % sectors + sectors) % sectors, ka = (k + d) % sectors;
      if (before < 0 && !sec.empty(kb)) before = kb;
      if (after < 0 && !sec.empty(ka)) after = ka;
    }
    sl.profile[std::size_t(k)] = 0.5 * (sec.mean(before) + sec.mean(after));
  }
}

// Pass 3: the sector profile of every valid slice about its final centre (invalid slices get
// an all-zero profile, filled by interpolate_empty_slices).
// Returns per slice the number of sectors, about ring_centre (measure_slice_ellipses), that
// hold at least a quarter of the slice's mean sector weight: its angular coverage (0 for
// invalid slices).
std::vector<int> measure_sector_profiles(const LocalSamples& in, const TentSlices& tent, const std::vector<bool>& valid,
                                         const std::vector<std::array<double, 2>>& ring_centre, int sectors,
                                         std::vector<BodySlice>& slices) {
  const int n = tent.count();
  std::vector<SectorSums> sec(std::size_t(n), SectorSums{std::vector<double>(std::size_t(sectors), 0.0),
                                                         std::vector<double>(std::size_t(sectors), 0.0)});
  std::vector<double> around(std::size_t(n) * std::size_t(sectors), 0.0);  // sector weights about ring_centre
  for_each_share(in, tent, valid, slices, [&](std::size_t i, double w, double dy, double dz, double /*share*/) {
    const int k = sector_of(dy, dz, sectors);
    sec[i].w[std::size_t(k)] += w;
    sec[i].r[std::size_t(k)] += w * std::hypot(dy, dz);
    const int k_c = sector_of(dy + slices[i].cy - ring_centre[i][0], dz + slices[i].cz - ring_centre[i][1], sectors);
    around[i * std::size_t(sectors) + std::size_t(k_c)] += w;
  });
  std::vector<int> coverage(std::size_t(n), 0);
  for (int i = 0; i < n; ++i) {
    BodySlice& sl = slices[std::size_t(i)];
    sl.profile.assign(std::size_t(sectors), 0.0);
    if (!valid[std::size_t(i)]) continue;
    fill_profile(sec[std::size_t(i)], sectors, sl);
    const double* a = &around[std::size_t(i) * std::size_t(sectors)];
    double total = 0;
    for (int k = 0; k < sectors; ++k) total += a[k];
    for (int k = 0; k < sectors; ++k) coverage[std::size_t(i)] += a[k] >= 0.25 * total / sectors ? 1 : 0;
  }
  return coverage;
}

// Junction ends (docs/thumbnails.md, "Junction ends"): where a part meets another, its end
// slices often hold only part of a ring — the rest of the cross-section belongs to the other
// part (a leg's top inside the hip, the torso's bottom wrapped round a leg). Even with the
// conic fit such a slice's ellipse is off the part's axis and sized by an arc, and its ring
// shows as a slab or a star at the junction (biped's hips, the quadruped's shoulders). The
// runs of such slices at either end — fewer than sectors - 2 sectors covered — are marked
// invalid, so interpolate_empty_slices continues the nearest full slice to the part's end.
// Only when at least half of the valid slices (and two) are full: a part whose slices are all
// partial (a palm whose sides belong to the fingers: two sheets) keeps them.
void drop_partial_end_slices(const std::vector<int>& coverage, int sectors, std::vector<bool>& valid) {
  const int n = int(valid.size());
  const int full_needed = sectors - 2;
  int n_valid = 0, n_full = 0;
  for (int i = 0; i < n; ++i) {
    n_valid += valid[std::size_t(i)] ? 1 : 0;
    n_full += valid[std::size_t(i)] && coverage[std::size_t(i)] >= full_needed ? 1 : 0;
  }
  if (n_full < 2 || 2 * n_full < n_valid) return;
  for (int dir = 0; dir < 2; ++dir)
    for (int k = 0; k < n; ++k) {
      const int i = dir == 0 ? k : n - 1 - k;
      if (!valid[std::size_t(i)]) continue;
      if (coverage[std::size_t(i)] >= full_needed) break;
      valid[std::size_t(i)] = false;
    }
}

// Empty slices: linear interpolation between the nearest valid slices; beyond the first /
// last valid slice, copies of it (§3.2.2 leaves this open). False when no slice is valid.
bool interpolate_empty_slices(const std::vector<bool>& valid, int sectors, std::vector<BodySlice>& slices) {
  const int n = int(slices.size());
  std::vector<int> good;
  for (int i = 0; i < n; ++i)
    if (valid[std::size_t(i)]) good.push_back(i);
  if (good.empty()) return false;
  for (int i = 0; i < n; ++i) {
    if (valid[std::size_t(i)]) continue;
    auto it = std::lower_bound(good.begin(), good.end(), i);
    const BodySlice* a = nullptr;
    const BodySlice* b = nullptr;
    double t = 0;
    if (it == good.begin()) {
      a = b = &slices[std::size_t(*it)];
    } else if (it == good.end()) {
      a = b = &slices[std::size_t(good.back())];
    } else {
      const int ib = *it, ia = *(it - 1);
      a = &slices[std::size_t(ia)];
      b = &slices[std::size_t(ib)];
      t = double(i - ia) / double(ib - ia);
    }
    BodySlice& sl = slices[std::size_t(i)];
    sl.cy = a->cy + t * (b->cy - a->cy);
    sl.cz = a->cz + t * (b->cz - a->cz);
    sl.rw = a->rw + t * (b->rw - a->rw);
    sl.rh = a->rh + t * (b->rh - a->rh);
    for (int k = 0; k < sectors; ++k)
      sl.profile[std::size_t(k)] =
          a->profile[std::size_t(k)] + t * (b->profile[std::size_t(k)] - a->profile[std::size_t(k)]);
    sl.samples = 0;  // marks "interpolated"
  }
  return true;
}

// Sign rule for a principal axis: its largest-magnitude component is positive (first such
// component on near-ties), so the frame does not flip with numerical noise.
void fix_sign(Vec3& a) {
  int best = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(a[c]) > std::abs(a[best]) + 1e-12) best = c;
  if (a[best] < 0) a = -a;
}

// The PCA frame of the points, quantised into `frame`; returns the unquantised first axis (the
// slicing axis the slice weights are taken against).
Vec3 fit_principal_frame(const std::vector<Vec3>& points, double quantum, PartFrame& frame) {
  Vec3 mean = Vec3::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Vec3 d = p - mean;
    cov += d * d.transpose();
  }
  cov /= double(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Vec3 e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
  fix_sign(e1);
  e2 = (e2 - e2.dot(e1) * e1).normalized();
  fix_sign(e2);
  const Vec3 e3 = e1.cross(e2);  // right-handed
  Eigen::Matrix3d R;
  R.col(0) = e1;
  R.col(1) = e2;
  R.col(2) = e3;
  for (int r = 0; r < 3; ++r) {
    frame.origin[std::size_t(r)] = quantize(mean[r], quantum);
    for (int c = 0; c < 3; ++c) frame.rotation[std::size_t(r)][std::size_t(c)] = quantize(R(r, c), 1e-5);
  }
  return e1;
}

// The points in the (quantised) frame's local coordinates.
std::vector<Vec3> to_local(const PartFrame& frame, const std::vector<Vec3>& points) {
  Eigen::Matrix3d Rq;
  Vec3 origin_q;
  for (int r = 0; r < 3; ++r) {
    origin_q[r] = frame.origin[std::size_t(r)];
    for (int c = 0; c < 3; ++c) Rq(r, c) = frame.rotation[std::size_t(r)][std::size_t(c)];
  }
  const Eigen::Matrix3d Rinv = Rq.inverse();
  std::vector<Vec3> local(points.size());
  for (std::size_t s = 0; s < points.size(); ++s) local[s] = Rinv * (points[s] - origin_q);
  return local;
}

}  // namespace

std::vector<BodySlice> measure_slices(const std::vector<Vec3>& local, const std::vector<double>& weight, double x_min,
                                      double x_max, double spacing, int sectors) {
  const LocalSamples in{local, weight};
  const TentSlices tent(x_min, x_max, spacing);
  const std::vector<SliceWeight> acc = accumulate_slice_weights(in, tent);
  std::vector<bool> valid;
  std::vector<BodySlice> slices = place_slices(acc, tent, valid);
  const std::vector<std::array<double, 2>> ring_centre = measure_slice_ellipses(in, tent, valid, acc, slices);
  const std::vector<int> coverage = measure_sector_profiles(in, tent, valid, ring_centre, sectors, slices);
  drop_partial_end_slices(coverage, sectors, valid);
  if (!interpolate_empty_slices(valid, sectors, slices)) return {};
  return slices;
}

// Every slice's ellipse within the world bounding box of the part's points (docs/thumbnails.md,
// "Proxies inside their source"). The ellipse lies within its samples' box in the part's frame,
// but when the frame is tilted against the world axes and the cross-section does not fill that
// box (an L-shaped or sparse section), the ellipse's world box can still leave the part's: a
// slice of a PSB table reached 5.8 % of the model's diagonal beyond the model. The semi-axes are
// scaled by the largest factor <= 1 that brings the ellipse's world box inside (its centre, a
// weighted mean of the samples or the centre of their box, lies inside).
static void keep_slices_in_world_box(PartShape& part, const std::vector<Vec3>& points, double margin) {
  if (points.empty() || part.slices.empty()) return;
  Vec3 lo = points.front(), hi = points.front();
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= margin;
  hi.array() += margin;
  const PartFrame& f = part.frame;
  const std::array<double, 3> box_lo{lo[0], lo[1], lo[2]}, box_hi{hi[0], hi[1], hi[2]};
  for (BodySlice& sl : part.slices) {
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    const double scale =
        box_fit_scale(f.to_world(sl.x, sl.cy, sl.cz), ellipse_world_half_widths(f, r[0], r[1]), box_lo, box_hi);
    if (scale >= 1.0) continue;
    const auto m = ellipse_measurements_from_radii(scale * r[0], scale * r[1]);
    sl.rw = m[0];
    sl.rh = m[1];
  }
}

// Shells round an axis (docs/thumbnails.md, "Shells"): a part whose surface is a thin sheet
// round a hole — the collar of body surface round the top of a leg that was cut from it, the
// leg's top passing through the hole — has its first two principal axes in the sheet's plane,
// so every slice across the first axis crosses the sheet twice: two arcs with the hole between
// them, whose ellipse is a flat disc bridging the hole (a fin standing out where the body's
// surface curves away from it). Seen along its third axis (the sheet's normal) the sheet is
// an annulus: the samples' in-plane distances from their centre leave an empty core and cover
// every sector round it, and the sheet is thin against the annulus's width (a loop of tube, a
// handle, is as thick as its ring is wide). Such a part is measured along its third axis, so
// each slice is a closed ring round the hole and its ellipse goes through the sheet: the
// d-cylinders follow the collar as the flaring ring it is (§3.2.2 takes the first axis as the
// slicing axis; the text does not consider parts that are not tube-like).
// Slices (one slice spacing wide, at least 16 samples) split by an empty gap across the
// samples' centre: the largest gap between consecutive y values spans the centre and is at
// least max(2 spacings, an eighth of the slice's y extent) — a slice crossing a ring twice. A
// tube's slice is one closed ring and a palm's two parallel sheets overlap in y: no gap.
static int split_slices(const std::vector<Vec3>& local, double centre_y, double spacing, int& counted) {
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  for (const Vec3& p : local) {
    x_min = std::min(x_min, p.x());
    x_max = std::max(x_max, p.x());
  }
  const int n = std::max(1, int(std::ceil((x_max - x_min) / spacing)));
  std::vector<std::vector<double>> ys(static_cast<std::size_t>(n));
  for (const Vec3& p : local) ys[std::size_t(std::min(n - 1, int((p.x() - x_min) / spacing)))].push_back(p.y());
  int split = 0;
  counted = 0;
  for (auto& y : ys) {
    if (y.size() < 16) continue;
    ++counted;
    std::sort(y.begin(), y.end());
    std::size_t best = 0;
    for (std::size_t k = 1; k + 1 < y.size(); ++k)
      if (y[k + 1] - y[k] > y[best + 1] - y[best]) best = k;
    const double gap = y[best + 1] - y[best];
    if (gap >= std::max(2.0 * spacing, 0.125 * (y.back() - y.front())) && y[best] < centre_y && centre_y < y[best + 1])
      ++split;
  }
  return split;
}

static bool is_shell_round_third_axis(const std::vector<Vec3>& local, const std::vector<double>& area_weight,
                                      double spacing, int sectors) {
  if (local.size() < 64) return false;
  double W = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t s = 0; s < local.size(); ++s) {
    W += area_weight[s];
    mean += area_weight[s] * local[s];
  }
  if (!(W > 0)) return false;
  mean /= W;
  std::vector<std::pair<double, double>> radius(local.size());  // (in-plane distance, weight)
  std::vector<double> sector_w(std::size_t(sectors), 0.0);
  double z_var = 0;
  for (std::size_t s = 0; s < local.size(); ++s) {
    const double dx = local[s].x() - mean.x(), dy = local[s].y() - mean.y(), dz = local[s].z() - mean.z();
    radius[s] = {std::hypot(dx, dy), area_weight[s]};
    sector_w[std::size_t(sector_of(dx, dy, sectors))] += area_weight[s];
    z_var += area_weight[s] * dz * dz;
  }
  for (double w : sector_w)
    if (w < 0.25 * W / sectors) return false;  // not all the way round
  std::sort(radius.begin(), radius.end());
  auto quantile = [&radius, W](double q) {
    double acc = 0;
    for (const auto& rw : radius) {
      acc += rw.second;
      if (acc >= q * W) return rw.first;
    }
    return radius.back().first;
  };
  const double r_in = quantile(0.05), r_mid = quantile(0.5), r_out = quantile(0.95);
  const double width = r_out - r_in;
  if (!(width > 0)) return false;
  const bool hole = r_in >= kShellHoleFraction * r_mid;
  const bool thin = std::sqrt(z_var / W) <= kShellThickness * width;
  if (!hole || !thin) return false;
  int counted = 0;
  const int split = split_slices(local, mean.y(), spacing, counted);
  return split >= 3 && double(split) >= kShellSplitSlices * double(counted);
}

// Detached clumps (docs/thumbnails.md, "Detached clumps"): a few faces far from a part can
// carry its label (the classic cow's head part held four small patches on its legs and rump,
// 2.7 % of its area, 25-36 voxels from the head). Their samples tilt the part's PCA axis, stretch its
// extent to them, and the slices between the part and a clump are empty, so their
// interpolated ellipses lead out to it: a spike. The samples are grouped by 26-connected
// cells about two sample spacings wide (a voxel at least, so one surface stays one group);
// the group with the most samples is the part. A group with less than kClumpShare of the
// samples whose nearest cell is farther than max(kClumpGapVoxels voxels, kClumpGapRadii of the
// part's radius) from every group of kClumpShare or more is a detached clump, and its samples
// are not measured. The part's radius: the median distance of its own group's samples from
// that group's principal axis (a tube's radius, a plate's half-width).
constexpr double kClumpShare = 0.1;
constexpr double kClumpGapRadii = 2.0;
constexpr double kClumpGapVoxels = 3.0;

namespace {

// Cells as one 64-bit key: 21 bits per axis, each index offset by one so that a neighbour's
// key is the key plus the packed offset (no borrow between the fields).
constexpr int kCellBits = 21;
constexpr int64_t kCellSpan = (int64_t(1) << kCellBits) - 2;  // indices 0 .. kCellSpan - 1

uint64_t pack_cell(int64_t x, int64_t y, int64_t z) {
  return (uint64_t(x + 1) << (2 * kCellBits)) | (uint64_t(y + 1) << kCellBits) | uint64_t(z + 1);
}

std::array<int64_t, 3> unpack_cell(uint64_t key) {
  const uint64_t mask = (uint64_t(1) << kCellBits) - 1;
  return {int64_t(key >> (2 * kCellBits)) - 1, int64_t((key >> kCellBits) & mask) - 1, int64_t(key & mask) - 1};
}

int64_t neighbour_offset(int dx, int dy, int dz) {
  return dx * (int64_t(1) << (2 * kCellBits)) + dy * (int64_t(1) << kCellBits) + dz;
}

// Union-find over cell indices (path halving; the smaller index is the root, so the result
// does not depend on the order of the unions).
int find_root(std::vector<int>& up, int a) {
  while (up[std::size_t(a)] != a) {
    up[std::size_t(a)] = up[std::size_t(up[std::size_t(a)])];
    a = up[std::size_t(a)];
  }
  return a;
}

// The median distance of the points from their principal axis (through their mean).
double radius_about_axis(const std::vector<Vec3>& pts) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
  const Vec3 axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  std::vector<double> d(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Vec3 v = pts[k] - mean;
    d[k] = (v - v.dot(axis) * axis).norm();
  }
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

std::vector<bool> attached_samples(const std::vector<Vec3>& points, double cell_size, double voxel_size) {
  const std::size_t n = points.size();
  std::vector<bool> keep(n, true);
  if (n < 2 || !(cell_size > 0.0)) return keep;
  Vec3 lo = points.front(), hi = points.front();
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!((hi - lo).maxCoeff() / cell_size < double(kCellSpan))) return keep;  // not finite, or too fine a grid
  auto index = [&](const Vec3& p, double size, int c) { return int64_t(std::floor((p[c] - lo[c]) / size)); };
  // The occupied cells in the order the points first reach them (deterministic), and each
  // point's cell.
  std::unordered_map<uint64_t, int> cell_index;
  cell_index.reserve(n / 4 + 16);
  std::vector<uint64_t> cells;
  std::vector<int> point_cell(n);
  for (std::size_t k = 0; k < n; ++k) {
    const uint64_t key = pack_cell(index(points[k], cell_size, 0), index(points[k], cell_size, 1),
                                   index(points[k], cell_size, 2));
    const auto [it, added] = cell_index.emplace(key, int(cells.size()));
    if (added) cells.push_back(key);
    point_cell[k] = it->second;
  }
  const int nc = int(cells.size());
  std::vector<int> up(static_cast<std::size_t>(nc));
  std::iota(up.begin(), up.end(), 0);
  for (int i = 0; i < nc; ++i)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int64_t off = neighbour_offset(dx, dy, dz);
          if (off <= 0) continue;  // each pair of neighbours once
          const auto it = cell_index.find(cells[std::size_t(i)] + uint64_t(off));
          if (it == cell_index.end()) continue;
          const int a = find_root(up, i), b = find_root(up, it->second);
          if (a != b) up[std::size_t(std::max(a, b))] = std::min(a, b);
        }
  std::vector<int> group_of_cell(static_cast<std::size_t>(nc));
  std::vector<std::size_t> count(std::size_t(nc), 0);
  for (int i = 0; i < nc; ++i) group_of_cell[std::size_t(i)] = find_root(up, i);
  for (std::size_t k = 0; k < n; ++k) ++count[std::size_t(group_of_cell[std::size_t(point_cell[k])])];
  int main_group = 0;
  for (int g = 0; g < nc; ++g)
    if (count[std::size_t(g)] > count[std::size_t(main_group)]) main_group = g;
  if (count[std::size_t(main_group)] == n) return keep;  // one group: nothing detached
  std::vector<Vec3> main_points;
  for (std::size_t k = 0; k < n; ++k)
    if (group_of_cell[std::size_t(point_cell[k])] == main_group) main_points.push_back(points[k]);
  const double gap =
      std::max({kClumpGapVoxels * voxel_size, cell_size, kClumpGapRadii * radius_about_axis(main_points)});
  // The cells of the large groups, binned into coarse cells of the gap's size: a small group is
  // near when a cell of it lies within `gap` (centre to centre) of a large group's cell.
  auto large = [&](int g) { return double(count[std::size_t(g)]) >= kClumpShare * double(n); };
  auto centre_of = [&](int i) {
    const auto c = unpack_cell(cells[std::size_t(i)]);
    return Vec3(lo.x() + (double(c[0]) + 0.5) * cell_size, lo.y() + (double(c[1]) + 0.5) * cell_size,
                lo.z() + (double(c[2]) + 0.5) * cell_size);
  };
  auto coarse_of = [&](const Vec3& p) { return pack_cell(index(p, gap, 0), index(p, gap, 1), index(p, gap, 2)); };
  std::vector<std::pair<uint64_t, int>> coarse;  // (coarse cell, fine cell index) of large groups' cells
  for (int i = 0; i < nc; ++i)
    if (large(group_of_cell[std::size_t(i)])) coarse.push_back({coarse_of(centre_of(i)), i});
  std::sort(coarse.begin(), coarse.end());
  auto near_large = [&](int i) {
    const Vec3 p = centre_of(i);
    const uint64_t c = coarse_of(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const uint64_t q = c + uint64_t(neighbour_offset(dx, dy, dz));
          for (auto it = std::lower_bound(coarse.begin(), coarse.end(), std::make_pair(q, -1));
               it != coarse.end() && it->first == q; ++it)
            if ((centre_of(it->second) - p).norm() <= gap) return true;
        }
    return false;
  };
  std::vector<char> kept(std::size_t(nc), 0);  // per group
  for (int i = 0; i < nc; ++i) {  // a small group is kept as soon as one of its cells is near
    const int g = group_of_cell[std::size_t(i)];
    if (!kept[std::size_t(g)] && (large(g) || near_large(i))) kept[std::size_t(g)] = 1;
  }
  for (std::size_t k = 0; k < n; ++k) keep[k] = kept[std::size_t(group_of_cell[std::size_t(point_cell[k])])] != 0;
  return keep;
}

void measure_frame_and_slices(PartShape& part, const std::vector<Vec3>& all_points, const std::vector<Vec3>* all_normals,
                              double quantum, double voxel_size, const MeasureOptions& options) {
  // Mesh samples only (with normals): a merge's points come from slices and are whole.
  std::vector<Vec3> kept_points, kept_normals;
  const std::vector<Vec3>* pts = &all_points;
  const std::vector<Vec3>* normals = all_normals;
  if (all_normals && all_points.size() > 1) {
    // Cells about two sample spacings wide (samples are area-proportional), at least a voxel.
    const double spacing = part.area > 0.0 ? std::sqrt(part.area / double(all_points.size())) : 0.0;
    const std::vector<bool> keep = attached_samples(all_points, std::max(voxel_size, 2.0 * spacing), voxel_size);
    if (std::find(keep.begin(), keep.end(), false) != keep.end()) {
      for (std::size_t k = 0; k < all_points.size(); ++k)
        if (keep[k]) {
          kept_points.push_back(all_points[k]);
          kept_normals.push_back((*all_normals)[k]);
        }
      pts = &kept_points;
      normals = &kept_normals;
      part.samples = int(kept_points.size());
    }
  }
  const std::vector<Vec3>& points = *pts;
  Vec3 axis = fit_principal_frame(points, quantum, part.frame);
  std::vector<Vec3> local = to_local(part.frame, points);
  if (normals && is_shell_round_third_axis(local, std::vector<double>(points.size(), 1.0),
                                           options.slice_spacing * voxel_size, options.profile_sectors)) {
    // Slice along the third axis: the frame's columns cycled (X, Y, Z) -> (Z, X, Y), still
    // right-handed and exactly as quantised.
    PartFrame& f = part.frame;
    for (int r = 0; r < 3; ++r) {
      auto& row = f.rotation[std::size_t(r)];
      row = {row[2], row[0], row[1]};
    }
    axis = Vec3(f.rotation[0][0], f.rotation[1][0], f.rotation[2][0]).normalized();
    local = to_local(part.frame, points);
  }
  std::vector<double> weight(points.size(), 1.0);
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  for (std::size_t s = 0; s < points.size(); ++s) {
    if (normals) {
      const double nx = (*normals)[s].dot(axis);
      weight[s] = std::sqrt(std::max(0.0, 1.0 - nx * nx));
    }
    x_min = std::min(x_min, local[s].x());
    x_max = std::max(x_max, local[s].x());
  }
  part.x_min = x_min;
  part.x_max = x_max;
  const double spacing = options.slice_spacing * voxel_size;
  part.slices = measure_slices(local, weight, x_min, x_max, spacing, options.profile_sectors);
  if (part.slices.empty()) {
    // Only caps (every normal along X): plain sample means instead of nothing.
    std::fill(weight.begin(), weight.end(), 1.0);
    part.slices = measure_slices(local, weight, x_min, x_max, spacing, options.profile_sectors);
  }
  keep_slices_in_world_box(part, points, voxel_size);
}

}  // namespace detail
}  // namespace skelform
