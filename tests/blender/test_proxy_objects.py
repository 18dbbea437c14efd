"""Proxies as scene objects: tied to their source (parent, collection), show/hide in one click,
colours from the source's materials, many selected objects (evaluated, world space, one failure
reported), and descriptors that survive a save and reload of the .blend. The collision hulls:
test_collision_hulls.py."""

import bpy
import numpy as np
import pytest

import proxy_support
from conftest import recording_layout
from proxy_support import RES, SAMPLE, generate, placed, sample_object, select_only, world_vertices
from skelform import api
from skelform.blender import proxy_link

clean = pytest.fixture(proxy_support.clean)


# ---------------------------------------------------------------------------------------------
# 1. tied to the source


def test_proxy_sits_on_source_and_follows_it(clean):
    src = placed("Follow")
    px = generate(src)
    assert px.parent is src
    assert [c.name for c in px.users_collection] == [proxy_link.COLLECTION_NAME]
    assert bpy.data.collections[proxy_link.COLLECTION_NAME] in bpy.context.scene.collection.children_recursive
    # It sits where it was made: in world space, on the (placed) source.
    assert np.allclose(np.array(px.matrix_world), np.eye(4), atol=1e-6)
    made = world_vertices(px)
    src_w = world_vertices(src)
    assert np.all(made.mean(axis=0) > src_w.min(axis=0)) and np.all(made.mean(axis=0) < src_w.max(axis=0))
    # Move, rotate and scale the source: the proxy moves with it, exactly.
    old = np.array(src.matrix_world)
    src.location = (-2.0, 3.0, 1.0)
    src.rotation_euler = (1.1, 0.4, -0.7)
    src.scale = (0.5, 2.0, 1.0)
    bpy.context.view_layer.update()
    rel = np.array(src.matrix_world) @ np.linalg.inv(old)
    want = made @ rel[:3, :3].T + rel[:3, 3]
    assert np.allclose(world_vertices(px), want, atol=1e-4)
    # Re-fitting keeps the proxy on the moved source (the mesh stays in its creation frame).
    bpy.context.view_layer.objects.active = px
    select_only(px)
    assert bpy.ops.skelform.refit_proxy(budget=20) == {"FINISHED"}
    assert px.parent is src
    v = world_vertices(px)
    s = world_vertices(src)
    assert np.all(v.mean(axis=0) > s.min(axis=0)) and np.all(v.mean(axis=0) < s.max(axis=0))


def test_toggle_visibility_of_sources_proxies_hulls(clean):
    a, b = sample_object("VisA"), sample_object("VisB")
    pa, pb = generate(a, 7), generate(b, 7)
    select_only(pa)
    assert bpy.ops.skelform.export_collision(segments=8) == {"FINISHED"}
    hulls = [o for o in bpy.data.objects if o.get("skelform_result") == "collision" and o.parent is a]
    assert len(hulls) == 7
    vl = bpy.context.view_layer
    for o in (a, b, pa, pb):  # whatever Generate left shown or hidden: start with all shown
        o.hide_set(False)
    assert bpy.ops.skelform.toggle_visibility(what="SOURCES") == {"FINISHED"}
    assert a.hide_get() and b.hide_get() and not pa.hide_get() and not pb.hide_get()
    assert a.name in bpy.data.objects  # hidden, not deleted
    assert bpy.ops.skelform.toggle_visibility(what="SOURCES") == {"FINISHED"}
    assert not a.hide_get() and not b.hide_get()
    # one of two hidden: one click hides the other too; the next shows both
    pb.hide_set(True)
    assert bpy.ops.skelform.toggle_visibility(what="PROXIES") == {"FINISHED"}
    assert pa.hide_get() and pb.hide_get() and not a.hide_get()
    assert bpy.ops.skelform.toggle_visibility(what="PROXIES") == {"FINISHED"}
    assert not pa.hide_get() and not pb.hide_get()
    assert bpy.ops.skelform.toggle_visibility(what="HULLS") == {"FINISHED"}
    assert all(h.hide_get() for h in hulls) and not pa.hide_get()
    assert vl.objects.active is not None


def _two_material_object(name):
    """The quadruped with material 'Legs' on faces below the body and 'Body' on the rest."""
    src = sample_object(name)
    body, legs = bpy.data.materials.new(name + "Body"), bpy.data.materials.new(name + "Legs")
    body.diffuse_color, legs.diffuse_color = (0.1, 0.2, 0.9, 1.0), (0.9, 0.8, 0.1, 1.0)
    src.data.materials.append(body)
    src.data.materials.append(legs)
    me = src.data
    centres = np.array([p.center for p in me.polygons])
    y = centres[:, 1]  # OBJ: Y up
    low = y < y.min() + 0.3 * (y.max() - y.min())
    me.polygons.foreach_set("material_index", low.astype(np.int32))
    return src, body, legs


