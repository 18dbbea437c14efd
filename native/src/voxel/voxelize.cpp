// Stage 1 (§4.2): triangle mesh -> solid occupancy grid.
//
// Method (chosen for robustness first, then speed; docs/algorithms.md, "Voxelization"):
//
// 1. Vertices are welded by exact position, then the mesh is classified. It is *watertight*
//    when every undirected edge of a non-degenerate triangle is used by exactly two triangles
//    in opposite directions (closed and consistently oriented, per component; components may
//    overlap or nest).
//
// 2. Watertight meshes take the exact path: one ray per (i, j) column along +z through the voxel
//    centres; each triangle the ray pierces adds its signed crossing, and a voxel is solid when
//    the winding number at its centre is non-zero (so overlapping closed components give their
//    union, inverted components still count, nested inverted shells leave cavities). The
//    point-in-projected-triangle test runs in exact integer arithmetic on vertices snapped to
//    2^-20 voxel, every shared edge is evaluated in one canonical direction and exact ties are
//    broken by a fixed symbolic perturbation of the ray, so a ray through an edge or a vertex
//    is counted by exactly one of the triangles around it: no leaks, no streaks. Measured
//    (notes): ~30x faster than OpenVDB meshToVolume with interior fill, identical up to
//    boundary voxels. A closed but flat (zero-volume) mesh gives no interior voxels and falls
//    back to path 3.
//
// 3. Everything else (open, non-manifold, inconsistently oriented, multi-component soups):
//    a) shell S = voxels whose centre lies within 0.87 voxel (half the voxel diagonal) of the
//       surface, from OpenVDB's unsigned distance field (tools::meshToUnsignedDistanceField);
//    b) morphological closing of the outside: D = S dilated by k voxels (Euclidean, exact
//       squared distance transform); O = voxels not in D reached from the grid boundary by a
//       6-connected flood fill; O' = O dilated back by k. Holes and cracks narrower than ~2k
//       cannot be crossed by O, so they seal; solid = not O' (always contains S);
//    c) crevice release: the closing also fills narrow *outside* gaps (between legs, fingers).
//       A 6-component of (solid \ S) that lies entirely inside D (no voxel deeper than k from
//       the surface), touches O' and is open to it along many directions (ray test below) is
//       such a gap, not an interior, and goes back to outside. Interiors of real volumes
//       contain voxels deeper than k, and thin tubes (spouts, sleeves) are enclosed, so they
//       stay filled.
//    d) holes too big to seal (a box with a whole face missing): ray enclosure vote, below;
//    e) enclosed voids are filled.
//    k = max(2, ceil(0.04 * resolution)): at the default 80 it seals holes up to ~8 voxels.
//
// A valid mesh never gives an empty grid: the shell of a single triangle is solid.
// Everything is deterministic (sorted orders, order-independent minima in OpenVDB, per-line
// parallel loops that write disjoint data).
#include "skelform/voxel/voxelize.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/util/NullInterrupter.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/core/ordered_parallel.h"

