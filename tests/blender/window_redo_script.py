"""Run in a real Blender window (under Xvfb) by test_window_redo.py, not by pytest: what the
redo panel and F9 do after an interactive run of Decompose into Parts and Generate Thumbnail
Proxy. In --background Blender registers no operator for redo (wm.operators stays empty), so
this needs a window.

Each operator is invoked from the 3D View as the sidebar button does (INVOKE_DEFAULT: the modal
background job); when it has finished, the last registered operator's values are changed and
ed.undo_redo runs (what the redo panel and F9's popup do: undo, then execute() with the new
values; window_support.redo_last). Writes what it saw as JSON to the path after "--".

    xvfb-run -a blender --factory-startup --python tests/blender/window_redo_script.py -- out.json
"""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.environ.get("SKELFORM_ADDON_DIR") or os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
from window_support import (invoke_and_wait, last_op, legs_source, redo_last, run_steps,  # noqa: E402
                            view3d_override, wait_for_job)

report = {"steps": []}


def proxies(name):
    return [o for o in bpy.data.objects if o.name.startswith(name + ".proxy")]


def steps():
    """Generator of steps; each yields the seconds to wait before the next."""
    ob = legs_source()
    with bpy.context.temp_override(**view3d_override()):
        bpy.ops.ed.undo_push(message="Skelform test: the source")
        status = bpy.ops.skelform.generate_proxy("INVOKE_DEFAULT", budget=5, resolution=32)
        # A second click while the job runs (a double click on the button) is refused.
        again = bpy.ops.skelform.generate_proxy("INVOKE_DEFAULT", budget=5, resolution=32)
    report["steps"].append({"invoke_generate": sorted(status), "invoke_again": sorted(again)})
    yield from wait_for_job()
    op = last_op()
    px = proxies("Legs")
    report["steps"].append({"after_modal": {"last_op": op.bl_idname if op else None,
                                            "proxies": [p.name for p in px],
                                            "dcylinders": [p["skelform_dcylinders"] for p in px],
                                            "source_hidden": ob.hide_get(),
                                            "selected": [o.name for o in bpy.context.selected_objects]}})
    with bpy.context.temp_override(**view3d_override()):
        report["steps"].append({"redo_poll": bpy.ops.ed.undo_redo.poll(),
                                "generate_poll": bpy.ops.skelform.generate_proxy.poll()})
    redo_last(budget=9)
    yield 0.5
    px = proxies("Legs")
    report["steps"].append({"after_redo": {"proxies": [p.name for p in px],
                                           "dcylinders": [p["skelform_dcylinders"] for p in px],
                                           "source_hidden": bpy.data.objects["Legs"].hide_get()}})

    # Decompose into Parts, from the proxy selected (it stands for its source).
    status = yield from invoke_and_wait(bpy.ops.skelform.decompose_parts, resolution=32)
    report["steps"].append({"invoke_decompose": sorted(status)})
    op = last_op()
    parts = bpy.data.objects.get("Legs.parts")
    report["steps"].append({"after_decompose": {"last_op": op.bl_idname if op else None,
                                                "objects": sorted(o.name for o in bpy.data.objects),
                                                "resolution": parts["skelform_resolution"] if parts else None}})
    redo_last(resolution=40)
    yield 0.5
    names = sorted(o.name for o in bpy.data.objects if o.name.startswith("Legs."))
    parts = bpy.data.objects.get("Legs.parts")
    report["steps"].append({"after_decompose_redo": {"objects": names,
                                                     "resolution": parts["skelform_resolution"] if parts else None}})


run_steps(steps, report)
