"""Thumbnail proxies in Blender: the batch command's shape.json, thumb_<B>.json/.glb/.png for a
sample model (budgets kept, byte-identical re-runs, glb re-imported with its part colours, PNG
framed like parts.png), and the Generate Thumbnail Proxy / Re-fit Thumbnail operators."""

import json
import os
import struct

import bpy
import numpy as np
import pytest

from conftest import ROOT, recording_layout, run_batch
from proxy_support import sample_object
from skelform import api, thumbnail
from skelform.blender.operators import thumbnail_proxy as proxy_operators

SAMPLE = os.path.join(ROOT, "samples", "quadruped.obj")
BUDGETS = (7, 20, 50)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The sample through the batch twice (default formats), into two folders."""
    outs = []
    for k in range(2):
        out = tmp_path_factory.mktemp("proxy_batch_%d" % k)
        code, log = run_batch("--input", SAMPLE, "--output", out, "--render-size", 256)
        assert code == 0, log
        outs.append(out)
    return outs


def _record(out):
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)["models"][0]


def test_batch_writes_descriptors_glb_png(runs):
    d = runs[0] / "quadruped"
    names = ["shape.json", "skeleton.json", "parts.seg", "parts.png"]
    for b in BUDGETS:
        names += ["thumb_%d.json" % b, "thumb_%d.glb" % b, "thumb_%d.png" % b]
    missing = [n for n in names if not (d / n).is_file()]
    assert not missing
    assert not (d / "thumb_7.obj").exists()  # obj is not a default format
    assert not [n for n in os.listdir(d) if n.startswith(".")], "temporary files left behind"
    rec = _record(runs[0])
    assert rec["error"] is None
    assert rec["shape_bytes"] == os.path.getsize(d / "shape.json")
    for b in BUDGETS:
        assert rec["descriptor_bytes"][str(b)] == os.path.getsize(d / ("thumb_%d.json" % b))
        assert set(rec["fit_errors"][str(b)]) == {"total", "max"}
        assert "fit_%d" % b in rec["timings_ms"]
    assert "measure" in rec["timings_ms"]
    shape = thumbnail.read_shape(d / "shape.json")
    assert shape.num_parts == rec["parts"]


def test_budget_never_exceeded(runs):
    d = runs[0] / "quadruped"
    for b in BUDGETS:
        doc = json.load(open(d / ("thumb_%d.json" % b)))
        used = sum(len(p["rings"]) - 1 for p in doc["parts"])
        assert doc["budget"] == b and 1 <= used <= b
        assert thumbnail.read_thumbnail(d / ("thumb_%d.json" % b)).num_dcylinders == used
    # at 7 nothing is dropped and the whole budget is used: torso, four legs, head and tail each
    # keep a d-cylinder; when the legs are cut at the knees (more than 7 parts: the world-axis
    # grid did that, the shape's own frame does not) they are fitted whole (shape.json "limbs")
    rec = _record(runs[0])
    assert rec["parts"] >= 7 and rec["dcylinders"]["7"] == 7 and rec["dropped_parts"]["7"] == []
    if rec["parts"] > 7:
        assert json.load(open(d / "shape.json"))["limbs"]


def test_rerun_gives_identical_json(runs):
    a, b = runs[0] / "quadruped", runs[1] / "quadruped"
    for n in ["shape.json", "skeleton.json", "parts.seg"] + ["thumb_%d.json" % k for k in BUDGETS]:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def _glb_json(path):
    data = open(path, "rb").read()
    assert data[:4] == b"glTF"
    length = struct.unpack("<I", data[12:16])[0]
    return json.loads(data[20:20 + length])


def test_glb_reimports_with_part_colours(runs):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if not hasattr(np, "bool"):
            np.bool = bool  # 3.4's glTF importer and numpy 1.24 (docs/blender.md)
    d = runs[0] / "quadruped"
    for b in (7, 20):
        doc = json.load(open(d / ("thumb_%d.json" % b)))
        colors = {tuple(p["color"]) for p in doc["parts"]}
        g = _glb_json(d / ("thumb_%d.glb" % b))
        assert len(g["meshes"]) == 1 and len(g["materials"]) == len(doc["parts"])
        before = set(bpy.data.objects)
        bpy.ops.import_scene.gltf(filepath=str(d / ("thumb_%d.glb" % b)))
        new = [o for o in bpy.data.objects if o not in before]
        try:
            meshes = [o for o in new if o.type == "MESH"]
            assert len(meshes) == 1
            me = meshes[0].data
            assert len(me.materials) == len(doc["parts"])
            assert len(me.color_attributes) == 1
            ca = me.color_attributes[0]
            c = np.empty(len(ca.data) * 4, np.float32)
            ca.data.foreach_get("color_srgb", c)
            got = {tuple(int(round(v * 255)) for v in px[:3]) for px in c.reshape(-1, 4)}
            assert got == colors  # every part's colour, nothing mixed (3.4 exporter CORNER bug)
            # faces of one material carry one colour
            mi = np.empty(len(me.polygons), np.int32)
            me.polygons.foreach_get("material_index", mi)
            ls = np.empty(len(me.polygons), np.int32)
            me.polygons.foreach_get("loop_start", ls)
            if ca.domain == "CORNER":
                first = np.round(c.reshape(-1, 4)[ls, :3] * 255).astype(int)
                for k in set(mi.tolist()):
                    assert len({tuple(x) for x in first[mi == k]}) == 1
        finally:
            for o in new:
                data = o.data
                bpy.data.objects.remove(o)
                if isinstance(data, bpy.types.Mesh) and data.users == 0:
                    bpy.data.meshes.remove(data)


def _foreground_box(path):
    img = bpy.data.images.load(str(path))
    try:
        w, h = img.size
        px = np.empty(w * h * 4, np.float32)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    px = px.reshape(h, w, 4)[:, :, :3]
    bg = px[0, 0]
    fg = np.abs(px - bg).sum(axis=2) > 0.05
    ys, xs = np.nonzero(fg)
    return (xs.min(), ys.min(), xs.max(), ys.max()), fg.mean(), (w, h)


def test_png_framed_like_parts_still(runs):
    d = runs[0] / "quadruped"
    parts_box, _, size = _foreground_box(d / "parts.png")
    assert size == (256, 256)
    for b in BUDGETS:
        box, coverage, size = _foreground_box(d / ("thumb_%d.png" % b))
        assert size == (256, 256) and 0.02 < coverage < 0.8
        # The camera frames the original model, not the proxy: the proxy sits where the model is.
        if b >= 20:  # at 7 thin parts may be dropped (the tail): the box can only shrink
            assert all(abs(p - q) <= 6 for p, q in zip(box, parts_box)), (b, box, parts_box)
        else:
            assert box[0] >= parts_box[0] - 6 and box[1] >= parts_box[1] - 6, (b, box, parts_box)
            assert box[2] <= parts_box[2] + 6 and box[3] <= parts_box[3] + 6, (b, box, parts_box)


# ---------------------------------------------------------------------------------------------
# Operators




def _snapshot(ob):
    me = ob.data
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    return {"co": co, "faces": len(me.polygons), "attributes": sorted(a.name for a in me.attributes),
            "materials": len(me.materials), "matrix": np.array(ob.matrix_world), "props": sorted(ob.keys()),
            "mesh": me.name, "name": ob.name}


def _select_only(ob):
    from skelform.blender import compat

    for o in compat.view_layer_objects(bpy.context.view_layer):
        o.select_set(False)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob


def test_generate_proxy_and_refit(registered):
    src = sample_object("Quad")
    src.location = (0.5, -1.0, 0.25)
    bpy.context.view_layer.update()  # matrix_world follows the location
    before = _snapshot(src)
    _select_only(src)
    assert bpy.ops.skelform.generate_proxy.poll()
    assert bpy.ops.skelform.generate_proxy(budget=7) == {"FINISHED"}
    after = _snapshot(src)
    for k in before:
        assert np.array_equal(before[k], after[k]) if isinstance(before[k], np.ndarray) else before[k] == after[k], k
    px = bpy.data.objects.get("Quad.proxy")
    assert px is not None and px.type == "MESH" and px is not src
    assert px["skelform_source"] == "Quad" and px["skelform_dcylinders"] == 7
    me = px.data
    assert "part_id" in me.attributes and me.attributes["part_id"].domain == "FACE"
    assert len(me.materials) == 7 and len(me.color_attributes) == 1
    cached = px[proxy_operators.SHAPE_PROPERTY]
    shape = thumbnail.shape_from_json(cached)
    assert shape.num_parts == px["skelform_num_parts"]
    # the proxy lies where the (moved) source is
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    centre = co.reshape(-1, 3).mean(axis=0)
    src_co = before["co"].reshape(-1, 3) + np.array(src.location)
    lo, hi = src_co.min(axis=0), src_co.max(axis=0)
    assert np.all(centre > lo) and np.all(centre < hi)
    faces7 = len(me.polygons)

    # Re-fit: the poll needs a proxy, the count follows the budget, the source is not read
    _select_only(src)
    assert not bpy.ops.skelform.refit_proxy.poll()
    _select_only(px)
    assert bpy.ops.skelform.generate_proxy.poll()  # a selected proxy stands for its source
    src.data.vertices[0].co.x += 100.0  # a re-fit that read the mesh again would see this
    assert bpy.ops.skelform.refit_proxy(budget=20) == {"FINISHED"}
    assert px["skelform_dcylinders"] == 20 and len(px.data.polygons) > faces7
    assert px[proxy_operators.SHAPE_PROPERTY] == cached
    co = np.empty(len(px.data.vertices) * 3)
    px.data.vertices.foreach_get("co", co)
    assert co.reshape(-1, 3)[:, 0].max() < hi[0] + 1.0
    src.data.vertices[0].co.x -= 100.0

    # the panel budget re-fits the active proxy
    bpy.context.scene.skelform.proxy.budget = 50
    assert px["skelform_dcylinders"] == 50
    assert px[proxy_operators.SHAPE_PROPERTY] == cached

    # generating again replaces the proxy instead of adding Quad.proxy.001 (INVOKE_DEFAULT runs
    # execute in background mode: docs/blender.md); the proxy selected stands for its hidden source
    _select_only(px)
    assert bpy.ops.skelform.generate_proxy("INVOKE_DEFAULT", budget=7) == {"FINISHED"}
    assert [o.name for o in bpy.data.objects if o.name.startswith("Quad.proxy")] == ["Quad.proxy"]
    assert bpy.data.objects["Quad.proxy"]["skelform_dcylinders"] == 7
    for o in (bpy.data.objects["Quad.proxy"], src):
        data = o.data
        bpy.data.objects.remove(o)
        bpy.data.meshes.remove(data)


def test_refit_reports_a_bad_cache(registered):
    me = bpy.data.meshes.new("Broken.proxy")
    ob = bpy.data.objects.new("Broken.proxy", me)
    bpy.context.scene.collection.objects.link(ob)
    ob["skelform_result"] = "proxy"
    ob[proxy_operators.SHAPE_PROPERTY] = '{"format":"skelform.shape","version":99}'
    _select_only(ob)
    try:
        assert bpy.ops.skelform.refit_proxy.poll()
        with pytest.raises(RuntimeError) as info:
            bpy.ops.skelform.refit_proxy(budget=5)
        assert "Broken.proxy" in str(info.value)
    finally:
        bpy.data.objects.remove(ob)
        bpy.data.meshes.remove(me)


def test_proxy_panel_draws_budget_and_buttons(registered, monkeypatch):
    """The 'Thumbnail Proxy' sub-panel of the Skelform tab: budget, weights and both buttons;
    hidden (poll False) when the compiled module is missing."""
    import types

    from skelform import native

    calls = []

    Layout = recording_layout(calls)

    panel_cls = bpy.types.SKELFORM_PT_proxy
    assert panel_cls.bl_parent_id == "SKELFORM_PT_main"
    panel_cls.draw(types.SimpleNamespace(layout=Layout()), bpy.context)
    ops = [c[1][0] for c in calls if c[0] == "operator"]
    props = [c[1][1] for c in calls if c[0] == "prop"]
    assert ops == ["skelform.generate_proxy", "skelform.refit_proxy"] and "budget" in props and "weights" in props
    assert panel_cls.poll(bpy.context)
    monkeypatch.setattr(native, "_native", None)
    assert not panel_cls.poll(bpy.context)
    assert not bpy.ops.skelform.generate_proxy.poll()


def test_compute_proxy_reports_progress_and_cancels(registered):
    """The worker-thread half of Generate Thumbnail Proxy (interactive path): bpy-free, reports
    progress through decompose and measure, and a cancelled token stops it."""
    from skelform import native
    from skelform.core.mesh import MeshData

    verts, offsets, indices = api.read_mesh(SAMPLE)
    mesh = MeshData(vertices=np.asarray(verts), face_offsets=np.asarray(offsets),
                    face_indices=np.asarray(indices))
    seen = []
    result, shape, fr = proxy_operators.compute_proxy(mesh, 48, 9, thumbnail.DEFAULT_WEIGHTS,
                                                      progress=lambda stage, f: seen.append((stage, f)),
                                                      cancel=native.get().CancelToken())
    assert fr.thumbnail.num_dcylinders == 9 and shape.num_parts == result.num_parts
    assert len({s for s, _ in seen}) >= 3 and all(0.0 <= f <= 1.0 for _, f in seen)
    token = native.get().CancelToken()
    token.cancel()
    with pytest.raises(native.get().CancelledError):
        proxy_operators.compute_proxy(mesh, 48, 9, thumbnail.DEFAULT_WEIGHTS, cancel=token)


def test_obj_and_mtl_import_into_blender(tmp_path):
    """thumb_<B>.obj/.mtl as Blender's OBJ importer reads them: one object, one material per part
    with the part colour, faces = quads + triangles of the proxy."""
    from skelform.batch import outputs
    from skelform.core import pipeline

    verts, offsets, indices = api.read_mesh(SAMPLE)
    result = api.decompose(np.asarray(verts), (offsets, indices), resolution=48)
    thumb = thumbnail.fit(thumbnail.shape_from_decomposition(result), 9)
    mesh = thumbnail.thumbnail_mesh(thumb, n_seg=pipeline.N_SEG, quads=True)
    (tmp_path / "thumb_9.mtl").write_text(outputs.mtl_text(mesh["part_colors"]))
    (tmp_path / "thumb_9.obj").write_text(outputs.obj_text(mesh, "thumb_9.mtl", name="q"))
    before = set(bpy.data.objects)
    bpy.ops.wm.obj_import(filepath=str(tmp_path / "thumb_9.obj"))
    new = [o for o in bpy.data.objects if o not in before]
    try:
        assert len(new) == 1
        me = new[0].data
        assert len(me.polygons) == len(mesh["quads"]) + len(mesh["triangles"])
        assert len(me.vertices) == len(mesh["vertices"])
        assert sorted(m.name for m in me.materials) == sorted("part_%d" % k for k in mesh["part_colors"])
        for m in me.materials:
            k = int(m.name.split("_")[1])
            bsdf = m.node_tree.nodes.get("Principled BSDF")
            got = tuple(bsdf.inputs["Base Color"].default_value)[:3]
            want = tuple(c / 255 for c in mesh["part_colors"][k])
            assert got == pytest.approx(want, abs=2e-3), (m.name, got, want)
    finally:
        for o in new:
            data = o.data
            bpy.data.objects.remove(o)
            bpy.data.meshes.remove(data)
