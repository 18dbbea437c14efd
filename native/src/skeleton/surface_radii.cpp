// Stage 5 (§4.3.2, Eq. 4.2-4.4): surface voxels -> nearest visible SV, and Radius(K).
//
// Nearest-SV search. Eq. 4.2 asks, for every surface voxel V, for the SV K minimising |VK|
// among the SVs joined to V by a straight all-object segment. Done naively that is
// |surface| x |SV| distance evaluations plus line tests. Instead:
//   1. An exact Euclidean feature transform (nearest SV of every grid cell, visibility
//      ignored) by three separable lower-envelope passes (Felzenszwalb & Huttenlocher 2012,
//      carrying the site index along), computed only on the rows, planes and columns that
//      hold SVs or object voxels: it grows with the object, not the grid. Deterministic.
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
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>

#include "skelform/core/errors.h"
#include "skelform/core/ordered_parallel.h"

namespace skelform {

namespace {

constexpr int32_t kInf = std::numeric_limits<int32_t>::max();
// Fallback bound: candidates tried per voxel whose feature-transform SV is hidden.
constexpr int kMaxFallbackTests = 96;

// Lower envelope of the parabolas f[i] + (x - q[i])^2, q increasing (Felzenszwalb &
// Huttenlocher): the parabolas v[0..k) of the envelope and their boundaries z[0..k]; returns k.
// Only a line's sites are given (the cells with a finite distance; all others are kInf and
// take no part), so a pass costs its sites and the cells it answers, not its length.
int lower_envelope(const int* q, const int32_t* f, int m, int* v, double* z) {
  int k = -1;
  for (int i = 0; i < m; ++i) {
    const double fi = double(f[i]) + double(q[i]) * q[i];
    for (;;) {
      if (k < 0) {
        k = 0;
        v[0] = i;
        z[0] = -std::numeric_limits<double>::infinity();
        z[1] = std::numeric_limits<double>::infinity();
        break;
      }
      const int p = v[k];
      const double s = (fi - (double(f[p]) + double(q[p]) * q[p])) / (2.0 * (q[i] - q[p]));
      if (s <= z[k]) {
        --k;
        continue;
      }
      ++k;
      v[k] = i;
      z[k] = s;
      z[k + 1] = std::numeric_limits<double>::infinity();
      break;
    }
  }
  return k + 1;
}

// Reads an envelope at increasing positions. Ties: at a boundary the earlier parabola (the
// lower coordinate) wins, deterministic per line.
struct EnvelopeReader {
  const int* q;
  const int32_t* f;
  const int32_t* feat;
  const int* v;
  const double* z;
  int j = 0;
  // Squared distance (clamped below kInf) and site at position x.
  void at(int x, int32_t* out_f, int32_t* out_feat) {
    while (z[j + 1] < x) ++j;
    const int p = v[j];
    const long long d = (long long)(x - q[p]) * (x - q[p]) + f[p];
    *out_f = d >= kInf ? kInf - 1 : int32_t(d);
    *out_feat = feat[p];
  }
};

// Nearest SV of every object cell (Euclidean, ignoring visibility), into ft's columns.
// The separable transform (passes along x, then y, then z) computed on what is not background
// of it: along x only the rows holding an SV; along y only the planes holding one, answering the
// occupied columns (x, y); along z only the occupied columns, between their lowest and highest
// object voxel, from the planes that hold SVs. Every other cell of the dense passes is kInf and
// takes no part in an envelope, so the answers are those of the dense passes. The passes along
// y and z run together per x (the slab of one x is small), so no grid-sized array is made: the
// cost follows the SVs and the object, not the grid.
void feature_transform(const VoxelGrid& solid, const std::vector<Voxel>& svs, SvFeatureTransform& ft,
                       const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const std::size_t sxy = std::size_t(nx) * ny;
  // Per column (x, y): the z range of its object voxels (empty: lo > hi); per x: the y range of
  // its occupied columns; over all: the x range of the occupied columns.
  std::vector<int> col_lo(sxy, nz), col_hi(sxy, -1);
  for_each_object_cell(solid, [&](std::size_t c, const Voxel& v) {
    const std::size_t col = c - std::size_t(v[2]) * sxy;
    col_lo[col] = std::min(col_lo[col], v[2]);
    col_hi[col] = v[2];
  });
  ft.column_start.assign(sxy, -1);
  ft.column_lo.assign(sxy, 0);
  ft.column_hi.assign(sxy, -1);
  std::vector<int> y_lo(nx, ny), y_hi(nx, -1);
  int x_lo = nx, x_hi = -1;
  std::size_t entries = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const std::size_t col = std::size_t(y) * nx + x;
      if (col_lo[col] > col_hi[col]) continue;
      ft.column_start[col] = int32_t(entries);
      ft.column_lo[col] = col_lo[col];
      ft.column_hi[col] = col_hi[col];
      entries += std::size_t(col_hi[col] - col_lo[col] + 1);
      y_lo[x] = std::min(y_lo[x], y);
      y_hi[x] = y;
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
    }
  ft.dist2.assign(entries, kInf);
  ft.sv.assign(entries, -1);
  // Sites by cell in linear order (z, then y, then x); two SVs in one cell: the lowest index.
  std::vector<std::pair<std::size_t, int>> sites;
  sites.reserve(svs.size());
  for (int s = 0; s < int(svs.size()); ++s) {
    const Voxel& p = svs[s];
    if (g.contains(p[0], p[1], p[2])) sites.emplace_back(g.index(p), s);
  }
  std::sort(sites.begin(), sites.end());
  sites.erase(std::unique(sites.begin(), sites.end(),
                          [](const std::pair<std::size_t, int>& a, const std::pair<std::size_t, int>& b) {
                            return a.first == b.first;
                          }),
              sites.end());
  if (x_lo > x_hi || sites.empty()) return;  // no object voxel, or no SV in the grid

