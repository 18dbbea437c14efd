// Stage 5 (§4.3.2, Eq. 4.2-4.4): surface voxels -> nearest visible SV, and Radius(K).
//
// Nearest-SV search. Eq. 4.2 asks, for every surface voxel V, for the SV K minimising |VK|
// among the SVs joined to V by a straight all-object segment. Done naively that is
// |surface| x |SV| distance evaluations plus line tests. Instead:
//   1. An exact Euclidean feature transform (nearest SV of every grid cell, visibility
//      ignored) by three separable lower-envelope passes (Felzenszwalb & Huttenlocher 2012,
//      carrying the site index along). O(grid), row-parallel, deterministic.
//   2. Each queried voxel tests the line of sight to that SV. Almost always it is visible,
//      and then it is the answer of Eq. 4.2 (no closer SV exists at all).
//   3. Otherwise (concave regions: between fingers, armpits) a fallback enumerates the SVs in
//      increasing (distance, index) order and stops at the first visible one, trying at most
//      kMaxFallbackTests candidates (bounded work); if none is visible the voxel has no SV
//      (d = inf in Eq. 4.2) and nearest_sv = -1.
// Every query is independent, so the TBB loops give the same result as a serial run.
#include "skelform/skeleton/surface_radii.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <utility>

#include "skelform/core/errors.h"

