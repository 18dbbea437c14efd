"""Plain-Python tests of skelform.thumbnail (shape descriptors, fits, proxy meshes, files)."""
import json
import os

import numpy as np
import pytest

from conftest import SAMPLES


@pytest.fixture(scope="module")
def thumbnail(native):
    from skelform import thumbnail as module

    return module


def frustum(a, b, ra, rb, around=48, along=20):
    """Closed capped frustum from a (radius ra) to b (radius rb), outward-oriented."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    axis = (b - a) / np.linalg.norm(b - a)
    helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    t = np.linspace(0, 1, along + 1)
    phi = 2 * np.pi * np.arange(around) / around
    r = ra + t * (rb - ra)
    centres = a + t[:, None] * (b - a)
    ring = centres[:, None, :] + r[:, None, None] * (np.cos(phi)[None, :, None] * u + np.sin(phi)[None, :, None] * v)
    verts = np.vstack([ring.reshape(-1, 3), a, b])
    ca, cb = len(verts) - 2, len(verts) - 1
    tris = []
    for k in range(along):
        for j in range(around):
            jn = (j + 1) % around
            p0, p1 = k * around + j, k * around + jn
            q0, q1 = p0 + around, p1 + around
            tris += [(p0, p1, q1), (p0, q1, q0)]
    for j in range(around):
        jn = (j + 1) % around
        tris += [(ca, jn, j), (cb, along * around + j, along * around + jn)]
    return verts, np.array(tris, dtype=np.int32)


def assemble(pieces):
    """[(verts, tris, label)] -> (vertices, triangles, labels)."""
    vs, ts, ls, off = [], [], [], 0
    for v, t, label in pieces:
        vs.append(v)
        ts.append(t + off)
        ls.append(np.full(len(t), label, dtype=np.int32))
        off += len(v)
    return np.vstack(vs), np.vstack(ts), np.concatenate(ls)


def figure():
    return assemble([
        (*frustum((0, 0, 0), (0, 0, 30), 7, 6), 0),
        (*frustum((0, 0, 31), (0, 0, 41), 4.5, 4.5), 1),
        (*frustum((5, 0, 27), (22, 0, 18), 2.5, 2), 2),
        (*frustum((-5, 0, 27), (-22, 0, 18), 2.5, 2), 3),
        (*frustum((3, 0, -1), (5, 0, -34), 3, 2), 4),
        (*frustum((-3, 0, -1), (-5, 0, -34), 3, 2), 5),
    ])


@pytest.fixture(scope="module")
def figure_shape(thumbnail):
    v, t, l = figure()
    return thumbnail.shape_from_labels(v, t, l, 1.0, base_part=0)


def test_cylinder_budget_one_radii(thumbnail):
    v, t = frustum((1, 2, 3), (31, 32, 13), 6, 6)
    shape = thumbnail.shape_from_labels(v, t, np.zeros(len(t), np.int32), 1.0)
    thumb = thumbnail.fit(shape, 1)
    assert thumb.num_dcylinders == 1
    rings = thumb.parts[0]["rings"]
    assert rings.shape == (2, 5)
    np.testing.assert_allclose(rings[:, 3:], 6.0, rtol=0.05)
    length = np.linalg.norm(np.subtract((31, 32, 13), (1, 2, 3)))
    assert abs((rings[1, 0] - rings[0, 0]) - length) < 1.0


def test_shape_descriptor_contents(thumbnail, figure_shape):
    s = figure_shape
    assert s.num_parts == 6 and s.part_ids == [0, 1, 2, 3, 4, 5]
    assert len(s.mesh_hash) == 16
    v, t, _ = figure()
    assert s.mesh_hash == thumbnail.mesh_hash(v, t)
    p = s.parts[0]
    assert p["color"] == (230, 25, 75)  # base part red
    rot = p["rotation"]
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-4)
    assert np.linalg.det(rot) > 0.999
    n = p["slice_x"].shape[0]
    assert 28 <= n <= 33
    assert p["slice_center"].shape == (n, 2) and p["slice_profile"].shape == (n, 8)
    assert s.options["profile_sectors"] == 8


def test_budgets_met_and_parts_kept(thumbnail, figure_shape):
    for budget in (6, 7, 13, 20, 50):
        thumb = thumbnail.fit(figure_shape, budget, tolerance=0)
        assert thumb.num_dcylinders == budget
        assert len(thumb.parts) == 6 and thumb.dropped_parts == []
        assert all(p["rings"].shape[0] >= 2 for p in thumb.parts)
    small = thumbnail.fit(figure_shape, 2)
    # Four parts give up their d-cylinders: three are dropped (nothing covers them); one leg, which
    # continues the torso downwards, shares the torso's (docs/thumbnails.md, "What a budget keeps").
    assert small.num_dcylinders == 2 and len(small.dropped_parts) == 3
    assert len(thumbnail.fit_result(figure_shape, 2).merged_parts) == 1
    assert [p["id"] for p in small.parts][0] == 0


def test_bad_budget_and_weights(thumbnail, native, figure_shape):
    for bad in (0, -1):
        with pytest.raises(native.InvalidInputError):
            thumbnail.fit(figure_shape, bad)
    with pytest.raises(ValueError):
        thumbnail.fit(figure_shape, 2.5)
    for bad in ((1, -1, 1), (0, 0, 0), (1, 1), "a,b,c", (float("nan"), 1, 1)):
        with pytest.raises(ValueError):
            thumbnail.fit(figure_shape, 7, bad)
    assert thumbnail.parse_weights("2,2,2") == pytest.approx((1 / 3, 1 / 3, 1 / 3))
    a = thumbnail.fit(figure_shape, 12, (1, 1, 1)).to_json()
    assert thumbnail.fit(figure_shape, 12, "3,3,3").to_json() == a
    assert thumbnail.parse_budgets("7, 20,50") == (7, 20, 50)
    assert thumbnail.fit(figure_shape, 12, ring_radii="measured").to_json() != a
    with pytest.raises(ValueError):
        thumbnail.fit(figure_shape, 7, ring_radii="median")
    with pytest.raises(ValueError):
        thumbnail.parse_budgets("7,0")


def test_files_round_trip_and_refit(thumbnail, figure_shape, tmp_path):
    n = thumbnail.write_shape(figure_shape, tmp_path / "m" / "shape.json")
    assert n == os.path.getsize(tmp_path / "m" / "shape.json")
    back = thumbnail.read_shape(tmp_path / "m" / "shape.json")
    assert back == figure_shape
    assert back.to_json() == figure_shape.to_json()
    for budget in (7, 20, 50):
        t1 = thumbnail.fit(figure_shape, budget, (0.5, 0.25, 0.25))
        t2 = thumbnail.fit(back, budget, (0.5, 0.25, 0.25))
        assert t1.to_json() == t2.to_json()
        path = tmp_path / "m" / thumbnail.thumbnail_filename(budget)
        size = thumbnail.write_thumbnail(t1, path)
        data = json.loads(path.read_text())
        assert data["format"] == "skelform.thumbnail" and data["version"] == 1 and data["budget"] == budget
        assert sum(len(p["rings"]) - 1 for p in data["parts"]) == budget
        r = thumbnail.read_thumbnail(path)
        assert r == t1 and r.to_json().encode() == path.read_bytes()
        assert size == len(path.read_bytes())


def _lengths(ring):
    return [ring["x"], *ring["center"], *ring["radii"]]


def _assert_close(a, b, tol):
    """tol(part) -> the largest difference allowed in that part's lengths and origin."""
    assert [p["id"] for p in a["parts"]] == [p["id"] for p in b["parts"]]
    assert a["budget"] == b["budget"] and a.get("dropped_parts", []) == b.get("dropped_parts", [])
    for pa, pb in zip(a["parts"], b["parts"]):
        t = tol(pa)
        assert pa["color"] == pb["color"] and len(pa["rings"]) == len(pb["rings"])
        assert np.allclose(pa["frame"]["origin"], pb["frame"]["origin"], atol=t)
        # The JSON rotation is rounded to 3 decimals, not quite orthonormal; the stored quaternion is.
        assert np.allclose(pa["frame"]["rotation"], pb["frame"]["rotation"], atol=6e-3)
        for ra, rb in zip(pa["rings"], pb["rings"]):
            assert np.allclose(_lengths(ra), _lengths(rb), atol=t)
        assert np.allclose(pa.get("caps", [0, 0]), pb.get("caps", [0, 0]), atol=t)