  // Pass along x: per row (y, z) holding sites, its answers over [x_lo, x_hi] (what pass y reads).
  const int width = x_hi - x_lo + 1;
  std::vector<std::size_t> row_begin;  // into sites: the first site of each row, and the end
  for (std::size_t i = 0; i < sites.size(); ++i)
    if (i == 0 || sites[i].first / nx != sites[i - 1].first / nx) row_begin.push_back(i);
  row_begin.push_back(sites.size());
  const std::size_t rows = row_begin.size() - 1;
  std::vector<int32_t> row_f(rows * width), row_feat(rows * width);
  std::vector<int> row_y(rows), row_z(rows);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    progress.check_cancel();
    std::vector<int> q(nx), v(nx + 1);
    std::vector<int32_t> f(nx), fs(nx);
    std::vector<double> z(nx + 2);
    for (std::size_t row = r.begin(); row != r.end(); ++row) {
      const int m = int(row_begin[row + 1] - row_begin[row]);
      const std::size_t line = sites[row_begin[row]].first / nx;
      row_y[row] = int(line % ny);
      row_z[row] = int(line / ny);
      for (int i = 0; i < m; ++i) {
        const auto& st = sites[row_begin[row] + i];
        q[i] = int(st.first % nx);
        f[i] = 0;
        fs[i] = st.second;
      }
      lower_envelope(q.data(), f.data(), m, v.data(), z.data());
      EnvelopeReader e{q.data(), f.data(), fs.data(), v.data(), z.data()};
      for (int x = x_lo; x <= x_hi; ++x)
        e.at(x, &row_f[row * width + (x - x_lo)], &row_feat[row * width + (x - x_lo)]);
    }
  });

  // The planes holding sites: their first row, and their z.
  std::vector<std::size_t> plane_begin;
  for (std::size_t row = 0; row < rows; ++row)
    if (row == 0 || row_z[row] != row_z[row - 1]) plane_begin.push_back(row);
  plane_begin.push_back(rows);
  const int planes = int(plane_begin.size()) - 1;
  std::vector<int> plane_z(planes);
  for (int pl = 0; pl < planes; ++pl) plane_z[pl] = row_z[plane_begin[pl]];

  // Passes along y and z, per x: the lines (x, z) of the planes holding sites, answered at the
  // occupied columns of x (a slab: column by column, plane by plane), then those columns along z.
  tbb::parallel_for(tbb::blocked_range<int>(x_lo, x_hi + 1), [&](const tbb::blocked_range<int>& r) {
    // Most of this stage at 512^3: poll the token per chunk so a cancel returns within 1 s
    // (tests/cpp/test_cancel.cpp).
    progress.check_cancel();
    const int len = std::max(ny, planes);
    std::vector<int> q(len), v(len + 1);
    std::vector<int32_t> f(len), fs(len);
    std::vector<double> z(len + 2);
    std::vector<int32_t> slab_f, slab_feat;
    for (int x = r.begin(); x != r.end(); ++x) {
      if (y_lo[x] > y_hi[x]) continue;
      const int ylo = y_lo[x], yhi = y_hi[x];
      slab_f.resize(std::size_t(yhi - ylo + 1) * planes);
      slab_feat.resize(slab_f.size());
      for (int pl = 0; pl < planes; ++pl) {
        const std::size_t r0 = plane_begin[pl];
        const int m = int(plane_begin[pl + 1] - r0);
        for (int i = 0; i < m; ++i) {
          q[i] = row_y[r0 + i];
          f[i] = row_f[(r0 + i) * width + (x - x_lo)];
          fs[i] = row_feat[(r0 + i) * width + (x - x_lo)];
        }
        lower_envelope(q.data(), f.data(), m, v.data(), z.data());
        EnvelopeReader e{q.data(), f.data(), fs.data(), v.data(), z.data()};
        for (int y = ylo; y <= yhi; ++y) {
          const std::size_t col = std::size_t(y) * nx + x;
          if (col_lo[col] > col_hi[col]) continue;
          const std::size_t k = std::size_t(y - ylo) * planes + pl;
          e.at(y, &slab_f[k], &slab_feat[k]);
        }
      }
      for (int y = ylo; y <= yhi; ++y) {
        const std::size_t col = std::size_t(y) * nx + x;
        if (col_lo[col] > col_hi[col]) continue;
        const int32_t* cf = slab_f.data() + std::size_t(y - ylo) * planes;
        const int32_t* cfeat = slab_feat.data() + std::size_t(y - ylo) * planes;
        lower_envelope(plane_z.data(), cf, planes, v.data(), z.data());
        EnvelopeReader e{plane_z.data(), cf, cfeat, v.data(), z.data()};
        const std::size_t base = std::size_t(ft.column_start[col]) - std::size_t(col_lo[col]);
        for (int zz = col_lo[col]; zz <= col_hi[col]; ++zz) e.at(zz, &ft.dist2[base + zz], &ft.sv[base + zz]);
      }
    }
  });
}

