"""Array round trips through the native module: dtypes, shapes, layouts and conversions."""
import os

import numpy as np
import pytest

from conftest import SAMPLES, boxes, options, quads_to_triangles

RES = 32  # small grids keep these tests fast


def test_read_mesh_round_trip(native):
    v, off, idx = native.read_mesh(os.path.join(SAMPLES, "table.obj"))
    assert v.dtype == np.float64 and v.ndim == 2 and v.shape[1] == 3
    assert off.dtype == np.int32 and idx.dtype == np.int32
    assert off[0] == 0 and off[-1] == len(idx) and len(off) - 1 == 86
    assert np.all(np.diff(off) == 4)  # the table is all quads
    assert idx.min() >= 0 and idx.max() < len(v)


def test_parse_mesh_matches_text(native):
    text = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"
    v, off, idx = native.parse_mesh(text, "off")
    np.testing.assert_array_equal(v, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(off, [0, 3, 6])
    np.testing.assert_array_equal(idx, [0, 1, 2, 0, 2, 3])


def test_triangulate_maps_back_to_faces(native):
    off = np.array([0, 3, 7, 12], dtype=np.int32)  # a triangle, a quad, a pentagon
    idx = np.array([0, 1, 2, 0, 2, 3, 4, 4, 5, 6, 7, 8], dtype=np.int32)
    tris, tface = native.triangulate(off, idx)
    assert tris.dtype == np.int32 and tris.shape == (1 + 2 + 3, 3)
    np.testing.assert_array_equal(tface, [0, 1, 1, 2, 2, 2])
    for t, f in zip(tris, tface):  # every triangle uses only its face's vertices
        assert set(t) <= set(idx[off[f]:off[f + 1]])


def test_voxelize_shapes(native, bar):
    v, t = bar
    occ, origin, size = native.voxelize(v, t, resolution=RES, border=2)
    assert occ.dtype == np.uint8 and occ.ndim == 3
    nz, ny, nx = occ.shape
    assert nx > ny and nx > nz  # x is the long side; arrays are indexed [z, y, x]
    assert origin.shape == (3,) and size > 0
    assert set(np.unique(occ)) <= {0, 1} and occ.sum() > 0
    # border cells are empty
    assert occ[:2].sum() == 0 and occ[:, :, -2:].sum() == 0
    # the box spans x in [0, 4]: occupied voxel centres lie within it (half a voxel slack)
    xs = origin[0] + size * np.nonzero(occ.any(axis=(0, 1)))[0]
    assert xs.min() >= -size and xs.max() <= 4 + size


def test_thin_shapes_and_subset(native, bar):
    v, t = bar
    occ, _, _ = native.voxelize(v, t, resolution=RES)
    sk = native.thin(occ)
    assert sk.dtype == np.uint8 and sk.shape == occ.shape
    assert sk.sum() > 0 and np.all(occ[sk.astype(bool)] == 1)  # skeleton inside the object
    np.testing.assert_array_equal(native.thin(occ.astype(bool)), sk)  # bool input accepted


def test_decompose_result_arrays(native, bar):
    v, t = bar
    r = native.decompose(v, t, options(native))
    k = len(r.sv_kinds)
    assert k > 0
    assert r.sv_voxels.shape == (k, 3) and r.sv_voxels.dtype == np.int32
    assert r.sv_positions.shape == (k, 3) and r.sv_positions.dtype == np.float64
    assert r.sv_kinds.dtype == np.uint8 and r.sv_radius.shape == (k,) and r.sv_part.shape == (k,)
    np.testing.assert_allclose(r.sv_positions, r.origin + r.voxel_size * r.sv_voxels)
    np.testing.assert_allclose(r.sv_radius_world, r.sv_radius * r.voxel_size)
    assert r.edges.ndim == 2 and r.edges.shape[1] == 2 and r.edges.dtype == np.int32
    if len(r.edges):
        assert r.edges.min() >= 0 and r.edges.max() < k
    assert all(g.dtype == np.int32 and g.min() >= 0 and g.max() < k for g in r.groups if len(g))
    assert len(r.turning_points) == len(r.groups)
    assert r.triangle_labels.shape == (len(t),) and r.triangle_labels.dtype == np.int32
    assert r.face_labels is None  # no triangle_face given
    assert r.num_parts >= 1 and 0 <= r.base_part < r.num_parts
    assert r.part_voxel_counts.shape == (r.num_parts,) and r.part_voxel_counts.dtype == np.int64
    assert r.triangle_labels.min() >= 0 and r.triangle_labels.max() < r.num_parts
    nx, ny, nz = r.dims
    assert r.voxel_labels.shape == (nz, ny, nx) and r.voxel_labels.dtype == np.int32
    assert not r.voxel_labels.flags.writeable  # a view of the native result
    counts = np.bincount(r.voxel_labels[r.voxel_labels >= 0], minlength=r.num_parts)
    np.testing.assert_array_equal(counts, r.part_voxel_counts)
    assert r.object_voxel_count >= counts.sum()
    assert list(r.timings) and all(isinstance(ms, float) and ms >= 0 for ms in r.timings.values())
    assert r.pipeline_ms >= 0
    assert set(r.as_dict()) == set(type(r)._fields)


def test_voxel_labels_outlive_result(native, bar):
    v, t = bar
    labels = native.decompose(v, t, options(native)).voxel_labels
    import gc

    gc.collect()
    assert labels.sum() != 0  # the array keeps the native memory alive


def test_input_layouts_give_identical_results(native, bar):
    v, t = bar
    ref = native.decompose(v, t, options(native)).triangle_labels
    variants = [
        (v.astype(np.float32), t),
        (np.asfortranarray(v), np.asfortranarray(t)),
        (np.repeat(v, 2, axis=0)[::2], t),  # strided, non-contiguous view
        (v.astype(">f8"), t.astype(">i4")),  # byte-swapped
        (v.tolist(), t.tolist()),  # plain lists
        (v, t.astype(np.int32)),
        (v, t.astype(np.uint32)),
        (v, t.astype(np.int16)),
    ]
    for vv, tt in variants:
        np.testing.assert_array_equal(native.decompose(vv, tt, options(native)).triangle_labels, ref)


def test_face_labels_with_triangle_face(native):
    v, q = boxes(((0, 0, 0), (4, 1, 1)), ((1.5, 1, 0), (2.5, 3, 1)))
    t, tface = quads_to_triangles(q)
    r = native.decompose(v, t, options(native), triangle_face=tface, num_faces=len(q))
    assert r.face_labels.shape == (len(q),) and r.face_labels.dtype == np.int32
    # each face's label is one of its triangles' labels
    for f in range(len(q)):
        assert r.face_labels[f] in set(r.triangle_labels[tface == f])


def test_input_arrays_not_modified(native, bar):
    v, t = bar
    v0, t0 = v.copy(), t.copy()
    native.decompose(v, t, options(native))
    np.testing.assert_array_equal(v, v0)
    np.testing.assert_array_equal(t, t0)


def test_options_are_plain_values(native):
    o = native.DecomposeOptions()
    o.voxelize.resolution = 123  # nested structs are references, not copies
    assert o.voxelize.resolution == 123
    c = o.copy()
    c.voxelize.resolution = 64
    assert o.voxelize.resolution == 123 and c != o
    assert native.VoxelizeOptions(resolution=50, border=3).border == 3
    with pytest.raises(TypeError):
        native.VoxelizeOptions(resolutoin=50)
    assert "resolution=123" in repr(o)
