// Shared vocabulary of the sketch family (dissertation ch. 5, Pipeline B): stroke and element
// kinds, the drawing plane, and the geometry every element builder returns. The refinement
// (refine_stroke.h, curve_fit.h), the element builders (element_builders.h) and the sketch
// entry point (build_sketch.h) all speak these types. No OpenVDB, no Python: the family links
// only Eigen and core/errors.h.
//
// Coordinates: everything inside the family is built in the drawing plane's own coordinates,
// (x, y) in the plane and z along its normal (+z towards the viewer, §5.3.1 "+z points out of
// the screen"); build_sketch maps results to world space through PlaneFrame at the very end.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace skelform::sketch {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Polyline2 = std::vector<Vec2>;

// The drawing tool decides a stroke's kind (§5.1), never whether the stroke is closed.
enum class StrokeKind { Contour, Skeleton, Ellipse };

// The five elements of Fig. 5.6.
enum class ElementKind { OpenTube, ClosedTube, Ellipsoid, Prism, ComplexPrism };

// Stable lower-case names used by the Python API, the Blender custom property
// `skelform_element` and diagnostics: "contour", "open_tube", ...
const char* to_string(StrokeKind kind);
const char* to_string(ElementKind kind);

// The drawing plane in world space. Defaults: the plane z = 0, points (x, y), normal +Z.
// u, v, normal must be orthonormal and right-handed (u x v = normal); build_sketch checks it.
struct PlaneFrame {
  Vec3 origin{0, 0, 0};
  Vec3 u{1, 0, 0};
  Vec3 v{0, 1, 0};
  Vec3 normal{0, 0, 1};
};

// A bone-ready frame per skeleton segment (K_i -> K_{i+1}): `origin` = K_i, `axis` = unit
// direction to K_{i+1}, `side` = unit in-plane perpendicular (normal x axis), `length`.
struct SegmentFrame {
  Vec3 origin{0, 0, 0};
  Vec3 axis{1, 0, 0};
  Vec3 side{0, 1, 0};
  double length = 0;
};

// One ring of a tube or ellipsoid (a d-cylinder ellipse, §3.2.3.2 / Eq. 5.1): its n_seg vertices
// are E_j = center + radius_in_plane cos(a_j) side + radius_depth sin(a_j) z, a_j = 2 pi j / n_seg,
// stored at ElementGeometry::vertices[first_vertex + j]. `normal` is the ring's unit normal N
// (along the skeleton), side = normalize(z x N) lies in the drawing plane, so vertex 0 of every
// ring is on the same side of the skeleton (no twist). The chord ends are the Eq. 5.2 crossings
// with the contour (tubes only; the "estimated cross-sections" drawn in Fig. 5.19).
struct CrossSection {
  Vec3 center{0, 0, 0};
  Vec3 normal{1, 0, 0};
  Vec3 side{0, 1, 0};
  double radius_in_plane = 0;
  double radius_depth = 0;
  Vec2 chord_left{0, 0};
  Vec2 chord_right{0, 0};
  int32_t first_vertex = 0;
  bool key = false;    // at a turning point or an end of the skeleton
  bool extra = false;  // added because the radius departs from linear interpolation (Fig. 5.9c)
};

// What every element builder returns (plane coordinates until build_sketch maps it).
struct ElementGeometry {
  ElementKind kind = ElementKind::Prism;
  // Closed, consistently outward-oriented triangle mesh (counter-clockwise seen from outside).
  std::vector<Vec3> vertices;
  std::vector<std::array<int32_t, 3>> faces;
  // The element's skeleton polyline K_0..K_m at its segment joints (empty for prisms) and one
  // frame per segment (skeleton.size() - 1 of them). Closed tubes repeat K_0 at the end so that
  // the last segment closes the loop.
  std::vector<Vec3> skeleton;
  std::vector<SegmentFrame> segment_frames;
  // Skinning weights, vertices.size() x num_segments, row-major; each row sums to 1. Prisms:
  // one segment (one rigid bone), all weights 1.
  int32_t num_segments = 0;
  std::vector<double> weights;
  // §5.4 default root: first skeleton point (tubes, ellipsoid), first contour point (prisms).
  Vec3 root{0, 0, 0};
  // The refined 2D curves this element was built from, for display: contours first (outer
  // then inner), then the (corrected) skeleton.
  std::vector<Polyline2> curves;
  // Tubes and ellipsoid: the body rings in skeleton order (empty for prisms).
  std::vector<CrossSection> cross_sections;
};

}  // namespace skelform::sketch
