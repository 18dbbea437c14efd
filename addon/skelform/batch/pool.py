"""Long-lived worker processes for ``--jobs N`` / ``--timeout-per-model`` (bpy-free; README
"Scale-out").

A worker is the batch command itself started with ``--worker-serve``: it reads one job a line
on stdin (JSON: path, name, record), and for each calls the host's reset (Blender: an emptied
file, so a model never sees the data blocks of the one before), touches ``<record>.started``,
runs :func:`skelform.batch.model.process_model` -- the per-model code of every other run, so the
outputs are the same bytes -- and writes the record atomically. Blender's start-up (seconds) is
paid once per worker instead of once per model.

The parent gives each idle worker the next model, reads its record, and watches it: a worker
that exits before writing the record (a native crash, a kill), that has not begun a model
WORKER_STARTUP_GRACE_S after it got it, or that is past --timeout-per-model on one is ended
(its process group killed); that model is recorded with the error and the tail of the worker's
output for it, and a fresh worker takes the models still waiting. --models-per-worker K
replaces a worker after K models (bounded memory growth; K = 1 is the one-process-per-model
run of batch.workers).
"""

import ctypes
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import deque

from ..core.errors import BatchError
from ..core.files import atomic_write_json
from .inputs import ModelInput
from .model import new_record, process_model
from .workers import WORKER_STARTUP_GRACE_S


def serve_argv(options):
    """The options of a long-lived worker (everything that changes a model's outputs)."""
    return ["--input", "-", "--output", os.path.abspath(options.output), "--resolution", str(options.resolution),
            "--formats", ",".join(options.formats), "--render-size", str(options.render_size),
            "--up-axis", options.up_axis, "--force",
            "--budgets", ",".join(str(b) for b in options.budgets),
            "--weights", ",".join(repr(float(w)) for w in options.weights), "--worker-serve"]


def serve(options, backend):
    """Worker side: process the jobs read from stdin until it closes."""
    for line in sys.stdin:
        line = line.strip()
        if not line:
            continue
        job = json.loads(line)
        reset = getattr(backend, "reset", None)
        if reset is not None:
            reset()
        model = ModelInput(path=job["path"], name=job["name"])
        with open(job["record"] + ".started", "w"):
            pass  # the parent's --timeout-per-model clock starts now
        rec = process_model(model, options, backend)
        atomic_write_json(job["record"], rec)
        sys.stdout.flush()
    return 0


def _die_with_parent_hook():
    """A preexec_fn that SIGKILLs the child when the process that started it dies (Linux prctl
    PR_SET_PDEATHSIG), so a cluster worker that is killed leaves no batch process behind. libc
    is loaded here, in the parent, so the child only makes the one call after fork."""
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None

    def hook():
        prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG

    return hook


class _Worker:
    def __init__(self, argv, tmpdir, index, env=None, die_with_parent=False):
        self.log_path = os.path.join(tmpdir, f"worker-{index}.log")
        self.log = open(self.log_path, "wb")
        # Own process group, so a kill also ends anything the worker started.
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True, env=env,
                                     preexec_fn=_die_with_parent_hook() if die_with_parent else None)
        self.spawned = time.monotonic()
        self.done = 0
        self.job = None  # dict(model, rec, sent, began, log_offset)

    def send(self, model, rec_path):
        self.job = {"model": model, "rec": rec_path, "sent": time.monotonic(), "began": None,
                    "log_offset": os.path.getsize(self.log_path)}
        try:
            self.proc.stdin.write((json.dumps({"path": model.path, "name": model.name, "record": rec_path})
                                   + "\n").encode("utf-8"))
            self.proc.stdin.flush()
        except OSError:
            pass  # the worker is gone: seen as a crash by the poll

    def close_input(self):
        try:
            self.proc.stdin.close()
        except OSError:
            pass

    def kill(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except OSError:
            pass
        self.proc.wait()
        self.close_input()
        self.log.close()

    def tail(self, n=300):
        offset = self.job["log_offset"] if self.job else 0
        try:
            with open(self.log_path, "rb") as f:
                f.seek(offset)
                data = f.read()[-n:].decode("utf-8", "replace").strip().replace("\n", " | ")
            return f"last output: {data}" if data else "no output"
        except OSError:
            return "no output"


def run_pool(models, options, backend, on_record, workers=None, command=None, env=None, tmp_root=None,
             die_with_parent=False):
    """Process models with up to `workers` (default options.jobs) long-lived worker processes;
    on_record(record) for each model, in completion order. command: the worker argv prefix
    (default backend.worker_command); tmp_root: where the job records go (default the output
    folder)."""
    command = command or backend.worker_command
    if command is None:
        raise BatchError("this backend cannot start worker processes")
    argv = list(command) + serve_argv(options)
    limit = max(1, workers or options.jobs)
    pending = deque(models)
    pool, retired = [], []
    started = jobs_sent = 0
    tmpdir = tempfile.mkdtemp(prefix=".pool-", dir=tmp_root or options.output)
    try:
        while pending or any(w.job for w in pool):
            # Retire idle workers that have exited, are used up, or have nothing left to do
            # (input closed: they exit by themselves); start fresh ones for waiting models.
            for w in list(pool):
                used_up = options.models_per_worker and w.done >= options.models_per_worker
                if w.job is None and (not pending or used_up or w.proc.poll() is not None):
                    w.close_input()
                    pool.remove(w)
                    retired.append(w)
            while pending and len(pool) < limit:
                pool.append(_Worker(argv, tmpdir, started, env=env, die_with_parent=die_with_parent))
                started += 1
            for w in pool:
                if w.job is None and pending:
                    model = pending.popleft()
                    jobs_sent += 1
                    w.send(model, os.path.join(tmpdir, f"{jobs_sent}.json"))
            time.sleep(0.02)
            for w in list(pool):
                job = w.job
                if job is None:
                    continue
                now = time.monotonic()
                rec = _read_record(job["rec"])
                if rec is not None:
                    w.job = None
                    w.done += 1
                    on_record(rec)
                    continue
                if job["began"] is None and os.path.exists(job["rec"] + ".started"):
                    job["began"] = now
                code = w.proc.poll()
                error = None
                if code is not None:
                    rec = _read_record(job["rec"])  # written just before it exited
                    if rec is not None:
                        w.job = None
                        w.done += 1
                        on_record(rec)
                        continue
                    how = f"signal {-code}" if code < 0 else f"exit status {code}"
                    error = f"worker: crashed ({how}) before finishing"
                elif job["began"] is None and now - max(job["sent"], w.spawned) > WORKER_STARTUP_GRACE_S:
                    error = f"worker: did not start within {WORKER_STARTUP_GRACE_S:g} s"
                elif (job["began"] is not None and options.timeout_per_model is not None
                      and now - job["began"] > options.timeout_per_model):
                    error = f"timeout: gave up after {options.timeout_per_model:g} s (--timeout-per-model)"
                if error is None:
                    continue
                rec = new_record(job["model"])
                rec["error"] = f"{error}; {w.tail()}"
                rec["total_ms"] = round((now - (job["began"] or job["sent"])) * 1000.0, 3)
                w.kill()
                pool.remove(w)
                on_record(rec)
        for w in pool + retired:  # input closed: let them exit
            w.close_input()
            try:
                w.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
    finally:
        for w in pool + retired:
            if w.proc.poll() is None:
                w.kill()
            elif not w.log.closed:
                w.log.close()
        shutil.rmtree(tmpdir, ignore_errors=True)


def _read_record(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None
