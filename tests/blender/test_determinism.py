"""The same input gives byte-identical PNG stills and .glb proxies, run after run: no metadata
stamps (date, render time) in the PNG text chunks, glTF normals that do not depend on thread
timing, and a .glb that does not depend on what the process rendered before."""

import os
import struct
import zlib

import numpy as np
import pytest

from conftest import BATCH_SCRIPT, run_batch
from fixture_meshes import write_obj


def png_chunk_types(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    types, pos = [], 8
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        assert struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])[0] == zlib.crc32(kind + body)
        types.append(kind.decode("ascii"))
        pos += 12 + length
    return types


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory, quad_mesh):
    """A small model through the batch twice, at a low resolution and a small still size. The
    second run writes the stills before the .glb files, so a .glb that depended on what the
    process had rendered before would differ."""
    verts, faces = quad_mesh
    d = tmp_path_factory.mktemp("det_inputs")
    write_obj(d / "legbox.obj", verts, faces)
    outs = []
    for formats in ("glb,png", "png,glb"):
        out = tmp_path_factory.mktemp("det_out")
        code, log = run_batch("--input", d, "--output", out, "--resolution", 32, "--render-size", 64,
                              "--budgets", "7,50", "--formats", formats)
        assert code == 0, log
        outs.append(out / "legbox")
    return outs


def test_png_and_glb_byte_identical_run_to_run(two_runs):
    a, b = two_runs
    names = sorted(n for n in os.listdir(a) if n.endswith((".png", ".glb")))
    assert names == ["parts.png", "thumb_50.glb", "thumb_50.png", "thumb_7.glb", "thumb_7.png"]
    differ = [n for n in names if (a / n).read_bytes() != (b / n).read_bytes()]
    assert not differ


def test_png_has_no_text_chunks(two_runs):
    for name in ("parts.png", "thumb_7.png"):
        types = png_chunk_types(two_runs[0] / name)
        assert not {"tEXt", "zTXt", "iTXt", "tIME"} & set(types), types


def test_proxy_glb_export_repeats_byte_identical(tmp_path, quad_mesh):
    """One proxy of more than 1024 faces (where Blender sums vertex normals on several threads)
    exported again and again in one process, with a still rendered in between: every .glb the same."""
    from skelform import api, thumbnail
    from skelform.blender import proxy
    from skelform.core import pipeline
    from skelform.core.mesh import MeshData

    verts, faces = quad_mesh
    mesh = MeshData(vertices=np.asarray(verts, dtype=np.float64),
                    face_offsets=np.arange(0, faces.size + 1, faces.shape[1], dtype=np.int32),
                    face_indices=np.asarray(faces, dtype=np.int32).ravel())
    result = api.decompose(mesh.vertices, (mesh.face_offsets, mesh.face_indices), resolution=32)
    thumb = thumbnail.fit(thumbnail.shape_from_decomposition(result), 50, tolerance=0)
    proxy_mesh = thumbnail.thumbnail_mesh(thumb, n_seg=pipeline.N_SEG, quads=True)
    assert len(proxy_mesh["quads"]) + len(proxy_mesh["triangles"]) > 1024
    blobs = set()
    for k in range(12):
        path = str(tmp_path / ("p%d.glb" % k))
        proxy.export_glb(path, "legbox.thumb_50", proxy_mesh)
        blobs.add(open(path, "rb").read())
        if k == 0:
            proxy.render_png(str(tmp_path / "p.png"), "legbox.thumb_50", proxy_mesh, mesh, 32)
    assert len(blobs) == 1


def test_exported_normals_are_auto_smooths(tmp_path, quad_mesh, monkeypatch):
    """The fixed-order normals give the same geometry as Blender's own auto smooth at the
    proxies' sharp angle: cap rims stay split (same vertex count), every normal equal. Zero
    custom normals ("automatic") had smoothed the rims over."""
    import sys
    from skelform import api, thumbnail
    from skelform.blender import proxy
    from skelform.core import pipeline

    sys.path.insert(0, os.path.join(os.path.dirname(BATCH_SCRIPT)))
    import output_compare  # noqa: PLC0415 - scripts/ is not a package

    verts, faces = quad_mesh
    result = api.decompose(np.asarray(verts, dtype=np.float64),
                           (np.arange(0, faces.size + 1, faces.shape[1], dtype=np.int32),
                            np.asarray(faces, dtype=np.int32).ravel()), resolution=32)
    thumb = thumbnail.fit(thumbnail.shape_from_decomposition(result), 20, tolerance=0)
    proxy_mesh = thumbnail.thumbnail_mesh(thumb, n_seg=pipeline.N_SEG)
    ours = str(tmp_path / "ours.glb")
    proxy.export_glb(ours, "legbox.thumb_20", proxy_mesh)
    monkeypatch.setattr(proxy, "_deterministic_normals", lambda me: None)
    blender = str(tmp_path / "blender.glb")
    proxy.export_glb(blender, "legbox.thumb_20", proxy_mesh)
    assert output_compare.compare_glb(ours, blender, atol=1e-4) == []
