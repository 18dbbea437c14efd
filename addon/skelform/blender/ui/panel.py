"""3D View sidebar tab "Skelform"."""

import bpy
from bpy.props import BoolProperty, IntProperty, PointerProperty

from ...core.pipeline import RESOLUTION_MAX, RESOLUTION_MIN
from ..operators.decompose_parts import SKELFORM_OT_decompose_parts, native_problem


class SkelformSettings(bpy.types.PropertyGroup):
    resolution: IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                            default=80, min=RESOLUTION_MIN, max=RESOLUTION_MAX)
    show_skeleton: BoolProperty(name="Skeleton Object", description="Also add the refined curve skeleton",
                                default=True)


class SKELFORM_PT_main(bpy.types.Panel):
    bl_label = "Skelform"
    bl_idname = "SKELFORM_PT_main"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Skelform"

    def draw(self, context):
        layout = self.layout
        problem = native_problem()
        if problem is not None:
            box = layout.box()
            lines = problem.splitlines()
            box.label(text=lines[0], icon="ERROR")
            for line in lines[1:]:
                box.label(text=line)
            return
        settings = context.scene.skelform
        col = layout.column()
        col.prop(settings, "resolution")
        col.prop(settings, "show_skeleton")
        op = layout.operator(SKELFORM_OT_decompose_parts.bl_idname, icon="MOD_EXPLODE")
        op.resolution = settings.resolution
        op.show_skeleton = settings.show_skeleton


classes = (SkelformSettings, SKELFORM_PT_main)


def register_properties():
    bpy.types.Scene.skelform = PointerProperty(type=SkelformSettings)


def unregister_properties():
    del bpy.types.Scene.skelform
