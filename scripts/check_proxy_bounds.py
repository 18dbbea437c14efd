"""Proxies stay inside their source: bounding box of every thumbnail against its mesh's.

    /usr/bin/python3 scripts/check_proxy_bounds.py [--models PATH...] [--budgets 7,20,50,200]
        [--resolution 80] [--tolerance 0.05] [--json out/eval/proxy_bounds.json]

For every model (default: samples/*.obj, ../shared/data/psb/*/*.off, ../shared/data/classic/*)
the mesh is decomposed at --resolution, measured once, and fitted at every budget. A proxy's
excess is how far its axis-aligned bounding box reaches beyond the source's on any side,
divided by the source's bounding-box diagonal (docs/thumbnails.md, "Proxies inside their
source", says why the diagonal and not the per-axis extent). Prints one line per model and
exits 1 when any excess is above --tolerance (default 0.05). No Blender needed.
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from eval_models import REPO as ROOT, budget_list, default_models, proxy_eval_parser, write_figures  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "addon"))


def bbox_excess(source_vertices, proxy_vertices):
    """Largest distance (over the 6 sides) by which the proxy's box leaves the source's, over the diagonal."""
    lo, hi = source_vertices.min(0), source_vertices.max(0)
    diag = float(np.linalg.norm(hi - lo))
    plo, phi = proxy_vertices.min(0), proxy_vertices.max(0)
    out = np.concatenate([lo - plo, phi - hi])
    return max(0.0, float(out.max())) / diag


def model_excess(path, budgets, resolution):
    """{budget: excess} of one model."""
    from skelform import api, thumbnail
    vertices, offsets, indices = api.read_mesh(path)
    result = api.decompose(vertices, (offsets, indices), resolution=resolution)
    shape = thumbnail.shape_from_decomposition(result)
    source = np.asarray(vertices, np.float64)  # converted once, not at every budget
    out = {}
    for b in budgets:
        mesh = thumbnail.thumbnail_mesh(thumbnail.fit(shape, b))
        out[b] = bbox_excess(source, mesh["vertices"])
    return out


def main(argv=None):
    ap = proxy_eval_parser(__doc__, "7,20,50,200")
    ap.add_argument("--tolerance", type=float, default=0.05)
    args = ap.parse_args(argv)
    budgets = budget_list(args)
    models = args.models or default_models()
    rows, worst = [], 0.0
    t0 = time.perf_counter()
    for path in models:
        ex = model_excess(path, budgets, args.resolution)
        name = os.path.relpath(path, ROOT)
        worst = max(worst, max(ex.values()))
        flag = "FAIL" if max(ex.values()) > args.tolerance else "ok"
        print("%-4s %-55s %s" % (flag, name, " ".join("%d:%.3f" % (b, e) for b, e in ex.items())), flush=True)
        rows.append({"model": name, "excess": {str(b): round(e, 5) for b, e in ex.items()}})
    failed = [r["model"] for r in rows if max(r["excess"].values()) > args.tolerance]
    print("%d models, budgets %s, resolution %d: worst excess %.3f of the diagonal; %d above %.2f (%.0f s)"
          % (len(rows), args.budgets, args.resolution, worst, len(failed), args.tolerance, time.perf_counter() - t0))
    if args.json:
        write_figures(args.json, {"resolution": args.resolution, "budgets": budgets, "tolerance": args.tolerance,
                                  "models": rows, "worst": round(worst, 5), "failed": failed})
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