inline long long dist2(const Voxel& a, const Voxel& b) {
  const long long dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// Fallback of step 3: SVs in increasing (d2, index) order, first visible one. The order is
// found a batch at a time (the batch nearest of those left, by nth_element, then sorted):
// usually the first batch holds the answer, so the cost is a pass over the SVs, not a heap of
// them. (d2, index) pairs are all distinct, so the order is the one full sorting gives.
int fallback_nearest_visible(const VoxelGrid& solid, const std::vector<Voxel>& svs, const Voxel& v,
                             long long max_d2, long long* out_d2) {
  using Cand = std::pair<long long, int>;
  constexpr std::size_t kBatch = 8;
  std::vector<Cand> cands;
  cands.reserve(svs.size());
  for (int s = 0; s < int(svs.size()); ++s) {
    const long long d = dist2(v, svs[s]);
    if (max_d2 >= 0 && d > max_d2) continue;
    cands.emplace_back(d, s);
  }
  std::size_t tried = 0;
  for (auto first = cands.begin(); first != cands.end() && tried < std::size_t(kMaxFallbackTests);) {
    const std::size_t batch = std::min({kBatch, std::size_t(kMaxFallbackTests) - tried, std::size_t(cands.end() - first)});
    const auto last = first + std::ptrdiff_t(batch);
    std::nth_element(first, last - 1, cands.end());
    std::sort(first, last);
    for (; first != last; ++first, ++tried)
      if (straight_object_path(solid, v, svs[first->second])) {
        *out_d2 = first->first;
        return first->second;
      }
  }
  return -1;
}

}  // namespace

