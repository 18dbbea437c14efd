"""Find Similar in Blender (docs/similarity.md, "In Blender"): with a proxy or its source
selected, the nearest models of a batch output folder are listed with their stills, and Import
brings the clicked one into the scene without touching anything else."""

import json
import os
import sys
import types

import bpy
import numpy as np
import pytest

from conftest import ROOT, recording_layout
from skelform import api, thumbnail
from skelform.blender import mesh_io

sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
import similarity_shapes as shapes  # noqa: E402

SAMPLE = os.path.join(ROOT, "samples", "quadruped.obj")
RES = 40


@pytest.fixture
def clean(registered):
    before = set(bpy.data.objects)
    yield
    for o in [o for o in bpy.data.objects if o not in before]:
        bpy.data.objects.remove(o)


def _select_only(*obs):
    from skelform.blender import compat

    for o in compat.view_layer_objects(bpy.context.view_layer):  # 4.3: no stale None bases
        o.select_set(False)
    for o in obs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = obs[-1]


def _still(path, rgb):
    img = bpy.data.images.new("still", 16, 16)
    img.pixels[:] = np.tile(np.array(list(rgb) + [1.0], np.float32), 16 * 16)
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    bpy.data.images.remove(img)


def _library(folder, models):
    """A finished run's folder: thumbnails at 7/20/50, a still and an OBJ per model."""
    records = []
    for k, (name, docs) in enumerate(models.items()):
        d = os.path.join(folder, name)
        os.makedirs(d)
        for b, doc in docs.items():
            with open(os.path.join(d, "thumb_%d.json" % b), "w") as f:
                f.write(doc if isinstance(doc, str) else json.dumps(doc))
        _still(os.path.join(d, "thumb_20.png"), (0.2 * k, 0.5, 0.8))
        with open(os.path.join(d, "thumb_50.obj"), "w") as f:
            f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n")
        records.append({"name": name, "input": "/nowhere/%s.obj" % name, "error": None,
                        "dcylinders": {"7": 7, "20": 20, "50": 50}})
    with open(os.path.join(folder, "report.json"), "w") as f:
        json.dump({"format": "skelform.batch_report", "version": 1, "models": records}, f)


def test_find_similar_lists_the_nearest_and_imports_the_clicked_one(clean, tmp_path):
    verts, offsets, indices = api.read_mesh(SAMPLE)
    src = bpy.data.objects.new("animal", mesh_io.new_mesh("animal", np.asarray(verts), offsets, indices))
    bpy.context.scene.collection.objects.link(src)
    _select_only(src)
    assert bpy.ops.skelform.generate_proxy(resolution=RES, budget=9) == {"FINISHED"}
    proxy = bpy.data.objects["animal.proxy"]
    # The library holds the proxy's own thumbnails (as a batch run would write them) and others.
    shape = thumbnail.shape_from_json(proxy["skelform_shape"])
    own = {b: thumbnail.fit(shape, b).to_json() for b in (7, 20, 50)}
    folder = str(tmp_path / "library")
    _library(folder, {"same animal": own, "table": {b: shapes.table() for b in (7, 20, 50)},
                      "octopus": {b: shapes.octopus() for b in (7, 20, 50)},
                      "person": {b: shapes.biped() for b in (7, 20, 50)}})
    settings = bpy.context.scene.skelform.similar
    settings.folder = folder
    settings.top = 3
    n_src = len(src.data.vertices)
    # With the source selected (its proxy is found) and with the proxy selected: same list.
    lists = []
    for ob in (src, proxy):
        src.hide_set(False)
        _select_only(ob)
        assert bpy.ops.skelform.find_similar() == {"FINISHED"}
        lists.append([(r.name, round(r.distance, 9)) for r in settings.results])
    assert lists[0] == lists[1]
    names = [n for n, _ in lists[0]]
    assert len(names) == 3 and names[0] == "same animal" and lists[0][0][1] < 1e-6
    assert settings.query == "animal.proxy"
    assert all(os.path.isfile(r.still) for r in settings.results)
    # Import the second listed model: exactly its objects are added and made active.
    before = set(bpy.data.objects)
    assert bpy.ops.skelform.import_similar(index=1) == {"FINISHED"}
    new = [o for o in bpy.data.objects if o not in before]
    assert new and all(o.get("skelform_similar_of") == names[1] for o in new)
    assert bpy.context.view_layer.objects.active in new
    assert len(src.data.vertices) == n_src and "animal.proxy" in bpy.data.objects
    with pytest.raises(RuntimeError):
        bpy.ops.skelform.import_similar(index=10)


def test_find_similar_refuses_without_a_proxy_or_a_library(clean, tmp_path):
    me = bpy.data.meshes.new("plain")
    ob = bpy.data.objects.new("plain", me)
    bpy.context.scene.collection.objects.link(ob)
    _select_only(ob)
    bpy.context.scene.skelform.similar.folder = str(tmp_path)
    assert not bpy.ops.skelform.find_similar.poll()   # a mesh without a proxy


def test_find_similar_panel_draws(registered):
    calls = []

    Layout = recording_layout(calls)

    panel_cls = bpy.types.SKELFORM_PT_similar
    assert panel_cls.bl_parent_id == "SKELFORM_PT_main" and panel_cls.bl_category == "Skelform"
    panel_cls.draw(types.SimpleNamespace(layout=Layout()), bpy.context)
    assert "skelform.find_similar" in [c[1][0] for c in calls if c[0] == "operator"]
    assert {"folder", "top"} <= {c[1][1] for c in calls if c[0] == "prop"}
