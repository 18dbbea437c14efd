"""Decompose into Parts: a coloured copy and a skeleton; the source mesh is never modified."""

import bpy
import numpy as np

from conftest import new_object
from skelform.blender import compat


def _snapshot(ob):
    me = ob.data
    co = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", co)
    vi = np.empty(len(me.loops), dtype=np.int32)
    me.loops.foreach_get("vertex_index", vi)
    return {
        "name": ob.name, "mesh": me.name, "co": co, "vi": vi, "faces": len(me.polygons),
        "attributes": sorted(a.name for a in me.attributes), "colors": sorted(a.name for a in me.color_attributes),
        "materials": len(me.materials), "matrix": np.array(ob.matrix_world), "modifiers": len(ob.modifiers),
        "users": me.users, "props": sorted(ob.keys()),
    }


def _assert_same(a, b):
    for k in a:
        if isinstance(a[k], np.ndarray):
            assert np.array_equal(a[k], b[k]), k
        else:
            assert a[k] == b[k], k


def _select_only(obs):
    for o in compat.view_layer_objects(bpy.context.view_layer):
        o.select_set(False)
    for o in obs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = obs[0]


def test_operator_leaves_source_unchanged(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("LegBox", verts, faces)
    ob.location = (1.0, 2.0, 0.5)
    ob.rotation_euler = (0.3, 0.0, 0.7)
    ob.scale = (2.0, 2.0, 2.0)
    bpy.context.view_layer.update()
    _select_only([ob])
    before = _snapshot(ob)
    assert bpy.ops.skelform.decompose_parts.poll()
    assert bpy.ops.skelform.decompose_parts(resolution=40) == {"FINISHED"}
    _assert_same(before, _snapshot(ob))

    parts = bpy.data.objects["LegBox.parts"]
    assert parts.data is not ob.data
    assert len(parts.data.polygons) == len(faces)
    assert np.allclose(np.array(parts.matrix_world), np.array(ob.matrix_world), atol=1e-6)
    labels = np.empty(len(faces), dtype=np.int32)
    parts.data.attributes["part_id"].data.foreach_get("value", labels)
    num_parts = parts["skelform_num_parts"]
    assert num_parts >= 1 and labels.min() >= 0 and labels.max() < num_parts
    assert "skelform_parts" in parts.data.color_attributes
    assert parts.data.color_attributes["skelform_parts"].domain == "CORNER"
    skel = bpy.data.objects["LegBox.skeleton"]
    assert skel.parent is parts and len(skel.data.vertices) > 0
    # The skeleton lies inside the (transformed) model: its world bounds within the model's.
    world = np.array(ob.matrix_world)
    wverts = verts @ world[:3, :3].T + world[:3, 3]
    sco = np.array([skel.matrix_world @ v.co for v in skel.data.vertices])
    pad = 0.05 * np.linalg.norm(wverts.max(0) - wverts.min(0))
    assert (sco.min(0) >= wverts.min(0) - pad).all() and (sco.max(0) <= wverts.max(0) + pad).all()


def test_operator_rerun_replaces_its_result(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("LegBox2", verts, faces)
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    # The source is hidden and its parts copy selected: running again acts on the source.
    assert bpy.context.selected_objects == [bpy.data.objects["LegBox2.parts"]]
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    names = [o.name for o in bpy.data.objects if o.name.startswith("LegBox2.")]
    assert sorted(names) == ["LegBox2.parts", "LegBox2.skeleton"], names


def test_poll_needs_a_selected_mesh(registered):
    for o in compat.view_layer_objects(bpy.context.view_layer):
        o.select_set(False)
    cam = bpy.data.objects.new("JustACamera", bpy.data.cameras.new("JustACamera"))
    bpy.context.scene.collection.objects.link(cam)
    _select_only([cam])
    assert not bpy.ops.skelform.decompose_parts.poll()


def _fake_modal_operator(job, prepared, resolution):
    """Stand-in for the operator instance, to drive modal() headless (Blender never runs modal
    handlers in --background, so the timer tick is called directly)."""
    import types

    from skelform.blender.operators import decompose_parts

    op_cls = decompose_parts.SKELFORM_OT_decompose_parts
    reports = []
    # The operator's methods (its own and common.ModalJobMixin's) on a plain object.
    methods = {n: getattr(op_cls, n) for n in ("modal", "job_items_done", "job_discard", "build_each",
                                               "show_results", "_finish", "job_label", "take_notes",
                                               "say_notes")}
    fake = type("FakeDecomposeParts", (), methods)()
    fake.__dict__.update(_job=job, _job_items=prepared, _failed=[], resolution=resolution, show_skeleton=True,
                         report=lambda kind, msg: reports.append((set(kind), msg)), end_job=lambda ctx: None)
    tick = types.SimpleNamespace(type="TIMER", value="NOTHING")
    return lambda: op_cls.modal(fake, bpy.context, tick), reports


def test_modal_path_finishes_like_execute(registered, quad_mesh):
    from skelform import batch, jobs
    from skelform.blender.operators import decompose_parts as operators

    verts, faces = quad_mesh
    ob = new_object("LegBoxModal", verts, faces)
    _select_only([ob])
    before = _snapshot(ob)
    copy, mesh = operators.prepare_source(bpy.context, ob)
    job = jobs.BackgroundJob(lambda p, c: [batch.default_decompose(mesh, 32, p, c)]).start()
    assert job.wait(120)
    tick, reports = _fake_modal_operator(job, [(ob, ob.name, copy, mesh)], 32)
    assert tick() == {"FINISHED"}, reports
    _assert_same(before, _snapshot(ob))
    parts = bpy.data.objects["LegBoxModal.parts"]
    assert parts.data is copy and len(copy.polygons) == len(faces)
    assert "LegBoxModal.skeleton" in bpy.data.objects


def test_modal_path_cancel_leaves_nothing_behind(registered, quad_mesh):
    from skelform import batch, jobs
    from skelform.blender.operators import decompose_parts as operators

    verts, faces = quad_mesh
    ob = new_object("LegBoxCancel", verts, faces)
    meshes_before = len(bpy.data.meshes)
    copy, mesh = operators.prepare_source(bpy.context, ob)
    job = jobs.BackgroundJob(lambda p, c: [batch.default_decompose(mesh, 512, p, c)])
    job.cancel()  # cancelled before it starts: the native call raises CancelledError at once
    job.start()
    assert job.wait(60)
    tick, reports = _fake_modal_operator(job, [(ob, ob.name, copy, mesh)], 512)
    assert tick() == {"CANCELLED"}
    assert any("cancelled" in msg for _, msg in reports), reports
    assert len(bpy.data.meshes) == meshes_before
    assert "LegBoxCancel.parts" not in bpy.data.objects


def test_modifiers_are_applied_to_the_copy_only(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("LegBoxSubsurf", verts, faces)
    mod = ob.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = 1
    _select_only([ob])
    before = _snapshot(ob)
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    _assert_same(before, _snapshot(ob))
    assert ob.modifiers[0].name == "Subdivision"
    parts = bpy.data.objects["LegBoxSubsurf.parts"]
    assert len(parts.data.polygons) == 4 * len(faces)  # one level of subdivision: 4 quads per quad
    assert len(parts.modifiers) == 0


def test_source_with_its_own_part_id_attribute(registered, quad_mesh):
    verts, faces = quad_mesh
    ob = new_object("LegBoxAttr", verts, faces)
    ob.data.attributes.new("part_id", "INT", "FACE").data.foreach_set("value", np.full(len(faces), 99, np.int32))
    _select_only([ob])
    assert bpy.ops.skelform.decompose_parts(resolution=32) == {"FINISHED"}
    parts = bpy.data.objects["LegBoxAttr.parts"]
    names = [a.name for a in parts.data.attributes]
    assert names.count("part_id") == 1 and not any(n.startswith("part_id.") for n in names), names
    labels = np.empty(len(faces), dtype=np.int32)
    parts.data.attributes["part_id"].data.foreach_get("value", labels)
    assert labels.max() < parts["skelform_num_parts"]
    src = np.empty(len(faces), dtype=np.int32)
    ob.data.attributes["part_id"].data.foreach_get("value", src)
    assert (src == 99).all()


class _FakeWindowManager:
    """Records what common.ModalJobMixin asks of the window manager (there is no window in
    --background, so event timers and modal handlers cannot be real here)."""

    def __init__(self, calls):
        self.calls = calls

    def event_timer_add(self, interval, window=None):
        self.calls.append(("timer_add", interval))
        return "timer"

    def event_timer_remove(self, timer):
        self.calls.append(("timer_remove", timer))

    def progress_begin(self, lo, hi):
        self.calls.append(("progress_begin", lo, hi))

    def progress_update(self, value):
        self.calls.append(("progress_update", value))

    def progress_end(self):
        self.calls.append(("progress_end",))

    def modal_handler_add(self, op):
        self.calls.append(("modal_handler_add",))


def _mixin_operator(op_cls, **props):
    """The operator's and the mixin's methods on a plain object, with a stand-in context."""
    import types

    names = ("prepare_items", "start_job", "modal", "end_job", "job_items_done", "job_discard", "build_each",
             "show_results", "_finish", "job_label", "job_stages", "take_notes", "say_notes")
    fake = type("FakeOperator", (), {n: getattr(op_cls, n) for n in names})()
    reports, calls = [], []
    fake.__dict__.update(report=lambda kind, msg: reports.append((set(kind), msg)), **props)
    workspace = types.SimpleNamespace(status_text_set=lambda text: calls.append(("status", text)))
    ctx = types.SimpleNamespace(window_manager=_FakeWindowManager(calls), window=None, workspace=workspace,
                                view_layer=bpy.context.view_layer, selected_objects=list(bpy.context.selected_objects))
    return fake, ctx, reports, calls


def test_modal_job_mixin_start_progress_finish(registered, quad_mesh):
    """common.ModalJobMixin from start_job to the last timer tick: timer and progress set up and
    torn down, status text while running, the result objects built and selected."""
    import types

    from skelform.blender.operators import decompose_parts
    from skelform.core.pipeline import decompose

    verts, faces = quad_mesh
    ob = new_object("LegBoxMixin", verts, faces)
    fake, ctx, reports, calls = _mixin_operator(decompose_parts.SKELFORM_OT_decompose_parts, resolution=32,
                                                show_skeleton=False)
    items = fake.prepare_items([ob], lambda s: (s, s.name, *decompose_parts.prepare_source(bpy.context, s)))
    assert fake.start_job(ctx, items, lambda item, p, c: decompose(item[3], 32, p, c)) == {"RUNNING_MODAL"}
    assert [c[0] for c in calls] == ["timer_add", "progress_begin", "modal_handler_add"]
    assert fake.modal(ctx, types.SimpleNamespace(type="MOUSEMOVE", value="NOTHING")) == {"PASS_THROUGH"}
    assert fake._job.wait(120)
    assert fake.modal(ctx, types.SimpleNamespace(type="TIMER", value="NOTHING")) == {"FINISHED"}, reports
    status = [c[1] for c in calls if c[0] == "status"]
    assert status[0].startswith("Skelform: ") and status[0].endswith("(Esc to cancel)") and status[-1] is None
    assert ("timer_remove", "timer") in calls and calls[-1] == ("status", None) and ("progress_end",) in calls
    assert "LegBoxMixin.parts" in bpy.data.objects and bpy.context.view_layer.objects.active.name == "LegBoxMixin.parts"


def test_modal_job_mixin_esc_cancels_and_discards(registered, quad_mesh):
    import types

    from skelform.blender.operators import decompose_parts
    from skelform.core.pipeline import decompose

    verts, faces = quad_mesh
    ob = new_object("LegBoxEsc", verts, faces)
    meshes_before = len(bpy.data.meshes)
    fake, ctx, reports, calls = _mixin_operator(decompose_parts.SKELFORM_OT_decompose_parts, resolution=512,
                                                show_skeleton=False)
    items = fake.prepare_items([ob], lambda s: (s, s.name, *decompose_parts.prepare_source(bpy.context, s)))
    assert len(bpy.data.meshes) == meshes_before + 1  # the copy that becomes '<name>.parts'
    fake.start_job(ctx, items, lambda item, p, c: decompose(item[3], 512, p, c))
    assert fake.modal(ctx, types.SimpleNamespace(type="ESC", value="PRESS")) == {"RUNNING_MODAL"}
    assert fake._job.wait(120)
    assert fake.modal(ctx, types.SimpleNamespace(type="TIMER", value="NOTHING")) == {"CANCELLED"}
    assert ({"WARNING"}, "Skelform: cancelled") in reports
    assert len(bpy.data.meshes) == meshes_before and "LegBoxEsc.parts" not in bpy.data.objects
