"""The armature of a built sketch and the objects it is derived from (dissertation §5.4).

Layout of a built sketch ``S`` (a Grease Pencil object):
- a collection ``S.sketch`` (custom property ``skelform_sketch`` = S's sketch key: a random id
  stored on S as ``skelform_sketch_id``, so renaming S keeps the link) holding everything
  below; Build Elements on S again empties and refills it, so results never pile up;
- the armature object ``S.rig`` (``skelform_sketch``, the plane frame ``skelform_frame``
  (origin, u, v, normal: 12 floats) and the sketch centre ``skelform_centre`` for mirroring);
- one mesh object per element, object-parented to the rig with an Armature modifier, with
  ``skelform_element`` (the kind), ``skelform_part`` (a stable id, the bone-name prefix),
  ``skelform_parent`` (the parent's id or ""), ``skelform_skeleton`` (the bone joints, flat
  world xyz), and one vertex group per bone holding the engine's weights.

The armature is derived from the parts: ``sync_rig`` makes bones ``<part>.<segment>`` from the
joints (a chain per part, connected), parents each part's first bone to the parent part's bone
nearest the child's root (not connected: the offset is kept and the child turns about its own
root), deletes bones of parts that are gone, and leaves the pose of untouched bones alone. The
tree logic lives in ``skelform.core.sketch_tree``, the bone maths in ``core.sketch_bones``.
"""

import bpy
import numpy as np

from ...core import sketch_bones, sketch_tree
from ...core.errors import UserError
from .. import materials, mesh_io

RIG_SUFFIX = ".rig"
COLLECTION_SUFFIX = ".sketch"


class SketchError(UserError, RuntimeError):
    """Something the user can fix (no strokes, no engine...); the message says what."""


# --- which objects ---------------------------------------------------------------------------


def part_objects(rig):
    """Mesh objects of a rig's parts, in the engine's element order (duplicates after)."""
    return sorted((c for c in rig.children if c.type == "MESH" and "skelform_part" in c),
                  key=lambda o: (o.get("skelform_order", 0), o["skelform_part"]))


def rig_of(ob):
    """The sketch armature a part (or the rig itself) belongs to, else None."""
    if ob is None:
        return None
    if ob.type == "ARMATURE" and "skelform_sketch" in ob:
        return ob
    if "skelform_part" in ob and ob.parent is not None and ob.parent.type == "ARMATURE":
        return ob.parent
    return None


def joints_of(part):
    return np.array(list(part["skelform_skeleton"]), dtype=np.float64).reshape(-1, 3)  # a copy, not a view


def set_joints(part, joints):
    part["skelform_skeleton"] = [float(x) for x in np.asarray(joints).ravel()]


def bone_names(part, count=None):
    n = len(joints_of(part)) - 1 if count is None else count
    return [f"{part['skelform_part']}.{j}" for j in range(n)]


def frame_of(rig):
    """(origin, u, v, normal) of the sketch's drawing plane, as stored on the rig."""
    f = np.array(list(rig["skelform_frame"]), dtype=np.float64)
    return f[0:3], f[3:6], f[6:9], f[9:12]


def tree_of(rig):
    parts = part_objects(rig)
    ids = {p["skelform_part"] for p in parts}
    return {p["skelform_part"]: (p.get("skelform_parent") or None) if p.get("skelform_parent") in ids else None
            for p in parts}


def write_tree(rig, tree):
    for p in part_objects(rig):
        p["skelform_parent"] = tree.get(p["skelform_part"]) or ""


def next_part_id(rig, name="part"):
    """`name`, or name.001, name.002 ... : unique among the rig's part ids."""
    used = {p["skelform_part"] for p in part_objects(rig)}
    return sketch_tree.unique_names([name], taken=used)[0]


# --- part meshes and their vertex groups -----------------------------------------------------


def make_part(rig, collection, name, part_id, kind, vertices, faces, joints, weights, rgb):
    """One element mesh object, skinned to `rig` through vertex groups named after its bones."""
    offsets = np.arange(0, 3 * len(faces) + 1, 3)
    me = mesh_io.new_mesh(name, vertices, offsets, np.asarray(faces, dtype=np.int32).ravel())
    mesh_io.shade_smooth(me, angle_deg=60.0 if kind in ("prism", "complex_prism") else 180.0)
    ob = bpy.data.objects.new(name, me)
    collection.objects.link(ob)
    ob["skelform_element"] = kind
    ob["skelform_part"] = part_id
    ob["skelform_parent"] = ""
    set_joints(ob, joints)
    ob.parent = rig
    ob.matrix_parent_inverse = rig.matrix_world.inverted()
    set_weights(ob, weights)
    mod = ob.modifiers.new("Skelform Rig", "ARMATURE")
    mod.object = rig
    mod.use_vertex_groups = True
    materials.own_material(ob, rgb)
    return ob


