#!/usr/bin/python3
"""Generate the bundled sample models in samples/ (deterministic, no input files).

Each model is a signed distance field built from simple primitives (capsules with a radius
that may taper, ellipsoids, rounded boxes) combined with a smooth minimum, polygonised with
marching cubes (scikit-image) on a grid whose border lies outside the shape. The result is a
closed, consistently outward-oriented triangle mesh with one component, written as OBJ with
Y up (the OBJ convention; Blender's OBJ importer turns it Z-up).

    /usr/bin/python3 scripts/make_samples.py [--output samples] [--check]

--check regenerates into memory and fails if a committed file differs (byte for byte).
"""

import argparse
import os
import sys

import numpy as np
from skimage import measure

# ---------------------------------------------------------------------------------------------
# Signed distance primitives (negative inside). p has shape (..., 3).


def capsule(p, a, b, ra, rb=None):
    """Round cone from a (radius ra) to b (radius rb); exact enough for gentle tapers."""
    rb = ra if rb is None else rb
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1) - (ra + (rb - ra) * t)


def ellipsoid(p, c, r):
    """Approximate ellipsoid distance (Quilez' bound), good near the surface."""
    q = (p - np.asarray(c, float)) / np.asarray(r, float)
    k0 = np.linalg.norm(q, axis=-1)
    k1 = np.linalg.norm(q / np.asarray(r, float), axis=-1)
    return k0 * (k0 - 1.0) / np.maximum(k1, 1e-12)


def rounded_box(p, c, half, rounding):
    q = np.abs(p - np.asarray(c, float)) - (np.asarray(half, float) - rounding)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return outside + inside - rounding


def smooth_union(d1, d2, k):
    """Polynomial smooth minimum: blends primitives into one body (k = blend width)."""
    if k <= 0:
        return np.minimum(d1, d2)
    h = np.clip(0.5 + 0.5 * (d2 - d1) / k, 0.0, 1.0)
    return d2 * (1 - h) + d1 * h - k * h * (1 - h)


# ---------------------------------------------------------------------------------------------
# Models: each returns (sdf function, blend width, target cells along the longest side).


def mirror_x(points):
    return [(x, y, z) for (x, y, z) in points], [(-x, y, z) for (x, y, z) in points]


def biped(p):
    d = ellipsoid(p, (0, 1.18, 0), (0.19, 0.30, 0.12))
    parts = [
        capsule(p, (0, 1.40, 0), (0, 1.56, 0), 0.055),              # neck
        ellipsoid(p, (0, 1.67, 0.01), (0.10, 0.125, 0.11)),         # head
    ]
    for s in (1, -1):
        parts += [
            capsule(p, (s * 0.16, 1.40, 0), (s * 0.42, 1.16, 0.02), 0.055, 0.045),   # upper arm
            capsule(p, (s * 0.42, 1.16, 0.02), (s * 0.60, 0.92, 0.06), 0.045, 0.035),  # forearm
            capsule(p, (s * 0.10, 0.96, 0), (s * 0.12, 0.52, 0.02), 0.085, 0.06),    # thigh
            capsule(p, (s * 0.12, 0.52, 0.02), (s * 0.12, 0.09, -0.01), 0.06, 0.045),  # shin
            capsule(p, (s * 0.12, 0.06, -0.02), (s * 0.12, 0.04, 0.14), 0.045, 0.035),  # foot
        ]
    for q in parts:
        d = smooth_union(d, q, 0.03)
    return d


def quadruped(p):
    d = ellipsoid(p, (0, 0.62, 0), (0.17, 0.16, 0.42))                    # torso along z
    parts = [
        capsule(p, (0, 0.70, 0.34), (0, 0.88, 0.52), 0.085, 0.07),          # neck
        ellipsoid(p, (0, 0.93, 0.64), (0.085, 0.09, 0.15)),                 # head
        capsule(p, (0, 0.66, -0.40), (0, 0.78, -0.72), 0.035, 0.02),        # tail
    ]
    for sx in (1, -1):
        for sz in (1, -1):
            parts += [
                capsule(p, (sx * 0.10, 0.56, sz * 0.28), (sx * 0.11, 0.30, sz * 0.30), 0.06, 0.045),
                capsule(p, (sx * 0.11, 0.30, sz * 0.30), (sx * 0.11, 0.04, sz * 0.28), 0.045, 0.04),
            ]
    for q in parts:
        d = smooth_union(d, q, 0.03)
    return d