namespace skelform {
namespace {

constexpr int kMinResolution = 16, kMaxResolution = 512, kMaxBorder = 64;
constexpr double kShellRadius = 0.87;  // voxels; just above sqrt(3)/2 so a surface through a voxel marks it

void check_options(const VoxelizeOptions& o) {
  if (o.resolution < kMinResolution || o.resolution > kMaxResolution)
    throw InvalidInputError("voxel resolution " + std::to_string(o.resolution) + " is outside the allowed range " +
                            std::to_string(kMinResolution) + ".." + std::to_string(kMaxResolution) +
                            " (cells along the longest side of the mesh bounds; 80 is the default)");
  if (o.border < 0 || o.border > kMaxBorder)
    throw InvalidInputError("voxel border " + std::to_string(o.border) + " is outside the allowed range 0.." +
                            std::to_string(kMaxBorder));
}

GridGeometry geometry_unchecked(const MeshView& mesh, const VoxelizeOptions& o) {
  const Bounds b = mesh_bounds(mesh);
  double extent[3], longest = 0;
  for (int a = 0; a < 3; ++a) {
    extent[a] = b.max[a] - b.min[a];
    longest = std::max(longest, extent[a]);
  }
  if (!(longest > 0)) throw InvalidInputError("the mesh has zero extent: all its vertices coincide");
  GridGeometry g;
  g.voxel_size = longest / o.resolution;
  for (int a = 0; a < 3; ++a) {
    // Cells needed on this axis; exactly `resolution` on the longest one.
    int n = int(std::ceil(extent[a] / g.voxel_size - 1e-9));
    n = std::clamp(n, 1, o.resolution);
    g.dims[a] = n + 2 * o.border;
    // Centre the mesh in the grid: voxel (0,0,0)'s centre.
    const double centre = 0.5 * (b.min[a] + b.max[a]);
    g.origin[a] = centre - g.voxel_size * 0.5 * (g.dims[a] - 1);
  }
  return g;
}

// ---- mesh preparation ------------------------------------------------------------------------

struct Prepared {
  std::vector<int32_t> weld;        // vertex -> representative vertex (smallest index at that position)
  std::vector<std::array<int32_t, 3>> tris;  // welded triangles without repeated indices
  bool watertight = false;
};

Prepared prepare(const MeshView& mesh, const Progress& progress) {
  Prepared p;
  const std::size_t nv = mesh.num_vertices;
  std::vector<int32_t> order(nv);
  std::iota(order.begin(), order.end(), 0);
  const double* v = mesh.vertices;
  std::sort(order.begin(), order.end(), [v](int32_t a, int32_t b) {
    for (int c = 0; c < 3; ++c)
      if (v[3 * a + c] != v[3 * b + c]) return v[3 * a + c] < v[3 * b + c];
    return a < b;
  });
  p.weld.resize(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    const int32_t a = order[i];
    if (i > 0) {
      const int32_t r = order[i - 1];
      if (v[3 * a] == v[3 * r] && v[3 * a + 1] == v[3 * r + 1] && v[3 * a + 2] == v[3 * r + 2]) {
        p.weld[a] = p.weld[r];
        continue;
      }
    }
    p.weld[a] = a;
  }
  progress.check_cancel();
  p.tris.reserve(mesh.num_triangles);
  for (std::size_t t = 0; t < mesh.num_triangles; ++t) {
    const int32_t* tri = mesh.triangles + 3 * t;
    const std::array<int32_t, 3> w{p.weld[tri[0]], p.weld[tri[1]], p.weld[tri[2]]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
    p.tris.push_back(w);
  }
  // Edge test: each undirected edge exactly twice, once in each direction.
  std::vector<uint64_t> edges;  // (min << 32 | max) * 2 + (direction min->max ? 0 : 1), sorted
  edges.reserve(p.tris.size() * 3);
  for (const auto& t : p.tris)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = uint32_t(t[e]), b = uint32_t(t[(e + 1) % 3]);
      const uint64_t key = (uint64_t(std::min(a, b)) << 32 | std::max(a, b)) << 1 | (a < b ? 0u : 1u);
      edges.push_back(key);
    }
  std::sort(edges.begin(), edges.end());
  bool closed = !edges.empty();
  for (std::size_t i = 0; closed && i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && (edges[j] >> 1) == (edges[i] >> 1)) ++j;
    if (j - i != 2 || (edges[i] & 1) != 0 || (edges[i + 1] & 1) != 1) closed = false;
    i = j;
  }
  p.watertight = closed;
  return p;
}

// ---- exact winding-number path -----------------------------------------------------------------

struct Crossing {
  int64_t column;
  double z;
  int sign;
  bool operator<(const Crossing& o) const {
    return column != o.column ? column < o.column : z != o.z ? z < o.z : sign < o.sign;
  }
};

// Fills `solid` (must be zeroed) from signed z-ray crossings; returns the number of solid voxels.
std::size_t winding_fill(const MeshView& mesh, const Prepared& p, VoxelGrid& solid, const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  constexpr int kShift = 20;
  const double scale = double(int64_t(1) << kShift);
  // Index-space coordinates (voxel centres at integers), xy snapped to fixed point.
  auto index_coord = [&](int32_t vi, int a) { return (mesh.vertices[3 * vi + a] - g.origin[a]) / g.voxel_size; };
  // The triangles are independent: ranges of them run in parallel and their crossings are
  // joined in triangle order; sorted, the list is the same whatever the order (a crossing is
  // its column, depth and sign alone, so equal ones are interchangeable).
  auto triangle_crossings = [&](const std::array<int32_t, 3>& t, std::vector<Crossing>& crossings) {
    int64_t X[3], Y[3];
    double Z[3];
    for (int c = 0; c < 3; ++c) {
      X[c] = int64_t(std::llround(index_coord(t[c], 0) * scale));
      Y[c] = int64_t(std::llround(index_coord(t[c], 1) * scale));
      Z[c] = index_coord(t[c], 2);
    }
    const __int128 area2 = __int128(X[1] - X[0]) * (Y[2] - Y[0]) - __int128(Y[1] - Y[0]) * (X[2] - X[0]);
    if (area2 == 0) return;  // vertical in projection: a perturbed ray never hits it
    const int orient = area2 > 0 ? 1 : -1;
    const int64_t minx = std::min({X[0], X[1], X[2]}), maxx = std::max({X[0], X[1], X[2]});
    const int64_t miny = std::min({Y[0], Y[1], Y[2]}), maxy = std::max({Y[0], Y[1], Y[2]});
    // Columns whose centre (i << kShift) lies in [minx, maxx].
    auto ceil_div = [](int64_t a) { return a >= 0 ? (a + (int64_t(1) << kShift) - 1) >> kShift : -((-a) >> kShift); };
    auto floor_div = [](int64_t a) { return a >= 0 ? a >> kShift : -(((-a) + (int64_t(1) << kShift) - 1) >> kShift); };
    const int i0 = int(std::max<int64_t>(0, ceil_div(minx))), i1 = int(std::min<int64_t>(nx - 1, floor_div(maxx)));
    const int j0 = int(std::max<int64_t>(0, ceil_div(miny))), j1 = int(std::min<int64_t>(ny - 1, floor_div(maxy)));
    if (i0 > i1 || j0 > j1) return;
    // Edge e goes from vertex e to vertex e+1. Evaluate it from its lower vertex id (canonical),
    // so the two triangles sharing it see bit-identical values.
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const int64_t PX = int64_t(i) << kShift, PY = int64_t(j) << kShift;
        bool inside = true;
        __int128 e_val[3];
        for (int e = 0; e < 3 && inside; ++e) {
          int a = e, b = (e + 1) % 3;
          bool flipped = false;
          if (t[a] > t[b]) {
            std::swap(a, b);
            flipped = true;
          }
          const int64_t dx = X[b] - X[a], dy = Y[b] - Y[a];
          __int128 val = __int128(dx) * (PY - Y[a]) - __int128(dy) * (PX - X[a]);
          int sgn;
          if (val != 0) sgn = val > 0 ? 1 : -1;
          else sgn = (dy < 0 || (dy == 0 && dx > 0)) ? 1 : -1;  // ray moved by (+eps, +eps^2)
          if (flipped) {
            sgn = -sgn;
            val = -val;
          }
          if (sgn != orient) inside = false;
          e_val[e] = val;
        }
        if (!inside) continue;
        // Barycentric weights: the edge opposite vertex c is edge (c+1).
        const double w0 = double(e_val[1]) / double(area2), w1 = double(e_val[2]) / double(area2);
        const double w2 = 1.0 - w0 - w1;
        const double z = w0 * Z[0] + w1 * Z[1] + w2 * Z[2];
        // Entering the solid through a downward-facing surface (orient < 0 for outward normals).
        crossings.push_back({int64_t(j) * nx + i, z, -orient});
      }
  };
  std::vector<Crossing> crossings = gather_in_order<Crossing>(
      p.tris.size(), 4096, [&](std::size_t b, std::size_t e, std::vector<Crossing>& out) {
        progress.check_cancel();
        for (std::size_t t = b; t != e; ++t) triangle_crossings(p.tris[t], out);
      });
  progress.update("voxelize", 0.6);
  tbb::parallel_sort(crossings.begin(), crossings.end());
  // Rows of columns fill in parallel (each writes its own cells); a row's crossings are found
  // by its first column.
  auto row_begin = [&](int j) {
    return std::size_t(std::lower_bound(crossings.begin(), crossings.end(), int64_t(j) * nx,
                                        [](const Crossing& c, int64_t column) { return c.column < column; }) -
                       crossings.begin());
  };
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, ny), std::size_t(0),
      [&](const tbb::blocked_range<int>& rows, std::size_t count) {
        const std::size_t end = row_begin(rows.end());
        for (std::size_t s = row_begin(rows.begin()); s < end;) {
          std::size_t e = s;
          while (e < end && crossings[e].column == crossings[s].column) ++e;
          const int i = int(crossings[s].column % nx), j = int(crossings[s].column / nx);
          int winding = 0;
          std::size_t c = s;
          for (int k = 0; k < nz; ++k) {
            while (c < e && crossings[c].z < double(k)) winding += crossings[c++].sign;
            if (winding != 0) {
              solid.cells[g.index(i, j, k)] = 1;
              ++count;
            }
          }
          s = e;
        }
        return count;
      },
      std::plus<std::size_t>());
}

