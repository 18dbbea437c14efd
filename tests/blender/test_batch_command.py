"""The headless batch command (scripts/batch_thumbnails.py) run as a Blender subprocess:
parts.seg with one line per input face (OBJ, OFF, PLY quads; STL via Blender's importer),
skeleton.json, report.json, broken files skipped and reported, exit status, PNG stills,
up-to-date skipping, worker isolation."""

import json
import os

import bpy
import numpy as np
import pytest

from conftest import BATCH_SCRIPT, new_object, run_batch
from fixture_meshes import triangles_of, write_obj, write_off, write_ply, write_stl, write_x3d
from skelform.blender import mesh_io

# Formats whose importer this Blender may lack (X3D/VRML: not bundled from 4.2; Collada: gone in
# 5.0, absent from Debian's 4.3): with it, the file is read; without, the report names what to
# enable or convert to, as the batch's error, not a traceback.
HAS_X3D_IMPORTER = mesh_io._operator("import_scene.x3d") is not None
HAS_COLLADA = mesh_io._operator("wm.collada_import") is not None and mesh_io._operator("wm.collada_export") is not None


def read_report(out):
    with open(os.path.join(out, "report.json")) as f:
        doc = json.load(f)
    return {m["name"]: m for m in doc["models"]}


def read_seg(path):
    with open(path) as f:
        lines = f.read().splitlines()
    return np.array([int(s) for s in lines])


