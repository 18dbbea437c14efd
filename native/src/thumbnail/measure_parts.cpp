// Stage 7 (§3.2.2): PCA frame per part, slices along the first principal axis, body
// measurements per slice.
//
// Samples: points sampled on the part's mesh triangles, as the dissertation does ("for each
// triangle face belonging to a decomposed part, we uniformly extract sample points within the
// surface of the triangle"), not surface voxels. Why: (1) precision — surface voxels quantise
// the surface to +-half a voxel, which for a thin limb of radius 2-3 voxels is a 20 % radius
// error, while triangle samples are exact at any resolution; (2) every sample carries its
// triangle's normal, which lets a slice ignore the flat caps that close a part (below); (3) the
// triangle labels are the decomposition's per-face output anyway, so nothing else is needed.
//
// Sampling is area-proportional, stratified and deterministic: triangle t gets
// floor(area * density + u_t) samples, one in each of that many distinct sub-triangles of a
// regular subdivision, with u_t, the choice and the jitter drawn from a splitmix64 stream seeded
// by (options.seed, t) — independent of the part order and of the other triangles.
//
// Slice weights: a sample with unit normal n gets weight sqrt(1 - (n·X)^2) in its slice
// (X = the slicing axis). On a surface, dA * sqrt(1 - (n·X)^2) = dl * dx (dl = arc length of
// the cross-section curve), so the weighted samples of a slice are uniform in arc length of the
// part's cross-section whatever the surface slope — and faces perpendicular to X (the flat caps
// that close a limb or a cylinder) get weight 0, so they do not drag the end slices' RW/RH
// towards the interior of the cap disc. A slice with no weight is "empty" and interpolated.
#include "skelform/thumbnail/measure_parts.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "skelform/io/compact_number.h"
#include "skelform/core/errors.h"
#include "skelform/thumbnail/fit_thumbnail.h"
#include "skelform/core/mesh_hash.h"
#include "skelform/parts/pipeline.h"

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

namespace {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline double unit_double(uint64_t& state) { return double(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0); }

struct Sample {
  Eigen::Vector3d p;
  Eigen::Vector3d n;  // unit normal of its triangle
};

using Vec3 = Eigen::Vector3d;

Vec3 vertex(const MeshView& m, int32_t i) {
  return Vec3(m.vertices[3 * std::size_t(i)], m.vertices[3 * std::size_t(i) + 1], m.vertices[3 * std::size_t(i) + 2]);
}

// Sign rule for a principal axis: its largest-magnitude component is positive (first such
// component on near-ties), so the frame does not flip with numerical noise.
void fix_sign(Vec3& a) {
  int best = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(a[c]) > std::abs(a[best]) + 1e-12) best = c;
  if (a[best] < 0) a = -a;
}

struct SliceAccumulator {
  double w = 0, wy = 0, wz = 0;
  int count = 0;
};

