// Stage 7 (§3.2.2): per-part PCA frame, slices along the first principal axis and the body
// measurements (RW, RH) of every slice. The result is the shape descriptor (§3.2.2.1,
// Fig. 3.4): everything the fit (§3.2.3, fit_thumbnail.h) needs, so any budget and any weights
// can be re-fitted from it alone, without the mesh or the voxels.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "skelform/core/mesh.h"
#include "skelform/core/progress.h"
#include "skelform/thumbnail/shape_descriptor.h"

namespace skelform {

struct DecomposeResult;  // pipeline.h

// Measure the parts of `mesh` labelled by `triangle_labels` (one per triangle; negative =
// unlabelled, ignored). Part ids are the distinct non-negative labels. part_skeletons[id], when
// present, is the world polyline of part id (stored, not used by the measurement). base_part
// (or -1) gets the first palette colour (red, as in Fig. 3.2). voxel_size > 0 sets the slice
// spacing and the sampling density. Parts whose triangles all have zero area are skipped.
// Throws InvalidInputError on bad input, CancelledError when cancelled. Deterministic.
ShapeDescriptor measure_parts(const MeshView& mesh, const std::vector<int32_t>& triangle_labels, double voxel_size,
                              const std::vector<std::vector<std::array<double, 3>>>& part_skeletons = {},
                              int base_part = -1, const MeasureOptions& options = {},
                              const Progress& progress = {});

// The same from a decomposition (pipeline.h): triangle_labels, the parts' skeleton polylines
// (skeleton.positions through the grid geometry), voxel size and base part; plus `limbs` for
// every limb of two or more parts (decomposition.parts.part_limb).
ShapeDescriptor measure_parts(const MeshView& mesh, const DecomposeResult& decomposition,
                              const MeasureOptions& options = {}, const Progress& progress = {});

}  // namespace skelform