namespace skelform {

namespace {

constexpr int32_t kInf = std::numeric_limits<int32_t>::max();
// Fallback bound: candidates tried per voxel whose feature-transform SV is hidden.
constexpr int kMaxFallbackTests = 96;

// One line of the separable squared-EDT with feature propagation. f: squared distance so far
// (kInf = no site), feat: the site index. Lower envelope of parabolas (Felzenszwalb &
// Huttenlocher). Ties: the earlier parabola in the envelope wins, deterministic per line.
// Only out_f/out_feat[lo..hi] are written (the cells a later pass or the caller reads).
void edt_line(const int32_t* f, const int32_t* feat, int n, int lo, int hi, int32_t* out_f, int32_t* out_feat, int* v,
              double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    const double fq = double(f[q]) + double(q) * q;
    for (;;) {
      if (k < 0) {
        k = 0;
        v[0] = q;
        z[0] = -std::numeric_limits<double>::infinity();
        z[1] = std::numeric_limits<double>::infinity();
        break;
      }
      const int p = v[k];
      const double s = (fq - (double(f[p]) + double(p) * p)) / (2.0 * (q - p));
      if (s <= z[k]) {
        --k;
        continue;
      }
      ++k;
      v[k] = q;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
      break;
    }
  }
  if (k < 0) {
    for (int q = lo; q <= hi; ++q) {
      out_f[q] = kInf;
      out_feat[q] = -1;
    }
    return;
  }
  int j = 0;  // the envelope's parabola at q: the same found from q = lo as from q = 0
  for (int q = lo; q <= hi; ++q) {
    while (z[j + 1] < q) ++j;
    const int p = v[j];
    const long long d = (long long)(q - p) * (q - p) + f[p];
    out_f[q] = d >= kInf ? kInf - 1 : int32_t(d);
    out_feat[q] = feat[p];
  }
}

// Nearest SV of every object cell (Euclidean, ignoring visibility). feat[cell] = SV index.
// Only object cells are answered: the last pass (along z) runs only through the columns that
// hold object voxels, between their lowest and highest one, and each earlier pass writes only
// the cells the next one reads (Ant/85 at 256: 40% of the columns are occupied). Every line
// that is computed is computed whole, as before, so the answers are the same.
void feature_transform(const VoxelGrid& solid, const std::vector<Voxel>& svs, std::vector<int32_t>& dist,
                       std::vector<int32_t>& feat, const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  const std::size_t n = g.size();
  dist.assign(n, kInf);
  feat.assign(n, -1);
  // Sites: ties between SVs at the same cell go to the lowest index.
  for (int s = int(svs.size()) - 1; s >= 0; --s) {
    const Voxel& p = svs[s];
    if (!g.contains(p[0], p[1], p[2])) continue;
    const std::size_t c = g.index(p);
    dist[c] = 0;
    feat[c] = s;
  }
  const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  // Per column (x, y): the z range of its object voxels (empty: lo > hi); per x: the y range of
  // its occupied columns; over all: the x range of the occupied columns.
  std::vector<int> col_lo(std::size_t(nx) * ny, nz), col_hi(std::size_t(nx) * ny, -1);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y) {
      const uint8_t* row = solid.cells.data() + g.index(0, y, z);
      int* lo = col_lo.data() + std::size_t(y) * nx;
      int* hi = col_hi.data() + std::size_t(y) * nx;
      for (int x = 0; x < nx; ++x)
        if (row[x]) {
          lo[x] = std::min(lo[x], z);
          hi[x] = z;
        }
    }
  std::vector<int> y_lo(nx, ny), y_hi(nx, -1);
  int x_lo = nx, x_hi = -1;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      if (col_lo[std::size_t(y) * nx + x] <= col_hi[std::size_t(y) * nx + x]) {
        y_lo[x] = std::min(y_lo[x], y);
        y_hi[x] = y;
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
      }
  if (x_lo > x_hi) return;  // no object voxel
  // Pass along axis `axis`; lines enumerated by the two other coordinates.
  auto pass = [&](int axis) {
    const int len = g.dims[axis];
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
    const int n1 = g.dims[a1], n2 = g.dims[a2];
    std::size_t stride[3] = {1, std::size_t(nx), std::size_t(nx) * ny};
    tbb::parallel_for(tbb::blocked_range<int>(0, n1 * n2), [&](const tbb::blocked_range<int>& r) {
      // The three passes are most of this stage at 512^3: poll the token per chunk so a cancel
      // returns within 1 s (tests/cpp/test_cancel.cpp).
      progress.check_cancel();
      std::vector<int32_t> lf(len), lfeat(len), of(len), ofeat(len);
      std::vector<int> v(len + 1);
      std::vector<double> z(len + 2);
      for (int line = r.begin(); line != r.end(); ++line) {
        const int c1 = line % n1, c2 = line / n1;
        // The cells of this line the next pass (or the caller) reads.
        int lo = x_lo, hi = x_hi;  // axis 0: line (y, z)
        if (axis == 1) lo = y_lo[c1], hi = y_hi[c1];  // line (x, z)
        if (axis == 2) lo = col_lo[std::size_t(c2) * nx + c1], hi = col_hi[std::size_t(c2) * nx + c1];  // (x, y)
        if (lo > hi) continue;
        const std::size_t base = c1 * stride[a1] + c2 * stride[a2];
        bool any = false;
        for (int q = 0; q < len; ++q) {
          const std::size_t c = base + q * stride[axis];
          lf[q] = dist[c];
          lfeat[q] = feat[c];
          any |= lf[q] != kInf;
        }
        if (!any) continue;
        edt_line(lf.data(), lfeat.data(), len, lo, hi, of.data(), ofeat.data(), v.data(), z.data());
        for (int q = lo; q <= hi; ++q) {
          const std::size_t c = base + q * stride[axis];
          dist[c] = of[q];
          feat[c] = ofeat[q];
        }
      }
    });
  };
  pass(0);
  pass(1);
  pass(2);
}

inline long long dist2(const Voxel& a, const Voxel& b) {
  const long long dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// Fallback of step 3: SVs in increasing (d2, index) order, first visible one.
int fallback_nearest_visible(const VoxelGrid& solid, const std::vector<Voxel>& svs, const Voxel& v,
                             long long max_d2, long long* out_d2) {
  using Cand = std::pair<long long, int>;
  std::vector<Cand> cands;
  cands.reserve(svs.size());
  for (int s = 0; s < int(svs.size()); ++s) {
    const long long d = dist2(v, svs[s]);
    if (max_d2 >= 0 && d > max_d2) continue;
    cands.emplace_back(d, s);
  }
  std::priority_queue<Cand, std::vector<Cand>, std::greater<Cand>> heap(std::greater<Cand>(), std::move(cands));
  for (int tries = 0; tries < kMaxFallbackTests && !heap.empty(); ++tries) {
    const Cand c = heap.top();
    heap.pop();
    if (straight_object_path(solid, v, svs[c.second])) {
      *out_d2 = c.first;
      return c.second;
    }
  }
  return -1;
}

}  // namespace

