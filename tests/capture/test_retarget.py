"""Retargeting: SPEC §9's signs on markers moved by hand, and round trips through the synthetic
capture of the documented neutral face (its own table, not the retargeting's)."""

from __future__ import annotations

import numpy as np
import pytest

from laughsynth.capture import retarget
from laughsynth.capture.markerset import default_markerset, markerset_from_dict
from laughsynth.errors import InputError
from laughsynth.io.markers import MarkerTrajectories
from laughsynth.io.mpeg4 import read_fap
from laughsynth.parameters import BROW_FAPS, CHEEK_FAPS, EYELID_FAPS, LIP_JAW_FAPS
from laughsynth.synthetic.face_markers import (
    FACE_DISTANCES_M,
    MOVES,
    NEUTRAL_POINTS,
    face_marker_trajectories,
)

# -- SPEC §9's signs on a face moved by hand ----------------------------------------------------
# Head frame -> lab: the face looks along the lab's -y, the lab's +z is up, so the character's
# left (up x forward) is the lab's +x.
LAB = np.column_stack([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
ORIGIN = np.array([0.2, 1.0, 1.3])
HAND = {
    "FP2.1": (0, -0.068, 0.092), "FP2.2": (0, -0.022, 0.110), "FP8.3": (0.026, -0.022, 0.095),
    "FP8.4": (-0.026, -0.022, 0.095), "FP3.1": (0.032, 0.0455, 0.09),
    "FP3.3": (0.032, 0.0345, 0.09), "FP3.2": (-0.032, 0.0455, 0.09),
    "FP3.4": (-0.032, 0.0345, 0.09), "FP9.3": (0, 0, 0.130), "HEAD1": (0, 0.09, 0.1),
    "HEAD2": (0, 0.046, 0.102), "HEAD3": (0.068, 0.045, 0.05), "HEAD4": (-0.068, 0.045, 0.05),
}


def rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def hand_capture(frames):
    """Frames of head-frame points (dicts) placed in the lab."""
    names = tuple(HAND)
    lab = [[LAB @ np.asarray(frame[n], float) + ORIGIN for n in names] for frame in frames]
    return MarkerTrajectories(names, 100.0, np.array(lab))


def moved(**offsets):
    frame = {n: np.array(p, float) for n, p in HAND.items()}
    for name, delta in offsets.items():
        frame[name] = frame[name] + np.asarray(delta)
    return frame


def turned(rotation):
    return {n: rotation @ np.array(p, float) for n, p in HAND.items()}


def test_spec_signs_of_the_jaw_and_the_lip_corners():
    neutral = moved()
    frames = [neutral, moved(**{"FP2.1": (0, -0.005, 0)}),            # chin 5 mm down
              moved(**{"FP8.3": (0.002, 0.003, 0), "FP8.4": (-0.002, 0, 0)})]  # corners out, up
    r = retarget(hand_capture(frames), neutral_frame=0)
    mns, mw = 0.022 / 1024, 0.052 / 1024  # nose tip to mouth line; lip corner to lip corner
    assert r.column(3)[1] == pytest.approx(0.005 / mns)        # open_jaw > 0: opens
    assert r.column(53)[2] == pytest.approx(0.002 / mw)        # stretch_l_cornerlip_o: out
    assert r.column(54)[2] == pytest.approx(0.002 / mw)        # stretch_r_cornerlip_o: out
    assert r.column(59)[2] == pytest.approx(0.003 / mns)       # raise_l_cornerlip_o: up
    assert r.column(60)[2] == pytest.approx(0.0, abs=1e-9)
    assert r.column(3)[2] == pytest.approx(0.0, abs=1e-9)


def test_spec_signs_of_the_head():
    frames = [turned(np.eye(3)), turned(rx(0.1)), turned(ry(0.1)), turned(rz(-0.1))]
    capture = hand_capture(frames)
    nose, top = capture.index("FP9.3"), capture.index("HEAD1")
    assert capture.positions[1, nose, 2] < capture.positions[0, nose, 2]  # head down: nose down
    assert capture.positions[2, nose, 0] > capture.positions[0, nose, 0]  # turned to its left
    assert capture.positions[3, top, 0] > capture.positions[0, top, 0]    # tilted to its left
    r = retarget(capture, neutral_frame=0)
    assert r.column(48)[1] == pytest.approx(10000.0)   # head down = +FAP 48
    assert r.column(49)[2] == pytest.approx(10000.0)   # turn left = +FAP 49
    assert r.column(50)[3] == pytest.approx(-10000.0)  # tilt left = -FAP 50
    for fap, frame in ((49, 1), (50, 1), (48, 2), (50, 2), (48, 3), (49, 3)):
        assert r.column(fap)[frame] == pytest.approx(0.0, abs=1e-6)
    # the face did not move on the head: every face FAP stays 0
    assert np.max(np.abs(r.column(3))) < 1e-6 and np.max(np.abs(r.column(19))) < 1e-6


def test_eyelids_close_with_positive_faps():
    frames = [moved(), moved(**{"FP3.1": (0, -0.002, 0), "FP3.4": (0, 0.001, 0)})]
    r = retarget(hand_capture(frames), neutral_frame=0)
    irisd = 0.011 / 1024
    assert r.column(19)[1] == pytest.approx(0.002 / irisd)  # close_t_l_eyelid: down
    assert r.column(22)[1] == pytest.approx(0.001 / irisd)  # close_b_r_eyelid: up


# -- round trips -------------------------------------------------------------------------------

ALL_FAPS = sorted(MOVES) + [48, 49, 50]
GROUPS = {"lips/jaw": LIP_JAW_FAPS, "brows": BROW_FAPS, "eyelids": EYELID_FAPS,
          "cheeks": CHEEK_FAPS}


def sines(n=150, fps=25.0, still=(0, 8), seed=0):
    """Every FAP a sum of two sines of a laugh's size and pace (the face up to 250 FAPU at
    0.3-4 Hz, the head up to 0.15 rad at 0.2-1.5 Hz), 0 in ``still``."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fps
    values = np.zeros((n, len(ALL_FAPS)))
    for c, fap in enumerate(ALL_FAPS):
        amplitude, top_hz = (15000.0, 1.5) if fap in (48, 49, 50) else (250.0, 4.0)
        for _ in range(2):
            values[:, c] += 0.5 * amplitude * np.sin(2 * np.pi * rng.uniform(0.2, top_hz) * t
                                                     + rng.uniform(0, 2 * np.pi))
    values[still[0]:still[1]] = 0.0
    return values


def test_without_noise_every_fap_comes_back_exactly():
    values = sines()
    capture = face_marker_trajectories(ALL_FAPS, values, 25.0, capture_fps=100.0, noise_m=0.0,
                                       short_gap_rate_hz=0.0, lab_up="+y", facing_deg=120.0,
                                       face_scale=1.1, seed=1)
    r = retarget(capture.markers, neutral_frame=0)
    assert r.ids == tuple(sorted(ALL_FAPS)) and r.up == "+y"
    for fap in ALL_FAPS:
        np.testing.assert_allclose(r.column(fap), capture.values[:, ALL_FAPS.index(fap)],
                                   atol=1e-6, err_msg=f"FAP {fap}")
    for unit, metres in FACE_DISTANCES_M.items():
        assert r.fapu_m[unit] == pytest.approx(1.1 * metres / 1024)


def noise_floor(unit: str, noise_m: float = 3e-4) -> float:
    """One marker's noise in FAPU: what a FAP's error cannot be much smaller than."""
    return noise_m / (FACE_DISTANCES_M[unit] / 1024)


@pytest.mark.parametrize("seed", [2, 3])
def test_with_noise_and_gaps_the_error_is_that_of_the_noise(seed):
    values = sines(n=200, still=(0, 10), seed=seed)
    capture = face_marker_trajectories(ALL_FAPS, values, 25.0, capture_fps=100.0,
                                       short_gap_rate_hz=2.0, n_long_gaps=2, seed=seed)
    r = retarget(capture.markers, neutral_before_s=0.4)
    assert r.neutral[1] < 40  # within the still first 0.4 s
    lost = {marker for marker, _, n in capture.gaps if n > 10}
    for fap in r.left_out:
        point = MOVES[fap][0] if fap in MOVES else None
        assert f"FP{point}" in lost, (fap, r.left_out[fap])
    for group, faps in GROUPS.items():
        errors = [r.column(f) - capture.values[:, ALL_FAPS.index(f)] for f in faps if f in r.ids]
        rms = np.sqrt(np.mean(np.square(errors)))
        worst = max(noise_floor(MOVES[f][2]) for f in faps)
        assert rms < 1.5 * worst, (group, rms, worst)
    head = [r.column(f) - capture.values[:, ALL_FAPS.index(f)] for f in (48, 49, 50)]
    assert np.degrees(np.sqrt(np.mean(np.square(head))) * 1e-5) < 0.5


def test_a_long_gap_leaves_its_faps_out_and_says_why():
    values = sines()
    capture = face_marker_trajectories(ALL_FAPS, values, 25.0, noise_m=0.0,
                                       short_gap_rate_hz=0.0, seed=4)
    positions = capture.markers.positions.copy()
    positions[50:70, capture.markers.index("FP4.1")] = np.nan  # 0.8 s at 25 fps
    positions[20:21, capture.markers.index("FP8.3")] = np.nan  # one frame: filled
    markers = MarkerTrajectories(capture.markers.names, 25.0, positions)
    r = retarget(markers, neutral_frame=0)
    assert set(r.left_out) == {31, 37}
    assert "FP4.1 unseen for 0.80 s from 2.00 s" in r.left_out[31]
    assert 53 in r.ids and r.n_gaps_filled == 1


def test_the_default_layout_with_inner_lips_taken_from_the_outer_ones():
    capture = face_marker_trajectories(ALL_FAPS, sines(), 25.0, noise_m=0.0,
                                       short_gap_rate_hz=0.0, seed=5)
    layout = default_markerset()
    by_point = {point: marker for marker, point in layout.points.items()}
    rename = {f"FP{p}": by_point[p] for p in NEUTRAL_POINTS if p in by_point}
    rename.update(zip(["HEAD1", "HEAD2", "HEAD3", "HEAD4"], layout.head))
    keep = [i for i, n in enumerate(capture.markers.names) if n in rename]
    markers = MarkerTrajectories(tuple(rename[capture.markers.names[i]] for i in keep), 25.0,
                                 capture.markers.positions[:, keep])
    r = retarget(markers, neutral_frame=0)  # no marker set: the names are the default layout's
    assert set(LIP_JAW_FAPS) <= set(r.ids)
    np.testing.assert_allclose(r.column(4), r.column(51))
    np.testing.assert_allclose(r.column(12), r.column(59))
    assert any("inner_lips_from_outer" in note for note in r.notes)
    without = markerset_from_dict({"head": list(layout.head), "points": layout.points})
    r = retarget(markers, without, neutral_frame=0)
    assert 4 not in r.ids and "no marker for FP 2.2" in r.left_out[4]


def test_missing_markers_and_given_face_distances():
    capture = face_marker_trajectories(ALL_FAPS, sines(), 25.0, noise_m=0.0,
                                       short_gap_rate_hz=0.0, seed=6)
    names = capture.markers.names
    keep = [i for i, n in enumerate(names) if n != "FP5.1"]
    markers = MarkerTrajectories(tuple(names[i] for i in keep), 25.0,
                                 capture.markers.positions[:, keep])
    r = retarget(markers, neutral_frame=0)
    assert r.left_out[39] == "no marker for FP 5.1 (cheek, left)"
    points = {n: n[2:] for n in markers.names if n.startswith("FP")}
    head = [n for n in markers.names if n.startswith("HEAD")]
    given = markerset_from_dict({"head": head, "points": points,
                                 "face_distances_m": {"MW0": 0.104}})
    r2 = retarget(markers, given, neutral_frame=0)
    np.testing.assert_allclose(r2.column(53), r.column(53) / 2)


def test_swapped_markers_are_refused_or_flagged():
    capture = face_marker_trajectories(ALL_FAPS, sines(), 25.0, noise_m=0.0,
                                       short_gap_rate_hz=0.0, seed=7)
    names = capture.markers.names
    head = [n for n in names if n.startswith("HEAD")]
    points = {n: n[2:] for n in names if n.startswith("FP")}
    corners = {**points, "FP8.3": "8.4", "FP8.4": "8.3"}
    with pytest.raises(InputError, match="MW0"):
        retarget(capture.markers, markerset_from_dict({"head": head, "points": corners}),
                 neutral_frame=0)
    mirror = {}
    for name, point in points.items():  # every left/right pair swapped
        for left, right in (("2.4", "2.5"), ("2.6", "2.7"), ("2.8", "2.9"), ("8.3", "8.4"),
                            ("8.5", "8.6"), ("8.7", "8.8"), ("3.1", "3.2"), ("3.3", "3.4"),
                            ("3.7", "3.12"), ("3.11", "3.8"), ("4.1", "4.2"), ("4.3", "4.4"),
                            ("4.5", "4.6"), ("5.1", "5.2"), ("5.3", "5.4")):
            point = {left: right, right: left}.get(point, point)
        mirror[name] = point
    r = retarget(capture.markers, markerset_from_dict({"head": head, "points": mirror}),
                 neutral_frame=0)
    assert any("look backwards" in w for w in r.warnings)


def test_bad_requests():
    capture = face_marker_trajectories(ALL_FAPS, sines(), 25.0, seed=8)
    with pytest.raises(InputError, match="neutral frame"):
        retarget(capture.markers, neutral_frame=10_000)
    few = markerset_from_dict({"head": ["HEAD1", "HEAD2", "NOPE"], "points": {"FP2.1": "2.1"}})
    with pytest.raises(InputError, match="NOPE"):
        retarget(capture.markers, few)
    with pytest.raises(InputError, match="up axis"):
        retarget(capture.markers, up="north")
    with pytest.raises(InputError):
        retarget("take.c3d")


def test_the_neutral_frames_are_the_still_ones_before_the_laugh():
    values = sines(n=75, still=(10, 20), seed=9)  # still from 0.4 to 0.8 s of 3 s
    capture = face_marker_trajectories(ALL_FAPS, values, 25.0, noise_m=1e-4,
                                       short_gap_rate_hz=0.0, seed=9)
    r = retarget(capture.markers)  # searched in the first third (1 s)
    assert 10 <= r.neutral[0] and r.neutral[1] < 20
    assert r.up == "+z"


def test_written_fap_reads_back_strictly_and_resamples(tmp_path):
    capture = face_marker_trajectories(ALL_FAPS, sines(), 25.0, capture_fps=100.0, seed=10)
    r = retarget(capture.markers, neutral_frame=0)
    path = r.write(tmp_path / "take.fap")
    fap = read_fap(path)
    assert fap.fps == 100.0 and set(fap.ever_masked) == set(r.ids)
    np.testing.assert_array_equal(fap.values[:r.n_frames, 2], np.rint(r.column(3)))
    at_25 = r.resampled(25.0)
    assert at_25.fps == 25.0 and at_25.n_frames == (r.n_frames - 1) // 4 + 1
    np.testing.assert_allclose(at_25.column(3), r.column(3)[::4])
    animation = r.animation_file()
    assert animation.n_frames == r.n_frames and animation.masks[:, 2].all()
