"""Part tree of a sketch (dissertation §5.4) and the geometry the rig needs from it. bpy-free.

A tree is a plain dict ``{part: parent or None}`` over hashable part keys. Every function here
returns a new dict (or new arrays) and never mutates its input, so an operator can compute the
result, check it, and only then write it back to Blender.

Choices where §5.4 is silent (written once here):
- A child has exactly one parent; attaching an already attached part replaces its parent.
- Cycles are refused (``CycleError``): a part cannot become a child of itself or of one of its
  own descendants.
- Deleting a part detaches its children (they become roots); it never deletes them.
- The joint is a ball joint at the child's root: the child's first bone starts at its root and
  is parented (not connected) to the parent's bone nearest that root, so the offset is kept.
- The automatic tree attaches a part to the smallest part *larger than itself* (by volume) whose
  closed surface contains the part's root. "Larger than itself" makes the result acyclic by
  construction: two parts whose roots lie in each other (a torso root inside a leg, a leg root
  inside the torso) can only go one way, the smaller into the larger.
- Root switch reverses the skeleton: the root moves to the last skeleton point (the other end);
  the segments, their bones and their weights are renumbered, the vertices do not move.
"""

import numpy as np


class CycleError(ValueError):
    """Attaching would make a part its own ancestor."""


# --- tree ------------------------------------------------------------------------------------


def ancestors(tree, part):
    """Parents of `part` from the nearest up to its root (raises CycleError on a corrupt tree)."""
    out, seen = [], {part}
    node = tree.get(part)
    while node is not None:
        if node in seen:
            raise CycleError(f"the part tree has a cycle through {node!r}")
        seen.add(node)
        out.append(node)
        node = tree.get(node)
    return out


def children(tree, part):
    """Direct children of `part`, in the tree's key order."""
    return [p for p, parent in tree.items() if parent == part]


def descendants(tree, part):
    """Every part below `part` (children, grandchildren...), breadth first."""
    out, frontier = [], [part]
    while frontier:
        nxt = []
        for node in frontier:
            for c in children(tree, node):
                if c not in out and c != part:
                    out.append(c)
                    nxt.append(c)
        frontier = nxt
    return out


def roots(tree):
    """Parts without a parent."""
    return [p for p, parent in tree.items() if parent is None]


def would_cycle(tree, child, parent):
    """True when making `child` a child of `parent` would close a cycle."""
    return child == parent or child in ancestors(tree, parent)


def attach(tree, child, parent):
    """`child` becomes a child of `parent` (replacing any previous parent); CycleError if it
    would be its own ancestor; KeyError for an unknown part."""
    if child not in tree or parent not in tree:
        raise KeyError(child if child not in tree else parent)
    if would_cycle(tree, child, parent):
        raise CycleError(f"{child!r} cannot be attached to {parent!r}: {parent!r} is "
                         f"{'the same part' if child == parent else 'one of its descendants'}")
    return {**tree, child: parent}


def detach(tree, part):
    """`part` loses its parent (its own children stay attached to it)."""
    if part not in tree:
        raise KeyError(part)
    return {**tree, part: None}


def delete(tree, part):
    """Removes `part`; its children are detached (become roots), not deleted."""
    if part not in tree:
        raise KeyError(part)
    return {p: (None if parent == part else parent) for p, parent in tree.items() if p != part}


def add(tree, part, parent=None):
    """A new part (e.g. a duplicate, which has no parent and no children unless given)."""
    if part in tree:
        raise KeyError(f"{part!r} already exists")
    out = {**tree, part: None}
    return attach(out, part, parent) if parent is not None else out


def topological_order(tree):
    """Parts with every parent before its children (stable: roots in key order, depth first)."""
    order = []

    def visit(node):
        order.append(node)
        for c in children(tree, node):
            visit(c)

    for r in roots(tree):
        visit(r)
    if len(order) != len(tree):
        raise CycleError("the part tree has a cycle")
    return order


# --- skeletons and bones ---------------------------------------------------------------------


