// Cut justification (parts/cut_justification.h): which cuts of the §4.4 walk the surface
// supports, and the merges that remove the others.
#include "skelform/parts/cut_justification.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <vector>

#include "detail/voxel_moments.h"
#include "skelform/core/errors.h"

namespace skelform {

namespace {

// Ball centres counted together: this many consecutive voxels of a row, whose row counts are
// as many consecutive prefix entries (one SSE2 subtraction of 16-bit lanes).
constexpr int kBallLanes = 8;

// Angular sectors around a cut for the crease's extent (8: 45 degrees each, several rim voxels
// per sector on a limb of radius 3 voxels).
constexpr int kCutSectors = 8;

// What is known about the cut between two parts: the voxels on either side of it (each once
// per side; their moments give the cut's centroid and plane) and its surface voxels (the rim),
// each with whether it lies in a concave crease.
struct Cut {
  detail::VoxelMoments shape;
  std::vector<std::pair<Voxel, bool>> rim;
  // CutJustifier's score of this cut while neither side has changed since it was computed.
  std::optional<double> score;

  void add(const Cut& o) {
    shape.add(o.shape);
    rim.insert(rim.end(), o.rim.begin(), o.rim.end());
    crease_.reset();
    score.reset();
  }
  // Share of the surface voxels on the cut that lie in a concave crease; no surface voxel on
  // the cut (a cut through the interior only): no evidence of a crease.
  double creased_share() const { return crease().share; }
  // How many of the kCutSectors equal angular sectors round the cut's centroid, in the plane of
  // its voxels (the principal axes of their two largest spreads), have most of their rim voxels
  // creased: whether a crease runs along the cut or is scattered over it.
  int creased_sectors() const { return crease().sectors; }

 private:
  // Both read the rim once per change of the cut: every merge rescores every cut, and only the
  // cuts a merge joins change.
  struct Crease {
    double share = 0.0;
    int sectors = 0;
  };
  mutable std::optional<Crease> crease_;
  const Crease& crease() const {
    if (!crease_) crease_ = measure_crease();
    return *crease_;
  }
  Crease measure_crease() const {
    Crease out;
    if (rim.empty()) return out;
    std::size_t creased = 0;
    for (const auto& r : rim) creased += r.second ? 1 : 0;
    out.share = double(creased) / double(rim.size());
    if (shape.n < 3) return out;
    const Eigen::Matrix3d axes = shape.principal_axes();
    const Eigen::Vector3d e1 = axes.col(0), e2 = axes.col(1);
    const Eigen::Vector3d c = shape.mean();
    std::array<int, kCutSectors> n{}, k{};
    for (const auto& [v, is_creased] : rim) {
      const Eigen::Vector3d d = Eigen::Vector3d(v[0], v[1], v[2]) - c;
      const double a = std::atan2(d.dot(e2), d.dot(e1));
      const int i = std::min(kCutSectors - 1, std::max(0, int(std::floor((a + M_PI) / (2 * M_PI) * kCutSectors))));
      ++n[std::size_t(i)];
      k[std::size_t(i)] += is_creased ? 1 : 0;
    }
    for (int i = 0; i < kCutSectors; ++i)
      out.sectors += n[std::size_t(i)] > 0 && 2 * k[std::size_t(i)] >= n[std::size_t(i)] ? 1 : 0;
    return out;
  }
};

// Per SV: the id of its 2-edge-connected component of the SV graph when that has at least
// min_svs SVs (it lies on a skeleton cycle), else -1. Bridges by an iterative depth-first
// search (Tarjan's low-link), vertices and neighbours in index order: deterministic.
std::vector<int> cycle_ids(const std::vector<std::vector<std::pair<int, double>>>& adj, int min_svs) {
  const int n = int(adj.size());
  std::vector<int> disc(n, -1), low(n, 0), parent_edge_to(n, -1);
  std::vector<std::pair<int, int>> bridges;
  int time = 0;
  for (int root = 0; root < n; ++root) {
    if (disc[root] >= 0) continue;
    std::vector<std::pair<int, std::size_t>> stack{{root, 0}};
    disc[root] = low[root] = time++;
    while (!stack.empty()) {
      auto& [u, next] = stack.back();
      if (next < adj[u].size()) {
        const int v = adj[u][next++].first;
        if (v == u) continue;
        if (disc[v] < 0) {
          parent_edge_to[v] = u;
          disc[v] = low[v] = time++;
          stack.push_back({v, 0});
        } else if (v != parent_edge_to[u]) {
          low[u] = std::min(low[u], disc[v]);
        }
      } else {
        const int done = u;
        stack.pop_back();
        if (!stack.empty()) {
          const int p = stack.back().first;
          low[p] = std::min(low[p], low[done]);
          if (low[done] > disc[p]) bridges.push_back({std::min(p, done), std::max(p, done)});
        }
      }
    }
  }
  std::sort(bridges.begin(), bridges.end());
  auto is_bridge = [&](int a, int b) {
    return std::binary_search(bridges.begin(), bridges.end(), std::make_pair(std::min(a, b), std::max(a, b)));
  };
  std::vector<int> comp(n, -1);
  int next_id = 0;
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    std::vector<int> members{s}, stack{s};
    comp[s] = next_id;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (const auto& e : adj[u])
        if (e.first != u && comp[e.first] < 0 && !is_bridge(u, e.first)) {
          comp[e.first] = next_id;
          members.push_back(e.first);
          stack.push_back(e.first);
        }
    }
    if (int(members.size()) < min_svs)
      for (int m : members) comp[m] = -2;  // too short to be a loop
    ++next_id;
  }
  for (int& c : comp)
    if (c < 0) c = -1;
  return comp;
}

