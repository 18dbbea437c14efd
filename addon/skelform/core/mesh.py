"""Mesh data as the core sees it: a polygon mesh with faces in the file's order (bpy-free)."""

import dataclasses

from .errors import BatchError


@dataclasses.dataclass
class MeshData:
    """A polygon mesh as read from a file: faces in the file's order."""
    vertices: "object"       # float64 (N, 3)
    face_offsets: "object"   # int32 (F + 1,)
    face_indices: "object"   # int32 (face_offsets[-1],)
    # Display hint for renderers: the file's up axis. "Y" for OBJ (the format's convention, what
    # Blender's OBJ importer assumes); "Z" (as stored) for OFF, which has no convention, and for
    # meshes Blender imported (already in its Z-up world).
    up_axis: str = "Z"

    @property
    def num_faces(self):
        return len(self.face_offsets) - 1


def read_native_mesh(path):
    """OFF/OBJ through the native reader: faces in the file's order exactly."""
    import numpy as np

    from .. import api
    vertices, offsets, indices = api.read_mesh(path)
    return MeshData(vertices=np.asarray(vertices, dtype=np.float64).reshape(-1, 3),
                    face_offsets=np.asarray(offsets, dtype=np.int32), face_indices=np.asarray(indices, dtype=np.int32),
                    up_axis="Y" if path.lower().endswith(".obj") else "Z")


def face_labels_of(result, num_faces):
    """One part label per input face of a decomposition result (face_labels, or the triangle
    labels when the input was triangles); BatchError when the count does not match."""
    import numpy as np

    labels = getattr(result, "face_labels", None)
    if labels is None:
        labels = result.triangle_labels
    labels = np.asarray(labels).reshape(-1)
    if len(labels) != num_faces:
        raise BatchError(f"internal: {len(labels)} labels for {num_faces} faces")
    return labels
