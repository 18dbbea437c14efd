"""skelform.core.hulls: convex hulls per d-cylinder (bpy-free), the geometry behind Export
Collision Hulls (docs/blender.md, "Collision hulls")."""

import itertools

import numpy as np
import pytest

from skelform import api, thumbnail
from skelform.core import hulls
from skelform.core.errors import BatchError

from conftest import ROOT


def _closed_and_convex(v, t, tol=1e-9):
    edges = {}
    for tri in t.tolist():
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            edges[(a, b)] = edges.get((a, b), 0) + 1
    # every directed edge once and its reverse once: closed, manifold, consistently wound
    assert all(n == 1 for n in edges.values()) and all((b, a) in edges for a, b in edges)
    centre = v.mean(axis=0)
    for a, b, c in v[t]:
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        assert ((v - a) @ n).max() <= tol
        assert (centre - a) @ n < 0  # outward
    assert len(v) - len(edges) // 2 + len(t) == 2  # Euler characteristic of a sphere


def test_cube_with_inner_and_face_points():
    corners = np.array(list(itertools.product((0.0, 1.0), repeat=3)))
    inner = np.array([[0.5, 0.5, 0.5], [0.2, 0.3, 0.4]])
    on_face = np.array([[0.5, 0.5, 0.0], [1.0, 0.5, 0.5]])
    pts = np.concatenate([inner, corners, on_face])
    v, t = hulls.convex_hull(pts)
    assert len(v) == 8 and len(t) == 12
    assert sorted(map(tuple, v.tolist())) == sorted(map(tuple, corners.tolist()))
    _closed_and_convex(v, t)


def test_flat_points_are_refused_with_a_message():
    square = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0]], float)
    with pytest.raises(BatchError, match="flat"):
        hulls.convex_hull(square, what="d-cylinder 3")
    with pytest.raises(BatchError, match="3 points"):
        hulls.convex_hull(square[:3])


def test_one_hull_per_dcylinder_of_a_thumbnail():
    verts, offsets, indices = api.read_mesh(f"{ROOT}/samples/quadruped.obj")
    result = api.decompose(np.asarray(verts), (offsets, indices), resolution=40)
    thumb = thumbnail.fit(thumbnail.shape_from_decomposition(result), 9)
    mesh = thumbnail.thumbnail_mesh(thumb, n_seg=10)
    found = hulls.dcylinder_hulls(mesh)
    assert [h["dcylinder"] for h in found] == list(range(thumb.num_dcylinders))
    assert {h["part"] for h in found} == {int(p) for p in np.unique(mesh["triangle_part"])}
    diag = np.linalg.norm(np.ptp(np.asarray(mesh["vertices"]), axis=0))
    for h in found:
        _closed_and_convex(h["vertices"], h["triangles"], tol=1e-9 * diag)
        # two rings and two end points; a capped end (its dome, docs/thumbnails.md "Rounded free
        # ends") adds dome_latitudes(10) - 1 = 2 latitude rings of 10 at each end
        assert len(h["vertices"]) <= 2 * 10 + 2 + 2 * 2 * 10
        # the hull contains its d-cylinder's vertices
        own = np.unique(np.asarray(mesh["triangles"])[np.asarray(mesh["triangle_dcylinder"]) == h["dcylinder"]])
        pts = np.asarray(mesh["vertices"])[own]
        for a, b, c in h["vertices"][h["triangles"]]:
            n = np.cross(b - a, c - a)
            assert ((pts - a) @ (n / np.linalg.norm(n))).max() <= 1e-9 * diag
    again = hulls.dcylinder_hulls(mesh)
    assert all(np.array_equal(a["vertices"], b["vertices"]) and np.array_equal(a["triangles"], b["triangles"])
               for a, b in zip(found, again))


def test_collision_names():
    assert hulls.collision_name("Crate", 1) == "UCX_Crate_01"
    assert hulls.collision_name("Crate", 12) == "UCX_Crate_12"