class CutJustifier {
 public:
  CutJustifier(const CutJustificationInput& in, const CutJustificationOptions& opt) : in_(in), opt_(opt) {
    // One sweep order for every caller: a caller without the object-voxel list gets one listed here.
    if (!in_.object_voxels) own_objects_ = ObjectVoxels(*in_.solid);
    objects_ = in_.object_voxels ? in_.object_voxels : &own_objects_;
  }

  std::vector<PartMerge> run() {
    const int np = in_.num_parts;
    if (np < 2) return {};
    measure();
    judged_ = in_.judged;
    if (!judged_.empty()) judged_.resize(std::size_t(np), 0);
    std::vector<PartMerge> merges;
    for (;;) {
      // The most clearly unjustified cut: highest radius ratio, then the lowest pair. Scores are
      // kept per cut and recomputed only for the cuts a merge changed (merge()).
      double best_score = -1;
      std::pair<int, int> best{-1, -1};
      for (auto& [key, cut] : cuts_) {
        if (!judged_.empty() && !judged_[std::size_t(key.first)] && !judged_[std::size_t(key.second)]) continue;
        if (!cut.score) cut.score = unjustified_score(key.first, key.second, cut);
        if (*cut.score > best_score) {
          best_score = *cut.score;
          best = key;
        }
      }
      if (best.first < 0) break;
      auto [a, b] = best;
      int target = a, victim = b;
      if (b == in_.keep_part || (a != in_.keep_part && moments_[b].n > moments_[a].n)) std::swap(target, victim);
      merge(victim, target);
      if (!judged_.empty()) judged_[std::size_t(target)] = 1;
      merges.push_back({victim, target});
    }
    return merges;
  }

 private:
  void measure();
  // The integral-volume fraction at each of `centres` (fastest in linear order).
  std::vector<double> concavities(const std::vector<Voxel>& centres) const;
  template <typename Count>
  std::array<int, kBallLanes> ball_counts(const uint16_t* centre) const;
  double radius_near(int part, const Cut& cut) const;
  bool is_plate(const std::array<double, 3>& sd) const { return detail::is_plate(sd, opt_.plate_thickness_ratio); }
  // < 0 when the cut between a and b is justified, else how clearly it is not (higher first).
  double unjustified_score(int a, int b, const Cut& cut) const;
  void merge(int victim, int target);

