"""Sentences the add-on shows users: counts with the right plural, the parts a budget leaves
out, an open surface (bpy-free, so plain pytest checks them)."""

import numpy as np


def count(n, singular, plural=None):
    """'1 part', '2 parts', '0 parts'."""
    n = int(n)
    return f"{n} {singular if n == 1 else (plural or singular + 's')}"


def dropped_parts_sentence(num_parts, dropped, budget):
    """Why a proxy has fewer parts than its decomposition, or None when every part is kept.
    Parts are dropped smallest first when the budget is below the number of parts
    (docs/thumbnails.md, "Fit")."""
    dropped = list(dropped)
    if not dropped:
        return None
    kept = max(0, int(num_parts) - len(dropped))
    small = count(len(dropped), "small part")
    return (f"{small} left out: the budget of {count(budget, 'd-cylinder')} covers the "
            f"{kept} largest {'part' if kept == 1 else 'parts'}; raise the budget to keep them")


def open_edge_count(vertices, face_offsets, face_indices):
    """Edges that only one face uses (the holes' rims) of a polygon mesh. Vertices at the same
    position count as one, so a closed mesh split along seams (imported files often are) is
    still closed. An edge used by more than two faces is not counted (non-manifold, but it
    encloses volume)."""
    v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    offsets = np.asarray(face_offsets, dtype=np.int64)
    idx = np.asarray(face_indices, dtype=np.int64)
    if len(offsets) < 2 or len(idx) == 0:
        return 0
    sizes = np.diff(offsets)
    face_of = np.repeat(np.arange(len(sizes)), sizes)
    pos = np.arange(len(idx)) - offsets[:-1][face_of]
    nxt = idx[offsets[:-1][face_of] + (pos + 1) % sizes[face_of]]
    open_edges = _single_use_edges(idx, nxt, len(v))
    if open_edges == 0:
        return 0  # closed as it is: no need to weld
    # Weld by exact position: sort the rows (lexsort, ~20x faster than np.unique(axis=0)) and
    # give equal neighbours one id.
    v = v + 0.0  # -0.0 and 0.0 are one position
    order = np.lexsort((v[:, 2], v[:, 1], v[:, 0]))
    s = v[order]
    new_row = np.ones(len(s), dtype=bool)
    new_row[1:] = np.any(s[1:] != s[:-1], axis=1)
    weld = np.empty(len(v), dtype=np.int64)
    weld[order] = np.cumsum(new_row) - 1
    return _single_use_edges(weld[idx], weld[nxt], len(v))


def _single_use_edges(a, b, num_vertices):
    keep = a != b
    lo, hi = np.minimum(a, b)[keep], np.maximum(a, b)[keep]
    if len(lo) == 0:
        return 0
    _, uses = np.unique(lo * int(num_vertices) + hi, return_counts=True)  # one int64 key per edge
    return int(np.count_nonzero(uses == 1))


def open_surface_warning(name, open_edges):
    """The report line of a mesh with holes (None when closed). The run goes on: the voxelizer
    closes small holes (docs/algorithms.md, "open and broken meshes"), but a sheet such as a
    plane has no inside, and its parts come out as thin as the voxels."""
    if open_edges <= 0:
        return None
    return (f"'{name}' is not a closed surface ({count(open_edges, 'open edge')}): small holes are closed, "
            f"but a sheet gives parts one voxel thin; fill the holes (Mesh > Clean Up > Fill Holes) "
            f"or add a Solidify modifier")
