// Stage 8 (§3.2.3.3, §3.3): coarse-to-fine d-cylinder approximation from the shape descriptor.
//
// Start (Fig. 3.6a-b): one d-cylinder per part, its ellipses at the part's first and last
// slice (placed at the part's extent x_min / x_max so the proxy is as long as the part), radii
// from the body measurements there. Step (Fig. 3.6c): over ALL parts, the slice with maximum
// E = w1 psi1 + w2 psi2 + w3 psi3 (Eq. 3.5) strictly inside a d-cylinder becomes a split point;
// that d-cylinder is replaced by two sharing a ring at the slice. Repeat until the budget is met,
// the total error (mean E) is below the tolerance, or no d-cylinder can be split.
//
// The distortion terms (Eq. 3.1-3.5) are detail/distortion.cpp's; the other steps live in
// detail/ too (detail/fit_state.h lists them). This file starts the fit, runs the
// coarse-to-fine splits and turns the fitted parts into the thumbnail.
#include "skelform/thumbnail/fit_thumbnail.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "detail/budget_units.h"
#include "detail/distortion.h"
#include "detail/fit_state.h"
#include "detail/ring_fit.h"
#include "detail/rounded_ends.h"
#include "skelform/core/errors.h"
#include "skelform/io/compact_number.h"
#include "skelform/thumbnail/ellipse_measurements.h"

