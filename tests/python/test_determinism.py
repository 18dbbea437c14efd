"""Two runs on the same input give identical results (labels, skeleton, parts)."""
import numpy as np


def _run(native, v, t, tface, nf, res):
    o = native.DecomposeOptions()
    o.voxelize.resolution = res
    return native.decompose(v, t, o, triangle_face=tface, num_faces=nf)


def test_two_runs_identical(native, biped):
    v, t, tface, nf = biped
    a = _run(native, v, t, tface, nf, 64)
    b = _run(native, v, t, tface, nf, 64)
    for name in ("triangle_labels", "face_labels", "voxel_labels", "sv_voxels", "sv_kinds", "sv_part", "edges",
                 "part_voxel_counts", "sv_radius"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.num_parts == b.num_parts and a.base_part == b.base_part
    assert len(a.groups) == len(b.groups)
    for ga, gb in zip(a.groups, b.groups):
        np.testing.assert_array_equal(ga, gb)
    for ga, gb in zip(a.turning_points, b.turning_points):
        np.testing.assert_array_equal(ga, gb)
    assert list(a.timings) == list(b.timings)  # same stages in the same order


def test_vertex_dtype_does_not_change_labels(native, biped):
    v, t, tface, nf = biped
    # float32 input is widened exactly; the result must be that of the widened array
    v32 = v.astype(np.float32)
    a = _run(native, v32, t, tface, nf, 48)
    b = _run(native, v32.astype(np.float64), t, tface, nf, 48)
    np.testing.assert_array_equal(a.face_labels, b.face_labels)