// ---- open-mesh path ----------------------------------------------------------------------------

struct VdbInterrupter : openvdb::util::NullInterrupter {
  explicit VdbInterrupter(const Progress& p) : progress(p) {}
  bool wasInterrupted(int = -1) override { return progress.is_cancelled(); }
  const Progress& progress;
};

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

// Exact squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012), in place on
// f (0 at seeds, +inf elsewhere), separable over the three axes; lines run in parallel.
void squared_edt(std::vector<float>& f, const std::array<int, 3>& d, const Progress& progress) {
  const std::ptrdiff_t stride[3] = {1, d[0], std::ptrdiff_t(d[0]) * d[1]};
  for (int axis = 0; axis < 3; ++axis) {
    progress.check_cancel();
    const int n = d[axis];
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    const std::ptrdiff_t lines = std::ptrdiff_t(d[o1]) * d[o2];
    tbb::parallel_for(
        tbb::blocked_range<std::ptrdiff_t>(0, lines, 256), [&](const tbb::blocked_range<std::ptrdiff_t>& r) {
          std::vector<float> line(n), out(n), zb(n + 1);
          std::vector<int> vb(n);
          for (std::ptrdiff_t l = r.begin(); l < r.end(); ++l) {
            if (progress.is_cancelled()) return;
            const std::ptrdiff_t a = l % d[o1], b = l / d[o1];
            const std::ptrdiff_t base = a * stride[o1] + b * stride[o2];
            for (int q = 0; q < n; ++q) line[q] = f[base + q * stride[axis]];
            int k = -1;
            const float inf = std::numeric_limits<float>::infinity();
            for (int q = 0; q < n; ++q) {
              if (line[q] == inf) continue;
              while (k >= 0) {
                const int vk = vb[k];
                const float s = ((line[q] + float(q) * q) - (line[vk] + float(vk) * vk)) / (2.0f * float(q - vk));
                if (s <= zb[k])
                  --k;
                else
                  break;
              }
              ++k;
              vb[k] = q;
              zb[k] = k == 0 ? -inf
                             : ((line[q] + float(q) * q) - (line[vb[k - 1]] + float(vb[k - 1]) * vb[k - 1])) /
                                   (2.0f * float(q - vb[k - 1]));
              zb[k + 1] = inf;
            }
            if (k < 0) continue;  // no finite value on this line: stays +inf
            int j = 0;
            for (int q = 0; q < n; ++q) {
              while (zb[j + 1] < float(q)) ++j;
              const float dq = float(q - vb[j]);
              out[q] = dq * dq + line[vb[j]];
            }
            for (int q = 0; q < n; ++q) f[base + q * stride[axis]] = out[q];
          }
        });
  }
  progress.check_cancel();
}

