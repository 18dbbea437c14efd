"""skelform.api: polygon input forms, labels mapped back per face, options, .seg output."""
import numpy as np
import pytest

from conftest import boxes, quads_to_triangles, subdivided_box

RES = 32


@pytest.fixture(scope="module")
def tee(native):
    """A T made of two closed boxes, as quads: a bar along x and a stem along y."""
    return boxes(((0, 0, 0), (4, 1, 1)), ((1.5, 1, 0), (2.5, 3.5, 1)))


def test_quads_map_labels_back_per_face(api, native, tee):
    v, q = tee
    r = api.decompose(v, q, resolution=RES)
    assert r.face_labels.shape == (len(q),) and r.num_faces == len(q)
    assert r.triangles.shape == (2 * len(q), 3)
    np.testing.assert_array_equal(r.triangle_face, np.repeat(np.arange(len(q)), 2))
    # the same mesh split into triangles by hand: per face, the label is one of its triangles'
    t, tface = quads_to_triangles(q)
    rt = native.decompose(v, t, api.make_options(resolution=RES))
    np.testing.assert_array_equal(r.triangle_labels, rt.triangle_labels)
    for f in range(len(q)):
        assert r.face_labels[f] in set(rt.triangle_labels[tface == f])


def test_face_labels_follow_face_order(api, native):
    v, q = subdivided_box((0, 0, 0), (4, 1, 1), 4)
    a = api.decompose(v, q, resolution=RES)
    perm = np.random.default_rng(3).permutation(len(q))
    b = api.decompose(v, q[perm], resolution=RES)
    np.testing.assert_array_equal(b.face_labels, a.face_labels[perm])


def test_polygon_forms_agree(api, tee):
    v, q = tee
    ref = api.decompose(v, q, resolution=RES).face_labels
    off = np.arange(len(q) + 1, dtype=np.int32) * 4
    forms = [
        q.tolist(),                                   # list of lists
        [tuple(f) for f in q],                        # list of tuples
        (off, q.reshape(-1)),                         # (face_offsets, face_indices)
        (off.astype(np.int64), q.reshape(-1).astype(np.uint16)),
    ]
    for faces in forms:
        np.testing.assert_array_equal(api.decompose(v, faces, resolution=RES).face_labels, ref)
    r = api.decompose(v, face_offsets=off, face_indices=q.reshape(-1), resolution=RES)
    np.testing.assert_array_equal(r.face_labels, ref)


def test_mixed_polygons(api, tee):
    v, q = tee
    # split the first quad of each box into two triangles; keep the rest as quads
    faces = [list(q[0][[0, 1, 2]]), list(q[0][[0, 2, 3]])] + [list(f) for f in q[1:]]
    r = api.decompose(v, faces, resolution=RES)
    assert r.face_labels.shape == (len(faces),)
    assert r.face_labels[0] == r.face_labels[1] or r.num_parts > 1


def test_triangles_pass_through(api, tee):
    v, q = tee
    t, _ = quads_to_triangles(q)
    r = api.decompose(v, t, resolution=RES)
    assert r.triangle_face is None and r.num_faces == len(t)
    np.testing.assert_array_equal(r.face_labels, r.triangle_labels)


def test_integer_and_list_vertices_accepted(api, tee):
    v, q = tee
    ref = api.decompose(v * 2, q, resolution=RES).face_labels
    np.testing.assert_array_equal(api.decompose((v * 2).astype(np.int64), q, resolution=RES).face_labels, ref)
    np.testing.assert_array_equal(api.decompose((v * 2).tolist(), q.tolist(), resolution=RES).face_labels, ref)


@pytest.mark.parametrize("faces", [
    [[0, 1]],                       # a face with 2 vertices
    [],                             # no faces
    np.zeros((0, 4), np.int32),
    np.zeros((3, 2), np.int32),
    [[0, 1, 2], [0, 1, 99]],        # index out of range
    [[0, 1, 2], [0, -1, 2]],
    [[0.0, 1.0, 2.0, 3.0]],         # float indices
    [["a", "b", "c"]],
    12,
])
def test_bad_faces_raise_value_error(api, tee, faces):
    v, _ = tee
    with pytest.raises(ValueError):
        api.decompose(v, faces, resolution=RES)


def test_bad_vertices_raise_value_error(api, tee):
    _, q = tee
    for bad in (np.zeros((0, 3)), np.full((16, 3), np.nan), np.zeros((16, 2)), np.zeros((16, 3), complex), "abc"):
        with pytest.raises(ValueError):
            api.decompose(bad, q, resolution=RES)


def test_make_options(api, native):
    o = api.make_options(resolution=100, merge_angle_deg=120.0, refine__smooth=False,
                         **{"graph.turning_distance": 4.5}, radii={"max_search_distance": 7.0})
    assert o.voxelize.resolution == 100
    assert o.decomposition.merge_angle_deg == 120.0
    assert o.refine.smooth is False
    assert o.graph.turning_distance == 4.5
    assert o.radii.max_search_distance == 7.0
    base = native.DecomposeOptions()
    base.voxelize.border = 5
    o2 = api.make_options(base, resolution=64)
    assert o2.voxelize.border == 5 and o2.voxelize.resolution == 64
    assert base.voxelize.resolution == 80  # the base is not modified
    with pytest.raises(TypeError, match="did you mean"):
        api.make_options(resolutoin=64)
    with pytest.raises(TypeError):
        api.make_options(**{"voxelize.bogus": 1})
    assert "resolution" in api.option_names() and "merge_angle_deg" in api.option_names()


def test_options_reach_the_core(api, tee):
    v, q = tee
    a = api.decompose(v, q, resolution=24)
    b = api.decompose(v, q, resolution=48)
    assert b.voxel_size < a.voxel_size and max(b.dims) > max(a.dims)
    assert a.options.voxelize.resolution == 24


def test_write_seg(api, tee, tmp_path):
    v, q = tee
    r = api.decompose(v, q, resolution=RES)
    path = tmp_path / "parts.seg"
    api.write_seg(path, r.face_labels)
    lines = path.read_text().splitlines()
    assert len(lines) == len(q)
    np.testing.assert_array_equal(np.array(lines, dtype=int), r.face_labels)


def test_decompose_file_and_result_aliases(api):
    import os

    from conftest import SAMPLES

    r = api.decompose_file(os.path.join(SAMPLES, "table.obj"), resolution=RES)
    assert r.num_faces == 86 and r.face_labels.shape == (86,)
    assert r.grid_dims == r.dims and r.sv_radii is r.sv_radius_world
    assert r.group_turning_points is r.turning_points
    assert len(r.sv_kind_names) == len(r.sv_kinds)
    assert "Decomposition(" in repr(r)


def test_api_errors_are_the_native_ones(api, native):
    assert api.InvalidInputError is native.InvalidInputError
    assert api.CancelledError is native.CancelledError
    tok = api.CancelToken()
    tok.cancel()
    v, q = boxes(((0, 0, 0), (1, 1, 1)))
    with pytest.raises(api.CancelledError):
        api.decompose(v, q, cancel=tok)
