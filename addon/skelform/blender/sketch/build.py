"""Build Elements: a Grease Pencil sketch's strokes -> the engine (skelform.sketch, C++) ->
one mesh per element and one armature per sketch, replacing the sketch's previous result.

The strokes go to the engine in world space with the fitted drawing plane; the engine projects
them, checks them, builds the elements and proposes the part tree (§5.4: the smallest larger
element whose outline holds the root, docs/sketching.md). Python then places the parts in
depth and names them (core.sketch_tree) and makes the objects (rig.py).
"""

import time

import bpy
import numpy as np

from ...core import sketch_bones, sketch_infer, sketch_tree
from ..common import remove_object
from . import rig as sketch_rig
from . import strokes as sketch_strokes
from .parts import element_color
from .rig import COLLECTION_SUFFIX, RIG_SUFFIX, SketchError

INFER = "infer"

# Test hook: an object with ``build(strokes, frame=..., **options)`` that wraps
# ``skelform.sketch`` (the tests record what the engine returned through it).
ENGINE_OVERRIDE = None


def engine():
    if ENGINE_OVERRIDE is not None:
        return ENGINE_OVERRIDE
    from ... import sketch  # noqa: PLC0415 - the engine's Python API (native sketch family)

    return sketch


def sketch_key(gp_ob):
    """The id linking a sketch to its result (kept on the object; its name for objects that take
    no custom properties, e.g. the v3 test stand-in)."""
    try:
        key = gp_ob.get("skelform_sketch_id")
        if not key:
            import uuid  # noqa: PLC0415
            key = gp_ob["skelform_sketch_id"] = uuid.uuid4().hex[:12]
        return str(key)
    except (AttributeError, TypeError):
        return gp_ob.name


def result_collections(gp_ob):
    """The collections holding the result of Build Elements on `gp_ob` (normally one)."""
    key = sketch_key(gp_ob)
    return [c for c in bpy.data.collections if c.get("skelform_sketch") == key]


def _sketch_collection(gp_ob, scene):
    name = gp_ob.name + COLLECTION_SUFFIX
    coll = next(iter(result_collections(gp_ob)), None)
    if coll is not None and coll.name != name:
        coll.name = name
    if coll is None:
        coll = bpy.data.collections.new(name)
        coll["skelform_sketch"] = sketch_key(gp_ob)
        parent = gp_ob.users_collection[0] if gp_ob.users_collection else scene.collection
        parent.children.link(coll)
    return coll


def clear_previous(gp_ob):
    """Removes the previous result of Build Elements on this sketch (objects and their data)."""
    removed = 0
    for coll in result_collections(gp_ob):
        for ob in list(coll.objects):
            remove_object(ob, materials=True)
            removed += 1
    return removed


def _previous_pose(gp_ob):
    for coll in result_collections(gp_ob):
        for ob in coll.objects:
            if ob.type == "ARMATURE":
                return sketch_rig.saved_pose(ob)
    return {}


class _KeepAll(sketch_strokes.Classifier):
    """The user's layer/material choice, with strokes it does not name kept as "infer"."""

    def kind_of(self, layer, material):
        return super().kind_of(layer, material) or INFER


def _plane_info(el, frame):
    """Plane-coordinate data of an element for naming and depth: vertices (x, y, z), outline,
    root, centre, box."""
    verts = el["vertices"]
    d = verts - frame.origin
    pv = np.stack([d @ frame.u, d @ frame.v, d @ frame.normal], axis=1) if len(verts) else np.zeros((0, 3))
    curves = el["curves"]
    outline = np.asarray(curves[0], dtype=np.float64).reshape(-1, 2) if curves else pv[:, :2]
    root = frame.to_plane(el["root"].reshape(1, 3))[0]
    lo, hi = (outline.min(0), outline.max(0)) if len(outline) else (np.zeros(2), np.zeros(2))
    return dict(kind=el["kind"], vertices=pv, faces=el["faces"], outline=outline, root=root,
                centre=(lo + hi) / 2, box=(tuple(lo), tuple(hi)))


def _classified(gp_ob, classifier, depsgraph, frame_of):
    """(strokes, frame, inferred): the sketch's strokes with every kind decided (strokes on no
    chosen layer/material get theirs inferred from the drawing, core.sketch_infer)."""
    base = classifier or sketch_strokes.Classifier()
    strokes, _ = sketch_strokes.read_strokes(gp_ob, _KeepAll(base.by, dict(base.names)), depsgraph)
    if not strokes:
        raise SketchError(f"'{gp_ob.name}' has no strokes yet: draw in Draw mode (Ctrl+Tab), then Build Elements")
    frame = frame_of(np.vstack([s.points for s in strokes]))
    inferred = []
    if any(s.kind == INFER for s in strokes):
        plane = [frame.to_plane(s.points) for s in strokes]
        kinds, notes = sketch_infer.infer_kinds(plane, [None if s.kind == INFER else s.kind for s in strokes])
        for i, s in enumerate(strokes):
            if s.kind == INFER:
                s.kind = kinds[i]
                inferred.append((i, kinds[i], notes[i]))
    return strokes, frame, inferred