// 6-connected flood fill over cells where allowed(idx) holds, seeded from `seeds`; sets `bit`.
template <typename Allowed>
void flood(std::vector<uint8_t>& flags, const std::array<int, 3>& d, std::vector<uint32_t>& stack, uint8_t bit,
           const Allowed& allowed, const Progress& progress) {
  const std::ptrdiff_t sx = 1, sy = d[0], sz = std::ptrdiff_t(d[0]) * d[1];
  std::size_t n = 0;
  while (!stack.empty()) {
    if ((++n & 0xffff) == 0) progress.check_cancel();
    const uint32_t idx = stack.back();
    stack.pop_back();
    const int i = int(idx % d[0]), j = int(idx / d[0] % d[1]), k = int(idx / sz);
    const std::ptrdiff_t nb[6] = {i > 0 ? -sx : 0, i + 1 < d[0] ? sx : 0, j > 0 ? -sy : 0,
                                  j + 1 < d[1] ? sy : 0, k > 0 ? -sz : 0, k + 1 < d[2] ? sz : 0};
    for (std::ptrdiff_t o : nb) {
      if (o == 0) continue;
      const uint32_t q = uint32_t(idx + o);
      if (!(flags[q] & bit) && allowed(q)) {
        flags[q] |= bit;
        stack.push_back(q);
      }
    }
  }
}

