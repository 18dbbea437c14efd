"""Long-lived workers (batch/pool.py) and the Dask cluster runner (batch/dask_runner.py) with
the real pipeline in plain Python: outputs byte-identical to a local run, a crashing model
recorded while the rest finish, a worker killed mid-run, retries, the up-to-date check.
The cluster is a dask-scheduler and two dask-workers on 127.0.0.1 (README "Scale-out")."""

import json
import os
import threading
import time

import pytest

from skelform import batch
from scaleout_helpers import LoopbackCluster, crashing_worker, make_library, tree_bytes

FORMATS = "seg,json,skt,obj"  # no Blender needed: tasks run in plain Python


def parse(*args):
    return batch.parse_args([str(a) for a in args])


def run(options, **backend_fields):
    logs = []
    fields = dict(preflight=batch.native_preflight, log=logs.append)
    fields.update(backend_fields)
    return batch.run_batch(options, batch.Backend(**fields)), logs


def report(out):
    return json.load(open(os.path.join(out, "report.json")))["models"]


def test_pool_outputs_equal_in_process_and_one_process_per_model(native, tmp_path):
    lib = tmp_path / "lib"
    make_library(str(lib), 5)
    worker = crashing_worker(str(tmp_path))
    common = ("--input", lib, "--resolution", 32, "--formats", FORMATS)
    code, _ = run(parse(*common, "--output", tmp_path / "inproc"))
    assert code == 0
    code, _ = run(parse(*common, "--output", tmp_path / "pool", "--jobs", 2), worker_command=worker)
    assert code == 0
    code, _ = run(parse(*common, "--output", tmp_path / "one", "--jobs", 2, "--models-per-worker", 1),
                  worker_command=worker)
    assert code == 0
    ref = tree_bytes(tmp_path / "inproc")
    assert len(ref) >= 5 * 8
    assert tree_bytes(tmp_path / "pool") == ref
    assert tree_bytes(tmp_path / "one") == ref
    assert not [n for n in os.listdir(tmp_path / "pool") if n.startswith(".")]  # job records removed


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    pytest.importorskip("distributed", reason="python3-distributed (scripts/setup.sh installs it)")
    c = LoopbackCluster(str(tmp_path_factory.mktemp("dask_logs")), workers=2)
    yield c
    c.close()


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    d = tmp_path_factory.mktemp("cluster")
    paths = make_library(str(d / "lib"), 50, crash=True)
    assert len(paths) == 50
    return d, paths


@pytest.fixture(scope="module")
def local_run(native, library):
    d, _ = library
    out = d / "local"
    code, _ = run(parse("--input", d / "lib", "--output", out, "--resolution", 32, "--formats", FORMATS, "--jobs", 2),
                  worker_command=crashing_worker(str(d)))
    assert code == 1  # crash_me
    return out


def test_cluster_run_with_a_worker_killed_mid_run(native, cluster, library, local_run):
    d, paths = library
    out = d / "cluster"
    options = parse("--input", d / "lib", "--output", out, "--resolution", 32, "--formats", FORMATS,
                    "--scheduler", cluster.address, "--chunk-size", 3)
    result = {}

    def client():
        result["code"], result["logs"] = run(options, plain_worker_command=crashing_worker(str(d)))

    t = threading.Thread(target=client, daemon=True)
    t.start()
    deadline = time.monotonic() + 240
    killed_at = None
    while t.is_alive() and time.monotonic() < deadline:
        try:
            done = sum(1 for m in report(out) if "total_ms" in m)
        except (OSError, ValueError):
            done = 0
        if killed_at is None and done >= 9:
            cluster.kill("worker1")  # mid-run: a chunk of it is lost, the scheduler moves it
            killed_at = done
        time.sleep(0.2)
    t.join(timeout=max(1, deadline - time.monotonic()))
    assert not t.is_alive(), "cluster run did not finish in time"
    assert killed_at is not None and killed_at < 50, killed_at
    assert "Remove worker" in cluster.log("scheduler")
    logs = result["logs"]
    assert result["code"] == 1, logs  # crash_me failed
    recs = report(out)
    assert sorted(m["input"] for m in recs) == paths  # all 50, each once
    by_name = {m["name"]: m for m in recs}
    assert len(by_name) == 50
    assert by_name["crash_me"]["error"].startswith("worker: crashed (signal 6)"), by_name["crash_me"]
    assert all(m["error"] is None for n, m in by_name.items() if n != "crash_me")
    # Each model was reported once by the client, and progress was shown.
    for n in by_name:
        assert sum(1 for line in logs if line.startswith("[") and f"] {n}:" in line) == 1, n
    assert any(line.startswith("[cluster] 50/50 models") for line in logs), logs[-3:]
    assert any("models/min, ETA" in line for line in logs)
    # Outputs equal the local run's, byte for byte, and nothing else is left in the folder.
    assert tree_bytes(out) == tree_bytes(local_run)
    assert sorted(os.listdir(out)) == sorted(os.listdir(local_run))
    # A re-run after the crash finishes only the rest (here: the crashed model again).
    code, logs2 = run(options, plain_worker_command=crashing_worker(str(d)))
    assert code == 1
    assert sum("[skip]" in line for line in logs2) == 49
    assert any(line.startswith("[cluster] 1/1 models") for line in logs2), logs2


def test_cluster_task_error_retried_once_then_recorded(native, cluster, tmp_path):
    lib = tmp_path / "lib"
    make_library(str(lib), 2)
    out = tmp_path / "out"
    code, logs = run(parse("--input", lib, "--output", out, "--resolution", 32, "--formats", FORMATS,
                           "--scheduler", cluster.address, "--chunk-size", 2),
                     plain_worker_command=[str(tmp_path / "no-such-worker")])
    assert code == 1
    assert sum("retrying once" in line for line in logs) == 1, logs
    recs = report(out)
    assert len(recs) == 2
    assert all(m["error"].startswith("cluster: the task failed twice: FileNotFoundError") for m in recs), recs


def test_unreachable_scheduler_is_one_clear_error(native, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from skelform.batch import dask_runner
    from scaleout_helpers import free_port

    monkeypatch.setattr(dask_runner, "CONNECT_TIMEOUT_S", 2.0)
    lib = tmp_path / "lib"
    make_library(str(lib), 1)
    o = parse("--input", lib, "--output", tmp_path / "o", "--formats", "seg", "--resolution", 32,
              "--scheduler", f"tcp://127.0.0.1:{free_port()}")
    with pytest.raises(batch.BatchError, match="cannot reach the Dask scheduler"):
        run(o)
