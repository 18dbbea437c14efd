"""Sidebar panel "Sketch" (tab Skelform) and its settings (Scene.skelform_sketch)."""

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, PointerProperty, StringProperty

from .. import gpencil_adapter

CURVE_FITS = (
    ("feature", "Feature-Preserving", "Cubic between key points, lines where there are none (§5.2)"),
    ("bezier", "Quadratic Bézier", "One quadratic piece between consecutive turning points"),
    ("cubic", "Natural Cubic", "A natural cubic spline through the turning points"),
    ("line", "Line", "Straight segments between turning points"),
    ("none", "None", "The refined points as they are"),
)


class SkelformSketchSettings(bpy.types.PropertyGroup):
    classify_by: EnumProperty(
        name="Stroke Kinds By", description="What tells contours, skeletons and ellipses apart (never closedness)",
        items=(("LAYER", "Layer", "Each kind on its own layer"),
               ("MATERIAL", "Material", "Each kind drawn with its own material")), default="LAYER")
    contour_layer: StringProperty(name="Contours", default=gpencil_adapter.DEFAULT_LAYERS["contour"],
                                  description="Layer holding the contour strokes")
    skeleton_layer: StringProperty(name="Skeletons", default=gpencil_adapter.DEFAULT_LAYERS["skeleton"],
                                   description="Layer holding the skeleton strokes")
    ellipse_layer: StringProperty(name="Ellipses", default=gpencil_adapter.DEFAULT_LAYERS["ellipse"],
                                  description="Layer holding the ellipse strokes")
    contour_material: StringProperty(name="Contours", default="Contour",
                                     description="Material of the contour strokes")
    skeleton_material: StringProperty(name="Skeletons", default="Skeleton",
                                      description="Material of the skeleton strokes")
    ellipse_material: StringProperty(name="Ellipses", default="Ellipse",
                                     description="Material of the ellipse strokes")
    curve_fit: EnumProperty(name="Curve Fit", items=CURVE_FITS, default="feature",
                            description="How refined contours are fitted (§5.2)")
    prism_thickness: FloatProperty(name="Prism Thickness", default=0.0, min=0.0, soft_max=10.0, unit="LENGTH",
                                   description="Depth of prisms; 0 = a quarter of the contour's smaller side")
    auto_tree: BoolProperty(name="Automatic Part Tree", default=True,
                            description="Attach each element to the element its root lies in")
    mirror_duplicate: BoolProperty(name="Mirror Duplicates", default=True,
                                   description="Duplicate Part mirrors the copy across the sketch's vertical axis")

    def classifier(self):
        if self.classify_by == "MATERIAL":
            names = {"contour": self.contour_material, "skeleton": self.skeleton_material,
                     "ellipse": self.ellipse_material}
        else:
            names = {"contour": self.contour_layer, "skeleton": self.skeleton_layer, "ellipse": self.ellipse_layer}
        return gpencil_adapter.Classifier(self.classify_by, names)

    def engine_options(self):
        return {"fit": self.curve_fit, "prism_thickness": float(self.prism_thickness)}


class SKELFORM_PT_sketch(bpy.types.Panel):
    bl_label = "Sketch"
    bl_idname = "SKELFORM_PT_sketch"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Skelform"

    def draw(self, context):
        layout = self.layout
        s = context.scene.skelform_sketch
        ob = context.object
        col = layout.column(align=True)
        col.prop(s, "classify_by", expand=True)
        gp_data = ob.data if ob is not None and gpencil_adapter.is_grease_pencil(ob) else None
        # Labels on their own line: beside the field they are cut to "Cont..." at the default
        # sidebar width.
        for kind in ("contour", "skeleton", "ellipse"):
            col = layout.column(align=True)
            col.label(text="%s strokes" % kind.title())
            if s.classify_by == "LAYER":
                if gp_data is not None:  # legacy and v3 data both have a named `layers` collection
                    col.prop_search(s, kind + "_layer", gp_data, "layers", text="", icon="OUTLINER_DATA_GP_LAYER")
                else:
                    col.prop(s, kind + "_layer", text="", icon="OUTLINER_DATA_GP_LAYER")
            else:
                col.prop_search(s, kind + "_material", bpy.data, "materials", text="", icon="MATERIAL")
        col = layout.column()
        col.label(text="Curve Fit")
        col.prop(s, "curve_fit", text="")
        col.prop(s, "prism_thickness")
        col.prop(s, "auto_tree")
        layout.operator("skelform.build_elements", icon="OUTLINER_OB_ARMATURE")
        box = layout.box()
        box.label(text="Parts", icon="BONE_DATA")
        row = box.row(align=True)
        row.operator("skelform.attach_part", text="Attach")
        row.operator("skelform.detach_part", text="Detach")
        row = box.row(align=True)
        row.operator("skelform.switch_root", text="Switch Root")
        row.operator("skelform.delete_part", text="Delete")
        row = box.row(align=True)
        op = row.operator("skelform.duplicate_part", text="Duplicate")
        op.mirror = s.mirror_duplicate
        row.prop(s, "mirror_duplicate", text="Mirror")
        if ob is not None and "skelform_part" in ob and len(ob.data.materials):
            box.prop(ob.data.materials[0], "diffuse_color", text="Colour")
        hint = layout.column(align=True)
        hint.scale_y = 0.8
        hint.label(text="Draw in Front view (numpad 1) over", icon="INFO")
        hint.label(text="a reference image (Add > Image >")
        hint.label(text="Reference): contours, then skeletons.")


classes = (SkelformSketchSettings, SKELFORM_PT_sketch)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.skelform_sketch = PointerProperty(type=SkelformSketchSettings)


def unregister():
    del bpy.types.Scene.skelform_sketch
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
