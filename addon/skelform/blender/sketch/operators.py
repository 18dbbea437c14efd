"""Operators of Pipeline B: Build Elements and the part-tree tools of §5.4 (attach, detach,
switch root, duplicate, delete, colour). Thin: they pick objects, call ../sketch_rig.py, and
turn its errors into reports. All are undoable and found by F3 (bl_label)."""

import bpy
from bpy.props import BoolProperty, FloatVectorProperty

from ...core import sketch_tree
from .. import gpencil_adapter, sketch_rig


def _poll_object_mode(cls, context):
    if context.mode != "OBJECT":
        cls.poll_message_set("Switch to Object Mode")
        return False
    return True


def _active_part(context):
    ob = context.active_object
    return ob if ob is not None and sketch_rig.rig_of(ob) is not None and "skelform_part" in ob else None


def _selected_parts(context):
    return [ob for ob in context.selected_objects if "skelform_part" in ob and sketch_rig.rig_of(ob) is not None]


def _viewer_direction(context):
    """Towards the person drawing: the 3D View's view direction reversed, else Front view's -Y."""
    rv3d = getattr(context, "region_data", None)
    if rv3d is not None and hasattr(rv3d, "view_rotation"):
        from mathutils import Vector  # noqa: PLC0415
        d = rv3d.view_rotation @ Vector((0.0, 0.0, 1.0))
        return tuple(d)
    return gpencil_adapter.FRONT_VIEWER


