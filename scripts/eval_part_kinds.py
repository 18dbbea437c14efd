#!/usr/bin/python3
"""Score the part labels on made-up kinds of model with exact parts (tests/python/part_kinds.py:
a vase, a cup with a handle, a bust, a flanged shaft, a fish, a mushroom, a wing nut, a shoe).

    /usr/bin/python3 scripts/eval_part_kinds.py [--resolution 128] [--option name=value ...]
        [--kinds vase cup] [--save-labels DIR]

Prints per kind: our number of parts, the exact number, the area-weighted Rand-index error
against the exact parts (docs/algorithms.md, "Segmentation scores"), the error of the one-part
answer, and the milliseconds of the decomposition; then the mean. --save-labels writes
DIR/<kind>.npz (vertices, faces, exact and our labels) for scripts/render_part_labels.py.
"""

import argparse
import os
import sys
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))
sys.path.insert(0, os.path.join(REPO, "scripts"))

import part_kinds  # noqa: E402
from eval_segmentation import load_api, parse_option, rand_index_error  # noqa: E402


def triangle_areas(verts, faces):
    p = verts[faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kinds", nargs="*", default=None, help="default: all of %s" % ", ".join(part_kinds.KINDS))
    ap.add_argument("--addon", default=os.path.join(REPO, "addon"))
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--option", action="append", type=parse_option, default=[])
    ap.add_argument("--save-labels", default=None, help="write DIR/<kind>.npz with the labels")
    args = ap.parse_args(argv)
    api = load_api(args.addon)
    options = dict(args.option)
    kinds = args.kinds or list(part_kinds.KINDS)
    print("%-14s %5s %5s %8s %9s %7s" % ("kind", "parts", "exact", "RI_err", "one part", "ms"))
    errs = []
    for kind in kinds:
        verts, faces, exact, _names = part_kinds.mesh(kind)
        w = triangle_areas(verts, faces)
        t0 = time.perf_counter()
        r = api.decompose(verts, faces, resolution=args.resolution, **options)
        ms = (time.perf_counter() - t0) * 1000.0
        ours = np.asarray(r.triangle_labels, dtype=np.int64)
        err = rand_index_error(ours, exact, w)
        one = rand_index_error(np.zeros_like(exact), exact, w)
        errs.append(err)
        print("%-14s %5d %5d %8.3f %9.3f %7.0f" % (kind, r.num_parts, len(np.unique(exact)), err, one, ms))
        if args.save_labels:
            os.makedirs(args.save_labels, exist_ok=True)
            np.savez(os.path.join(args.save_labels, kind + ".npz"), vertices=verts, faces=faces, exact=exact, ours=ours)
    print("%-14s %5s %5s %8.3f" % ("MEAN", "", "", float(np.mean(errs))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
