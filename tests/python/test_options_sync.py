"""Every field of the core's option structs is bound in Python (and nothing else)."""
import os
import re

import pytest

from conftest import ROOT

HEADERS = os.path.join(ROOT, "native", "include", "skelform")
BOUND = ["VoxelizeOptions", "ThinningOptions", "SkeletonGraphOptions", "RefineOptions", "SurfaceRadiiOptions",
         "DecompositionOptions", "DecomposeOptions"]


def header_fields(struct):
    """Member names of `struct Name { ... };` from the headers (simple declarations only)."""
    paths = sorted(os.path.join(d, f) for d, _, files in os.walk(HEADERS) for f in files if f.endswith(".h"))
    for path in paths:
        text = open(path, encoding="utf-8").read()
        m = re.search(r"struct\s+%s\s*\{(.*?)\n\};" % struct, text, re.S)
        if not m:
            continue
        body = re.sub(r"//[^\n]*", "", m.group(1))
        fields = []
        for decl in body.split(";"):
            decl = decl.strip()
            decl = decl.split("=")[0].split("{")[0].strip()  # drop initialisers
            if not decl or "(" in decl or decl.startswith(("static", "using", "friend")):
                continue  # member functions, aliases
            fields.append(re.findall(r"[A-Za-z_]\w*", decl)[-1])
        return fields
    pytest.fail("struct %s not found in %s" % (struct, HEADERS))


@pytest.mark.parametrize("struct", BOUND)
def test_fields_in_sync(native, struct):
    assert list(getattr(native, struct)._fields) == header_fields(struct)
