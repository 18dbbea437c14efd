"""One palette: the part colours of skeleton.json / parts.png (skelform.core.palette) are the
ones the compiled core writes into the shape descriptor, thumb_<B>.json and the proxies."""

import os

import numpy as np
import pytest
from conftest import ROOT

from skelform.core import palette


def _boxes(num_parts):
    """One small closed box per part along x: vertices, triangles, triangle labels."""
    verts, tris, labels = [], [], []
    cube = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    faces = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5],
             [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]]
    for k in range(num_parts):
        base = len(verts) * 8
        verts.append(cube * [1.0, 0.5, 0.5] + [1.5 * k, 0, 0])
        tris += [[base + a, base + b, base + c] for a, b, c in faces]
        labels += [k] * len(faces)
    return np.concatenate(verts), np.array(tris, np.int32), np.array(labels, np.int32)


@pytest.mark.parametrize("base_part", [-1, 0, 5, 22])
def test_palette_matches_the_shape_descriptor(native, base_part):
    from skelform import thumbnail

    num_parts = 23  # more than the 20 entries: the wrap too
    verts, tris, labels = _boxes(num_parts)
    shape = thumbnail.shape_from_labels(verts, tris, labels, 0.1, base_part=base_part)
    native_colors = {p["id"]: list(p["color"]) for p in shape.parts}
    ranks = palette.part_ranks(num_parts, base_part)
    assert native_colors == {k: palette.palette_bytes(r) for k, r in enumerate(ranks)}


def test_parts_the_descriptor_does_not_measure_come_last(native):
    from skelform import thumbnail

    verts, tris, labels = _boxes(6)
    labels[labels == 2] = -1  # part 2 has no triangle
    shape = thumbnail.shape_from_labels(verts, tris, labels, 0.1, base_part=4)
    native_colors = {p["id"]: list(p["color"]) for p in shape.parts}
    ranks = palette.part_ranks(6, 4, measured=[0, 1, 3, 4, 5])
    assert ranks == [1, 2, 5, 3, 0, 4]
    assert native_colors == {k: palette.palette_bytes(ranks[k]) for k in (0, 1, 3, 4, 5)}


def test_skeleton_json_and_thumbnail_colours_agree(native):
    from skelform import api, thumbnail
    from skelform.core.mesh import MeshData
    from skelform.core.skeleton_document import skeleton_document

    path = os.path.join(ROOT, "samples", "quadruped.obj")
    v, off, idx = api.read_mesh(path)
    result = api.decompose(v, (off, idx), resolution=48)
    mesh = MeshData(vertices=v, face_offsets=off, face_indices=idx)
    doc = skeleton_document(result, "q", path, "", mesh, {})
    thumb = thumbnail.fit(thumbnail.shape_from_decomposition(result), 50)
    skeleton_colors = {p["id"]: tuple(p["color"]) for p in doc["parts"]}
    for k, rgb in thumbnail.part_colors(thumb).items():
        assert skeleton_colors[k] == rgb, k
    assert skeleton_colors[int(result.base_part)] == palette.PALETTE[0]
