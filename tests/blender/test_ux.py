"""What a Blender user sees of Decompose into Parts and Generate Thumbnail Proxy: results shown
and sources hidden, a selected result standing for its source (so F9 / redo runs), re-runs
that replace, progress in words, labelled weights that re-fit, dropped parts in words, the
active proxy's own settings, and the small things (plural, open surfaces, busy refusal, the
Object menu, a skeleton following its parts' visibility)."""

import re
import types

import bpy
import numpy as np
import pytest

from conftest import new_object, recording_layout
from skelform.blender import common, compat, handlers
from skelform.blender.operators import decompose_parts, thumbnail_proxy
from skelform.core import progress_words


def _select_only(obs):
    bpy.context.view_layer.update()  # bases of objects removed by an earlier test are gone
    for o in compat.view_layer_objects(bpy.context.view_layer):
        if o is not None:
            o.select_set(False)
    for o in obs:
        o.hide_set(False)
        o.select_set(True)
    bpy.context.view_layer.objects.active = obs[0]


def _remove(prefix):
    for o in [o for o in bpy.data.objects if o.name == prefix or o.name.startswith(prefix + ".")]:
        bpy.data.objects.remove(o)
    bpy.context.view_layer.update()


def _draw(panel_cls):
    calls = []
    panel_cls.draw(types.SimpleNamespace(layout=recording_layout(calls)()), bpy.context)
    return calls


def _labels(calls):
    return [c[2].get("text", "") for c in calls if c[0] == "label"]


