"""A small numpy stand-in for the native sketch engine (``skelform.sketch.build``), for tests only.

It honours the engine's declared Python API (elements with kind, vertices, faces, skeleton,
segment_frames, weights, root, curves, strokes; diagnostics with stroke and message) with
simple geometry, so the Blender side (adapter, meshes, rig, part tree, operators) can be tested
when the native engine is not in the build. It is NOT the dissertation's algorithm: no curve
fits, no radius constraints, no skeleton correction. The tests use the real engine whenever
``skelform.sketch`` imports and say which one ran.
"""

from types import SimpleNamespace

import numpy as np

N_SEG = 16


def _poly_area(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _inside(poly, pts):
    """Even-odd point-in-polygon, vectorised over pts."""
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    ax, ay = poly[:, 0][None], poly[:, 1][None]
    bx, by = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
    cond = (ay > y) != (by > y)
    xint = ax + (y - ay) * (bx - ax) / np.where(by != ay, by - ay, 1e-30)
    return (np.sum(cond & (x < xint), axis=1) % 2) == 1


def _dist_to_polyline(poly, p, closed=True):
    a = poly
    b = np.roll(poly, -1, axis=0) if closed else poly[1:]
    a = a if closed else poly[:-1]
    d = b - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-30)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / dd, 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * d - p, axis=1)))


def _dp(pts, tol):
    """Douglas-Peucker indices (ends kept)."""
    keep = {0, len(pts) - 1}
    stack = [(0, len(pts) - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        a, b = pts[i], pts[j]
        d = b - a
        n = np.linalg.norm(d)
        seg = pts[i + 1:j] - a
        dist = np.abs(d[0] * seg[:, 1] - d[1] * seg[:, 0]) / n if n > 0 else np.linalg.norm(seg, axis=1)
        k = int(np.argmax(dist))
        if dist[k] > tol:
            keep.add(i + 1 + k)
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
    return sorted(keep)


def _resample(pts, n, closed):
    p = np.vstack([pts, pts[:1]]) if closed else pts
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    t = np.linspace(0, s[-1], n + 1 if closed else n)[: n]
    return np.stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])], axis=1)


def _clean_contour(pts):
    """Trim an overshoot past the start, make counter-clockwise, resample."""
    pts = np.asarray(pts, float)
    n = len(pts)
    tail = np.arange(int(0.7 * n), n)
    if len(tail):
        d = np.linalg.norm(pts[tail] - pts[0], axis=1)
        k = tail[int(np.argmin(d))]
        if d.min() < 0.1 * np.linalg.norm(np.ptp(pts, axis=0)):
            pts = pts[: k + 1]
    if _poly_area(pts) < 0:
        pts = pts[::-1]
    return _resample(pts, 64, True)


def _ear_clip(poly):
    idx = list(range(len(poly)))
    tris = []
    guard = 0
    while len(idx) > 3 and guard < 10000:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) <= 0:
                continue
            others = [poly[j] for j in idx if j not in (i0, i1, i2)]
            if others and _inside(np.array([a, b, c]), np.array(others)).any():
                continue
            tris.append((i0, i1, i2))
            del idx[k]
            break
        else:
            break
    if len(idx) >= 3:
        for k in range(1, len(idx) - 1):
            tris.append((idx[0], idx[k], idx[k + 1]))
    return np.array(tris, dtype=np.int32)


