"""One stroke reader for both Grease Pencil APIs, and the drawing plane fitted to the strokes.

- Legacy Grease Pencil (object type ``'GPENCIL'``, Blender 2.8 - 4.2): ``layer.info``,
  ``layer.active_frame.strokes``, ``stroke.points`` ``co`` (object space; the *evaluated*
  object's data has layer transforms and modifiers applied), ``stroke.material_index``.
- Grease Pencil v3 (object type ``'GREASEPENCIL'``, 4.3+): ``layer.name``,
  ``layer.current_frame().drawing``, ``drawing.curve_offsets`` (strokes + 1 ints),
  ``drawing.attributes["position"]`` (point domain), optional ``"material_index"`` (curve
  domain, absent = 0), world = ``matrix_world @ layer.matrix_local @ position``.

Strokes come out in world space with their kind decided by the layer or the material the
user chose — never by whether the stroke is closed (contours are often drawn open, a closed
tube's skeleton is a loop; dissertation §5.1: the tool decides).

Nothing here imports bpy: the functions only read attributes of the objects they are given,
so a structural stand-in for v3 data (tests) goes through the same code as the real thing.
"""

from dataclasses import dataclass, field

import numpy as np

KINDS = ("contour", "skeleton", "ellipse")
DEFAULT_LAYERS = {"contour": "Contour", "skeleton": "Skeleton", "ellipse": "Ellipse"}
# Towards the viewer of Blender's Front view (which looks along +Y): strokes drawn there get
# a plane normal of -Y, so +z of the engine ("out of the screen", §5.3.1) faces the viewer.
FRONT_VIEWER = (0.0, -1.0, 0.0)


@dataclass
class Stroke:
    kind: str  # "contour", "skeleton" or "ellipse"
    points: np.ndarray  # (N, 3) world space
    layer: str = ""
    material: str = ""
    index: int = 0  # position in the reading order (the engine's stroke index)


@dataclass
class PlaneFrame:
    """Drawing plane in world space; u, v, normal orthonormal and right-handed (u x v = normal)."""

    origin: np.ndarray
    u: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    rms: float = 0.0  # RMS distance of the stroke points to the plane

    def to_plane(self, points):
        """(N, 3) world -> (N, 2) plane coordinates."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.stack([d @ self.u, d @ self.v], axis=1)

    def to_world(self, xy, z=None):
        xy = np.asarray(xy, dtype=np.float64)
        out = self.origin + xy[:, :1] * self.u + xy[:, 1:2] * self.v
        if z is not None:
            out = out + np.asarray(z, dtype=np.float64).reshape(-1, 1) * self.normal
        return out

    def as_tuple(self):
        return tuple(tuple(float(c) for c in a) for a in (self.origin, self.u, self.v, self.normal))


@dataclass
class Classifier:
    """How a stroke's kind is chosen: ``by`` = "LAYER" or "MATERIAL", and the name per kind."""

    by: str = "LAYER"
    names: dict = field(default_factory=lambda: dict(DEFAULT_LAYERS))

    def kind_of(self, layer, material):
        key = (layer if self.by == "LAYER" else material) or ""
        for kind in KINDS:
            name = self.names.get(kind, "")
            if name and key.strip().lower() == name.strip().lower():
                return kind
        return None


def is_legacy(ob):
    return getattr(ob, "type", None) == "GPENCIL"


def is_v3(ob):
    return getattr(ob, "type", None) == "GREASEPENCIL"


def is_grease_pencil(ob):
    return is_legacy(ob) or is_v3(ob)


def _matrix(m):
    return np.array([list(row) for row in m], dtype=np.float64).reshape(4, 4)


def _apply(matrix, pts):
    return pts @ matrix[:3, :3].T + matrix[:3, 3]


def _material_name(ob, index):
    slots = getattr(ob, "material_slots", None) or []
    if 0 <= index < len(slots) and slots[index].material is not None:
        return slots[index].material.name
    return ""


def _legacy_frame(layer):
    frame = getattr(layer, "active_frame", None)
    if frame is None and len(layer.frames):
        frame = layer.frames[0]
    return frame


