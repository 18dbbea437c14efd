"""Operators. Thin: properties -> plain arrays -> the bpy-free core -> objects; core errors
become report() messages and {'CANCELLED'} (STYLE.md, glTF-Blender-IO)."""

import json

import bpy
import numpy as np
from bpy.props import BoolProperty, IntProperty

from ... import native
from ...core.errors import BatchError
from ...core.mesh import MeshData, face_labels_of
from ...core.pipeline import RESOLUTION_MAX, RESOLUTION_MIN, decompose
from ...core.skeleton_document import skeleton_document
from .. import mesh_io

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


def prepare_source(context, source):
    """Main thread: the evaluated mesh of `source` (modifiers applied) copied into a new Mesh
    datablock (the future `<name>.parts` data) and its world-space arrays for the core."""
    depsgraph = context.evaluated_depsgraph_get()
    ob_eval = source.evaluated_get(depsgraph)
    copy = bpy.data.meshes.new_from_object(ob_eval, preserve_all_data_layers=True, depsgraph=depsgraph)
    if len(copy.polygons) == 0:
        bpy.data.meshes.remove(copy)
        raise BatchError("the mesh has no faces")
    verts, offsets, indices = mesh_io.mesh_arrays(copy, source.matrix_world)
    return copy, MeshData(vertices=verts, face_offsets=offsets, face_indices=indices)


def build_result_objects(source, copy, mesh, result, resolution, with_skeleton=True):
    """Main thread: colour `copy` by part and add `<name>.parts` and `<name>.skeleton` next to
    the source. The source object and its mesh are not modified."""
    labels = face_labels_of(result, mesh.num_faces)
    _remove_previous(source.name + PARTS_SUFFIX, source.name)
    copy.name = source.name + PARTS_SUFFIX
    mesh_io.color_faces_by_part(copy, labels)
    parts = bpy.data.objects.new(source.name + PARTS_SUFFIX, copy)
    parts.matrix_world = source.matrix_world.copy()
    parts["skelform_source"] = source.name
    parts["skelform_result"] = "parts"
    parts["skelform_num_parts"] = int(result.num_parts)
    parts["skelform_resolution"] = int(resolution)
    doc = skeleton_document(result, source.name, "", "", mesh, {"resolution": int(resolution)})
    parts["skelform_skeleton"] = json.dumps(doc, separators=(",", ":"))
    _link_like(parts, source)
    skeleton = None
    if with_skeleton and len(np.asarray(result.sv_positions)):
        from ..render import bounding_sphere
        _, radius = bounding_sphere(mesh.vertices)
        skel_me = mesh_io.skeleton_mesh(source.name + SKELETON_SUFFIX, result.sv_positions, result.edges,
                                        result.sv_kinds, tube_radius=radius * 0.006, marker_radius=radius * 0.016)
        skel_me.materials.append(mesh_io.skeleton_material())
        skeleton = bpy.data.objects.new(source.name + SKELETON_SUFFIX, skel_me)
        skeleton["skelform_source"] = source.name
        skeleton["skelform_result"] = "skeleton"
        _link_like(skeleton, source)
        # World-space positions; parented so it follows the parts object when that is moved.
        skeleton.parent = parts
        skeleton.matrix_parent_inverse = parts.matrix_world.inverted()
        skeleton.show_in_front = True
    return parts, skeleton


def decompose_object(context, source, resolution, with_skeleton=True):
    """Synchronous: prepare, decompose, build. Returns (parts, skeleton, result)."""
    copy, mesh = prepare_source(context, source)
    try:
        result = decompose(mesh, resolution)
        parts, skeleton = build_result_objects(source, copy, mesh, result, resolution, with_skeleton)
    except Exception:
        if copy.users == 0:
            bpy.data.meshes.remove(copy)
        raise
    return parts, skeleton, result


