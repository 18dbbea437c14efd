"""Sketches drawn in code the way a hand draws them (bpy-free; blend_fixtures/make_sketch_fixtures.py
writes them into .blend files, the in-Blender tests draw them directly).

Each sketch is a list of (kind, points (N, 2)) in the drawing plane (x right, y up, metres);
``draw(name, hand=True, seed=...)`` adds what a hand adds: uneven point spacing, jitter, closed
strokes that stop short (a small gap) or run past their start (overshoot), closed strokes
started anywhere, strokes in any order, and a little depth wobble when placed in 3D.
Kinds: "contour", "skeleton", "ellipse" (the tool decides, never closedness).
"""

import numpy as np

SKETCHES = ("stick_person", "mug", "picture_frame", "cat")


def _ellipse(c, rx, ry, n=64):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([c[0] + rx * np.cos(a), c[1] + ry * np.sin(a)], axis=1)


def _polyline(points, n=40):
    p = np.asarray(points, float)
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    t = np.linspace(0, s[-1], n)
    return np.stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])], axis=1)


def _fillet(points, radius, steps=8):
    """The polyline with each inner corner replaced by a circular arc of `radius` (so an outline
    at a distance below `radius` has no loop on the inner side of a bend)."""
    p = [np.asarray(q, float) for q in points]
    out = [p[0]]
    for a, b, c in zip(p[:-2], p[1:-1], p[2:]):
        d1, d2 = (b - a) / np.linalg.norm(b - a), (c - b) / np.linalg.norm(c - b)
        turn = np.arccos(np.clip(d1 @ d2, -1, 1))
        if turn < 1e-6:
            out.append(b)
            continue
        cut = min(radius * np.tan(turn / 2), 0.45 * np.linalg.norm(b - a), 0.45 * np.linalg.norm(c - b))
        rad = cut / np.tan(turn / 2)
        s0 = b - d1 * cut
        side = np.array([-d1[1], d1[0]]) * (1 if d1[0] * d2[1] - d1[1] * d2[0] > 0 else -1)
        centre = s0 + side * rad
        a0 = np.arctan2(*(s0 - centre)[::-1])
        sign = 1 if d1[0] * d2[1] - d1[1] * d2[0] > 0 else -1
        for t in np.linspace(0, turn, steps):
            out.append(centre + rad * np.array([np.cos(a0 + sign * t), np.sin(a0 + sign * t)]))
    out.append(p[-1])
    return np.array(out)


