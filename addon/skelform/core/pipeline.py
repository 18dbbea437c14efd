"""The decompose -> measure -> fit pipeline of one model (bpy-free).

    result = decompose(mesh, resolution)                 # parts along the curve skeleton
    proxy, timings = measure_and_fit(result, budgets, weights)   # shape descriptor, one fit per budget
    fields = report_fields(proxy, timings, pipeline_ms)  # what report.json says about them

The heavy work runs in the compiled module; every function here runs on any thread (the
Blender operators call them from a worker thread) and never touches bpy.
"""

import time

# Imported here, not inside the functions: these run on the operators' worker thread, and a
# first import there compiles the module on that thread (a fresh checkout has no .pyc), which
# crashed Blender 3.4 (a segfault in the import machinery under a running modal job).
from .. import api, native, thumbnail
from .numbers import significant

# Voxels along the longest side of a mesh.
RESOLUTION_MIN, RESOLUTION_MAX = 16, 512

# Proxy meshes (Blender objects, .glb, .obj): segments around every d-cylinder; body quads + cap
# triangles (thumbnail_mesh quads=True).
N_SEG = 36


def decompose(mesh, resolution, progress=None, cancel=None):
    """Polygon MeshData -> skelform.api.decompose (fan-triangulated natively, one label per face)."""
    return api.decompose(mesh.vertices, (mesh.face_offsets, mesh.face_indices), resolution=int(resolution),
                         progress=progress, cancel=cancel)


def timings_dict(timings):
    """api timings (dict, list of (stage, ms) or objects with .stage/.ms) -> {stage: ms}."""
    if timings is None:
        return {}
    if isinstance(timings, dict):
        return {str(k): round(float(v), 3) for k, v in timings.items()}
    out = {}
    for t in timings:
        if isinstance(t, (tuple, list)):
            out[str(t[0])] = round(float(t[1]), 3)
        else:
            out[str(t.stage)] = round(float(t.ms), 3)
    return out


def is_decomposition(result):
    """True for a real decomposition (api.Decomposition or the native DecomposeResult); False for
    a stand-in (tests of the batch with a fake backend), which has nothing to measure."""
    if not native.available():
        return False
    return isinstance(getattr(result, "native", result), native.get().DecomposeResult)


class ProxyResults:
    """The shape descriptor and the thumbnails of one model, and their serialised forms."""

    def __init__(self, shape, shape_json, thumbnails, thumbnail_json, fits, thumbnail_binary):
        self.shape = shape
        self.shape_json = shape_json          # str
        self.thumbnails = thumbnails          # {B: Thumbnail}
        self.thumbnail_json = thumbnail_json  # {B: str}
        self.thumbnail_binary = thumbnail_binary  # {B: bytes} (thumb_<B>.skt)
        self.fits = fits                      # {B: FitResult}
        self._meshes = {}

    def mesh(self, budget):
        """thumbnail_mesh(quads=True) of budget B, computed once."""
        if budget not in self._meshes:
            self._meshes[budget] = thumbnail.thumbnail_mesh(self.thumbnails[budget], n_seg=N_SEG, quads=True)
        return self._meshes[budget]


def measure_and_fit(result, budgets, weights):
    """Shape descriptor (dissertation §3.2.2) + one fit per budget (§3.2.3, §3.3) of a
    decomposition -> (ProxyResults, {stage: ms})."""
    timings = {}
    t0 = time.perf_counter()
    shape = thumbnail.shape_from_decomposition(result)
    timings["measure"] = (time.perf_counter() - t0) * 1000.0
    thumbs, texts, fits = {}, {}, {}
    for b in budgets:
        t0 = time.perf_counter()
        fr = thumbnail.fit_result(shape, int(b), weights)
        timings["fit_%d" % b] = (time.perf_counter() - t0) * 1000.0
        fits[b] = fr
        thumbs[b] = fr.thumbnail
        texts[b] = thumbnail.thumbnail_to_json(fr.thumbnail)
    binary = {b: thumbnail.thumbnail_to_binary(t) for b, t in thumbs.items()}
    return ProxyResults(shape, thumbnail.shape_to_json(shape), thumbs, texts, fits, binary), timings


def report_fields(proxy, timings, decompose_pipeline_ms):
    """The report.json additions of one model (keys of budgets are strings, as JSON has them)."""
    out = {
        "shape_bytes": len(proxy.shape_json.encode("utf-8")),
        "descriptor_bytes": {str(b): len(t.encode("utf-8")) for b, t in proxy.thumbnail_json.items()},
        "descriptor_binary_bytes": {str(b): len(t) for b, t in proxy.thumbnail_binary.items()},
        "fit_errors": {str(b): {"total": significant(fr.total_error), "max": significant(fr.max_error)}
                       for b, fr in proxy.fits.items()},
        "dcylinders": {str(b): int(t.num_dcylinders) for b, t in proxy.thumbnails.items()},
        "dropped_parts": {str(b): [int(p) for p in t.dropped_parts] for b, t in proxy.thumbnails.items()},
        "merged_parts": {str(b): [[int(a), int(c)] for a, c in getattr(fr, "merged_parts", [])]
                         for b, fr in proxy.fits.items()},
        "timings_ms": {k: round(float(v), 3) for k, v in timings.items()},
    }
    pipeline = float(decompose_pipeline_ms or 0.0) + sum(float(v) for v in timings.values())
    out["pipeline_ms"] = round(pipeline, 3)
    return out


def compute_proxy(mesh, resolution, budget, weights, progress=None, cancel=None):
    """One proxy of one mesh: decompose -> shape descriptor -> fit at `budget`.
    Returns (decomposition, shape, FitResult). Runs on any thread."""
    result = decompose(mesh, resolution, progress, cancel)
    extra = {} if progress is None and cancel is None else {"progress": progress, "cancel": cancel}
    shape = thumbnail.shape_from_decomposition(result, **extra)
    if progress is not None:
        progress("fit", 0.0)
    fr = thumbnail.fit_result(shape, int(budget), weights)
    if progress is not None:
        progress("fit", 1.0)
    return result, shape, fr