def _part_scale(p):
    return max(max(abs(v) for v in _lengths(r)) for r in p["rings"])


def test_binary_descriptor_round_trip_and_size(thumbnail, native, figure_shape, tmp_path):
    for budget in (7, 20, 50):
        t = thumbnail.fit(figure_shape, budget)
        path = tmp_path / thumbnail.thumbnail_filename(budget, binary=True)
        assert path.name == "thumb_%d.skt" % budget
        size = thumbnail.write_thumbnail(t, path)
        data = path.read_bytes()
        assert size == len(data) and data[:4] == b"SKTH" and data[4] == 3
        assert len(data) <= {7: 450, 20: 850, 50: 2048}[budget]  # the size targets of docs/thumbnails.md (6 parts)
        v2 = thumbnail.thumbnail_to_binary(t, version=2)
        assert v2[4] == 2 and 10 * len(data) <= 6 * len(v2)  # version 3: at most 60 % of version 2
        back = thumbnail.read_thumbnail(path)
        assert thumbnail.thumbnail_to_binary(back) == data  # same bytes again
        # Version 3 keeps each part to half its unit, <= 2^-8 of the part's largest local length.
        _assert_close(json.loads(t.to_json()), json.loads(back.to_json()), lambda p: _part_scale(p) / 256 + 1e-3)
        back2 = thumbnail.thumbnail_from_binary(v2)
        assert thumbnail.thumbnail_to_binary(back2) == v2  # a version-2 thumbnail stays version 2
        _assert_close(json.loads(t.to_json()), json.loads(back2.to_json()), lambda p: 1e-2)
    good = thumbnail.thumbnail_to_binary(thumbnail.fit(figure_shape, 7))
    flipped = good[:20] + bytes([good[20] ^ 0x10]) + good[21:]
    for bad in (b"", good[:6], good[:20], good[:-1], good + b"\1", b"SKTH\x04" + good[5:], b"{" + good[1:], flipped):
        with pytest.raises(native.FormatError):
            thumbnail.thumbnail_from_binary(bad)
    with pytest.raises(native.FormatError, match="corrupt entropy-coded stream"):
        thumbnail.thumbnail_from_binary(flipped)
    with pytest.raises(native.FormatError, match="unsupported major version 4"):
        thumbnail.thumbnail_from_binary(b"SKTH\x04" + good[5:])
    with pytest.raises(TypeError):
        thumbnail.thumbnail_from_binary("SKTH")
    with pytest.raises(native.InvalidInputError):
        thumbnail.thumbnail_to_binary(t, version=5)