def hand(p):
    d = rounded_box(p, (0, 0, 0), (0.045, 0.052, 0.016), 0.012)            # palm, fingers up (+y)
    parts = []
    # Four fingers: knuckle x, length scale; each has three phalanges with a slight curl (-z).
    for x, scale in ((-0.032, 0.80), (-0.011, 1.0), (0.011, 0.95), (0.032, 0.78)):
        base = np.array([x, 0.045, 0.0])
        lengths = np.array([0.045, 0.030, 0.022]) * scale
        radius = 0.0095 * (0.9 + 0.1 * scale)
        direction = np.array([0.0, 1.0, 0.0])
        for i, length in enumerate(lengths):
            angle = np.radians(12.0 * (i + 1))
            direction = np.array([0.0, np.cos(angle), -np.sin(angle)])
            tip = base + direction * length
            parts.append(capsule(p, base, tip, radius * (1 - 0.08 * i), radius * (1 - 0.08 * (i + 1))))
            base = tip
    # Thumb from the side of the palm, pointing out and up.
    t0 = np.array([0.040, -0.025, 0.004])
    t1 = t0 + np.array([0.030, 0.022, 0.010])
    t2 = t1 + np.array([0.016, 0.026, 0.006])
    t3 = t2 + np.array([0.006, 0.022, 0.002])
    parts += [capsule(p, t0, t1, 0.014, 0.011), capsule(p, t1, t2, 0.011, 0.0095), capsule(p, t2, t3, 0.0095, 0.0085)]
    # Wrist stub.
    parts.append(capsule(p, (0, -0.05, 0), (0, -0.085, 0), 0.024, 0.022))
    for q in parts:
        d = smooth_union(d, q, 0.006)
    return d


# The table is a union of axis-aligned boxes, so it is built exactly instead of sampled: the
# boundary between inside and outside cells of the rectilinear grid spanned by all box
# coordinates, as quads sharing the grid nodes (closed, no T-junctions). It also gives the
# samples a quad-faced model.
TABLE_BOXES = [((-0.60, 0.71, -0.40), (0.60, 0.76, 0.40))]  # top
TABLE_BOXES += [((sx * 0.54 - 0.028, 0.0, sz * 0.34 - 0.028), (sx * 0.54 + 0.028, 0.71, sz * 0.34 + 0.028))
                for sx in (-1, 1) for sz in (-1, 1)]


def box_union_mesh(boxes):
    breaks = [sorted({b[k][i] for b in boxes for k in (0, 1)}) for i in range(3)]
    shape = [len(br) - 1 for br in breaks]
    inside = np.zeros([s + 2 for s in shape], bool)  # one empty cell of padding on each side
    for lo, hi in boxes:
        sl = tuple(slice(breaks[i].index(lo[i]) + 1, breaks[i].index(hi[i]) + 1) for i in range(3))
        inside[sl] = True
    node_index = {}
    verts = []

    def node(i, j, k):
        key = (i, j, k)
        if key not in node_index:
            node_index[key] = len(verts)
            verts.append((breaks[0][i], breaks[1][j], breaks[2][k]))
        return node_index[key]

    faces = []
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for idx in np.ndindex(*inside.shape):
            if not inside[idx]:
                continue
            for step in (-1, 1):
                nb = list(idx)
                nb[axis] += step
                if inside[tuple(nb)]:
                    continue
                # Face of cell idx (padded) on side `step` of `axis`; node coords are unpadded.
                base = [c - 1 for c in idx]
                base[axis] += 1 if step > 0 else 0
                corners = []
                for du, dv in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    c = list(base)
                    c[u] += du
                    c[v] += dv
                    corners.append(node(*c))
                faces.append(corners if step > 0 else corners[::-1])
    return np.array(verts, float), np.array(faces, np.int64)


SDF_MODELS = {
    # name: (sdf, bounds min, bounds max, cells along the longest side)
    "biped": (biped, (-0.70, -0.05, -0.20), (0.70, 1.85, 0.25), 72),
    "quadruped": (quadruped, (-0.25, -0.05, -0.80), (0.25, 1.10, 0.85), 66),
    "hand": (hand, (-0.06, -0.12, -0.06), (0.12, 0.17, 0.05), 64),
}


