// Area of one triangle of a mesh (half the norm of the cross product of two edges).
#pragma once

#include <cstddef>

#include "skelform/core/mesh.h"

namespace skelform {

// Area of triangle t; its vertex indices must be valid (validate_mesh). 0 for a degenerate
// triangle, so `triangle_area(mesh, t) > 0` tells whether it has any surface.
double triangle_area(const MeshView& mesh, std::size_t t);

}  // namespace skelform