def _orient(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    if np.einsum("ij,ij->i", a, np.cross(b, c)).sum() < 0:  # signed volume
        f = f[:, ::-1]
    return np.ascontiguousarray(f, dtype=np.int32)


def _ring_weights(s, joints_s, closed):
    """Per-ring weights over segments by arc length s, blended linearly across each joint."""
    nseg = len(joints_s) - 1
    w = np.zeros((len(s), nseg))
    seg = np.clip(np.searchsorted(joints_s, s, side="right") - 1, 0, nseg - 1)
    w[np.arange(len(s)), seg] = 1.0
    lens = np.diff(joints_s)
    for j in range(1 if not closed else 0, nseg):
        prev = (j - 1) % nseg
        b = 0.3 * min(lens[j], lens[prev])
        sj = joints_s[j]
        ds = s - sj
        if closed and j == 0:
            ds = np.where(ds > joints_s[-1] / 2, ds - joints_s[-1], ds)
        near = np.abs(ds) < b
        t = 0.5 + ds[near] / (2 * b)
        w[near] = 0
        w[near, j] = t
        w[near, prev] += 1 - t
    return w


def _tube(skel, contours, closed, depth_scale=1.0):
    """Rings along skel (2D), radius = distance to the nearest contour; returns plane-space
    vertices, faces, joint indices into skel, weights."""
    diag = np.linalg.norm(np.ptp(np.vstack(contours), axis=0))
    pts = skel
    if closed:
        far = int(np.argmax(np.linalg.norm(pts - pts[0], axis=1)))
        ia = _dp(pts[: far + 1], 0.06 * diag)
        ib = [far + i for i in _dp(np.vstack([pts[far:], pts[:1]]), 0.06 * diag)]
        turning = sorted(set(ia + [i for i in ib if i < len(pts)]))
        joints2 = np.vstack([pts[turning], pts[:1]])
    else:
        turning = _dp(pts, 0.06 * diag)
        joints2 = pts[turning]
    jl = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(joints2, axis=0), axis=1))])
    per = max(4, int(round(24 / max(1, len(joints2) - 1))))
    centres, svals = [], []
    for j in range(len(joints2) - 1):
        for t in np.linspace(0, 1, per, endpoint=False):
            centres.append(joints2[j] * (1 - t) + joints2[j + 1] * t)
            svals.append(jl[j] * (1 - t) + jl[j + 1] * t)
    if not closed:
        centres.append(joints2[-1])
        svals.append(jl[-1])
    centres, svals = np.array(centres), np.array(svals)
    nr = len(centres)
    tang = np.zeros_like(centres)
    for i in range(nr):
        a = centres[(i - 1) % nr] if (closed or i > 0) else centres[i]
        b = centres[(i + 1) % nr] if (closed or i < nr - 1) else centres[i]
        d = b - a
        tang[i] = d / max(np.linalg.norm(d), 1e-12)
    radii = np.array([min(_dist_to_polyline(c, p) for c in contours) for p in centres])
    radii = np.maximum(radii, 1e-3 * diag)
    side = np.stack([-tang[:, 1], tang[:, 0]], axis=1)
    al = np.linspace(0, 2 * np.pi, N_SEG, endpoint=False)
    verts = []
    for c, r, sd in zip(centres, radii, side):
        for a in al:
            xy = c + r * np.cos(a) * sd
            verts.append([xy[0], xy[1], depth_scale * r * np.sin(a)])
    faces = []
    rings = nr if closed else nr - 1
    for i in range(rings):
        i2 = (i + 1) % nr
        for k in range(N_SEG):
            k2 = (k + 1) % N_SEG
            a, b, c, d = i * N_SEG + k, i * N_SEG + k2, i2 * N_SEG + k2, i2 * N_SEG + k
            faces += [(a, b, c), (a, c, d)]
    w_ring = _ring_weights(svals, jl, closed)
    weights = np.repeat(w_ring, N_SEG, axis=0)
    if not closed:  # caps: an apex a radius beyond each end
        for end, sgn in ((0, -1), (nr - 1, 1)):
            apex = centres[end] + sgn * tang[end] * radii[end] * 0.8
            verts.append([apex[0], apex[1], 0.0])
            ai = len(verts) - 1
            for k in range(N_SEG):
                k2 = (k + 1) % N_SEG
                faces.append((ai, end * N_SEG + k2, end * N_SEG + k) if sgn < 0 else
                             (ai, end * N_SEG + k, end * N_SEG + k2))
            weights = np.vstack([weights, w_ring[end][None]])
    return np.array(verts), np.array(faces), joints2, weights


def _prism(poly, t):
    n = len(poly)
    tri = _ear_clip(poly)
    v = np.vstack([np.c_[poly, np.zeros(n)], np.c_[poly, np.full(n, -t)]])
    f = [tuple(x) for x in tri] + [tuple(x[::-1] + n) for x in tri]
    for i in range(n):
        j = (i + 1) % n
        f += [(i, j, j + n), (i, j + n, i + n)]
    return v, np.array(f)


def _complex_prism(outer, inner, t):
    n = len(outer)
    inner = _resample(inner, n, True)
    k = int(np.argmin(np.linalg.norm(inner - outer[0], axis=1)))
    inner = np.roll(inner, -k, axis=0)
    v = np.vstack([np.c_[outer, np.zeros(n)], np.c_[inner, np.zeros(n)],
                   np.c_[outer, np.full(n, -t)], np.c_[inner, np.full(n, -t)]])
    O, I, Ob, Ib = 0, n, 2 * n, 3 * n
    f = []
    for i in range(n):
        j = (i + 1) % n
        f += [(O + i, O + j, I + j), (O + i, I + j, I + i)]
        f += [(Ob + i, Ib + j, Ob + j), (Ob + i, Ib + i, Ib + j)]
        f += [(O + i, Ob + j, O + j), (O + i, Ob + i, Ob + j)]
        f += [(I + i, I + j, Ib + j), (I + i, Ib + j, Ib + i)]
    return v, np.array(f)


def _frames(joints3):
    out = []
    for a, b in zip(joints3[:-1], joints3[1:]):
        d = b - a
        L = float(np.linalg.norm(d))
        out.append((a, d / max(L, 1e-12), np.zeros(3), L))
    return out