def clean_segments(skeleton, weights, min_length):
    """Drops skeleton segments shorter than `min_length` (Blender silently drops zero-length
    bones), moving their weight to the next kept segment (the previous one for the last).

    skeleton: (K, 3) joints K_0..K_m; weights: (V, K-1). Returns (skeleton (K', 3), weights
    (V, K'-1)); rows still sum to what they summed to. With every segment too short, one segment
    from the first to the last point is kept if that is long enough, else none.
    """
    skeleton = np.asarray(skeleton, dtype=np.float64).reshape(-1, 3)
    weights = np.asarray(weights, dtype=np.float64)
    nseg = max(0, len(skeleton) - 1)
    if weights.ndim != 2 or weights.shape[1] != nseg:
        raise ValueError(f"weights must be (V, {nseg}) for {len(skeleton)} skeleton points, got {weights.shape}")
    if nseg == 0:
        return skeleton, weights
    lengths = np.linalg.norm(np.diff(skeleton, axis=0), axis=1)
    keep = lengths >= min_length
    if not keep.any():
        return skeleton, weights  # caller decides (no usable bone)
    # target[s] = kept segment receiving segment s's weight
    kept = np.flatnonzero(keep)
    target = np.empty(nseg, dtype=np.int64)
    for s in range(nseg):
        later = kept[kept >= s]
        target[s] = later[0] if len(later) else kept[-1]
    out_w = np.zeros((weights.shape[0], len(kept)))
    col_of = {k: i for i, k in enumerate(kept)}
    for s in range(nseg):
        out_w[:, col_of[target[s]]] += weights[:, s]
    # joints: K_0, the end of every kept segment but the last, K_m (dropped spans are shorter
    # than min_length, so bridging over them moves no joint by more than that)
    joints = np.array([skeleton[0]] + [skeleton[k + 1] for k in kept[:-1]] + [skeleton[-1]])
    return joints, out_w


def reverse_skeleton(skeleton, weights):
    """Root switch: joints in reverse order and the weight columns with them (shape unchanged)."""
    skeleton = np.asarray(skeleton, dtype=np.float64).reshape(-1, 3)
    weights = np.asarray(weights, dtype=np.float64)
    return skeleton[::-1].copy(), weights[:, ::-1].copy()


def nearest_segment(skeleton, point):
    """Index of the segment of `skeleton` (K, 3) nearest to `point` (3,) (the parent bone a child
    attaches to). A one-point skeleton has no segment: returns -1."""
    skel = np.asarray(skeleton, dtype=np.float64).reshape(-1, 3)
    p = np.asarray(point, dtype=np.float64)
    if len(skel) < 2:
        return -1
    a, b = skel[:-1], skel[1:]
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    closest = a + t[:, None] * d
    return int(np.argmin(np.linalg.norm(closest - p, axis=1)))


def mirror_points(points, centre, axis):
    """Reflects points across the plane through `centre` with unit normal `axis` (for a sketch,
    axis = the plane's horizontal direction u: the mirror is its vertical axis)."""
    pts = np.asarray(points, dtype=np.float64)
    n = np.asarray(axis, dtype=np.float64)
    n = n / np.linalg.norm(n)
    return pts - 2.0 * ((pts - np.asarray(centre, dtype=np.float64)) @ n)[..., None] * n


# --- automatic tree --------------------------------------------------------------------------


def mesh_volume(vertices, faces):
    """Signed volume of a closed, outward triangle mesh."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if len(f) == 0:
        return 0.0
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def winding_number(vertices, faces, point):
    """Generalised winding number of a closed triangle mesh at `point` (≈1 inside, ≈0 outside)."""
    v = np.asarray(vertices, dtype=np.float64) - np.asarray(point, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la
           + np.einsum("ij,ij->i", c, a) * lb)
    return float(np.arctan2(det, den).sum() / (2.0 * np.pi))


def automatic_tree(parts):
    """parts: list of (key, vertices (V,3), faces (F,3), root (3,)). Returns {key: parent or None}:
    each part attached to the smallest larger part whose surface contains its root (module
    docstring)."""
    vols = {k: abs(mesh_volume(v, f)) for k, v, f, _ in parts}
    tree = {k: None for k, _, _, _ in parts}
    for key, _, _, root in parts:
        best = None
        for other, v, f, _ in parts:
            if other == key or vols[other] <= vols[key] or len(f) == 0:
                continue
            if abs(winding_number(v, f, root)) > 0.5 and (best is None or vols[other] < vols[best]):
                best = other
        tree[key] = best
    return tree
