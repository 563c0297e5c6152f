"""Pulses on the bursts: phase through the peaks, shape, smooth ends, the frame-rate gain."""

import math

import numpy as np
import pytest

from laughsynth.body.pulses import (
    LOUDNESS_FLOOR,
    LOUDNESS_RANGE_DB,
    SMOOTH_FRACTION,
    bouts_displacement,
    find_pulses,
    frame_rate_gain,
    loudness_weights,
    pulse_bout,
)
from laughsynth.transcript import Segment, Transcript


def test_the_phase_reaches_a_crest_at_every_peak_and_never_runs_back():
    peaks = np.array([1.0, 1.18, 1.41, 1.60, 1.85])  # a drifting rate
    bout = pulse_bout(peaks, np.full(5, 0.02), 0.2)
    phase, rate = bout.phase(peaks)
    np.testing.assert_allclose(phase, np.pi + 2 * np.pi * np.arange(5), atol=1e-12)
    t = np.linspace(bout.start_s, bout.end_s, 5000)
    phase, rate = bout.phase(t)
    assert np.all(np.diff(phase) > 0) and np.all(rate > 0)
    # the local rate follows the intervals: between the 2nd and 3rd peaks about 1 / 0.23 s
    mid = (t > 1.25) & (t < 1.34)
    assert 1 / 0.23 * 0.8 < np.mean(rate[mid]) / (2 * np.pi) < 1 / 0.23 * 1.2


def test_one_pulse_per_peak_from_rest_to_its_amplitude_and_back():
    peaks = np.array([0.5, 0.7, 0.9])
    amplitudes = np.array([0.01, 0.03, 0.02])
    bout = pulse_bout(peaks, amplitudes, 0.2)
    np.testing.assert_allclose(bout.displacement(peaks), amplitudes, atol=1e-12)
    troughs = bout.displacement(np.array([0.6, 0.8]))  # halfway between peaks: back near rest
    assert np.all(troughs < 0.1 * amplitudes.min())
    # the bout starts and ends at a trough: value and slope 0, nothing jumps in or out
    for edge in (bout.start_s, bout.end_s):
        t = np.array([edge - 1e-4, edge, edge + 1e-4])
        assert np.all(bout.displacement(t) < 1e-6)
    assert bout.start_s == pytest.approx(0.4, abs=0.01) and bout.end_s == pytest.approx(1.0,
                                                                                       abs=0.01)
    assert bout.displacement(np.array([0.2, 1.2])).tolist() == [0.0, 0.0]


@pytest.mark.parametrize("fps", [25.0, 30.0, 60.0])
def test_the_frame_rate_gain_caps_the_frame_to_frame_acceleration(fps):
    reference_hz = SMOOTH_FRACTION * fps
    assert frame_rate_gain(0.9 * reference_hz, fps) == 1.0
    k = np.arange(400)

    def worst_second_difference(f):
        x = frame_rate_gain(f, fps) * np.cos(2 * np.pi * f * k / fps)
        return np.abs(np.diff(x, 2)).max()

    cap = worst_second_difference(reference_hz)
    for f in np.linspace(reference_hz, 0.45 * fps, 12):
        assert worst_second_difference(f) <= cap * 1.01
    assert frame_rate_gain(0.5 * fps, fps) == 0.0  # nothing at Nyquist: no alias


def test_loudness_weights_run_from_the_floor_to_one():
    levels = np.array([70.0, 64.0, 70.0 - LOUDNESS_RANGE_DB, 40.0, 69.0])
    weights = loudness_weights(levels)
    assert weights[0] == 1.0 and weights[2] == LOUDNESS_FLOOR and weights[3] == LOUDNESS_FLOOR
    assert weights[1] == pytest.approx(LOUDNESS_FLOOR + (1 - LOUDNESS_FLOOR) * 0.5)
    assert weights[4] > weights[1]


def test_pulses_are_timed_on_the_intensity_peak_inside_each_burst():
    script = Transcript.from_segments([
        Segment(0.0, 0.3, "sil"), Segment(0.3, 0.36, "fricative"), Segment(0.36, 0.5, "a"),
        Segment(0.5, 0.56, "fricative"), Segment(0.56, 0.7, "a"), Segment(0.7, 1.0, "sil")])
    step = 0.01
    t = np.arange(101) * step
    envelope = 20 + 50 * np.exp(-((t - 0.42) / 0.03) ** 2)  # a peak inside the first burst only
    envelope[(t >= 0.5) & (t <= 0.7)] = 60.0  # a flat second burst: no peak
    pulses = find_pulses(script, envelope, step)
    assert [p.bout for p in pulses] == [0, 0]
    assert pulses[0].time_s == pytest.approx(0.42)
    assert pulses[1].time_s == pytest.approx(0.6)  # the burst's middle
    assert pulses[0].level_db == pytest.approx(70.0, abs=0.1)
    assert math.isfinite(pulses[1].level_db)


def test_many_bouts_at_once_are_each_bout_on_its_own():
    # a pulse peaks at its amplitude; halfway between two peaks of one bout it is near rest;
    # outside its span it is 0: the same facts hold bout by bout when all are evaluated together
    bouts = [pulse_bout(np.array([1.0, 1.2, 1.45]), np.array([0.02, 0.04, 0.03]), 0.2),
             pulse_bout(np.array([3.0]), np.array([0.05]), 0.25),
             pulse_bout(np.array([5.0, 5.3]), np.array([0.01, 0.02]), 0.3)]
    times = [np.array([1.0, 1.2, 1.45, 0.5]), np.array([3.0, 4.0]), np.array([5.0, 5.3, 6.0])]
    got = bouts_displacement(bouts, times, fps=None)
    np.testing.assert_allclose(got[0], [0.02, 0.04, 0.03, 0.0], atol=1e-12)
    np.testing.assert_allclose(got[1], [0.05, 0.0], atol=1e-12)
    np.testing.assert_allclose(got[2], [0.01, 0.02, 0.0], atol=1e-12)
    for bout, t, rise in zip(bouts, times, got):
        np.testing.assert_array_equal(rise, bout.displacement(t))