bool straight_object_path(const VoxelGrid& solid, const Voxel& a, const Voxel& b) {
  // Eq. 4.2: the voxels of segment ab "derived by interpolation": one sample per unit step of
  // the dominant axis (a 26-connected digital line), each coordinate a + round-half-up(d s /
  // steps). Evaluated incrementally (quotient and remainder of 2 d s + steps over 2 steps), so
  // it is exact integer arithmetic without a division per step.
  const GridGeometry& g = solid.geometry;
  if (!solid.at(a) || !solid.at(b)) return false;
  const int d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const int steps = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
  if (steps == 0) return true;
  const long long den = 2LL * steps;
  long long q[3], r[3];
  for (int k = 0; k < 3; ++k) {
    // s = 0: num = steps -> q = 0, r = steps (0 <= steps < den).
    q[k] = 0;
    r[k] = steps;
  }
  const std::size_t stride[3] = {1, std::size_t(g.dims[0]), std::size_t(g.dims[0]) * std::size_t(g.dims[1])};
  const uint8_t* cells = solid.cells.data();
  // Every sample lies in the box spanned by a and b, both inside the grid: no bounds checks.
  for (int s = 1; s < steps; ++s) {
    std::size_t idx = 0;
    for (int k = 0; k < 3; ++k) {
      r[k] += 2LL * d[k];
      if (r[k] >= den) {
        r[k] -= den;
        ++q[k];
      } else if (r[k] < 0) {
        r[k] += den;
        --q[k];
      }
      idx += std::size_t(a[k] + q[k]) * stride[k];
    }
    if (!cells[idx]) return false;
  }
  return true;
}

namespace {

long long max_search_d2(const SurfaceRadiiOptions& options) {
  return options.max_search_distance > 0.0
             ? (long long)std::floor(options.max_search_distance * options.max_search_distance)
             : -1;
}

// Eq. 4.2 for object voxel v (cell c) whose nearest SV, visibility ignored, is s at squared
// distance d2c (the feature transform's answer): that SV when it is visible, else the
// fallback's. Returns the SV (-1: none) and its squared distance in *d2.
int nearest_visible_at(const VoxelGrid& solid, const std::vector<Voxel>& svs, const Voxel& v, int s, long long d2c,
                       long long max_d2, long long* d2) {
  if (s < 0) return -1;
  if (max_d2 >= 0 && d2c > max_d2) return -1;  // even the nearest SV is beyond the limit
  if (straight_object_path(solid, v, svs[s])) {
    *d2 = d2c;
    return s;
  }
  return fallback_nearest_visible(solid, svs, v, max_d2, d2);
}

// The feature transform of `sites` in `ft` unless it already holds it.
void ensure_transform(const VoxelGrid& solid, const std::vector<Voxel>& sites, SvFeatureTransform& ft,
                      const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  if (ft.sites == sites && ft.sv.size() == g.size() && ft.dist2.size() == g.size()) return;
  ft.sites = sites;
  feature_transform(solid, sites, ft.dist2, ft.sv, progress);
}

}  // namespace

NearestSvField nearest_visible_sv_field(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        bool all_object_voxels, const SurfaceRadiiOptions& options,
                                        const Progress& progress) {
  SvFeatureTransform ft;
  return nearest_visible_sv_field(solid, sv_positions, all_object_voxels, options, progress, ft);
}

