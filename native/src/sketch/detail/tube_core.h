// The shared core of the open tube (§5.3.1) and the closed tube (§5.3.2A): skeleton
// preparation and correction, ring sampling, radii, caps, the welded mesh and skinning weights.
#pragma once

#include "skelform/sketch/element_builders.h"
#include "tube_cross_section.h"

namespace skelform::sketch::detail {

// Builds the tube of `skeleton` inside `boundary` (open skeleton: two caps; closed skeleton:
// ends joined, a torus). `unit` is the sampling unit s. Throws SketchElementError.
ElementGeometry build_tube(const TubeBoundary& boundary, const SkeletonCurve& skeleton, const ElementOptions& options,
                           double unit);

}  // namespace skelform::sketch::detail
