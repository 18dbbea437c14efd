"""Thumbnail outputs of the batch command (issue 3, SPEC Pipeline A stage 9). bpy-free.

After the decomposition of a model, :func:`measure_and_fit` builds the shape descriptor
(stage 7) and one thumbnail per ``--budgets`` entry (stage 8), and adds to its report record:

    timings_ms["measure"], timings_ms["fit_<B>"]   native calls, milliseconds
    pipeline_ms        decompose + measure + every fit (arrays in -> descriptors out)
    shape_bytes        bytes of shape.json
    descriptor_bytes   {"<B>": bytes of thumb_<B>.json}
    descriptor_binary_bytes {"<B>": bytes of thumb_<B>.skt} (always reported; written with skt)
    fit_errors         {"<B>": {"total": E, "max": E}}  (FitResult.total_error / max_error, Eq. 3.5)
    dcylinders         {"<B>": d-cylinders used}; dropped_parts {"<B>": [part ids]} (budget < parts)
    merged_parts       {"<B>": [[part id, id of the thumbnail part now covering it], ...]} (budget < parts)

The writers registered in ``batch.OUTPUT_WRITERS`` (see :func:`register`):

    json  shape.json, thumb_<B>.json (next to the decomposition's skeleton.json)
    skt   thumb_<B>.skt, the compact binary descriptor (docs/formats.md)
    obj   thumb_<B>.obj + thumb_<B>.mtl (written here: plain text, deterministic)
    glb   thumb_<B>.glb (Blender's glTF exporter: backend.export_proxy_glb)
    png   thumb_<B>.png (Workbench, the parts.png camera rule: backend.render_proxy_png)

Every file goes through batch.atomic_write_* (temporary file + os.replace) or, for files a
Blender operator writes, a temporary name in the same folder that is renamed at the end.
"""

import time

from . import thumbnail

# Blender-side proxy meshes and OBJ files: body quads + cap triangles (thumbnail_mesh quads=True).
N_SEG = 36


def thumb_name(budget, ext):
    return "thumb_%d.%s" % (int(budget), ext)


def json_files(options):
    return ["shape.json"] + [thumb_name(b, "json") for b in options.budgets]


def skt_files(options):
    return [thumb_name(b, "skt") for b in options.budgets]


def obj_files(options):
    out = []
    for b in options.budgets:
        out += [thumb_name(b, "obj"), thumb_name(b, "mtl")]
    return out


def glb_files(options):
    return [thumb_name(b, "glb") for b in options.budgets]


def png_files(options):
    return [thumb_name(b, "png") for b in options.budgets]


# ---------------------------------------------------------------------------------------------
# Measure + fit (one model)


class ProxyResults:
    """What the thumbnail writers share for one model."""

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


def compute(result, budgets, weights):
    """Shape descriptor + fits of a decomposition -> (ProxyResults, {stage: ms})."""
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
        "fit_errors": {str(b): {"total": _r(fr.total_error), "max": _r(fr.max_error)} for b, fr in proxy.fits.items()},
        "dcylinders": {str(b): int(t.num_dcylinders) for b, t in proxy.thumbnails.items()},
        "dropped_parts": {str(b): [int(p) for p in t.dropped_parts] for b, t in proxy.thumbnails.items()},
        "merged_parts": {str(b): [[int(a), int(c)] for a, c in getattr(fr, "merged_parts", [])]
                         for b, fr in proxy.fits.items()},
        "timings_ms": {k: round(float(v), 3) for k, v in timings.items()},
    }
    pipeline = float(decompose_pipeline_ms or 0.0) + sum(float(v) for v in timings.values())
    out["pipeline_ms"] = round(pipeline, 3)
    return out


def _is_decomposition(result):
    from . import native
    if not native.available():
        return False
    return isinstance(getattr(result, "native", result), native.get().DecomposeResult)


def _r(x):
    return float("%.6g" % float(x))


def measure_and_fit(ctx):
    """batch model hook: runs after the decomposition, before the writers (ctx: ModelOutputs)."""
    options = ctx.options
    if not _is_decomposition(ctx.result):
        # A stand-in decomposition (tests of the batch core with a fake backend) has nothing to
        # measure: no thumbnails, the decomposition outputs are still written.
        ctx.proxy = None
        return
    proxy, timings = compute(ctx.result, options.budgets, options.weights)
    ctx.proxy = proxy
    fields = report_fields(proxy, timings, ctx.record.get("pipeline_ms"))
    rec = ctx.record
    rec["timings_ms"] = dict(rec.get("timings_ms") or {}, **fields.pop("timings_ms"))
    rec.update(fields)


# ---------------------------------------------------------------------------------------------
# OBJ / MTL (bpy-free, deterministic)


def _num(x):
    """Compact, locale-free, deterministic number text (6 significant digits, no -0)."""
    s = "%.6g" % float(x)
    return "0" if s in ("-0", "0") else s


def material_name(part_id):
    return "part_%d" % int(part_id)


