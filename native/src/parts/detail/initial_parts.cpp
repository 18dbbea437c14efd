// Stage 6 (§4.4), Steps 1 and 2.A of the decomposition (detail/decomposer.h): the SV graph,
// every object voxel to its nearest visible SV (Eq. 4.2), Radius(K) per SV (Eq. 4.4), the
// initial parts' sizes and centres, and the base part (Eq. 4.5, path distances of Eq. 4.6).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <vector>

#include "decomposer.h"
#include "skelform/core/vec3.h"

namespace skelform {
namespace detail {

void Decomposer::build_graph() {
  adj_.assign(n_, {});
  auto add = [&](int a, int b) {
    if (a == b || a < 0 || b < 0 || a >= n_ || b >= n_) return;
    for (auto& e : adj_[a])
      if (e.first == b) return;
    const double w = dist(sk_.positions[a], sk_.positions[b]);
    adj_[a].push_back({b, w});
    adj_[b].push_back({a, w});
  };
  for (const auto& e : sk_.edges) add(e.first, e.second);
  for (const auto& g : sk_.groups)
    for (std::size_t i = 1; i < g.svs.size(); ++i) add(g.svs[i - 1], g.svs[i]);
  for (auto& a : adj_) std::sort(a.begin(), a.end());
  groups_of_sv_.assign(n_, {});
  for (int g = 0; g < int(sk_.groups.size()); ++g)
    for (int s : sk_.groups[g].svs)
      if (s >= 0 && s < n_ && (groups_of_sv_[s].empty() || groups_of_sv_[s].back() != g)) groups_of_sv_[s].push_back(g);
  for (auto& v : groups_of_sv_) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  comp_of_sv_.assign(n_, -1);
  int c = 0;
  for (int s = 0; s < n_; ++s) {
    if (comp_of_sv_[s] >= 0) continue;
    std::vector<int> stack{s};
    comp_of_sv_[s] = c;
    while (!stack.empty()) {
      int u = stack.back();
      stack.pop_back();
      for (auto& e : adj_[u])
        if (comp_of_sv_[e.first] < 0) {
          comp_of_sv_[e.first] = c;
          stack.push_back(e.first);
        }
    }
    ++c;
  }
}

// Step 1: nearest visible SV of every object voxel.
void Decomposer::assign_voxels_to_svs() {
  const GridGeometry& g = solid_.geometry;
  // The caller's field is used in place when it needs no repair (grid-sized copies are
  // expensive at 256^3). Only its object voxels count: no step reads it at the background.
  if (surface_.voxel_sv.size() == g.size()) {
    bool clean = true;
    for (std::size_t i = 0; i < object_.size() && clean; ++i) {
      const int32_t s = surface_.voxel_sv[object_.cells()[i]];
      clean = s >= 0 && s < n_;
    }
    if (clean) {
      voxel_sv_ptr_ = &surface_.voxel_sv;
      return;
    }
    own_voxel_sv_ = surface_.voxel_sv;
  } else {
    SurfaceRadiiOptions ro;
    own_voxel_sv_ = nearest_visible_sv_field(solid_, sk_.positions, true, ro, progress_).sv;
  }
  voxel_sv_ptr_ = &own_voxel_sv_;
  std::vector<int32_t>& voxel_sv_ = own_voxel_sv_;
  bool missing = false;
  for_each_object_voxel([&](std::size_t c, const Voxel&) {
    if (voxel_sv_[c] >= n_) voxel_sv_[c] = -1;
    missing |= voxel_sv_[c] < 0;
  });
  // Choice: voxels without a visible SV take their first labelled 26-neighbour's SV,
  // breadth first from the labelled voxels in linear order (deterministic).
  if (!missing) return;
  const auto& offs = neighbour_offsets_26();
  // The queue starts with the labelled voxels next to a missing one, in linear order: the
  // others would hand nothing on (missing voxels only become fewer), so the fill is the same as
  // from every labelled voxel, without queueing the whole solid.
  std::deque<std::size_t> q;
  for_each_object_voxel([&](std::size_t c, const Voxel& v) {
    if (voxel_sv_[c] < 0) return;
    for (const Voxel& d : offs) {
      const int x = v[0] + d[0], y = v[1] + d[1], z = v[2] + d[2];
      if (!g.contains(x, y, z)) continue;
      const std::size_t nc = g.index(x, y, z);
      if (solid_.cells[nc] && voxel_sv_[nc] < 0) {
        q.push_back(c);
        break;
      }
    }
  });
  while (!q.empty()) {
    const std::size_t c = q.front();
    q.pop_front();
    const Voxel v = g.voxel(c);
    for (const Voxel& d : offs) {
      const int x = v[0] + d[0], y = v[1] + d[1], z = v[2] + d[2];
      if (!g.contains(x, y, z)) continue;
      const std::size_t nc = g.index(x, y, z);
      if (!solid_.cells[nc] || voxel_sv_[nc] >= 0) continue;
      voxel_sv_[nc] = voxel_sv_[c];
      q.push_back(nc);
    }
  }
}

// Radius(K) per SV (Eq. 4.4); SVs with an empty List(K) (inner SVs near joints, whose surface
// voxels all see a nearer SV) take the mean of their valued graph neighbours, breadth first.
void Decomposer::smooth_radii() {
  radius_.assign(n_, -1.0);
  std::deque<int> q;
  for (int s = 0; s < n_; ++s) {
    if (s < int(surface_.sv_radius.size()) && s < int(surface_.sv_surface_count.size()) &&
        surface_.sv_surface_count[s] > 0) {
      radius_[s] = surface_.sv_radius[s];
      q.push_back(s);
    }
  }
  if (q.empty()) {
    std::fill(radius_.begin(), radius_.end(), 1.0);
    return;
  }
  while (!q.empty()) {
    const int s = q.front();
    q.pop_front();
    for (auto& e : adj_[s]) {
      const int t = e.first;
      if (radius_[t] >= 0) continue;
      double sum = 0;
      int cnt = 0;
      for (auto& f : adj_[t])
        if (radius_[f.first] >= 0) {
          sum += radius_[f.first];
          ++cnt;
        }
      radius_[t] = sum / cnt;
      q.push_back(t);
    }
  }
  for (double& r : radius_)
    if (r < 0) r = 1.0;  // a component without any surface voxel (cannot happen for a thinned solid)
}

// Initial parts (Step 1): every group's voxel count and centre of mass (voxels of joint SVs
// count for no group), and the model's centre of mass over all `total` object voxels.
void Decomposer::measure_groups(int64_t total) {
  const int ng = int(sk_.groups.size());
  group_size_.assign(ng, 0);
  group_centre_.assign(ng, {0, 0, 0});
  std::vector<int> single_group(n_, -1);
  for (int s = 0; s < n_; ++s)
    if (groups_of_sv_[s].size() == 1) single_group[s] = groups_of_sv_[s][0];
  double cx = 0, cy = 0, cz = 0;
  std::vector<std::array<double, 3>> acc(ng, {0, 0, 0});
  for_each_object_voxel([&](std::size_t c, const Voxel& v) {
    cx += v[0];
    cy += v[1];
    cz += v[2];
    const int s = (*voxel_sv_ptr_)[c];
    const int gr = s >= 0 ? single_group[s] : -1;
    if (gr < 0) return;
    ++group_size_[gr];
    acc[gr][0] += v[0];
    acc[gr][1] += v[1];
    acc[gr][2] += v[2];
  });
  model_centre_ = {cx / double(total), cy / double(total), cz / double(total)};
  for (int gr = 0; gr < ng; ++gr) {
    if (group_size_[gr] > 0) {
      group_centre_[gr] = {acc[gr][0] / group_size_[gr], acc[gr][1] / group_size_[gr], acc[gr][2] / group_size_[gr]};
    } else {
      // No voxel of its own (all on joints): the centre of its SVs.
      std::array<double, 3> m{0, 0, 0};
      for (int s : sk_.groups[gr].svs)
        for (int a = 0; a < 3; ++a) m[a] += sk_.positions[s][a];
      const double k = std::max<std::size_t>(1, sk_.groups[gr].svs.size());
      group_centre_[gr] = {m[0] / k, m[1] / k, m[2] / k};
    }
  }
}

// Step 2.A, Eq. 4.5: rho(P_i) = d_E(cen(P_i), cen(P)) s(P_i) + sum_j d_P(mid(P_i), mid(P_j)) s(P_j).
int Decomposer::choose_base(const std::vector<int>& comp_groups) const {
  if (comp_groups.size() == 1) return comp_groups[0];
  std::vector<int> mid(comp_groups.size(), -1);
  for (std::size_t a = 0; a < comp_groups.size(); ++a) {
    const int g = comp_groups[a];
    const auto& c = group_centre_[g];
    double best = kInf;
    for (int s : sk_.groups[g].svs) {
      const Voxel& p = sk_.positions[s];
      const double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < best) {  // strict: lowest position in the group wins ties
        best = d;
        mid[a] = s;
      }
    }
  }
  int best_g = comp_groups[0];
  double best_rho = kInf;
  for (std::size_t a = 0; a < comp_groups.size(); ++a) {
    const int g = comp_groups[a];
    const auto& c = group_centre_[g];
    const double de = std::sqrt((c[0] - model_centre_[0]) * (c[0] - model_centre_[0]) +
                                (c[1] - model_centre_[1]) * (c[1] - model_centre_[1]) +
                                (c[2] - model_centre_[2]) * (c[2] - model_centre_[2]));
    double rho = de * double(group_size_[g]);
    const std::vector<double> d = detail::shortest_paths(adj_, mid[a]).distance;
    for (std::size_t b = 0; b < comp_groups.size(); ++b) {
      if (b == a) continue;
      const double dp = d[mid[b]];
      if (std::isfinite(dp)) rho += dp * double(group_size_[comp_groups[b]]);
    }
    if (rho < best_rho) {  // strict: ties go to the lowest group index
      best_rho = rho;
      best_g = g;
    }
  }
  return best_g;
}

}  // namespace detail
}  // namespace skelform
