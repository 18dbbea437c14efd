"""Long-lived Blender workers and Blender tasks on a Dask cluster (batch/pool.py,
batch/dask_runner.py) with PNG stills and .glb proxies: every file byte-identical to the
in-process run and to one Blender per model (README "Scale-out")."""

import json
import os
import signal
import socket
import subprocess
import time

import pytest

from conftest import ADDON_DIR
from fixture_meshes import write_obj, write_off, write_ply
from test_batch_command import run_batch

COMMON = ("--resolution", 32, "--formats", "seg,json,glb,png", "--render-size", 64, "--budgets", "7")


def tree_bytes(folder):
    out = {}
    for root, dirs, files in os.walk(folder):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        for n in files:
            if not n.startswith(".") and not n.startswith("report."):
                with open(os.path.join(root, n), "rb") as f:
                    out[os.path.relpath(os.path.join(root, n), folder)] = f.read()
    return out


@pytest.fixture(scope="module")
def models(tmp_path_factory, quad_mesh):
    d = tmp_path_factory.mktemp("scaleout_in")
    v, q = quad_mesh
    write_off(str(d / "legbox.off"), v, q)
    write_obj(str(d / "legbox_obj.obj"), v * [1.0, 1.5, 1.0], q)
    write_ply(str(d / "legbox_ply.ply"), v * [2.0, 1.0, 1.0], q)  # Blender's PLY importer
    return d


@pytest.fixture(scope="module")
def in_process(models, tmp_path_factory):
    out = tmp_path_factory.mktemp("scaleout_inproc")
    code, log = run_batch("--input", models, "--output", out, *COMMON)
    assert code == 0, log
    return out


def test_long_lived_blender_workers_equal_in_process(models, in_process, tmp_path):
    # (--models-per-worker 1, one Blender per model, equals them too: the plain-Python
    # test_scaleout_cluster.py checks it without Blender's start-up time per model.)
    ref = tree_bytes(in_process)
    assert {"legbox/parts.png", "legbox_ply/thumb_7.png", "legbox_obj/thumb_7.glb"} <= set(ref)
    out = tmp_path / "pool"
    code, log = run_batch("--input", models, "--output", out, *COMMON, "--jobs", 2)
    assert code == 0, log
    assert tree_bytes(out) == ref


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_blender_tasks_on_a_loopback_cluster(models, in_process, tmp_path):
    pytest.importorskip("distributed", reason="python3-distributed (scripts/setup.sh installs it)")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=ADDON_DIR)
    procs = []
    try:
        for argv in (["dask-scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                     ["dask-worker", addr, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"],
                     ["dask-worker", addr, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1"]):
            procs.append(subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                                          start_new_session=True))
            time.sleep(1.0)
        out = tmp_path / "cluster"
        code, log = run_batch("--input", models, "--output", out, *COMMON, "--scheduler", addr, "--chunk-size", 2)
        assert code == 0, log
        assert "[cluster] 3/3 models" in log, log
        assert tree_bytes(out) == tree_bytes(in_process)
        with open(out / "report.json") as f:
            assert len(json.load(f)["models"]) == 3
    finally:
        for p in procs[::-1]:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except OSError:
                pass
            p.wait(timeout=30)
