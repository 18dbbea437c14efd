"""Kinds of model whose parts meet along concave creases across one skeleton line, or hang on
at two ends: a vase, a cup with a handle, a bust, a flanged shaft, a fish, a mushroom, a wing
nut and a shoe (a sole under an open shell), each with its exact parts.

Every shape is a union of primitives, each an approximate signed distance f_i (positive inside,
in lattice units). The surface is marching cubes of max_i f_i on an N^3 lattice, and a
triangle's exact part is the part of the primitive with the largest f_i at its centre, so the
boundaries are exactly where the primitives meet. Used by tests/python/test_part_kinds.py and
scripts/eval_part_kinds.py."""

import numpy as np

N = 96


def _lattice(n=N):
    ax = np.arange(n) + 0.5
    return np.meshgrid(ax, ax, ax, indexing="ij")


def revolution(x, y, z, cx, cy, z0, z1, radius):
    """A solid of revolution about the vertical line (cx, cy): radius(z) between z0 and z1.
    Approximately signed: the smaller of the radial and the axial distance to the boundary."""
    rho = np.hypot(x - cx, y - cy)
    radial = radius(np.clip(z, z0, z1)) - rho
    axial = np.minimum(z - z0, z1 - z)
    return np.minimum(radial, axial)


def ellipsoid(x, y, z, centre, radii):
    q = np.sqrt(((x - centre[0]) / radii[0]) ** 2 + ((y - centre[1]) / radii[1]) ** 2 +
                ((z - centre[2]) / radii[2]) ** 2)
    return (1.0 - q) * min(radii)


def box(x, y, z, lo, hi):
    return np.minimum.reduce([x - lo[0], hi[0] - x, y - lo[1], hi[1] - y, z - lo[2], hi[2] - z])


