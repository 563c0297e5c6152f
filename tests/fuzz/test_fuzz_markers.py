"""Fuzz the marker readers (C3D, TRC, CSV/TSV), the marker-set reader and the retargeting:
near-valid files with extreme numbers and broken structure, mutated bytes, random text, and
marker positions of any shape.

Only :class:`InputError` may escape, with a one-line message naming the file; what reads has
positions in metres within the documented bound (or NaN), a rate within the bounds, and
retargeting gives finite FAPs.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from laughsynth.capture.markerset import read_markerset
from laughsynth.capture.retargeting import retarget
from laughsynth.errors import InputError
from laughsynth.io.markers import (
    MAX_ABS_METRES,
    MAX_CAPTURE_FPS,
    MIN_CAPTURE_FPS,
    MarkerTrajectories,
    read_markers,
)

c3d = pytest.importorskip("c3d")

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(-1e4, 1e4).map(lambda v: f"{v:.4f}"),
    st.integers(-(10**30), 10**30).map(str),
    st.sampled_from(["1e-300", "-0", "nan", "NaN", "inf", "-inf", "1e309", "9" * 5000, "", "x",
                     "1_0", "0x10", ".5", "5.", '"3"', "0"]),
)


def check_read(path) -> None:
    try:
        markers = read_markers(path)
    except InputError as error:
        message = str(error)
        assert path.name in message and "\n" not in message
        event("InputError")
        return
    event("read")
    assert MIN_CAPTURE_FPS <= markers.fps <= MAX_CAPTURE_FPS
    assert markers.positions.shape == (markers.n_frames, len(markers.names), 3)
    finite = markers.positions[~np.isnan(markers.positions)]
    assert np.all(np.abs(finite) <= MAX_ABS_METRES)


def _mutate(draw, lines: list[str]) -> list[str]:
    for _ in range(draw(st.integers(0, 2)) if lines else 0):  # drop or duplicate a line
        if not lines:
            break
        index = draw(st.integers(0, len(lines) - 1))
        if draw(st.booleans()):
            del lines[index]
        else:
            lines.insert(index, lines[index])
    return lines


@st.composite
def table_text(draw):
    delimiter = draw(st.sampled_from([",", "\t", ";"]))
    n_markers = draw(st.integers(1, 3))
    lead = draw(st.sampled_from([["time"], ["frame"], ["frame", "time"], ["t"], ["stamp"]]))
    names = [draw(st.sampled_from(["A", "B", "A", "fp2.1", "x y", ""])) for _ in range(n_markers)]
    axes = draw(st.sampled_from(["_x _y _z", ":X :Y :Z", ".x .y .z", "_x _z _y", "_x _y"]))
    header = lead + [f"{n}{a}" for n in names for a in axes.split()]
    comments = draw(st.lists(st.sampled_from(["# units: mm", "# units: m", "# units: parsec",
                                              "# fps: 100", "# fps: 0", "# fps: 1e9",
                                              "# fps: x", "# note"]), max_size=2))
    rows = []
    for k in range(draw(st.integers(0, 5))):
        stamps = [draw(st.one_of(st.just(str(k)), st.just(f"{k / 100:.2f}"), NUMBERS))
                  for _ in lead]
        values = [draw(NUMBERS) if draw(st.integers(0, 5)) == 0 else "1.5"
                  for _ in range(3 * n_markers + draw(st.integers(-1, 1)))]
        rows.append(delimiter.join(stamps + values))
    return "\n".join(_mutate(draw, comments + [delimiter.join(header)] + rows)) + "\n"


@given(text=table_text(), suffix=st.sampled_from([".csv", ".tsv", ".txt"]))
def test_near_valid_tables(tmp_path, text, suffix):
    path = tmp_path / f"fuzz{suffix}"
    path.write_text(text)
    check_read(path)


@st.composite
def trc_text(draw):
    names = [draw(st.sampled_from(["CHIN", "FOREHEAD", "CHIN", ""])) for _ in range(2)]
    rate = draw(st.one_of(st.just("100"), NUMBERS))
    unit = draw(st.sampled_from(["mm", "m", "cm", "in", ""]))
    declared = draw(st.one_of(st.just(str(len(names))), NUMBERS))
    lines = ["PathFileType\t4\t(X/Y/Z)\tfuzz.trc",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits",
             f"{rate}\t{rate}\t3\t{declared}\t{unit}",
             "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
             "\t\tX1\tY1\tZ1\tX2\tY2\tZ2", ""]
    for k in range(draw(st.integers(0, 4))):
        cells = [draw(st.one_of(st.just(str(k + 1)), NUMBERS)),
                 draw(st.one_of(st.just(f"{k / 100:.3f}"), NUMBERS))]
        cells += [draw(NUMBERS) if draw(st.integers(0, 4)) == 0 else "2.5"
                  for _ in range(draw(st.sampled_from([6, 6, 3, 7, 9])))]
        lines.append("\t".join(cells))
    return "\n".join(_mutate(draw, lines)) + "\n"


@given(text=trc_text())
def test_near_valid_trc(tmp_path, text):
    path = tmp_path / "fuzz.trc"
    path.write_text(text)
    check_read(path)


@given(data=st.binary(max_size=1024), suffix=st.sampled_from([".trc", ".csv", ".c3d"]))
def test_random_bytes(tmp_path, data, suffix):
    path = tmp_path / f"fuzz{suffix}"
    path.write_bytes(data)
    check_read(path)


def _c3d_bytes() -> bytes:
    import io

    writer = c3d.Writer(point_rate=100.0)
    writer.set_point_labels(["CHIN", "LFHD", "RFHD"])
    frames = []
    for k in range(30):
        points = np.zeros((3, 5), np.float32)
        points[:, :3] = [[0, -80 + np.sin(k / 3), 1500], [40, 0, 1600], [-40, 0, 1600]]
        frames.append((points, np.zeros((0, 0), np.float32)))
    writer.add_frames(frames)
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer.write(buffer)
    return buffer.getvalue()


SEED = _c3d_bytes()


@st.composite
def mutated_c3d(draw):
    data = bytearray(SEED)
    region = draw(st.sampled_from([(0, 512), (512, 1024), (1024, len(data)), (0, len(data))]))
    for _ in range(draw(st.integers(1, 10))):
        position = draw(st.integers(region[0], region[1] - 1))
        if draw(st.booleans()):
            data[position] = draw(st.integers(0, 255))
        else:  # a 16- or 32-bit field set to an extreme
            size = draw(st.sampled_from([2, 4]))
            value = draw(st.sampled_from([0, 1, 2**(8 * size) - 1, 2**(8 * size - 1)]))
            data[position:position + size] = value.to_bytes(size, "little")
    cut = draw(st.one_of(st.none(), st.integers(0, len(data))))
    return bytes(data[:cut] if cut is not None else data)


@given(data=mutated_c3d())
def test_mutated_c3d(tmp_path, data):
    path = tmp_path / "fuzz.c3d"
    path.write_bytes(data)
    check_read(path)


JSON_VALUES = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-(10**20), 10**20),
              st.floats(allow_nan=False), st.text(max_size=8),
              st.sampled_from(["2.1", "FP8_3", "8.3", "HEAD1", "ES0", "99.9"])),
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(st.text(max_size=6), children, max_size=4)),
    max_leaves=12)


@st.composite
def markerset_text(draw):
    data = {"head": ["A", "B", "C"], "points": {"X": "2.1", "Y": "8.3"}}
    for key in draw(st.lists(st.sampled_from(["name", "head", "points", "inner_lips_from_outer",
                                              "face_distances_m", "neutral_frame",
                                              "lowpass_hz", "extra"]), max_size=3)):
        data[key] = draw(JSON_VALUES)
    text = json.dumps(data)
    if draw(st.integers(0, 4)) == 0:  # break the text itself
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["", "NaN", "}", '"', "[[[", "1e999"]))
    return text


@given(text=markerset_text())
def test_marker_sets(tmp_path, text):
    path = tmp_path / "fuzz.json"
    path.write_text(text)
    try:
        read_markerset(path)
    except InputError as error:
        assert path.name in str(error) and "\n" not in str(error)
        event("InputError")
        return
    event("read")


NAMES = ("FP2.1", "FP8.3", "FP8.4", "FP3.1", "FP3.3", "FP9.3", "HEAD1", "HEAD2", "HEAD3")


@given(data=st.data())
def test_retargeting_any_positions(data):
    n_frames = data.draw(st.integers(2, 6))
    names = data.draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=9, unique=True))
    value = st.one_of(st.floats(-2.0, 2.0), st.just(float("nan")), st.just(0.0),
                      st.sampled_from([1e-12, 1.0, 0.05]))
    positions = np.array(data.draw(st.lists(value, min_size=n_frames * len(names) * 3,
                                            max_size=n_frames * len(names) * 3)))
    markers = MarkerTrajectories(tuple(names), 25.0, positions.reshape(n_frames, len(names), 3))
    try:
        result = retarget(markers, neutral_frame=data.draw(st.one_of(st.none(),
                                                                     st.integers(0, 7))),
                          up=data.draw(st.sampled_from(["auto", "+z", "-y"])))
    except InputError as error:
        assert "\n" not in str(error)
        event("InputError")
        return
    event("retargeted")
    assert np.all(np.isfinite(result.values))


def _face_capture():
    from laughsynth.synthetic.face_markers import MOVES, face_marker_trajectories

    ids = sorted(MOVES) + [48, 49, 50]
    t = np.arange(12) / 25
    values = np.outer(np.sin(2 * np.pi * t), np.linspace(10, 300, len(ids)))
    return face_marker_trajectories(ids, values, 25.0, noise_m=0.0, short_gap_rate_hz=0.0,
                                    seed=0).markers


FACE = _face_capture()


@given(data=st.data())
def test_retargeting_a_damaged_face(data):
    positions = FACE.positions.copy()
    n_frames, n_markers = positions.shape[:2]
    for _ in range(data.draw(st.integers(0, 12))):
        frame = data.draw(st.integers(0, n_frames - 1))
        marker = data.draw(st.integers(0, n_markers - 1))
        damage = data.draw(st.sampled_from(["nan", "zero", "far", "copy", "column"]))
        if damage == "nan":
            positions[frame, marker] = np.nan
        elif damage == "zero":
            positions[frame:, marker] = 0.0
        elif damage == "far":
            positions[frame, marker] += data.draw(st.sampled_from([1e3, -1e-9, 0.05]))
        elif damage == "copy":
            positions[:, marker] = positions[:, data.draw(st.integers(0, n_markers - 1))]
        else:
            positions[:, marker] = np.nan
    markers = MarkerTrajectories(FACE.names, 25.0, positions)
    try:
        result = retarget(markers, neutral_frame=data.draw(st.one_of(st.none(),
                                                                     st.integers(0, 14))),
                          max_gap_s=data.draw(st.sampled_from([0.0, 0.1, 1.0])),
                          lowpass_hz=data.draw(st.sampled_from([None, 5.0, 12.4])))
    except InputError as error:
        assert "\n" not in str(error)
        event("InputError")
        return
    event("retargeted")
    assert np.all(np.isfinite(result.values))
    assert np.all(np.isfinite(result.animation_file().values))