// Slices of one part from its local sample coordinates (x, y, z) and weights.
std::vector<BodySlice> measure_slices(const std::vector<Vec3>& local, const std::vector<double>& weight,
                                      double x_min, double x_max, double spacing, int sectors) {
  const double length = x_max - x_min;
  const int n = std::max(1, int(std::lround(length / spacing)));
  const double h = length > 0 ? length / n : 1.0;
  // Tent membership: a sample between the mid-planes of slices i and i+1 counts for both, with
  // weights falling linearly with the distance (beyond the first / last mid-plane: fully for
  // that slice). A hard cut makes each slice's sample count jump with every triangle the slab
  // boundary crosses, which shows up as a few tenths of a voxel of noise in the centres; the
  // tent makes membership continuous and the noise mostly cancels.
  struct Share {
    int i;
    double f;
  };
  auto shares = [&](double x, Share out[2]) {
    const double u = (x - x_min) / h - 0.5;  // slice-centre coordinates
    if (u <= 0.0) {
      out[0] = {0, 1.0};
      return 1;
    }
    if (u >= n - 1) {
      out[0] = {n - 1, 1.0};
      return 1;
    }
    const int i = int(std::floor(u));
    const double f = u - i;
    out[0] = {i, 1.0 - f};
    out[1] = {i + 1, f};
    return 2;
  };

  std::vector<SliceAccumulator> acc(static_cast<std::size_t>(n));
  for (std::size_t s = 0; s < local.size(); ++s) {
    Share sh[2];
    const int k = shares(local[s].x(), sh);
    for (int q = 0; q < k; ++q) {
      SliceAccumulator& a = acc[std::size_t(sh[q].i)];
      const double w = weight[s] * sh[q].f;
      a.w += w;
      a.wy += w * local[s].y();
      a.wz += w * local[s].z();
      if (sh[q].f >= 0.5) a.count += 1;
    }
  }
  // Total weight per slice below this fraction of the mean slice weight = no side surface
  // (only caps): interpolate instead of trusting a handful of grazing samples.
  double total_w = 0;
  for (const auto& a : acc) total_w += a.w;
  const double min_w = 1e-3 * total_w / n;

  std::vector<BodySlice> slices(static_cast<std::size_t>(n));
  std::vector<double> sum_dy(std::size_t(n), 0.0), sum_dz(std::size_t(n), 0.0);
  std::vector<std::vector<double>> sec_w(std::size_t(n), std::vector<double>(std::size_t(sectors), 0.0));
  std::vector<std::vector<double>> sec_r(std::size_t(n), std::vector<double>(std::size_t(sectors), 0.0));
  std::vector<bool> valid(std::size_t(n), false);
  for (int i = 0; i < n; ++i) {
    BodySlice& sl = slices[std::size_t(i)];
    sl.x = x_min + (i + 0.5) * h;
    sl.samples = acc[std::size_t(i)].count;
    valid[std::size_t(i)] = acc[std::size_t(i)].w > min_w && acc[std::size_t(i)].w > 0;
    if (valid[std::size_t(i)]) {
      sl.cy = acc[std::size_t(i)].wy / acc[std::size_t(i)].w;
      sl.cz = acc[std::size_t(i)].wz / acc[std::size_t(i)].w;
    }
  }
  const double two_pi = 2.0 * M_PI;
  // visit(slice, weight, dy, dz, share) for every share of a sample in a valid slice, dy and dz
  // relative to that slice's current centre (the passes below).
  auto for_each_share = [&](auto&& visit) {
    for (std::size_t s = 0; s < local.size(); ++s) {
      if (weight[s] <= 0) continue;
      Share sh[2];
      const int nsh = shares(local[s].x(), sh);
      for (int q = 0; q < nsh; ++q) {
        const std::size_t i = std::size_t(sh[q].i);
        if (!valid[i]) continue;
        visit(i, weight[s] * sh[q].f, local[s].y() - slices[i].cy, local[s].z() - slices[i].cz, sh[q].f);
      }
    }
  };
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
  // rings alike; its semi-axes are clamped to the samples' extent from the fitted centre, which
  // bounds the degenerate cases (two parallel lines fit A -> 0, an unbounded semi-axis). The
  // ellipse is stored as the RW/RH it would measure (ellipse_measurements_from_radii), so the
  // descriptor format and the fit's inversion are unchanged. Measured (IoU vs the solid, 128^3,
  // 7 models: biped, hand, PSB Human 1, Teddy 165, FourLeg 381, Hand 185, Armadillo 281), mean
  // at 7 / 20 / 50 / 400 d-cylinders: 0.642 / 0.710 / 0.749 / 0.763 -> 0.711 / 0.791 / 0.853 /
  // 0.878. A failed fit (not an ellipse, centre outside the samples' box) keeps RW/RH.
  std::vector<Eigen::Matrix4d> cm(std::size_t(n), Eigen::Matrix4d::Zero());
  std::vector<Eigen::Vector4d> cr(std::size_t(n), Eigen::Vector4d::Zero());
  std::vector<std::array<double, 4>> ext(std::size_t(n), {0, 0, 0, 0});  // min dy, max dy, min dz, max dz
  for_each_share([&](std::size_t i, double w, double dy, double dz, double f) {
    sum_dy[i] += w * std::abs(dy);
    sum_dz[i] += w * std::abs(dz);
    const Eigen::Vector4d phi(dy * dy, dz * dz, dy, dz);
    cm[i] += w * phi * phi.transpose();
    cr[i] += w * phi;
    if (f >= 0.5) {  // the slice's own samples (as BodySlice::samples counts them)
      ext[i][0] = std::min(ext[i][0], dy);
      ext[i][1] = std::max(ext[i][1], dy);
      ext[i][2] = std::min(ext[i][2], dz);
      ext[i][3] = std::max(ext[i][3], dz);
    }
  });
  for (int i = 0; i < n; ++i) {
    if (!valid[std::size_t(i)]) continue;
    BodySlice& sl = slices[std::size_t(i)];
    const double w = acc[std::size_t(i)].w;
    sl.rw = sum_dy[std::size_t(i)] / w;
    sl.rh = sum_dz[std::size_t(i)] / w;
    const Eigen::Vector4d c = cm[std::size_t(i)].ldlt().solve(cr[std::size_t(i)]);
    const double A = c[0], B = c[1];
    if (!c.allFinite() || !(A > 0 && B > 0)) continue;
    const double y0 = -c[2] / (2 * A), z0 = -c[3] / (2 * B);
    const double M = 1 + A * y0 * y0 + B * z0 * z0;
    const auto& e = ext[std::size_t(i)];
    if (!(M > 0) || y0 < e[0] || y0 > e[1] || z0 < e[2] || z0 > e[3]) continue;
    const double a = std::min(std::sqrt(M / A), std::max(e[1] - y0, y0 - e[0]));
    const double b = std::min(std::sqrt(M / B), std::max(e[3] - z0, z0 - e[2]));
    if (!(a > 0 && b > 0)) continue;
    sl.cy += y0;
    sl.cz += z0;
    const auto m = ellipse_measurements_from_radii(a, b);
    sl.rw = m[0];
    sl.rh = m[1];
  }
  // Pass 3: the sector profile about the final centre.
  for_each_share([&](std::size_t i, double w, double dy, double dz, double /*share*/) {
    double ang = std::atan2(dz, dy);
    if (ang < 0) ang += two_pi;
    const int k = std::min(sectors - 1, int(ang / two_pi * sectors));
    sec_w[i][std::size_t(k)] += w;
    sec_r[i][std::size_t(k)] += w * std::hypot(dy, dz);
  });
  for (int i = 0; i < n; ++i) {
    BodySlice& sl = slices[std::size_t(i)];
    sl.profile.assign(std::size_t(sectors), 0.0);
    if (!valid[std::size_t(i)]) continue;
    // Sector means; empty sectors (an open mesh, a few samples) take the mean of their nearest
    // non-empty sectors on both sides, circularly.
    std::vector<int> have;
    for (int k = 0; k < sectors; ++k)
      if (sec_w[std::size_t(i)][std::size_t(k)] > 0) have.push_back(k);
    for (int k : have) sl.profile[std::size_t(k)] = sec_r[std::size_t(i)][std::size_t(k)] / sec_w[std::size_t(i)][std::size_t(k)];
    if (have.empty()) continue;
    for (int k = 0; k < sectors; ++k) {
      if (sec_w[std::size_t(i)][std::size_t(k)] > 0) continue;
      int before = -1, after = -1;
      for (int d = 1; d < sectors && (before < 0 || after < 0); ++d) {
        const int kb = ((k - d) % sectors + sectors) % sectors, ka = (k + d) % sectors;
        if (before < 0 && sec_w[std::size_t(i)][std::size_t(kb)] > 0) before = kb;
        if (after < 0 && sec_w[std::size_t(i)][std::size_t(ka)] > 0) after = ka;
      }
      sl.profile[std::size_t(k)] = 0.5 * (sec_r[std::size_t(i)][std::size_t(before)] / sec_w[std::size_t(i)][std::size_t(before)] +
                                          sec_r[std::size_t(i)][std::size_t(after)] / sec_w[std::size_t(i)][std::size_t(after)]);
    }
  }
  // Empty slices: linear interpolation between the nearest valid slices; beyond the first /
  // last valid slice, copies of it (§3.2.2 leaves this open).
  std::vector<int> good;
  for (int i = 0; i < n; ++i)
    if (valid[std::size_t(i)]) good.push_back(i);
  if (good.empty()) return {};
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
      sl.profile[std::size_t(k)] = a->profile[std::size_t(k)] + t * (b->profile[std::size_t(k)] - a->profile[std::size_t(k)]);
    sl.samples = 0;  // marks "interpolated"
  }
  return slices;
}

}  // namespace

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