int closing_radius(int resolution) { return std::max(2, int(std::ceil(0.04 * resolution))); }

// The open path works on a grid padded by the closing radius + 2 (its boundary is always
// farther than k from the shell), one byte of flags per cell.
constexpr uint8_t kShell = 1, kNearShell = 2, kOutside = 4, kOutsideClosed = 8, kSeen = 16;

struct WorkGrid {
  int pad = 0;
  std::array<int, 3> dims{0, 0, 0};
  std::size_t size = 0;
  std::vector<uint8_t> flags;

  WorkGrid(const GridGeometry& g, int padding)
      : pad(padding), dims{g.dims[0] + 2 * padding, g.dims[1] + 2 * padding, g.dims[2] + 2 * padding},
        size(std::size_t(dims[0]) * dims[1] * dims[2]), flags(size, 0) {}
  std::size_t index(int i, int j, int kk) const {
    return std::size_t(i) + std::size_t(dims[0]) * (j + std::size_t(dims[1]) * kk);
  }
};

// a) The shell S from OpenVDB's unsigned distance field, in working-grid index space: kShell.
void mark_shell(const MeshView& mesh, const Prepared& p, const GridGeometry& g, WorkGrid& w, const Progress& progress) {
  const int pad = w.pad;
  init_openvdb();
  std::vector<openvdb::Vec3s> points(mesh.num_vertices);
  for (std::size_t v = 0; v < mesh.num_vertices; ++v)
    for (int a = 0; a < 3; ++a)
      points[v][a] = float((mesh.vertices[3 * v + a] - g.origin[a]) / g.voxel_size + pad);
  std::vector<openvdb::Vec3I> tris;
  tris.reserve(p.tris.size());
  for (const auto& t : p.tris) {
    const openvdb::Vec3d a = points[t[0]], b = points[t[1]], c = points[t[2]];
    if ((b - a).cross(c - a).lengthSqr() <= 0.0) continue;  // zero-area: its neighbours cover it
    tris.emplace_back(uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2]));
  }
  if (tris.empty()) {  // every surviving triangle is degenerate in float: keep the longest one's vertices
    for (const auto& t : p.tris) tris.emplace_back(uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2]));
  }
  std::vector<openvdb::Vec4I> quads;
  const auto xform = openvdb::math::Transform::createLinearTransform(1.0);
  VdbInterrupter interrupter(progress);
  openvdb::FloatGrid::Ptr udf =
      openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(interrupter, *xform, points, tris, quads, 2.0f);
  progress.update("voxelize", 0.3);

  auto mark = [&](const openvdb::Coord& c, float value) {
    if (value > float(kShellRadius)) return;
    if (c.x() < 0 || c.y() < 0 || c.z() < 0 || c.x() >= w.dims[0] || c.y() >= w.dims[1] || c.z() >= w.dims[2]) return;
    w.flags[w.index(c.x(), c.y(), c.z())] |= kShell;
  };
  for (auto it = udf->cbeginValueOn(); it; ++it) {
    if (it.isVoxelValue()) {
      mark(it.getCoord(), *it);
    } else {
      const openvdb::CoordBBox box = it.getBoundingBox();
      for (auto c = box.begin(); c; ++c) mark(*c, *it);
    }
  }
  udf.reset();
  progress.check_cancel();
}

