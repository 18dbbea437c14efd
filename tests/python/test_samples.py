"""The bundled samples (samples/*.obj) are what scripts/make_samples.py generates, and each is
a closed, outward-oriented, single-component mesh that the native reader accepts."""

import importlib.util
import os

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NAMES = ["biped", "quadruped", "hand", "table"]


@pytest.fixture(scope="module")
def make_samples():
    spec = importlib.util.spec_from_file_location("make_samples", os.path.join(ROOT, "scripts", "make_samples.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_committed_samples_match_the_generator(make_samples):
    assert make_samples.main(["--check", "--output", os.path.join(ROOT, "samples")]) == 0


@pytest.mark.parametrize("name", NAMES)
def test_sample_is_closed_and_readable(make_samples, name):
    from skelform import api

    path = os.path.join(ROOT, "samples", name + ".obj")
    v, off, idx = api.read_mesh(path)
    sizes = np.diff(off)
    assert (sizes == sizes[0]).all()  # all triangles, or all quads (the table)
    make_samples.check_closed(np.asarray(v), np.asarray(idx).reshape(-1, sizes[0]))
    assert os.path.getsize(path) < 300 * 1024


def test_notice_file_says_generated():
    text = open(os.path.join(ROOT, "samples", "NOTICE")).read()
    assert "make_samples.py" in text and all(n in text for n in NAMES)
