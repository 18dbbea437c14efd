"""3D View sidebar tab "Skelform": the main panel, its "Thumbnail Proxy" sub-panel and the
scene settings they show (Scene.skelform, Scene.skelform_proxy)."""

import bpy
from bpy.props import BoolProperty

from ..common import budget_property, native_problem, resolution_property, weights_property
from ..operators.decompose_parts import SKELFORM_OT_decompose_parts
from ..operators.thumbnail_proxy import SKELFORM_OT_generate_proxy, SKELFORM_OT_refit_proxy, budget_changed, is_proxy


class SkelformSettings(bpy.types.PropertyGroup):
    resolution: resolution_property()
    show_skeleton: BoolProperty(name="Skeleton Object", description="Also add the refined curve skeleton",
                                default=True)


class _SidebarTab:
    """Where every Skelform panel sits: the 3D View sidebar (N), tab "Skelform"."""
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Skelform"


class SKELFORM_PT_main(_SidebarTab, bpy.types.Panel):
    bl_label = "Skelform"
    bl_idname = "SKELFORM_PT_main"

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


class SkelformProxySettings(bpy.types.PropertyGroup):
    budget: budget_property("Number of d-cylinders of a thumbnail proxy; changing it re-fits the active proxy",
                            update=budget_changed)
    weights: weights_property()
    auto_refit: BoolProperty(name="Re-fit on Change", description="Changing the budget re-fits the active proxy",
                             default=True)


class SKELFORM_PT_proxy(_SidebarTab, bpy.types.Panel):
    bl_label = "Thumbnail Proxy"
    bl_idname = "SKELFORM_PT_proxy"
    bl_parent_id = "SKELFORM_PT_main"

    @classmethod
    def poll(cls, context):
        return native_problem() is None and getattr(context.scene, "skelform_proxy", None) is not None

    def draw(self, context):
        layout = self.layout
        settings = context.scene.skelform_proxy
        col = layout.column()
        col.prop(settings, "budget")
        col.prop(settings, "weights")
        col.prop(settings, "auto_refit")
        op = layout.operator(SKELFORM_OT_generate_proxy.bl_idname, icon="MESH_CYLINDER")
        op.budget = settings.budget
        op.weights = settings.weights
        main = getattr(context.scene, "skelform", None)
        if main is not None:
            op.resolution = main.resolution
        op = layout.operator(SKELFORM_OT_refit_proxy.bl_idname, icon="FILE_REFRESH")
        op.budget = settings.budget
        op.weights = settings.weights
        ob = context.view_layer.objects.active
        if is_proxy(ob):
            layout.label(text=f"{ob.name}: {ob.get('skelform_dcylinders', '?')} d-cylinders")
            dropped = list(ob.get("skelform_dropped_parts", []))
            if dropped:
                layout.label(text=f"dropped parts: {', '.join(str(p) for p in dropped)}", icon="INFO")
