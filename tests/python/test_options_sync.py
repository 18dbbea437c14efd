"""Every field of the core's option structs is bound in Python (and nothing else), and every bound
option struct's docstrings are the header comments (scripts/gen_docstrings.py)."""
import os
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "scripts"))
import gen_docstrings  # noqa: E402

# Every option struct the module binds, Python name -> header struct (a new one must be added here
# and to gen_docstrings.OPTION_STRUCTS). The sketch's FitOptions is bound as CurveFitOptions
# (thumbnail fitting has options of its own).
BOUND = {name: name for name in ("VoxelizeOptions", "ThinningOptions", "SkeletonGraphOptions", "RefineOptions",
                                 "SurfaceRadiiOptions", "DecompositionOptions", "DecomposeOptions", "MeasureOptions",
                                 "ThumbnailFitOptions", "StrokeRefineOptions", "MappingOptions", "ElementOptions",
                                 "SketchOptions")}
BOUND["CurveFitOptions"] = "FitOptions"
# Bound as a plain class (a constructor and three attributes), documented from its header too.
DOCUMENTED = ["MirrorRequest"]
# Nested option structs bound flat on their owner: (member, struct, Python prefix of its fields).
FLAT_SECTIONS = {
    "DecompositionOptions": [("cut_justification", "CutJustificationOptions", ""),
                             ("plate_waist", "PlateWaistOptions", "plate_waist_"),
                             ("solid_waist", "SolidWaistOptions", "solid_waist_")],
}


def header_fields(struct):
    """Member names of `struct Name { ... };` from the headers, in declaration order."""
    return [f for f, _ in gen_docstrings.option_struct(struct).fields]


def python_fields(struct):
    """The `_fields` the binding must give: the header's members, the flat sections' members
    (prefixed) after the struct's own."""
    sections = FLAT_SECTIONS.get(struct, [])
    members = [f for f in header_fields(struct) if f not in {m for m, _, _ in sections}]
    for member, nested, prefix in sections:
        assert member in header_fields(struct), "%s has no member %s" % (struct, member)
        members += [prefix + f for f in header_fields(nested)]
    return members


@pytest.mark.parametrize("name", sorted(BOUND))
def test_fields_in_sync(native, name):
    assert list(getattr(native, name)._fields) == python_fields(BOUND[name])


@pytest.mark.parametrize("name", sorted(BOUND))
def test_docstrings_are_the_header_comments(native, name):
    cls, struct = getattr(native, name), BOUND[name]
    docs = dict(gen_docstrings.option_struct(struct).fields)
    for member, nested, prefix in FLAT_SECTIONS.get(struct, []):
        docs.update((prefix + f, d) for f, d in gen_docstrings.option_struct(nested).fields)
    assert cls.__doc__ == gen_docstrings.option_struct(struct).doc
    for name in cls._fields:
        assert getattr(cls, name).__doc__ == docs[name], name


@pytest.mark.parametrize("struct", DOCUMENTED)
def test_plain_class_docstrings_are_the_header_comments(native, struct):
    s = gen_docstrings.option_struct(struct)
    cls = getattr(native, struct)
    assert cls.__doc__ == s.doc
    for field, doc in s.fields:
        assert getattr(cls, field).__doc__ == doc, field


def test_every_bound_struct_is_generated():
    generated = {name for name, _ in gen_docstrings.OPTION_STRUCTS}
    nested = {s for sections in FLAT_SECTIONS.values() for _, s, _ in sections}
    assert generated == set(BOUND.values()) | nested | set(DOCUMENTED)


def test_flat_section_fields_reach_the_nested_struct(native):
    o = native.DecompositionOptions(cut_radius_ratio=0.5, plate_waist_ratio=0.0, plate_waist_min_voxels=10)
    assert (o.cut_radius_ratio, o.plate_waist_ratio, o.plate_waist_min_voxels) == (0.5, 0.0, 10)
    assert o.copy() == o
    assert native.DecompositionOptions() != o
    assert "plate_waist_ratio=0.0" in repr(o)


def test_thumbnail_fit_options_defaults_are_the_functions(native):
    import inspect
    o = native.ThumbnailFitOptions()
    assert o.merge_into_parents is True and o.ring_radii == native.RingRadii.least_squares
    doc = native.fit_thumbnail.__doc__
    assert "merge_into_parents: bool = True" in doc and "tolerance: float = 0.0001" in doc
    assert inspect.isclass(native.MeasureOptions) and native.MeasureOptions().seed == 20110601


def test_sketch_option_help_is_the_header_comments(sketch):
    """skelform.sketch.option_help() (keyword -> field doc) reads the generated docstrings."""
    help_ = sketch.option_help()
    assert help_["knot_ratio"] == dict(gen_docstrings.option_struct("StrokeRefineOptions").fields)["knot_ratio"]
    assert help_["fit"] == dict(gen_docstrings.option_struct("FitOptions").fields)["method"]
    assert help_["part_tree"].startswith("Automatic part tree")


def test_a_struct_declared_twice_is_refused(tmp_path, monkeypatch):
    for family in ("a", "b"):
        (tmp_path / family).mkdir()
        (tmp_path / family / "x.h").write_text("// X.\nstruct X {\n  int a = 0;  // a\n};\n", encoding="utf-8")
    monkeypatch.setattr(gen_docstrings, "HEADERS", str(tmp_path))
    with pytest.raises(SystemExit, match="declared in"):
        gen_docstrings.option_struct("X")


def test_parser_reads_trailing_continued_and_preceding_comments():
    text = ("// The class.\nstruct X {\n  // Above a, two\n  // lines.\n  int a = 1;\n"
            "  double b = 2.0;  // trailing of b\n                   // continued\n"
            "  // A heading, not b's or c's\n  bool c = true;  // c itself\n  void f();\n};\n")
    doc, fields = gen_docstrings.parse_struct(text, "X")
    assert doc == "The class."
    assert fields == [("a", "Above a, two lines."), ("b", "trailing of b continued"), ("c", "c itself")]


def test_checked_in_docstrings_are_up_to_date():
    """native/python/docstrings.h is what the generator writes from the headers as they are."""
    assert gen_docstrings.main(["--check"]) == 0, \
        "run /usr/bin/python3 scripts/gen_docstrings.py and commit native/python/docstrings.h"


@pytest.mark.parametrize("text", ["cells along the longest side",  # Pipeline A (VoxelizeOptions)
                                  "the largest loop cut out"])     # Pipeline B (StrokeRefineOptions)
def test_check_fails_on_a_stale_file(tmp_path, monkeypatch, text):
    current = open(gen_docstrings.TARGET, encoding="utf-8").read()
    assert text in current
    stale = current.replace(text, text.upper())
    path = tmp_path / "docstrings.h"
    path.write_text(stale, encoding="utf-8")
    monkeypatch.setattr(gen_docstrings, "TARGET", str(path))
    assert gen_docstrings.main(["--check"]) == 1
