// Cuts proposed by the radius profile along a skeleton line (header: the method and why).
#include "skelform/parts/profile_cuts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "skelform/core/errors.h"

namespace skelform {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Direction of the skeleton at position i: the chord over two SVs either side (fewer at the
// ends); (0, 0, 0) when the SVs there coincide.
std::array<double, 3> tangent_at(const std::vector<Voxel>& pl, int i) {
  const int n = int(pl.size());
  const int a = std::max(0, i - 2), b = std::min(n - 1, i + 2);
  std::array<double, 3> t{double(pl[b][0] - pl[a][0]), double(pl[b][1] - pl[a][1]), double(pl[b][2] - pl[a][2])};
  const double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  if (len < 1e-12) return {0, 0, 0};
  for (double& x : t) x /= len;
  return t;
}

// The columns (du, dv) a slice may reach: |du|, |dv| <= cap and du^2 + dv^2 <= cap^2; and
// per column what the current slice found there (reused between slices).
class SliceDisc {
 public:
  explicit SliceDisc(int cap)
      : cap_(cap), side_(2 * cap + 1), half_(std::size_t(side_)), stamp_(std::size_t(side_) * side_, 0) {
    for (int du = -cap, m = cap; du <= cap; ++du) {
      while (m > 0 && du * du + m * m > cap * cap) --m;
      while (m < cap && du * du + (m + 1) * (m + 1) <= cap * cap) ++m;
      half_[std::size_t(du + cap)] = m;
    }
  }
  int cap() const { return cap_; }
  int half(int du) const { return half_[std::size_t(du + cap_)]; }  // the row's extent: |dv| <= half(du)
  // A column's state in the current slice: not yet tested, tested and outside the section,
  // inside but not yet filled, filled.
  enum State : uint32_t { Untested, Outside, Inside, Filled };
  void next_slice() { base_ += 4; }
  State state(int du, int dv) const {
    const uint32_t s = stamp_[index(du, dv)];
    return s > base_ ? State(s - base_) : Untested;
  }
  void set(int du, int dv, State st) { stamp_[index(du, dv)] = base_ + st; }

 private:
  std::size_t index(int du, int dv) const { return std::size_t(du + cap_) * side_ + std::size_t(dv + cap_); }
  int cap_, side_;
  std::vector<int> half_;
  std::vector<uint32_t> stamp_;
  uint32_t base_ = 0;  // a stamp above it was written in the current slice
};

// Area (in voxel faces) of the part's cross-section through voxel p normal to t: the naive
// digital plane of t (one voxel per column along t's dominant axis), the 8-connected columns of
// the disc reachable from p through cells of the part, counted. A scanline fill (spans along
// dv, rows along du): each column is tested once and filled once, where a flood one column at
// a time looked at every column's 8 neighbours.
double slice_area(const VoxelGrid& solid, const std::vector<int32_t>& label, int part, const Voxel& p,
                  const std::array<double, 3>& t, SliceDisc& disc) {
  const GridGeometry& g = solid.geometry;
  int d = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(t[k]) > std::fabs(t[d])) d = k;
  const int u = (d + 1) % 3, v = (d + 2) % 3;
  if (std::fabs(t[d]) < 1e-9) return 0.0;
  disc.next_slice();
  // Whether column (du, dv) holds a cell of the part on the plane through p (its d coordinate
  // rounded), tested once per slice.
  auto in_section = [&](int du, int dv) {
    const SliceDisc::State st = disc.state(du, dv);
    if (st != SliceDisc::Untested) return st != SliceDisc::Outside;
    const double off = -(t[u] * du + t[v] * dv) / t[d];
    Voxel q = p;
    q[u] += du;
    q[v] += dv;
    q[d] += int(std::lround(off));
    bool in = true;
    for (int k = 0; k < 3; ++k) in = in && q[k] >= 0 && q[k] < g.dims[k];
    if (in) {
      const std::size_t c = g.index(q);
      in = solid.cells[c] != 0 && label[c] == part;
    }
    disc.set(du, dv, in ? SliceDisc::Inside : SliceDisc::Outside);
    return in;
  };
  if (!in_section(0, 0)) return 0.0;
  const int cap = disc.cap();
  std::vector<std::pair<int, int>> seeds{{0, 0}};  // columns of the section next to a filled span
  int64_t count = 0;
  while (!seeds.empty()) {
    const auto [du, dv] = seeds.back();
    seeds.pop_back();
    if (disc.state(du, dv) == SliceDisc::Filled) continue;
    const int m = disc.half(du);
    int l = dv, r = dv;
    while (l > -m && in_section(du, l - 1) && disc.state(du, l - 1) != SliceDisc::Filled) --l;
    while (r < m && in_section(du, r + 1) && disc.state(du, r + 1) != SliceDisc::Filled) ++r;
    for (int x = l; x <= r; ++x) disc.set(du, x, SliceDisc::Filled);
    count += r - l + 1;
    // The rows either side: a seed per run of unfilled section columns 8-adjacent to the span.
    for (int nu : {du - 1, du + 1}) {
      if (nu < -cap || nu > cap) continue;
      const int mn = disc.half(nu);
      bool run = false;
      for (int nv = std::max(l - 1, -mn); nv <= std::min(r + 1, mn); ++nv) {
        const bool open = in_section(nu, nv) && disc.state(nu, nv) != SliceDisc::Filled;
        if (open && !run) seeds.push_back({nu, nv});
        run = open;
      }
    }
  }
  return double(count) / std::fabs(t[d]);
}

void check(const ProfileCutOptions& o) {
  auto fail = [](const std::string& what) { throw InvalidInputError("profile cut option " + what); };
  if (!(o.kink_deg >= 0.0 && o.kink_deg <= 180.0)) fail("kink_deg must be in [0, 180]");
  if (o.slope_svs < 1 || o.slope_svs > 1000) fail("slope_svs must be in [1, 1000]");
  if (o.min_piece_svs < 1 || o.min_piece_svs > 1000000) fail("min_piece_svs must be at least 1");
  if (!(o.max_slice_radius >= 0.0 && o.max_slice_radius <= 4096.0)) fail("max_slice_radius must be in [0, 4096]");
  if (!(o.max_bend_deg >= 0.0 && o.max_bend_deg <= 180.0)) fail("max_bend_deg must be in [0, 180]");
}

}  // namespace

