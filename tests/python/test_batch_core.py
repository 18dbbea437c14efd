"""The bpy-free batch core (addon/skelform/batch.py) with a fake decomposition and reader:
argument checks, input discovery, per-model errors, atomic outputs, report.json, skipping.
The real pipeline through Blender is covered by tests/blender/test_batch_command.py."""

import json
import os
import types

import numpy as np
import pytest

from skelform import batch


def fake_read(path):
    text = open(path).read()
    if "BROKEN" in text:
        raise ValueError("line 2: bad number")
    # Two quads sharing an edge, and a triangle: 3 faces.
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [3, 0, 0]], float)
    return batch.MeshData(v, np.array([0, 4, 8, 11], np.int32), np.array([0, 1, 2, 3, 1, 4, 5, 2, 4, 6, 5], np.int32))


def fake_decompose(mesh, resolution):
    f = mesh.num_faces
    return types.SimpleNamespace(
        face_labels=np.arange(f) % 2, num_parts=2, sv_positions=np.zeros((3, 3)), sv_kinds=np.array([1, 2, 1]),
        edges=np.array([[0, 1], [1, 2]]), groups=[np.array([0, 1, 2])], turning_points=[np.array([], int)],
        part_voxel_counts=np.array([5, 7]), part_skeletons=[np.array([0, 1]), np.array([1, 2])],
        sv_part=np.array([0, 0, 1]), sv_radius_world=np.array([0.1, 0.2, 0.1]), base_part=0, voxel_size=0.01,
        origin=np.zeros(3), dims=(10, 11, 12), timings={"voxelize": 1.5, "thin": 0.5}, pipeline_ms=2.25)


def backend(**kw):
    fields = dict(read_native=fake_read, decompose=fake_decompose, log=lambda m: None)
    fields.update(kw)
    return batch.Backend(**fields)


@pytest.fixture
def tree(tmp_path):
    (tmp_path / "in" / "sub").mkdir(parents=True)
    (tmp_path / "in" / "a.obj").write_text("ok")
    (tmp_path / "in" / "sub" / "a.off").write_text("ok")       # same stem as a.obj
    (tmp_path / "in" / "sub" / "bad.off").write_text("OFF\nBROKEN")
    (tmp_path / "in" / "sub" / "notes.txt").write_text("ignored in folders")
    return tmp_path


def parse(*args):
    return batch.parse_args([str(a) for a in args])


def test_arguments_validated():
    with pytest.raises(SystemExit):
        parse("--input", "x", "--output", "o", "--resolution", "8")
    with pytest.raises(SystemExit):
        parse("--input", "x", "--output", "o", "--formats", "seg,gif")
    with pytest.raises(SystemExit):
        parse("--output", "o")
    o = parse("--input", "a", "b", "--input", "c", "--output", "o", "--formats", "seg,seg,json")
    assert o.inputs == ["a", "b", "c"] and o.formats == ("seg", "json") and o.resolution == 80


def test_discovery_recursive_sorted_unique_names(tree):
    models, missing = batch.discover_inputs([str(tree / "in"), str(tree / "nope.obj")])
    assert [os.path.relpath(m.path, tree / "in") for m in models] == ["a.obj", "sub/a.off", "sub/bad.off"]
    assert [m.name for m in models] == ["a", "a-off", "bad"]
    assert missing == [str(tree / "nope.obj")]