MODELS = {name: (lambda spec=spec: polygonise(*spec)) for name, spec in SDF_MODELS.items()}
MODELS["table"] = lambda: box_union_mesh(TABLE_BOXES)

# ---------------------------------------------------------------------------------------------


def polygonise(sdf, lo, hi, cells):
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    h = float(np.max(hi - lo)) / cells
    n = np.ceil((hi - lo) / h).astype(int) + 3
    origin = lo - h  # one extra cell of border on each side keeps the surface closed
    axes = [origin[i] + h * np.arange(n[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    field = sdf(grid.reshape(-1, 3)).reshape(n)
    if (field[0] <= 0).any() or (field[-1] <= 0).any() or (field[:, 0] <= 0).any() or (field[:, -1] <= 0).any() \
            or (field[:, :, 0] <= 0).any() or (field[:, :, -1] <= 0).any():
        raise RuntimeError("shape touches the sampling border: enlarge its bounds")
    # A tiny offset keeps samples off exactly zero, where marching cubes can emit degenerate faces.
    field = np.where(np.abs(field) < 1e-9, 1e-9, field)
    verts, faces, _normals, _values = measure.marching_cubes(field, level=0.0, spacing=(h, h, h))
    verts = verts + origin
    faces = faces.astype(np.int64)
    if signed_volume(verts, faces) < 0:
        faces = faces[:, ::-1]
    return verts, faces


def signed_volume(verts, faces):
    total = 0.0
    for i in range(1, faces.shape[1] - 1):  # fan triangulation of convex polygons
        a, b, c = verts[faces[:, 0]], verts[faces[:, i]], verts[faces[:, i + 1]]
        total += float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    return total


def check_closed(verts, faces):
    """Every directed edge exactly once and its reverse exactly once: closed, oriented, manifold."""
    k = faces.shape[1]
    e = np.concatenate([faces[:, [i, (i + 1) % k]] for i in range(k)])
    key = e[:, 0] * len(verts) + e[:, 1]
    if len(np.unique(key)) != len(key):
        raise RuntimeError("a directed edge is used twice (non-manifold or inconsistent orientation)")
    rkey = e[:, 1] * len(verts) + e[:, 0]
    if not np.isin(rkey, key).all():
        raise RuntimeError("open boundary edge")
    for i in range(1, k - 1):
        a, b, c = verts[faces[:, 0]], verts[faces[:, i]], verts[faces[:, i + 1]]
        if (np.linalg.norm(np.cross(b - a, c - a), axis=1) <= 1e-14).any():
            raise RuntimeError("degenerate face")
    if signed_volume(verts, faces) <= 0:
        raise RuntimeError("inward-oriented")
    # One component (union-find over faces sharing vertices).
    parent = np.arange(len(verts))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for f in faces:
        r0 = find(f[0])
        for v in f[1:]:
            r = find(v)
            if r != r0:
                parent[r] = r0
    roots = {find(v) for v in np.unique(faces)}
    if len(roots) != 1:
        raise RuntimeError(f"{len(roots)} components, expected 1")


def obj_text(name, verts, faces):
    kind = {3: "triangles", 4: "quads"}.get(faces.shape[1], f"{faces.shape[1]}-gons")
    lines = [f"# Skelform sample '{name}': generated by scripts/make_samples.py (see samples/NOTICE)",
             f"# {len(verts)} vertices, {len(faces)} {kind}; closed, outward-oriented, Y up",
             f"o {name}"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in verts]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "samples"))
    ap.add_argument("--check", action="store_true", help="fail if committed files differ from a fresh build")
    ap.add_argument("--only", nargs="*", help="names of models to build (default: all)")
    args = ap.parse_args(argv)
    os.makedirs(args.output, exist_ok=True)
    stale = []
    for name, build in MODELS.items():
        if args.only and name not in args.only:
            continue
        verts, faces = build()
        # Re-check after rounding to the written precision.
        text = obj_text(name, verts, faces)
        verts_r = np.round(verts, 6)
        check_closed(verts_r, faces)
        path = os.path.join(args.output, name + ".obj")
        if args.check:
            old = open(path).read() if os.path.exists(path) else None
            if old != text:
                stale.append(path)
            continue
        tmp = path + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
        print(f"{path}: {len(verts)} vertices, {len(faces)} faces, {len(text) / 1024:.0f} KiB")
    if stale:
        print("out of date:", *stale, sep="\n  ")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
