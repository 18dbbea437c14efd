"""Render thumbnail proxies headless (Workbench) to one PNG, to look at what a fit change did.

    blender --background --factory-startup --python scripts/render_proxies.py -- \
        MODEL [MODEL ...] --budgets 7,20 --output out/proxies.png [--views 35:20,215:20]
        [--source ghost|none] [--resolution 80] [--fit KEY=VALUE ...] [--cell 320] [--up auto|X|Y|Z]

One row per model and view, one column per budget: the proxy in its part colours, and with
`--source ghost` (default) the source drawn as well in light grey, opaque, so what of the proxy
stands out of the source shows in colour and what stays inside is hidden. `--fit` passes keyword
options to the native fit_thumbnail (e.g. close_joint_gaps=0). A view is azimuth:elevation in
degrees (azimuth from the front, -Y, towards +X). Models are shown Z-up as the batch stills are
(OBJ files are Y-up by convention and are turned like Blender's importer does).
"""
import argparse
import math
import os
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from eval_models import fit_with_options, parse_fit_options  # noqa: E402


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("models", nargs="+")
    ap.add_argument("--budgets", default="7,20")
    ap.add_argument("--output", required=True)
    ap.add_argument("--views", default="35:20")
    ap.add_argument("--source", choices=("ghost", "none"), default="ghost")
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--fit", nargs="*", default=[])
    ap.add_argument("--cell", type=int, default=320)
    ap.add_argument("--up", default="auto")
    args = ap.parse_args(argv)

    import bpy
    from mathutils import Vector
    from PIL import Image, ImageDraw

    from skelform import api, thumbnail
    from skelform.blender import mesh_io, render

    budgets = [int(b) for b in args.budgets.split(",")]
    views = [tuple(float(x) for x in v.split(":")) for v in args.views.split(",")]
    options = parse_fit_options(args.fit)
    tmp = tempfile.mkdtemp(prefix="skelform_proxies_")
    rows = []
    for path in args.models:
        verts, offsets, indices = api.read_mesh(path)
        verts = np.asarray(verts, np.float64)
        result = api.decompose(verts, (offsets, indices), resolution=args.resolution)
        shape = thumbnail.shape_from_decomposition(result)
        up = args.up if args.up != "auto" else ("Y" if path.lower().endswith(".obj") else "Z")
        matrix = render.display_matrix(up)
        frame = np.array([(matrix @ Vector(p))[:] for p in verts])

        def obj(name, me):
            ob = bpy.data.objects.new(name, me)
            ob.matrix_world = matrix
            return ob

        source = None
        if args.source == "ghost":
            me = mesh_io.new_mesh("source", verts, offsets, indices)
            mesh_io.color_faces_by_part(me, np.zeros(len(offsets) - 1, np.int32), [(0.80, 0.80, 0.80)])
            source = obj("source", me)
        for az, el in views:
            cells = []
            for b in budgets:
                m = thumbnail.thumbnail_mesh(fit_with_options(shape, b, options))
                toff = np.arange(0, 3 * len(m["triangles"]) + 1, 3, dtype=np.int32)
                me = mesh_io.new_mesh(f"thumb{b}", m["vertices"], toff, m["triangles"].reshape(-1).astype(np.int32))
                pc = m["part_colors"]
                colors = [tuple(c / 255 for c in pc[k]) if k in pc else (0.5, 0.5, 0.5) for k in range(max(pc) + 1)]
                mesh_io.color_faces_by_part(me, m["triangle_part"], colors)
                group = [obj(f"thumb{b}", me)] + ([source] if source is not None else [])
                render.CAMERA_AZIMUTH_DEG, render.CAMERA_ELEVATION_DEG = az, el
                png = os.path.join(tmp, f"{len(rows)}_{b}.png")
                render.render_objects_png(png, group, args.cell, frame)
                bpy.data.objects.remove(group[0])
                bpy.data.meshes.remove(me)
                cells.append((png, f"{os.path.basename(path)}  B={b}  view {az:g}:{el:g}"))
            rows.append(cells)
    sheet = Image.new("RGB", (args.cell * len(budgets), args.cell * len(rows)), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for r, cells in enumerate(rows):
        for c, (png, label) in enumerate(cells):
            sheet.paste(Image.open(png).convert("RGB"), (c * args.cell, r * args.cell))
            draw.text((c * args.cell + 4, r * args.cell + 4), label, fill=(0, 0, 0))
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    sheet.save(args.output)
    print("wrote", args.output, math.prod(sheet.size), "pixels")
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    sys.exit(main(argv))
