#!/usr/bin/python3
"""Rotation invariance of the part decomposition.

    /usr/bin/python3 scripts/eval_rotation.py                    # shared data + samples, 35 deg
    /usr/bin/python3 scripts/eval_rotation.py --angle 45 --models samples/quadruped.obj
    /usr/bin/python3 scripts/eval_rotation.py --json out/eval/rotation.json

Every model is decomposed as it is and once more turned by --angle degrees about one fixed axis
(--axis, default (1, 2, 3) normalised; the same faces in the same order). Printed per model:
the number of parts of both and the area-weighted Rand-index error between the two face
labellings (docs/algorithms.md, *Segmentation scores*); then the mean error and how many models
changed their number of parts. Models: the Princeton benchmark meshes (psb/*/*.off) and the
classic models (classic/*.obj) of ../shared/data next to the repository, and samples/*.obj.
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# One definition of the score, the option syntax and the module loading: the segmentation evaluation's.
from eval_segmentation import load_api, parse_option, rand_index_error  # noqa: E402,F401

from eval_models import REPO, default_models, model_name, write_figures  # noqa: E402
from eval_models import SHARED_DATA as DEFAULT_DATA  # noqa: E402


def rotation_matrix(axis, angle_deg):
    """Rodrigues: the rotation by angle_deg about axis (right-handed)."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    t = np.radians(angle_deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * (k @ k)


def face_areas(vertices, offsets, indices):
    """Area of every polygon face (fan triangulation), from CSR faces."""
    areas = np.zeros(len(offsets) - 1)
    for f in range(len(offsets) - 1):
        idx = indices[offsets[f]:offsets[f + 1]]
        p = vertices[idx]
        if len(idx) >= 3:
            c = np.cross(p[1:-1] - p[0], p[2:] - p[0])
            areas[f] = 0.5 * np.linalg.norm(c, axis=1).sum()
    return areas


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=DEFAULT_DATA)
    ap.add_argument("--models", nargs="*", default=None, help="mesh files (default: shared data and samples)")
    ap.add_argument("--angle", type=float, default=35.0)
    ap.add_argument("--axis", type=float, nargs=3, default=(1.0, 2.0, 3.0))
    ap.add_argument("--resolution", type=int, default=80)
    ap.add_argument("--addon", default=os.path.join(REPO, "addon"))
    ap.add_argument("--option", action="append", type=parse_option, default=[],
                    help="name=value of a decomposition option (repeatable), e.g. align_to_shape=false")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)

    api = load_api(args.addon)
    options = dict(args.option)
    models = args.models or default_models(args.data)
    if not models:
        sys.exit("no models found (looked in %s and samples/)" % args.data)
    rot = rotation_matrix(args.axis, args.angle)
    rows = []
    print("%-26s %6s %6s %8s %8s" % ("model", "parts", "turned", "RI err", "ms"))
    for path in models:
        vertices, off, idx = api.read_mesh(path)
        vertices = np.asarray(vertices, dtype=np.float64)
        off, idx = np.asarray(off), np.asarray(idx)
        w = face_areas(vertices, off, idx)
        t0 = time.perf_counter()
        a = api.decompose(vertices, (off, idx), resolution=args.resolution, **options)
        b = api.decompose(vertices @ rot.T, (off, idx), resolution=args.resolution, **options)
        ms = (time.perf_counter() - t0) * 1000.0
        err = max(0.0, rand_index_error(np.asarray(a.face_labels), np.asarray(b.face_labels), w))
        row = {"model": model_name(path), "parts": int(a.num_parts), "turned_parts": int(b.num_parts),
               "rand_index_error": err, "ms": ms}
        rows.append(row)
        print("%-26s %6d %6d %8.4f %8.0f" % (row["model"], row["parts"], row["turned_parts"], err, ms), flush=True)
    mean = float(np.mean([r["rand_index_error"] for r in rows]))
    changed = sum(r["parts"] != r["turned_parts"] for r in rows)
    print("mean Rand-index error (model vs turned by %g deg): %.4f; part count changed: %d of %d"
          % (args.angle, mean, changed, len(rows)))
    if args.json:
        write_figures(args.json, {"angle": args.angle, "axis": list(args.axis), "mean_rand_index_error": mean,
                                  "changed_part_counts": changed, "models": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