def obj_text(mesh, mtl_filename, name="proxy"):
    """Wavefront OBJ of a thumbnail_mesh dict: `v` lines (positions as the descriptor's world
    coordinates), then per part in id order `g <name>_part_<k>` / `usemtl part_<k>` and its faces
    (body quads, then cap triangles), 1-based indices. Faces keep the mesh's outward winding."""
    import numpy as np

    verts = np.asarray(mesh["vertices"], dtype=np.float64).reshape(-1, 3)
    quads = np.asarray(mesh.get("quads", np.zeros((0, 4))), dtype=np.int64).reshape(-1, 4)
    quad_part = np.asarray(mesh.get("quad_part", np.zeros(0)), dtype=np.int64).reshape(-1)
    tris = np.asarray(mesh["triangles"], dtype=np.int64).reshape(-1, 3)
    tri_part = np.asarray(mesh["triangle_part"], dtype=np.int64).reshape(-1)
    lines = ["# Skelform thumbnail proxy (d-cylinders); one group and material per part",
             "mtllib %s" % mtl_filename, "o %s" % name]
    lines += ["v %s %s %s" % (_num(a), _num(b), _num(c)) for a, b, c in verts]
    for k in sorted(set(quad_part.tolist()) | set(tri_part.tolist())):
        lines.append("g %s_part_%d" % (name, k))
        lines.append("usemtl %s" % material_name(k))
        for q in quads[quad_part == k] + 1:
            lines.append("f %d %d %d %d" % tuple(q))
        for t in tris[tri_part == k] + 1:
            lines.append("f %d %d %d" % tuple(t))
    return "\n".join(lines) + "\n"


def mtl_text(part_colors):
    """MTL with one material per part: Kd = the part colour (sRGB 0-255 -> 0-1), matte."""
    lines = ["# Skelform thumbnail proxy materials"]
    for k in sorted(part_colors):
        r, g, b = (c / 255.0 for c in part_colors[k])
        lines += ["", "newmtl %s" % material_name(k), "Ka 0 0 0",
                  "Kd %s %s %s" % (_num(round(r, 4)), _num(round(g, 4)), _num(round(b, 4))),
                  "Ks 0 0 0", "d 1", "illum 1"]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# Writers (ctx: batch.ModelOutputs, ctx.proxy set by measure_and_fit)


def _path(ctx, name):
    import os
    return os.path.join(ctx.out_dir, name)


def write_json(ctx):
    if ctx.proxy is None:
        return
    from .batch import atomic_write_text
    atomic_write_text(_path(ctx, "shape.json"), ctx.proxy.shape_json)
    for b in ctx.options.budgets:
        atomic_write_text(_path(ctx, thumb_name(b, "json")), ctx.proxy.thumbnail_json[b])


def write_skt(ctx):
    if ctx.proxy is None:
        return
    from .batch import atomic_write_bytes
    for b in ctx.options.budgets:
        atomic_write_bytes(_path(ctx, thumb_name(b, "skt")), ctx.proxy.thumbnail_binary[b])


def write_obj(ctx):
    if ctx.proxy is None:
        return
    from .batch import atomic_write_text
    for b in ctx.options.budgets:
        mesh = ctx.proxy.mesh(b)
        mtl = thumb_name(b, "mtl")
        atomic_write_text(_path(ctx, mtl), mtl_text(mesh["part_colors"]))
        atomic_write_text(_path(ctx, thumb_name(b, "obj")), obj_text(mesh, mtl, name="%s_thumb_%d" % (ctx.model.name, b)))


def write_glb(ctx):
    if ctx.proxy is None:
        return
    from .batch import BatchError
    export = getattr(ctx.backend, "export_proxy_glb", None)
    if export is None:
        raise BatchError("glb output needs Blender: run this command inside Blender or drop glb from --formats")
    for b in ctx.options.budgets:
        export(_path(ctx, thumb_name(b, "glb")), "%s.thumb_%d" % (ctx.model.name, b), ctx.proxy.mesh(b))


def write_png(ctx):
    if ctx.proxy is None:
        return
    from .batch import BatchError
    render = getattr(ctx.backend, "render_proxy_png", None)
    if render is None:
        raise BatchError("png output needs Blender: run this command inside Blender or drop png from --formats")
    for b in ctx.options.budgets:
        render(_path(ctx, thumb_name(b, "png")), "%s.thumb_%d" % (ctx.model.name, b), ctx.proxy.mesh(b), ctx.mesh,
               ctx.options)


def register(writers, hooks):
    """Add the thumbnail outputs to batch.OUTPUT_WRITERS (format -> (files(options), writer))
    and the measure/fit step to batch.MODEL_HOOKS. json and png keep their decomposition files
    (skeleton.json, parts.png) and add the thumbnail ones."""
    def extend(fmt, files, writer):
        old = writers.get(fmt)
        if old is None:
            writers[fmt] = (files, writer)
            return
        old_files, old_writer = old

        def both(ctx):
            old_writer(ctx)
            writer(ctx)
        writers[fmt] = (lambda options: old_files(options) + files(options), both)

    extend("json", json_files, write_json)
    extend("skt", skt_files, write_skt)
    extend("glb", glb_files, write_glb)
    extend("obj", obj_files, write_obj)
    extend("png", png_files, write_png)
    hooks.append(("measure/fit", measure_and_fit))