def _export_with_blender(d, verts, faces):
    """glTF binary (and Collada, where this Blender has it) copies written by Blender's own
    exporters (the glTF importer needs the numpy.bool workaround in skelform.blender.mesh_io)."""
    ob = new_object("legbox_export", verts, faces)
    me = ob.data
    from skelform.blender import compat

    for o in compat.view_layer_objects(bpy.context.view_layer):  # re-synced: `ob` is listed
        o.select_set(o is ob)
    try:
        bpy.ops.export_scene.gltf(filepath=str(d / "legbox_glb.glb"), export_format="GLB", use_selection=True)
        if HAS_COLLADA:
            bpy.ops.wm.collada_export(filepath=str(d / "legbox_dae.dae"), selected=True)
        else:  # no exporter either: any .dae then meets the missing importer
            (d / "legbox_dae.dae").write_text('<?xml version="1.0"?><COLLADA version="1.4.1"/>\n')
    finally:
        bpy.data.objects.remove(ob)
        bpy.data.meshes.remove(me)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, quad_mesh):
    verts, faces = quad_mesh
    d = tmp_path_factory.mktemp("batch_inputs")
    write_obj(d / "legbox_obj.obj", verts, faces)
    write_off(d / "legbox_off.off", verts, faces)
    write_ply(d / "legbox_ply.ply", verts, faces)
    write_stl(d / "legbox_stl.stl", verts, faces)
    write_x3d(d / "legbox_x3d.x3d", verts, faces)  # read with the 'rU' workaround in 3.4
    _export_with_blender(d, verts, faces)
    bad = d / "bad"
    bad.mkdir()
    off_text = (d / "legbox_off.off").read_text()
    (bad / "truncated.off").write_text(off_text[: len(off_text) // 2])
    (bad / "random.obj").write_bytes(np.random.default_rng(7).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    return d, len(faces)


@pytest.fixture(scope="module")
def batch_run(inputs, tmp_path_factory):
    d, _ = inputs
    out = tmp_path_factory.mktemp("batch_out")
    code, log = run_batch("--input", d, "--output", out, "--resolution", 40, "--formats", "seg,json")
    return out, code, log


def test_exit_status_nonzero_when_a_file_failed(batch_run):
    out, code, log = batch_run
    assert code == 1, log


@pytest.mark.parametrize("name", ["legbox_obj", "legbox_off", "legbox_ply"])
def test_seg_one_line_per_polygon(batch_run, inputs, name):
    out, code, log = batch_run
    _, num_faces = inputs
    rec = read_report(out)[name]
    assert rec["error"] is None, (rec, log)
    assert rec["faces"] == num_faces
    labels = read_seg(os.path.join(out, name, "parts.seg"))
    assert len(labels) == num_faces
    assert labels.min() >= 0 and labels.max() < rec["parts"]
    assert rec["pipeline_ms"] > 0 and rec["timings_ms"]


def test_same_labels_for_the_same_mesh_in_every_format(batch_run):
    out, _, _ = batch_run
    seg = {n: read_seg(os.path.join(out, n, "parts.seg")) for n in ("legbox_obj", "legbox_off", "legbox_ply")}
    # OBJ and OFF go through the same native reader: identical. PLY goes through Blender, which
    # stores float32 coordinates, so a few faces on a voxel boundary may flip: same face order
    # shows as near-total agreement.
    assert np.array_equal(seg["legbox_obj"], seg["legbox_off"])
    assert (seg["legbox_obj"] == seg["legbox_ply"]).mean() > 0.9


def test_stl_through_blender_importer(batch_run, quad_mesh):
    out, _, log = batch_run
    rec = read_report(out)["legbox_stl"]
    assert rec["error"] is None, (rec, log)
    assert rec["faces"] == triangles_of(quad_mesh[1])
    assert len(read_seg(os.path.join(out, "legbox_stl", "parts.seg"))) == rec["faces"]


@pytest.mark.parametrize("name, available", [("legbox_glb", True), ("legbox_x3d", HAS_X3D_IMPORTER),
                                             ("legbox_dae", HAS_COLLADA)])
def test_gltf_x3d_collada_through_blender_importers(batch_run, quad_mesh, name, available):
    out, _, log = batch_run
    rec = read_report(out)[name]
    if not available:  # this Blender lacks the importer: a clear error naming the way out
        assert "Traceback" not in rec["error"], rec
        if name == "legbox_x3d":
            assert "no X3D/VRML importer" in rec["error"] and "Web3D X3D/VRML2 format" in rec["error"], rec
        else:
            assert "no Collada (.dae) importer" in rec["error"] and "glTF" in rec["error"], rec
        assert not os.path.exists(os.path.join(out, name, "parts.seg"))
        return
    assert rec["error"] is None, (rec, log)
    assert rec["faces"] in (len(quad_mesh[1]), triangles_of(quad_mesh[1]))  # quads, or triangulated on export
    assert len(read_seg(os.path.join(out, name, "parts.seg"))) == rec["faces"]


def test_skeleton_json(batch_run):
    out, _, _ = batch_run
    rec = read_report(out)["legbox_off"]
    with open(os.path.join(out, "legbox_off", "skeleton.json")) as f:
        doc = json.load(f)
    assert doc["format"] == "skelform.skeleton" and doc["version"] == 1
    n = len(doc["svs"]["positions"])
    assert n > 0 and len(doc["svs"]["kinds"]) == n
    assert all(0 <= a < n and 0 <= b < n for a, b in doc["edges"])
    assert doc["num_parts"] == rec["parts"] == len(doc["parts"])
    assert sum(p["voxels"] for p in doc["parts"]) > 0
    assert doc["source"]["faces"] == rec["faces"]
    # SV positions are in the input's units: inside the mesh bounds (box with legs: [-0.5, 0.5] x ...).
    pos = np.array(doc["svs"]["positions"])
    assert (pos.min(0) > [-0.6, -0.1, -0.4]).all() and (pos.max(0) < [0.6, 0.8, 0.4]).all()


@pytest.mark.parametrize("name", ["truncated", "random"])
def test_broken_files_reported_and_skipped(batch_run, name):
    out, _, log = batch_run
    rec = read_report(out)[name]
    assert rec["error"], rec
    assert not os.path.exists(os.path.join(out, name, "parts.seg"))
    assert not os.path.exists(os.path.join(out, name, "skeleton.json"))


def test_no_temporary_files_left(batch_run):
    out, _, _ = batch_run
    leftovers = [os.path.join(r, f) for r, _, fs in os.walk(out) for f in fs if f.startswith(".") or f.endswith(".tmp")]
    assert leftovers == []


@pytest.fixture(scope="module")
def png_run(inputs, tmp_path_factory):
    d, _ = inputs
    out = tmp_path_factory.mktemp("png_out")
    args = ("--input", d / "legbox_obj.obj", "--output", out, "--resolution", 40, "--render-size", 160,
            "--formats", "seg,json,png")
    first = run_batch(*args)
    second = run_batch(*args)
    forced = run_batch(*args, "--force")
    return out, first, second, forced


def test_all_good_exits_zero_and_renders_png(png_run):
    out, (code, log), _, _ = png_run
    assert code == 0, log
    from PIL import Image

    img = np.asarray(Image.open(os.path.join(out, "legbox_obj", "parts.png")).convert("RGB")).astype(int)
    assert img.shape == (160, 160, 3)
    background = img[0, 0]
    covered = (np.abs(img - background).sum(axis=2) > 30).mean()
    assert 0.05 < covered < 0.9, covered  # the model is in frame, neither missing nor clipped
    rec = read_report(out)["legbox_obj"]
    assert {"parts.seg", "skeleton.json", "parts.png"} <= set(rec["outputs"])


def test_rerun_skips_up_to_date_unless_forced(png_run):
    out, _, (code2, log2), (code3, log3) = png_run
    assert code2 == 0 and code3 == 0, (log2, log3)
    assert "[skip] legbox_obj" in log2
    assert "[skip]" not in log3


def test_isolated_workers_and_timeout(inputs, tmp_path_factory):
    d, num_faces = inputs
    out = tmp_path_factory.mktemp("jobs_out")
    code, log = run_batch("--input", d / "legbox_off.off", d / "bad" / "truncated.off", "--output", out,
                          "--resolution", 32, "--formats", "seg", "--jobs", 2)
    assert code == 1, log
    rep = read_report(out)
    assert rep["legbox_off"]["error"] is None and rep["truncated"]["error"], rep
    assert len(read_seg(os.path.join(out, "legbox_off", "parts.seg"))) == num_faces
    # The timeout clock starts when the worker begins the model (Blender's start-up is not
    # counted): a 256-resolution biped takes far longer than 0.05 s.
    out2 = tmp_path_factory.mktemp("timeout_out")
    biped = os.path.join(os.path.dirname(BATCH_SCRIPT), "..", "samples", "biped.obj")
    code, log = run_batch("--input", biped, "--output", out2, "--formats", "seg", "--resolution", 256,
                          "--timeout-per-model", 0.05)
    assert code == 1, log
    assert read_report(out2)["biped"]["error"].startswith("timeout: gave up after 0.05 s"), log
