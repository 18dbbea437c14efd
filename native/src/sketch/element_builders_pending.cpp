// TEMPORARY, deleted at merge: the element builders (element_builders.h) are written on
// another branch. Until they arrive, every builder throws SketchElementError("not built yet"),
// which build_sketch reports as a per-element diagnostic; nothing else depends on this file,
// and the geometry tests skip only while this message is present.
#include "skelform/sketch/element_builders.h"

namespace skelform::sketch {

namespace {
[[noreturn]] void pending() { throw SketchElementError("not built yet: the element geometry is pending"); }
}  // namespace

ElementGeometry build_open_tube(const Polyline2&, const SkeletonCurve&, const ElementOptions&) { pending(); }
ElementGeometry build_closed_tube(const Polyline2&, const Polyline2&, const SkeletonCurve&, const ElementOptions&) {
  pending();
}
ElementGeometry build_ellipsoid(const Polyline2&, const ElementOptions&) { pending(); }
ElementGeometry build_prism(const Polyline2&, const ElementOptions&) { pending(); }
ElementGeometry build_complex_prism(const Polyline2&, const Polyline2&, const ElementOptions&) { pending(); }

}  // namespace skelform::sketch