def _capsule(points, r, n=48):
    """Closed outline around a polyline at distance r (a limb's contour), counter-clockwise;
    corners are filleted at 2r first so the outline never crosses itself."""
    p = _polyline(_fillet(points, 2.0 * r), n)
    d = np.gradient(p, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
    left, right = p + r * nrm, p - r * nrm
    a0 = np.arctan2(d[-1, 1], d[-1, 0])
    end = [p[-1] + r * np.array([np.cos(a0 + t), np.sin(a0 + t)]) for t in np.linspace(-np.pi / 2, np.pi / 2, 9)[1:-1]]
    a1 = np.arctan2(-d[0, 1], -d[0, 0])
    start = [p[0] + r * np.array([np.cos(a1 + t), np.sin(a1 + t)]) for t in np.linspace(-np.pi / 2, np.pi / 2, 9)[1:-1]]
    return np.vstack([right, end, left[::-1], start])


def _rect(x0, y0, x1, y1, n=12):
    c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
    return _polyline(c, 4 * n)[:-1]


def clean(name):
    """The sketch as exact strokes (kind, (N,2))."""
    if name == "stick_person":
        out = [("ellipse", _ellipse((0.0, 1.74), 0.2, 0.25)),
               ("contour", _capsule([(0, 0.98), (0, 1.44)], 0.2)),
               ("skeleton", _polyline([(0, 0.92), (0, 1.55)], 20))]
        for sx in (-1, 1):
            arm = [(sx * 0.12, 1.40), (sx * 0.42, 1.32), (sx * 0.62, 1.0)]
            leg = [(sx * 0.09, 0.98), (sx * 0.22, 0.55), (sx * 0.15, 0.06)]
            out += [("contour", _capsule(arm, 0.065)), ("skeleton", _polyline(arm, 24)),
                    ("contour", _capsule(leg, 0.08)), ("skeleton", _polyline(leg, 24))]
        return out
    if name == "mug":
        return [("contour", _rect(-0.4, 0.0, 0.4, 1.0)),
                ("contour", _ellipse((0.52, 0.52), 0.34, 0.32)),
                ("contour", _ellipse((0.52, 0.52), 0.20, 0.18)),
                ("skeleton", _ellipse((0.52, 0.52), 0.27, 0.25, 48))]
    if name == "picture_frame":
        return [("contour", _rect(-0.6, 0.0, 0.6, 1.5)), ("contour", _rect(-0.4, 0.2, 0.4, 1.3))]
    if name == "cat":
        out = [("contour", _capsule([(-0.6, 0.6), (0.6, 0.6)], 0.28)),
               ("skeleton", _polyline([(-0.62, 0.6), (0.0, 0.62), (0.62, 0.6)], 30)),
               ("ellipse", _ellipse((0.6, 1.05), 0.3, 0.27)),
               ("ellipse", _ellipse((0.45, 1.32), 0.07, 0.11)),
               ("ellipse", _ellipse((0.75, 1.32), 0.07, 0.11))]
        for x in (-0.45, -0.28, 0.28, 0.45):
            leg = [(x, 0.45), (x + 0.03, 0.22), (x, 0.0)]
            out += [("contour", _capsule(leg, 0.06)), ("skeleton", _polyline(leg, 16))]
        tail = [(-0.72, 0.66), (-0.95, 0.85), (-1.0, 1.2)]
        out += [("contour", _capsule(tail, 0.05)), ("skeleton", _polyline(tail, 20))]
        return out
    raise KeyError(name)


def _closed(kind, pts):
    """Contours and ellipses are loops; a skeleton is one when its ends are neighbours."""
    step = np.median(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    return kind in ("contour", "ellipse") or np.linalg.norm(pts[0] - pts[-1]) < 2 * step


def hand(strokes, seed=0):
    """What a hand does to the clean strokes (module docstring)."""
    rng = np.random.default_rng(seed)
    size = np.linalg.norm(np.ptp(np.vstack([p for _, p in strokes]), axis=0))
    out = []
    for kind, pts in strokes:
        pts = np.asarray(pts, float)
        closed = _closed(kind, pts)
        if closed:
            pts = np.roll(pts, rng.integers(len(pts)), axis=0)  # started anywhere
            loop = np.vstack([pts, pts[:1]])
            style = rng.integers(3)
            if style == 0:  # a small gap: stop 3-6 % short
                loop = loop[: int(len(loop) * (1 - rng.uniform(0.03, 0.06)))]
            elif style == 1:  # overshoot: run 4-8 % past the start
                extra = int(len(pts) * rng.uniform(0.04, 0.08)) + 1
                loop = np.vstack([loop, pts[1:extra]])
            pts = loop
        # uneven spacing: resample at jittered arc lengths, a few more points than before
        s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        m = int(len(pts) * rng.uniform(1.2, 1.8))
        t = np.sort(np.clip(np.linspace(0, s[-1], m) + rng.normal(0, 0.3 * s[-1] / m, m), 0, s[-1]))
        p = np.stack([np.interp(t, s, pts[:, 0]), np.interp(t, s, pts[:, 1])], axis=1)
        # tremor: smooth low-frequency wobble plus a little jitter
        wobble = np.cumsum(rng.normal(0, 0.0015 * size, (m, 2)), axis=0)
        wobble -= np.linspace(wobble[0], wobble[-1], m)
        p += 0.5 * wobble + rng.normal(0, 0.001 * size, (m, 2))
        out.append((kind, p))
    order = rng.permutation(len(out))  # any order
    return [out[i] for i in order]


def draw(name, hand_drawn=True, seed=0):
    strokes = clean(name)
    return hand(strokes, seed) if hand_drawn else strokes


def expected(name):
    """Element kinds each sketch must build (sorted), and the bones per kind for checks."""
    return {
        "stick_person": sorted(["ellipsoid"] + ["open_tube"] * 5),
        "mug": sorted(["prism", "closed_tube"]),
        "picture_frame": ["complex_prism"],
        "cat": sorted(["open_tube"] * 6 + ["ellipsoid"] * 3),
    }[name]


def to_3d(points, depth_wobble=0.0, seed=0):
    """Front-view placement: plane x -> world X, plane y -> world Z, depth (world Y) ~ 0."""
    p = np.asarray(points, float)
    rng = np.random.default_rng(seed)
    y = rng.normal(0, depth_wobble, len(p)) if depth_wobble else np.zeros(len(p))
    return np.stack([p[:, 0], y, p[:, 1]], axis=1)