bool straight_object_path(const VoxelGrid& solid, const Voxel& a, const Voxel& b) {
  // Eq. 4.2: the voxels of segment ab "derived by interpolation": one sample per unit step of
  // the dominant axis (a 26-connected digital line), each coordinate a + round-half-up(d s /
  // steps). Evaluated incrementally (quotient and remainder of 2 d s + steps over 2 steps), so
  // it is exact integer arithmetic without a division or an index product per step.
  const GridGeometry& g = solid.geometry;
  if (!solid.at(a) || !solid.at(b)) return false;
  const int d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const int steps = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
  if (steps == 0) return true;
  const long long den = 2LL * steps;
  // Per axis: the remainder (s = 0: num = steps -> q = 0, r = steps, 0 <= steps < den) and the
  // linear index carried along, one stride per unit change of the quotient. Along the dominant
  // axis (|d| = steps) the remainder returns to `steps` at every sample and the quotient moves by
  // one: that axis is a fixed stride, the two others are followed.
  const std::ptrdiff_t stride[3] = {1, std::ptrdiff_t(g.dims[0]), std::ptrdiff_t(g.dims[0]) * g.dims[1]};
  const int k0 = std::abs(d[0]) == steps ? 0 : std::abs(d[1]) == steps ? 1 : 2;
  const int k1 = k0 == 0 ? 1 : 0, k2 = k0 == 2 ? 1 : 2;
  const std::ptrdiff_t s0 = d[k0] > 0 ? stride[k0] : -stride[k0], s1 = stride[k1], s2 = stride[k2];
  const long long step1 = 2LL * d[k1], step2 = 2LL * d[k2];
  long long r1 = steps, r2 = steps;
  const uint8_t* cell = solid.cells.data() + g.index(a);
  // Every sample lies in the box spanned by a and b, both inside the grid: no bounds checks.
  // One sample further along a followed axis: its remainder, and a stride when the quotient moves.
  auto follow = [den, &cell](long long& r, long long step, std::ptrdiff_t stride) {
    r += step;
    if (r >= den) {
      r -= den;
      cell += stride;
    } else if (r < 0) {
      r += den;
      cell -= stride;
    }
  };
  for (int s = 1; s < steps; ++s) {
    cell += s0;
    follow(r1, step1, s1);
    follow(r2, step2, s2);
    if (!*cell) return false;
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
  const std::size_t columns = std::size_t(g.dims[0]) * g.dims[1];
  if (ft.sites == sites && ft.column_start.size() == columns && ft.column_lo.size() == columns &&
      ft.column_hi.size() == columns && ft.sv.size() == ft.dist2.size())
    return;
  ft.sites = sites;
  ft.surface_answered = false;  // answers for other SVs
  ft.surface_sv = {};
  ft.surface_d2 = {};
  feature_transform(solid, sites, ft, progress);
}

// An entry answer_entries() leaves alone: its voxel's answer is known already (set afterwards).
constexpr int32_t kAnswered = -2;

// Eq. 4.2 in place of the transform's entries: every object voxel asked (surface voxels, or all
// with all_object_voxels) gets its nearest visible SV and squared distance, every other object
// voxel (-1, -1), but for entries marked kAnswered, left as they are; the entries of background
// cells are left as they are too (nobody reads them). By z slices in linear order; each voxel
// is independent, so the result does not depend on the threads.
void answer_entries(const VoxelGrid& solid, const std::vector<Voxel>& svs, bool all_object_voxels,
                    const SurfaceRadiiOptions& options, const Progress& progress, SvFeatureTransform& ft) {
  const GridGeometry& g = solid.geometry;
  const long long max_d2 = max_search_d2(options);
  tbb::parallel_for(tbb::blocked_range<int>(0, g.dims[2]), [&](const tbb::blocked_range<int>& r) {
    progress.check_cancel();
    for_each_object_cell(solid, r.begin(), r.end(), [&](std::size_t c, const Voxel& v) {
      const std::size_t e = ft.entry(g, v);
      const int s = ft.sv[e];
      if (s == kAnswered) return;
      const long long d2c = ft.dist2[e];
      ft.sv[e] = -1;
      ft.dist2[e] = -1;
      if (s < 0 || !(all_object_voxels || is_surface_cell(solid, c, v))) return;
      long long d2 = 0;
      const int f = nearest_visible_at(solid, svs, v, s, d2c, max_d2, &d2);
      if (f >= 0) {
        ft.sv[e] = f;
        ft.dist2[e] = int32_t(d2);
      }
    });
  });
}

// Per grid cell: the entries of the object voxels, -1 elsewhere.
std::vector<int32_t> entries_to_grid(const VoxelGrid& solid, const SvFeatureTransform& ft,
                                     const std::vector<int32_t>& entries) {
  const GridGeometry& g = solid.geometry;
  std::vector<int32_t> out = grid_buffer<int32_t>(g.size(), -1);
  tbb::parallel_for(tbb::blocked_range<int>(0, g.dims[2]), [&](const tbb::blocked_range<int>& r) {
    for_each_object_cell(solid, r.begin(), r.end(),
                         [&](std::size_t c, const Voxel& v) { out[c] = entries[ft.entry(g, v)]; });
  });
  return out;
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
  ensure_transform(solid, sv_positions, transform, progress);
  progress.update("radii", 0.4);
  answer_entries(solid, sv_positions, all_object_voxels, options, progress, transform);
  out.sv = entries_to_grid(solid, transform, transform.sv);
  out.dist2 = entries_to_grid(solid, transform, transform.dist2);
  transform = SvFeatureTransform{};  // its entries now hold the answers: used up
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
  if (!transform.surface_known) {
    transform.surface_voxels =
        gather_in_order<Voxel>(std::size_t(g.dims[2]), 1, [&](std::size_t z0, std::size_t z1, std::vector<Voxel>& found) {
          for_each_object_cell(solid, int(z0), int(z1), [&](std::size_t c, const Voxel& v) {
            if (is_surface_cell(solid, c, v)) found.push_back(v);
          });
        });
    transform.surface_known = true;
  }
  out.surface_voxels = transform.surface_voxels;
  const std::size_t ns = out.surface_voxels.size();
  out.nearest_sv.assign(ns, -1);
  std::vector<long long> d2(ns, 0);
  if (sv_positions.empty()) {
    if (options.assign_all_object_voxels) out.voxel_sv.assign(g.size(), -1);
  } else if (options.assign_all_object_voxels) {
    // Every object voxel: answered in the transform's entries (which are used up), then spread
    // over the grid; the surface voxels read theirs.
    ensure_transform(solid, sv_positions, transform, progress);
    progress.update("radii", 0.4);
    // The surface voxels' answers, when a surface-only call for these SVs and this limit left
    // them: their entries are skipped, then given those answers (the same the sweep would give).
    const bool known = transform.surface_answered && transform.surface_max_d2 == max_search_d2(options) &&
                       transform.surface_sv.size() == ns;
    if (known)
      for (std::size_t i = 0; i < ns; ++i) transform.sv[transform.entry(g, out.surface_voxels[i])] = kAnswered;
    answer_entries(solid, sv_positions, true, options, progress, transform);
    for (std::size_t i = 0; i < ns; ++i) {
      const std::size_t e = transform.entry(g, out.surface_voxels[i]);
      if (known) {
        const bool found = transform.surface_sv[i] >= 0;
        transform.sv[e] = transform.surface_sv[i];
        transform.dist2[e] = found ? int32_t(transform.surface_d2[i]) : -1;
      }
      out.nearest_sv[i] = transform.sv[e];
      d2[i] = transform.dist2[e];
    }
    out.voxel_sv = entries_to_grid(solid, transform, transform.sv);
    transform = SvFeatureTransform{};
    progress.update("radii", 0.9);
  } else {
    // Surface voxels only: answered from the transform without changing it, so that a caller
    // asking again for the same SVs (stage 5 after the refinement's Radius(K)) reuses it.
    ensure_transform(solid, sv_positions, transform, progress);
    progress.update("radii", 0.4);
    const long long max_d2 = max_search_d2(options);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ns, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
      progress.check_cancel();
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const Voxel& v = out.surface_voxels[i];
        const std::size_t e = transform.entry(g, v);
        out.nearest_sv[i] =
            nearest_visible_at(solid, sv_positions, v, transform.sv[e], transform.dist2[e], max_d2, &d2[i]);
      }
    });
    transform.surface_sv.assign(out.nearest_sv.begin(), out.nearest_sv.end());
    transform.surface_d2 = d2;
    transform.surface_max_d2 = max_d2;
    transform.surface_answered = true;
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
