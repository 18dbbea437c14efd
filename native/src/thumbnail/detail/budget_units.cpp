// Stage 8 (§3.2.3.3 and beyond the text): the units the fit starts from under a budget below
// the number of parts: whole limbs (ShapeDescriptor::limbs), then the least visible units merged
// into their parent, shared with a neighbour or dropped.
#include "budget_units.h"

#include "rounded_ends.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "skelform/core/errors.h"
#include "skelform/thumbnail/ellipse_measurements.h"
#include "skelform/thumbnail/merge_part_shapes.h"

namespace skelform {
namespace detail {

// Below-budget handling (fit_thumbnail): which units the fit starts from.
constexpr double kMaxLimbVolumeRatio = 1.5;
constexpr double kMaxMergeVolumeRatio = 1.25;
constexpr double kMaxShareVolumeRatio = 2.0;  // a share with a neighbour (share_with_neighbour)
// A shared d-cylinder's least share of its volume inside the source (share_with_neighbour): two
// tentacles of PSB Octopus 121 side by side share one 0.57 inside; with 0.6 it dropped two
// (smallest-part coverage at 7 0.03, Draco's 0.04; 0.30 with 0.55). The gap test and the
// coverage of both keep bars across empty space out (docs/thumbnails.md, "What a budget keeps").
constexpr double kMinShareInside = 0.55;
// A merge or share must cover the unit folded in: at least this share of what its own
// d-cylinder covers of it (covered_share). PSB Ant 81's leg merged into the abdomen's unit kept
// 0.003 of its volume covered, so the leg was gone though listed as merged. With 0.3 Ant 81's
// smallest-part coverage at 7 was 0.00, with 0.7 FourLeg 381 dropped a leg (0.10 against 0.19).
constexpr double kMinGuestCoverage = 0.5;
// ... and no run of its cross-sections with under kMinSectionInside of their area inside the
// source may span more than kMaxShareGap of its length: two tubes on one line with a gap between
// them have a run of empty sections across the gap, two tentacles in a V or two legs side by
// side have some of both in nearly every section.
constexpr double kMinSectionInside = 0.1;
constexpr double kMaxShareGap = 0.2;
// A neighbour to share with is any other unit but a body (a part without a parent) over this
// many times the unit's area: a tentacle shared with the octopus head bends the head's
// d-cylinder towards it (Octopus 121 at 7 with 5x: IoU 0.65 -> 0.49; with 2x PSB Ant 85's legs
// found no neighbour, smallest-part coverage 0.15 -> 0.002).
constexpr double kMaxShareBodyAreaRatio = 3.0;
// A unit that nothing can cover is dropped only when no unit of up to this many times its area
// can be merged into its parent instead (merge_instead_of_drop): the documented order never
// leaves out a part over twice the area of one kept, and a merge leaves nothing out.
constexpr double kMergeInsteadAreaRatio = 2.0;
// ... and only when the merge's one d-cylinder keeps this share of its volume inside the source
// (share_inside_source): PSB Chair 105's back leg merged into the back post it continues keeps
// 0.68 (the sibling shares' 0.7 would refuse it), PSB Ant 85's antenna merged into the round
// head 0.57 (the head became a tube: IoU at 7 0.58 -> 0.49 without this bound).
constexpr double kMinMergeInsteadInside = 0.6;

double slice_volume(const PartShape& p) {
  const int n = int(p.slices.size());
  if (n == 0) return 0.0;
  const double h = (p.x_max - p.x_min) / n;
  double v = 0;
  for (const auto& sl : p.slices) {
    const auto r = ellipse_radii_from_measurements(sl.rw, sl.rh);
    v += M_PI * r[0] * r[1] * h;
  }
  return v;
}

namespace {

// The part ids a unit stands for: a limb's or a merge's members, else its own id.
std::vector<int> ids_of(const PartShape* p) { return p->members.empty() ? std::vector<int>{p->id} : p->members; }

bool contains(const std::vector<int>& ids, int id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }

// Whether world point p lies in part `part`'s slices as elliptic discs (slice i spans
// [x_min + i h, x_min + (i + 1) h], h = extent / slices), each widened by `margin`.
bool in_slice_discs(const std::array<double, 3>& p, const PartShape& part, double margin) {
  const std::size_t n = part.slices.size();
  if (n == 0 || !(part.x_max > part.x_min)) return false;
  const std::array<double, 3> q = to_part_frame(p, part.frame);
  if (q[0] < part.x_min - margin || q[0] > part.x_max + margin) return false;
  const double h = (part.x_max - part.x_min) / double(n);
  const std::size_t i = std::size_t(std::clamp((q[0] - part.x_min) / h, 0.0, double(n - 1)));
  const BodySlice& sl = part.slices[i];
  const auto ab = ellipse_radii_from_measurements(sl.rw, sl.rh);
  const double u = (q[1] - sl.cy) / (ab[0] + margin), v = (q[2] - sl.cz) / (ab[1] + margin);
  return u * u + v * v <= 1.0;
}

// The one d-cylinder a unit gets when the budget is below the number of parts: per ring
// component (semi-axes, centre), the least-squares line over the unit's slices, evaluated at
// both ends of its extent (as the least-squares ring fit places two rings, §3.2.3.3).
struct Frustum {
  double x0 = 0.0, x1 = 0.0;
  std::array<double, 4> lo{}, hi{};  // a, b, cy, cz at x0 and x1
};

Frustum least_squares_frustum(const PartShape& unit) {
  Frustum f;
  f.x0 = unit.x_min;
  f.x1 = unit.x_max;
  const double n = double(unit.slices.size());
  double sx = 0, sxx = 0;
  std::array<double, 4> sv{}, sxv{};
  for (const BodySlice& sl : unit.slices) {
    const auto ab = ellipse_radii_from_measurements(sl.rw, sl.rh);
    const std::array<double, 4> v{ab[0], ab[1], sl.cy, sl.cz};
    sx += sl.x;
    sxx += sl.x * sl.x;
    for (std::size_t c = 0; c < 4; ++c) {
      sv[c] += v[c];
      sxv[c] += sl.x * v[c];
    }
  }
  const double den = n * sxx - sx * sx;
  for (std::size_t c = 0; c < 4; ++c) {
    const double slope = den > 0.0 ? (n * sxv[c] - sx * sv[c]) / den : 0.0;
    const double mean = sv[c] / n, xm = sx / n;
    f.lo[c] = mean + slope * (f.x0 - xm);
    f.hi[c] = mean + slope * (f.x1 - xm);
    if (c < 2) {
      f.lo[c] = std::max(f.lo[c], 0.0);
      f.hi[c] = std::max(f.hi[c], 0.0);
    }
  }
  return f;
}

// Visits kRadial x kAngular points of equal area on the elliptic disc at local x of `frame`
// (semi-axes a, b about (cy, cz)), each with its share of the disc's area (up to pi): f(world
// point, weight).
template <class Visit>
void visit_disc_points(const PartFrame& frame, double x, const std::array<double, 4>& abc, Visit f) {
  constexpr int kRadial = 3, kAngular = 8;
  const double w = abc[0] * abc[1] / (kRadial * kAngular);
  for (int i = 0; i < kRadial; ++i) {
    const double rho = std::sqrt((i + 0.5) / kRadial);
    for (int j = 0; j < kAngular; ++j) {
      const double phi = 2.0 * M_PI * (j + 0.5) / kAngular;
      f(frame.to_world(x, abc[2] + abc[0] * rho * std::cos(phi), abc[3] + abc[1] * rho * std::sin(phi)), w);
    }
  }
}

// The frustum's cross-section (a, b, cy, cz) at t in [0, 1] along it.
std::array<double, 4> frustum_section(const Frustum& f, double t) {
  std::array<double, 4> v{};
  for (std::size_t c = 0; c < 4; ++c) v[c] = (1 - t) * f.lo[c] + t * f.hi[c];
  return v;
}

// How much of a unit's d-cylinder (least_squares_frustum) lies inside the source as the
// descriptor knows it: the union of all parts' slice discs, widened by a voxel, sampled in as
// many cross-sections as the unit has slices. `whole` is the share of its volume, `gap` the
// longest run of consecutive cross-sections with less than kMinSectionInside of their area
// inside, as a share of its length. A d-cylinder shared by two siblings far apart spans
// the empty space between them (two legs side by side: a bar across both; two tubes on one
// line: a section in the gap with nothing inside); through a third part (a neck on one side of
// the thorax, the abdomen on the other) it stays inside. From the descriptor alone, so a re-fit
// needs no mesh.
struct InsideShare {
  double whole = 0.0;
  double gap = 0.0;
};

InsideShare inside_source(const PartShape& unit, const ShapeDescriptor& shape) {
  InsideShare out;
  if (unit.slices.empty()) return out;
  const Frustum f = least_squares_frustum(unit);
  const double margin = std::max(shape.voxel_size, 0.0);
  const int steps = int(unit.slices.size());
  double inside = 0.0, total = 0.0;
  int run = 0, longest_run = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = (k + 0.5) / steps;
    double section_in = 0.0, section = 0.0;
    visit_disc_points(unit.frame, (1 - t) * f.x0 + t * f.x1, frustum_section(f, t),
                      [&](const std::array<double, 3>& p, double w) {
                        bool in = false;
                        for (const PartShape& part : shape.parts) in = in || in_slice_discs(p, part, margin);
                        section += w;
                        if (in) section_in += w;
                      });
    inside += section_in;
    total += section;
    run = section_in < kMinSectionInside * section ? run + 1 : 0;
    longest_run = std::max(longest_run, run);
  }
  out.whole = total > 0.0 ? inside / total : 0.0;
  out.gap = double(longest_run) / steps;
  return out;
}

double share_inside_source(const PartShape& unit, const ShapeDescriptor& shape) {
  return inside_source(unit, shape).whole;
}

// Whether world point p lies in frustum f of a unit whose frame is `frame` (its elliptic
// cross-sections, linear from end to end).
bool in_frustum(const std::array<double, 3>& p, const PartFrame& frame, const Frustum& f) {
  if (!(f.x1 > f.x0)) return false;
  const std::array<double, 3> q = to_part_frame(p, frame);
  if (q[0] < f.x0 || q[0] > f.x1) return false;
  const std::array<double, 4> s = frustum_section(f, (q[0] - f.x0) / (f.x1 - f.x0));
  if (!(s[0] > 0.0) || !(s[1] > 0.0)) return false;
  const double u = (q[1] - s[2]) / s[0], v = (q[2] - s[3]) / s[1];
  return u * u + v * v <= 1.0;
}

// The share of `part`'s slices (as elliptic discs, each its slice's thickness) inside `unit`'s
// one d-cylinder (least_squares_frustum).
double covered_share(const PartShape& part, const PartShape& unit) {
  if (part.slices.empty() || unit.slices.empty()) return 0.0;
  const Frustum f = least_squares_frustum(unit);
  double inside = 0.0, total = 0.0;
  for (const BodySlice& sl : part.slices) {
    const auto ab = ellipse_radii_from_measurements(sl.rw, sl.rh);
    visit_disc_points(part.frame, sl.x, {ab[0], ab[1], sl.cy, sl.cz}, [&](const std::array<double, 3>& p, double w) {
      total += w;
      if (in_frustum(p, unit.frame, f)) inside += w;
    });
  }
  return total > 0.0 ? inside / total : 0.0;
}

// Whether merged shape m still covers the unit `guest` folded into it: at least
// kMinGuestCoverage of what guest's own d-cylinder covers of it. A thin leg merged into a fat
// abdomen passes the volume guard (the abdomen hardly changes) but is left out all the same.
bool guest_still_covered(const PartShape& m, const PartShape& guest) {
  return covered_share(guest, m) >= kMinGuestCoverage * covered_share(guest, guest);
}

// Budget below the number of parts: every limb cut at turning points (ShapeDescriptor::limbs)
// is fitted as one part instead of its pieces, so the budget goes to whole limbs rather than
// dropping a forearm here and a hand there (the coarse-to-fine splits below still find the
// bends when the budget allows). Only then are the smallest remaining parts dropped.
// A limb is used only when it is tube-like: its slices' volume at most kMaxLimbVolumeRatio
// times its pieces' together. Pieces that meet at a sharp angle, or a flat piece with a leg
// (a table-top quarter whose leg Step 2.C cut off), measured as one part give one fat
// diagonal d-cylinder far outside the model (the sample table at 7); such limbs keep their
// pieces (refused_limbs: limb ids fitted piece by piece in any case). Each unit records the
// limb it holds.
void use_limbs(const ShapeDescriptor& shape, const ThumbnailFitOptions& options, const std::vector<int>& refused_limbs,
               BudgetUnits& out) {
  out.limbs.assign(out.units.size(), {});
  if (std::size_t(options.budget) >= out.units.size() || shape.limbs.empty()) return;
  std::vector<int> covered;
  std::vector<const PartShape*> units;
  for (const auto& limb : shape.limbs) {
    if (limb.slices.empty() || limb.members.size() < 2) continue;
    if (contains(refused_limbs, limb.id)) continue;
    double pieces = 0;
    for (const PartShape* p : out.units)
      if (contains(limb.members, p->id)) pieces += slice_volume(*p);
    if (!(slice_volume(limb) <= kMaxLimbVolumeRatio * pieces)) continue;
    for (const auto& sl : limb.slices)
      if (sl.profile.size() > 64)
        throw InvalidInputError("limb " + std::to_string(limb.id) + ": a slice profile has more than 64 sectors");
    bool overlaps = false;
    for (int m : limb.members) overlaps = overlaps || contains(covered, m);
    if (overlaps) continue;  // a malformed descriptor: each part in one limb at most
    covered.insert(covered.end(), limb.members.begin(), limb.members.end());
    units.push_back(&limb);
  }
  for (const PartShape* p : out.units)
    if (!contains(covered, p->id)) units.push_back(p);
  std::stable_sort(units.begin(), units.end(), [](const PartShape* a, const PartShape* b) { return a->id < b->id; });
  out.units = units;
  out.limbs.assign(out.units.size(), {});
  for (std::size_t u = 0; u < out.units.size(); ++u)
    if (!out.units[u]->members.empty()) out.limbs[u] = {out.units[u]->id};
}

// The least visible unit: smallest surface area, ties to the lower id.
// The budget's order of visibility: smaller area first, ties by part id.
bool less_visible(const PartShape& a, const PartShape& b) {
  return a.area < b.area || (a.area == b.area && a.id < b.id);
}

std::size_t least_visible(const std::vector<const PartShape*>& units) {
  std::size_t least = 0;
  for (std::size_t u = 1; u < units.size(); ++u)
    if (less_visible(*units[u], *units[least])) least = u;
  return least;
}

// The unit that holds unit `u`'s parent (units.size() when none does).
std::size_t host_of(const std::vector<const PartShape*>& units, std::size_t u) {
  const int par = units[u]->parent;
  if (par < 0) return units.size();
  for (std::size_t q = 0; q < units.size(); ++q)
    if (q != u && contains(ids_of(units[q]), par)) return q;
  return units.size();
}

// The state of leave_out_least_visible: the units and the volume of the parts each was made
// of (their own slices): the guards compare a merge with it, so a head that swallows its ears
// and horns one by one cannot grow step by step into a cone far bigger than all of them
// (classic cow at 7: a head of radius 41 on a body of 36).
struct Selection {
  BudgetUnits& out;
  std::vector<double> own_volume;  // per unit
};

// Unit `least` folded into unit `into` as the merged shape `m`: `into` becomes the merge, with
// both units' limbs and parts; `least` is erased by the caller.
void absorb(Selection& sel, std::size_t into, std::size_t least, PartShape m) {
  BudgetUnits& out = sel.out;
  m.parent = out.units[into]->parent;
  for (int id : ids_of(out.units[least])) out.merged_parts.push_back({id, m.id});
  out.merged_store.push_back(std::move(m));
  out.units[into] = &out.merged_store.back();
  sel.own_volume[into] += sel.own_volume[least];
  out.limbs[into].insert(out.limbs[into].end(), out.limbs[least].begin(), out.limbs[least].end());
}

// Unit `least` merged into the unit that holds its parent, when that is not a body (a part
// without a parent: the base part of a component) and the merge stays tube-like. One
// d-cylinder through a body and a limb hanging from it is neither (an octopus head with two
// tentacles became a frustum four times the head's volume); a merge far fatter than its two
// parts (a tentacle merged into the head turns the head's axis along the tentacle) covers
// little of either and fills the space between them. The merge must also cover the part it
// takes in (guest_still_covered). With min_inside > 0 the merge's d-cylinder must also keep
// that share of its volume inside the source (share_inside_source).
bool merge_into_parent(const ShapeDescriptor& shape, Selection& sel, std::size_t least, double min_inside = 0.0) {
  const std::vector<const PartShape*>& units = sel.out.units;
  const std::size_t into = host_of(units, least);
  if (into == units.size() || units[into]->parent < 0) return false;
  PartShape m = merge_part_shapes(*units[into], *units[least], shape);
  if (!(slice_volume(m) <= kMaxMergeVolumeRatio * (sel.own_volume[into] + sel.own_volume[least]))) return false;
  if (min_inside > 0.0 && share_inside_source(m, shape) < min_inside) return false;
  if (!guest_still_covered(m, *units[least])) return false;
  absorb(sel, into, least, std::move(m));
  return true;
}

// No parent to join: share a d-cylinder with a neighbour instead of vanishing -- the budget
// counts d-cylinders, not parts (§3.3). The neighbour is any other unit but a body over
// kMaxShareBodyAreaRatio times its area: a sibling (two legs of a body), or a part beside it
// without a parent of its own (PSB Octopus 121's tentacles have none). The share must stay within
// kMaxShareVolumeRatio of the two's volume (looser than a merge into the parent, since the
// alternative is no coverage at all), cover the unit (guest_still_covered) and keep at least
// kMinShareInside of its one d-cylinder inside the source (share_inside_source): two units far
// apart are not drawn as one bar across the space between them. Of those, the one whose
// d-cylinder is the most inside (docs/thumbnails.md, "What a budget keeps").
bool share_with_neighbour(const ShapeDescriptor& shape, Selection& sel, std::size_t least) {
  const std::vector<const PartShape*>& units = sel.out.units;
  const PartShape* me = units[least];
  std::size_t best = units.size();
  double best_inside = 0.0;
  PartShape best_merge;
  for (std::size_t q = 0; q < units.size(); ++q) {
    if (q == least || (units[q]->parent < 0 && units[q]->area > kMaxShareBodyAreaRatio * me->area)) continue;
    PartShape m = merge_part_shapes(*units[q], *me, shape);
    if (!(slice_volume(m) <= kMaxShareVolumeRatio * (sel.own_volume[q] + sel.own_volume[least]))) continue;
    if (!guest_still_covered(m, *me) || !guest_still_covered(m, *units[q])) continue;  // a share covers both
    const InsideShare in = inside_source(m, shape);
    if (in.gap > kMaxShareGap) continue;
    const double inside = in.whole;
    if (inside >= kMinShareInside && (best == units.size() || inside > best_inside)) {
      best_inside = inside;
      best = q;
      best_merge = std::move(m);
    }
  }
  if (best == units.size()) return false;
  absorb(sel, best, least, std::move(best_merge));
  return true;
}

// Nothing covers unit `least`: its parts are dropped, with whatever was merged into it.
void drop(BudgetUnits& out, std::size_t least) {
  const std::vector<int> ids = ids_of(out.units[least]);
  out.dropped.insert(out.dropped.end(), ids.begin(), ids.end());
  out.merged_parts.erase(std::remove_if(out.merged_parts.begin(), out.merged_parts.end(),
                                        [&](const std::array<int, 2>& mp) { return contains(ids, mp[0]); }),
                         out.merged_parts.end());
}

// Merges into a unit that was merged itself later name the final host, once each, sorted.
void name_final_hosts(BudgetUnits& out) {
  for (auto& m : out.merged_parts)
    for (const PartShape* p : out.units)
      if (contains(ids_of(p), m[0])) m[1] = p->id;
  std::sort(out.merged_parts.begin(), out.merged_parts.end());
  out.merged_parts.erase(std::unique(out.merged_parts.begin(), out.merged_parts.end()), out.merged_parts.end());
}

// The least visible unit `least` can be neither merged nor shared, so it would be dropped: the
// smallest other unit of at most kMergeInsteadAreaRatio times its area that can be merged into
// its parent's unit, the merge staying inside the source (kMinMergeInsteadInside), is merged
// instead, and `least` stays; failing that, the smallest such unit that can share with a
// neighbour (share_with_neighbour) does (docs/thumbnails.md, "What a budget keeps"). The budget
// counts d-cylinders: merging a part loses none of the source, dropping one loses it all. PSB
// Chair 105 at 7 dropped a front leg (area 0.156, its parent the seat, a body) while a back leg
// of 0.166 kept a d-cylinder of its own beside the back post it continues; PSB Octopus 121 at 7
// dropped a tentacle that no neighbour could share with while two others, side by side, could.
// Merges into the parent are tried first: they are tighter (kMaxMergeVolumeRatio). Returns the
// unit folded in (units.size() when none was).
std::size_t merge_instead_of_drop(const ShapeDescriptor& shape, Selection& sel, std::size_t least) {
  const std::vector<const PartShape*>& units = sel.out.units;
  std::vector<std::size_t> order;
  for (std::size_t u = 0; u < units.size(); ++u)
    if (u != least && units[u]->area <= kMergeInsteadAreaRatio * units[least]->area) order.push_back(u);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return less_visible(*units[a], *units[b]); });
  for (std::size_t q : order)
    if (merge_into_parent(shape, sel, q, kMinMergeInsteadInside)) return q;
  for (std::size_t q : order)
    if (share_with_neighbour(shape, sel, q)) return q;
  return units.size();
}

