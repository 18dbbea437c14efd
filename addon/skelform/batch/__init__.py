"""Headless batch core: arguments, input discovery, per-model processing, outputs, report.json.

bpy-free. Blender-only work (importing formats Blender reads, rendering PNG stills) is passed
in as callables by the Blender side (skelform.blender.batch_backend), so everything here is
testable with plain Python and a fake decomposition.

Entry point: scripts/batch_thumbnails.py (inside Blender). Run flow:

    options = parse_args(argv)
    code = run_batch(options, backend)      # 0 = every model ok, 1 = some failed

Per model, in DIR/<name>/:
  parts.seg       one integer per input face, in the file's face order (Princeton .seg)
  skeleton.json   the refined curve skeleton and per-part data (docs/formats.md)
  parts.png       Workbench still, parts coloured, skeleton drawn (needs Blender)
and DIR/report.json, rewritten atomically after every model so an interrupted run leaves a
valid report of what finished.

Isolation (--jobs N > 1 or --timeout-per-model): every model runs in a worker process (the
backend says how to start one); a worker that crashes, hangs past the timeout or fails is
recorded with an error and the run goes on. Re-runs skip models whose source hash, options and
outputs match the previous report.json, unless --force.
"""

import argparse
import dataclasses
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Callable, Dict, List, Optional, Sequence

from ..core.errors import BatchError
from ..core.files import atomic_write_bytes, atomic_write_json, atomic_write_text, file_sha256, seg_text
from ..core.mesh import MeshData, face_labels_of, read_native_mesh
from ..core.pipeline import RESOLUTION_MAX, RESOLUTION_MIN, decompose, timings_dict
from ..core.skeleton_document import SKELETON_FORMAT, SKELETON_VERSION, SV_KIND_NAMES, skeleton_document

# Names the Blender layer, scripts and tests used before the core package existed.
default_decompose = decompose
default_read_native = read_native_mesh

REPORT_FORMAT = "skelform.batch_report"
REPORT_VERSION = 1

# Formats the batch command can write: seg (parts.seg), json (skeleton.json, shape.json,
# thumb_<B>.json), skt (thumb_<B>.skt, the compact binary descriptor), glb, obj, png.
KNOWN_FORMATS = ("seg", "json", "skt", "glb", "obj", "png")
DEFAULT_FORMATS = ("json", "glb", "png", "seg")
# Thumbnail budgets and Eq. 3.5 weights (proxy_outputs.py writes shape.json and thumb_<B>.*).
DEFAULT_BUDGETS = (7, 20, 50)
DEFAULT_WEIGHTS = (1.0 / 3, 1.0 / 3, 1.0 / 3)

# Read by the native reader so faces come in the file's order exactly.
NATIVE_EXTENSIONS = (".off", ".obj")
# Read through Blender importers (BLENDER_NOTES.md: the operators that exist in 3.4).
BLENDER_EXTENSIONS = (".stl", ".ply", ".fbx", ".glb", ".gltf", ".x3d", ".wrl", ".dae")
ALL_EXTENSIONS = NATIVE_EXTENSIONS + BLENDER_EXTENSIONS

# ---------------------------------------------------------------------------------------------
# Arguments


@dataclasses.dataclass
class BatchOptions:
    inputs: List[str]
    output: str
    resolution: int = 80
    formats: Sequence[str] = DEFAULT_FORMATS
    render_size: int = 512
    jobs: int = 1
    timeout_per_model: Optional[float] = None
    force: bool = False
    up_axis: str = "auto"  # PNG display only: which input axis points up ("auto": by file type)
    budgets: Sequence[int] = DEFAULT_BUDGETS
    weights: Sequence[float] = DEFAULT_WEIGHTS
    # Internal: run exactly one model (the parent's isolation), write its record here.
    worker_record: Optional[str] = None
    worker_name: Optional[str] = None

    def pipeline_options(self):
        """Options that change the results; a model is up to date only if these match."""
        opts = {"resolution": self.resolution}
        if tuple(self.budgets) != DEFAULT_BUDGETS or tuple(self.weights) != DEFAULT_WEIGHTS:
            opts.update(budgets=list(self.budgets), weights=list(self.weights))  # thumbnails
        return opts

    def isolated(self):
        return self.worker_record is None and (self.jobs > 1 or self.timeout_per_model is not None)


