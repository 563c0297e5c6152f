"""The frame grid, tracks, their merge, and the fades every render applies."""

import numpy as np
import pytest

from laughsynth.errors import InputError
from laughsynth.timeline import (
    ATTACK_S,
    RELEASE_S,
    Animation,
    RenderInfo,
    Track,
    apply_fade,
    fade_gain,
    fit_track,
    frame_gains,
    frame_times,
    n_frames_for,
    time_span,
    time_spans,
)


def test_frame_k_is_at_k_over_fps_and_the_end_frame_is_included():
    np.testing.assert_allclose(frame_times(4, 25.0), [0.0, 0.04, 0.08, 0.12])
    np.testing.assert_allclose(frame_times(2, 10.0, start_frame=5), [0.5, 0.6])
    assert n_frames_for(1.0, 25.0) == 26  # frames 0..25, the last one at exactly 1 s
    assert n_frames_for(0.999, 25.0) == 25
    assert n_frames_for(0.0, 30.0) == 1


@pytest.mark.parametrize("kind,ids", [("fap", (0,)), ("fap", (69,)), ("bap", (187,)),
                                      ("bap", (24, 24)), ("face", (3,))])
def test_track_refuses_ids_outside_its_kind(kind, ids):
    with pytest.raises(ValueError):
        Track(kind, ids, np.zeros((2, len(ids))))


def test_fit_track_holds_the_last_frame_and_cuts_long_tracks():
    track = Track("fap", (3,), [[1.0], [2.0]])
    np.testing.assert_array_equal(fit_track(track, 4).values[:, 0], [1, 2, 2, 2])
    np.testing.assert_array_equal(fit_track(track, 1).values[:, 0], [1])
    empty = Track("bap", (24, 25), np.zeros((0, 2)))
    assert fit_track(empty, 3).values.shape == (3, 2)


def test_tracks_driving_the_same_parameter_add_up():
    animation = Animation(fps=25.0, n_frames=3)
    animation.add("torso", Track("bap", (122, 107), [[1, 10], [2, 20], [3, 30]]))
    animation.add("sway", Track("bap", (122,), [[100], [200], [300]]))
    ids, values = animation.parameters("bap")
    assert ids == (107, 122)
    np.testing.assert_array_equal(values, [[10, 101], [20, 202], [30, 303]])
    fap_ids, fap_values = animation.parameters("fap")
    assert fap_ids == () and fap_values.shape == (3, 0)


def test_fade_rises_from_zero_holds_one_and_falls_to_zero():
    t = np.linspace(0.0, 3.0, 3001)
    gain = fade_gain(t, end_s=2.0)
    assert gain[0] == 0.0
    assert np.all(gain[(t >= ATTACK_S) & (t <= 2.0)] == 1.0)
    assert np.all(gain[t >= 2.0 + RELEASE_S] == 0.0)
    assert np.max(np.abs(np.diff(gain))) < 0.01  # no step anywhere on a 1 ms grid
    assert np.all(np.diff(gain[t <= ATTACK_S]) >= 0) and np.all(np.diff(gain[t >= 2.0]) <= 0)


def test_last_frame_gain_is_exactly_zero_even_inside_the_release():
    gain = frame_gains(10, 25.0, end_s=0.3)  # the release has not finished at frame 9
    assert gain[-1] == 0.0 and gain[-2] > 0.0


def test_apply_fade_multiplies_every_track_and_refuses_non_finite_values():
    animation = Animation(fps=10.0, n_frames=20)
    animation.add("a", Track("fap", (3,), np.ones((20, 1))))
    apply_fade(animation, end_s=1.0)
    np.testing.assert_allclose(animation.tracks["a"].values[:, 0], frame_gains(20, 10.0, 1.0))
    broken = Animation(fps=10.0, n_frames=2, meta=RenderInfo(1.0, 0, 0.5, 0.5, model="m"))
    broken.add("a", Track("fap", (3,), [[np.nan], [0.0]]))
    with pytest.raises(InputError, match="non-finite values for the a track"):
        apply_fade(broken, end_s=1.0)


@pytest.mark.parametrize("closed", [False, True])
def test_time_spans_are_the_time_span_of_each_pair_on_ordered_and_unordered_times(closed):
    rng = np.random.default_rng(4)
    grid = frame_times(200, 25.0)
    starts = np.concatenate([rng.uniform(-1.0, 9.0, 40), grid[[0, 17, 199]]])
    stops = starts + rng.uniform(-0.5, 2.0, starts.size)  # some pairs empty
    for times in (grid, rng.permutation(grid)):
        spans = time_spans(times, starts, stops, closed=closed)
        for span, start, stop in zip(spans, starts, stops):
            expected = time_span(times, start, stop, closed=closed)
            np.testing.assert_array_equal(times[span], times[expected])