namespace {
ShapeDescriptor measure_labelled(const MeshView& mesh, const std::vector<int32_t>& triangle_labels, double voxel_size,
                                 const std::vector<std::vector<std::array<double, 3>>>& part_skeletons, int base_part,
                                 const MeasureOptions& options, const Progress& progress, double fixed_quantum);
}  // namespace

ShapeDescriptor measure_parts(const MeshView& mesh, const std::vector<int32_t>& triangle_labels, double voxel_size,
                              const std::vector<std::vector<std::array<double, 3>>>& part_skeletons, int base_part,
                              const MeasureOptions& options, const Progress& progress) {
  return measure_labelled(mesh, triangle_labels, voxel_size, part_skeletons, base_part, options, progress, 0.0);
}

namespace {
// PCA frame (§3.2.2) of the points — mean and covariance, axes by decreasing variance, signs
// fixed, right-handed — quantised to `quantum` before the local coordinates are taken (so the
// stored frame and slices agree exactly), then the slices. With normals, a point's slice weight
// is sqrt(1 - (n . X)^2) (arc length of the cross-section; flat caps weigh nothing), else 1.
void frame_and_slices(PartShape& part, const std::vector<Vec3>& points, const std::vector<Vec3>* normals,
                      double quantum, double voxel_size, const MeasureOptions& options) {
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
    part.frame.origin[std::size_t(r)] = quantize(mean[r], quantum);
    for (int c = 0; c < 3; ++c) part.frame.rotation[std::size_t(r)][std::size_t(c)] = quantize(R(r, c), 1e-5);
  }
  Eigen::Matrix3d Rq;
  Vec3 origin_q;
  for (int r = 0; r < 3; ++r) {
    origin_q[r] = part.frame.origin[std::size_t(r)];
    for (int c = 0; c < 3; ++c) Rq(r, c) = part.frame.rotation[std::size_t(r)][std::size_t(c)];
  }
  const Eigen::Matrix3d Rinv = Rq.inverse();

