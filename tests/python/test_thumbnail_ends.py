"""Rounded free ends of fitted thumbnails (docs/thumbnails.md, "Rounded free ends").

A capsule (a cylinder with hemispherical caps) made in code: once the fit gives a cap two
d-cylinders, the ring at a free end is the small cross-section near the tip (at most 0.35 of
the body's radius; a line fitted through the cap's slices ends at ~0.46), the proxy still reaches
the tip within a voxel, and an end that touches another part keeps its least-squares ring.
"""
import json

import numpy as np
import pytest

from test_thumbnail import frustum


@pytest.fixture(scope="module")
def thumbnail(native):
    from skelform import thumbnail as module

    return module


def capsule(z0, radius, length, around=48, cap_rings=24, body_rings=24):
    """Closed, outward-oriented capsule along z from its pole at z0 to z0 + length + 2 radius."""
    lower = np.linspace(-np.pi / 2, 0, cap_rings + 1)[1:]
    zs = list(z0 + radius + radius * np.sin(lower))
    rs = list(radius * np.cos(lower))
    body = np.linspace(z0 + radius, z0 + radius + length, body_rings + 1)[1:]
    zs += list(body)
    rs += [radius] * len(body)
    upper = np.linspace(0, np.pi / 2, cap_rings + 1)[1:-1]
    zs += list(z0 + radius + length + radius * np.sin(upper))
    rs += list(radius * np.cos(upper))
    phi = 2 * np.pi * np.arange(around) / around
    verts = [(0.0, 0.0, z0)]
    for z, r in zip(zs, rs):
        verts += [(r * np.cos(p), r * np.sin(p), z) for p in phi]
    verts.append((0.0, 0.0, z0 + length + 2 * radius))
    n, top, tris = len(zs), len(verts) - 1, []
    for j in range(around):
        tris.append((0, 1 + (j + 1) % around, 1 + j))
    for k in range(n - 1):
        for j in range(around):
            p0, p1 = 1 + k * around + j, 1 + k * around + (j + 1) % around
            tris += [(p0, p1, p1 + around), (p0, p1 + around, p0 + around)]
    last = 1 + (n - 1) * around
    for j in range(around):
        tris.append((top, last + j, last + (j + 1) % around))
    return np.array(verts, float), np.array(tris, np.int32)


def rings_of(thumb, part_id):
    """The part's rings as (world z of the ring's centre, largest semi-axis), in ring order."""
    part = next(p for p in json.loads(thumb.to_json())["parts"] if p["id"] == part_id)
    origin = np.array(part["frame"]["origin"])
    rot = np.array(part["frame"]["rotation"])
    out = []
    for r in part["rings"]:
        world = origin + rot @ np.array([r["x"], r["center"][0], r["center"][1]])
        out.append((world[2], max(r["radii"])))
    return out


RADIUS, LENGTH = 6.0, 24.0  # in voxels (voxel size 1)


def test_free_capsule_ends_taper_to_the_tips(thumbnail):
    v, t = capsule(0.0, RADIUS, LENGTH)
    shape = thumbnail.shape_from_labels(v, t, np.zeros(len(t), np.int32), 1.0)
    thumb = thumbnail.fit(shape, 5)
    rings = rings_of(thumb, 0)
    assert len(rings) == 6  # the budget gives each cap two d-cylinders
    body = max(r for _, r in rings)
    assert body == pytest.approx(RADIUS, rel=0.05)
    zs = sorted(z for z, _ in (rings[0], rings[-1]))
    # The proxy reaches both tips within a voxel ...
    assert zs[0] <= 1.0 and zs[1] >= LENGTH + 2 * RADIUS - 1.0
    # ... and ends in the small cross-section there, not in a flat disc.
    for end in (rings[0], rings[-1]):
        assert end[1] <= 0.35 * body, (end, body)


def test_end_touching_another_part_keeps_its_ring(thumbnail):
    bv, bt = frustum((0, 0, -30), (0, 0, 0), 12, 12)
    cv, ct = capsule(0.0, RADIUS, LENGTH)
    v = np.vstack([bv, cv])
    t = np.vstack([bt, ct + len(bv)])
    labels = np.concatenate([np.zeros(len(bt), np.int32), np.ones(len(ct), np.int32)])
    shape = thumbnail.shape_from_labels(v, t, labels, 1.0, base_part=0)
    thumb = thumbnail.fit(shape, 6)
    rings = sorted(rings_of(thumb, 1))  # by height: the first end sits on the body's top
    assert len(rings) == 6
    body = max(r for _, r in rings)
    joined, free = rings[0], rings[-1]
    assert free[1] <= 0.35 * body, (free, body)
    assert free[0] >= LENGTH + 2 * RADIUS - 1.0
    # The end on the body is a junction: its ring is the least-squares one, hidden by the body.
    assert joined[1] >= 0.4 * body, (joined, body)


def test_fit_with_rounded_ends_is_deterministic(thumbnail):
    v, t = capsule(0.0, RADIUS, LENGTH)
    labels = np.zeros(len(t), np.int32)
    texts = {thumbnail.fit(thumbnail.shape_from_labels(v, t, labels, 1.0), 5).to_json() for _ in range(2)}
    assert len(texts) == 1
