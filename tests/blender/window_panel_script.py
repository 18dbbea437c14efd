"""Run in a real Blender window (under Xvfb) by test_window_panel.py, not by pytest: F9 on one
Skelform operator leaves the panel settings alone, and a Re-fit on Change is the last operation
(the redo panel and F9 name Re-fit Thumbnail, not the Generate before it).

As in window_redo_script.py, operators are invoked from the 3D View, redo is ed.undo_redo (what the
redo panel and F9's popup do: undo the operator's step, then execute() with the new values). A
panel field changed by a click takes an undo step named after it: here ed.undo_push does that.
Writes what it saw as JSON to the path after "--".

    xvfb-run -a blender --factory-startup --python tests/blender/window_panel_script.py -- out.json
"""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.environ.get("SKELFORM_ADDON_DIR") or os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
from window_support import invoke_and_wait, last_op, legs_source, redo_last, run_steps, view3d_override  # noqa: E402

report = {"steps": []}


def state(**extra):
    scene = bpy.context.scene
    px = bpy.data.objects.get("Legs.proxy")
    op = last_op()
    return dict(panel_budget=scene.skelform.proxy.budget, panel_resolution=scene.skelform.resolution,
                proxy_budget=px["skelform_budget"] if px else None,
                proxy_dcylinders=px["skelform_dcylinders"] if px else None,
                last_op=op.bl_idname if op else None, **extra)


def settings():
    # An undo reloads the scene: read the settings afresh each time (an old reference is stale).
    return bpy.context.scene.skelform.proxy


def click(**values):
    """Panel fields of the proxy settings changed by clicks: each field's value, then the undo step
    the UI pushes for it, named after the field (its label, e.g. "Budget"). Steps: the seconds
    to wait for the window afterwards."""
    with bpy.context.temp_override(**view3d_override()):
        for field, value in values.items():
            setattr(settings(), field, value)
            bpy.ops.ed.undo_push(message=settings().bl_rna.properties[field].name)
    yield 0.5


def steps():
    """Generator of steps; each yields the seconds to wait before the next."""
    legs_source()
    settings().auto_refit = True
    settings().budget = 20
    bpy.context.scene.skelform.resolution = 32
    with bpy.context.temp_override(**view3d_override()):
        bpy.ops.ed.undo_push(message="Skelform test: the source")
    yield from invoke_and_wait(bpy.ops.skelform.generate_proxy)  # the panel's budget 20, resolution 32
    report["steps"].append({"after_generate": state()})

    # The panel's Budget 20 -> 7 with Re-fit on Change: the Re-fit Thumbnail operator re-fits.
    yield from click(budget=7)
    report["steps"].append({"after_budget": state()})

    # F9 on Re-fit: budget 9; the panel follows the proxy.
    redo_last(budget=9)
    yield 0.5
    report["steps"].append({"after_refit_redo": state()})

    # The panel's Budget 9 -> 7 (Re-fit on Change), then Decompose into Parts (the proxy stands for
    # its source) and F9 on it with a new resolution: the panel's Budget stays 7 (it came back as 20).
    yield from click(budget=7)
    report["steps"].append({"before_decompose": state()})
    yield from invoke_and_wait(bpy.ops.skelform.decompose_parts, resolution=32)
    report["steps"].append({"after_decompose": state()})
    redo_last(resolution=40)
    yield 0.5
    parts = bpy.data.objects.get("Legs.parts")
    report["steps"].append({"after_decompose_redo": state(parts_resolution=parts["skelform_resolution"]
                                                          if parts else None)})

    # A plain Ctrl+Z still undoes a panel change (Re-fit on Change off: the field's step only).
    yield from click(auto_refit=False, budget=15)
    with bpy.context.temp_override(**view3d_override()):
        bpy.ops.ed.undo()
    yield 0.5
    report["steps"].append({"after_undo": state()})


run_steps(steps, report)
