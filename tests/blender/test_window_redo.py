"""F9 / Adjust Last Operation in a real Blender window (Xvfb): after an interactive run of
Generate Thumbnail Proxy or Decompose into Parts, redo with new values re-runs the operator and
replaces its result. window_redo_script.py drives the window; this test checks what it saw."""

import json
import os
import shutil
import subprocess

import bpy
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.fixture(scope="module")
def seen(tmp_path_factory):
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        pytest.skip("xvfb-run is missing (Debian xvfb; scripts/setup.sh installs it)")
    out = str(tmp_path_factory.mktemp("redo") / "redo.json")
    cmd = [xvfb, "-a", "-s", "-screen 0 1280x800x24", bpy.app.binary_path, "--factory-startup",
           "--python", os.path.join(HERE, "window_redo_script.py"), "--", out]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert os.path.exists(out), proc.stdout[-3000:] + proc.stderr[-3000:]
    with open(out) as f:
        data = json.load(f)
    assert data["error"] is None, data["error"]
    return {k: v for step in data["steps"] for k, v in step.items()}


def test_generate_redo_reruns_with_new_values(seen):
    assert seen["invoke_generate"] == ["RUNNING_MODAL"]  # the modal background job
    assert seen["invoke_again"] == ["CANCELLED"]  # the same object is busy: one job only
    first = seen["after_modal"]
    assert first["last_op"] == "SKELFORM_OT_generate_proxy" and first["dcylinders"] == [5]
    assert first["source_hidden"] and first["selected"] == ["Legs.proxy"]
    # With the proxy selected the redo poll holds (it failed before: "Select one or more mesh objects").
    assert seen["redo_poll"] and seen["generate_poll"]
    assert seen["after_redo"]["proxies"] == ["Legs.proxy"] and seen["after_redo"]["dcylinders"] == [9]


def test_decompose_redo_replaces_only_its_result(seen):
    assert seen["invoke_decompose"] == ["RUNNING_MODAL"]
    assert seen["after_decompose"]["last_op"] == "SKELFORM_OT_decompose_parts"
    assert seen["after_decompose"]["resolution"] == 32
    after = seen["after_decompose_redo"]
    assert after["resolution"] == 40
    assert after["objects"] == ["Legs.parts", "Legs.proxy", "Legs.skeleton"]  # the source is hidden
