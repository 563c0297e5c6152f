"""Silence, peaks and prominences on envelopes drawn by hand."""

import numpy as np

from laughsynth.transcriber.segmentation import find_landmarks, local_maxima, prominences


def test_prominence_by_hand():
    env = np.array([0.0, 5.0, 1.0, 3.0, 0.0])
    peaks = local_maxima(env)
    assert peaks.tolist() == [1, 3]
    # peak 1: the highest, base = higher of the lowest points to both ends (0, 0): 5
    # peak 3: lowest point toward the higher peak is 1, toward the end 0: 3 - 1 = 2
    assert prominences(env, peaks).tolist() == [5.0, 2.0]


def test_bumps_on_a_floor_are_peaks_and_ripple_is_not():
    t = np.arange(300)
    env = np.full(300, 20.0)
    for centre in (60, 120, 180):
        env += 40.0 * np.exp(-0.5 * ((t - centre) / 8.0) ** 2)
    env[240:250] += np.array([0, 0.5, 1.0, 0.5, 0, 0.5, 1.0, 0.5, 0, 0])  # 1 dB ripple in silence
    marks = find_landmarks(env)
    assert marks.peaks.tolist() == [60, 120, 180]
    assert not marks.sound[240:250].any()
    assert marks.sound[[60, 120, 180]].all()


def test_plateau_counts_once():
    env = np.array([0.0, 2.0, 9.0, 9.0, 9.0, 2.0, 0.0])
    assert local_maxima(env).tolist() == [3]