namespace skelform {

namespace {

using namespace detail;

std::array<double, 3> validate_weights(const std::array<double, 3>& w) {
  double sum = 0;
  for (double v : w) {
    if (!std::isfinite(v) || v < 0.0)
      throw InvalidInputError(
          "fit weights must be finite and non-negative (w1 surface, w2 location, w3 volume; default 1/3 each)");
    sum += v;
  }
  if (!(sum > 0.0)) throw InvalidInputError("fit weights must not all be zero (default 1/3 each)");
  return {w[0] / sum, w[1] / sum, w[2] / sum};
}

// Checks the options; returns the weights normalised to sum 1.
std::array<double, 3> validate_fit_options(const ThumbnailFitOptions& options) {
  if (options.budget <= 0)
    throw InvalidInputError("budget must be a positive number of d-cylinders, got " + std::to_string(options.budget));
  const std::array<double, 3> w = validate_weights(options.weights);
  if (!std::isfinite(options.tolerance) || options.tolerance < 0.0)
    throw InvalidInputError("fit tolerance must be finite and >= 0");
  return w;
}

// Every unit's fit state (one d-cylinder from its first to its last slice), its volume, and
// the normalisers of the distortion terms over all units.
struct FitStart {
  std::vector<PartState> all;
  std::vector<double> volume;
  Normalisers nm;
};

FitStart start_fit(const std::vector<const PartShape*>& measurable, double voxel_size) {
  FitStart out;
  out.all.resize(measurable.size());
  out.volume.assign(measurable.size(), 0.0);
  double max_radius = 0, max_center = 0, max_slice = 0;
  for (std::size_t p = 0; p < measurable.size(); ++p) {
    PartState& st = out.all[p];
    st.shape = measurable[p];
    const auto& sl = st.shape->slices;
    const int n = int(sl.size());
    for (int i = 0; i < n; ++i) {
      const auto r = ellipse_radii_from_measurements(sl[std::size_t(i)].rw, sl[std::size_t(i)].rh);
      st.slices.push_back({sl[std::size_t(i)].x, sl[std::size_t(i)].cy, sl[std::size_t(i)].cz, r[0], r[1]});
      st.ring_x.push_back(sl[std::size_t(i)].x);
      max_radius = std::max({max_radius, r[0], r[1]});
      max_slice = std::max(max_slice, 4.0 * r[0] * r[1]);
    }
    out.volume[p] = slice_volume(*st.shape);
    st.ring_x.front() = st.shape->x_min;
    if (n > 1) st.ring_x.back() = st.shape->x_max;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        max_center = std::max(max_center, std::hypot(st.slices[std::size_t(i)].cy - st.slices[std::size_t(j)].cy,
                                                     st.slices[std::size_t(i)].cz - st.slices[std::size_t(j)].cz));
    st.rings = {0, n - 1};
    st.err.assign(std::size_t(n), SliceDistortion{});
  }
  const double tiny = 1e-12;
  out.nm.n1 = std::max(max_radius, tiny);
  out.nm.n2 = std::max({max_center, 0.25 * max_radius, 2.0 * voxel_size, tiny});
  out.nm.n3 = std::max(2.0 * max_slice, tiny);
  return out;
}

// Every unit's fit state; choose_budget_units has already brought the units within the
// budget. The descriptor's parts without slices go to `dropped` (part ids).
std::vector<PartState*> fit_states(FitStart& start, const ShapeDescriptor& shape, std::vector<int>& dropped) {
  for (const auto& p : shape.parts)
    if (p.slices.empty()) dropped.push_back(p.id);
  std::vector<PartState*> parts;
  for (auto& st : start.all) parts.push_back(&st);
  std::sort(dropped.begin(), dropped.end());
  dropped.erase(std::unique(dropped.begin(), dropped.end()), dropped.end());
  return parts;
}

// Coarse-to-fine (Fig. 3.6c): while the budget allows and the mean error is above the
// tolerance, the interior slice of maximum E over all d-cylinders becomes a ring. A slice of a
// dome (a capped end's slices beyond its ring) is a candidate too: it becomes the new end ring,
// a d-cylinder from the old one to it, and the dome shrinks to the rest of the cap (none when
// the slice is the end slice, whose ring sits at the extent). Returns the number of splits.
int split_until_budget(const std::vector<PartState*>& parts, std::size_t total_slices,
                       const ThumbnailFitOptions& options, RingRadii select_mode, const Normalisers& nm,
                       const std::array<double, 3>& w) {
  int splits = 0;
  int count = int(parts.size());
  while (count < options.budget) {
    if (mean_error(parts, total_slices) < options.tolerance) break;
    // Global argmax over every interior slice of every d-cylinder (ties: first part, first slice).
    double best = 0.0;
    PartState* best_part = nullptr;
    int best_slice = -1;
    for (PartState* st : parts) {
      auto consider = [&](int j) {
        if (st->err[std::size_t(j)].error > best) {
          best = st->err[std::size_t(j)].error;
          best_part = st;
          best_slice = j;
        }
      };
      const auto [a0, a1] = cap_slices(*st, 0);
      // Not the end slice itself: its ring would sit at the extent and leave a flat end.
      for (int j = a0 + 1; j < a1; ++j) consider(j);
      for (std::size_t r = 0; r + 1 < st->rings.size(); ++r)
        for (int j = st->rings[r] + 1; j < st->rings[r + 1]; ++j) consider(j);
      const auto [b0, b1] = cap_slices(*st, 1);
      for (int j = b0; j + 1 < b1; ++j) consider(j);
    }
    if (best_part == nullptr) break;  // nothing left to split
    auto it = std::upper_bound(best_part->rings.begin(), best_part->rings.end(), best_slice);
    best_part->rings.insert(it, best_slice);
    evaluate_part(*best_part, select_mode, nm, w);  // least-squares rings move with every split of their part
    ++count;
    ++splits;
  }
  return splits;
}

// The thumbnail part of a fitted unit: its frame and one ring per ring slice.
ThumbnailPart thumbnail_part(const PartState& st) {
  ThumbnailPart tp;
  tp.id = st.shape->id;
  tp.color = st.shape->color;
  tp.frame = st.shape->frame;
  for (std::size_t k = 0; k < st.rings.size(); ++k) {
    const RingShape& r = st.ring_shapes[k];
    tp.rings.push_back({st.ring_pos[k], r.cy, r.cz, r.alpha, r.beta});
  }
  if (tp.rings.size() == 1) tp.rings.push_back(tp.rings.front());  // single slice: still one d-cylinder
  // No pair of rings crosses more than the slices at its two rings do (docs/thumbnails.md, "No
  // twisted sheets"): the two semi-axes are fitted apart (ring_fit.cpp), so where a part is
  // nearly round the least-squares rings swapped their long axis against their slices — PSB
  // Teddy 161's leg had rings 1.2 : 1 along Y, 1.26 : 1 along Z, 2.5 : 1 along Y over slices
  // 1.17 Y, 1.08 Z, 1.85 Y, a folded fin. 5 % under the bound: quantizing the radii afterwards
  // moves a twist by up to quantum / radius.
  std::vector<double> max_twist;
  for (std::size_t k = 0; k + 1 < st.rings.size(); ++k) {
    const SliceGeom& a = st.slices[std::size_t(st.rings[k])];
    const SliceGeom& b = st.slices[std::size_t(st.rings[k + 1])];
    const double data = ring_twist(Ring{0, 0, 0, a.a, a.b}, Ring{0, 0, 0, b.a, b.b});
    max_twist.push_back(0.95 * std::min(kMaxRingTwist, data));
  }
  bound_ring_twist(tp.rings, max_twist);
  // Caps: the dome from the end ring (where keep_rings_inside_part_box left it) to the tip.
  for (int end = 0; end < 2; ++end) {
    const RoundedEnd& e = st.ends[std::size_t(end)];
    if (!e.capped) continue;
    const double x = end == 0 ? tp.rings.front().x : tp.rings.back().x;
    tp.caps[std::size_t(end)] = std::max(0.0, end == 0 ? x - e.x_tip : e.x_tip - x);
  }
  if (st.slices.size() == 1) {
    tp.rings[0].x = st.shape->x_min;
    tp.rings[1].x = st.shape->x_max;
  }
  // The thumbnail format requires ascending ring x. Ring positions come from the slices and
  // the part's extent; a descriptor whose extent does not enclose its slices (read from a
  // damaged or hand-edited shape.json; found by fuzzing) must not yield a thumbnail that our
  // own reader then rejects. Quantizing afterwards is monotone, so the order survives it.
  for (std::size_t k = 1; k < tp.rings.size(); ++k) tp.rings[k].x = std::max(tp.rings[k].x, tp.rings[k - 1].x);
  return tp;
}

}  // namespace

FitResult fit_thumbnail(const ShapeDescriptor& shape, const ThumbnailFitOptions& options) {
  const std::array<double, 3> w = validate_fit_options(options);
  FitResult result;
  BudgetUnits chosen;  // the units' merged shapes live in it until the fit is done
  choose_budget_units(shape, options, chosen);
  const std::vector<const PartShape*>& measurable = chosen.units;
  const std::vector<int>& left_out = chosen.dropped;
  result.merged_parts = chosen.merged_parts;

  FitStart start = start_fit(measurable, shape.voxel_size);
  result.thumbnail.budget = options.budget;
  const std::vector<PartState*> parts = fit_states(start, shape, result.thumbnail.dropped_parts);
  result.thumbnail.dropped_parts.insert(result.thumbnail.dropped_parts.end(), left_out.begin(), left_out.end());
  std::sort(result.thumbnail.dropped_parts.begin(), result.thumbnail.dropped_parts.end());
  result.thumbnail.dropped_parts.erase(
      std::unique(result.thumbnail.dropped_parts.begin(), result.thumbnail.dropped_parts.end()),
      result.thumbnail.dropped_parts.end());

  // Split selection uses the measured ring radii (the dissertation's d-cylinders, Fig. 3.6);
  // the requested ring radii are solved once the rings are placed. Selecting with least-squares
  // rings instead concentrates E at the two tip slices of every rounded part, so the budget went
  // to splits one slice from the tips (docs/thumbnails.md).
  const RingRadii select_mode = RingRadii::Measured;
  if (options.ring_radii == RingRadii::LeastSquares && options.continue_joint_ends)
    continue_joint_ends_into_parents(parts, shape.voxel_size);
  set_box_margins(parts);
  // Rounded free ends only with least-squares rings: ring_radii = Measured stays the
  // dissertation's d-cylinders as written (§3.2.3.3), selection included.
  if (options.ring_radii == RingRadii::LeastSquares) find_rounded_free_ends(parts, shape.voxel_size);
  std::size_t total_slices = 0;
  for (PartState* st : parts) {
    evaluate_part(*st, select_mode, start.nm, w);
    total_slices += st->slices.size();
  }
  result.splits = split_until_budget(parts, total_slices, options, select_mode, start.nm, w);
  if (select_mode != options.ring_radii)
    for (PartState* st : parts) evaluate_part(*st, options.ring_radii, start.nm, w);
  result.total_error = mean_error(parts, total_slices);
  // After the error: it measures the fit to the part's own slices, this only tucks a joint end in.
  if (options.ring_radii == RingRadii::LeastSquares && options.pull_flat_ends)
    pull_flat_ends_inside(parts, shape, shape.voxel_size);
  if (options.ring_radii == RingRadii::LeastSquares)
    keep_joint_ends_inside_parents(parts, shape.voxel_size, options);
  for (PartState* st : parts) {
    for (const auto& e : st->err) result.max_error = std::max(result.max_error, e.error);
    result.slice_errors.push_back(st->err);
    result.thumbnail.parts.push_back(thumbnail_part(*st));
  }
  std::sort(result.thumbnail.parts.begin(), result.thumbnail.parts.end(),
            [](const ThumbnailPart& a, const ThumbnailPart& b) { return a.id < b.id; });
  // Thumbnail numbers: one decimal digit coarser than the shape descriptor (lengths to
  // 1e-4..1e-3 of the model size, i.e. <= 0.08 voxel at resolution 80; rotation entries to
  // 3 decimals, <= 0.06 degrees), which keeps thumb_<B>.json small while staying far below
  // what a thumbnail can show.
  const double q = shape.quantum > 0 ? shape.quantum * 10.0 : 1e-4;
  quantize_thumbnail(result.thumbnail, decimal_quantum(q, 0));
  return result;
}

}  // namespace skelform