def set_weights(ob, weights):
    """Replaces the part's vertex groups by one per bone (column) of `weights` (V, S)."""
    for vg in list(ob.vertex_groups):
        ob.vertex_groups.remove(vg)
    weights = np.asarray(weights, dtype=np.float64)
    idx = np.arange(weights.shape[0])
    for j, name in enumerate(bone_names(ob, weights.shape[1])):
        vg = ob.vertex_groups.new(name=name)
        col = weights[:, j]
        for value in np.unique(np.round(col[col > 1e-6], 4)):
            vg.add(idx[np.isclose(np.round(col, 4), value)].tolist(), float(value), "REPLACE")


def rename_groups(ob, mapping):
    """Renames vertex groups old -> new in two steps (so swapping names is safe)."""
    groups = {vg.name: vg for vg in ob.vertex_groups}
    for old in mapping:
        if old in groups:
            groups[old].name = "~tmp~" + old
    for old, new in mapping.items():
        vg = ob.vertex_groups.get("~tmp~" + old)
        if vg is not None:
            vg.name = new


# --- the armature ----------------------------------------------------------------------------


class EditMode:
    """Armature edit mode on `rig` for the duration, restoring the previous active object/mode."""

    def __init__(self, context, rig):
        self.context, self.rig = context, rig

    def __enter__(self):
        vl = self.context.view_layer
        self.prev_active = vl.objects.active
        self.prev_hide = self.rig.hide_get()
        self.rig.hide_set(False)
        if self.context.object is not None and self.context.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        vl.objects.active = self.rig
        bpy.ops.object.mode_set(mode="EDIT")
        return self.rig.data.edit_bones

    def __exit__(self, *exc):
        bpy.ops.object.mode_set(mode="OBJECT")
        self.rig.hide_set(self.prev_hide)
        if self.prev_active is not None and self.prev_active.name in self.context.view_layer.objects:
            self.context.view_layer.objects.active = self.prev_active
        return False


def sync_rig(context, rig, reset=()):
    """Makes the armature match the parts and their tree (module docstring). Bones of parts in
    `reset` (part ids) lose their pose (their rest changed, e.g. after a root switch)."""
    parts = part_objects(rig)
    tree = tree_of(rig)
    by_id = {p["skelform_part"]: p for p in parts}
    order = sketch_tree.topological_order(tree)
    frame = rig.get("skelform_frame")
    normal = np.asarray(frame[9:12], dtype=np.float64) if frame is not None else np.array([0, -1.0, 0])
    wanted = {}
    with EditMode(context, rig) as ebones:
        for pid in order:
            part = by_id[pid]
            joints = joints_of(part)
            for j, name in enumerate(bone_names(part)):
                wanted[name] = (part, j)
                eb = ebones.get(name) or ebones.new(name)
                eb.use_connect = False
                eb.parent = None
                eb.head = joints[j].tolist()
                eb.tail = joints[j + 1].tolist()
                eb.align_roll(normal.tolist())
        for eb in list(ebones):
            if eb.name not in wanted:
                ebones.remove(eb)
        for name, (part, j) in wanted.items():
            eb = ebones[name]
            if j > 0:
                eb.parent = ebones[bone_names(part)[j - 1]]
                eb.use_connect = True
            else:
                parent_id = tree.get(part["skelform_part"])
                if parent_id is not None:
                    parent = by_id[parent_id]
                    k = sketch_bones.nearest_segment(joints_of(parent), joints_of(part)[0])
                    eb.parent = ebones[bone_names(parent)[max(k, 0)]]
                    eb.use_connect = False
    for pid in reset:
        if pid in by_id:
            for name in bone_names(by_id[pid]):
                pb = rig.pose.bones.get(name)
                if pb is not None:
                    pb.matrix_basis.identity()
    return rig


def saved_pose(rig):
    """{bone name: (rotation mode, 4x4 list)} of the rig's posed bones (kept over a rebuild)."""
    if rig.pose is None:
        return {}
    return {pb.name: (pb.rotation_mode, [list(r) for r in pb.matrix_basis]) for pb in rig.pose.bones
            if not np.allclose(np.array([list(r) for r in pb.matrix_basis]), np.eye(4))}


def restore_pose(rig, pose):
    """Puts the saved pose back on the bones that exist again; returns how many."""
    from mathutils import Matrix  # noqa: PLC0415

    kept = 0
    for pb in rig.pose.bones:
        if pb.name in pose:
            pb.rotation_mode = pose[pb.name][0]
            pb.matrix_basis = Matrix(pose[pb.name][1])
            kept += 1
    return kept