def test_colours_from_source_materials(clean):
    src, body, legs = _two_material_object("Mats")
    body_rgba = tuple(body.diffuse_color)
    px = generate(src, 9)
    palette = [m.name for m in px.data.materials]
    assert all(n.startswith("skelform.proxy.") for n in palette)
    select_only(px)
    assert bpy.ops.skelform.proxy_colors(mode="MATERIALS") == {"FINISHED"}
    got = [m.name for m in px.data.materials]
    assert set(got) == {body.name, legs.name}, got
    # the proxy's lowest slots (legs) show 'Legs', the highest 'Body'
    me = px.data
    slot = np.empty(len(me.polygons), np.int32)
    me.polygons.foreach_get("material_index", slot)
    cy = np.array([p.center[1] for p in me.polygons])
    lowest, highest = slot[np.argmin(cy)], slot[np.argmax(cy)]
    assert me.materials[int(lowest)] is legs and me.materials[int(highest)] is body
    assert tuple(body.diffuse_color) == body_rgba  # the source's materials are shared, never edited
    assert list(src.data.materials) == [body, legs]
    # a re-fit keeps the mode; 'By Part' brings the palette back
    assert bpy.ops.skelform.refit_proxy(budget=12) == {"FINISHED"}
    assert {m.name for m in px.data.materials} == {body.name, legs.name}
    assert bpy.ops.skelform.proxy_colors(mode="PARTS") == {"FINISHED"}
    assert all(m.name.startswith("skelform.proxy.") for m in px.data.materials)
    # the panel setting colours new proxies
    bpy.context.scene.skelform.proxy_objects.colors = "MATERIALS"
    try:
        px2 = generate(src, 7)
        assert {m.name for m in px2.data.materials} == {body.name, legs.name}
    finally:
        bpy.context.scene.skelform.proxy_objects.colors = "PARTS"


# ---------------------------------------------------------------------------------------------
# 2. many objects, evaluated, world space


def test_many_objects_one_failure_evaluated_world(clean):
    good = placed("ManyA")
    arrayed = sample_object("ManyB")
    mod = arrayed.modifiers.new("Array", "ARRAY")
    mod.count = 3
    mod.relative_offset_displace = (1.2, 0.0, 0.0)
    points = bpy.data.meshes.new("ManyC")
    points.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1), (1, 2)], [])
    flat = bpy.data.objects.new("ManyC", points)
    bpy.context.scene.collection.objects.link(flat)
    select_only(good, arrayed, flat)
    with pytest.raises(RuntimeError) as info:
        bpy.ops.skelform.generate_proxy(resolution=RES, budget=7)
    message = str(info.value)
    assert "ManyC" in message and "no faces" in message
    assert "ManyA" not in message and "ManyB" not in message
    pa, pb = bpy.data.objects.get("ManyA.proxy"), bpy.data.objects.get("ManyB.proxy")
    assert pa is not None and pb is not None and bpy.data.objects.get("ManyC.proxy") is None
    # world space: the proxy lies on the placed source
    s, v = world_vertices(good), world_vertices(pa)
    assert np.all(v.min(axis=0) >= s.min(axis=0) - 0.05) and np.all(v.max(axis=0) <= s.max(axis=0) + 0.05)
    # evaluated: the array modifier's three copies are in the proxy (about 3.4x as wide)
    base = np.asarray(api.read_mesh(SAMPLE)[0])
    width = np.ptp(base[:, 0])
    assert np.ptp(world_vertices(pb)[:, 0]) > 3.0 * width
    assert len(arrayed.data.vertices) == len(base)  # the source mesh is untouched


# ---------------------------------------------------------------------------------------------
# 3. descriptors persist in the .blend (it loads another file, then an empty one)


