"""Render OBJ files dumped by the sketch tests (SKELFORM_SKETCH_OBJ_DIR) to PNGs for a quick look.

Usage: /usr/bin/python3 scripts/dev/render_sketch_obj.py DIR  -> DIR/<name>.png (two views each).
Flat shading by the face normal's angle to a light, so inverted or folded faces show up dark.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection


def load(path):
    v, f = [], []
    for line in Path(path).read_text().splitlines():
        p = line.split()
        if not p:
            continue
        if p[0] == "v":
            v.append([float(x) for x in p[1:4]])
        elif p[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    return np.array(v), np.array(f)


def render(obj, out):
    v, f = load(obj)
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-300
    fig = plt.figure(figsize=(10, 5))
    for k, (elev, azim) in enumerate([(90, -90), (25, -60)]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        light = np.array([0.3, 0.5, 0.8])
        light /= np.linalg.norm(light)
        shade = np.clip(n @ light, 0, 1) * 0.8 + 0.2
        coll = Poly3DCollection(tri, facecolors=plt.cm.viridis(shade), edgecolor="k", linewidths=0.05)
        ax.add_collection3d(coll)
        lo, hi = v.min(0), v.max(0)
        c, r = (lo + hi) / 2, (hi - lo).max() / 2
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        ax.view_init(elev=elev, azim=azim)
        ax.set_title(f"{Path(obj).stem} elev={elev}")
    fig.savefig(out, dpi=80)
    plt.close(fig)


if __name__ == "__main__":
    d = Path(sys.argv[1])
    for obj in sorted(d.glob("*.obj")):
        render(obj, obj.with_suffix(".png"))
        print(obj.with_suffix(".png"))