  std::vector<Vec3> local(points.size());
  std::vector<double> weight(points.size(), 1.0);
  double x_min = std::numeric_limits<double>::infinity(), x_max = -x_min;
  for (std::size_t s = 0; s < points.size(); ++s) {
    local[s] = Rinv * (points[s] - origin_q);
    if (normals) {
      const double nx = (*normals)[s].dot(e1);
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
}

}  // namespace

PartShape merge_part_shapes(const PartShape& a, const PartShape& b, const ShapeDescriptor& shape) {
  // Each slice's cross-section as points: 8 directions, the radius in each interpolated
  // linearly between the sector profile's mid-angles (the ellipse of RW/RH without a profile).
  constexpr int kDirections = 8;
  std::vector<Vec3> points;
  for (const PartShape* p : {&a, &b}) {
    for (const BodySlice& sl : p->slices) {
      const int K = int(sl.profile.size());
      const auto ab = ellipse_radii_from_measurements(sl.rw, sl.rh);
      for (int d = 0; d < kDirections; ++d) {
        const double phi = 2.0 * M_PI * (d + 0.5) / kDirections;
        double r;
        if (K > 0) {
          const double u = phi / (2.0 * M_PI) * K - 0.5;  // sector k's mid-angle at u = k
          const int k0 = int(std::floor(u));
          const double f = u - k0;
          r = (1 - f) * sl.profile[std::size_t(((k0 % K) + K) % K)] + f * sl.profile[std::size_t(((k0 + 1) % K + K) % K)];
        } else {
          const double c = std::cos(phi), s = std::sin(phi);
          const double den = std::sqrt(ab[1] * ab[1] * c * c + ab[0] * ab[0] * s * s);
          r = den > 0 ? ab[0] * ab[1] / den : 0.0;
        }
        const auto w = p->frame.to_world(sl.x, sl.cy + r * std::cos(phi), sl.cz + r * std::sin(phi));
        points.emplace_back(w[0], w[1], w[2]);
      }
    }
  }
  if (points.empty()) throw InvalidInputError("merge_part_shapes: neither part has slices");
  PartShape out;
  out.id = a.id;
  out.color = a.color;
  out.area = a.area + b.area;
  out.samples = a.samples + b.samples;
  out.skeleton = a.skeleton;
  out.skeleton.insert(out.skeleton.end(), b.skeleton.begin(), b.skeleton.end());
  out.members = a.members.empty() ? std::vector<int>{a.id} : a.members;
  if (b.members.empty())
    out.members.push_back(b.id);
  else
    out.members.insert(out.members.end(), b.members.begin(), b.members.end());
  std::sort(out.members.begin(), out.members.end());
  const double quantum = shape.quantum > 0 ? shape.quantum : 1e-4;
  const double voxel_size = shape.voxel_size > 0 ? shape.voxel_size : 1.0;
  // The frame is quantised (frame_and_slices) like every part's; the slices are not: the merge
  // is an intermediate of the fit, recomputed identically from the same descriptor on every
  // re-fit, and decimal rounding of thousands of slice numbers would cost more than the fit.
  frame_and_slices(out, points, nullptr, quantum, voxel_size, shape.options);
  return out;
}

namespace {
// fixed_quantum > 0: use it instead of the quantum of these samples' extent (the limbs of a
// descriptor are stored at the quantum of its parts).
ShapeDescriptor measure_labelled(const MeshView& mesh, const std::vector<int32_t>& triangle_labels, double voxel_size,
                                 const std::vector<std::vector<std::array<double, 3>>>& part_skeletons, int base_part,
                                 const MeasureOptions& options, const Progress& progress, double fixed_quantum) {
  validate_mesh(mesh);
  if (triangle_labels.size() != mesh.num_triangles)
    throw InvalidInputError("triangle_labels has " + std::to_string(triangle_labels.size()) +
                            " entries but the mesh has " + std::to_string(mesh.num_triangles) +
                            " triangles: pass one part label per triangle");
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size))
    throw InvalidInputError("voxel_size must be a positive finite number (the decomposition's voxel size)");
  if (!(options.slice_spacing > 0.0) || !std::isfinite(options.slice_spacing))
    throw InvalidInputError("MeasureOptions.slice_spacing must be positive (in voxels; default 1)");
  if (!(options.sample_density > 0.0) || !std::isfinite(options.sample_density))
    throw InvalidInputError("MeasureOptions.sample_density must be positive (samples per voxel area; default 16)");
  if (options.profile_sectors < 4 || options.profile_sectors > 64)
    throw InvalidInputError("MeasureOptions.profile_sectors must be in 4..64 (default 8)");
  if (options.max_samples < 1000)
    throw InvalidInputError("MeasureOptions.max_samples must be at least 1000");
  if (options.min_samples_per_part < 1)
    throw InvalidInputError("MeasureOptions.min_samples_per_part must be at least 1");
  progress.update("measure", 0.0);

