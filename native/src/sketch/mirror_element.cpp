// Mirrored copy of an element (mirror_element.h).
#include "skelform/sketch/mirror_element.h"

#include <Eigen/Geometry>  // cross products

#include <utility>

#include "skelform/core/errors.h"

namespace skelform::sketch {

namespace {

Vec2 unit_direction(const Vec2& d) {
  if (!d.allFinite() || d.norm() == 0)
    throw InvalidInputError("the mirror axis direction must be a finite, non-zero 2D vector, e.g. (0, 1) for x = c");
  return d.normalized();
}

Vec3 mirror3(const Vec3& p, const Vec2& a, const Vec2& d) {
  const Vec2 q = mirror_point(p.head<2>(), a, d);
  return Vec3(q.x(), q.y(), p.z());
}

Vec3 mirror_vector(const Vec3& v, const Vec2& d) {
  const Vec2 xy = v.head<2>();
  const Vec2 r = 2.0 * xy.dot(d) * d - xy;
  return Vec3(r.x(), r.y(), v.z());
}

}  // namespace

Vec2 mirror_point(const Vec2& p, const Vec2& axis_point, const Vec2& axis_direction) {
  const Vec2 d = unit_direction(axis_direction);
  const Vec2 rel = p - axis_point;
  return axis_point + 2.0 * rel.dot(d) * d - rel;
}

ElementGeometry mirror_element(const ElementGeometry& element, const Vec2& axis_point, const Vec2& axis_direction) {
  const Vec2 d = unit_direction(axis_direction);
  ElementGeometry m = element;
  for (Vec3& v : m.vertices) v = mirror3(v, axis_point, d);
  for (auto& f : m.faces) std::swap(f[1], f[2]);  // a reflection reverses orientation
  for (Vec3& k : m.skeleton) k = mirror3(k, axis_point, d);
  for (SegmentFrame& f : m.segment_frames) {
    f.origin = mirror3(f.origin, axis_point, d);
    f.axis = mirror_vector(f.axis, d);
    const Vec3 side = Vec3::UnitZ().cross(f.axis);
    f.side = side.norm() > 0 ? side.normalized() : mirror_vector(f.side, d);
  }
  m.root = mirror3(m.root, axis_point, d);
  for (Polyline2& c : m.curves)
    for (Vec2& p : c) p = mirror_point(p, axis_point, d);
  return m;
}

}  // namespace skelform::sketch
