"""The Sketch panel, its settings and the Skelform Sketch menu register, draw and unregister."""

import types

import bpy

import skelform
import sketch_support as sup
from conftest import recording_layout

OPERATORS = ("setup_sketch_layers", "build_elements", "attach_part", "detach_part", "switch_root", "duplicate_part",
             "delete_part", "part_color")


def _registered():
    return {
        "panel": hasattr(bpy.types, "SKELFORM_PT_sketch"),
        "menu": hasattr(bpy.types, "SKELFORM_MT_sketch"),
        "settings": hasattr(bpy.types.Scene, "skelform") and hasattr(bpy.context.scene.skelform, "sketch"),
        **{op: op in dir(bpy.ops.skelform) for op in OPERATORS},
    }


def test_register_draw_unregister():
    assert not any(_registered().values()), "left registered by an earlier test"
    skelform.register()
    try:
        assert all(_registered().values()), _registered()
        s = bpy.context.scene.skelform.sketch
        assert (s.contour_layer, s.skeleton_layer, s.ellipse_layer) == ("Contour", "Skeleton", "Ellipse")
        assert s.classifier().kind_of("skeleton", "") == "skeleton"  # layer names, case-insensitive
        s.classify_by = "MATERIAL"
        assert s.classifier().kind_of("Contour", "Ellipse") == "ellipse"
        s.classify_by = "LAYER"
        sup.install_engine()
        ob = sup.new_sketch("mug")
        for active in (ob, None):
            calls = []
            bpy.context.view_layer.objects.active = active
            bpy.types.SKELFORM_PT_sketch.draw(types.SimpleNamespace(layout=recording_layout(calls)()), bpy.context)
            ops = [c[1][0] for c in calls if c[0] == "operator"]
            assert "skelform.build_elements" in ops and "skelform.attach_part" in ops
            assert any(c[0] == "label" and "Front view" in c[2].get("text", "") for c in calls)
        calls = []
        bpy.types.SKELFORM_MT_sketch.draw(types.SimpleNamespace(layout=recording_layout(calls)()), bpy.context)
        assert sorted(c[1][0] for c in calls if c[0] == "operator") == sorted("skelform." + o for o in OPERATORS)
    finally:
        from skelform.blender.sketch import build as sketch_build
        sketch_build.ENGINE_OVERRIDE = None
        skelform.unregister()
    assert not any(_registered().values()), _registered()