def cylinder(x, y, z, p0, p1, radius):
    """A round rod from p0 to p1 with flat ends."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = np.linalg.norm(axis)
    axis /= length
    dx, dy, dz = x - p0[0], y - p0[1], z - p0[2]
    t = dx * axis[0] + dy * axis[1] + dz * axis[2]
    rx, ry, rz = dx - t * axis[0], dy - t * axis[1], dz - t * axis[2]
    return np.minimum(radius - np.sqrt(rx * rx + ry * ry + rz * rz), np.minimum(t, length - t))


def torus_y(x, y, z, centre, big, small):
    """A ring in the xz plane (axis along y)."""
    ring = np.hypot(x - centre[0], z - centre[2]) - big
    return small - np.hypot(ring, y - centre[1])


def vase():
    """Foot, body, neck and lip, all of revolution about one axis."""
    x, y, z = _lattice()
    c = 48.0
    foot = revolution(x, y, z, c, c, 4, 12, lambda t: 15.0 + 0 * t)
    body = ellipsoid(x, y, z, (c, c, 36), (22, 22, 25))
    neck = revolution(x, y, z, c, c, 56, 80, lambda t: 7.0 + 0 * t)
    lip = revolution(x, y, z, c, c, 78, 86, lambda t: 7.0 + 7.0 * (t - 78) / 8)
    return [foot, body, neck, lip], ["foot", "body", "neck", "lip"]


def cup():
    """A tapering cup (solid) with a D-shaped handle attached at two ends."""
    x, y, z = _lattice()
    body = revolution(x, y, z, 40, 48, 12, 80, lambda t: 17.0 + 5.0 * (t - 12) / 68)
    ring = torus_y(x, y, z, (58, 48, 46), 20, 4.0)
    handle = np.where(x > 50, ring, -np.abs(ring) - (50 - x))  # the half outside the body, ends inside it
    return [body, handle], ["body", "handle"]


def bust():
    """A plinth, shoulders (a wide flat torso), a neck and a head."""
    x, y, z = _lattice()
    base = box(x, y, z, (24, 34, 4), (72, 62, 16))
    shoulders = ellipsoid(x, y, z, (48, 48, 28), (36, 14, 15))
    neck = cylinder(x, y, z, (48, 48, 36), (48, 48, 62), 7.0)
    head = ellipsoid(x, y, z, (48, 49, 74), (13, 15, 17))
    return [base, shoulders, neck, head], ["base", "shoulders", "neck", "head"]


def flanged_shaft():
    """A long shaft with two flanges and a boss at each end (parts: shaft, 2 flanges, 2 bosses)."""
    x, y, z = _lattice()
    shaft = cylinder(x, y, z, (14, 48, 48), (82, 48, 48), 6.0)
    flanges = [cylinder(x, y, z, (xc - 2.5, 48, 48), (xc + 2.5, 48, 48), 20.0) for xc in (36.0, 60.0)]
    bosses = [cylinder(x, y, z, (4, 48, 48), (15, 48, 48), 11.0), cylinder(x, y, z, (81, 48, 48), (92, 48, 48), 11.0)]
    return [shaft] + flanges + bosses, ["shaft", "flange", "flange", "boss", "boss"]


def _plate_z(x, y, z, z0, z1, inside):
    """A plate between heights z0 and z1 over the region inside(x, y) (a signed 2D distance)."""
    return np.minimum(inside, np.minimum(z - z0, z1 - z))


def _triangle_2d(u, v, a, b, c):
    """Signed distance-like value of the 2D triangle abc (positive inside) at (u, v)."""
    pts = [np.asarray(p, float) for p in (a, b, c)]
    sign = np.sign((pts[1][0] - pts[0][0]) * (pts[2][1] - pts[0][1])
                   - (pts[1][1] - pts[0][1]) * (pts[2][0] - pts[0][0]))
    out = None
    for i in range(3):
        p, q = pts[i], pts[(i + 1) % 3]
        e = q - p
        n = np.array([-e[1], e[0]]) * sign / np.linalg.norm(e)
        d = (u - p[0]) * n[0] + (v - p[1]) * n[1]
        out = d if out is None else np.minimum(out, d)
    return out


def fish():
    """A smooth spindle body along x, a dorsal fin, two pectoral fins and a forked tail."""
    x, y, z = _lattice()
    body = ellipsoid(x, y, z, (44, 48, 48), (30, 10, 14))
    # Dorsal fin: a triangle in the xz plane, 3 thick, rising from inside the body's back.
    dorsal = np.minimum(_triangle_2d(x, z, (30, 56), (56, 56), (36, 76)), 1.5 - np.abs(y - 48))
    # Pectoral fins: flat plates in the xy plane sweeping back and out from the body's sides.
    pect = [np.minimum(_triangle_2d(x, y, (42, 48 + s * 6), (56, 48 + s * 6), (36, 48 + s * 26)), 1.5 - np.abs(z - 43))
            for s in (-1, 1)]
    # Tail: a forked plate in the xz plane behind a narrow peduncle that belongs to the body.
    tail_tri = np.maximum(_triangle_2d(x, z, (8, 48), (20, 70), (24, 64)),
                          _triangle_2d(x, z, (8, 48), (20, 26), (24, 32)))
    tail = np.minimum(np.maximum(tail_tri, _triangle_2d(x, z, (6, 44), (6, 52), (20, 48))), 1.5 - np.abs(y - 48))
    return [body, dorsal] + pect + [tail], ["body", "dorsal fin", "pectoral fin", "pectoral fin", "tail"]


def mushroom():
    """A cap (a thick spherical shell segment, a dome) on a stalk."""
    x, y, z = _lattice()
    stalk = cylinder(x, y, z, (48, 48, 4), (48, 48, 58), 6.0)
    r = np.sqrt((x - 48) ** 2 + (y - 48) ** 2 + (z - 44) ** 2)
    shell = np.minimum(34 - r, r - 26)
    cap = np.minimum(shell, z - 56)
    return [cap, stalk], ["cap", "stalk"]


def wing_nut():
    """A hub (a ring round a threaded hole) with two flat wings rising from its sides."""
    x, y, z = _lattice()
    rho = np.hypot(x - 48, y - 48)
    hub = np.minimum(np.minimum(13 - rho, rho - 5), np.minimum(z - 20, 40 - z))
    wings = []
    for s in (-1, 1):
        # A plate in the xz plane leaning outward, its inner edge inside the hub.
        u = s * (x - 48)
        wing = np.minimum(_triangle_2d(u, z, (9, 22), (36, 46), (14, 70)) , 2.0 - np.abs(y - 48))
        wings.append(np.where(u > 9, wing, np.minimum(wing, u - 9)))
    return [hub] + wings, ["hub", "wing", "wing"]


def shoe():
    """A flat sole under an upper: a thin, open shell (half an ellipsoidal shell, its top cut off
    over the heel for the ankle opening)."""
    x, y, z = _lattice()
    # Sole: a rounded slab 5 thick, its outline an ellipse 70 x 26.
    outline = (1.0 - np.sqrt(((x - 48) / 35) ** 2 + ((y - 48) / 13) ** 2)) * 13
    sole = _plate_z(x, y, z, 8, 13, outline)
    # Upper: an ellipsoidal shell 3 thick standing on the sole, open over the heel.
    q = np.sqrt(((x - 50) / 31) ** 2 + ((y - 48) / 11.5) ** 2 + ((z - 12) / 24) ** 2)
    shell = np.minimum((1.0 - q) * 11.5, 3.0 - (1.0 - q) * 11.5)
    opening = np.minimum(26 - z, x - 42)  # positive inside the region cut away
    upper = np.minimum(np.minimum(shell, z - 12.0), -opening)
    return [sole, upper], ["sole", "upper"]


KINDS = {"vase": vase, "cup": cup, "bust": bust, "flanged_shaft": flanged_shaft, "fish": fish,
         "mushroom": mushroom, "wing_nut": wing_nut, "shoe": shoe}


def mesh(kind):
    """(vertices (V, 3), triangles (T, 3), exact part per triangle, part names) of a kind."""
    from skimage import measure

    fields, names = KINDS[kind]()
    stack = np.stack(fields)
    field = stack.max(axis=0)
    padded = np.pad(field, 2, constant_values=-10.0)
    verts, faces, _, _ = measure.marching_cubes(padded, 0.0)
    verts = verts - 2.0 + 0.5  # lattice index -> the coordinates the fields were evaluated at
    centres = verts[faces].mean(axis=1)
    # The exact part: the primitive with the largest value at the triangle's centre, read off the
    # fields by trilinear interpolation.
    idx = centres - 0.5
    i0 = np.clip(np.floor(idx).astype(int), 0, N - 2)
    f = idx - i0
    best = np.zeros((len(faces), stack.shape[0]))
    for dx in (0, 1):
        for dy in (0, 1):
            for dz in (0, 1):
                w = ((f[:, 0] if dx else 1 - f[:, 0]) * (f[:, 1] if dy else 1 - f[:, 1]) *
                     (f[:, 2] if dz else 1 - f[:, 2]))
                best += w[:, None] * stack[:, i0[:, 0] + dx, i0[:, 1] + dy, i0[:, 2] + dz].T
    labels = best.argmax(axis=1)
    return verts.astype(np.float64), faces.astype(np.int64), labels.astype(np.int64), names
