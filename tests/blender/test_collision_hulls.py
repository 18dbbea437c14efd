"""Convex UCX_ collision hulls of a thumbnail proxy (Export Collision Hulls): closed and convex,
one per d-cylinder, deterministic, written to FBX with the source, kept for a renamed source."""

import os

import bpy
import numpy as np
import pytest

import proxy_support
from proxy_support import generate, placed, remove, sample_object, select_only, world_vertices
from skelform.blender import common, proxy_link

clean = pytest.fixture(proxy_support.clean)


def _edge_face_counts(me):
    counts = {}
    for p in me.polygons:
        for e in p.edge_keys:
            counts[e] = counts.get(e, 0) + 1
    return counts


def _check_convex_closed(ob, tol):
    me = ob.data
    assert len(me.polygons) >= 4
    counts = _edge_face_counts(me)
    assert set(counts.values()) == {2}, ob.name  # closed, manifold
    co = np.array([v.co for v in me.vertices])
    centre = co.mean(axis=0)
    for p in me.polygons:
        n = np.array(p.normal)
        a = co[p.vertices[0]]
        d = (co - a) @ n
        assert d.max() <= tol, (ob.name, d.max())  # every vertex on the inner side
        assert (centre - a) @ n < 0  # normals point out
    # Euler: V - E + F = 2 for a closed convex surface
    assert len(me.vertices) - len(me.edges) + len(me.polygons) == 2


def test_export_collision_hulls(clean, tmp_path):
    src = placed("Crate")
    px = generate(src, 9)
    select_only(px)
    path = tmp_path / "crate"
    assert bpy.ops.skelform.export_collision(segments=10, export_fbx=True, filepath=str(path)) == {"FINISHED"}
    hulls = sorted((o for o in bpy.data.objects if o.get("skelform_result") == "collision"
                    and o.get("skelform_source") == "Crate"), key=lambda o: o.name)
    names = [o.name for o in hulls]
    assert names == ["UCX_Crate_%02d" % k for k in range(1, px["skelform_dcylinders"] + 1)]
    diag = float(np.linalg.norm(np.ptp(world_vertices(src), axis=0)))
    proxy_w = world_vertices(px)
    lo, hi = proxy_w.min(axis=0), proxy_w.max(axis=0)
    for h in hulls:
        assert h.parent is src and h.type == "MESH"
        assert h.users_collection[0].name == proxy_link.COLLECTION_NAME
        _check_convex_closed(h, tol=1e-5 * diag)
        w = world_vertices(h)
        assert np.all(w.min(axis=0) >= lo - 1e-3 * diag) and np.all(w.max(axis=0) <= hi + 1e-3 * diag)
        # two rings and two end points, plus a dome's latitude rings (dome_latitudes(10) - 1 = 2)
        # at each capped end (docs/thumbnails.md, "Rounded free ends")
        assert len(h.data.vertices) <= 2 * 10 + 2 + 2 * 2 * 10
    # the hulls follow the source
    w0 = world_vertices(hulls[0])
    src.location.x += 3.0
    bpy.context.view_layer.update()
    assert np.allclose(world_vertices(hulls[0]), w0 + np.array([3.0, 0.0, 0.0]), atol=1e-4)
    # exporting again replaces the hulls
    select_only(px)
    assert bpy.ops.skelform.export_collision(segments=6) == {"FINISHED"}
    again = sorted(o.name for o in bpy.data.objects if o.get("skelform_result") == "collision"
                   and o.get("skelform_source") == "Crate")
    assert again == names
    # the FBX holds the source and the hulls by name
    fbx = tmp_path / "crate.fbx"
    assert fbx.is_file() and fbx.stat().st_size > 1000
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".")]
    remove([o for o in bpy.data.objects if o.get("skelform_source") == "Crate"] + [src])
    before = set(bpy.data.objects)
    bpy.ops.import_scene.fbx(filepath=str(fbx))
    new = [o for o in bpy.data.objects if o not in before]
    try:
        got = sorted(o.name for o in new if o.type == "MESH")
        assert got == sorted(names + ["Crate"])
        imported = {o.name: o for o in new}
        for n in names:
            assert imported[n].parent is imported["Crate"]
            assert set(_edge_face_counts(imported[n].data).values()) == {2}
    finally:
        remove(new)


def test_hulls_deterministic_and_reported_without_source(clean):
    src = sample_object("Det")
    px = generate(src, 7)
    select_only(px)
    bpy.ops.skelform.export_collision(segments=8)
    first = [np.array([v.co for v in o.data.vertices]) for o in sorted(
        (o for o in bpy.data.objects if o.get("skelform_source") == "Det" and o.get("skelform_result") == "collision"),
        key=lambda o: o.name)]
    select_only(px)
    bpy.ops.skelform.export_collision(segments=8)
    second = [np.array([v.co for v in o.data.vertices]) for o in sorted(
        (o for o in bpy.data.objects if o.get("skelform_source") == "Det" and o.get("skelform_result") == "collision"),
        key=lambda o: o.name)]
    assert len(first) == 7 and all(np.array_equal(a, b) for a, b in zip(first, second))
    # a name taken by another object is reported, nothing is overwritten
    remove([bpy.data.objects["UCX_Det_03"]])
    other = bpy.data.objects.new("UCX_Det_03", None)
    bpy.context.scene.collection.objects.link(other)
    select_only(px)
    with pytest.raises(RuntimeError, match="UCX_Det_03"):
        bpy.ops.skelform.export_collision(segments=8)
    assert other.name == "UCX_Det_03" and other.get("skelform_result") is None


def test_renamed_source_keeps_its_proxy(clean):
    src = sample_object("OldName")
    px = generate(src, 7)
    select_only(px)
    assert bpy.ops.skelform.export_collision(segments=6) == {"FINISHED"}
    src.name = "NewName"
    assert common.result_source(px) is src
    src.hide_set(False)
    assert bpy.ops.skelform.toggle_visibility(what="SOURCES") == {"FINISHED"}
    assert src.hide_get()
    src.hide_set(False)
    select_only(px)
    assert bpy.ops.skelform.export_collision(segments=6) == {"FINISHED"}
    hulls = sorted(o.name for o in bpy.data.objects if o.get("skelform_result") == "collision")
    assert hulls == ["UCX_NewName_%02d" % k for k in range(1, 8)]