def _formats(text):
    items = [s.strip().lower() for s in text.split(",") if s.strip()]
    if not items:
        raise argparse.ArgumentTypeError("empty format list")
    unknown = [s for s in items if s not in KNOWN_FORMATS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown format(s) {', '.join(unknown)}; choose from {','.join(KNOWN_FORMATS)}")
    return tuple(dict.fromkeys(items))  # stable, no duplicates


def _resolution(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"resolution must be an integer, got {text!r}")
    if not RESOLUTION_MIN <= value <= RESOLUTION_MAX:
        raise argparse.ArgumentTypeError(
            f"resolution must be in {RESOLUTION_MIN}..{RESOLUTION_MAX} cells along the longest side, got {value}")
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def _budgets(text):
    from .. import thumbnail
    try:
        return thumbnail.parse_budgets(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def _weights(text):
    from .. import thumbnail
    try:
        return thumbnail.parse_weights(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e))


def build_parser(prog="batch_thumbnails.py", default_formats=DEFAULT_FORMATS):
    ap = argparse.ArgumentParser(
        prog=prog,
        description="Decompose meshes into parts and fit thumbnail proxies: per model parts.seg, skeleton.json, "
                    "parts.png, shape.json, thumb_<B>.json/.glb/.obj/.png; and DIR/report.json. Exit status 1 if "
                    "any model failed.")
    ap.add_argument("--input", nargs="+", action="extend", required=True, metavar="PATH",
                    help="mesh files or folders (searched recursively for " + " ".join(ALL_EXTENSIONS) + ")")
    ap.add_argument("--output", required=True, metavar="DIR", help="output folder (created)")
    ap.add_argument("--resolution", type=_resolution, default=80,
                    help=f"voxels along the longest side ({RESOLUTION_MIN}-{RESOLUTION_MAX}, default 80)")
    ap.add_argument("--formats", type=_formats, default=tuple(default_formats),
                    help="comma-separated outputs: " + ",".join(KNOWN_FORMATS) + " (default: "
                         + ",".join(default_formats) + ")")
    ap.add_argument("--budgets", type=_budgets, default=DEFAULT_BUDGETS,
                    help="thumbnail budgets, d-cylinders per model (default 7,20,50)")
    ap.add_argument("--weights", type=_weights, default=DEFAULT_WEIGHTS, metavar="W1,W2,W3",
                    help="distortion weights of Eq. 3.5 (surface, location, volume; default 1/3 each)")
    ap.add_argument("--render-size", type=_positive_int, default=512, help="PNG width and height in pixels")
    ap.add_argument("--up-axis", choices=("auto", "x", "y", "z"), default="auto",
                    help="PNG stills: the input axis shown up (auto: y for OBJ, as stored otherwise)")
    ap.add_argument("--jobs", type=_positive_int, default=1,
                    help="models processed in parallel, each in its own worker process")
    ap.add_argument("--timeout-per-model", type=_positive_float, default=None, metavar="SECONDS",
                    help="run each model in a worker process and give up on it after this long")
    ap.add_argument("--force", action="store_true", help="recompute models whose outputs are up to date")
    ap.add_argument("--worker-record", help=argparse.SUPPRESS)
    ap.add_argument("--worker-name", help=argparse.SUPPRESS)
    return ap


def parse_args(argv, prog="batch_thumbnails.py", default_formats=DEFAULT_FORMATS):
    ns = build_parser(prog, default_formats).parse_args(argv)
    return BatchOptions(inputs=list(ns.input), output=ns.output, resolution=ns.resolution, formats=ns.formats,
                        render_size=ns.render_size, jobs=ns.jobs, timeout_per_model=ns.timeout_per_model,
                        force=ns.force, up_axis=ns.up_axis, budgets=ns.budgets, weights=ns.weights,
                        worker_record=ns.worker_record, worker_name=ns.worker_name)


# ---------------------------------------------------------------------------------------------
# Input discovery


@dataclasses.dataclass
class ModelInput:
    path: str   # absolute
    name: str   # output sub-folder and report name; the stem, made unique within the run


def discover_inputs(paths):
    """Files named explicitly (any extension: an unsupported one is reported as that model's
    error) and supported files under folders, recursively, sorted. Returns (models, missing):
    missing = paths that do not exist (reported as failed models too)."""
    files, missing = [], []
    for p in paths:
        if os.path.isdir(p):
            found = []
            for root, dirs, names in os.walk(p):
                dirs.sort()
                for n in names:
                    if os.path.splitext(n)[1].lower() in ALL_EXTENSIONS:
                        found.append(os.path.join(root, n))
            files.extend(sorted(found))
        elif os.path.exists(p):
            files.append(p)
        else:
            missing.append(p)
    seen, unique = set(), []
    for f in files:
        a = os.path.abspath(f)
        if a not in seen:
            seen.add(a)
            unique.append(a)
    return assign_names(unique), missing


def assign_names(paths):
    """Stem of each file; a later file whose stem (case-insensitively) is taken gets
    <stem>-<ext> (a.obj, a.off -> a, a-off), then -2, -3... Deterministic for a given input list."""
    used, models = set(), []
    for p in paths:
        stem, ext = os.path.splitext(os.path.basename(p))
        stem = stem or "model"
        name, k = stem, 2
        if name.lower() in used and ext:
            name = f"{stem}-{ext[1:]}"
        base = name
        while name.lower() in used:
            name = f"{base}-{k}"
            k += 1
        used.add(name.lower())
        models.append(ModelInput(path=p, name=name))
    return models


# ---------------------------------------------------------------------------------------------
# Backend: how to read formats and render, and how to start a worker (all optional)


@dataclasses.dataclass
class Backend:
    # path -> MeshData for BLENDER_EXTENSIONS (None: those formats are reported as unsupported)
    read_foreign: Optional[Callable] = None
    # (path_png, model_name, mesh, face_labels, result, options) -> None
    render_png: Optional[Callable] = None
    # (path_glb, object_name, thumbnail_mesh dict) -> None; (path_png, name, thumbnail_mesh, MeshData,
    # options) -> None: the thumbnail proxies (skelform.blender.proxy)
    export_proxy_glb: Optional[Callable] = None
    render_proxy_png: Optional[Callable] = None
    # argv prefix that runs this batch command again (worker processes); None: no isolation
    worker_command: Optional[List[str]] = None
    read_native: Callable = read_native_mesh
    decompose: Callable = decompose
    # () -> None or raises BatchError: checked once before any model (a missing native module
    # is not a bad input file: stop with its one actionable message instead of failing each model)
    preflight: Optional[Callable] = None
    log: Callable = lambda msg: print(msg, flush=True)


# ---------------------------------------------------------------------------------------------
# One model


def native_preflight():
    from .. import native
    if not native.available():
        raise BatchError(native.error_message())


def new_record(model):
    return {"name": model.name, "input": model.path, "faces": None, "parts": None, "timings_ms": {},
            "pipeline_ms": None, "error": None}


def read_mesh(model, backend):
    ext = os.path.splitext(model.path)[1].lower()
    if ext in NATIVE_EXTENSIONS:
        return backend.read_native(model.path)
    if ext in BLENDER_EXTENSIONS:
        if backend.read_foreign is None:
            raise BatchError(f"{ext} files are read through Blender: run this command inside Blender")
        return backend.read_foreign(model.path)
    raise BatchError(f"unsupported file type {ext or '(none)'!r}; supported: {' '.join(ALL_EXTENSIONS)}")


@dataclasses.dataclass
class ModelOutputs:
    """What a writer gets: one decomposed model."""
    model: ModelInput
    options: BatchOptions
    backend: "Backend"
    mesh: MeshData
    labels: "object"
    result: "object"
    record: dict
    out_dir: str


def _write_seg(m):
    atomic_write_text(os.path.join(m.out_dir, "parts.seg"), seg_text(m.labels))


def _write_skeleton(m):
    doc = skeleton_document(m.result, m.model.name, m.model.path, m.record["source_sha256"], m.mesh,
                            m.options.pipeline_options())
    atomic_write_json(os.path.join(m.out_dir, "skeleton.json"), doc)


def _write_png(m):
    if m.backend.render_png is None:
        raise BatchError("png output needs Blender: run this command inside Blender or drop png from --formats")
    m.backend.render_png(os.path.join(m.out_dir, "parts.png"), m.model.name, m.mesh, m.labels, m.result, m.options)


# format -> (files it writes given the options, writer). The thumbnail issue registers its
# outputs here (shape.json and thumb_<B>.json under "json", thumb_<B>.glb under "glb", ...).
OUTPUT_WRITERS = {
    "seg": (lambda options: ["parts.seg"], _write_seg),
    "json": (lambda options: ["skeleton.json"], _write_skeleton),
    "png": (lambda options: ["parts.png"], _write_png),
}


# (stage name, hook(ctx)) run after the decomposition, before the writers; they may add to
# the record and to ctx (proxy_outputs.measure_and_fit).
MODEL_HOOKS = []

from . import outputs as proxy_outputs  # noqa: E402 - registers the thumbnail outputs and the measure/fit hook

proxy_outputs.register(OUTPUT_WRITERS, MODEL_HOOKS)


def output_files(options):
    return [name for f in options.formats for name in OUTPUT_WRITERS[f][0](options)]


def process_model(model, options, backend):
    """Read, decompose and write one model; returns its report record (never raises for a bad
    model: the error goes into the record, and outputs of an earlier run that this run did not
    rewrite are removed so the folder never pairs a failed model with stale results)."""
    record = new_record(model)
    out_dir = os.path.join(options.output, model.name)
    stage = "read"
    written = []
    t_start = time.perf_counter()
    try:
        record["source_sha256"] = file_sha256(model.path)
        record["options"] = options.pipeline_options()
        mesh = read_mesh(model, backend)
        record["faces"] = int(mesh.num_faces)
        if mesh.num_faces == 0:
            raise BatchError("the file has no faces")
        read_ms = (time.perf_counter() - t_start) * 1000.0

        stage = "decompose"
        t0 = time.perf_counter()
        result = backend.decompose(mesh, options.resolution)
        wall_ms = (time.perf_counter() - t0) * 1000.0
        labels = face_labels_of(result, mesh.num_faces)
        record["parts"] = int(result.num_parts)
        record["timings_ms"] = timings_dict(getattr(result, "timings", None))
        pipeline_ms = getattr(result, "pipeline_ms", None)
        record["pipeline_ms"] = round(float(pipeline_ms if pipeline_ms is not None else wall_ms), 3)

        io_ms = {"read": round(read_ms, 3)}
        ctx = ModelOutputs(model, options, backend, mesh, labels, result, record, out_dir)
        for stage, hook in MODEL_HOOKS:  # the thumbnail issue: measure + fit (proxy_outputs)
            hook(ctx)
        for fmt in options.formats:
            files, writer = OUTPUT_WRITERS[fmt]
            names = files(options)
            stage = ("render " if fmt == "png" else "write ") + ", ".join(names)
            t0 = time.perf_counter()
            writer(ctx)
            io_ms[fmt] = round((time.perf_counter() - t0) * 1000.0, 3)
            written.extend(names)
        record["io_ms"] = io_ms
        record["outputs"] = written
    except Exception as e:  # a bad model never stops the run
        record["error"] = f"{stage}: {_describe(e)}"
        for name in output_files(options):
            if name not in written:
                try:
                    os.unlink(os.path.join(out_dir, name))
                except OSError:
                    pass
    record["total_ms"] = round((time.perf_counter() - t_start) * 1000.0, 3)
    return record


def _describe(e):
    msg = str(e).strip() or repr(e)
    name = type(e).__name__
    return msg if isinstance(e, BatchError) else f"{name}: {msg}"


# ---------------------------------------------------------------------------------------------
# Up-to-date check


def load_previous_report(output):
    path = os.path.join(output, "report.json")
    try:
        with open(path) as f:
            doc = json.load(f)
        return {m["input"]: m for m in doc.get("models", []) if isinstance(m, dict) and "input" in m}
    except (OSError, ValueError, AttributeError, TypeError):
        return {}


def up_to_date(model, options, previous):
    rec = previous.get(model.path)
    if not rec or rec.get("error") is not None or rec.get("name") != model.name:
        return None
    if rec.get("options") != options.pipeline_options():
        return None
    needed = output_files(options)
    if not set(needed) <= set(rec.get("outputs", [])):
        return None
    out_dir = os.path.join(options.output, model.name)
    if not all(os.path.isfile(os.path.join(out_dir, n)) for n in needed):
        return None
    try:
        if file_sha256(model.path) != rec.get("source_sha256"):
            return None
    except OSError:
        return None
    kept = dict(rec)
    kept["skipped"] = True
    return kept


# ---------------------------------------------------------------------------------------------
# Worker processes


def _worker_argv(backend, model, options, record_path):
    argv = list(backend.worker_command) + [
        "--input", model.path, "--output", options.output, "--resolution", str(options.resolution),
        "--formats", ",".join(options.formats), "--render-size", str(options.render_size),
        "--up-axis", options.up_axis, "--force",
        "--budgets", ",".join(str(b) for b in options.budgets), "--weights", ",".join(repr(float(w)) for w in options.weights),
        "--worker-record", record_path, "--worker-name", model.name]
    return argv


# A worker that has not begun its model this long after it was started is given up on
# (Blender's own start-up is not counted against --timeout-per-model).
WORKER_STARTUP_GRACE_S = 120.0


def run_isolated(models, options, backend, on_record):
    """Every model in its own worker process, at most options.jobs at a time. The per-model
    timeout runs from the moment the worker begins the model (its `.started` marker), so the
    worker's start-up time does not count."""
    if backend.worker_command is None:
        raise BatchError("this backend cannot start worker processes")
    pending = list(models)
    running = []
    tmpdir = tempfile.mkdtemp(prefix=".workers-", dir=options.output)
    try:
        while pending or running:
            while pending and len(running) < options.jobs:
                model = pending.pop(0)
                rec_path = os.path.join(tmpdir, f"{model.name}.json")
                log_path = rec_path[:-5] + ".log"
                log = open(log_path, "wb")
                # Own process group, so a timeout also ends anything the worker started.
                proc = subprocess.Popen(_worker_argv(backend, model, options, rec_path), stdout=log,
                                        stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
                running.append({"model": model, "proc": proc, "rec": rec_path, "log": log, "log_path": log_path,
                                "spawned": time.monotonic(), "began": None})
            time.sleep(0.05)
            still = []
            for w in running:
                now = time.monotonic()
                if w["began"] is None and os.path.exists(w["rec"] + ".started"):
                    w["began"] = now
                code = w["proc"].poll()
                timeout = None
                if code is None and w["began"] is None and now - w["spawned"] > WORKER_STARTUP_GRACE_S:
                    timeout = f"worker: did not start within {WORKER_STARTUP_GRACE_S:g} s"
                elif (code is None and w["began"] is not None and options.timeout_per_model is not None
                      and now - w["began"] > options.timeout_per_model):
                    timeout = f"timeout: gave up after {options.timeout_per_model:g} s (--timeout-per-model)"
                if timeout is not None:
                    _kill(w["proc"])
                    w["log"].close()
                    rec = new_record(w["model"])
                    rec["error"] = f"{timeout}; {_tail(w['log_path'])}"
                    rec["total_ms"] = round((now - (w["began"] or w["spawned"])) * 1000.0, 3)
                    on_record(rec)
                    continue
                if code is None:
                    still.append(w)
                    continue
                w["log"].close()
                rec = None
                try:
                    with open(w["rec"]) as f:
                        rec = json.load(f)
                except (OSError, ValueError):
                    pass
                if rec is None:
                    rec = new_record(w["model"])
                    how = f"signal {-code}" if code < 0 else f"exit status {code}"
                    rec["error"] = f"worker: crashed ({how}) before finishing; {_tail(w['log_path'])}"
                    rec["total_ms"] = round((now - w["spawned"]) * 1000.0, 3)
                on_record(rec)
            running = still
    finally:
        for w in running:
            _kill(w["proc"])
            w["log"].close()
        for n in os.listdir(tmpdir):
            try:
                os.unlink(os.path.join(tmpdir, n))
            except OSError:
                pass
        try:
            os.rmdir(tmpdir)
        except OSError:
            pass


def _kill(proc):
    try:
        os.killpg(proc.pid, 9)
    except OSError:
        proc.kill()
    proc.wait()


def _tail(path, n=300):
    try:
        with open(path, "rb") as f:
            data = f.read()[-n:].decode("utf-8", "replace").strip().replace("\n", " | ")
        return f"last output: {data}" if data else "no output"
    except OSError:
        return "no output"


# ---------------------------------------------------------------------------------------------
# The run


def write_report(output, records):
    atomic_write_json(os.path.join(output, "report.json"),
                      {"format": REPORT_FORMAT, "version": REPORT_VERSION, "models": records}, indent=1)


def run_batch(options, backend=None):
    """Process every input; returns the exit status (0 all ok, 1 any model failed)."""
    backend = backend or Backend(preflight=native_preflight)
    if backend.preflight is not None:
        backend.preflight()
    os.makedirs(options.output, exist_ok=True)
    models, missing = discover_inputs(options.inputs)

    if options.worker_record is not None:  # one model inside a worker process
        if len(models) != 1:
            raise BatchError("a worker processes exactly one input file")
        model = ModelInput(path=models[0].path, name=options.worker_name or models[0].name)
        with open(options.worker_record + ".started", "w"):
            pass  # the parent's --timeout-per-model clock starts now, after this process's start-up
        rec = process_model(model, options, backend)
        atomic_write_json(options.worker_record, rec)
        return 0 if rec["error"] is None else 1

    order = {m.path: i for i, m in enumerate(models)}
    records = []
    for p in missing:
        rec = new_record(ModelInput(path=os.path.abspath(p), name=os.path.basename(p)))
        rec["error"] = "read: no such file or folder"
        records.append(rec)
    if not models and not missing:
        backend.log("skelform batch: no input files found")
    previous = {} if options.force else load_previous_report(options.output)

    todo = []
    for m in models:
        kept = up_to_date(m, options, previous)
        if kept is not None:
            records.append(kept)
            backend.log(f"[skip] {m.name}: up to date")
        else:
            todo.append(m)

    def on_record(rec):
        records.append(rec)
        records.sort(key=lambda r: order.get(r["input"], -1))
        write_report(options.output, records)
        status = "ok" if rec["error"] is None else "FAILED: " + rec["error"]
        backend.log(f"[{len(records)}/{len(models) + len(missing)}] {rec['name']}: faces={rec['faces']} "
                    f"parts={rec['parts']} pipeline_ms={rec['pipeline_ms']} {status}")

    write_report(options.output, records)
    if options.isolated() and todo:
        run_isolated(todo, options, backend, on_record)
    else:
        for m in todo:
            # In-process, a native crash ends the whole run; the placeholder makes report.json
            # name the model that was being processed (isolate with --jobs/--timeout-per-model).
            placeholder = new_record(m)
            placeholder["error"] = ("interrupted: the batch process ended while processing this model "
                                    "(crash or kill); rerun with --timeout-per-model to isolate it")
            write_report(options.output, sorted(records + [placeholder], key=lambda r: order.get(r["input"], -1)))
            on_record(process_model(m, options, backend))

    records.sort(key=lambda r: order.get(r["input"], -1))
    write_report(options.output, records)
    failed = [r for r in records if r["error"] is not None]
    backend.log(f"skelform batch: {len(records) - len(failed)} ok, {len(failed)} failed; "
                f"report: {os.path.join(os.path.abspath(options.output), 'report.json')}")
    return 1 if failed else 0


def main(argv=None):
    """Plain-Python entry (no Blender): OFF/OBJ only, no PNG. `python3 -m skelform.batch -- ...`"""
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--":
        argv = argv[1:]
    options = parse_args(argv, prog="python3 -m skelform.batch", default_formats=("seg", "json"))
    backend = Backend(worker_command=[sys.executable, "-m", "skelform.batch"], preflight=native_preflight)
    try:
        return run_batch(options, backend)
    except BatchError as e:
        print(f"skelform batch: {e}", file=sys.stderr, flush=True)
        return 1
