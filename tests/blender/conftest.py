"""Shared fixtures of the in-Blender tests (run by tests/blender/run_blender_tests.py)."""

import importlib.util
import os
import subprocess
import sys

import bpy
import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# The skelform package under test: the checkout's, or the copy named by SKELFORM_ADDON_DIR
# (run_blender_tests.py).
ADDON_DIR = os.environ.get("SKELFORM_ADDON_DIR") or os.path.join(ROOT, "addon")
if ADDON_DIR not in sys.path:
    sys.path.insert(0, ADDON_DIR)
BATCH_SCRIPT = os.path.join(ROOT, "scripts", "batch_thumbnails.py")

import skelform  # noqa: E402 - from ADDON_DIR
from skelform.blender import mesh_io  # noqa: E402


@pytest.fixture(scope="module")
def registered():
    """The add-on registered for the test module (unregistered after it)."""
    skelform.register()
    yield
    skelform.unregister()


def new_object(name, verts, faces):
    """A mesh object `name` of (V, 3) vertices and (F, k) faces, linked to the scene."""
    faces = np.asarray(faces)
    offsets = np.arange(0, faces.size + 1, faces.shape[1], dtype=np.int32)
    ob = bpy.data.objects.new(name, mesh_io.new_mesh(name, verts, offsets, faces.ravel()))
    bpy.context.scene.collection.objects.link(ob)
    return ob


def run_batch(*args, timeout=600):
    """scripts/batch_thumbnails.py in a background Blender of its own: (exit code, output)."""
    cmd = [bpy.app.binary_path, "--background", "--factory-startup", "--python-exit-code", "1",
           "--python", BATCH_SCRIPT, "--"] + [str(a) for a in args]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return proc.returncode, proc.stdout.decode("utf-8", "replace")


def recording_layout(calls):
    """A stand-in for a panel's `layout` that records every call as (name, args, kwargs) in
    `calls`; `layout.operator(...)` returns a namespace (its properties can be set), anything
    else another recording layout (rows, columns, boxes)."""
    import types

    class Layout:
        def __getattr__(self, name):
            def record(*args, **kwargs):
                calls.append((name, args, kwargs))
                return types.SimpleNamespace() if name == "operator" else Layout()
            return record

    return Layout


def _load_make_samples():
    spec = importlib.util.spec_from_file_location("make_samples", os.path.join(ROOT, "scripts", "make_samples.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# A quad-faced box with four legs (a small table/animal body), exact union of boxes: closed,
# outward-oriented, every face a quad, so labels per *polygon* are what the tests check.
BOX_WITH_LEGS = [((-0.5, 0.4, -0.3), (0.5, 0.7, 0.3))]
BOX_WITH_LEGS += [((sx * 0.4 - 0.06, 0.0, sz * 0.2 - 0.06), (sx * 0.4 + 0.06, 0.4, sz * 0.2 + 0.06))
                  for sx in (-1, 1) for sz in (-1, 1)]


@pytest.fixture(scope="session")
def quad_mesh():
    """(vertices (N,3), quads (F,4)) of the box with legs."""
    verts, faces = _load_make_samples().box_union_mesh(BOX_WITH_LEGS)
    assert faces.shape[1] == 4
    return verts, faces
