"""Collision hulls of a thumbnail proxy in Blender: one convex mesh object per d-cylinder,
named UCX_<source>_<nn> and parented to the source, and their export with the source to FBX
(docs/blender.md, "Collision hulls"). bpy code only; the hulls come from skelform.core.hulls.

The hulls are built from the proxy's cached shape descriptor re-fitted at the proxy's own
budget and weights (the fit is deterministic, so these are the proxy's d-cylinders exactly),
with `segments` vertices per ring: fewer than the proxy's display rings keeps every hull well
under the vertex limits of game engines.
"""

import os

import bpy
import numpy as np
from bpy.props import BoolProperty, IntProperty, StringProperty

from .. import thumbnail
from ..core import hulls
from ..core.errors import BatchError
from . import compat, mesh_io, proxy_link
from .common import remove_object, result_source

SHAPE_PROPERTY = "skelform_shape"
DEFAULT_SEGMENTS = 12


# Export Collision Hulls' settings: the operator's and the panel's it takes its defaults from.

def segments_property(description):
    return IntProperty(name="Ring Vertices", description=description, default=DEFAULT_SEGMENTS, min=4, max=64)


def export_fbx_property():
    return BoolProperty(name="Write FBX", description="Also write the source and its hulls to an .fbx file",
                        default=False)


def fbx_path_property(default):
    return StringProperty(name="FBX File", description="Where the .fbx goes ('//' = next to the .blend file)",
                          subtype="FILE_PATH", default=default)


def proxy_thumbnail_mesh(ob, segments):
    """thumbnail_mesh dict of the proxy's d-cylinders (triangles only), from its cached
    descriptor at its budget and weights."""
    text = ob.get(SHAPE_PROPERTY)
    if not isinstance(text, str):
        raise BatchError(f"{ob.name} has no cached shape descriptor ({SHAPE_PROPERTY}); generate the proxy again")
    budget = ob.get("skelform_budget")
    if budget is None:
        raise BatchError(f"{ob.name} has no budget (skelform_budget); re-fit it once")
    weights = ob.get("skelform_weights")
    weights = thumbnail.parse_weights(tuple(float(w) for w in weights)) if weights is not None else None
    fr = thumbnail.fit_result(thumbnail.shape_from_json(text), int(budget), weights)
    return thumbnail.thumbnail_mesh(fr.thumbnail, n_seg=int(segments), quads=False)


def _is_hull_of(ob, source_name):
    return ob.get("skelform_result") == proxy_link.RESULT_COLLISION and ob.get("skelform_source") == source_name


def remove_hulls(source_name):
    """Delete the collision hulls made earlier for `source_name` (and their unused meshes)."""
    for ob in [o for o in bpy.data.objects if _is_hull_of(o, source_name)]:
        remove_object(ob)


def build_hulls(context, proxy_ob, segments=DEFAULT_SEGMENTS):
    """Replace the source's collision hulls with one UCX_<source>_<nn> object per d-cylinder of
    `proxy_ob`. The hull meshes are in the source's local coordinates and parented to it
    (identity parent inverse), so they sit on the proxy and move with the source. Returns
    (source, hull objects in d-cylinder order)."""
    source = result_source(proxy_ob)
    if source is None:
        raise BatchError(f"{proxy_ob.name}: its source object {proxy_ob.get('skelform_source')!r} no longer "
                         "exists; generate the proxy from a mesh again")
    mesh = proxy_thumbnail_mesh(proxy_ob, segments)
    found = hulls.dcylinder_hulls(mesh)
    if len(found) > 99:
        raise BatchError(f"{proxy_ob.name} has {len(found)} d-cylinders; UCX names have two digits (at most 99)")
    names = [hulls.collision_name(source.name, k + 1) for k in range(len(found))]
    for name in names:
        if len(name.encode("utf-8")) > 63:
            raise BatchError(f"{name!r} is longer than Blender's 63-byte names; rename {source.name!r} shorter")
        other = bpy.data.objects.get(name)
        if other is not None and not _is_hull_of(other, source.name):
            raise BatchError(f"an object named {name!r} already exists and is not a Skelform hull of "
                             f"{source.name}; rename or delete it")
    remove_hulls(source.name)
    if isinstance(proxy_ob.get("skelform_source"), str):
        remove_hulls(proxy_ob["skelform_source"])  # made before the source was renamed
    # Proxy mesh coordinates -> the source's local coordinates.
    to_local = np.array(source.matrix_world.inverted() @ proxy_ob.matrix_world, dtype=np.float64)
    coll = proxy_link.proxies_collection(context.scene)
    made = []
    for name, h in zip(names, found):
        v = h["vertices"] @ to_local[:3, :3].T + to_local[:3, 3]
        tris = h["triangles"]
        offsets = np.arange(0, 3 * len(tris) + 1, 3, dtype=np.int32)
        me = mesh_io.new_mesh(name, v, offsets, tris.ravel())
        ob = bpy.data.objects.new(name, me)
        ob["skelform_result"] = proxy_link.RESULT_COLLISION
        ob["skelform_source"] = source.name
        ob["skelform_proxy"] = proxy_ob.name
        ob["skelform_dcylinder"] = int(h["dcylinder"])
        ob["skelform_part"] = int(h["part"])
        ob.display_type = "WIRE"  # seen through: the proxy and the source stay visible
        coll.objects.link(ob)
        ob.parent = source  # identity parent inverse: the mesh is already in source space
        made.append(ob)
    return source, made


def fbx_path(path):
    """Absolute path ('//' = next to the .blend) with the .fbx extension."""
    if not path:
        raise BatchError("no FBX file path given")
    path = bpy.path.abspath(path)
    if not path.lower().endswith(".fbx"):
        path += ".fbx"
    return os.path.abspath(path)


def export_fbx(context, path, objects):
    """Write `objects` (the source and its hulls) to an FBX file, atomically, with Blender's
    exporter (use_selection). The selection and active object are restored afterwards."""
    view_layer = context.view_layer
    path = fbx_path(path)
    folder = os.path.dirname(path)
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, "." + os.path.basename(path)[:-4] + ".partial.fbx")
    selected = [o for o in compat.view_layer_objects(view_layer) if o.select_get()]
    active = view_layer.objects.active
    hidden = [o for o in objects if o.hide_get(view_layer=view_layer)]
    try:
        for o in selected:
            o.select_set(False)
        for o in hidden:  # hidden objects cannot be selected, and use_selection skips them
            o.hide_set(False, view_layer=view_layer)
        for o in objects:
            o.select_set(True)
        view_layer.objects.active = objects[0]
        status = bpy.ops.export_scene.fbx(filepath=tmp, use_selection=True, object_types={"MESH"},
                                          use_mesh_modifiers=True, bake_anim=False)
        if "FINISHED" not in status or not os.path.exists(tmp):
            raise BatchError(f"Blender's FBX exporter did not write {path}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        for o in objects:
            o.select_set(False)
        for o in hidden:
            o.hide_set(True, view_layer=view_layer)
        for o in selected:
            try:
                o.select_set(True)
            except (ReferenceError, RuntimeError):
                pass
        view_layer.objects.active = active
    return path
