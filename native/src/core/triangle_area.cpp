#include "skelform/core/triangle_area.h"

#include <cmath>
#include <cstdint>

namespace skelform {

double triangle_area(const MeshView& mesh, std::size_t t) {
  const int32_t* tri = mesh.triangles + 3 * t;
  const double* a = mesh.vertices + 3 * tri[0];
  const double* b = mesh.vertices + 3 * tri[1];
  const double* c = mesh.vertices + 3 * tri[2];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
  return 0.5 * std::sqrt(x * x + y * y + z * z);
}

}  // namespace skelform
