// Names of the sketch family's kinds (sketch_types.h): the strings the Python API and the
// Blender custom property `skelform_element` use.
#include "skelform/sketch/sketch_types.h"

namespace skelform::sketch {

const char* to_string(StrokeKind kind) {
  switch (kind) {
    case StrokeKind::Contour: return "contour";
    case StrokeKind::Skeleton: return "skeleton";
    case StrokeKind::Ellipse: return "ellipse";
  }
  return "unknown";
}

const char* to_string(ElementKind kind) {
  switch (kind) {
    case ElementKind::OpenTube: return "open_tube";
    case ElementKind::ClosedTube: return "closed_tube";
    case ElementKind::Ellipsoid: return "ellipsoid";
    case ElementKind::Prism: return "prism";
    case ElementKind::ComplexPrism: return "complex_prism";
  }
  return "unknown";
}

}  // namespace skelform::sketch