def test_descriptors_survive_save_and_reload(registered, tmp_path):
    src = placed("Saved")
    px = generate(src, 9)
    shape = px["skelform_shape"]
    path = str(tmp_path / "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    bpy.ops.wm.open_mainfile(filepath=path)
    px = bpy.data.objects["Saved.proxy"]
    src = bpy.data.objects["Saved"]
    assert px["skelform_shape"] == shape and px.parent is src and px["skelform_dcylinders"] == 9
    assert px.users_collection[0].name == proxy_link.COLLECTION_NAME
    select_only(px)
    reach = world_vertices(src).max(axis=0)
    src.data.vertices[0].co.x += 50.0  # a re-fit must not read the mesh
    assert bpy.ops.skelform.refit_proxy(budget=15) == {"FINISHED"}
    assert px["skelform_dcylinders"] == 15
    assert np.all(world_vertices(px).max(axis=0) < reach + 0.05)
    assert bpy.ops.skelform.export_collision(segments=8) == {"FINISHED"}
    assert bpy.data.objects.get("UCX_Saved_15") is not None
    bpy.ops.wm.read_homefile(use_empty=True)


def test_proxy_objects_panel_draws(registered, monkeypatch):
    """The 'Proxy Objects' sub-panel of the Skelform tab: the three show/hide buttons, the colour
    mode, the hull settings and Export Collision Hulls; hidden without the compiled module."""
    import types

    from skelform import native

    calls = []

    Layout = recording_layout(calls)

    panel_cls = bpy.types.SKELFORM_PT_proxy_objects
    assert panel_cls.bl_parent_id == "SKELFORM_PT_main" and panel_cls.bl_category == "Skelform"
    panel_cls.draw(types.SimpleNamespace(layout=Layout()), bpy.context)
    ops = [c[1][0] for c in calls if c[0] == "operator"]
    props = [c[1][1] for c in calls if c[0] == "prop"]
    assert ops == ["skelform.toggle_visibility"] * 3 + ["skelform.export_collision"]
    assert {"colors", "segments", "export_fbx", "filepath"} <= set(props)
    assert panel_cls.poll(bpy.context)
    monkeypatch.setattr(native, "_native", None)
    assert not panel_cls.poll(bpy.context)
    assert not bpy.ops.skelform.export_collision.poll()


def test_proxy_objects_panel_text_is_translated_in_parts(registered):
    """The show/hide buttons' text is made of the enum label and the words around it, each
    looked up in the interface translations (a whole made-up sentence would match none)."""
    import types

    view = bpy.context.preferences.view
    saved = (view.language, view.use_translate_interface)
    table = {("*", "Sources"): "Quellen", ("*", "{} (none)"): "{} (keine)"}
    bpy.app.translations.register("skelform_test_translation", {"de_DE": table})
    try:
        view.language = "de_DE"
        view.use_translate_interface = True
        calls = []
        bpy.types.SKELFORM_PT_proxy_objects.draw(types.SimpleNamespace(layout=recording_layout(calls)()),
                                                 bpy.context)
        texts = [c[2].get("text") for c in calls if c[0] == "operator"]
        assert "Quellen (keine)" in texts or any(t.startswith("Quellen (") for t in texts), texts
    finally:
        view.language, view.use_translate_interface = saved
        bpy.app.translations.unregister("skelform_test_translation")


# ---------------------------------------------------------------------------------------------
# Panel state tells the truth


def _layer_collection_of(collection):
    def walk(lc):
        if lc.collection == collection:
            return lc
        for c in lc.children:
            found = walk(c)
            if found is not None:
                return found
        return None
    return walk(bpy.context.view_layer.layer_collection)


def test_show_hide_reads_the_real_visibility(clean):
    src = sample_object("RealVis")
    px = generate(src, 7)
    vl = bpy.context.view_layer
    px.hide_set(False)
    lc = _layer_collection_of(px.users_collection[0])
    assert lc is not None
    lc.hide_viewport = True  # the collection's eye: the proxy's own eye is still open
    try:
        assert not px.hide_get() and not proxy_link.is_shown(px, vl)
        # One click shows it (it used to hide it: its own eye said "shown").
        assert bpy.ops.skelform.toggle_visibility(what="PROXIES") == {"FINISHED"}
        assert proxy_link.is_shown(px, vl)
        assert bpy.ops.skelform.toggle_visibility(what="PROXIES") == {"FINISHED"}
        assert not proxy_link.is_shown(px, vl)
        # The monitor (hide_viewport) counts as hidden too, and showing clears it.
        px.hide_set(False)
        px.hide_viewport = True
        assert bpy.ops.skelform.toggle_visibility(what="PROXIES") == {"FINISHED"}
        assert proxy_link.is_shown(px, vl) and not px.hide_viewport
    finally:
        lc.hide_viewport = False
        px.hide_viewport = False


def test_changing_colours_recolours_proxies_that_are_not_selected(clean):
    src, body, legs = _two_material_object("ColNow")
    px = generate(src, 9)
    select_only(src)  # the proxy is neither selected nor active
    settings = bpy.context.scene.skelform.proxy_objects
    try:
        settings.colors = "MATERIALS"
        assert {m.name for m in px.data.materials} == {body.name, legs.name}
        # A re-fit keeps what the panel says.
        select_only(px)
        assert bpy.ops.skelform.refit_proxy(budget=12) == {"FINISHED"}
        assert {m.name for m in px.data.materials} == {body.name, legs.name}
        select_only(src)
        settings.colors = "PARTS"
        assert all(m.name.startswith("skelform.proxy.") for m in px.data.materials)
    finally:
        settings.colors = "PARTS"


def test_hidden_active_source_says_why_buttons_are_greyed(clean):
    from skelform.blender.common import no_source_message

    src = sample_object("HiddenSrc")
    select_only(src)
    src.hide_set(True)  # as the Outliner leaves it: active, hidden, and so not selected
    bpy.context.view_layer.objects.active = src
    assert not bpy.context.selected_objects
    assert not bpy.ops.skelform.generate_proxy.poll()
    msg = no_source_message(bpy.context)
    assert "'HiddenSrc' is hidden" in msg and "show it" in msg
    src.hide_set(False)
    assert "hidden" not in no_source_message(bpy.context)
