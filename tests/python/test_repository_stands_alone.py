"""Comments and docstrings of the code cite the dissertation or the repository's own docs, never
notes kept outside the repository (the test data under ../shared/data is the one outside path)."""

import os
import re

from conftest import ROOT

FOLDERS = ("addon", "scripts", os.path.join("tests", "python"), os.path.join("tests", "blender"))
SUFFIXES = (".py", ".sh", ".md")
OUTSIDE = re.compile(r"BLENDER_NOTES|ALGORITHM_NOTES|SKETCH_NOTES|SPEC\.md|\bSPEC\b|STYLE\.md|"
                     r"shared/(?!data)|\bissue \d+|\bissue #\d+")


def test_no_references_outside_the_repository():
    this = os.path.abspath(__file__)
    hits = []
    for folder in FOLDERS:
        for root, dirs, files in os.walk(os.path.join(ROOT, folder)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            for name in files:
                path = os.path.join(root, name)
                if not name.endswith(SUFFIXES) or os.path.abspath(path) == this:
                    continue
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        if OUTSIDE.search(line):
                            hits.append(f"{os.path.relpath(path, ROOT)}:{number}: {line.strip()}")
    assert not hits, "cite docs/ or the dissertation instead:\n" + "\n".join(hits)