  // Triangles and areas per part, in ascending id (std::map: stable order).
  std::map<int, std::vector<std::size_t>> part_tris;
  std::vector<double> tri_area(mesh.num_triangles, 0.0);
  std::map<int, double> part_area;
  for (std::size_t t = 0; t < mesh.num_triangles; ++t) {
    const int label = triangle_labels[t];
    if (label < 0) continue;
    const int32_t* tri = mesh.triangles + 3 * t;
    const Vec3 a = vertex(mesh, tri[0]), b = vertex(mesh, tri[1]), c = vertex(mesh, tri[2]);
    tri_area[t] = 0.5 * (b - a).cross(c - a).norm();
    if (!(tri_area[t] > 0.0)) continue;
    part_tris[label].push_back(t);
    part_area[label] += tri_area[t];
  }
  if (part_tris.empty())
    throw InvalidInputError("no labelled triangle of non-zero area: every triangle label is negative or its triangle is degenerate");

  // Densities: base density per voxel area, raised for small parts, then scaled down together
  // when the total would exceed max_samples.
  const double base_density = options.sample_density / (voxel_size * voxel_size);
  std::map<int, double> density;
  double expected_total = 0;
  for (const auto& [id, area] : part_area) {
    density[id] = std::max(base_density, double(options.min_samples_per_part) / area);
    expected_total += density[id] * area;
  }
  if (expected_total > double(options.max_samples)) {
    const double f = double(options.max_samples) / expected_total;
    for (auto& [id, d] : density) d *= f;
  }

