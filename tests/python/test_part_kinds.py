"""Parts on kinds of model whose boundaries run round one skeleton line or that hang on at two
ends (tests/python/part_kinds.py; docs/algorithms.md "Profile cuts", "Curved plates" and
"Stacked bodies"): each rule's test and its counter-test with the rule off. Decomposed at resolution 80 with the
default options."""

import re

import numpy as np
import pytest

import part_kinds
from skelform import api

_MESHES = {}


def _mesh(kind):
    if kind not in _MESHES:
        _MESHES[kind] = part_kinds.mesh(kind)
    return _MESHES[kind]


class Labels:
    def __init__(self, kind, **options):
        verts, faces, self.exact, self.names = _mesh(kind)
        p = verts[faces]
        self.area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        r = api.decompose(verts, faces, **options)
        self.ours = np.asarray(r.triangle_labels)
        self.num_parts = r.num_parts

    def part_of(self, index):
        """Our part covering most of exact part `index` (by area) and the share it covers."""
        sel = self.exact == index
        w = np.bincount(self.ours[sel], weights=self.area[sel])
        return int(np.argmax(w)), float(w.max() / w.sum())


@pytest.fixture(scope="module")
def labels():
    cache = {}

    def get(kind):
        if kind not in cache:
            cache[kind] = Labels(kind)
        return cache[kind]
    return get


def test_a_vase_s_neck_is_cut_from_its_body(labels):
    s = labels("vase")
    body, share = s.part_of(1)
    neck, neck_share = s.part_of(2)
    assert body != neck
    assert share > 0.9 and neck_share > 0.9


def test_without_profile_cuts_the_vase_is_one_part():
    # (the stacked-bodies rule off too: it cuts the foot off on its own)
    assert Labels("vase", profile_kink_deg=0.0, solid_waist_ratio=0.0).num_parts == 1


def test_a_bust_s_head_and_neck_are_cut_from_its_shoulders(labels):
    s = labels("bust")
    head, neck, shoulders = s.part_of(3)[0], s.part_of(2)[0], s.part_of(1)[0]
    assert len({head, neck, shoulders}) == 3
    assert s.part_of(3)[1] > 0.9


def test_without_profile_cuts_the_bust_is_one_part():
    s = Labels("bust", profile_kink_deg=0.0)
    assert s.part_of(3)[0] == s.part_of(1)[0]


def test_a_mushroom_is_its_cap_and_its_stalk(labels):
    s = labels("mushroom")
    assert s.num_parts == 2
    cap, cap_share = s.part_of(0)
    stalk, stalk_share = s.part_of(1)
    assert cap != stalk and cap_share > 0.95 and stalk_share > 0.9


def test_without_the_curved_plate_rule_the_cap_comes_in_pieces():
    s = Labels("mushroom", shell_thickness_ratio=0.0)
    assert s.part_of(0)[1] < 0.8


def test_a_cup_s_handle_attached_at_both_ends_is_one_part(labels):
    s = labels("cup")
    body, handle = s.part_of(0), s.part_of(1)
    assert s.num_parts == 2 and body[0] != handle[0]
    assert handle[1] > 0.9 and body[1] > 0.95


def test_a_wing_nut_s_wings_are_two_parts(labels):
    # Not yet asserted: that the hub is a part of its own (its ring comes in pieces, one of them
    # with a wing; docs/algorithms.md "Curved plates", what remains).
    # A wing's root piece goes to the hub: 0.83 and 0.87 of the wings' area at resolution 80
    # (0.94 each before the curved-plate rule's bend, which keeps root pieces that meet the wing
    # at an angle apart from it; docs/algorithms.md "Curved plates").
    s = labels("wing_nut")
    wings = {s.part_of(1)[0], s.part_of(2)[0]}
    assert len(wings) == 2
    assert min(s.part_of(1)[1], s.part_of(2)[1]) > 0.8


def test_a_flanged_shaft_s_flanges_and_bosses_are_parts(labels):
    s = labels("flanged_shaft")
    parts = [s.part_of(i)[0] for i in range(5)]
    assert len(set(parts[1:])) == 4 and parts[0] not in parts[1:]


def test_exact_parts_are_what_the_primitives_say():
    # The check of the check: every kind's exact labels cover every part it names.
    for kind in part_kinds.KINDS:
        _, faces, exact, names = _mesh(kind)
        assert len(faces) > 1000
        assert sorted(set(exact.tolist())) == list(range(len(names))), kind


@pytest.mark.parametrize("option, value, words", [
    ("profile_kink_deg", 200.0, "profile_kink_deg must be in [0, 180]"),
    ("profile_slope_svs", 0, "profile_slope_svs must be in [1, 1000]"),
    ("shell_thickness_ratio", float("nan"), "shell_thickness_ratio must be in [0, 10]"),
    ("shell_normal_angle_deg", 91.0, "shell_normal_angle_deg must be in [0, 90]"),
    ("shell_bend_deg", -1.0, "shell_bend_deg must be in [0, 90]"),
    ("solid_waist_ratio", 1.5, "solid_waist_ratio must be in [0, 1]"),
    ("solid_waist_body_roundness", -0.1, "solid_waist_body_roundness must be in [0, 1]"),
])
def test_bad_options_are_refused_with_their_range(option, value, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        Labels("cup", **{option: value})


def test_a_shoe_s_sole_and_upper_are_two_parts(labels):
    # The curved-plate rule's bend: the upper meets the sole at a crease along their contact.
    s = labels("shoe")
    (sole, sole_share), (upper, upper_share) = s.part_of(0), s.part_of(1)
    assert sole != upper and sole_share > 0.7 and upper_share > 0.7


def test_without_the_bend_rule_the_upper_joins_the_sole():
    s = Labels("shoe", shell_bend_deg=90.0)
    assert s.part_of(0)[0] == s.part_of(1)[0]


def test_a_vase_s_foot_is_cut_from_its_body(labels):
    # Stacked bodies: the foot's disc meets the body's round bottom at a waist.
    s = labels("vase")
    (foot, foot_share), (body, body_share) = s.part_of(0), s.part_of(1)
    assert foot != body and foot_share > 0.9 and body_share > 0.9


def test_without_the_stacked_bodies_rule_the_foot_stays_with_the_body():
    s = Labels("vase", solid_waist_ratio=0.0)
    assert s.part_of(0)[0] == s.part_of(1)[0]
