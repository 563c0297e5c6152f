"""Marker sets: the JSON file's rules, the shipped layout, the naming convention, the check that
names every missing or unmapped marker."""

from __future__ import annotations

import json

import pytest

from laughsynth.capture.markerset import (
    default_markerset,
    markerset_for,
    match_markers,
    naming_markerset,
    read_markerset,
)
from laughsynth.capture.points import FEATURE_POINTS
from laughsynth.errors import InputError

GOOD = {
    "name": "lab",
    "head": ["FH", "NB", "LT", "RT"],
    "points": {"CHIN": "2.1", "LM": "8.3", "RM": "FP8_4", "UL": " 8.1 "},
    "inner_lips_from_outer": True,
    "face_distances_m": {"ES0": 0.063},
    "neutral_frame": 3,
    "lowpass_hz": 12,
}


def write(tmp_path, data, text=None):
    path = tmp_path / "set.json"
    path.write_text(text if text is not None else json.dumps(data))
    return path


def test_a_marker_set_file_reads_every_field(tmp_path):
    ms = read_markerset(write(tmp_path, GOOD))
    assert ms.points == {"CHIN": "2.1", "LM": "8.3", "RM": "8.4", "UL": "8.1"}
    assert ms.head == ("FH", "NB", "LT", "RT")
    assert ms.inner_lips_from_outer is True
    assert ms.face_distances_m == {"ES0": 0.063}
    assert ms.neutral_frame == 3 and ms.lowpass_hz == 12.0


@pytest.mark.parametrize("change, problem", [
    ({"colour": "red"}, "unknown key 'colour'"),
    ({"head": ["A", "B"]}, "at least 3"),
    ({"head": ["A", "B", "A"]}, "appears twice"),
    ({"head": "A,B,C"}, "list of marker names"),
    ({"points": {"CHIN": "2.20"}}, "not an MPEG-4 feature point"),
    ({"points": {"CHIN": 2.1}}, "not an MPEG-4 feature point"),
    ({"points": {"A": "2.1", "B": "2.1"}}, "given to both 'A' and 'B'"),
    ({"points": {}}, "'points' must be"),
    ({"inner_lips_from_outer": "yes"}, "true or false"),
    ({"face_distances_m": {"EW0": 0.05}}, "not one of"),
    ({"face_distances_m": {"ES0": 64}}, "ES0"),
    ({"neutral_frame": -1}, "neutral_frame"),
    ({"neutral_frame": 1.5}, "neutral_frame"),
    ({"lowpass_hz": True}, "lowpass_hz"),
])
def test_bad_marker_sets_are_one_line_errors(tmp_path, change, problem):
    path = write(tmp_path, {**GOOD, **change})
    with pytest.raises(InputError) as info:
        read_markerset(path)
    assert problem in str(info.value) and str(path) in str(info.value)


@pytest.mark.parametrize("text, problem", [
    ('{"head": ["A", "B", "C"], "head": ["D"], "points": {"X": "2.1"}}', "appears twice"),
    ('{"head": ["A", "B", "C"], "points": {"X": "2.1"}, "lowpass_hz": NaN}', "NaN"),
    ('[1, 2]', "JSON object"),
    ('{"head": ', "not JSON"),
    ('[' * 100000 + ']' * 100000, "not"),
    ('{"neutral_frame": ' + '9' * 5000 + '}', "not a marker set"),
])
def test_malformed_json(tmp_path, text, problem):
    with pytest.raises(InputError, match=problem):
        read_markerset(write(tmp_path, None, text))


def test_the_shipped_layout():
    ms = default_markerset()
    assert len(ms.head) >= 3
    assert set(ms.points.values()) <= set(FEATURE_POINTS)
    # the lip corners, chin, brows, eyelids and cheeks of the issue are all in it
    for point in ("2.1", "8.3", "8.4", "8.1", "8.2", "4.1", "4.2", "4.3", "4.4", "4.5", "4.6",
                  "3.1", "3.2", "3.3", "3.4", "5.1", "5.2", "5.3", "5.4"):
        assert point in ms.points.values(), point


def test_names_after_their_feature_point_need_no_marker_set():
    ms = naming_markerset(["FP2.1", "fp8_3", "Subj:FP8.4", "HEAD1", "head2", "HEAD3", "FP99.1",
                           "LSHO"])
    assert ms.points == {"FP2.1": "2.1", "fp8_3": "8.3", "Subj:FP8.4": "8.4"}
    assert ms.head == ("HEAD1", "head2", "HEAD3")
    assert naming_markerset(["CHIN", "LSHO"]) is None
    assert markerset_for(["CHIN", "LSHO"]).name == default_markerset().name
    with pytest.raises(InputError, match="both name feature point 2.1"):
        naming_markerset(["FP2.1", "FP2_1"])


def test_the_check_names_every_missing_and_unmapped_marker():
    ms = read_markerset_dict({"head": ["FH", "NB", "LT", "RT"],
                              "points": {"CHIN": "2.1", "LM": "8.3", "RM": "8.4"}})
    names = ["Kim:fh", "NB", "LT", "RT", "chin", "LM", "RSHO", "LSHO"]
    match = match_markers(ms, names)
    assert match.head == {"FH": 0, "NB": 1, "LT": 2, "RT": 3}
    assert match.points == {"2.1": 4, "8.3": 5}
    assert [m for m, _ in match.missing] == ["RM"]
    assert match.unmapped == ("RSHO", "LSHO")
    text = " ".join(match.lines())
    assert "RM (FP 8.4, outer lip corner, right)" in text and "RSHO, LSHO" in text


def test_too_few_head_markers_names_the_missing_ones():
    ms = read_markerset_dict({"head": ["FH", "NB", "LT"], "points": {"CHIN": "2.1"}})
    with pytest.raises(InputError) as info:
        match_markers(ms, ["FH", "CHIN"], "take.c3d")
    assert "NB (head)" in str(info.value) and "LT (head)" in str(info.value)
    assert str(info.value).startswith("take.c3d: ")


def read_markerset_dict(data):
    from laughsynth.capture.markerset import markerset_from_dict

    return markerset_from_dict(data)