FIXTURES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures", "skt")


@pytest.mark.parametrize("version", [1, 2, 3])
def test_binary_fixtures_of_every_version_still_read(thumbnail, version):
    """tests/fixtures/skt: samples/biped.obj at budget 7 as thumb_7.json and in each .skt version
    (version 1 has no cap depths). Every version reads to the JSON's thumbnail; a version-3 file
    is written back byte for byte (the format is frozen: a change needs version 4)."""
    with open(os.path.join(FIXTURES, "biped_7.json")) as f:
        ref = json.load(f)
    with open(os.path.join(FIXTURES, "biped_7_v%d.skt" % version), "rb") as f:
        data = f.read()
    back = thumbnail.thumbnail_from_binary(data)
    got = json.loads(back.to_json())
    if version == 1:
        for p in ref["parts"]:
            p.pop("caps", None)
    tol = (lambda p: _part_scale(p) / 256 + 1e-3) if version == 3 else (lambda p: 1e-3)
    _assert_close(ref, got, tol)
    again = thumbnail.thumbnail_to_binary(back)
    if version == 1:  # written back as version 2, with zero caps
        assert again[4] == 2 and thumbnail.thumbnail_to_binary(thumbnail.thumbnail_from_binary(again)) == again
    else:
        assert again == data


