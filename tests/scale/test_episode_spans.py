"""Each episode, bout and segment is evaluated on its own frames only: what that relies on.

A render costs the sum of its episodes' frames only if an episode's motion is exactly zero
outside [start, end + release) (so leaving those frames out changes nothing), if the frame
search used for it is exact at the boundaries, and if a root search an hour into a render takes
as few steps as one at its start. (How the cost scales is measured by
``scripts/bench_render.py``, case ``1h800``.)
"""

import math

import numpy as np

from laughsynth.body.episodes import rhythm_tracks
from laughsynth.body.skeleton import BodyDimensions
from laughsynth.body.statistics import DEFAULT_STATISTICS
from laughsynth.body.timing import rhythmic_movement
from laughsynth.bursts import laughter_activity
from laughsynth.roots import MAX_ITERATIONS, false_position
from laughsynth.timeline import frame_times, time_span
from laughsynth.transcript import Segment, Transcript

FPS = 25.0


def test_time_span_matches_the_comparisons_it_stands_for():
    times = frame_times(101, FPS)  # 0, 0.04, ... 4.0
    # bounds on a frame, between frames, before the first and past the last
    for start, stop in [(0.4, 0.8), (0.41, 0.79), (-1.0, 0.1), (3.9, 9.0), (2.0, 2.0)]:
        span = time_span(times, start, stop)
        assert isinstance(span, slice)
        np.testing.assert_array_equal(np.arange(101)[span],
                                      np.flatnonzero((times >= start) & (times < stop)))
        closed = time_span(times, start, stop, closed=True)
        np.testing.assert_array_equal(np.arange(101)[closed],
                                      np.flatnonzero((times >= start) & (times <= stop)))
    shuffled = np.random.default_rng(0).permutation(times)
    picked = shuffled[time_span(shuffled, 1.0, 2.0)]
    assert sorted(picked) == [t for t in times if 1.0 <= t < 2.0]


def _movement(start, end, seed=0):
    return rhythmic_movement(DEFAULT_STATISTICS, start, end, 0.7, velocity=0.5, seed=seed,
                             release_s=0.5, fps=FPS)


def test_an_episode_moves_only_between_its_start_and_the_end_of_its_release():
    times = frame_times(2000, FPS)  # 80 s
    movement = _movement(30.02, 33.5)
    shoulders, sway = rhythm_tracks([movement], times, BodyDimensions(), FPS)
    moving = (times >= 30.02) & (times < 34.0)
    for track in (shoulders, sway):
        assert np.all(track.values[~moving] == 0.0)
        assert np.abs(track.values[moving]).max() > 0.0
    # the release fades to 0 over its 0.5 s: small in the last frame, not a cut
    up = shoulders.values[:, 0]
    last = np.flatnonzero(moving)[-1]
    assert abs(up[last]) < 0.1 * np.abs(up[moving]).max()


def test_episodes_far_apart_leave_the_frames_between_them_at_rest():
    times = frame_times(25 * 3600 + 1, FPS)  # an hour
    early, late = _movement(10.0, 12.0, seed=1), _movement(3500.0, 3502.0, seed=2)
    shoulders, _ = rhythm_tracks([early, late], times, BodyDimensions(), FPS)
    up = shoulders.values[:, 0]
    assert np.all(up[(times >= 12.5) & (times < 3500.0)] == 0.0)
    assert np.abs(up[(times >= 3500.0) & (times < 3502.5)]).max() > 0.0
    # the late episode starts at rest from the lowest pose, as the early one does
    first = int(np.searchsorted(times, 3500.0))
    assert abs(up[first]) < 1e-6 * np.abs(up).max()


def test_tracks_do_not_depend_on_the_order_of_the_times():
    times = frame_times(300, FPS)
    order = np.random.default_rng(3).permutation(times.size)
    movements = [_movement(1.0, 4.0, seed=4), _movement(6.0, 9.5, seed=5)]
    grid, _ = rhythm_tracks(movements, times, BodyDimensions(), FPS)
    mixed, _ = rhythm_tracks(movements, times[order], BodyDimensions(), FPS)
    np.testing.assert_array_equal(mixed.values, grid.values[order])


def test_laughter_activity_is_one_exactly_on_the_frames_inside_each_episode():
    segments = [Segment(0.0, 1.0, "sil"), Segment(1.0, 1.2, "a"), Segment(1.2, 3.0, "sil"),
                Segment(3.0, 3.33, "a"), Segment(3.33, 5.0, "sil")]
    active = laughter_activity(Transcript.from_segments(segments), FPS, 126)
    k = np.arange(126)
    inside = ((k >= 25) & (k < 30)) | ((k >= 75) & (k <= 83))  # 3.33 s is frame 83.25
    np.testing.assert_array_equal(active, inside.astype(float))


def test_a_root_an_hour_in_is_found_in_as_few_steps_as_one_near_zero():
    # cos(2 pi 4 x + 0.123) = 0 at x = ((pi / 2 - 0.123) / (2 pi) + n) / 4: no float is exact
    for n in (2, 14401):  # x near 0.56 s, and near 3600.3 s
        root = ((math.pi / 2 - 0.123) / (2 * math.pi) + n) / 4
        calls = []

        def func(x, calls=calls):
            calls.append(1)
            return np.cos(2 * np.pi * 4.0 * x + 0.123)

        low, high = root - 0.01, root + 0.02
        found = false_position(func, low, high, float(func(np.array([low]))[0]))
        assert abs(found - root) < 1e-9
        assert len(calls) < MAX_ITERATIONS // 4