  const CutJustificationInput& in_;
  ObjectVoxels own_objects_;
  const ObjectVoxels* objects_ = nullptr;  // in_.object_voxels, or own_objects_
  const CutJustificationOptions& opt_;
  std::vector<detail::VoxelMoments> moments_;
  std::vector<std::vector<int>> svs_;
  std::vector<int> cycle_of_part_;
  std::map<std::pair<int, int>, Cut> cuts_;
  // The crease ball as rows along x: ball_counts counts each row's object voxels from per-row
  // prefix counts (row_prefix_) instead of voxel by voxel, two reads per row. The prefix counts
  // are of the grid padded by the ball's reach on every side (background), so that every ball
  // lies inside: no clipping.
  // The rows grouped by their length w: per row, the offset `lo` from the centre's prefix
  // entry of the count before the row's start; the row holds centre[lo + w] - centre[lo] object
  // voxels. One offset serves both reads of a row (ball_counts' inner loop, the bulk of the cut
  // justification's cost at 256^3).
  struct BallRows {
    std::ptrdiff_t length = 0;
    std::vector<std::ptrdiff_t> lo;
  };
  std::vector<BallRows> ball_rows_;
  int ball_reach_ = 0;  // the largest |dx|, |dy| or |dz| of the ball: the padding
  std::size_t ball_size_ = 0;
  std::array<std::size_t, 3> padded_{0, 0, 0};  // the padded grid's dims
  std::vector<uint16_t> row_prefix_;  // per padded row (y, z): padded nx + 1 running counts of object voxels
  double crease_threshold_ = 1.0;
  std::vector<int> merged_into_;  // per input part: the part it now belongs to
  std::vector<char> judged_;      // in_.judged, and the parts merges made since
  bool walk_cut(int a, int b) const;
};

// The ball counts of the kBallLanes centres from `centre` (a prefix entry) along x. Count is
// uint16_t when the ball holds fewer than 2^16 voxels (no sum overflows; eight lanes are one
// SSE2 register), else uint32_t.
template <typename Count>
std::array<int, kBallLanes> CutJustifier::ball_counts(const uint16_t* centre) const {
  std::array<Count, kBallLanes> n{};
  for (const BallRows& rows : ball_rows_) {
    const uint16_t* at_end = centre + rows.length;
#pragma GCC unroll 4
    for (const std::ptrdiff_t lo : rows.lo)
      for (int j = 0; j < kBallLanes; ++j) n[j] = Count(n[j] + Count(at_end[lo + j] - centre[lo + j]));
  }
  std::array<int, kBallLanes> out{};
  for (int j = 0; j < kBallLanes; ++j) out[j] = int(n[j]);
  return out;
}

std::vector<double> CutJustifier::concavities(const std::vector<Voxel>& centres) const {
  // The same counts as testing every voxel of the ball (out-of-grid voxels are background),
  // for blocks of centres: a centre and the ones after it in its row fewer than kBallLanes
  // voxels on (the sampled surface voxels come in linear order, one to three a block).
  std::vector<std::size_t> first;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Voxel& v = centres[i];
    if (!first.empty()) {
      const Voxel& s = centres[first.back()];
      if (v[1] == s[1] && v[2] == s[2] && v[0] >= s[0] && v[0] - s[0] < kBallLanes) continue;
    }
    first.push_back(i);
  }
  first.push_back(centres.size());
  std::vector<double> out(centres.size());
  const std::size_t e = std::size_t(ball_reach_);
  const bool narrow = ball_size_ < 65536;
  // Independent and written by index: in parallel, the same numbers as one by one.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, first.size() - 1, 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t b = r.begin(); b != r.end(); ++b) {
                        const Voxel& s = centres[first[b]];
                        const uint16_t* centre =
                            row_prefix_.data() +
                            (std::size_t(s[1]) + e + padded_[1] * (std::size_t(s[2]) + e)) * (padded_[0] + 1) +
                            std::size_t(s[0]) + e;
                        const auto n = narrow ? ball_counts<uint16_t>(centre) : ball_counts<uint32_t>(centre);
                        for (std::size_t i = first[b]; i < first[b + 1]; ++i)
                          out[i] = double(n[std::size_t(centres[i][0] - s[0])]) / double(ball_size_);
                      }
                    });
  return out;
}