// b) Morphological closing of the outside with radius k: kNearShell (D), kOutside (O),
// kOutsideClosed (O').
void close_outside(WorkGrid& w, int k, const Progress& progress) {
  const float inf = std::numeric_limits<float>::infinity();
  const float k2 = float(k) * float(k);
  std::vector<float> dist(w.size);
  for (std::size_t i = 0; i < w.size; ++i) dist[i] = (w.flags[i] & kShell) ? 0.0f : inf;
  squared_edt(dist, w.dims, progress);
  for (std::size_t i = 0; i < w.size; ++i)
    if (dist[i] <= k2) w.flags[i] |= kNearShell;
  progress.update("voxelize", 0.5);

  std::vector<uint32_t> stack;
  for (int kk = 0; kk < w.dims[2]; ++kk)
    for (int j = 0; j < w.dims[1]; ++j)
      for (int i = 0; i < w.dims[0]; ++i) {
        if (i != 0 && j != 0 && kk != 0 && i != w.dims[0] - 1 && j != w.dims[1] - 1 && kk != w.dims[2] - 1) continue;
        const std::size_t q = w.index(i, j, kk);
        if (!(w.flags[q] & (kNearShell | kOutside))) {
          w.flags[q] |= kOutside;
          stack.push_back(uint32_t(q));
        }
      }
  flood(w.flags, w.dims, stack, kOutside, [&](uint32_t q) { return !(w.flags[q] & kNearShell); }, progress);
  progress.update("voxelize", 0.65);

  for (std::size_t i = 0; i < w.size; ++i) dist[i] = (w.flags[i] & kOutside) ? 0.0f : inf;
  squared_edt(dist, w.dims, progress);
  for (std::size_t i = 0; i < w.size; ++i)
    if (dist[i] <= k2) w.flags[i] |= kOutsideClosed;
  dist.clear();
  dist.shrink_to_fit();
  progress.update("voxelize", 0.8);
}

// c) Crevice release: components of (solid \ shell) inside the near-shell band touching O'
// that see O' along many directions go back to the outside.
void release_crevices(WorkGrid& w, const Progress& progress) {
  std::vector<uint32_t> stack;
  const std::ptrdiff_t sy = w.dims[0], sz = std::ptrdiff_t(w.dims[0]) * w.dims[1];
  std::vector<uint32_t> comp;
  auto is_gap_cell = [&](uint32_t q) { return !(w.flags[q] & (kShell | kOutsideClosed)); };
  for (std::size_t s = 0; s < w.size; ++s) {
    if (!is_gap_cell(uint32_t(s)) || (w.flags[s] & kSeen)) continue;
    comp.clear();
    stack.clear();
    w.flags[s] |= kSeen;
    stack.push_back(uint32_t(s));
    bool deep = false, touches_outside = false;
    std::size_t n = 0;
    while (!stack.empty()) {
      if ((++n & 0xffff) == 0) progress.check_cancel();
      const uint32_t idx = stack.back();
      stack.pop_back();
      if (!(w.flags[idx] & kNearShell) && !deep) {
        deep = true;  // kept whatever else: stop recording its voxels (interiors can be huge)
        comp.clear();
        comp.shrink_to_fit();
      }
      if (!deep) comp.push_back(idx);
      // Gap cells never lie on the working-grid boundary (it is outside), so no bounds checks.
      for (std::ptrdiff_t o : {std::ptrdiff_t(-1), std::ptrdiff_t(1), -sy, sy, -sz, sz}) {
        const uint32_t q = uint32_t(idx + o);
        if (w.flags[q] & kOutsideClosed) touches_outside = true;
        if (is_gap_cell(q) && !(w.flags[q] & kSeen)) {
          w.flags[q] |= kSeen;
          stack.push_back(q);
        }
      }
    }
    if (deep || !touches_outside) continue;
    // A thin component touching the outside is either an outside gap the closing bridged (between
    // legs, arm and torso) or the inside of a thin open tube (a spout, a sleeve). Tell them apart
    // by how enclosed it is: from its voxels, march the 26 lattice directions; a ray that reaches
    // O' before the shell escapes. Gaps see out along many directions (a slot between two walls:
    // the 8 in-plane ones, 31 %), tube interiors only along the axis (< 15 %).
    std::sort(comp.begin(), comp.end());
    const std::size_t step = std::max<std::size_t>(1, comp.size() / 512);
    std::size_t rays = 0, escaped = 0;
    for (std::size_t c = 0; c < comp.size(); c += step)
      for (const Voxel& dv : neighbour_offsets_26()) {
        const std::ptrdiff_t o = dv[0] + dv[1] * sy + dv[2] * sz;
        std::ptrdiff_t q = std::ptrdiff_t(comp[c]);
        ++rays;
        for (;;) {
          q += o;  // the working-grid boundary is O', so every ray stops inside the grid
          if (w.flags[q] & kShell) break;
          if (w.flags[q] & kOutsideClosed) {
            ++escaped;
            break;
          }
        }
      }
    if (double(escaped) >= 0.25 * double(rays))
      for (uint32_t q : comp) w.flags[q] |= kOutsideClosed;
  }
}

