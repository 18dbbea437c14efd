"""Operators. Thin: properties -> plain arrays -> the bpy-free core -> objects; core errors
become report() messages and {'CANCELLED'} (STYLE.md, glTF-Blender-IO)."""

import json

import bpy
import numpy as np
from bpy.props import BoolProperty, IntProperty

from .. import batch, native
from . import mesh_io

PARTS_SUFFIX = ".parts"
SKELETON_SUFFIX = ".skeleton"


def native_problem():
    """None when the compiled core imported, else the one actionable message."""
    if native.available():
        return None
    return native.error_message() or "Skelform: the compiled module is unavailable; run scripts/setup.sh"


def selected_meshes(context):
    return sorted((ob for ob in context.selected_objects if ob.type == "MESH" and not ob.get("skelform_result")),
                  key=lambda o: o.name)


def _link_like(new_ob, source):
    collections = list(source.users_collection) or [bpy.context.scene.collection]
    for coll in collections:
        coll.objects.link(new_ob)


def _remove_previous(name, source_name):
    ob = bpy.data.objects.get(name)
    if ob is not None and ob.get("skelform_source") == source_name:
        for child in list(ob.children):
            if child.get("skelform_source") == source_name:
                data = child.data
                bpy.data.objects.remove(child)
                if data is not None and data.users == 0:
                    bpy.data.meshes.remove(data)
        data = ob.data
        bpy.data.objects.remove(ob)
        if data is not None and data.users == 0:
            bpy.data.meshes.remove(data)


def decompose_object(context, source, resolution, with_skeleton=True):
    """Decompose one mesh object (modifiers applied, world space) and add `<name>.parts` (a
    coloured copy) and `<name>.skeleton`. The source object and its mesh are not modified."""
    depsgraph = context.evaluated_depsgraph_get()
    ob_eval = source.evaluated_get(depsgraph)
    copy = bpy.data.meshes.new_from_object(ob_eval, preserve_all_data_layers=True, depsgraph=depsgraph)
    try:
        if len(copy.polygons) == 0:
            raise batch.BatchError("the mesh has no faces")
        verts, offsets, indices = mesh_io.mesh_arrays(copy, source.matrix_world)
        mesh = batch.MeshData(vertices=verts, face_offsets=offsets, face_indices=indices)
        result = batch.default_decompose(mesh, resolution)
        labels = batch.face_labels_of(result, mesh.num_faces)
        _remove_previous(source.name + PARTS_SUFFIX, source.name)
        copy.name = source.name + PARTS_SUFFIX
        mesh_io.color_faces_by_part(copy, labels)
    except Exception:
        bpy.data.meshes.remove(copy)
        raise
    parts = bpy.data.objects.new(source.name + PARTS_SUFFIX, copy)
    parts.matrix_world = source.matrix_world.copy()
    parts["skelform_source"] = source.name
    parts["skelform_result"] = "parts"
    parts["skelform_num_parts"] = int(result.num_parts)
    parts["skelform_resolution"] = int(resolution)
    doc = batch.skeleton_document(result, source.name, "", "", mesh, {"resolution": int(resolution)})
    parts["skelform_skeleton"] = json.dumps(doc, separators=(",", ":"))
    _link_like(parts, source)
    skeleton = None
    if with_skeleton and len(np.asarray(result.sv_positions)):
        from .render import bounding_sphere
        _, radius = bounding_sphere(verts)
        skel_me = mesh_io.skeleton_mesh(source.name + SKELETON_SUFFIX, result.sv_positions, result.edges,
                                        result.sv_kinds, tube_radius=radius * 0.006, marker_radius=radius * 0.016)
        skeleton = bpy.data.objects.new(source.name + SKELETON_SUFFIX, skel_me)
        skeleton["skelform_source"] = source.name
        skeleton["skelform_result"] = "skeleton"
        _link_like(skeleton, source)
        # World-space positions; parented so it follows the parts object when that is moved.
        skeleton.parent = parts
        skeleton.matrix_parent_inverse = parts.matrix_world.inverted()
        skeleton.show_in_front = True
    return parts, skeleton, result


class SKELFORM_OT_decompose_parts(bpy.types.Operator):
    """Decompose the selected meshes into parts along their voxel skeleton; adds a coloured copy
    '<name>.parts' and a '<name>.skeleton' object, leaving the originals untouched"""

    bl_idname = "skelform.decompose_parts"
    bl_label = "Decompose into Parts"
    bl_options = {"REGISTER", "UNDO"}

    resolution: IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                            default=80, min=batch.RESOLUTION_MIN, max=batch.RESOLUTION_MAX)
    show_skeleton: BoolProperty(name="Skeleton Object", description="Also add the refined curve skeleton",
                                default=True)

    @classmethod
    def poll(cls, context):
        problem = native_problem()
        if problem is not None:
            cls.poll_message_set(problem.splitlines()[0])
            return False
        if context.mode != "OBJECT":
            cls.poll_message_set("Switch to Object Mode")
            return False
        if not selected_meshes(context):
            cls.poll_message_set("Select one or more mesh objects")
            return False
        return True

    def execute(self, context):
        done, failed = [], []
        for source in selected_meshes(context):
            try:
                parts, skeleton, result = decompose_object(context, source, self.resolution, self.show_skeleton)
            except Exception as e:  # core errors carry actionable messages
                failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
                continue
            done.append((source, parts, skeleton, result))
        if not done:
            return {"CANCELLED"}
        for source, parts, skeleton, _ in done:
            source.select_set(False)
            parts.select_set(True)
        context.view_layer.objects.active = done[-1][1]
        summary = ", ".join(f"{p.name}: {int(r.num_parts)} parts" for _, p, _, r in done)
        self.report({"WARNING"} if failed else {"INFO"}, summary)
        return {"FINISHED"}


classes = (SKELFORM_OT_decompose_parts,)
