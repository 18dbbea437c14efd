"""The skeleton.json document of a decomposition (docs/formats.md), bpy-free."""

from .numbers import significant
from .palette import decomposition_color_bytes

SKELETON_FORMAT = "skelform.skeleton"
SKELETON_VERSION = 1

# Values of the decomposition's sv_kinds (skelform::SvKind).
SV_KIND_NAMES = {0: "orphan", 1: "end", 2: "normal", 3: "joint", 4: "peak", 5: "redundant_joint"}


def skeleton_document(result, model_name, source_path, source_sha256, mesh, options):
    """The skeleton.json document (docs/formats.md). `result` is the api.decompose result."""
    import numpy as np

    positions = np.asarray(result.sv_positions, dtype=float).reshape(-1, 3)
    kinds = [int(k) for k in np.asarray(result.sv_kinds).reshape(-1)]
    edges = np.asarray(result.edges, dtype=np.int64).reshape(-1, 2)
    groups = []
    turning = getattr(result, "turning_points", None)  # per group: SV indices of its turning points
    for gi, g in enumerate(result.groups):
        entry = {"svs": [int(v) for v in np.asarray(g).reshape(-1)]}
        if turning is not None:
            entry["turning_points"] = [int(t) for t in np.asarray(turning[gi]).reshape(-1)]
        groups.append(entry)
    counts = getattr(result, "part_voxel_counts", None)
    counts = [int(c) for c in np.asarray(counts).reshape(-1)] if counts is not None else []
    num_parts = int(result.num_parts)
    sv_part = getattr(result, "sv_part", None)
    part_svs = getattr(result, "part_skeletons", None)
    radii = getattr(result, "sv_radius_world", None)
    colors = decomposition_color_bytes(result)
    parts = []
    for k in range(num_parts):
        entry = {"id": k, "color": colors[k]}
        if k < len(counts):
            entry["voxels"] = counts[k]
        if part_svs is not None and k < len(part_svs):
            entry["svs"] = [int(v) for v in np.asarray(part_svs[k]).reshape(-1)]
        parts.append(entry)
    doc = {
        "format": SKELETON_FORMAT,
        "version": SKELETON_VERSION,
        "name": model_name,
        "source": {"path": source_path, "sha256": source_sha256, "vertices": int(len(mesh.vertices)),
                   "faces": int(mesh.num_faces)},
        "options": options,
        "units": "input",
        "voxel_size": significant(getattr(result, "voxel_size", 0.0) or 0.0),
        "grid": _grid_entry(result),
        "svs": {
            "positions": [[significant(c) for c in p] for p in positions],
            "kinds": [SV_KIND_NAMES.get(k, str(k)) for k in kinds],
        },
        "edges": [[int(a), int(b)] for a, b in edges],
        "groups": groups,
        "num_parts": num_parts,
        "base_part": int(getattr(result, "base_part", -1) if getattr(result, "base_part", None) is not None else -1),
        "parts": parts,
    }
    if sv_part is not None:
        doc["svs"]["part"] = [int(v) for v in np.asarray(sv_part).reshape(-1)]
    if radii is not None:
        doc["svs"]["radius"] = [significant(r) for r in np.asarray(radii, dtype=float).reshape(-1)]
    return doc


def _grid_entry(result):
    dims = getattr(result, "dims", None)
    origin = getattr(result, "origin", None)
    if dims is None or origin is None:
        return None
    return {"dims": [int(d) for d in dims], "origin": [significant(o) for o in origin]}
