#!/usr/bin/python3
"""Flat and axis-swapping rings of the fitted thumbnails (docs/thumbnails.md, "No twisted sheets").

    /usr/bin/python3 scripts/eval_ring_twist.py                      # samples, PSB and classic, budget 20
    /usr/bin/python3 scripts/eval_ring_twist.py --models ../shared/data/classic/spot.obj --verbose
    /usr/bin/python3 scripts/eval_ring_twist.py --budgets 7,20,50 --json out/eval/ring_twist.json

Each ring of a part is an ellipse with semi-axes (ry, rz) along the part frame's y and z axes, so
two rings of one part cannot turn against each other by an angle: what shows as a twisted sheet
is a ring that is nearly flat, or the larger semi-axis changing from y to z between consecutive
rings. Per model and budget this prints the flattest ring (min / max semi-axis), how many rings
are flatter than --flat (default 0.25), and how many pairs of consecutive rings swap their larger
axis while both are out of round by more than --round (default 0.8: min / max below it). The
same counts for the part's slices at the ring positions (what the measurements say) follow
in brackets. --verbose prints every part's rings; --save-npz DIR writes each proxy mesh as
DIR/<model>_b<budget>.npz for scripts/render_part_labels.py (--keys ours). No Blender needed.
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# The same models as the bounds check (eval_models).
from eval_models import REPO as ROOT, budget_list, default_models, proxy_eval_parser, write_figures  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "addon"))


def ring_stats(radii, flat, round_):
    """(flattest ratio, rings flatter than flat, larger-axis swaps between out-of-round neighbours)."""
    r = np.asarray(radii, np.float64).reshape(-1, 2)
    if len(r) == 0:
        return 1.0, 0, 0
    mx = r.max(1)
    ratio = np.where(mx > 0, r.min(1) / np.where(mx > 0, mx, 1), 1.0)
    larger_y = r[:, 0] > r[:, 1]
    swaps = 0
    for k in range(len(r) - 1):
        if larger_y[k] != larger_y[k + 1] and ratio[k] < round_ and ratio[k + 1] < round_:
            swaps += 1
    return float(ratio.min()), int((ratio < flat).sum()), swaps


def slice_radii_at_rings(shape_part, rings):
    """The part's measured slice semi-axes at the slices nearest each ring's x."""
    xs = np.asarray(shape_part["slice_x"])
    if len(xs) == 0:
        return np.zeros((0, 2))
    idx = [int(np.argmin(np.abs(xs - x))) for x in rings[:, 0]]
    return np.stack([np.asarray(shape_part["slice_rw"])[idx], np.asarray(shape_part["slice_rh"])[idx]], 1)


def model_stats(path, budgets, resolution, flat, round_, verbose, save_npz=None):
    from skelform import api, thumbnail
    vertices, offsets, indices = api.read_mesh(path)
    result = api.decompose(vertices, (offsets, indices), resolution=resolution)
    shape = thumbnail.shape_from_decomposition(result)
    shape_parts = {p["id"]: p for p in shape.parts}
    out = {}
    for b in budgets:
        thumb = thumbnail.fit(shape, b)
        if save_npz:
            mesh = thumbnail.thumbnail_mesh(thumb)
            os.makedirs(save_npz, exist_ok=True)
            np.savez(os.path.join(save_npz, "%s_b%d.npz" % (os.path.splitext(os.path.basename(path))[0], b)),
                     vertices=mesh["vertices"], faces=mesh["triangles"], ours=mesh["triangle_part"])
        worst, n_flat, n_swap, n_rings = 1.0, 0, 0, 0
        s_worst, s_flat, s_swap = 1.0, 0, 0
        parts = []
        for p in thumb.parts:
            rings = np.asarray(p["rings"])
            w, f, s = ring_stats(rings[:, 3:5], flat, round_)
            sl = slice_radii_at_rings(shape_parts[p["id"]], rings)
            sw, sf, ss = ring_stats(sl, flat, round_)
            worst, n_flat, n_swap, n_rings = min(worst, w), n_flat + f, n_swap + s, n_rings + len(rings)
            s_worst, s_flat, s_swap = min(s_worst, sw), s_flat + sf, s_swap + ss
            parts.append({"part": p["id"], "rings": len(rings), "flattest": round(w, 4), "flat": f, "swaps": s,
                          "slices_flattest": round(sw, 4), "slices_flat": sf, "slices_swaps": ss})
            if verbose:
                print("  budget %d part %d: %d rings, flattest %.2f, %d flat, %d swaps (slices %.2f, %d, %d)"
                      % (b, p["id"], len(rings), w, f, s, sw, sf, ss))
                for k, ring in enumerate(rings):
                    print("    ring %2d x %8.4f  ry %.4f rz %.4f   slice %.4f %.4f"
                          % (k, ring[0], ring[3], ring[4], sl[k, 0], sl[k, 1]))
        out[b] = {"rings": n_rings, "flattest": worst, "flat": n_flat, "swaps": n_swap,
                  "slices_flattest": s_worst, "slices_flat": s_flat, "slices_swaps": s_swap, "parts": parts}
    return out


def main(argv=None):
    ap = proxy_eval_parser(__doc__, "20")
    ap.add_argument("--flat", type=float, default=0.25, help="a ring flatter than this (min / max) counts as flat")
    ap.add_argument("--round", type=float, default=0.8,
                    help="a swap counts when both rings' min / max are below this")
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--save-npz", default=None, help="write every proxy mesh here (.npz)")
    args = ap.parse_args(argv)
    budgets = budget_list(args)
    models = args.models or default_models()
    t0 = time.perf_counter()
    rows = []
    totals = {b: [0, 0, 0, 0, 0] for b in budgets}  # rings, flat, swaps, slices flat, slices swaps
    for path in models:
        name = os.path.relpath(path, ROOT)
        if args.verbose:
            print(name)
        st = model_stats(path, budgets, args.resolution, args.flat, args.round, args.verbose, args.save_npz)
        print("%-50s %s" % (name, "  ".join("%d: flattest %.2f flat %d swaps %d (slices %.2f %d %d)"
                                            % (b, s["flattest"], s["flat"], s["swaps"], s["slices_flattest"],
                                               s["slices_flat"], s["slices_swaps"]) for b, s in st.items())),
              flush=True)
        for b, s in st.items():
            t = totals[b]
            for i, key in enumerate(("rings", "flat", "swaps", "slices_flat", "slices_swaps")):
                t[i] += s[key]
        rows.append({"model": name, "budgets": {str(b): s for b, s in st.items()}})
    for b, t in totals.items():
        print("budget %d: %d models, %d rings: %d flatter than %.2f, %d larger-axis swaps "
              "(slices at the rings: %d flat, %d swaps) (%.0f s)"
              % (b, len(rows), t[0], t[1], args.flat, t[2], t[3], t[4], time.perf_counter() - t0))
    if args.json:
        write_figures(args.json, {"resolution": args.resolution, "flat": args.flat, "round": args.round,
                                  "totals": {str(b): t for b, t in totals.items()}, "models": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