// One step of the budget: unit `least` (the least visible) gives up its own d-cylinder --
// merged into its parent's unit, else shared with a neighbour, else another unit of at most
// twice its area folded in in its place (merge_instead_of_drop), else dropped. Returns the unit
// that no longer has a d-cylinder of its own.
std::size_t give_up_one_dcylinder(const ShapeDescriptor& shape, Selection& sel, std::size_t least) {
  if (merge_into_parent(shape, sel, least) || share_with_neighbour(shape, sel, least)) return least;
  const std::size_t instead = merge_instead_of_drop(shape, sel, least);
  if (instead != sel.out.units.size()) return instead;
  drop(sel.out, least);
  return least;
}

// Unit u, which has no d-cylinder of its own any more, leaves the selection.
void erase_unit(Selection& sel, std::size_t u) {
  sel.out.units.erase(sel.out.units.begin() + std::ptrdiff_t(u));
  sel.out.limbs.erase(sel.out.limbs.begin() + std::ptrdiff_t(u));
  sel.own_volume.erase(sel.own_volume.begin() + std::ptrdiff_t(u));
}

// Still more units than d-cylinders: the least visible unit goes first (docs/thumbnails.md,
// "What a budget keeps"). Visibility is surface area (PartShape::area; a limb's or a merge's
// covers all its members): what a viewer sees of a part, and what the area-weighted
// segmentation scores count. Ordering by slice volume instead let thin wide parts go before
// small round ones (a scorpion dropped a tail piece of area 6.1 and kept one of 1.1; flat ears
// and fins outlived heads). One unit at a time, the smallest (give_up_one_dcylinder; without
// options.merge_into_parents it is dropped). So every unit left out is no larger than any unit
// kept at the time it went, and units only grow: nothing left out is larger than what stays,
// and a head (larger than its ears) outlives them.
void leave_out_least_visible(const ShapeDescriptor& shape, const ThumbnailFitOptions& options, BudgetUnits& out) {
  Selection sel{out, {}};
  for (const PartShape* p : out.units) sel.own_volume.push_back(slice_volume(*p));
  while (std::size_t(options.budget) < out.units.size()) {
    const std::size_t least = least_visible(out.units);
    if (options.merge_into_parents) {
      erase_unit(sel, give_up_one_dcylinder(shape, sel, least));
    } else {
      drop(out, least);
      erase_unit(sel, least);
    }
  }
  name_final_hosts(out);
}