def test_decompose_shows_parts_and_hides_source(registered, quad_mesh, capsys):
    verts, faces = quad_mesh
    ob = new_object("UxBox", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    parts, skel = bpy.data.objects["UxBox.parts"], bpy.data.objects["UxBox.skeleton"]
    assert ob.hide_get() and "UxBox" in bpy.data.objects  # hidden, not deleted
    assert not parts.hide_get() and not skel.hide_get() and parts.visible_get()
    assert bpy.context.selected_objects == [parts] and bpy.context.view_layer.objects.active is parts
    out = capsys.readouterr().out
    assert re.search(r"UxBox\.parts: \d+ parts?; 'UxBox' hidden \(Alt\+H or the eye in the Outliner shows it\)",
                     out), out

    # A proxy of the same source (the parts copy selected stands for it): the proxy is shown,
    # the source stays hidden and the parts copy and its skeleton are hidden too.
    assert bpy.ops.skelform.generate_proxy(budget=6, resolution=32) == {"FINISHED"}
    px = bpy.data.objects["UxBox.proxy"]
    assert px["skelform_source"] == "UxBox" and not px.hide_get()
    assert ob.hide_get() and parts.hide_get() and skel.hide_get()
    assert bpy.context.view_layer.objects.active is px and bpy.context.selected_objects == [px]
    out = capsys.readouterr().out
    assert "'UxBox.parts' hidden" in out and "UxBox.skeleton" not in out.split("hidden")[0].split(";")[-1], out
    # Undo restores what hide_set changed (it is view-layer state, part of the undo step).
    _remove("UxBox")


def test_selected_result_stands_for_its_source(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("UxSel", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.generate_proxy(budget=5, resolution=32) == {"FINISHED"}
    px = bpy.data.objects["UxSel.proxy"]
    assert bpy.context.selected_objects == [px]
    # Without the mapping, both polls failed here with "Select one or more mesh objects".
    assert bpy.ops.skelform.generate_proxy.poll() and bpy.ops.skelform.decompose_parts.poll()
    assert common.source_meshes(bpy.context) == [ob]
    # Source and proxy both selected: the source once.
    ob.hide_set(False)
    ob.select_set(True)
    assert common.source_meshes(bpy.context) == [ob]
    # A result whose source is gone says so.
    _select_only([px])
    me = ob.data
    bpy.data.objects.remove(ob)
    bpy.data.meshes.remove(me)
    assert not bpy.ops.skelform.generate_proxy.poll()
    assert common.no_source_message(bpy.context) == "'UxSel.proxy' is a Skelform result whose source 'UxSel' is gone"
    _remove("UxSel")


def test_exec_twice_with_new_values_replaces_the_result(registered, quad_mesh):
    """What F9 / the redo panel do after undoing: execute() again with the new values, with the
    result (what the first run left selected) selected. One result, the new values."""
    verts, faces = quad_mesh
    ob = new_object("UxRedo", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.generate_proxy("EXEC_DEFAULT", budget=5, resolution=32) == {"FINISHED"}
    assert bpy.ops.skelform.generate_proxy("EXEC_DEFAULT", budget=9, resolution=40) == {"FINISHED"}
    proxies = [o for o in bpy.data.objects if o.name.startswith("UxRedo.proxy")]
    assert [o.name for o in proxies] == ["UxRedo.proxy"]
    assert proxies[0]["skelform_dcylinders"] == 9 and proxies[0]["skelform_resolution"] == 40
    assert bpy.ops.skelform.decompose_parts("EXEC_DEFAULT", resolution=32) == {"FINISHED"}
    first = bpy.data.objects["UxRedo.parts"]["skelform_resolution"]
    assert bpy.ops.skelform.decompose_parts("EXEC_DEFAULT", resolution=40) == {"FINISHED"}
    names = sorted(o.name for o in bpy.data.objects if o.name.startswith("UxRedo."))
    assert names == ["UxRedo.parts", "UxRedo.proxy", "UxRedo.skeleton"], names
    assert first == 32 and bpy.data.objects["UxRedo.parts"]["skelform_resolution"] == 40
    # The replaced results took their meshes with them (common.remove_object): no orphan data.
    orphans = [m.name for m in bpy.data.meshes if m.users == 0 and m.name.startswith("UxRedo")]
    assert orphans == [] and len([m for m in bpy.data.meshes if m.name.startswith("UxRedo")]) == 4
    # Both keep REGISTER + UNDO (the redo panel needs both) and an execute() that runs to the end.
    for op in (decompose_parts.SKELFORM_OT_decompose_parts, thumbnail_proxy.SKELFORM_OT_generate_proxy):
        assert {"REGISTER", "UNDO"} <= set(op.bl_options)
    _remove("UxRedo")


class _FakeWM:
    def event_timer_add(self, interval, window=None):
        return "timer"

    def event_timer_remove(self, timer):
        pass

    def progress_begin(self, lo, hi):
        pass

    def progress_update(self, value):
        self.value = value

    def progress_end(self):
        pass

    def modal_handler_add(self, op):
        pass


def _fake_operator(op_cls, **props):
    names = ("prepare_items", "start_job", "modal", "end_job", "job_items_done", "job_discard", "build_each",
             "show_results", "_finish", "job_label", "job_stages", "busy", "cancel", "take_notes",
             "say_notes")
    fake = type("FakeOp", (), {n: getattr(op_cls, n) for n in names})()
    reports, status = [], []
    fake.__dict__.update(report=lambda kind, msg: reports.append((set(kind), msg)), **props)
    ctx = types.SimpleNamespace(window_manager=_FakeWM(), window=None,
                                workspace=types.SimpleNamespace(status_text_set=status.append),
                                view_layer=bpy.context.view_layer, selected_objects=list(bpy.context.selected_objects))
    return fake, ctx, reports, status


def test_progress_is_one_growing_percent_in_words(registered, quad_mesh):
    from skelform.core.pipeline import compute_proxy

    verts, faces = quad_mesh
    ob = new_object("UxProg", verts, faces)
    _select_only([ob])
    fake, ctx, reports, status = _fake_operator(thumbnail_proxy.SKELFORM_OT_generate_proxy, resolution=160,
                                                budget=7, _weights=(1 / 3, 1 / 3, 1 / 3))
    items = fake.prepare_items([ob], lambda s: (s, s.name, thumbnail_proxy.prepare_source(bpy.context, s)))
    fake.start_job(ctx, items, lambda item, p, c: compute_proxy(item[2], 160, 7, (1 / 3, 1 / 3, 1 / 3), p, c))
    tick = types.SimpleNamespace(type="TIMER", value="NOTHING")
    result = {"RUNNING_MODAL"}
    while result == {"RUNNING_MODAL"}:
        result = fake.modal(ctx, tick)
    assert result == {"FINISHED"}, reports
    texts = [t for t in status if t is not None]
    words = "|".join(re.escape(w) for _, w, _ in progress_words.PROXY_STAGES)
    pattern = re.compile(rf"^Skelform proxy: ({words}) (\d+) %  \(Esc to cancel\)$")
    assert texts and all(pattern.match(t) for t in texts), texts
    assert not any("starting" in t or "_" in t for t in texts)
    percents = [int(pattern.match(t).group(2)) for t in texts]
    assert percents == sorted(percents), percents
    assert "UxProg" not in common._RUNNING  # the busy mark is gone with the job
    _remove("UxProg")


def test_second_run_on_a_busy_object_is_refused(registered, quad_mesh, capsys):
    from skelform.core.pipeline import decompose

    verts, faces = quad_mesh
    ob = new_object("UxBusy", verts, faces)
    _select_only([ob])
    fake, ctx, reports, _ = _fake_operator(decompose_parts.SKELFORM_OT_decompose_parts, resolution=512,
                                           show_skeleton=False)
    items = fake.prepare_items([ob], lambda s: (s, s.name, *decompose_parts.prepare_source(bpy.context, s)))
    fake.start_job(ctx, items, lambda item, p, c: decompose(item[3], 512, p, c))
    try:
        assert common._RUNNING.get("UxBusy") == "Skelform"
        assert bpy.ops.skelform.generate_proxy("EXEC_DEFAULT", budget=5) == {"CANCELLED"}
        assert bpy.ops.skelform.decompose_parts("EXEC_DEFAULT", resolution=32) == {"CANCELLED"}
        out = capsys.readouterr().out
        assert "'UxBusy' is already being processed (Skelform, see the status bar)" in out, out
        assert "UxBusy.proxy" not in bpy.data.objects
    finally:
        fake.modal(ctx, types.SimpleNamespace(type="ESC", value="PRESS"))
        assert fake._job.wait(120)
        fake.modal(ctx, types.SimpleNamespace(type="TIMER", value="NOTHING"))
    assert "UxBusy" not in common._RUNNING
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts("EXEC_DEFAULT", resolution=32) == {"FINISHED"}
    _remove("UxBusy")


def test_weights_labelled_normalised_and_refit_on_change(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("UxW", verts, faces)
    _select_only([ob])
    settings = bpy.context.scene.skelform.proxy
    settings.auto_refit = True
    settings.budget = 8
    settings.weights = (1 / 3, 1 / 3, 1 / 3)
    assert bpy.ops.skelform.generate_proxy(budget=8, resolution=40) == {"FINISHED"}
    px = bpy.data.objects["UxW.proxy"]
    assert bpy.context.view_layer.objects.active is px
    mesh_before = px.data.name, len(px.data.polygons)
    error_before = px["skelform_fit_error"]
    settings.weights[2] = 0.0  # Volume off: the fit changes (no re-fit before: weights had no update)
    assert list(px["skelform_weights"]) == pytest.approx([0.5, 0.5, 0.0])
    assert px["skelform_fit_error"] != error_before
    settings.auto_refit = False
    settings.weights[0] = 0.9
    assert list(px["skelform_weights"]) == pytest.approx([0.5, 0.5, 0.0])
    settings.auto_refit = True
    assert mesh_before[1] > 0

    calls = _draw(bpy.types.SKELFORM_PT_proxy)
    props = [(c[1][1], c[2].get("index"), c[2].get("text")) for c in calls if c[0] == "prop"]
    assert ("weights", 0, "Surface") in props and ("weights", 1, "Location") in props
    assert ("weights", 2, "Volume") in props
    labels = _labels(calls)
    assert "Used as 73 % / 27 % / 0 %" in labels, labels  # 0.9 : 1/3 : 0 normalised
    assert "differ from this proxy's" in " ".join(labels)  # Re-fit on Change was off
    _remove("UxW")


def test_dropped_parts_in_words_and_the_active_proxys_own_settings(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("UxDrop", verts, faces)
    _select_only([ob])
    scene = bpy.context.scene
    scene.skelform.resolution = 80
    assert bpy.ops.skelform.generate_proxy(budget=2, resolution=40) == {"FINISHED"}
    px = bpy.data.objects["UxDrop.proxy"]
    n_parts, dropped = px["skelform_num_parts"], list(px["skelform_dropped_parts"])
    assert n_parts > 2 and dropped
    labels = _labels(_draw(bpy.types.SKELFORM_PT_proxy))
    text = " ".join(labels)
    assert f"{len(dropped)} small parts left out: the budget of 2 d-cylinders covers the " \
           f"{n_parts - len(dropped)} largest parts" in text, labels
    assert "Made at resolution 40" in labels and "Fitted at budget 2" in labels  # not the scene's 80
    assert not any(re.fullmatch(r"dropped parts: [\d, ]+", t) for t in labels)
    assert max(len(t) for t in labels) <= 34, labels  # wrapped for the default sidebar width

    # The panel's budget and weights follow the active proxy (msgbus callback), no re-fit.
    scene.skelform.proxy.auto_refit = False
    scene.skelform.proxy.budget = 20
    scene.skelform.proxy.auto_refit = True
    handlers.active_changed()
    assert scene.skelform.proxy.budget == 2 and px["skelform_dcylinders"] == 2
    _remove("UxDrop")


def test_one_part_is_singular(registered, capsys):
    import sys, os
    sys.path.insert(0, os.path.join(os.path.dirname(__file__)))
    from conftest import _load_make_samples

    verts, faces = _load_make_samples().box_union_mesh([((-0.5, -0.3, -0.3), (0.5, 0.3, 0.3))])
    ob = new_object("UxOne", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    parts = bpy.data.objects["UxOne.parts"]
    out = capsys.readouterr().out
    if parts["skelform_num_parts"] == 1:
        assert "UxOne.parts: 1 part;" in out, out
    assert "1 parts" not in out
    _remove("UxOne")


def test_open_plane_is_reported(registered, capsys):
    n = 4
    xs = np.linspace(-1, 1, n + 1)
    verts = np.array([(x, y, 0.0) for y in xs for x in xs])
    faces = [(j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i)
             for j in range(n) for i in range(n)]
    ob = new_object("UxPlane", verts, faces)
    _select_only([ob])
    try:
        bpy.ops.skelform.generate_proxy(budget=3, resolution=32)
    except RuntimeError:
        pass  # the core may also refuse a sheet; the warning has been said first
    out = capsys.readouterr().out
    assert "'UxPlane' is not a closed surface (16 open edges)" in out, out
    # said in the result's own line: the status bar shows the last report only
    assert re.search(r"UxPlane\.proxy: [^\n]*\. 'UxPlane' is not a closed surface", out), out
    # A closed mesh gets no such warning.
    from conftest import BOX_WITH_LEGS, _load_make_samples
    v2, f2 = _load_make_samples().box_union_mesh(BOX_WITH_LEGS)
    box = new_object("UxClosed", v2, f2)
    _select_only([box])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    assert "not a closed surface" not in capsys.readouterr().out
    _remove("UxPlane")
    _remove("UxClosed")


def test_skeleton_follows_its_parts_visibility(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("UxSkel", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    parts, skel = bpy.data.objects["UxSkel.parts"], bpy.data.objects["UxSkel.skeleton"]
    view_layer = bpy.context.view_layer
    view_layer.update()
    parts.hide_set(True)
    view_layer.update()  # depsgraph_update_post: the handler sees the parent hidden
    assert skel.hide_get()
    parts.hide_set(False)
    view_layer.update()
    assert not skel.hide_get()
    skel.hide_set(True)  # the skeleton alone can still be hidden
    view_layer.update()
    assert skel.hide_get() and not parts.hide_get()
    _remove("UxSkel")


def test_object_menu_group_starts_with_a_separator(registered):
    from skelform.blender.ui import menu

    calls = []
    menu.object_menu(types.SimpleNamespace(layout=recording_layout(calls)()), bpy.context)
    assert calls[0][0] == "separator"
    assert [c[1][0] for c in calls if c[0] == "operator"] == ["skelform.decompose_parts", "skelform.generate_proxy",
                                                             "skelform.refit_proxy", "skelform.export_collision"]
    assert [c[1][0] for c in calls if c[0] == "menu"] == ["SKELFORM_MT_sketch"]
    assert menu.object_menu in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()