void CutJustifier::measure() {
  const VoxelGrid& solid = *in_.solid;
  const GridGeometry& g = solid.geometry;
  const std::vector<int32_t>& lab = *in_.part_of_cell;
  const int np = in_.num_parts;
  const int r = std::max(1, int(std::ceil(opt_.crease_ball_radius)));
  const double r2 = opt_.crease_ball_radius * opt_.crease_ball_radius;
  std::vector<std::array<int, 3>> rows_of_ball;  // (dy, dz, half-width)
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y) {
      int lo = r + 1, hi = -r - 1;
      for (int x = -r; x <= r; ++x)
        if (double(x * x + y * y + z * z) <= r2) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
          ++ball_size_;
        }
      if (lo <= hi) {  // symmetric: lo == -hi
        rows_of_ball.push_back({y, z, hi});
        ball_reach_ = std::max({ball_reach_, hi, std::abs(y), std::abs(z)});
      }
    }
  const int nx = g.dims[0];
  const std::size_t e = std::size_t(ball_reach_);
  padded_ = {std::size_t(nx) + 2 * e, std::size_t(g.dims[1]) + 2 * e, std::size_t(g.dims[2]) + 2 * e};
  if (padded_[0] + 1 > 65535)
    throw InvalidInputError("plan_unjustified_cut_merges: grid rows longer than 65534 voxels with the crease ball's reach");
  const std::ptrdiff_t row_stride = std::ptrdiff_t(padded_[0] + 1);
  for (const auto& [dy, dz, half] : rows_of_ball) {
    const std::ptrdiff_t row = (std::ptrdiff_t(dy) + std::ptrdiff_t(padded_[1]) * dz) * row_stride;
    const std::ptrdiff_t length = 2 * half + 1;
    auto rows = std::find_if(ball_rows_.begin(), ball_rows_.end(), [&](const BallRows& b) { return b.length == length; });
    if (rows == ball_rows_.end()) rows = ball_rows_.insert(ball_rows_.end(), BallRows{length, {}});
    rows->lo.push_back(row - half);
  }
  // kBallLanes - 1 more at the end: the lanes of a block past the grid's last x read there
  // (and are not used).
  row_prefix_.assign(padded_[1] * padded_[2] * (padded_[0] + 1) + kBallLanes - 1, 0);
  // Padded row (y + e, z + e): e zeros, then the grid row's running counts, then its total.
  // Rows without an object voxel count 0 throughout, and a row's counts are 0 before its first
  // object voxel (x0) and its total after its last (x1): only [x0, x1] is summed.
  auto prefix_row = [&](int y, int z, int x0, int x1) {
    uint16_t* p = row_prefix_.data() + (std::size_t(y) + e + padded_[1] * (std::size_t(z) + e)) * (padded_[0] + 1) + e;
    const uint8_t* cell = solid.cells.data() + g.index(0, y, z);
    for (int x = x0; x <= x1; ++x) p[x + 1] = uint16_t(p[x] + (cell[x] ? 1 : 0));
    std::fill(p + x1 + 2, p + nx + 1 + e, p[x1 + 1]);
  };
  {
    const std::vector<Voxel>& vox = objects_->voxels();
    for (std::size_t i = 0, j; i < vox.size(); i = j) {  // [i, j): one row's object voxels
      for (j = i + 1; j < vox.size() && vox[j][1] == vox[i][1] && vox[j][2] == vox[i][2];) ++j;
      prefix_row(vox[i][1], vox[i][2], vox[i][0], vox[j - 1][0]);
    }
  }
  // One sweep: every part's moments, the surface voxels (the median below samples them) and
  // the voxels next to another part (the cuts), in linear order.
  moments_.assign(np, detail::VoxelMoments{});
  struct Contact {
    Voxel v;
    int part;
    int others;  // how many of `other` are used
    std::array<int, 6> other;
    bool rim;  // a surface voxel
    double concavity;
  };
  std::vector<Contact> contacts;
  std::vector<Voxel> surface;
  static const Voxel six[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  // The six neighbours' linear offsets, in the order of `six`, for cells away from the grid's
  // outer layer.
  const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * g.dims[1];
  const std::ptrdiff_t six_offset[6] = {1, -1, sy, -sy, sz, -sz};
  auto visit = [&](std::size_t c, const Voxel& v, bool rim) {
    const int a = lab[c];
    if (a < 0) return;
    moments_[a].add(v);
    if (rim) surface.push_back(v);
    const bool inner = v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] < nx - 1 && v[1] < g.dims[1] - 1 &&
                       v[2] < g.dims[2] - 1;
    if (inner) {  // most voxels lie inside their part: all six neighbours in it, no contact
      const int32_t* l = lab.data() + c;
      if (l[1] == a && l[-1] == a && l[sy] == a && l[-sy] == a && l[sz] == a && l[-sz] == a) return;
    }
    Contact k{v, a, 0, {}, rim, 0.0};
    for (int i = 0; i < 6; ++i) {
      int b;
      if (inner) {
        b = lab[std::size_t(std::ptrdiff_t(c) + six_offset[i])];
      } else {
        const int xx = v[0] + six[i][0], yy = v[1] + six[i][1], zz = v[2] + six[i][2];
        if (!g.contains(xx, yy, zz)) continue;
        b = lab[g.index(xx, yy, zz)];
      }
      if (b < 0 || b == a || std::find(k.other.begin(), k.other.begin() + k.others, b) != k.other.begin() + k.others)
        continue;
      k.other[std::size_t(k.others++)] = b;
    }
    if (k.others > 0) contacts.push_back(k);
  };
  for (std::size_t i = 0; i < objects_->size(); ++i)
    visit(objects_->cells()[i], objects_->voxels()[i], objects_->surface()[i] != 0);
  // The integral-volume fraction of a flat surface depends on the digitisation (the ball's
  // radius, where voxel centres sit): it is taken as the median over the model's surface
  // voxels (most of a surface is locally flat), sampled to at most 20000 voxels, and a crease
  // is crease_concavity above it.
  {
    const std::size_t stride = std::max<std::size_t>(1, surface.size() / 20000);
    std::vector<Voxel> sampled;
    for (std::size_t i = 0; i < surface.size(); i += stride) sampled.push_back(surface[i]);
    crease_threshold_ = detail::median_of(concavities(sampled)) + opt_.crease_concavity;
  }
  {
    std::vector<Voxel> rim;
    for (const Contact& k : contacts)
      if (k.rim) rim.push_back(k.v);
    const std::vector<double> at_rim = concavities(rim);
    std::size_t i = 0;
    for (Contact& k : contacts)
      if (k.rim) k.concavity = at_rim[i++];
  }
  merged_into_.resize(np);
  for (int p = 0; p < np; ++p) merged_into_[p] = p;
  for (const Contact& k : contacts)
    for (int i = 0; i < k.others; ++i) {
      Cut& cut = cuts_[{std::min(k.part, k.other[std::size_t(i)]), std::max(k.part, k.other[std::size_t(i)])}];
      cut.shape.add(k.v);
      if (k.rim) cut.rim.push_back({k.v, k.concavity >= crease_threshold_});
    }
  row_prefix_ = {};  // only the concavity measurements above read it
  svs_ = in_.part_svs;
  svs_.resize(np);
  const std::vector<int> cyc = cycle_ids(*in_.sv_adjacency, opt_.min_cycle_svs);
  cycle_of_part_.assign(np, -1);
  for (int p = 0; p < np; ++p) {
    std::map<int, int> votes;
    for (int s : svs_[p]) ++votes[cyc[s]];
    for (const auto& [id, n] : votes)
      if (id >= 0 && 2 * n >= int(svs_[p].size())) cycle_of_part_[p] = id;
  }
}

