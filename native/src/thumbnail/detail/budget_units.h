// Private to the thumbnail family: the units a fit starts from when the budget is below the
// number of parts (docs/thumbnails.md, "What a budget keeps"). Not installed.
#pragma once
#include <array>
#include <deque>
#include <vector>

#include "skelform/thumbnail/fit_thumbnail.h"

namespace skelform {
namespace detail {

// What the fit starts from: one d-cylinder at least per unit (a part, a limb fitted whole, or
// a merge of either), and what the budget left out.
struct BudgetUnits {
  std::vector<const PartShape*> units;          // ascending id before leave_out_least_visible
  std::vector<std::vector<int>> limbs;          // per unit: the ids of the limbs it holds whole
  std::deque<PartShape> merged_store;           // the merged shapes (stable addresses for `units`)
  std::vector<std::array<int, 2>> merged_parts;  // (part id, id of the unit now covering it)
  std::vector<int> dropped;                      // part ids nothing covers
};

// Volume of a part's slices as elliptic discs (slice thickness = extent / slices).
double slice_volume(const PartShape& p);

// The descriptor's parts that have slices (in descriptor order); throws when there is none or
// a profile is too long.
std::vector<const PartShape*> measurable_parts(const ShapeDescriptor& shape);

// The units of a fit at options.budget: whole limbs where they are tube-like, then the least
// visible units merged, shared or dropped until the budget is met, and a limb fitted whole
// refused (fitted piece by piece) while a part over twice the area of one of its pieces is
// dropped. Fills `out` (owned by the caller: `units` points into its merged_store).
void choose_budget_units(const ShapeDescriptor& shape, const ThumbnailFitOptions& options, BudgetUnits& out);

}  // namespace detail
}  // namespace skelform