// The largest surface area among the dropped parts (0 when none is).
double largest_dropped_area(const ShapeDescriptor& shape, const std::vector<int>& dropped) {
  double largest = 0.0;
  for (const auto& p : shape.parts)
    if (contains(dropped, p.id)) largest = std::max(largest, p.area);
  return largest;
}

// A limb fitted whole keeps all its pieces, small ones too, so it would break the budget's
// order when a part over twice the area of one of its pieces is dropped: the first such limb
// a kept unit holds (-1 when none). Read from the units' limbs: a sibling share can hide a limb
// inside a merged unit (the classic cow at 7 dropped a part of area 2159 while a limb shared
// with a sibling kept a piece of 526).
int limb_breaking_the_order(const ShapeDescriptor& shape, const BudgetUnits& units) {
  const double largest_dropped = largest_dropped_area(shape, units.dropped);
  for (const auto& limb : shape.limbs) {
    bool held = false;
    for (const auto& ids : units.limbs) held = held || contains(ids, limb.id);
    if (!held) continue;
    for (const auto& p : shape.parts)
      if (contains(limb.members, p.id) && largest_dropped > 2.0 * p.area) return limb.id;
  }
  return -1;
}

}  // namespace

void choose_budget_units(const ShapeDescriptor& shape, const ThumbnailFitOptions& options, BudgetUnits& out) {
  // A refused limb is fitted piece by piece (its small piece then competes on its own), and
  // the selection runs again (docs/thumbnails.md, "What a budget keeps").
  std::vector<int> refused_limbs;
  for (;;) {
    out = BudgetUnits{};
    out.units = measurable_parts(shape);
    use_limbs(shape, options, refused_limbs, out);
    leave_out_least_visible(shape, options, out);
    const int refuse = limb_breaking_the_order(shape, out);
    if (refuse < 0) return;
    refused_limbs.push_back(refuse);
  }
}

std::vector<const PartShape*> measurable_parts(const ShapeDescriptor& shape) {
  std::vector<const PartShape*> measurable;
  for (const auto& p : shape.parts) {
    for (const auto& sl : p.slices)
      if (sl.profile.size() > 64)
        throw InvalidInputError("part " + std::to_string(p.id) + ": a slice profile has more than 64 sectors");
    if (!p.slices.empty()) measurable.push_back(&p);
  }
  if (measurable.empty()) throw InvalidInputError("the shape descriptor has no part with slices: nothing to fit");
  return measurable;
}

}  // namespace detail
}  // namespace skelform
