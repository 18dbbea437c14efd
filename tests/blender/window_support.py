"""What the tests in a real Blender window (Xvfb) share.

Test side (inside the Blender suite): :func:`seen` runs a window script under xvfb-run (``-a``:
the first free display) and returns what it saw. Script side (the script runs in its own
windowed Blender, not under pytest): :func:`legs_source` makes the test mesh, the helpers find
the 3D View and the last operator, :func:`invoke_and_wait` runs an operator as its button does and
:func:`redo_last` does what the redo panel and F9 do, and :func:`run_steps` drives a generator of
steps from a timer and writes the report as JSON to the path after "--".
"""

import json
import os
import shutil
import subprocess
import sys
import traceback

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))


# --- test side ---------------------------------------------------------------------------------

def seen(tmp_path_factory, script):
    """Run tests/blender/<script> in a Blender window under Xvfb; {step name: what it saw}."""
    import pytest  # noqa: PLC0415 - only the test side has pytest

    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        pytest.skip("xvfb-run is missing (Debian xvfb; scripts/setup.sh installs it)")
    name = os.path.splitext(script)[0]
    out = str(tmp_path_factory.mktemp(name) / (name + ".json"))
    cmd = [xvfb, "-a", "-s", "-screen 0 1280x800x24", bpy.app.binary_path, "--factory-startup",
           "--python", os.path.join(HERE, script), "--", out]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert os.path.exists(out), proc.stdout[-3000:] + proc.stderr[-3000:]
    with open(out) as f:
        data = json.load(f)
    assert data["error"] is None, data["error"]
    return {k: v for step in data["steps"] for k, v in step.items()}


# --- script side -------------------------------------------------------------------------------

def view3d_override():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return dict(window=window, area=area, region=region, screen=window.screen)


def last_op():
    ops = bpy.context.window_manager.operators
    return ops[-1] if len(ops) else None


def wait_for_job(name="Legs"):
    """Steps (seconds to wait) until the modal background job on object `name` has finished, then
    half a second for the window to settle."""
    from skelform.blender import common  # noqa: PLC0415 - from the add-on folder the script put on sys.path

    while name in common._RUNNING:
        yield 0.2
    yield 0.5


def invoke_and_wait(operator, name="Legs", **values):
    """Steps of one operator run from the 3D View as its sidebar button does (INVOKE_DEFAULT: the
    modal background job), through wait_for_job; `yield from` it returns the invoke's status."""
    with bpy.context.temp_override(**view3d_override()):
        status = operator("INVOKE_DEFAULT", **values)
    yield from wait_for_job(name)
    return status


def redo_last(**values):
    """What the redo panel and F9's popup do: the last operator's values changed, then
    ed.undo_redo (undo its step, execute() with the new values). bpy.ops calls from Python take no
    undo step unless asked (their third argument), unlike the UI's, so undo=True pushes the step
    as the UI's redo does. Returns the operator."""
    with bpy.context.temp_override(**view3d_override()):
        op = last_op()
        for key, value in values.items():
            setattr(op.properties, key, value)
        bpy.ops.ed.undo_redo("EXEC_DEFAULT", True)
    return op


def legs_source():
    """Register the add-on, empty the scene and add the mesh "Legs" (a box with legs), selected
    and active, with an undo step: the source every window script starts from."""
    import skelform  # noqa: PLC0415 - from the add-on folder the script put on sys.path
    from conftest import BOX_WITH_LEGS, _load_make_samples, new_object  # noqa: PLC0415

    skelform.register()
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    ob = new_object("Legs", *_load_make_samples().box_union_mesh(BOX_WITH_LEGS))
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return ob


def run_steps(steps, report):
    """Run the generator function steps() from a timer (each yield: seconds to wait before the
    next step); then write `report` with its "error" (None, or the traceback of what failed) to
    the path after "--" and quit Blender."""
    out = sys.argv[sys.argv.index("--") + 1]
    state = {"gen": None}

    def finish(error=None):
        report["error"] = error
        with open(out, "w") as f:
            json.dump(report, f, indent=1)
        bpy.ops.wm.quit_blender()

    def tick():
        try:
            if state["gen"] is None:
                state["gen"] = steps()
            return next(state["gen"])
        except StopIteration:
            finish()
        except Exception:
            finish(traceback.format_exc())
        return None

    bpy.app.timers.register(tick, first_interval=1.0)
