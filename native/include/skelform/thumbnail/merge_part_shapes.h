// Two parts measured as one (fit_thumbnail merges a part into its parent with it when the
// budget is below the number of parts).
#pragma once

#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {

// Two parts measured as one from their slices alone (no mesh): every slice's cross-section as
// 8 points (radii from its sector profile), a PCA frame of all of them and new slices about one
// voxel apart (§3.2.2 on these points instead of surface samples). id and colour are a's,
// members the ids of both. Used by fit_thumbnail to merge a part into its parent when the
// budget is below the number of parts; its frame is quantised like `shape`'s parts, its slices
// are not (an intermediate of the fit). Deterministic.
PartShape merge_part_shapes(const PartShape& a, const PartShape& b, const ShapeDescriptor& shape);

}  // namespace skelform