NearestSvField nearest_visible_sv_field(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        bool all_object_voxels, const SurfaceRadiiOptions& options,
                                        const Progress& progress, SvFeatureTransform& transform) {
  const GridGeometry& g = solid.geometry;
  if (solid.cells.size() != g.size())
    throw InvalidInputError("voxel grid cells do not match its dimensions");
  NearestSvField out;
  if (sv_positions.empty()) {
    out.sv.assign(g.size(), -1);
    out.dist2.assign(g.size(), -1);
    return out;
  }
  // Every answered cell replaces the transform's entry by Eq. 4.2 in place (grid-sized
  // allocations dominate the cost at 256^3): the transform is used up.
  ensure_transform(solid, sv_positions, transform, progress);
  out.dist2 = std::move(transform.dist2);
  out.sv = std::move(transform.sv);
  transform = SvFeatureTransform{};
  progress.update("radii", 0.4);

  const long long max_d2 = max_search_d2(options);
  // By z slices, each cell's voxel counted along (no index division per cell).
  tbb::parallel_for(tbb::blocked_range<int>(0, g.dims[2]), [&](const tbb::blocked_range<int>& r) {
    progress.check_cancel();
    std::size_t c = g.index(0, 0, r.begin());
    for (int z = r.begin(); z != r.end(); ++z)
      for (int y = 0; y < g.dims[1]; ++y)
        for (int x = 0; x < g.dims[0]; ++x, ++c) {
          const int s = out.sv[c];
          const long long d2c = out.dist2[c];
          out.sv[c] = -1;
          out.dist2[c] = -1;
          if (!solid.cells[c] || s < 0) continue;
          const Voxel v{x, y, z};
          if (!all_object_voxels && !is_surface_cell(solid, c, v)) continue;
          long long d2 = 0;
          const int f = nearest_visible_at(solid, sv_positions, v, s, d2c, max_d2, &d2);
          if (f >= 0) {
            out.sv[c] = f;
            out.dist2[c] = int32_t(d2);
          }
        }
  });
  progress.update("radii", 0.9);
  return out;
}

SurfaceAssignment assign_surface_voxels(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        const SurfaceRadiiOptions& options, const Progress& progress) {
  SvFeatureTransform ft;
  return assign_surface_voxels(solid, sv_positions, options, progress, ft);
}

SurfaceAssignment assign_surface_voxels(const VoxelGrid& solid, const std::vector<Voxel>& sv_positions,
                                        const SurfaceRadiiOptions& options, const Progress& progress,
                                        SvFeatureTransform& transform) {
  progress.update("radii", 0.0);
  const GridGeometry& g = solid.geometry;
  if (solid.cells.size() != g.size())
    throw InvalidInputError("voxel grid cells do not match its dimensions");
  SurfaceAssignment out;
  for_each_cell(g, [&](std::size_t c, const Voxel& v) {
    if (is_surface_cell(solid, c, v)) out.surface_voxels.push_back(v);
  });
  const std::size_t ns = out.surface_voxels.size();
  out.nearest_sv.assign(ns, -1);
  std::vector<long long> d2(ns, 0);
  if (options.assign_all_object_voxels) {
    NearestSvField field = nearest_visible_sv_field(solid, sv_positions, true, options, progress, transform);
    for (std::size_t i = 0; i < ns && !sv_positions.empty(); ++i) {
      const std::size_t c = g.index(out.surface_voxels[i]);
      out.nearest_sv[i] = field.sv[c];
      d2[i] = field.dist2[c];
    }
    out.voxel_sv = std::move(field.sv);
  } else if (!sv_positions.empty()) {
    // Surface voxels only: answered from the transform without changing it, so that a caller
    // asking again for the same SVs (stage 5 after the refinement's Radius(K)) reuses it.
    ensure_transform(solid, sv_positions, transform, progress);
    progress.update("radii", 0.4);
    const long long max_d2 = max_search_d2(options);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ns, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      progress.check_cancel();
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const Voxel& v = out.surface_voxels[i];
        const std::size_t c = g.index(v);
        out.nearest_sv[i] =
            nearest_visible_at(solid, sv_positions, v, transform.sv[c], transform.dist2[c], max_d2, &d2[i]);
      }
    });
    progress.update("radii", 0.9);
  }
  out.sv_radius.assign(sv_positions.size(), 0.0);
  out.sv_surface_count.assign(sv_positions.size(), 0);
  out.distance.assign(ns, std::numeric_limits<double>::infinity());
  std::vector<double> sum(sv_positions.size(), 0.0);
  for (std::size_t i = 0; i < ns; ++i) {
    const int s = out.nearest_sv[i];
    if (s < 0) continue;
    const double d = std::sqrt(double(d2[i]));
    out.distance[i] = d;
    sum[s] += d;  // serial, in linear order: the sums are bit-identical run to run
    out.sv_surface_count[s] += 1;
  }
  // Eq. 4.4: Radius(K_i) = mean distance over List(K_i).
  for (std::size_t s = 0; s < sv_positions.size(); ++s)
    if (out.sv_surface_count[s] > 0) out.sv_radius[s] = sum[s] / out.sv_surface_count[s];
  progress.update("radii", 1.0);
  return out;
}

}  // namespace skelform