def _new_rig(gp_ob, coll, frame, all_pts):
    arm = bpy.data.armatures.get(gp_ob.name + RIG_SUFFIX)
    if arm is not None and arm.users == 0:
        bpy.data.armatures.remove(arm)
    arm = bpy.data.armatures.new(gp_ob.name + RIG_SUFFIX)
    arm.display_type = "STICK"
    rig = bpy.data.objects.new(gp_ob.name + RIG_SUFFIX, arm)
    coll.objects.link(rig)
    # Not in front: a click on a part selects the part, not the rig (the bones still show
    # through in Pose mode, and the rig's "In Front" can be turned on by hand).
    rig.show_in_front = False
    rig["skelform_sketch"] = sketch_key(gp_ob)
    rig["skelform_frame"] = [float(c) for a in (frame.origin, frame.u, frame.v, frame.normal) for c in a]
    rig["skelform_centre"] = ((all_pts.min(0) + all_pts.max(0)) / 2).tolist()
    size = float(np.linalg.norm(np.ptp(all_pts, axis=0))) or 1.0
    rig["skelform_min_bone"] = 1e-4 * size
    return rig


def build_elements(context, gp_ob, classifier=None, options=None, auto_tree=True, viewer=None, depth_rule="FRONT"):
    """Reads `gp_ob`'s strokes, runs the engine, replaces the sketch's previous result.

    Strokes on no chosen layer/material get their kind inferred (skelform.core.sketch_infer).
    Parts are placed in depth by `depth_rule` (sketch_tree.depth_shifts) and named by what
    they are (sketch_tree.part_names). The pose of bones that exist again is kept.

    Returns a dict: rig, parts (objects in element order), diagnostics [(stroke, message)],
    inferred [(stroke, kind, note)], pose_kept, pose_lost (bone counts), seconds (engine +
    objects), frame, sources [(layer, index in the layer)] per engine stroke."""
    t0 = time.perf_counter()
    facing = viewer if viewer is not None else sketch_strokes.FRONT_VIEWER
    strokes, frame, inferred = _classified(gp_ob, classifier, context.evaluated_depsgraph_get(),
                                           lambda pts: sketch_strokes.fit_plane(pts, facing))
    opts = {k: v for k, v in dict(options or {}).items() if v is not None}
    opts.setdefault("part_tree", bool(auto_tree))
    result = engine().build([(s.kind, s.points) for s in strokes], frame=frame, **opts)
    diagnostics = [(int(d.stroke), str(d.message)) for d in result.diagnostics]
    elements = [sketch_bones.element_arrays(e) for e in result.elements]

    pose = _previous_pose(gp_ob)
    clear_previous(gp_ob)
    coll = _sketch_collection(gp_ob, context.scene)
    all_pts = np.vstack([s.points for s in strokes])
    rig = _new_rig(gp_ob, coll, frame, all_pts)
    min_bone = rig["skelform_min_bone"]

    for i, el in enumerate(elements):
        if el["kind"] not in sketch_bones.KINDS or len(el["faces"]) == 0:
            diagnostics.append((el["strokes"][0] if el["strokes"] else -1, f"element {i} ({el['kind']}) has no mesh"))
    kept_at = [i for i, el in enumerate(elements) if el["kind"] in sketch_bones.KINDS and len(el["faces"])]
    usable = [elements[i] for i in kept_at]
    # The engine's tree over the usable elements, then depth and names, which depend on it.
    new_of_old = {old: k for k, old in enumerate(kept_at)}
    tree = {k: None for k in range(len(usable))}
    for k, el in enumerate(usable):
        p = new_of_old.get(el["parent"])
        if auto_tree and p is not None and not sketch_tree.would_cycle(tree, k, p):
            tree[k] = p
    parents = [tree[k] if tree[k] is not None else -1 for k in range(len(usable))]
    infos = [_plane_info(el, frame) for el in usable]
    shifts = sketch_tree.depth_shifts(infos, parents, depth_rule)
    for el, dz in zip(usable, shifts):
        if dz:
            move = np.asarray(frame.normal) * dz
            el["vertices"] = el["vertices"] + move
            el["skeleton"] = el["skeleton"] + move if len(el["skeleton"]) else el["skeleton"]
            el["root"] = el["root"] + move
            el["frames"] = [(np.asarray(o) + move, a, sd, ln) for (o, a, sd, ln) in el["frames"]]
    names = sketch_tree.part_names(infos, parents)

    parts = []
    for k, el in enumerate(usable):
        joints, weights = sketch_bones.bone_joints(el, min_bone)
        ob = sketch_rig.make_part(rig, coll, names[k], names[k], el["kind"], el["vertices"], el["faces"], joints,
                                  weights, element_color(kept_at[k]))
        ob["skelform_strokes"] = el["strokes"]
        ob["skelform_depth"] = float(shifts[k])
        ob["skelform_order"] = k
        parts.append(ob)
    sketch_rig.write_tree(rig, {names[k]: (names[parents[k]] if parents[k] >= 0 else None)
                                for k in range(len(usable))})
    sketch_rig.sync_rig(context, rig)
    kept = sketch_rig.restore_pose(rig, pose)
    return dict(rig=rig, parts=parts, diagnostics=diagnostics, inferred=inferred, pose_kept=kept,
                pose_lost=len(pose) - kept, seconds=time.perf_counter() - t0, frame=frame,
                sources=sketch_strokes.stroke_sources(gp_ob))
