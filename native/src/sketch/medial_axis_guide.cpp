// Medial-axis guide (medial_axis_guide.h): rasterise by cell-centre containment (scanline
// crossings), exact squared Euclidean distance transform by the separable lower-envelope
// algorithm of Felzenszwalb and Huttenlocher (two 1D passes), then a ridge test in 4 directions.
#include "skelform/sketch/medial_axis_guide.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/polygon2d.h"
#include "skelform/sketch/element_builders.h"

namespace skelform::sketch {
namespace {

// 1D squared distance transform of f (0 at feature cells, +inf elsewhere), in place.
void edt_1d(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = int(f.size());
  const double inf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[std::size_t(q)])) continue;
    while (k >= 0) {
      const int p = v[std::size_t(k)];
      const double s = ((f[std::size_t(q)] + double(q) * q) - (f[std::size_t(p)] + double(p) * p)) / (2.0 * (q - p));
      if (s <= z[std::size_t(k)]) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[std::size_t(k)] = q;
    if (k == 0) z[std::size_t(k)] = -inf;
    else {
      const int p = v[std::size_t(k - 1)];
      z[std::size_t(k)] = ((f[std::size_t(q)] + double(q) * q) - (f[std::size_t(p)] + double(p) * p)) / (2.0 * (q - p));
    }
    z[std::size_t(k + 1)] = inf;
  }
  if (k < 0) {
    std::fill(d.begin(), d.end(), inf);
  } else {
    int j = 0;
    for (int q = 0; q < n; ++q) {
      while (z[std::size_t(j + 1)] < q) ++j;
      const int p = v[std::size_t(j)];
      d[std::size_t(q)] = double(q - p) * (q - p) + f[std::size_t(p)];
    }
  }
  f = d;
}

}  // namespace

MedialAxisGuide medial_axis_guide(const Polyline2& contour, double cell) {
  const Polyline2 poly = detail::checked_contour(contour, "contour", 0.0);
  const detail::Box2 box = detail::bounding_box(poly);
  if (!(cell > 0) || !std::isfinite(cell)) cell = box.diagonal() / 128.0;
  cell = std::max({cell, box.width() / 1020.0, box.height() / 1020.0});
  MedialAxisGuide g;
  g.cell = cell;
  // One empty cell of margin on every side, so the border is outside.
  g.origin = box.lo - Vec2(cell, cell);
  g.width = int(std::ceil(box.width() / cell)) + 2;
  g.height = int(std::ceil(box.height() / cell)) + 2;
  const int W = g.width, H = g.height;
  std::vector<char> inside(std::size_t(W) * std::size_t(H), 0);
  // Scanline containment of cell centres.
  const std::size_t n = poly.size();
  std::vector<double> xs;
  for (int j = 0; j < H; ++j) {
    const double y = g.origin.y() + (j + 0.5) * cell;
    xs.clear();
    for (std::size_t e = 0; e < n; ++e) {
      const Vec2& a = poly[e];
      const Vec2& b = poly[(e + 1) % n];
      if ((a.y() > y) != (b.y() > y)) xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int i0 = std::max(0, int(std::ceil((xs[k] - g.origin.x()) / cell - 0.5)));
      const int i1 = std::min(W - 1, int(std::floor((xs[k + 1] - g.origin.x()) / cell - 0.5)));
      for (int i = i0; i <= i1; ++i) inside[std::size_t(j) * std::size_t(W) + std::size_t(i)] = 1;
    }
  }
  // Squared EDT to the nearest outside cell centre, columns then rows.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d2(inside.size());
  for (std::size_t k = 0; k < inside.size(); ++k) d2[k] = inside[k] ? inf : 0.0;
  const int L = std::max(W, H);
  std::vector<double> f, d(static_cast<std::size_t>(L)), z(std::size_t(L) + 1);
  std::vector<int> v(static_cast<std::size_t>(L));
  for (int i = 0; i < W; ++i) {
    f.assign(std::size_t(H), 0);
    d.resize(static_cast<std::size_t>(H));
    for (int j = 0; j < H; ++j) f[std::size_t(j)] = d2[std::size_t(j) * std::size_t(W) + std::size_t(i)];
    edt_1d(f, d, v, z);
    for (int j = 0; j < H; ++j) d2[std::size_t(j) * std::size_t(W) + std::size_t(i)] = f[std::size_t(j)];
  }
  for (int j = 0; j < H; ++j) {
    f.assign(d2.begin() + std::ptrdiff_t(j) * W, d2.begin() + std::ptrdiff_t(j + 1) * W);
    d.resize(static_cast<std::size_t>(W));
    edt_1d(f, d, v, z);
    std::copy(f.begin(), f.end(), d2.begin() + std::ptrdiff_t(j) * W);
  }
  g.depth.resize(d2.size());
  for (std::size_t k = 0; k < d2.size(); ++k) g.depth[k] = std::sqrt(d2[k]) * cell;

  auto D = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= W || j >= H) return 0.0;
    return g.depth[std::size_t(j) * std::size_t(W) + std::size_t(i)];
  };
  const int dirs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const double c = D(i, j);
      if (c < cell) continue;
      bool ridge = false;
      for (const auto& e : dirs) {
        const double a = D(i - e[0], j - e[1]), b = D(i + e[0], j + e[1]);
        if (c >= a && c >= b && c > std::min(a, b)) ridge = true;
      }
      if (!ridge) continue;
      const Vec2 p = g.origin + Vec2((i + 0.5) * cell, (j + 0.5) * cell);
      g.crease_points.push_back(p);
      g.crease_depth.push_back(detail::distance_to_boundary(poly, p));
    }
  return g;
}

}  // namespace skelform::sketch
