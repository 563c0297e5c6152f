"""The shoulder harmonics' phase distance C (Eq. 4) changed while a laugh plays (the Smoothness
Index's control, SPEC §8): reached, continuous, and stable when an agent sets it every frame."""

import math

import numpy as np
import pytest

from laughsynth.body.statistics import DEFAULT_STATISTICS
from laughsynth.body.timing import rhythmic_movement

RATE = 1000.0  # Hz: fine enough to see a jump between frames


def movement():
    return rhythmic_movement(DEFAULT_STATISTICS, 0.0, math.inf, 0.8, velocity=0.5, seed=3)


def measured_distance(m, frequencies, begin_s, end_s):
    """phi2 - phi1 of the shoulder curve over [begin, end), each phase read by demodulating at
    its harmonic's frequency (Hann window), in curve time like the model's phases."""
    t = np.arange(begin_s, end_s, 1 / RATE)
    shoulder, _ = m.evaluate(t)
    tau = t - m.start_s + m.t_min_s
    window = np.hanning(t.size)
    signal = (shoulder - np.average(shoulder, weights=window)) * window
    phases = [np.angle(np.sum(signal * np.exp(-2j * np.pi * f * tau))) for f in frequencies]
    return float(np.angle(np.exp(1j * (phases[1] - phases[0]))))


def wrapped(a, b):
    return abs(float(np.angle(np.exp(1j * (a - b)))))


def test_the_curve_takes_the_new_phase_distance():
    m = movement()
    frequencies = m.shoulder.frequencies_hz
    before = measured_distance(m, frequencies, 0.5, 6.5)
    target = float(np.mod(before + 2.0, np.pi))  # a distance 2 rad (mod pi) away
    changed = m.with_phase_distance(target, at_time_s=1.0)
    assert wrapped(measured_distance(changed, frequencies, 2.0, 12.0), target) < 0.05
    assert wrapped(measured_distance(m, frequencies, 2.0, 12.0), before) < 0.05
    np.testing.assert_allclose(changed.pieces[-1].shoulder.frequencies_hz, frequencies)


def max_step(m, begin_s, end_s):
    shoulder, _ = m.evaluate(np.arange(begin_s, end_s, 1 / RATE))
    return np.abs(np.diff(shoulder)).max()


def test_the_change_is_continuous():
    m = movement()
    changed = m.with_phase_distance(math.pi, at_time_s=1.0)
    assert max_step(changed, 0.8, 1.6) < 1.5 * max_step(m, 0.8, 10.0)


def test_set_every_frame_as_an_agent_does_it_stays_on_the_model_frequencies():
    m = movement()
    frequencies = m.shoulder.frequencies_hz
    target = 2.5
    for k in range(1, 60):  # 25 fps for 2.4 s, the same distance each frame
        m = m.with_phase_distance(target, at_time_s=k / 25.0)
        for piece in m.pieces:
            assert np.all(piece.shoulder.frequencies_hz > 0)
            assert np.all(piece.shoulder.frequencies_hz < 2 * frequencies.max())
    np.testing.assert_allclose(m.pieces[-1].shoulder.frequencies_hz, frequencies)
    assert wrapped(measured_distance(m, frequencies, 3.0, 13.0), target) < 0.05
    assert max_step(m, 0.0, 3.0) < 1.5 * max_step(movement(), 0.0, 10.0)


@pytest.mark.parametrize("seed", range(4))
def test_a_distance_that_drifts_every_frame_ends_where_it_was_last_set(seed):
    rng = np.random.default_rng(seed)
    m = movement()
    frequencies = m.shoulder.frequencies_hz
    targets = np.clip(np.cumsum(rng.normal(0, 0.3, 50)) + 1.5, 0, np.pi)
    for k, target in enumerate(targets, start=1):
        m = m.with_phase_distance(float(target), at_time_s=k / 25.0)
    np.testing.assert_allclose(m.pieces[-1].shoulder.frequencies_hz, frequencies)
    assert wrapped(measured_distance(m, frequencies, 3.0, 13.0), targets[-1]) < 0.05
