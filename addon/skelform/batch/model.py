"""One model: read, decompose, measure and fit, write its outputs; and the up-to-date check
against the previous report.json (bpy-free)."""

import json
import os
import time

from ..core import pipeline
from ..core.errors import BatchError
from ..core.files import file_sha256
from ..core.mesh import face_labels_of
from .inputs import ALL_EXTENSIONS, BLENDER_EXTENSIONS, NATIVE_EXTENSIONS
from .outputs import OUTPUT_WRITERS, ModelOutputs, output_files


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
        record["timings_ms"] = pipeline.timings_dict(getattr(result, "timings", None))
        pipeline_ms = getattr(result, "pipeline_ms", None)
        record["pipeline_ms"] = round(float(pipeline_ms if pipeline_ms is not None else wall_ms), 3)

        io_ms = {"read": round(read_ms, 3)}
        ctx = ModelOutputs(model, options, backend, mesh, labels, result, record, out_dir)
        stage = "measure/fit"
        ctx.proxy = measure_and_fit(result, options, record)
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


def measure_and_fit(result, options, record):
    """Shape descriptor and one thumbnail per budget of a decomposition, their numbers added to
    the report record; None for a stand-in decomposition (tests of the batch with a fake
    backend), which has nothing to measure: its decomposition outputs are still written.

    Adds timings_ms["measure"], timings_ms["fit_<B>"] (native calls, ms), pipeline_ms
    (decompose + measure + every fit), shape_bytes, descriptor_bytes {"<B>": bytes of
    thumb_<B>.json}, descriptor_binary_bytes {"<B>": bytes of thumb_<B>.skt}, fit_errors
    {"<B>": {"total", "max"}} (Eq. 3.5), dcylinders, dropped_parts and merged_parts per budget."""
    if not pipeline.is_decomposition(result):
        return None
    proxy, timings = pipeline.measure_and_fit(result, options.budgets, options.weights)
    fields = pipeline.report_fields(proxy, timings, record.get("pipeline_ms"))
    record["timings_ms"] = dict(record.get("timings_ms") or {}, **fields.pop("timings_ms"))
    record.update(fields)
    return proxy


def _describe(e):
    msg = str(e).strip() or repr(e)
    name = type(e).__name__
    return msg if isinstance(e, BatchError) else f"{name}: {msg}"


# ---------------------------------------------------------------------------------------------
# Up-to-date check


def load_previous_report(output, filename="report.json"):
    path = os.path.join(output, filename)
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