// Radius(K) of `part` at the cut: the median over the half of its SVs nearest the cut's
// centroid (at least 3); -1 without SVs.
double CutJustifier::radius_near(int part, const Cut& cut) const {
  const auto& svs = svs_[part];
  if (svs.empty()) return -1;
  const Eigen::Vector3d c = cut.shape.mean();
  std::vector<std::pair<double, int>> by_distance;
  for (int s : svs) {
    const Voxel& p = (*in_.sv_positions)[s];
    const double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
    by_distance.push_back({dx * dx + dy * dy + dz * dz, s});
  }
  std::sort(by_distance.begin(), by_distance.end());
  const std::size_t take = std::min(by_distance.size(), std::max<std::size_t>(3, (by_distance.size() + 1) / 2));
  std::vector<double> radii;
  for (std::size_t i = 0; i < take; ++i) radii.push_back((*in_.sv_radius)[by_distance[i].second]);
  return detail::median_of(radii);
}

double CutJustifier::unjustified_score(int a, int b, const Cut& cut) const {
  // Loop rule: the sides lie on different skeleton cycles (or one on a cycle, one not). Checked
  // with the plates below when both sides are plates: a plate's curve skeleton often closes
  // loops inside the plate (a seat's skeleton runs round through its legs and back), which
  // say nothing about handles (PSB Chair 0.177 -> 0.123 at res 80, 0.160 -> 0.115 at 128).
  const bool other_loop = cycle_of_part_[a] != cycle_of_part_[b];
  // Crease rule (but see the plates below). Choice: creased voxels scattered thinly round the
  // rim, with fewer than crease_min_sectors of the 8 sectors round the cut mostly creased, are
  // surface relief (knuckles, muscles) or the root of a third part next to the cut (a cactus
  // arm's root on the trunk's cuts), not a crease line along the cut.
  const bool creased =
      cut.creased_share() >= opt_.crease_share && cut.creased_sectors() >= opt_.crease_min_sectors;
  const auto sa = moments_[a].principal_sd(), sb = moments_[b].principal_sd();
  const bool plate_a = is_plate(sa), plate_b = is_plate(sb);
  if (plate_a || plate_b) {
    // Two pieces of one plate, or a piece lying in a plate's slab (a corner of a table top the
    // skeleton gave to a leg): their union is a plate no thicker than the plate(s). Otherwise a
    // plate meets a part that is not one (a wing on a body, a leg under a top) or another
    // plate at an angle (a seat and its back): the thickness or the plane changes sharply,
    // whatever Radius(K) says (on a plate it measures the width of the strip an SV sees).
    detail::VoxelMoments u = moments_[a];
    u.add(moments_[b]);
    const auto su = u.principal_sd();
    const double thickest = std::max(plate_a ? sa[2] : 0.0, plate_b ? sb[2] : 0.0);
    const bool flat = is_plate(su) && su[2] <= opt_.plate_union_thickness * thickest;
    // Two plates whose union is as flat are one plate even where their cut is creased (or
    // their skeletons lie on different cycles): the crease is where something else (a leg, a
    // chair's back) joins them along the cut, which the walk's cuts through a seat follow
    // (measured on PSB Chair: 0.198 -> 0.177 at res 80). A plate and a part that is not one
    // keep the crease and loop rules: a plier's flat arms would otherwise all fold into the
    // hinge once it has become a plate.
    if ((creased || other_loop) && !(plate_a && plate_b)) return -1;
    return flat ? 2.0 : -1;  // pieces of one plate: merged before anything else
  }
  if (creased || other_loop) return -1;
  if (!walk_cut(a, b)) return -1;
  const double ra = radius_near(a, cut), rb = radius_near(b, cut);
  if (ra <= 0 || rb <= 0) return -1;
  const double ratio = std::min(ra, rb) / std::max(ra, rb);
  return ratio >= opt_.cut_radius_ratio ? ratio : -1;
}