  ShapeDescriptor shape;
  shape.voxel_size = voxel_size;
  shape.mesh_hash = mesh_hash_hex(mesh);
  shape.options = options;

  std::vector<std::vector<Sample>> all_samples;
  std::vector<int> ids;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& [id, tris] : part_tris) {
    progress.check_cancel();
    std::vector<Sample> samples;
    const double d = density[id];
    samples.reserve(std::size_t(part_area[id] * d + double(tris.size())) + 16);
    std::vector<int> pick;  // sub-triangle choice buffer, reused across triangles
    for (std::size_t t : tris) {
      const int32_t* tri = mesh.triangles + 3 * t;
      const Vec3 a = vertex(mesh, tri[0]), b = vertex(mesh, tri[1]), c = vertex(mesh, tri[2]);
      const Vec3 normal = (b - a).cross(c - a).normalized();
      uint64_t state = options.seed ^ (0xD1B54A32D192ED03ull * (uint64_t(t) + 1));
      // Stratified: the triangle is cut into m^2 >= expect congruent sub-triangles (m = ceil of
      // sqrt of the expected count) and `count` = floor(expect + u) distinct sub-triangles,
      // drawn without replacement, get one jittered sample each. The expected count stays
      // area-proportional while the samples cover the triangle evenly, so slice centres and
      // RW/RH carry far less sampling noise than with independent uniform samples.
      const double expect = tri_area[t] * d;
      const int count = int(std::floor(expect + unit_double(state)));
      if (count <= 0) continue;
      const int m_grid = std::max(1, int(std::ceil(std::sqrt(double(count)))));
      const Vec3 du = (b - a) / m_grid, dv = (c - a) / m_grid;
      const int cells = m_grid * m_grid;
      pick.resize(std::size_t(cells));
      for (int q = 0; q < cells; ++q) pick[std::size_t(q)] = q;
      for (int q = 0; q < count; ++q) {  // partial Fisher-Yates
        const int r = q + int(splitmix64(state) % uint64_t(cells - q));
        std::swap(pick[std::size_t(q)], pick[std::size_t(r)]);
      }
      for (int q = 0; q < count; ++q) {
        // Sub-triangle index -> lattice cell: row i has 2 (m - i) - 1 sub-triangles.
        int cell = pick[std::size_t(q)], i = 0;
        while (cell >= 2 * (m_grid - i) - 1) {
          cell -= 2 * (m_grid - i) - 1;
          ++i;
        }
        const int j = cell / 2;
        const bool down = (cell % 2) == 1;
        const Vec3 p00 = a + double(i) * du + double(j) * dv;
        const Vec3 p0 = down ? Vec3(p00 + du) : p00, p1 = down ? Vec3(p00 + du + dv) : Vec3(p00 + du), p2 = p00 + dv;
        const double r1 = std::sqrt(unit_double(state)), r2 = unit_double(state);
        samples.push_back({(1.0 - r1) * p0 + r1 * (1.0 - r2) * p1 + r1 * r2 * p2, normal});
      }
    }
    if (samples.empty()) {
      // Expected count below one on every triangle: one sample at each triangle centroid.
      for (std::size_t t : tris) {
        const int32_t* tri = mesh.triangles + 3 * t;
        const Vec3 a = vertex(mesh, tri[0]), b = vertex(mesh, tri[1]), c = vertex(mesh, tri[2]);
        samples.push_back({(a + b + c) / 3.0, (b - a).cross(c - a).normalized()});
      }
    }
    for (const auto& s : samples) {
      lo = lo.cwiseMin(s.p);
      hi = hi.cwiseMax(s.p);
    }
    all_samples.push_back(std::move(samples));
    ids.push_back(id);
  }
  shape.quantum = fixed_quantum > 0.0 ? fixed_quantum : decimal_quantum((hi - lo).norm(), 4);

  // Colour ranks: the base part first, then the others in id order.
  int rank = base_part >= 0 && part_tris.count(base_part) ? 1 : 0;
  for (std::size_t pi = 0; pi < ids.size(); ++pi) {
    progress.update("measure", 0.1 + 0.9 * double(pi) / double(ids.size()));
    const std::vector<Sample>& samples = all_samples[pi];
    PartShape part;
    part.id = ids[pi];
    part.color = part.id == base_part ? part_palette_color(0) : part_palette_color(rank++);
    part.area = part_area[part.id];
    part.samples = int(samples.size());

    std::vector<Vec3> points(samples.size()), normals(samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
      points[k] = samples[k].p;
      normals[k] = samples[k].n;
    }
    frame_and_slices(part, points, &normals, shape.quantum, voxel_size, options);
    if (std::size_t(part.id) < part_skeletons.size()) part.skeleton = part_skeletons[std::size_t(part.id)];
    shape.parts.push_back(std::move(part));
  }
  quantize_shape(shape);
  progress.update("measure", 1.0);
  return shape;
}
}  // namespace

