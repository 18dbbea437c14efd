"""Part colours: the one palette of every output (bpy-free).

The shape descriptor (compiled core, measure_parts.cpp) gives every part its colour, and
thumb_<B>.json/.skt, the proxies (.glb, .obj/.mtl, Blender objects) and their stills carry it;
skeleton.json, parts.png and the Blender `<name>.parts` objects use the same rule from here:

* 20 well-separated colours; entry 0 (red) is the base part's, as in Fig. 3.2 of the
  dissertation, where the main body is red;
* the other parts take entries 1, 2, ... in id order (entry 0 first when there is no base
  part), wrapping after 20;
* only parts the descriptor measures are ranked (those with a triangle of positive area);
  a part without one gets the entries after them, so every id still has a colour.

tests/python/test_palette.py checks this against the compiled core.
"""

import numpy as np

# (r, g, b) 0-255 sRGB, the order of measure_parts.cpp's part_palette_color().
PALETTE = (
    (230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48),
    (145, 30, 180), (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212),
    (0, 128, 128), (220, 190, 255), (170, 110, 40), (255, 250, 200), (128, 0, 0),
    (170, 255, 195), (128, 128, 0), (255, 215, 180), (0, 0, 128), (128, 128, 128),
)
# Faces of no part (label -1).
UNLABELLED = (0.5, 0.5, 0.5)


def palette_bytes(rank):
    """Palette entry `rank` as [r, g, b] 0-255 ints (wrapping after 20)."""
    return list(PALETTE[int(rank) % len(PALETTE)])


def part_ranks(num_parts, base_part=-1, measured=None):
    """Palette entry of every part id 0..num_parts-1. measured: the ids the shape descriptor
    measures (default: all)."""
    num_parts = max(0, int(num_parts))
    measured = list(range(num_parts)) if measured is None else sorted({int(k) for k in measured})
    ranks = {}
    if base_part is not None and base_part >= 0 and base_part in measured:
        ranks[int(base_part)] = 0
    for k in measured + list(range(num_parts)):  # measured ids first, then the rest
        if k not in ranks:
            ranks[k] = len(ranks)
    return [ranks[k] for k in range(num_parts)]


def measured_parts(result):
    """Ids of the parts with at least one triangle of positive area, as the shape descriptor
    sees them; None when the result has no triangle data (then every part counts)."""
    labels = getattr(result, "triangle_labels", None)
    vertices = getattr(result, "vertices", None)
    triangles = getattr(result, "triangles", None)
    if labels is None or vertices is None or triangles is None:
        return None
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    labels = np.asarray(labels).reshape(-1)
    if len(labels) != len(t):
        return None
    area2 = np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
    return np.unique(labels[(labels >= 0) & (area2 > 0)]).tolist()


def decomposition_color_bytes(result):
    """[r, g, b] 0-255 of every part id of a decomposition (its base part and measured parts)."""
    base = getattr(result, "base_part", -1)
    ranks = part_ranks(int(result.num_parts), -1 if base is None else int(base), measured_parts(result))
    return [palette_bytes(r) for r in ranks]


def decomposition_colors(result):
    """The same colours as RGB floats in [0, 1] (Blender colour attributes and materials)."""
    return [tuple(c / 255.0 for c in rgb) for rgb in decomposition_color_bytes(result)]