def test_run_writes_outputs_and_reports_failures(tree):
    out = tree / "out"
    o = parse("--input", tree / "in", tree / "in" / "sub" / "notes.txt", "--output", out, "--formats", "seg,json")
    assert batch.run_batch(o, backend()) == 1
    rep = json.load(open(out / "report.json"))
    recs = {m["name"]: m for m in rep["models"]}
    assert set(recs) == {"a", "a-off", "bad", "notes"}
    for key in ("name", "input", "faces", "parts", "timings_ms", "pipeline_ms", "error"):
        assert all(key in m for m in rep["models"])
    assert recs["a"]["error"] is None and recs["a"]["faces"] == 3 and recs["a"]["parts"] == 2
    assert recs["a"]["timings_ms"] == {"voxelize": 1.5, "thin": 0.5} and recs["a"]["pipeline_ms"] == 2.25
    assert "bad number" in recs["bad"]["error"]
    assert "unsupported file type" in recs["notes"]["error"]
    assert (out / "a" / "parts.seg").read_text() == "0\n1\n0\n"
    doc = json.load(open(out / "a-off" / "skeleton.json"))
    assert doc["format"] == "skelform.skeleton" and doc["version"] == 1
    assert doc["svs"]["kinds"] == ["end", "normal", "end"] and doc["parts"][1]["voxels"] == 7
    assert not (out / "bad").exists()


def test_png_without_renderer_is_a_model_error(tree):
    o = parse("--input", tree / "in" / "a.obj", "--output", tree / "out")
    assert o.formats == ("json", "glb", "png", "seg")  # the default order documented in README.md
    assert batch.run_batch(o, backend()) == 1
    rec = json.load(open(tree / "out" / "report.json"))["models"][0]
    assert "png output needs Blender" in rec["error"]


def test_all_good_exits_zero_and_rerun_skips(tree):
    calls = []

    def counting(mesh, resolution):
        calls.append(resolution)
        return fake_decompose(mesh, resolution)

    args = ("--input", tree / "in" / "a.obj", "--output", tree / "out", "--formats", "seg")
    assert batch.run_batch(parse(*args), backend(decompose=counting)) == 0
    assert batch.run_batch(parse(*args), backend(decompose=counting)) == 0
    assert len(calls) == 1
    rec = json.load(open(tree / "out" / "report.json"))["models"][0]
    assert rec.get("skipped") is True and rec["error"] is None
    assert batch.run_batch(parse(*args, "--resolution", "64"), backend(decompose=counting)) == 0
    assert batch.run_batch(parse(*args, "--resolution", "64", "--force"), backend(decompose=counting)) == 0
    assert calls == [80, 64, 64]
    (tree / "in" / "a.obj").write_text("changed")
    assert batch.run_batch(parse(*args, "--resolution", "64"), backend(decompose=counting)) == 0
    assert len(calls) == 4


def test_decompose_error_keeps_going(tree):
    def failing(mesh, resolution):
        raise MemoryError("would need 9 GB: lower the resolution")

    o = parse("--input", tree / "in", "--output", tree / "out", "--formats", "seg")
    assert batch.run_batch(o, backend(decompose=failing)) == 1
    recs = json.load(open(tree / "out" / "report.json"))["models"]
    assert len(recs) == 3
    assert all("lower the resolution" in r["error"] or "bad number" in r["error"] for r in recs)


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    p = tmp_path / "x" / "f.txt"
    batch.atomic_write_text(str(p), "one")
    batch.atomic_write_text(str(p), "two")
    assert p.read_text() == "two"
    assert os.listdir(tmp_path / "x") == ["f.txt"]
    assert oct(os.stat(p).st_mode & 0o777) != oct(0o600)


def test_seg_text_is_princeton_format():
    assert batch.seg_text(np.array([3, 0, 12])) == "3\n0\n12\n"


# A worker process that imports only the batch core and numpy (fast to start on a loaded
# machine), with the same fake reader and decomposition as above.
WORKER = r'''
import os, sys, time, types
sys.path.insert(0, {addon!r})
import numpy as np
from skelform import batch

if "slowstart" in " ".join(sys.argv):
    time.sleep(2.5)  # a slow worker start-up (like Blender's) must not count against the timeout

def read(path):
    text = open(path).read()
    if "SLEEP" in text:
        time.sleep(600)
    if "CRASH" in text:
        os.abort()
    if "BROKEN" in text:
        raise ValueError("line 2: bad number")
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0], [3, 0, 0]], float)
    return batch.MeshData(v, np.array([0, 4, 8, 11], np.int32), np.array([0, 1, 2, 3, 1, 4, 5, 2, 4, 6, 5], np.int32))

def decompose(mesh, resolution):
    return types.SimpleNamespace(face_labels=np.arange(mesh.num_faces) % 2, num_parts=2, timings={{}}, pipeline_ms=1.0)

opts = batch.parse_args(sys.argv[1:])
sys.exit(batch.run_batch(opts, batch.Backend(read_native=read, decompose=decompose, log=lambda m: None)))
'''