ShapeDescriptor measure_parts(const MeshView& mesh, const DecomposeResult& decomposition, const MeasureOptions& options,
                              const Progress& progress) {
  const PartDecomposition& parts = decomposition.parts;
  const SkeletonGraph& skeleton = decomposition.skeleton;
  std::vector<std::vector<std::array<double, 3>>> polylines(std::size_t(std::max(0, parts.num_parts)));
  for (std::size_t p = 0; p < parts.part_skeletons.size() && p < polylines.size(); ++p)
    for (int sv : parts.part_skeletons[p])
      if (sv >= 0 && std::size_t(sv) < skeleton.positions.size())
        polylines[p].push_back(skeleton.geometry.world(skeleton.positions[std::size_t(sv)]));
  double voxel_size = decomposition.voxels.solid.geometry.voxel_size;
  if (!(voxel_size > 0.0)) voxel_size = skeleton.geometry.voxel_size;
  ShapeDescriptor shape =
      measure_parts(mesh, decomposition.triangle_labels, voxel_size, polylines, parts.base_part, options, progress);
  for (PartShape& p : shape.parts)
    if (p.id >= 0 && std::size_t(p.id) < parts.part_parent.size()) p.parent = parts.part_parent[std::size_t(p.id)];

  // Limbs of two or more pieces, measured as one part each (same samples' seed, same quantum).
  std::map<int, std::vector<int>> limb_members;
  for (std::size_t p = 0; p < parts.part_limb.size(); ++p) {
    const int l = parts.part_limb[p];
    if (l >= 0 && l < parts.num_parts) limb_members[l].push_back(int(p));
  }
  std::vector<int32_t> limb_labels(decomposition.triangle_labels.size(), -1);
  std::vector<std::vector<std::array<double, 3>>> limb_polylines(polylines.size());
  bool any = false;
  for (const auto& [l, members] : limb_members) {
    if (members.size() < 2) continue;
    any = true;
    for (int m : members)  // stored for display only: the pieces' polylines in id order
      limb_polylines[std::size_t(l)].insert(limb_polylines[std::size_t(l)].end(), polylines[std::size_t(m)].begin(),
                                            polylines[std::size_t(m)].end());
  }
  if (!any) return shape;
  for (std::size_t t = 0; t < limb_labels.size(); ++t) {
    const int p = decomposition.triangle_labels[t];
    if (p < 0 || std::size_t(p) >= parts.part_limb.size()) continue;
    const int l = parts.part_limb[std::size_t(p)];
    if (limb_members.count(l) && limb_members[l].size() >= 2) limb_labels[t] = l;
  }
  progress.check_cancel();
  ShapeDescriptor limbs = measure_labelled(mesh, limb_labels, voxel_size, limb_polylines, -1, options, {}, shape.quantum);
  for (PartShape& limb : limbs.parts) {
    limb.members = limb_members[limb.id];
    if (limb.id >= 0 && std::size_t(limb.id) < parts.part_parent.size()) limb.parent = parts.part_parent[std::size_t(limb.id)];
    for (const PartShape& p : shape.parts)
      if (p.id == limb.id) limb.color = p.color;  // the limb shows in its body-side piece's colour
    shape.limbs.push_back(std::move(limb));
  }
  return shape;
}

}  // namespace skelform