void cut_profile(const std::vector<double>& radius, const std::vector<double>& arc, const std::vector<char>& straight,
                 const ProfileCutOptions& o, ProfileCuts& out) {
  check(o);
  const int n = int(radius.size());
  if (int(arc.size()) != n || (!straight.empty() && int(straight.size()) != n))
    throw InvalidInputError("cut_profile: radius, arc and straight differ in length");
  out.turn_deg.assign(n, 0.0);
  out.cuts.clear();
  const int h = o.slope_svs, m = std::max(1, o.min_piece_svs);
  if (!(o.kink_deg > 0.0) || n < 2 * m || n < 3) return;
  // Median of 3 against the digitisation's one-SV spikes.
  std::vector<double> r(radius);
  for (int i = 1; i + 1 < n; ++i) {
    std::array<double, 3> w{radius[i - 1], radius[i], radius[i + 1]};
    std::sort(w.begin(), w.end());
    r[i] = w[1];
  }
  auto slope = [&](int a, int b) {
    const double ds = arc[b] - arc[a];
    return ds > 1e-9 ? (r[b] - r[a]) / ds : 0.0;
  };
  for (int i = 1; i + 1 < n; ++i) {
    const int a = std::max(0, i - h), b = std::min(n - 1, i + h);
    out.turn_deg[i] = (std::atan(slope(i, b)) - std::atan(slope(a, i))) * 180.0 / kPi;
  }
  // Candidates: local maxima of the concave turn (over +-h; ties: the first), strongest first.
  std::vector<int> cand;
  for (int i = m; i <= n - m; ++i) {
    const double ti = out.turn_deg[i];
    if (!(ti >= o.kink_deg) || (!straight.empty() && !straight[i])) continue;
    bool peak = true;
    for (int j = std::max(0, i - h); j <= std::min(n - 1, i + h) && peak; ++j)
      if (out.turn_deg[j] > ti || (out.turn_deg[j] == ti && j < i)) peak = false;
    if (peak) cand.push_back(i);
  }
  std::stable_sort(cand.begin(), cand.end(), [&](int a, int b) { return out.turn_deg[a] > out.turn_deg[b]; });
  for (int i : cand) {
    bool apart = true;
    for (int c : out.cuts) apart = apart && std::abs(c - i) >= m;
    if (apart) out.cuts.push_back(i);
  }
  std::sort(out.cuts.begin(), out.cuts.end());
}

