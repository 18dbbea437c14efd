"""The outputs of one model and the one table of their writers (bpy-free).

Per model, in DIR/<name>/, by format (``--formats``):

    seg   parts.seg: one integer per input face, in the file's face order (Princeton .seg)
    json  skeleton.json (the refined curve skeleton, per-part data), shape.json, thumb_<B>.json
    skt   thumb_<B>.skt, the compact binary descriptor (docs/formats.md)
    obj   thumb_<B>.obj + thumb_<B>.mtl (written here: plain text, deterministic)
    glb   thumb_<B>.glb (Blender's glTF exporter: backend.export_proxy_glb)
    png   parts.png and thumb_<B>.png (Workbench stills, one camera rule: backend.render_png,
          backend.render_proxy_png)

Every file goes through core.files.atomic_write_* (temporary file + os.replace) or, for files a
Blender operator writes, a temporary name in the same folder that is renamed at the end.
:data:`OUTPUT_WRITERS` is written out here once; nothing adds to it at import time.
"""

import dataclasses
import os
from typing import Optional

from ..core.errors import BatchError
from ..core.files import atomic_write_bytes, atomic_write_json, atomic_write_text, seg_text
from ..core.mesh import MeshData
from ..core.numbers import number_text
from ..core.pipeline import ProxyResults
from ..core.skeleton_document import skeleton_document
from .cli import BatchOptions
from .inputs import ModelInput


@dataclasses.dataclass
class ModelOutputs:
    """What a writer gets: one decomposed model (proxy: its shape descriptor and thumbnails, None
    for a stand-in decomposition that has nothing to measure)."""
    model: ModelInput
    options: BatchOptions
    backend: "object"
    mesh: MeshData
    labels: "object"
    result: "object"
    record: dict
    out_dir: str
    proxy: Optional[ProxyResults] = None

    def path(self, name):
        return os.path.join(self.out_dir, name)


# ---------------------------------------------------------------------------------------------
# File names


def thumb_name(budget, ext):
    return "thumb_%d.%s" % (int(budget), ext)


def seg_files(options):
    return ["parts.seg"]


def json_files(options):
    return ["skeleton.json", "shape.json"] + [thumb_name(b, "json") for b in options.budgets]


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
    return ["parts.png"] + [thumb_name(b, "png") for b in options.budgets]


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
# Writers (one per format; the thumbnail files only when the model has a proxy)


def write_seg(m):
    atomic_write_text(m.path("parts.seg"), seg_text(m.labels))


def write_json(m):
    doc = skeleton_document(m.result, m.model.name, m.model.path, m.record["source_sha256"], m.mesh,
                            m.options.pipeline_options())
    atomic_write_json(m.path("skeleton.json"), doc)
    if m.proxy is None:
        return
    atomic_write_text(m.path("shape.json"), m.proxy.shape_json)
    for b in m.options.budgets:
        atomic_write_text(m.path(thumb_name(b, "json")), m.proxy.thumbnail_json[b])


def write_skt(m):
    if m.proxy is None:
        return
    for b in m.options.budgets:
        atomic_write_bytes(m.path(thumb_name(b, "skt")), m.proxy.thumbnail_binary[b])


def write_obj(m):
    if m.proxy is None:
        return
    for b in m.options.budgets:
        mesh = m.proxy.mesh(b)
        mtl = thumb_name(b, "mtl")
        atomic_write_text(m.path(mtl), mtl_text(mesh["part_colors"]))
        atomic_write_text(m.path(thumb_name(b, "obj")), obj_text(mesh, mtl, name="%s_thumb_%d" % (m.model.name, b)))


def write_glb(m):
    if m.proxy is None:
        return
    export = getattr(m.backend, "export_proxy_glb", None)
    if export is None:
        raise BatchError("glb output needs Blender: run this command inside Blender or drop glb from --formats")
    for b in m.options.budgets:
        export(m.path(thumb_name(b, "glb")), "%s.thumb_%d" % (m.model.name, b), m.proxy.mesh(b))


def _needs_blender_for_png():
    return BatchError("png output needs Blender: run this command inside Blender or drop png from --formats")


def write_png(m):
    if m.backend.render_png is None:
        raise _needs_blender_for_png()
    m.backend.render_png(m.path("parts.png"), m.model.name, m.mesh, m.labels, m.result, m.options)
    if m.proxy is None:
        return
    render = getattr(m.backend, "render_proxy_png", None)
    if render is None:
        raise _needs_blender_for_png()
    for b in m.options.budgets:
        render(m.path(thumb_name(b, "png")), "%s.thumb_%d" % (m.model.name, b), m.proxy.mesh(b), m.mesh, m.options)


# format -> (files it writes given the options, writer)
OUTPUT_WRITERS = {
    "seg": (seg_files, write_seg),
    "json": (json_files, write_json),
    "skt": (skt_files, write_skt),
    "glb": (glb_files, write_glb),
    "obj": (obj_files, write_obj),
    "png": (png_files, write_png),
}


def output_files(options):
    return [name for f in options.formats for name in OUTPUT_WRITERS[f][0](options)]