def _read_legacy(ob, data):
    """Yields (layer name, material name, (N,3) world points)."""
    world = _matrix(ob.matrix_world)
    for layer in data.layers:
        if getattr(layer, "hide", False):
            continue
        frame = _legacy_frame(layer)
        if frame is None:
            continue
        for stroke in frame.strokes:
            n = len(stroke.points)
            if n == 0:
                continue
            co = np.empty(n * 3, dtype=np.float64)
            stroke.points.foreach_get("co", co)
            yield layer.info, _material_name(ob, stroke.material_index), _apply(world, co.reshape(n, 3))


def _attribute_array(attributes, name, width, dtype):
    attr = attributes.get(name) if hasattr(attributes, "get") else None
    if attr is None:
        return None
    n = len(attr.data)
    buf = np.empty(n * width, dtype=dtype)
    attr.data.foreach_get("vector" if width == 3 else "value", buf)
    return buf.reshape(n, width) if width > 1 else buf


def _read_v3(ob):
    world = _matrix(ob.matrix_world)
    for layer in ob.data.layers:
        if getattr(layer, "hide", False):
            continue
        frame = layer.current_frame()
        if frame is None or frame.drawing is None:
            continue
        drawing = frame.drawing
        offsets = [o.value for o in drawing.curve_offsets]
        pos = _attribute_array(drawing.attributes, "position", 3, np.float64)
        if pos is None or len(offsets) < 2:
            continue
        mats = _attribute_array(drawing.attributes, "material_index", 1, np.int64)
        m = world @ _matrix(getattr(layer, "matrix_local", np.eye(4)))
        for c in range(len(offsets) - 1):
            a, b = offsets[c], offsets[c + 1]
            if b <= a:
                continue
            mat = int(mats[c]) if mats is not None else 0
            yield layer.name, _material_name(ob, mat), _apply(m, pos[a:b])


def read_strokes(ob, classifier=None, depsgraph=None):
    """Strokes of a Grease Pencil object in world space, classified.

    Returns (strokes, skipped): `skipped` counts strokes on no chosen layer/material.
    Legacy objects are read from their evaluated copy when a depsgraph is given (layer
    transforms and modifiers applied)."""
    classifier = classifier or Classifier()
    if is_legacy(ob):
        data = ob.evaluated_get(depsgraph).data if depsgraph is not None else ob.data
        raw = _read_legacy(ob, data)
    elif is_v3(ob):
        raw = _read_v3(ob)
    else:
        raise TypeError(f"{getattr(ob, 'name', ob)!r} is not a Grease Pencil object")
    strokes, skipped = [], 0
    for layer, material, pts in raw:
        kind = classifier.kind_of(layer, material)
        if kind is None:
            skipped += 1
            continue
        strokes.append(Stroke(kind, pts, layer, material, len(strokes)))
    return strokes, skipped


def fit_plane(points, viewer=FRONT_VIEWER):
    """Least-squares plane through (N, 3) points (PCA: the normal is the direction of least
    variance), oriented so the normal faces `viewer` (a direction from the sketch towards the
    person drawing), u the in-plane direction nearest world +X (or +Y), v = normal x u (up)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    viewer = np.asarray(viewer, dtype=np.float64)
    viewer = viewer / np.linalg.norm(viewer)
    origin = pts.mean(axis=0) if len(pts) else np.zeros(3)
    if len(pts) >= 3:
        _, svals, vt = np.linalg.svd(pts - origin, full_matrices=False)
        normal = vt[2] if len(svals) == 3 else viewer
        # collinear points (or a single stroke along a line) fix no plane: face the viewer
        if len(svals) < 2 or svals[1] <= 1e-9 * max(svals[0], 1e-30):
            normal = viewer
    else:
        normal = viewer
    normal = normal / np.linalg.norm(normal)
    if normal @ viewer < 0:
        normal = -normal
    if abs(normal @ viewer) < 1e-6:  # edge-on to the viewer: any consistent sign
        normal = normal if normal @ np.array([0, 0, 1.0]) >= 0 else -normal
    ref = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
    u = ref - (ref @ normal) * normal
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    rms = float(np.sqrt(np.mean(((pts - origin) @ normal) ** 2))) if len(pts) else 0.0
    return PlaneFrame(origin, u, v, normal, rms)
