"""Gap filling: a known signal with holes cut into it."""

from __future__ import annotations

import numpy as np

from laughsynth.capture.gaps import fill_gaps, lowpass

FPS = 100.0


def sine_track(n=200, f_hz=2.0):
    t = np.arange(n) / FPS
    track = np.stack([np.sin(2 * np.pi * f_hz * t), np.cos(2 * np.pi * f_hz * t), 0.1 * t], 1)
    return track[:, None, :] * 0.01  # one marker, 1 cm of motion


def test_a_short_gap_is_filled_close_to_the_signal_a_long_one_is_left_and_reported():
    truth = sine_track()
    holed = truth.copy()
    holed[50:58] = np.nan   # 0.08 s
    holed[120:140] = np.nan  # 0.20 s
    filled, report = fill_gaps(holed, FPS, ["CHIN"], max_gap_s=0.1)
    # a cubic's error over a 1.13 rad stretch of a 1 cm sine: about (1.13)^4 / 384 cm = 42 um;
    # a straight line's would be (1.13)^2 / 8 cm = 1.6 mm
    assert np.max(np.abs(filled[50:58] - truth[50:58])) < 1e-4
    assert np.isnan(filled[120:140]).all()
    assert report.filled == {"CHIN": (1, 8)}
    assert report.long == {"CHIN": [(120, 20)]}
    lines = report.lines()
    assert "1 gap(s) of at most 0.1 s filled" in lines[0]
    assert "CHIN: 1 gap(s) longer than 0.1 s left open (0.20 s from 1.20 s)" in lines[1]


def test_a_gap_at_the_start_holds_the_first_seen_position():
    holed = sine_track()
    truth = holed.copy()
    holed[:3] = np.nan
    filled, _ = fill_gaps(holed, FPS, ["P"])
    np.testing.assert_array_equal(filled[:3, 0], np.repeat(truth[3:4, 0], 3, axis=0))


def test_one_nan_coordinate_is_a_gap_of_the_marker_and_nothing_is_filled_at_zero():
    holed = sine_track()
    holed[10, 0, 1] = np.nan
    filled, report = fill_gaps(holed, FPS, ["P"], max_gap_s=0.0)
    assert np.isnan(filled[10, 0]).all() and report.long == {"P": [(10, 1)]}


def test_a_marker_never_seen():
    holed = np.full((20, 1, 3), np.nan)
    filled, report = fill_gaps(holed, FPS, ["P"])
    assert np.isnan(filled).all() and report.long == {"P": [(0, 20)]}


def test_the_lowpass_keeps_slow_motion_and_removes_fast_noise():
    t = np.arange(400) / FPS
    slow = 0.01 * np.sin(2 * np.pi * 2.0 * t)
    fast = 0.001 * np.sin(2 * np.pi * 40.0 * t)
    track = np.zeros((400, 1, 3))
    track[:, 0, 0] = slow + fast
    out = lowpass(track, FPS, 10.0)
    middle = slice(50, 350)  # away from the ends
    assert np.max(np.abs(out[middle, 0, 0] - slow[middle])) < 1e-4
