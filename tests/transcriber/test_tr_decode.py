"""Viterbi against brute force; segments and burst locking on paths set by hand."""

import itertools

import numpy as np
import pytest

from laughsynth.transcriber.decode import drop_short_vowels, lock_bursts, to_transcript, viterbi


@pytest.mark.parametrize("seed", range(5))
def test_viterbi_finds_the_best_path(seed):
    rng = np.random.default_rng(seed)
    n, k = 6, 3
    emissions = rng.normal(size=(n, k))
    transitions = np.log(rng.dirichlet(np.ones(k), size=k))
    start = np.log(rng.dirichlet(np.ones(k)))

    def score(path):
        return start[path[0]] + emissions[0, path[0]] + sum(
            transitions[path[t - 1], path[t]] + emissions[t, path[t]] for t in range(1, n))

    best = max(itertools.product(range(k), repeat=n), key=score)
    assert tuple(viterbi(emissions, transitions, start)) == best


def test_segments_of_a_path():
    states = ("sil", "a", "fricative:in")
    path = np.array([0, 0, 1, 1, 1, 2, 0])
    script = to_transcript(path, states, 0.01, 0.065, "x")
    assert script.phonemes == ("sil", "a", "fricative", "sil")
    assert [s.inhaled for s in script.segments] == [False, False, True, False]
    assert np.allclose(script.starts, [0.0, 0.015, 0.045, 0.055])
    assert script.duration == pytest.approx(0.065)


def test_two_peaks_in_one_vowel_are_cut_at_the_valley():
    states = ("sil", "fricative", "a", "glotstop")
    env = np.array([10, 30, 50, 60, 50, 40, 50, 60, 50, 30, 10], dtype=float)
    path = np.array([0, 1, 2, 2, 2, 2, 2, 2, 2, 2, 0])
    locked = lock_bursts(path, states, env, np.array([3, 7]))
    assert locked[5] == 3 and np.all(locked[[3, 4, 6, 7]] == 2)


def test_a_burst_peaking_in_its_onset_has_its_vowel_moved_there():
    states = ("sil", "fricative", "a")
    env = np.array([10, 40, 70, 60, 50, 20], dtype=float)
    path = np.array([0, 1, 1, 2, 2, 0])
    locked = lock_bursts(path, states, env, np.array([2]))
    assert locked.tolist() == [0, 1, 2, 2, 2, 0]


def test_a_vowel_too_short_for_a_pulse_joins_the_segment_before():
    states = ("sil", "fricative", "a")
    path = np.array([0, 1, 1, 2, 2, 1, 1, 2, 2, 2, 0])
    assert drop_short_vowels(path, states).tolist() == [0, 1, 1, 1, 1, 1, 1, 2, 2, 2, 0]