class SKELFORM_OT_build_elements(bpy.types.Operator):
    """Build 3D elements and a rig from the active Grease Pencil sketch (contours, skeletons,
    ellipses); replaces this sketch's previous result"""

    bl_idname = "skelform.build_elements"
    bl_label = "Build Elements"
    bl_options = {"REGISTER", "UNDO"}

    use_view: BoolProperty(name="Face the View", default=False, options={"SKIP_SAVE"},
                           description="Orient the fitted plane towards the 3D View instead of Front view")

    @classmethod
    def poll(cls, context):
        if not _poll_object_mode(cls, context):
            return False
        if not gpencil_adapter.is_grease_pencil(context.active_object):
            cls.poll_message_set("Make a Grease Pencil sketch the active object")
            return False
        return True

    def execute(self, context):
        s = context.scene.skelform_sketch
        gp_ob = context.active_object
        viewer = _viewer_direction(context) if self.use_view else None
        try:
            out = sketch_rig.build_elements(context, gp_ob, s.classifier(), s.engine_options(), s.auto_tree, viewer)
        except (sketch_rig.SketchError, sketch_tree.CycleError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        except (ValueError, RuntimeError) as exc:  # the engine's InvalidInputError & co.
            self.report({"ERROR"}, f"Build Elements: {exc}")
            return {"CANCELLED"}
        for stroke, message in out["diagnostics"]:
            self.report({"WARNING"}, f"stroke {stroke}: {message}" if stroke >= 0 else message)
        if out["skipped"]:
            self.report({"INFO"}, f"{out['skipped']} strokes on no chosen layer/material were ignored")
        context.view_layer.objects.active = gp_ob
        self.report({"INFO"}, f"{len(out['parts'])} elements, {len(out['rig'].data.bones)} bones in "
                              f"'{out['rig'].name}' ({out['seconds'] * 1000:.0f} ms)")
        return {"FINISHED"}


class SKELFORM_OT_attach_part(bpy.types.Operator):
    """Attach the selected sketch parts as children of the active part (§5.4)"""

    bl_idname = "skelform.attach_part"
    bl_label = "Attach Part"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _poll_object_mode(cls, context):
            return False
        parent = _active_part(context)
        if parent is None:
            cls.poll_message_set("Make the parent sketch part active")
            return False
        if not [p for p in _selected_parts(context) if p is not parent]:
            cls.poll_message_set("Also select the part(s) to attach")
            return False
        return True

    def execute(self, context):
        parent = _active_part(context)
        done = 0
        for child in [p for p in _selected_parts(context) if p is not parent]:
            try:
                sketch_rig.attach(context, child, parent)
                done += 1
            except (sketch_tree.CycleError, sketch_rig.SketchError) as exc:
                self.report({"WARNING"}, f"'{child.name}' not attached: {exc}")
        if not done:
            return {"CANCELLED"}
        self.report({"INFO"}, f"{done} part(s) attached to '{parent.name}'")
        return {"FINISHED"}


class _OnSelectedParts:
    """Object-mode operator acting on each selected sketch part."""

    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        if not _poll_object_mode(cls, context):
            return False
        if not _selected_parts(context):
            cls.poll_message_set("Select one or more sketch parts (meshes built by Build Elements)")
            return False
        return True

    def each_part(self, context, action, done):
        """`action(context, part)` on every selected part, then one INFO report 'N part(s) <done>'."""
        parts = _selected_parts(context)
        for part in parts:
            action(context, part)
        self.report({"INFO"}, f"{len(parts)} part(s) {done}")
        return {"FINISHED"}


class SKELFORM_OT_detach_part(_OnSelectedParts, bpy.types.Operator):
    """Detach the selected sketch parts from their parents (their own children stay attached)"""

    bl_idname = "skelform.detach_part"
    bl_label = "Detach Part"

    def execute(self, context):
        return self.each_part(context, sketch_rig.detach, "detached")


class SKELFORM_OT_switch_root(_OnSelectedParts, bpy.types.Operator):
    """Move the root of the selected tubes/ellipsoids to the other end of their skeleton; the
    shape stays where it is"""

    bl_idname = "skelform.switch_root"
    bl_label = "Switch Part Root"

    def execute(self, context):
        done = 0
        for part in _selected_parts(context):
            try:
                sketch_rig.switch_root(context, part)
                done += 1
            except sketch_rig.SketchError as exc:
                self.report({"WARNING"}, str(exc))
        if not done:
            return {"CANCELLED"}
        self.report({"INFO"}, f"root switched on {done} part(s)")
        return {"FINISHED"}


class SKELFORM_OT_duplicate_part(_OnSelectedParts, bpy.types.Operator):
    """Copy the selected sketch parts without parent or children, optionally mirrored across the
    sketch's vertical axis"""

    bl_idname = "skelform.duplicate_part"
    bl_label = "Duplicate Part"

    mirror: BoolProperty(name="Mirror", default=True,
                         description="Mirror the copy across the sketch's vertical axis")

    def execute(self, context):
        copies = [sketch_rig.duplicate(context, part, self.mirror) for part in _selected_parts(context)]
        for ob in context.selected_objects:
            ob.select_set(False)
        for ob in copies:
            ob.select_set(True)
        context.view_layer.objects.active = copies[-1]
        self.report({"INFO"}, f"{len(copies)} part(s) duplicated" + (" (mirrored)" if self.mirror else ""))
        return {"FINISHED"}


class SKELFORM_OT_delete_part(_OnSelectedParts, bpy.types.Operator):
    """Delete the selected sketch parts and their bones; their children are detached, not deleted"""

    bl_idname = "skelform.delete_part"
    bl_label = "Delete Part"

    def execute(self, context):
        return self.each_part(context, sketch_rig.delete, "deleted")


class SKELFORM_OT_part_color(_OnSelectedParts, bpy.types.Operator):
    """Set the colour of the selected sketch parts"""

    bl_idname = "skelform.part_color"
    bl_label = "Set Part Colour"

    color: FloatVectorProperty(name="Colour", subtype="COLOR", size=3, min=0.0, max=1.0, default=(0.8, 0.3, 0.2))

    def execute(self, context):
        for part in _selected_parts(context):
            sketch_rig.set_color(part, self.color)
        return {"FINISHED"}


class SKELFORM_MT_sketch(bpy.types.Menu):
    """Object > Skelform Sketch: puts every sketch operator in a menu, which is what F3 (menu
    search) finds in Blender 3.x without Developer Extras."""

    bl_idname = "SKELFORM_MT_sketch"
    bl_label = "Skelform Sketch"

    def draw(self, context):
        layout = self.layout
        layout.operator(SKELFORM_OT_build_elements.bl_idname, icon="OUTLINER_OB_ARMATURE")
        layout.separator()
        for cls in (SKELFORM_OT_attach_part, SKELFORM_OT_detach_part, SKELFORM_OT_switch_root,
                    SKELFORM_OT_duplicate_part, SKELFORM_OT_delete_part, SKELFORM_OT_part_color):
            layout.operator(cls.bl_idname)


def _menu_entry(self, context):
    self.layout.menu(SKELFORM_MT_sketch.bl_idname)


classes = (SKELFORM_MT_sketch, SKELFORM_OT_build_elements, SKELFORM_OT_attach_part, SKELFORM_OT_detach_part, SKELFORM_OT_switch_root,
           SKELFORM_OT_duplicate_part, SKELFORM_OT_delete_part, SKELFORM_OT_part_color)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_object.append(_menu_entry)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(_menu_entry)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