ProfileCuts find_profile_cuts(const VoxelGrid& solid, const std::vector<int32_t>& part_of_cell, int part,
                              const std::vector<Voxel>& polyline, const ProfileCutOptions& o,
                              const std::vector<char>& attached) {
  check(o);
  if (part_of_cell.size() != solid.cells.size() || solid.cells.size() != solid.geometry.size())
    throw InvalidInputError("find_profile_cuts: the labels do not match the grid");
  if (!attached.empty() && attached.size() != polyline.size())
    throw InvalidInputError("find_profile_cuts: attached and the polyline differ in length");
  ProfileCuts out;
  const int n = int(polyline.size());
  out.radius.assign(n, 0.0);
  const auto& dims = solid.geometry.dims;
  const double largest = double(std::max({dims[0], dims[1], dims[2]}));
  const int cap =
      std::max(1, int(std::ceil(o.max_slice_radius > 0 ? std::min(o.max_slice_radius, largest) : largest / 2)));
  SliceDisc disc(cap);
  std::vector<double> arc(n, 0.0);
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const double dx = polyline[i][0] - polyline[i - 1][0], dy = polyline[i][1] - polyline[i - 1][1],
                   dz = polyline[i][2] - polyline[i - 1][2];
      arc[i] = arc[i - 1] + std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    const auto t = tangent_at(polyline, i);
    const double area = slice_area(solid, part_of_cell, part, polyline[i], t, disc);
    out.radius[i] = std::sqrt(area / kPi);
  }
  // Straight enough to cut: the chords over slope_svs + 2 SVs before and after i (fewer at the
  // ends, none: not straight) turn by at most max_bend_deg.
  std::vector<char> straight(n, 0);
  const int k = o.slope_svs + 2;
  for (int i = 1; i + 1 < n; ++i) {
    const Voxel &a = polyline[std::max(0, i - k)], &p = polyline[i], &b = polyline[std::min(n - 1, i + k)];
    const double u[3] = {double(p[0] - a[0]), double(p[1] - a[1]), double(p[2] - a[2])};
    const double v[3] = {double(b[0] - p[0]), double(b[1] - p[1]), double(b[2] - p[2])};
    const double nu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]),
                 nv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (nu < 1e-9 || nv < 1e-9) continue;
    const double c = std::clamp((u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (nu * nv), -1.0, 1.0);
    straight[i] = std::acos(c) * 180.0 / kPi <= o.max_bend_deg;
  }
  if (!attached.empty())
    for (int j = 0; j < n; ++j) {
      if (!attached[j]) continue;
      for (int i = 0; i < n; ++i)
        if (std::fabs(arc[i] - arc[j]) <= std::max(out.radius[j], double(o.slope_svs))) straight[i] = 0;
    }
  cut_profile(out.radius, arc, straight, o, out);
  return out;
}

}  // namespace skelform
