"""bpy side of the add-on: operators, the sidebar panel, batch helpers.

skelform.register() (the package __init__) calls register() here; nothing in this folder is
imported outside Blender. The native module may be missing: registration still succeeds and
the panel shows the one actionable error (operators.native_problem).
"""

import bpy

from . import operators, panel, proxy_operators
from . import sketch as sketch_ui  # Pipeline B: Sketch panel, part operators

# Registered in order, unregistered in reverse (property groups before what uses them).
classes = (
    panel.SkelformSettings,
    operators.SKELFORM_OT_decompose_parts,
    panel.SKELFORM_PT_main,
)


def _menu_entry(self, context):
    self.layout.operator(operators.SKELFORM_OT_decompose_parts.bl_idname)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    panel.register_properties()
    bpy.types.VIEW3D_MT_object.append(_menu_entry)
    proxy_operators.register()  # thumbnail proxies: operators, Scene.skelform_proxy, sub-panel
    sketch_ui.register()


def unregister():
    sketch_ui.unregister()
    proxy_operators.unregister()
    bpy.types.VIEW3D_MT_object.remove(_menu_entry)
    panel.unregister_properties()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
