"""Writers for the small fixture meshes of the in-Blender tests (OBJ, OFF, PLY, STL)."""

import numpy as np


def write_obj(path, verts, faces):
    with open(path, "w") as f:
        f.write("# box with legs, quads\n")
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % tuple(v))
        for face in faces:
            f.write("f " + " ".join(str(i + 1) for i in face) + "\n")


def _write_counted(path, header, verts, faces):
    """`header`, then one "x y z" line per vertex and one "k i1 .. ik" line per face: the body
    OFF and ASCII PLY share."""
    with open(path, "w") as f:
        f.write(header)
        for v in verts:
            f.write("%.6f %.6f %.6f\n" % tuple(v))
        for face in faces:
            f.write("%d %s\n" % (len(face), " ".join(str(i) for i in face)))


def write_off(path, verts, faces):
    _write_counted(path, "OFF\n%d %d 0\n" % (len(verts), len(faces)), verts, faces)


def write_ply(path, verts, faces):
    _write_counted(path, "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                   "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
                   % (len(verts), len(faces)), verts, faces)


def write_stl(path, verts, faces):
    """ASCII STL of the fan-triangulated faces (STL has triangles only)."""
    with open(path, "w") as f:
        f.write("solid box\n")
        for face in faces:
            for k in range(1, len(face) - 1):
                a, b, c = verts[face[0]], verts[face[k]], verts[face[k + 1]]
                n = np.cross(b - a, c - a)
                n = n / (np.linalg.norm(n) or 1.0)
                f.write(" facet normal %.6f %.6f %.6f\n  outer loop\n" % tuple(n))
                for p in (a, b, c):
                    f.write("   vertex %.6f %.6f %.6f\n" % tuple(p))
                f.write("  endloop\n endfacet\n")
        f.write("endsolid box\n")


def triangles_of(faces):
    return sum(len(f) - 2 for f in faces)


def write_x3d(path, verts, faces):
    """An X3D file (XML encoding) with one IndexedFaceSet: written here rather than by Blender's
    X3D exporter, which Blender 4.2+ no longer bundles (it is an extension there)."""
    points = " ".join("%.6f %.6f %.6f" % tuple(v) for v in verts)
    index = " ".join(" ".join(str(int(i)) for i in face) + " -1" for face in faces)
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
                '<X3D profile="Interchange" version="3.3">\n<Scene>\n<Shape>\n'
                '<IndexedFaceSet solid="false" coordIndex="%s">\n<Coordinate point="%s"/>\n'
                '</IndexedFaceSet>\n</Shape>\n</Scene>\n</X3D>\n' % (index, points))