def build(strokes, frame=None, prism_thickness=0.0, **_options):
    origin, u, v, normal = (np.asarray(x, float) for x in (frame or ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1))))

    def world(p):
        p = np.asarray(p, float)
        z = p[:, 2:3] if p.shape[1] == 3 else 0.0
        return origin + p[:, :1] * u + p[:, 1:2] * v + z * normal

    two_d = []
    for kind, pts in strokes:
        p = np.asarray(pts, float)
        if p.shape[1] == 3:
            d = p - origin
            p = np.stack([d @ u, d @ v], axis=1)
        two_d.append((kind, p))
    contours = {i: _clean_contour(p) for i, (k, p) in enumerate(two_d) if k == "contour" and len(p) >= 3}
    skeletons = {i: p for i, (k, p) in enumerate(two_d) if k == "skeleton" and len(p) >= 2}
    ellipses = {i: p for i, (k, p) in enumerate(two_d) if k == "ellipse" and len(p) >= 3}
    area = {i: abs(_poly_area(c)) for i, c in contours.items()}

    def holder(pts, exclude=()):
        best = None
        for i, c in contours.items():
            if i in exclude:
                continue
            if _inside(c, pts).mean() >= 0.9 and (best is None or area[i] < area[best]):
                best = i
        return best

    holes = {}
    for i, c in contours.items():
        h = holder(c, exclude=(i,))
        if h is not None and area[h] > area[i]:
            holes.setdefault(h, []).append(i)
    owned = {}
    diags = []
    for i, s in skeletons.items():
        h = holder(s)
        if h is None:
            diags.append(SimpleNamespace(stroke=i, message="skeleton stroke lies in no contour; ignored"))
        else:
            owned.setdefault(h, []).append(i)
    hole_set = {x for hs in holes.values() for x in hs}
    elements = []
    for i, c in contours.items():
        if i in hole_set and i not in owned:
            continue
        ws, hs = np.ptp(c, axis=0)
        t = prism_thickness or 0.25 * min(ws, hs)
        sk = owned.get(i, [])
        hl = [h for h in holes.get(i, []) if h not in owned]
        if len(sk) > 1 or len(hl) > 1:
            diags.append(SimpleNamespace(stroke=i, message="contour holds more than one skeleton or hole; "
                                                           "only the first is used"))
        if sk:
            s = skeletons[sk[0]]
            closed = bool(hl)
            if closed:
                s = _clean_contour(s)  # trims the overshoot or closes the gap of a hand-drawn loop
                verts, faces, joints2, w = _tube(s, [c, contours[hl[0]]], True)
            else:
                verts, faces, joints2, w = _tube(s, [c], False)
            kind = "closed_tube" if closed else "open_tube"
            src = [i] + sk + hl[:1]
            skel3 = world(joints2)
            curves = [c] + ([contours[hl[0]]] if closed else []) + [s]
        elif hl:
            verts, faces = _complex_prism(c, contours[hl[0]], t)
            w = np.ones((len(verts), 1))
            kind, src, skel3, curves = "complex_prism", [i, hl[0]], np.zeros((0, 3)), [c, contours[hl[0]]]
        else:
            verts, faces = _prism(c, t)
            w = np.ones((len(verts), 1))
            kind, src, skel3, curves = "prism", [i], np.zeros((0, 3)), [c]
        vw = world(verts)
        root = skel3[0] if len(skel3) else vw[0]
        elements.append(SimpleNamespace(kind=kind, vertices=vw, faces=_orient(vw, faces), skeleton=skel3,
                                        segment_frames=_frames(skel3), weights=w, root=root, curves=curves,
                                        strokes=src))
    for i, p in ellipses.items():
        lo, hi = p.min(0), p.max(0)
        c = (lo + hi) / 2
        w_, h_ = hi - lo
        stacks = 12
        verts = [[c[0], lo[1], 0.0]]
        al = np.linspace(0, 2 * np.pi, N_SEG, endpoint=False)
        for k in range(1, stacks):
            y = -h_ / 2 + h_ * k / stacks
            f = np.sqrt(max(0.0, 1 - (2 * y / h_) ** 2))
            for a in al:
                verts.append([c[0] + w_ / 2 * f * np.cos(a), c[1] + y, min(w_, h_) / 2 * f * np.sin(a)])
        verts.append([c[0], hi[1], 0.0])
        verts = np.array(verts)
        top = len(verts) - 1
        faces = [(0, 1 + (k + 1) % N_SEG, 1 + k) for k in range(N_SEG)]
        for r in range(stacks - 2):
            for k in range(N_SEG):
                k2 = (k + 1) % N_SEG
                a, b = 1 + r * N_SEG + k, 1 + r * N_SEG + k2
                faces += [(a, b, b + N_SEG), (a, b + N_SEG, a + N_SEG)]
        last = 1 + (stacks - 2) * N_SEG
        faces += [(top, last + k, last + (k + 1) % N_SEG) for k in range(N_SEG)]
        vw = world(verts)
        skel3 = world(np.array([[c[0], lo[1]], [c[0], hi[1]]]))
        elements.append(SimpleNamespace(kind="ellipsoid", vertices=vw, faces=_orient(vw, np.array(faces)),
                                        skeleton=skel3, segment_frames=_frames(skel3),
                                        weights=np.ones((len(vw), 1)), root=skel3[0], curves=[p], strokes=[i]))
    return SimpleNamespace(elements=elements, diagnostics=diags)
