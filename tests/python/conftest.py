"""Shared fixtures for the plain-Python tests (run with /usr/bin/python3 -m pytest tests/python).

The native module must have been built by scripts/setup.sh; if it is missing the tests fail
(they never skip for that). Only tests that need ../shared/data skip when it is absent.
"""
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON_DIR = os.environ.get("SKELFORM_ADDON_DIR", os.path.join(ROOT, "addon"))
if ADDON_DIR not in sys.path:
    sys.path.insert(0, ADDON_DIR)

SAMPLES = os.path.join(ROOT, "samples")
SHARED_DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data"))


@pytest.fixture(scope="session")
def native():
    from skelform import native as loader

    return loader.get()  # raises an ImportError saying "run scripts/setup.sh" when missing


@pytest.fixture(scope="session")
def api(native):
    from skelform import api as module

    return module


@pytest.fixture(scope="session")
def shared_data():
    if not os.path.isdir(SHARED_DATA):
        pytest.skip("shared test data folder %s is missing" % SHARED_DATA)
    return SHARED_DATA


@pytest.fixture(scope="session")
def biped(native):
    """Bundled sample (samples/biped.obj): vertices, triangles, triangle_face, num_faces."""
    v, off, idx = native.read_mesh(os.path.join(SAMPLES, "biped.obj"))
    tris, tface = native.triangulate(off, idx, num_vertices=len(v))
    return v, tris, tface, len(off) - 1


def options(native, resolution=32):
    """DecomposeOptions at the given resolution (small grids keep the tests fast)."""
    o = native.DecomposeOptions()
    o.voxelize.resolution = resolution
    return o


@pytest.fixture(scope="session")
def bar(native):
    """An elongated box (4 x 1 x 1) as triangles."""
    v, q = box_quads((0, 0, 0), (4, 1, 1))
    t, _ = quads_to_triangles(q)
    return v, t


# ---------------------------------------------------------------------------------------------
# Synthetic meshes


def box_quads(lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 1.0)):
    """Axis-aligned box: 8 vertices (float64), 6 outward quads (int64 (6, 4))."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], dtype=np.float64)
    q = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 4, 7, 3]],
                 dtype=np.int64)
    return v, q


def quads_to_triangles(q):
    """Fan-split every quad into 2 consecutive triangles: (2F, 3) plus the face of each."""
    q = np.asarray(q)
    return q[:, [[0, 1, 2], [0, 2, 3]]].reshape(-1, 3), np.repeat(np.arange(len(q)), 2)


def boxes(*specs):
    """Union (as separate closed components) of boxes (lo, hi) -> vertices (N, 3), quads (F, 4)."""
    vs, qs, n = [], [], 0
    for lo, hi in specs:
        v, q = box_quads(lo, hi)
        vs.append(v)
        qs.append(q + n)
        n += len(v)
    return np.concatenate(vs), np.concatenate(qs)


def subdivided_box(lo, hi, n):
    """A closed box whose faces are n x n grids of quads (so it has interior face structure)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    verts = {}
    vlist = []
    quads = []

    def vid(p):
        key = tuple(np.round(p, 9))
        if key not in verts:
            verts[key] = len(vlist)
            vlist.append(p)
        return verts[key]

    for axis in range(3):
        u, w = [a for a in range(3) if a != axis]
        for side in (0, 1):
            for a in range(n):
                for b in range(n):
                    corners = []
                    for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = np.empty(3)
                        p[axis] = hi[axis] if side else lo[axis]
                        p[u] = lo[u] + (hi[u] - lo[u]) * (a + da) / n
                        p[w] = lo[w] + (hi[w] - lo[w]) * (b + db) / n
                        corners.append(vid(p))
                    # Outward orientation: flip for the low side and for odd axis permutations.
                    if (side == 0) != (axis == 1):
                        corners = corners[::-1]
                    quads.append(corners)
    return np.array(vlist, dtype=np.float64), np.array(quads, dtype=np.int64)
