"""Decompose into Parts (skelform.decompose_parts). Thin: properties -> plain arrays -> the
bpy-free core -> objects; core errors become report() messages and {'CANCELLED'}."""

import json

import bpy
import numpy as np
from bpy.props import BoolProperty

from ...core import palette, progress_words, wording
from ...core.errors import BatchError
from ...core.mesh import MeshData, face_labels_of
from ...core.pipeline import decompose
from ...core.skeleton_document import skeleton_document
from .. import materials, mesh_io, properties, redo_memory
from ..common import (ModalJobMixin, link_like, no_source_message, poll_objects, remove_object, resolution_property,
                      source_meshes, warn_open_surface)

PARTS_SUFFIX = ".parts"
SKELETON_SUFFIX = ".skeleton"


def _remove_previous(name, source_name):
    ob = bpy.data.objects.get(name)
    if ob is not None and ob.get("skelform_source") == source_name:
        for child in list(ob.children):
            if child.get("skelform_source") == source_name:
                remove_object(child)
        remove_object(ob)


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
    mesh_io.color_faces_by_part(copy, labels, palette.decomposition_colors(result))
    parts = bpy.data.objects.new(source.name + PARTS_SUFFIX, copy)
    parts.matrix_world = source.matrix_world.copy()
    parts["skelform_source"] = source.name
    parts["skelform_result"] = "parts"
    parts["skelform_num_parts"] = int(result.num_parts)
    parts["skelform_resolution"] = int(resolution)
    doc = skeleton_document(result, source.name, "", "", mesh, {"resolution": int(resolution)})
    parts["skelform_skeleton"] = json.dumps(doc, separators=(",", ":"))
    link_like(parts, source)
    skeleton = None
    if with_skeleton and len(np.asarray(result.sv_positions)):
        from ..render import bounding_sphere
        _, radius = bounding_sphere(mesh.vertices)
        skel_me = mesh_io.skeleton_mesh(source.name + SKELETON_SUFFIX, result.sv_positions, result.edges,
                                        result.sv_kinds, tube_radius=radius * 0.006, marker_radius=radius * 0.016)
        skel_me.materials.append(materials.skeleton_material())
        skeleton = bpy.data.objects.new(source.name + SKELETON_SUFFIX, skel_me)
        skeleton["skelform_source"] = source.name
        skeleton["skelform_result"] = "skeleton"
        link_like(skeleton, source)
        # World-space positions; parented so it follows the parts object when that is moved.
        skeleton.parent = parts
        skeleton.matrix_parent_inverse = parts.matrix_world.inverted()
        skeleton.show_in_front = True
    return parts, skeleton


def decompose_object(context, source, resolution, with_skeleton=True, warn=None):
    """Synchronous: prepare, decompose, build. Returns (parts, skeleton, result). `warn`: an
    operator to report an open surface to."""
    copy, mesh = prepare_source(context, source)
    if warn is not None:
        warn_open_surface(warn, source.name, mesh)
    try:
        result = decompose(mesh, resolution)
        parts, skeleton = build_result_objects(source, copy, mesh, result, resolution, with_skeleton)
    except Exception:
        if copy.users == 0:
            bpy.data.meshes.remove(copy)
        raise
    return parts, skeleton, result


class SKELFORM_OT_decompose_parts(ModalJobMixin, bpy.types.Operator):
    """Decompose the selected meshes into parts along their voxel skeleton; adds a colored copy
    '<name>.parts' and a '<name>.skeleton' object and hides the original (never modified)"""

    bl_idname = "skelform.decompose_parts"
    bl_label = "Decompose into Parts"
    # REGISTER + UNDO: the redo panel and F9 re-run execute() with new values; the undo step
    # taken first removes the previous result, so a redo replaces it (docs/blender.md).
    bl_options = {"REGISTER", "UNDO"}
    job_stages = progress_words.DECOMPOSE_STAGES

    resolution: resolution_property()
    show_skeleton: BoolProperty(name="Skeleton Object", description="Also add the refined curve skeleton",
                                default=True)

    @classmethod
    def poll(cls, context):
        return poll_objects(cls, context, source_meshes, no_source_message)

    def execute(self, context):
        """Synchronous path (background mode, scripts, redo panel / F9): the whole job, to the end."""
        # F9: the proxy panel's budget stays as it was
        redo_memory.keep_panel_settings(context, properties.set_panel_quietly)
        sources = source_meshes(context)
        if self.busy(sources):
            return {"CANCELLED"}
        done = self.prepare_items(sources, lambda source: (source, *decompose_object(
            context, source, self.resolution, self.show_skeleton, warn=self)))
        return self._finish(context, done, self._failed)

    def _finish(self, context, done, failed):
        summary = ", ".join(f"{p.name}: {wording.count(r.num_parts, 'part')}" for _, p, _, r in done)
        return self.show_results(context, done, failed, summary)

    # Interactive path: the native work runs on a worker thread, a timer polls its progress into
    # the status bar, Esc cancels (common.ModalJobMixin).

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)

        def prepare(source):
            copy, mesh = prepare_source(context, source)
            warn_open_surface(self, source.name, mesh)
            return (source, source.name, copy, mesh)

        sources = source_meshes(context)
        if self.busy(sources):
            return {"CANCELLED"}
        items = self.prepare_items(sources, prepare)
        if not items:
            return {"CANCELLED"}
        resolution = self.resolution
        return self.start_job(context, items, lambda item, progress, cancel: decompose(item[3], resolution, progress,
                                                                                       cancel))

    def job_items_done(self, context, items, results):
        def build(item, result):
            source, _, copy, mesh = item
            parts, skeleton = build_result_objects(source, copy, mesh, result, self.resolution, self.show_skeleton)
            return (source, parts, skeleton, result)

        finished = self.build_each(items, results, build, on_error=lambda item: _discard_copy(item[2]))
        return self._finish(context, finished, self._failed)

    def job_discard(self, items):
        for item in items:
            _discard_copy(item[2])


def _discard_copy(copy):
    if copy.users == 0:
        bpy.data.meshes.remove(copy)


classes = (SKELFORM_OT_decompose_parts,)
register, unregister = bpy.utils.register_classes_factory(classes)