def test_two_runs_byte_identical(thumbnail):
    v, t, l = figure()
    a = thumbnail.shape_from_labels(v, t, l, 1.0)
    b = thumbnail.shape_from_labels(v, t, l, 1.0)
    assert a.to_json() == b.to_json()
    assert thumbnail.fit(a, 20).to_json() == thumbnail.fit(b, 20).to_json()


def test_readers_reject_bad_files(thumbnail, native, figure_shape, tmp_path):
    good = thumbnail.fit(figure_shape, 7).to_json()
    for bad in (good.replace('"version":1', '"version":2'), good.replace("skelform.thumbnail", "skelform.shape"),
                good[:50], "", "{}", good.replace('"radii":[', '"radii":["x",')):
        with pytest.raises(native.FormatError):
            thumbnail.thumbnail_from_json(bad)
    with pytest.raises(ValueError):  # FormatError is a ValueError
        thumbnail.shape_from_json(figure_shape.to_json().replace('"version":1', '"version":9'))
    with pytest.raises(native.FormatError):
        thumbnail.shape_from_json(b"\xff\xfe")
    with pytest.raises(OSError):
        thumbnail.read_shape(tmp_path / "missing.json")


def test_thumbnail_mesh_closed_and_outward(thumbnail, figure_shape):
    thumb = thumbnail.fit(figure_shape, 20)
    for quads in (False, True):
        m = thumbnail.thumbnail_mesh(thumb, n_seg=24, quads=quads)
        v, tri = m["vertices"], m["triangles"]
        faces = [list(f) for f in tri] + [list(f) for f in m["quads"]]
        edges = {}
        for f in faces:
            for i in range(len(f)):
                e = (int(f[i]), int(f[(i + 1) % len(f)]))
                edges[e] = edges.get(e, 0) + 1
        assert all(c == 1 for c in edges.values())
        assert all((b, a) in edges for a, b in edges)
        tris = np.vstack([tri] + ([m["quads"][:, [0, 1, 2]], m["quads"][:, [0, 2, 3]]] if quads else []))
        vol = np.einsum("ij,ij->i", v[tris[:, 0]], np.cross(v[tris[:, 1]], v[tris[:, 2]])).sum() / 6
        assert vol > 0
        assert m["triangle_part"].shape == (len(tri),)
        assert set(np.unique(m["triangle_part"])) == {0, 1, 2, 3, 4, 5}
        assert m["triangle_dcylinder"].max() == 19
        assert m["face_colors"].shape == (len(tri), 3) and m["face_colors"].dtype == np.uint8
        assert m["vertex_colors"].shape == v.shape
        assert tuple(m["face_colors"][np.argmax(m["triangle_part"] == 0)]) == (230, 25, 75)
    one = thumbnail.dcylinder_mesh((0, 0, 0, 2, 1), (5, 0, 0, 1, 1), n_seg=36)
    assert one["vertices"].shape == (74, 3)


def test_decomposition_to_thumbnail(thumbnail, api):
    path = os.path.join(SAMPLES, "biped.obj")
    if not os.path.exists(path):
        pytest.skip("samples/biped.obj missing")
    result = api.decompose_file(path, resolution=48)
    shape = thumbnail.shape_from_decomposition(result)
    assert shape.num_parts >= 1
    assert shape.num_parts <= result.num_parts
    assert abs(shape.voxel_size - result.voxel_size) <= 1e-4 * result.voxel_size
    thumb = thumbnail.fit(shape, 20)
    assert thumb.num_dcylinders <= 20
    assert len(thumb.parts) + len(thumb.dropped_parts) == shape.num_parts
    refit = thumbnail.fit(thumbnail.shape_from_json(shape.to_json()), 20)
    assert refit.to_json() == thumb.to_json()
