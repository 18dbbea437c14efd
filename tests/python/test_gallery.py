"""addon/skelform/batch/gallery.py (bpy-free): DIR/index.html + gallery_data.js from the report
records; hostile names escaped everywhere; .skt preferred, JSON as the fallback. The page itself
is tested in headless Chromium by tests/web/ (node --test tests/web/)."""

import base64
import json
import os
import types

from skelform import thumbnail
from skelform.batch import gallery

HOSTILE = "<img src=x onerror=alert(1)>\"&'<script>\u2028"  # no '/': not in a file name


def _model_dir(tmp_path, api, name, formats=("skt", "json")):
    v, fo, fi = api.read_mesh(os.path.join(os.path.dirname(__file__), "..", "..", "samples", "table.obj"))
    result = api.decompose(v, (fo, fi), resolution=32)
    shape = thumbnail.shape_from_decomposition(result)
    folder = tmp_path / name
    folder.mkdir()
    (folder / "thumb_20.png").write_bytes(b"not really a png")
    for b, t in thumbnail.fit_budgets(shape, (7, 20)).items():
        for ext in formats:
            thumbnail.write_thumbnail(t, str(folder / ("thumb_%d.%s" % (b, ext))))
    return {"name": name, "input": "/x/" + name + ".obj", "error": None, "parts": result.num_parts, "faces": 86,
            "descriptor_bytes": {"7": 1, "20": 2}, "descriptor_binary_bytes": {"7": 3, "20": 4}}


def test_gallery_escapes_names_and_prefers_skt(tmp_path, api):
    recs = [_model_dir(tmp_path, api, HOSTILE), _model_dir(tmp_path, api, "plain", formats=("json",)),
            {"name": "failed", "error": "read: bad", "input": "/x/failed.obj"}]
    opts = types.SimpleNamespace(budgets=(7, 20), up_axis="auto")
    path = gallery.write_gallery(str(tmp_path), recs, opts)
    page = open(path, encoding="utf-8").read()
    assert "<img src=x" not in page and "<script>\u2028" not in page
    assert "&lt;img src=x onerror=alert(1)&gt;&quot;&amp;&#x27;" in page
    assert "%3Cimg%20src%3Dx" in page  # the still's URL is percent-encoded
    data = open(tmp_path / "gallery_data.js", encoding="utf-8").read()
    assert data.startswith("window.SKELFORM_GALLERY=") and data.endswith(";\n")
    for bad in ("<", ">", "&", "\u2028"):
        assert bad not in data
    doc = json.loads(data[len("window.SKELFORM_GALLERY="):-2])
    assert doc["format"] == "skelform.gallery" and doc["budgets"] == [7, 20]
    assert [m["name"] for m in doc["models"]] == [HOSTILE, "plain"]  # failed models are left out
    hostile, plain = doc["models"]
    assert hostile["up"] == "y" and set(hostile["descriptors"]) == {"7", "20"}
    raw = base64.b64decode(hostile["descriptors"]["20"]["skt"])
    assert raw[:4] == b"SKTH" and raw == open(tmp_path / HOSTILE / "thumb_20.skt", "rb").read()
    assert "json" not in hostile["descriptors"]["20"]
    assert plain["descriptors"]["7"]["json"]["format"] == "skelform.thumbnail"
    assert os.path.getsize(tmp_path / "gallery.js") > 0


def test_no_thumbnails_no_gallery(tmp_path):
    assert gallery.write_gallery(str(tmp_path), [{"name": "a", "error": None}]) is None
    assert not os.path.exists(tmp_path / "index.html")


def test_missing_bundle_leaves_a_notice(tmp_path, monkeypatch):
    monkeypatch.setattr(gallery, "find_bundle", lambda: None)
    gallery.write_gallery_files(str(tmp_path), [7], [{"name": "m", "dir": "m", "stills": {"7": "thumb_7.png"},
                                                      "descriptors": {}}])
    assert "setup_web.sh" in open(tmp_path / "gallery.js").read()


def test_broken_json_leaves_that_budget_out(tmp_path, api):
    rec = _model_dir(tmp_path, api, "m", formats=("json",))
    (tmp_path / "m" / "thumb_7.json").write_text("{not json")
    budgets, models = gallery.collect_models(str(tmp_path), [rec], types.SimpleNamespace(budgets=(7, 20), up_axis="z"))
    assert set(models[0]["descriptors"]) == {"20"} and models[0]["up"] == "z"
