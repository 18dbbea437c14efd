"""--shard i/N and merge-reports (addon/skelform/batch/shards.py, report_merge.py) with the fake
decomposition of test_batch_core: the shards cover the inputs exactly once, in whatever order
the paths are given, and merge to the report of one run (README "Scale-out")."""

import json
import os
import random
import subprocess
import sys

import pytest

from skelform import batch
from skelform.batch import report_merge, shards
from test_batch_core import backend

# Fields of a record that depend on the run, not the model: compared only for presence.
TIMING_FIELDS = ("timings_ms", "pipeline_ms", "total_ms", "io_ms", "skipped")


def comparable(rec):
    return {k: v for k, v in rec.items() if k not in TIMING_FIELDS}


@pytest.fixture
def library(tmp_path):
    files = []
    for k in range(23):
        sub = tmp_path / "lib" / ("a" if k % 2 else "b") / ("deep" if k % 5 == 0 else "")
        sub.mkdir(parents=True, exist_ok=True)
        p = sub / f"m{k:02d}.{'obj' if k % 3 else 'off'}"
        p.write_text("ok" if k != 7 else "OFF\nBROKEN")  # one failing model
        files.append(str(p))
    return tmp_path, sorted(files)


def parse(*args):
    return batch.parse_args([str(a) for a in args])


def test_shard_argument_checked():
    assert parse("--input", "x", "--output", "o", "--shard", "2/3").shard == (2, 3)
    for bad in ("3/3", "1", "-1/2", "0/0", "a/b"):
        with pytest.raises(SystemExit):
            parse("--input", "x", "--output", "o", "--shard", bad)


def test_slices_cover_inputs_once_whatever_the_order(library):
    _, files = library
    models, _ = batch.discover_inputs(files)
    slices = [shards.shard_models(models, (i, 3)) for i in range(3)]
    shuffled = list(files)
    random.Random(5).shuffle(shuffled)
    models2, _ = batch.discover_inputs(shuffled)
    slices2 = [shards.shard_models(models2, (i, 3)) for i in range(3)]
    names = [[(m.path, m.name) for m in s] for s in slices]
    assert names == [[(m.path, m.name) for m in s] for s in slices2]
    covered = [m.path for s in slices for m in s]
    assert sorted(covered) == files and len(set(covered)) == len(files)
    assert all(s for s in slices)  # 23 files: every shard gets some
    # The key is relative to the inputs' common folder: the same library elsewhere, same slice.
    assert shards.shard_keys(files)[0].startswith(("a/", "b/"))


def test_shards_merge_to_the_report_of_one_run(library, tmp_path):
    root, files = library
    lib = root / "lib"
    one = tmp_path / "one"
    assert batch.run_batch(parse("--input", lib, "--output", one, "--formats", "seg,json"), backend()) == 1
    out = tmp_path / "sharded"
    for i in (2, 0, 1):
        code = batch.run_batch(parse("--input", lib, "--output", out, "--formats", "seg,json", "--shard", f"{i}/3"),
                               backend())
        assert code in (0, 1)
        assert (out / f"report.shard-{i}-of-3.json").is_file()
    assert not (out / "report.json").exists()
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.dirname(batch.__file__), "..", ".."))
    r = subprocess.run([sys.executable, "-m", "skelform.batch", "merge-reports", "--output", str(out)],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 1, r.stderr  # one model failed
    assert "23 models (22 ok, 1 failed)" in r.stdout, r.stdout
    merged = json.load(open(out / "report.json"))
    single = json.load(open(one / "report.json"))
    assert [comparable(m) for m in merged["models"]] == [comparable(m) for m in single["models"]]
    assert all(set(TIMING_FIELDS[:3]) <= set(m) for m in merged["models"])
    for m in single["models"]:
        for f in ("parts.seg", "skeleton.json"):
            if m["error"] is None:
                assert (out / m["name"] / f).read_bytes() == (one / m["name"] / f).read_bytes()
    # A re-run of a shard skips what the merged report (or its own) says is done (seg only: the
    # fake decomposition has no proxy, so its json outputs lack shape.json).
    logs = []
    batch.run_batch(parse("--input", lib, "--output", out, "--formats", "seg", "--shard", "1/3"),
                    backend(log=logs.append))
    assert any("[skip]" in line for line in logs), logs
    assert not any(line.startswith("[1/") and "FAILED" not in line and "skip" not in line for line in logs)


def test_merge_reports_missing_shard_and_duplicates(library, tmp_path):
    root, _ = library
    out = tmp_path / "o"
    for i in (0, 2):
        batch.run_batch(parse("--input", root / "lib", "--output", out, "--formats", "seg", "--shard", f"{i}/3"),
                        backend())
    with pytest.raises(batch.BatchError):
        report_merge.merge_reports(str(tmp_path / "empty"))
    records, problems = report_merge.merge_reports(str(out))
    assert any("missing shard report(s) 1/3" in p for p in problems)
    a = str(out / "report.shard-0-of-3.json")
    records, problems = report_merge.merge_reports(str(out), [a, a])
    assert problems and all("kept the first" in p for p in problems)
    assert len(records) == len(report_merge.read_report(a))


def test_report_rewrite_throttled_when_it_is_slow(tmp_path, monkeypatch):
    """batch.run rewrites report.json after a model only when the last rewrite took under a
    tenth of the time since: a slow (large) report is rewritten far less often than once per
    model, and the final report still lists every model."""
    from skelform.batch import run as run_module

    lib = tmp_path / "lib"
    lib.mkdir()
    for k in range(16):
        (lib / f"m{k:02d}.obj").write_text("ok")
    real = run_module.write_report
    after_model = []

    def slow_write(output, records, filename="report.json"):
        import time
        time.sleep(0.1)  # as a report of ~1000 models takes
        if not any(str(r.get("error") or "").startswith("interrupted") for r in records):
            after_model.append(len(records))
        real(output, records, filename)

    monkeypatch.setattr(run_module, "write_report", slow_write)
    out = tmp_path / "out"
    assert batch.run_batch(parse("--input", lib, "--output", out, "--formats", "seg"), backend()) == 0
    # the first write (empty), a few after models (not 16), the final one
    assert after_model[0] == 0 and after_model[-1] == 16
    assert 1 <= len(after_model) - 2 <= 6, after_model
    assert len(json.load(open(out / "report.json"))["models"]) == 16
