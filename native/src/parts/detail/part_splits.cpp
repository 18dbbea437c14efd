// Stage 6 (§4.4), Step 2.C of the decomposition (detail/decomposer.h): protruding parts cut at
// their turning points, and (a Skelform addition, docs/algorithms.md "Cut justification") every
// part's skeleton cut where its radius steps.
#include <algorithm>
#include <cmath>
#include <vector>

#include "decomposer.h"
#include "voxel_moments.h"

namespace skelform {
namespace detail {

// Step 2.C: protruding parts split at their turning points (never into a piece shorter than
// min_split_svs SVs).
void Decomposer::split_turning_points() {
  if (!opt_.split_at_turning_points) return;
  const int np = int(parts_.size());
  auto median_radius = [&](const std::vector<int>& svs) {
    std::vector<double> r;
    for (int s : svs) r.push_back(radius_[s]);
    return detail::median_of(r);
  };
  for (int p = 0; p < np; ++p) {
    if (parts_[p].is_base) continue;
    // Choice: Step 2.C cuts limbs ("legs can be decomposed by analysing the curvature"); a
    // protruding part about as thick as its parent (a wrist below a palm, a thick neck) is
    // body, and its bends are not joints.
    const int par = parts_[p].parent;
    if (par >= 0 && opt_.split_max_radius_ratio > 0) {
      const std::vector<int> psv = parts_[par].is_base ? skeleton_svs_of(par) : parts_[par].polyline;
      if (!psv.empty() && median_radius(parts_[p].polyline) > opt_.split_max_radius_ratio * median_radius(psv))
        continue;
    }
    std::vector<int> cuts = parts_[p].turning;
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    const std::vector<int> pl = parts_[p].polyline;
    const int len = int(pl.size());
    std::vector<int> kept;
    int prev = 0;
    for (int c : cuts) {
      // Piece [prev, c) before the cut, [c, ...) after: the turning point starts the next piece.
      if (c - prev >= opt_.min_split_svs && len - c >= opt_.min_split_svs) {
        kept.push_back(c);
        prev = c;
      }
    }
    if (kept.empty()) continue;
    int current = p;
    int start = 0;
    std::vector<int> first_piece;
    for (std::size_t ci = 0; ci <= kept.size(); ++ci) {
      const int end = ci < kept.size() ? kept[ci] : len;
      if (ci == 0) {
        first_piece.assign(pl.begin(), pl.begin() + end);
      } else {
        const int q = int(parts_.size());
        parts_.push_back(Part{});
        parts_[q].parent = current;
        parts_[q].turning_piece = true;
        parts_[q].polyline.assign(pl.begin() + start, pl.begin() + end);
        for (int i = start; i < end; ++i) owner_[pl[i]] = q;
        // Invalidated SVs owned by p beyond the piece are none: they lie at p's root.
        current = q;
      }
      start = end;
    }
    parts_[p].polyline = first_piece;
    parts_[p].turning.clear();
  }
}

// Skelform addition (docs/algorithms.md "Cut justification"): a part's skeleton is also cut
// where its radius steps, Radius(K) of the run of SVs on one side at least radius_step_ratio x
// the other's (and min_radius_jump voxels apart). Step 2.B finds a radius jump only near the
// parent skeleton; a table leg whose skeleton runs on into the top's, or a handle on the
// skeleton loop of a mug, steps far from any joint. Pieces are never shorter than
// min_split_svs (at least 3) SVs; each piece cut off is searched again.
void Decomposer::split_radius_steps() {
  if (!opt_.split_at_radius_steps) return;
  // Voxel moments per SV (of the voxels that see it): a part that is clearly a plate (thinnest
  // spread at most step_plate_ratio x the middle one) is not cut, as Radius(K) on a plate
  // measures the width of the strip an SV sees (a tapering wing), not a thickness. Stricter
  // than plate_thickness_ratio: a table top's quarter with its leg still has to be cut.
  const std::vector<detail::VoxelMoments>& sv_moments = sv_voxel_moments();
  for (int p = 0; p < int(parts_.size()); ++p) {
    progress_.check_cancel();
    const auto& pl = parts_[p].polyline;
    detail::VoxelMoments m;
    for (int s : pl) m.add(sv_moments[s]);
    if (detail::is_plate(m.principal_sd(), opt_.step_plate_ratio)) continue;
    if (pl.size() >= 4 && pl.front() == pl.back() && parts_[p].is_base)
      split_closed_polyline(p);
    else
      for (int guard = 0; guard < 8 && split_open_polyline(p) >= 0; ++guard) {
      }
  }
}

// Voxel moments per SV, of the voxels that see it.
const std::vector<detail::VoxelMoments>& Decomposer::sv_voxel_moments() const {
  // The voxel -> SV field does not change after Step 1: one sweep serves every caller.
  if (sv_moments_.size() != std::size_t(n_)) {
    sv_moments_.assign(n_, {});
    for_each_object_voxel([&](std::size_t c, const Voxel& v) {
      const int s = (*voxel_sv_ptr_)[c];
      if (s >= 0) sv_moments_[s].add(v);
    });
  }
  return sv_moments_;
}

// One cut of an open polyline at its strongest radius step; returns the new part or -1.
// Protruding parts keep the piece nearest their parent; a base keeps its thicker piece.
int Decomposer::split_open_polyline(int p) {
  const std::vector<int> pl = parts_[p].polyline;
  const int len = int(pl.size());
  const int w = std::max(3, opt_.min_split_svs);
  if (len < 2 * w) return -1;
  auto run_median = [&](int from, int to) {
    std::vector<double> r;
    for (int i = from; i < to; ++i) r.push_back(radius_[pl[i]]);
    return detail::median_of(r);
  };
  int best = -1;
  double best_ratio = opt_.radius_step_ratio;
  for (int i = w; i <= len - w; ++i) {
    const double in = run_median(i - w, i), out = run_median(i, i + w);
    const double lo = std::min(in, out), hi = std::max(in, out);
    if (lo <= 0 || hi - lo < opt_.min_radius_jump) continue;
    if (hi / lo >= best_ratio) {
      best_ratio = hi / lo + 1e-12;  // strict: the first of equal steps wins
      best = i;
    }
  }
  if (best < 0) return -1;
  bool keep_front = true;
  if (parts_[p].is_base) keep_front = run_median(0, best) >= run_median(best, len);
  const int q = int(parts_.size());
  parts_.push_back(Part{});
  Part& piece = parts_[q];
  piece.parent = p;
  std::vector<int> kept_turning, piece_turning;
  if (keep_front) {
    piece.polyline.assign(pl.begin() + best, pl.end());
    for (int t : parts_[p].turning) (t < best ? kept_turning : piece_turning).push_back(t < best ? t : t - best);
    parts_[p].polyline.assign(pl.begin(), pl.begin() + best);
  } else {
    piece.polyline.assign(pl.rbegin() + (len - best), pl.rend());  // outward from the cut
    for (int t : parts_[p].turning)
      (t >= best ? kept_turning : piece_turning).push_back(t >= best ? t - best : best - 1 - t);
    parts_[p].polyline.assign(pl.begin() + best, pl.end());
  }
  for (int s : piece.polyline) owner_[s] = q;
  parts_[p].turning = kept_turning;
  parts_[q].turning = piece_turning;
  return q;
}

// A base whose skeleton is one closed loop (a mug: the body's axis and the handle close a
// cycle): the runs of the loop thinner than the geometric mean of its thickest and thinnest
// (median-smoothed) radius become parts of their own.
void Decomposer::split_closed_polyline(int p) {
  std::vector<int> loop = parts_[p].polyline;
  loop.pop_back();  // front == back
  const int len = int(loop.size());
  const int w = std::max(3, opt_.min_split_svs);
  if (len < 3 * w) return;
  std::vector<double> smooth(len);
  for (int i = 0; i < len; ++i) {
    std::vector<double> r;
    for (int k = -w / 2; k <= w / 2; ++k) r.push_back(radius_[loop[((i + k) % len + len) % len]]);
    smooth[i] = detail::median_of(r);
  }
  const double hi = *std::max_element(smooth.begin(), smooth.end());
  const double lo = *std::min_element(smooth.begin(), smooth.end());
  if (lo <= 0 || hi / lo < opt_.radius_step_ratio || hi - lo < opt_.min_radius_jump) return;
  const double threshold = std::sqrt(hi * lo);
  // Start the walk at the thickest SV so that no thin run wraps around the start.
  const int start = int(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  std::vector<int> kept;
  std::vector<int> run;
  auto close_run = [&] {
    if (int(run.size()) >= w) {
      const int q = int(parts_.size());
      parts_.push_back(Part{});
      parts_[q].parent = p;
      parts_[q].polyline = run;
      for (int s : run) owner_[s] = q;
    } else {
      kept.insert(kept.end(), run.begin(), run.end());
    }
    run.clear();
  };
  for (int k = 0; k < len; ++k) {
    const int i = (start + k) % len;
    if (smooth[i] < threshold) {
      run.push_back(loop[i]);
    } else {
      close_run();
      kept.push_back(loop[i]);
    }
  }
  close_run();
  parts_[p].polyline = kept;
}

}  // namespace detail
}  // namespace skelform
