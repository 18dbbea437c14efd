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

from ..core import pipeline
from ..core.errors import BatchError
from ..core.files import atomic_write_bytes, atomic_write_text
from ..core.numbers import number_text
from ..core.pipeline import N_SEG, ProxyResults, report_fields  # noqa: F401 - names tests use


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


def measure_and_fit(ctx):
    """batch model hook: runs after the decomposition, before the writers (ctx: ModelOutputs)."""
    options = ctx.options
    if not pipeline.is_decomposition(ctx.result):
        # A stand-in decomposition (tests of the batch core with a fake backend) has nothing to
        # measure: no thumbnails, the decomposition outputs are still written.
        ctx.proxy = None
        return
    proxy, timings = pipeline.measure_and_fit(ctx.result, options.budgets, options.weights)
    ctx.proxy = proxy
    fields = pipeline.report_fields(proxy, timings, ctx.record.get("pipeline_ms"))
    rec = ctx.record
    rec["timings_ms"] = dict(rec.get("timings_ms") or {}, **fields.pop("timings_ms"))
    rec.update(fields)


# ---------------------------------------------------------------------------------------------
# OBJ / MTL (bpy-free, deterministic)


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
    lines += ["v %s %s %s" % (number_text(a), number_text(b), number_text(c)) for a, b, c in verts]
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
                  "Kd %s %s %s" % (number_text(round(r, 4)), number_text(round(g, 4)), number_text(round(b, 4))),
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
    atomic_write_text(_path(ctx, "shape.json"), ctx.proxy.shape_json)
    for b in ctx.options.budgets:
        atomic_write_text(_path(ctx, thumb_name(b, "json")), ctx.proxy.thumbnail_json[b])


def write_skt(ctx):
    if ctx.proxy is None:
        return
    for b in ctx.options.budgets:
        atomic_write_bytes(_path(ctx, thumb_name(b, "skt")), ctx.proxy.thumbnail_binary[b])


def write_obj(ctx):
    if ctx.proxy is None:
        return
    for b in ctx.options.budgets:
        mesh = ctx.proxy.mesh(b)
        mtl = thumb_name(b, "mtl")
        atomic_write_text(_path(ctx, mtl), mtl_text(mesh["part_colors"]))
        atomic_write_text(_path(ctx, thumb_name(b, "obj")), obj_text(mesh, mtl, name="%s_thumb_%d" % (ctx.model.name, b)))


def write_glb(ctx):
    if ctx.proxy is None:
        return
    export = getattr(ctx.backend, "export_proxy_glb", None)
    if export is None:
        raise BatchError("glb output needs Blender: run this command inside Blender or drop glb from --formats")
    for b in ctx.options.budgets:
        export(_path(ctx, thumb_name(b, "glb")), "%s.thumb_%d" % (ctx.model.name, b), ctx.proxy.mesh(b))


def write_png(ctx):
    if ctx.proxy is None:
        return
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
