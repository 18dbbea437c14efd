"""Shells round an axis (docs/thumbnails.md, "Shells").

A collar made in code — a thin, gently flaring annular sheet of surface round the top of a leg
that passes through its hole, the shape the decomposition leaves round a leg cut from a body —
is measured along its normal: its fitted d-cylinders are rings round the hole, not a flat fin
bridging it. A loop of tube (a handle) and a plain tube keep the first principal axis.
"""
import json

import numpy as np
import pytest

from test_thumbnail import assemble, frustum


@pytest.fixture(scope="module")
def thumbnail(native):
    from skelform import thumbnail as module

    return module


def collar(r_in, r_out, rise, around=64, radial=16, ellipticity=1.15):
    """Open annular sheet z = rise * ((r - r_in) / (r_out - r_in))^2, slightly elliptic in y."""
    t = np.linspace(0.0, 1.0, radial + 1)
    r = r_in + t * (r_out - r_in)
    z = rise * t ** 2
    phi = 2 * np.pi * np.arange(around) / around
    verts = np.array([(rk * np.cos(p), ellipticity * rk * np.sin(p), zk) for rk, zk in zip(r, z) for p in phi])
    tris = []
    for k in range(radial):
        for j in range(around):
            p0, p1 = k * around + j, k * around + (j + 1) % around
            tris += [(p0, p1, p1 + around), (p0, p1 + around, p0 + around)]
    return verts, np.array(tris, np.int32)


def part_json(thumb, part_id):
    return next(p for p in json.loads(thumb.to_json())["parts"] if p["id"] == part_id)


def shape_part(shape, part_id):
    return next(p for p in json.loads(shape.to_json())["parts"] if p["id"] == part_id)


R_IN, R_OUT, RISE = 4.0, 12.0, 3.0  # in voxels (voxel size 1)


def collar_model():
    cv, ct = collar(R_IN, R_OUT, RISE)
    lv, lt = frustum((0, 0, -30), (0, 0, 0.5), R_IN, R_IN)
    return assemble([(cv, ct, 0), (lv, lt, 1)])


@pytest.mark.parametrize("budget", [2, 4, 8])
def test_collar_is_fitted_as_a_ring_not_a_fin(thumbnail, budget):
    v, t, labels = collar_model()
    shape = thumbnail.shape_from_labels(v, t, labels, 1.0)
    rings = part_json(thumbnail.fit(shape, budget), 0)["rings"]
    widest = max(max(r["radii"]) for r in rings)
    assert widest == pytest.approx(1.15 * R_OUT, rel=0.2)  # it covers the collar ...
    for r in rings:  # ... with round rings (a flat fin across the hole: minor/major ~0.2)
        assert min(r["radii"]) >= 0.6 * max(r["radii"]), rings
    # Its d-cylinders stay within the sheet's height (+1 voxel), not standing out of it.
    xs = [r["x"] for r in rings]
    assert max(xs) - min(xs) <= RISE + 1.0
    # Sliced along the sheet's normal (world z): the frame's first axis is vertical.
    rot = np.array(shape_part(shape, 0)["frame"]["rotation"])
    assert abs(rot[2, 0]) > 0.95, rot


def torus(R, r, around=64, tube=24):
    """Closed torus round the z axis."""
    u = 2 * np.pi * np.arange(around) / around
    w = 2 * np.pi * np.arange(tube) / tube
    verts = np.array([((R + r * np.cos(b)) * np.cos(a), (R + r * np.cos(b)) * np.sin(a), r * np.sin(b))
                      for a in u for b in w])
    tris = []
    for i in range(around):
        for j in range(tube):
            p0, p1 = i * tube + j, i * tube + (j + 1) % tube
            q0, q1 = ((i + 1) % around) * tube + j, ((i + 1) % around) * tube + (j + 1) % tube
            tris += [(p0, q0, q1), (p0, q1, p1)]
    return verts, np.array(tris, np.int32)


@pytest.mark.parametrize("model", ["torus", "tube"])
def test_loops_and_tubes_keep_their_first_axis(thumbnail, model):
    if model == "torus":  # a handle: as thick as its ring is wide, not a sheet
        v, t = torus(12.0, 4.0)
    else:
        v, t = frustum((0, 0, 0), (0, 0, 40), 5, 5)
    shape = thumbnail.shape_from_labels(v, t, np.zeros(len(t), np.int32), 1.0)
    rot = np.array(shape_part(shape, 0)["frame"]["rotation"])
    extent = shape_part(shape, 0)["extent"]
    if model == "torus":
        assert abs(rot[2, 0]) < 0.1, rot  # first axis in the torus's plane
        assert extent[1] - extent[0] == pytest.approx(32.0, abs=1.0)
    else:
        assert abs(rot[2, 0]) > 0.99, rot