// d) Axis-ray enclosure vote, for holes too big for the closing (a box with a whole face
// missing, a cup): a non-shell voxel whose rays along +-x, +-y, +-z hit the shell in at least 5
// of the 6 directions is inside (Nooruddin & Turk 2003, the dissertation's [41], vote over ray
// directions). Outside concavities (between legs, under arms) are open in two or more
// directions and stay outside.
void vote_enclosed(WorkGrid& w, const Progress& progress) {
  const std::ptrdiff_t sy = w.dims[0], sz = std::ptrdiff_t(w.dims[0]) * w.dims[1];
  std::vector<uint8_t> blocked(w.size, 0);
  for (int axis = 0; axis < 3; ++axis) {
    progress.check_cancel();
    const int n = w.dims[axis];
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    const std::ptrdiff_t stride[3] = {1, sy, sz};
    for (int b = 0; b < w.dims[o2]; ++b)
      for (int a = 0; a < w.dims[o1]; ++a) {
        const std::ptrdiff_t base = a * stride[o1] + b * stride[o2];
        bool seen = false;
        for (int q = 0; q < n; ++q) {
          const std::ptrdiff_t idx = base + q * stride[axis];
          if (w.flags[idx] & kShell) seen = true;
          else blocked[idx] += seen;
        }
        seen = false;
        for (int q = n - 1; q >= 0; --q) {
          const std::ptrdiff_t idx = base + q * stride[axis];
          if (w.flags[idx] & kShell) seen = true;
          else blocked[idx] += seen;
        }
      }
  }
  for (std::size_t i = 0; i < w.size; ++i)
    if (blocked[i] >= 5) w.flags[i] &= uint8_t(~kOutsideClosed);
  blocked.clear();
  blocked.shrink_to_fit();
}

// e) Fill cavities: the solid is everything the outside (6-connected, from the working-grid
// boundary) cannot reach. An open surface soup has no meaningful inner voids, and voids would
// turn into surfaces and loops in the curve skeleton. Writes `solid`, returns its voxel count.
std::size_t fill_solid(WorkGrid& w, VoxelGrid& solid, const Progress& progress) {
  const GridGeometry& g = solid.geometry;
  const int pad = w.pad;
  for (std::size_t i = 0; i < w.size; ++i) w.flags[i] &= uint8_t(~kSeen);
  std::vector<uint32_t> stack{0};  // the working grid's corner is always outside
  w.flags[0] |= kSeen;
  flood(w.flags, w.dims, stack, kSeen, [&](uint32_t q) { return (w.flags[q] & kOutsideClosed) != 0; }, progress);
  std::size_t count = 0;
  for (int kk = 0; kk < g.dims[2]; ++kk)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i)
        if (!(w.flags[w.index(i + pad, j + pad, kk + pad)] & kSeen)) {
          solid.cells[g.index(i, j, kk)] = 1;
          ++count;
        }
  return count;
}

