"""skelform.blender.compat in Debian's Blender 3.4: the 3.4 branches on real data, the 4.x/5.x
branches on stand-ins (no official build runs here; docs/extension.md lists the breaks).

Run alone: blender --background --factory-startup --python-exit-code 1 \
    --python tests/blender/run_blender_tests.py -- -q -k test_compat
"""

import math

import bpy
import pytest

from skelform.blender import compat, mesh_io

V34, V41, V42, V43, V45, V50 = (3, 4, 1), (4, 1, 0), (4, 2, 0), (4, 3, 0), (4, 5, 0), (5, 0, 0)


def _cube_mesh(name):
    me = bpy.data.meshes.new(name)
    v = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    f = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    me.from_pydata(v, [], f)
    me.update()
    return me


class StubMesh:
    """A 4.1+ mesh: no auto smooth, set_sharp_from_angle instead."""

    def __init__(self):
        self.calls = []

    def set_sharp_from_angle(self, angle):
        self.calls.append(angle)


class StubMaterial:
    def __init__(self, node_tree):
        self.node_tree = node_tree
        self.set = []

    def __setattr__(self, name, value):
        if name == "use_nodes":
            self.set.append(value)
        object.__setattr__(self, name, value)


def test_running_blender_is_34():
    assert compat.blender_version()[:2] == (3, 4)


def test_polygon_sizes_written_in_34_not_from_40():
    me = mesh_io.new_mesh("compat.sizes", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)],
                          [0, 4, 7], [0, 1, 2, 3, 1, 4, 2])
    try:
        assert [len(p.vertices) for p in me.polygons] == [4, 3]
        assert compat.set_polygon_sizes(me, [4, 3]) is True
        assert compat.set_polygon_sizes(None, [4, 3], version=(4, 0, 0)) is False  # never touched
    finally:
        bpy.data.meshes.remove(me)


def test_sharp_by_angle_34_uses_auto_smooth():
    me = _cube_mesh("compat.smooth")
    try:
        assert compat.set_sharp_by_angle(me, math.radians(40)) == "auto_smooth"
        assert me.use_auto_smooth and me.auto_smooth_angle == pytest.approx(math.radians(40))
    finally:
        bpy.data.meshes.remove(me)


def test_mesh_io_shade_smooth_still_keeps_corners_in_34():
    me = _cube_mesh("compat.shade")
    try:
        mesh_io.shade_smooth(me, angle_deg=50.0)
        assert all(p.use_smooth for p in me.polygons)
        assert me.use_auto_smooth and me.auto_smooth_angle == pytest.approx(math.radians(50))
    finally:
        bpy.data.meshes.remove(me)


def test_sharp_by_angle_41_and_later_marks_sharp_edges():
    for version in (V41, V42, V43, V50):
        stub = StubMesh()
        assert compat.set_sharp_by_angle(stub, 0.5, version=version) == "sharp_edge"
        assert stub.calls == [0.5]


def test_material_nodes():
    mat = bpy.data.materials.new("compat.material")
    try:
        tree = compat.use_material_nodes(mat)
        assert mat.use_nodes and tree is not None and tree.nodes.get("Principled BSDF") is not None
    finally:
        bpy.data.materials.remove(mat)
    five = StubMaterial(node_tree=object())  # 5.0: every material has a tree; use_nodes deprecated
    compat.use_material_nodes(five, version=V50)
    assert five.set == []
    four = StubMaterial(node_tree=None)
    compat.use_material_nodes(four, version=V45)
    assert four.set == [True]


def test_gltf_vertex_color_kwargs():
    props = bpy.ops.export_scene.gltf.get_rna_type().properties
    assert compat.gltf_vertex_color_kwargs(props) == {"export_colors": True}  # 3.4's exporter
    assert compat.gltf_vertex_color_kwargs({"export_vertex_color", "export_format"}) == \
        {"export_vertex_color": "ACTIVE"}                                     # 4.2+
    assert compat.gltf_vertex_color_kwargs({"export_format"}) == {}           # 4.1: no switch


def test_addon_identity_legacy_and_extension():
    assert compat.addon_module_name() == "skelform"  # imported from addon/ here: legacy layout
    assert not compat.is_extension()
    ext = "bl_ext.user_default.skelform.blender"
    assert compat.addon_module_name(ext) == "bl_ext.user_default.skelform"
    assert compat.is_extension(ext)
    assert compat.addon_preferences(bpy.context) is None  # no AddonPreferences, not enabled here


def test_user_data_dir_34():
    path = compat.user_data_dir(create=False)
    assert path.rstrip("/").endswith("skelform")
    # An extension name on 3.4 (no extension_path_user) still falls back to the config folder.
    assert compat.user_data_dir(create=False, package="bl_ext.user_default.skelform.blender",
                                version=V34).rstrip("/").endswith("skelform")


def test_grease_pencil_switches():
    assert compat.grease_pencil_object_type() == "GPENCIL"
    assert compat.grease_pencil_object_type(V42) == "GPENCIL"
    assert compat.grease_pencil_object_type(V43) == "GREASEPENCIL"
    assert compat.grease_pencil_object_type(V50) == "GREASEPENCIL"

    class Data:
        grease_pencils = "grease_pencils"
        grease_pencils_v3 = "grease_pencils_v3"

    assert compat.grease_pencil_data(V42, Data) == "grease_pencils"
    assert compat.grease_pencil_data(V43, Data) == "grease_pencils_v3"
    assert compat.grease_pencil_data(V45, Data) == "grease_pencils_v3"
    assert compat.grease_pencil_data(V50, Data) == "grease_pencils"


def test_grease_pencil_object_in_34():
    gp = compat.grease_pencil_data().new("compat.gp")
    ob = bpy.data.objects.new("compat.gp", gp)
    try:
        assert ob.type == compat.grease_pencil_object_type()
        assert compat.is_grease_pencil(ob)
    finally:
        bpy.data.objects.remove(ob)
        bpy.data.grease_pencils.remove(gp)


def test_eevee_engine_id():
    scene = bpy.context.scene
    before = scene.render.engine
    try:
        scene.render.engine = compat.eevee_engine_id()  # a valid enum item in 3.4
        assert scene.render.engine == "BLENDER_EEVEE"
    finally:
        scene.render.engine = before
    assert compat.eevee_engine_id(V42) == "BLENDER_EEVEE_NEXT"
    assert compat.eevee_engine_id(V45) == "BLENDER_EEVEE_NEXT"
    assert compat.eevee_engine_id(V50) == "BLENDER_EEVEE"


def test_temp_override():
    window = bpy.context.window
    with compat.temp_override(bpy.context, window=window):
        assert bpy.context.window == window
