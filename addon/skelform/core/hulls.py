"""Convex collision hulls of a thumbnail: one closed convex triangle mesh per d-cylinder.

bpy-free (numpy + scipy.spatial.ConvexHull, i.e. Qhull). The input is a thumbnail_mesh dict
(skelform.thumbnail.thumbnail_mesh), whose `triangle_dcylinder` / `quad_dcylinder` arrays say
which d-cylinder (dissertation §3.2.3, Eq. 3.1) every face belongs to. A d-cylinder joins two
elliptic rings that may differ in centre, size and orientation, so its own surface need not be
convex; its hull is the convex hull of its ring vertices, the tightest convex shape that
contains it. Game engines accept only convex collision shapes (docs/blender.md, "Collision
hulls"), which is why the hull and not the d-cylinder mesh itself is exported.

Qhull is deterministic for the same points in the same order, and the output here is put in a
fixed order too (vertices in input order, triangles sorted), so the same thumbnail always
gives the same hull bytes.
"""

import numpy as np

from .errors import BatchError


def _dcylinder_vertex_sets(mesh):
    """{d-cylinder index: sorted vertex indices} of a thumbnail_mesh dict."""
    faces, owners = [], []
    tris = np.asarray(mesh["triangles"], dtype=np.int64).reshape(-1, 3)
    faces.append(tris)
    owners.append(np.asarray(mesh["triangle_dcylinder"], dtype=np.int64).reshape(-1))
    if "quads" in mesh and len(mesh["quads"]):
        quads = np.asarray(mesh["quads"], dtype=np.int64).reshape(-1, 4)
        faces.append(quads[:, [0, 1, 2]])
        faces.append(quads[:, [0, 2, 3]])
        q_owner = np.asarray(mesh["quad_dcylinder"], dtype=np.int64).reshape(-1)
        owners += [q_owner, q_owner]
    faces = np.concatenate(faces)
    owners = np.concatenate(owners)
    out = {}
    for k in np.unique(owners).tolist():
        out[int(k)] = np.unique(faces[owners == k].ravel())
    return out


def convex_hull(points, what="point set"):
    """(vertices (n, 3) float64, triangles (m, 3) int32) of the convex hull of `points`, every
    triangle wound counter-clockwise seen from outside (outward normals). Only the points that
    are hull vertices are kept, in their input order. BatchError when the points span no
    volume (all on a plane or a line)."""
    from scipy.spatial import ConvexHull
    from scipy.spatial import QhullError

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(pts) < 4:
        raise BatchError(f"{what}: {len(pts)} points cannot enclose a volume")
    try:
        hull = ConvexHull(pts)
    except QhullError as e:
        raise BatchError(f"{what} is flat (no volume), so it has no convex hull: "
                         f"{str(e).splitlines()[0] if str(e) else 'Qhull error'}") from None
    simplices = hull.simplices.astype(np.int64)
    normals = hull.equations[:, :3]
    a, b, c = pts[simplices[:, 0]], pts[simplices[:, 1]], pts[simplices[:, 2]]
    wound = np.cross(b - a, c - a)
    flip = np.einsum("ij,ij->i", wound, normals) < 0
    simplices[flip] = simplices[flip][:, [0, 2, 1]]
    keep = np.unique(simplices.ravel())  # sorted: input order
    remap = np.full(len(pts), -1, np.int64)
    remap[keep] = np.arange(len(keep))
    tris = remap[simplices]
    # Fixed order: each triangle starts at its smallest index (rotation keeps the winding),
    # then triangles sorted.
    roll = np.argmin(tris, axis=1)
    idx = (roll[:, None] + np.arange(3)[None, :]) % 3
    tris = np.take_along_axis(tris, idx, axis=1)
    tris = tris[np.lexsort((tris[:, 2], tris[:, 1], tris[:, 0]))]
    return pts[keep], tris.astype(np.int32)


def dcylinder_hulls(mesh):
    """One convex hull per d-cylinder of a thumbnail_mesh dict, in d-cylinder order: a list of
    dicts {"dcylinder": index, "part": part id, "vertices": (n, 3), "triangles": (m, 3)}."""
    verts = np.asarray(mesh["vertices"], dtype=np.float64).reshape(-1, 3)
    part_of = {}
    for key_faces, key_part, key_dcyl in (("triangles", "triangle_part", "triangle_dcylinder"),
                                          ("quads", "quad_part", "quad_dcylinder")):
        if key_faces in mesh and len(mesh[key_faces]):
            for d, p in zip(np.asarray(mesh[key_dcyl]).tolist(), np.asarray(mesh[key_part]).tolist()):
                part_of.setdefault(int(d), int(p))
    hulls = []
    for k, vids in sorted(_dcylinder_vertex_sets(mesh).items()):
        hv, ht = convex_hull(verts[vids], what=f"d-cylinder {k + 1}")
        hulls.append({"dcylinder": k, "part": part_of.get(k, -1), "vertices": hv, "triangles": ht})
    return hulls


def collision_name(source_name, number):
    """UCX_<source>_<nn>: the FBX collision-mesh convention Unreal Engine reads (nn from 01)."""
    return "UCX_%s_%02d" % (source_name, number)