// Open path; writes `solid` (zeroed) and returns the solid voxel count.
std::size_t shell_and_close(const MeshView& mesh, const Prepared& p, VoxelGrid& solid, int resolution,
                            const Progress& progress) {
  const int k = closing_radius(resolution);
  WorkGrid w(solid.geometry, k + 2);
  mark_shell(mesh, p, solid.geometry, w, progress);
  close_outside(w, k, progress);
  release_crevices(w, progress);
  progress.update("voxelize", 0.85);
  vote_enclosed(w, progress);
  return fill_solid(w, solid, progress);
}


std::size_t estimate_bytes(const GridGeometry& g, const MeshView& mesh, bool watertight, int resolution) {
  const double n = double(g.size());
  const double mesh_bytes = 40.0 * double(mesh.num_vertices) + 48.0 * double(mesh.num_triangles);
  if (watertight) {
    // result grid + crossings (~4 per column) + welding/edge lists
    return std::size_t(n + 24.0 * 4.0 * double(g.dims[0]) * g.dims[1] + mesh_bytes);
  }
  const int pad = closing_radius(resolution) + 2;
  const double wn = double(g.dims[0] + 2 * pad) * (g.dims[1] + 2 * pad) * (g.dims[2] + 2 * pad);
  // result + flags + float distances (+ the vote bytes, after them) + flood stack (worst case a quarter of the cells) +
  // the OpenVDB narrow band (~5 voxels thick over the surface, ~16 bytes per voxel with tree overhead).
  const double area =
      2.0 * (double(g.dims[0]) * g.dims[1] + double(g.dims[1]) * g.dims[2] + double(g.dims[0]) * g.dims[2]);
  return std::size_t(n + wn * (1.0 + 4.0 + 1.0) + 16.0 * 5.0 * 4.0 * area + mesh_bytes + 16.0 * mesh.num_vertices);
}

}  // namespace

GridGeometry voxel_grid_geometry(const MeshView& mesh, const VoxelizeOptions& options) {
  check_options(options);
  validate_mesh(mesh);
  return geometry_unchecked(mesh, options);
}

VoxelizeResult voxelize_mesh(const MeshView& mesh, const VoxelizeOptions& options, const Progress& progress) {
  validate_mesh(mesh);
  check_options(options);
  const GridGeometry g = geometry_unchecked(mesh, options);
  progress.update("voxelize", 0.0);
  const Prepared prep = prepare(mesh, progress);
  // The open path is the fallback of the watertight one (flat closed meshes), so budget for it.
  const std::size_t need =
      std::max(estimate_bytes(g, mesh, prep.watertight, options.resolution),
               prep.watertight ? std::size_t(0) : estimate_bytes(g, mesh, false, options.resolution));
  if (need > options.memory_limit_bytes)
    throw ResourceLimitError("voxelizing at resolution " + std::to_string(options.resolution) + " needs about " +
                             std::to_string(need >> 20) + " MB, above the limit of " +
                             std::to_string(options.memory_limit_bytes >> 20) +
                             " MB: lower the resolution or raise memory_limit_bytes");
  progress.update("voxelize", 0.1);

  VoxelizeResult result;
  result.solid = VoxelGrid(g);
  std::size_t count = 0;
  if (prep.watertight) {
    count = winding_fill(mesh, prep, result.solid, progress);
    result.watertight = count > 0;
  }
  if (count == 0) {
    if (prep.watertight && estimate_bytes(g, mesh, false, options.resolution) > options.memory_limit_bytes)
      throw ResourceLimitError("the closed mesh encloses no volume and its shell fallback exceeds the memory limit");
    std::fill(result.solid.cells.begin(), result.solid.cells.end(), 0);
    count = shell_and_close(mesh, prep, result.solid, options.resolution, progress);
  }
  result.object_voxel_count = count;
  progress.update("voxelize", 1.0);
  return result;
}

}  // namespace skelform
