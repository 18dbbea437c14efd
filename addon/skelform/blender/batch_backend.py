"""The Blender half of the batch command: importers for the formats only Blender reads, PNG
stills, and the command line that starts a worker Blender (for --jobs / --timeout-per-model)."""

import os
import sys

import bpy

from .. import batch
from . import mesh_io, proxy, render


def render_png(path, name, mesh, face_labels, result, options):
    render.render_decomposition_png(path, name, mesh, face_labels, result, options.render_size,
                                    getattr(options, "up_axis", "auto"))


def worker_command(script_path):
    """argv prefix that runs scripts/batch_thumbnails.py in a fresh background Blender."""
    return [bpy.app.binary_path, "--background", "--factory-startup", "--python-exit-code", "1",
            "--python", os.path.abspath(script_path), "--"]


def make_backend(script_path, **overrides):
    fields = dict(read_foreign=mesh_io.import_file, render_png=render_png, worker_command=worker_command(script_path),
                  preflight=batch.native_preflight, reset=mesh_io.clear_scene_data,
                  export_proxy_glb=proxy.backend_export_glb, render_proxy_png=proxy.backend_render_png)
    fields.update(overrides)
    return batch.Backend(**fields)


def run(argv, script_path, **overrides):
    """Parse the arguments after `--` and run the batch; returns the exit status."""
    options = batch.parse_args(argv)
    if not bpy.app.background:
        # The importers work on an emptied file; never do that to a Blender the user is working in.
        print("skelform batch: run this with `blender --background ...`; it empties the open file "
              "to import models, so it refuses to run in an interactive session", file=sys.stderr, flush=True)
        return 1
    try:
        return batch.run_batch(options, make_backend(script_path, **overrides))
    except batch.BatchError as e:
        print(f"skelform batch: {e}", file=sys.stderr, flush=True)
        return 1