@pytest.fixture
def worker(tmp_path):
    import sys
    here = os.path.dirname(os.path.abspath(__file__))
    addon = os.path.join(os.path.dirname(os.path.dirname(here)), "addon")
    script = tmp_path / "worker.py"
    script.write_text(WORKER.format(addon=addon))
    return [sys.executable, str(script)]


def test_isolated_workers_record_crash_and_success(tree, worker):
    (tree / "in" / "sub" / "crash.obj").write_text("CRASH")
    o = parse("--input", tree / "in", "--output", tree / "out", "--formats", "seg", "--jobs", "3")
    assert o.isolated()
    assert batch.run_batch(o, backend(worker_command=worker)) == 1
    recs = json.load(open(tree / "out" / "report.json"))["models"]
    # Records keep the input order whatever order the workers finished in.
    assert [m["name"] for m in recs] == ["a", "a-off", "bad", "crash"]
    recs = {m["name"]: m for m in recs}
    assert recs["a"]["error"] is None and (tree / "out" / "a" / "parts.seg").read_text() == "0\n1\n0\n"
    assert recs["a-off"]["error"] is None
    assert "bad number" in recs["bad"]["error"]
    assert "crashed (signal 6)" in recs["crash"]["error"]
    assert not [n for n in os.listdir(tree / "out") if n.startswith(".")]


def test_timeout_per_model_kills_a_hanging_worker(tree, worker):
    (tree / "in" / "sub" / "sleep.obj").write_text("SLEEP")
    o = parse("--input", tree / "in" / "sub" / "sleep.obj", "--output", tree / "out", "--formats", "seg",
              "--timeout-per-model", "3")
    assert batch.run_batch(o, backend(worker_command=worker)) == 1
    rec = json.load(open(tree / "out" / "report.json"))["models"][0]
    assert rec["error"].startswith("timeout: gave up after 3 s")
    assert rec["total_ms"] < 60000


def test_failed_model_leaves_no_stale_outputs(tree):
    args = ("--input", tree / "in" / "a.obj", "--output", tree / "out", "--formats", "seg,json")
    assert batch.run_batch(parse(*args), backend()) == 0
    assert (tree / "out" / "a" / "parts.seg").exists()
    (tree / "in" / "a.obj").write_text("BROKEN now")
    assert batch.run_batch(parse(*args), backend()) == 1
    assert not (tree / "out" / "a" / "parts.seg").exists()
    assert not (tree / "out" / "a" / "skeleton.json").exists()


def test_report_names_the_model_a_crash_interrupted(tree):
    seen = {}

    def peeking(mesh, resolution):
        seen.update({m["name"]: m["error"] for m in json.load(open(tree / "out" / "report.json"))["models"]})
        return fake_decompose(mesh, resolution)

    o = parse("--input", tree / "in" / "a.obj", "--output", tree / "out", "--formats", "seg")
    assert batch.run_batch(o, backend(decompose=peeking)) == 0
    assert seen["a"].startswith("interrupted:")  # what a crash at this point would leave behind
    assert json.load(open(tree / "out" / "report.json"))["models"][0]["error"] is None


def test_timeout_excludes_worker_startup(tree, worker):
    (tree / "in" / "slowstart.obj").write_text("ok")
    o = parse("--input", tree / "in" / "slowstart.obj", "--output", tree / "out", "--formats", "seg",
              "--timeout-per-model", "1.5")
    assert batch.run_batch(o, backend(worker_command=worker)) == 0
    assert json.load(open(tree / "out" / "report.json"))["models"][0]["error"] is None