class SKELFORM_OT_decompose_parts(bpy.types.Operator):
    """Decompose the selected meshes into parts along their voxel skeleton; adds a coloured copy
    '<name>.parts' and a '<name>.skeleton' object, leaving the originals untouched"""

    bl_idname = "skelform.decompose_parts"
    bl_label = "Decompose into Parts"
    bl_options = {"REGISTER", "UNDO"}

    resolution: IntProperty(name="Resolution", description="Voxels along the longest side of each mesh",
                            default=80, min=RESOLUTION_MIN, max=RESOLUTION_MAX)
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
        """Synchronous path (background mode, scripts, redo panel)."""
        done, failed = [], []
        for source in selected_meshes(context):
            try:
                parts, skeleton, result = decompose_object(context, source, self.resolution, self.show_skeleton)
            except Exception as e:  # core errors carry actionable messages
                failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
                continue
            done.append((source, parts, skeleton, result))
        return self._finish(context, done, failed)

    def _finish(self, context, done, failed):
        if not done:
            return {"CANCELLED"}
        for source, parts, skeleton, _ in done:
            source.select_set(False)
            parts.select_set(True)
        context.view_layer.objects.active = done[-1][1]
        summary = ", ".join(f"{p.name}: {int(r.num_parts)} parts" for _, p, _, r in done)
        self.report({"WARNING"} if failed else {"INFO"}, summary)
        return {"FINISHED"}

    # Interactive path: the native work runs on a worker thread (GIL released), a timer polls
    # its progress into the status bar, Esc cancels (BLENDER_NOTES; FLIP Fluids' pattern).

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        from ... import jobs

        self._prepared, self._failed = [], []
        for source in selected_meshes(context):
            try:
                copy, mesh = prepare_source(context, source)
            except Exception as e:
                self._failed.append(source.name)
                self.report({"ERROR"}, f"{source.name}: {e}")
                continue
            self._prepared.append((source, source.name, copy, mesh))
        if not self._prepared:
            return {"CANCELLED"}
        meshes = [m for _, _, _, m in self._prepared]
        resolution = self.resolution

        def work(progress, cancel):
            results = []
            for i, mesh in enumerate(meshes):
                try:
                    results.append(decompose(mesh, resolution, jobs.sequence_progress(progress, i, len(meshes)),
                                                           cancel))
                except Exception as e:
                    if cancel.is_cancelled:
                        raise
                    results.append(e)  # this object failed; the others go on
            return results

        self._job = jobs.BackgroundJob(work).start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.progress_begin(0, 100)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self._job.cancel()
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        done, stage, fraction = self._job.poll()
        context.window_manager.progress_update(int(100 * fraction))
        if context.workspace is not None:
            context.workspace.status_text_set(f"Skelform: {stage or 'starting'} {fraction:.0%}  (Esc to cancel)")
        if not done:
            return {"RUNNING_MODAL"}
        self._end_modal(context)
        if self._job.error is not None:
            self._discard_copies()
            if self._job.cancelled:
                self.report({"WARNING"}, "Skelform: cancelled")
            else:
                self.report({"ERROR"}, f"Skelform: {self._job.error}")
            return {"CANCELLED"}
        finished = []
        for (source, name, copy, mesh), result in zip(self._prepared, self._job.result):
            try:
                source.name  # the user may have deleted it meanwhile (ReferenceError)
                if isinstance(result, Exception):
                    raise result
                parts, skeleton = build_result_objects(source, copy, mesh, result, self.resolution, self.show_skeleton)
                finished.append((source, parts, skeleton, result))
            except Exception as e:
                if copy.users == 0:
                    bpy.data.meshes.remove(copy)
                self._failed.append(name)
                self.report({"ERROR"}, f"{name}: {e}")
        return self._finish(context, finished, self._failed)

    def _end_modal(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def _discard_copies(self):
        for _, _, copy, _ in self._prepared:
            if copy.users == 0:
                bpy.data.meshes.remove(copy)


classes = (SKELFORM_OT_decompose_parts,)
