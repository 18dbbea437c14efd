"""Writes the sketch fixtures (legacy Grease Pencil, Blender <= 4.2) into blend_fixtures/:

    blender --background --factory-startup --python blend_fixtures/make_sketch_fixtures.py -- [OUT_DIR]

Each file holds one Grease Pencil object named after the sketch, drawn on the Front (X-Z)
plane with three layers `Contour`, `Skeleton`, `Ellipse` and three materials of the same
names (so classifying by layer and by material both work). The strokes are hand-like
(blend_fixtures/sketch_strokes.py): jitter, gaps, overshoot, any order.
"""

import os
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sketch_strokes  # noqa: E402

COLORS = {"contour": (0.05, 0.05, 0.05, 1), "skeleton": (0.1, 0.3, 0.9, 1), "ellipse": (0.8, 0.2, 0.1, 1)}
LAYERS = {"contour": "Contour", "skeleton": "Skeleton", "ellipse": "Ellipse"}


def gp_material(kind):
    name = LAYERS[kind]
    mat = bpy.data.materials.get(name)
    if mat is None or not mat.is_grease_pencil:
        mat = bpy.data.materials.new(name)
        bpy.data.materials.create_gpencil_data(mat)
        mat.grease_pencil.color = COLORS[kind]
    return mat


def make_sketch_object(name, strokes, depth_wobble=0.002, seed=0, layer_of=None):
    """A legacy Grease Pencil object with `strokes` [(kind, (N,2))] on the Front plane.
    layer_of: kind -> layer name (default: the kind's default layer)."""
    layer_of = layer_of or LAYERS
    gpd = bpy.data.grease_pencils.new(name)
    ob = bpy.data.objects.new(name, gpd)
    bpy.context.scene.collection.objects.link(ob)
    kinds = ("contour", "skeleton", "ellipse")
    for kind in kinds:
        ob.data.materials.append(gp_material(kind))
    layers = {}
    for kind in kinds:
        lname = layer_of[kind]
        if lname not in layers:
            layer = gpd.layers.new(lname)
            layers[lname] = layer.frames.new(1)
    for i, (kind, pts) in enumerate(strokes):
        co = sketch_strokes.to_3d(pts, depth_wobble, seed + i)
        s = layers[layer_of[kind]].strokes.new()
        s.display_mode = "3DSPACE"
        s.line_width = 12
        s.material_index = kinds.index(kind)
        s.points.add(len(co))
        s.points.foreach_set("co", co.ravel())
    return ob


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = argv[0] if argv else HERE
    os.makedirs(out, exist_ok=True)
    for name in sketch_strokes.SKETCHES:
        bpy.ops.wm.read_factory_settings(use_empty=True)
        make_sketch_object(name, sketch_strokes.draw(name, hand_drawn=True, seed=7))
        cam = bpy.data.objects.new("Front", bpy.data.cameras.new("Front"))
        bpy.context.scene.collection.objects.link(cam)
        cam.location = (0, -6, 0.8)
        cam.rotation_euler = (1.5708, 0, 0)
        bpy.context.scene.camera = cam
        path = os.path.join(out, name + ".blend")
        bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
        print("wrote", path)


if __name__ == "__main__":
    main()