// Whether one of the input parts now in a protrudes from (or was cut from) one now in b, or
// the other way round. Without parent links every cut counts as one the walk made.
bool CutJustifier::walk_cut(int a, int b) const {
  if (in_.part_parent.empty()) return true;
  auto root = [&](int p) {
    while (merged_into_[p] != p) p = merged_into_[p];
    return p;
  };
  for (int p = 0; p < int(in_.part_parent.size()) && p < in_.num_parts; ++p) {
    const int q = in_.part_parent[p];
    if (q < 0 || q >= in_.num_parts) continue;
    const int rp = root(p), rq = root(q);
    if ((rp == a && rq == b) || (rp == b && rq == a)) return true;
  }
  return false;
}

void CutJustifier::merge(int victim, int target) {
  merged_into_[victim] = target;
  moments_[target].add(moments_[victim]);
  svs_[target].insert(svs_[target].end(), svs_[victim].begin(), svs_[victim].end());
  std::sort(svs_[target].begin(), svs_[target].end());
  svs_[victim].clear();
  // Only the victim's cuts change: each moves to (target, other), joining the target's own cut
  // with that part if there is one; the cut between victim and target disappears. (The sums
  // are of whole numbers, exact in any order.)
  for (auto it = cuts_.begin(); it != cuts_.end();) {
    const auto [a, b] = it->first;
    if (a != victim && b != victim) {
      ++it;
      continue;
    }
    const int other = a == victim ? b : a;
    if (other != target) cuts_[{std::min(other, target), std::max(other, target)}].add(it->second);
    it = cuts_.erase(it);
  }
  // A score reads the two sides' moments, SVs and parent links (walk_cut): of the parts left,
  // only the target's changed, so only its cuts are scored again. The other pairs keep their
  // scores: their sides, and which input parts now lie in them, are as before.
  for (auto& [key, cut] : cuts_)
    if (key.first == target || key.second == target) cut.score.reset();
}

}  // namespace

std::vector<PartMerge> plan_unjustified_cut_merges(const CutJustificationInput& input,
                                                   const CutJustificationOptions& options) {
  if (!input.solid || !input.part_of_cell || !input.sv_positions || !input.sv_radius || !input.sv_adjacency)
    throw InvalidInputError("plan_unjustified_cut_merges: missing input");
  if (input.part_of_cell->size() != input.solid->geometry.size())
    throw InvalidInputError("plan_unjustified_cut_merges: part labels do not match the grid");
  if (input.object_voxels && input.object_voxels->dims() != input.solid->geometry.dims)
    throw InvalidInputError("plan_unjustified_cut_merges: the object voxels are of a grid of other dimensions");
  CutJustifier j(input, options);
  return j.run();
}

}  // namespace skelform
