"""The part tools of §5.4 on built sketch parts: attach, detach, switch root, duplicate (left/
right and depth mirroring), delete and colour. Each computes the new tree with
``core.sketch_tree`` (which refuses cycles before anything changes), writes it to the parts and
re-derives the armature (rig.sync_rig)."""

import numpy as np

from ...core import palette, sketch_bones, sketch_tree
from .. import materials
from ..common import remove_object
from . import rig as sketch_rig
from .rig import SketchError, bone_names, joints_of, part_objects, rig_of, set_joints, sync_rig, tree_of, write_tree


def element_color(index):
    """sRGB colour of element `index` from the add-on's one part palette."""
    return tuple(c / 255.0 for c in palette.palette_bytes(index))


def attach(context, child, parent):
    rig = rig_of(child)
    if rig is None or rig_of(parent) is not rig:
        raise SketchError("both parts must belong to the same sketch rig")
    write_tree(rig, sketch_tree.attach(tree_of(rig), child["skelform_part"], parent["skelform_part"]))
    sync_rig(context, rig)


def detach(context, part):
    rig = rig_of(part)
    write_tree(rig, sketch_tree.detach(tree_of(rig), part["skelform_part"]))
    sync_rig(context, rig)


def delete(context, part):
    """Removes the part and its bones; its children are detached, not deleted."""
    rig = rig_of(part)
    tree = sketch_tree.delete(tree_of(rig), part["skelform_part"])
    remove_object(part, materials=True)
    write_tree(rig, tree)
    sync_rig(context, rig)


def switch_root(context, part):
    """Root to the other end of the skeleton; the shape stays (controllable parts only)."""
    if part.get("skelform_element") not in sketch_bones.CONTROLLABLE:
        raise SketchError(f"'{part.name}' is a {part.get('skelform_element')}: only tubes and ellipsoids "
                          "have a root to switch")
    joints = joints_of(part)
    n = len(joints) - 1
    names = bone_names(part)
    sketch_rig.rename_groups(part, {names[j]: names[n - 1 - j] for j in range(n)})
    set_joints(part, joints[::-1])
    sync_rig(context, rig_of(part), reset=(part["skelform_part"],))


def set_color(part, rgb):
    if len(part.data.materials):
        materials.set_color(part.data.materials[0], materials.srgb_to_linear(tuple(rgb)[:3]))
    else:
        materials.own_material(part, rgb)


# --- duplicate -------------------------------------------------------------------------------


def _vertices(ob):
    co = np.empty(len(ob.data.vertices) * 3)
    ob.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def _set_vertices(ob, co):
    ob.data.vertices.foreach_set("co", np.asarray(co).ravel())


def _triangles(ob):
    me = ob.data
    me.calc_loop_triangles()
    tri = np.empty(len(me.loop_triangles) * 3, dtype=np.int64)
    me.loop_triangles.foreach_get("vertices", tri)
    return tri.reshape(-1, 3)


def depth_plane(rig, part):
    """(centre depth, half-depth) of the part's parent where the part joins it (its root), in
    the sketch's plane coordinates; (0, 0) for a root part (the drawing plane)."""
    origin, u, v, n = sketch_rig.frame_of(rig)
    parent_id = tree_of(rig).get(part["skelform_part"])
    parent = next((p for p in part_objects(rig) if p["skelform_part"] == parent_id), None)
    if parent is None:
        return 0.0, 0.0
    d = _vertices(parent) - origin
    pv = np.stack([d @ u, d @ v, d @ n], axis=1)
    root = joints_of(part)[0] - origin
    span = sketch_tree.depth_span(pv, _triangles(parent), (root @ u, root @ v))
    if span is None:
        return 0.0, 0.0
    return 0.5 * (span[0] + span[1]), 0.5 * (span[1] - span[0])


def _shift(part, move):
    _set_vertices(part, _vertices(part) + move)
    part.data.update()
    set_joints(part, joints_of(part) + move)


def duplicate(context, part, mirror=False, depth=False):
    """A copy without parent or children; mirrored across the sketch's vertical axis
    (`mirror`) and/or in depth (`depth`: across the plane parallel to the drawing through the
    parent's middle depth at the joint; a part lying on that plane first moves to the near side
    by the parent's half-depth less its own, so original and copy end up on either side)."""
    rig = rig_of(part)
    base = part["skelform_part"]
    parts = base.rsplit(".", 1)
    stem = parts[0] if len(parts) == 2 and parts[1].isdigit() else base
    pid = sketch_rig.next_part_id(rig, sketch_tree.flipped_side(stem) if mirror else stem)
    me = part.data.copy()
    ob = part.copy()
    ob.data = me
    old_names = bone_names(part)
    ob["skelform_part"] = pid
    ob["skelform_parent"] = ""
    ob["skelform_order"] = 1 + max(p.get("skelform_order", 0) for p in part_objects(rig))
    for coll in part.users_collection:
        coll.objects.link(ob)
    ob.name = pid
    sketch_rig.rename_groups(ob, {o: f"{pid}.{j}" for j, o in enumerate(old_names)})
    flips = 0
    if mirror:
        centre, axis = np.array(list(rig["skelform_centre"])), sketch_rig.frame_of(rig)[1]
        _set_vertices(ob, sketch_bones.mirror_points(_vertices(ob), centre, axis))
        set_joints(ob, sketch_bones.mirror_points(joints_of(part), centre, axis))
        flips += 1
    if depth:
        origin, _u, _v, n = sketch_rig.frame_of(rig)
        zc, half = depth_plane(rig, part)
        z = (_vertices(part) - origin) @ n
        z_mid, half_own = 0.5 * (z.min() + z.max()), 0.5 * (z.max() - z.min())
        if abs(z_mid - zc) < 0.1 * max(half, half_own, 1e-12):
            offset = max(half - half_own, 0.5 * half) if half > 0 else half_own
            _shift(part, n * (zc + offset - z_mid))
            _shift(ob, n * (zc + offset - z_mid))
        plane_point = origin + n * zc
        _set_vertices(ob, sketch_bones.reflect_in_plane(_vertices(ob), plane_point, n))
        set_joints(ob, sketch_bones.reflect_in_plane(joints_of(ob), plane_point, n))
        flips += 1
    if flips % 2 == 1:
        me.flip_normals()
    me.update()
    materials.own_material(ob, element_color(len(part_objects(rig))))
    sync_rig(context, rig)
    return ob
