"""Time scaling of the chosen units, their concatenation and the smoothing of the joins."""

from __future__ import annotations

import numpy as np
import pytest
from segment_db import FRIC, SIL, A, E, make_db

from laughsynth.errors import InputError
from laughsynth.face.concatenation import concatenate_units, synthesize_upper_face, time_scale
from laughsynth.transcript import Segment, Transcript


def test_time_scale_10_to_20_frames_keeps_ends_and_is_linear():
    ramp = np.column_stack([np.arange(10.0), 100 - 3 * np.arange(10.0)])
    scaled = time_scale(ramp, 20)
    assert scaled.shape == (20, 2)
    np.testing.assert_allclose(scaled[0], ramp[0])
    np.testing.assert_allclose(scaled[-1], ramp[-1])
    np.testing.assert_allclose(scaled[:, 0], np.linspace(0, 9, 20))  # linear stays linear
    curve = np.sin(np.arange(10.0))[:, None]
    np.testing.assert_allclose(time_scale(curve, 19)[::2, 0], curve[:, 0])  # 2x + 1 hits samples


def test_concatenation_length_and_frame_ownership():
    db = make_db([np.full((5, 1), 1.0), np.full((5, 1), 2.0)], [A, E])
    out = concatenate_units(db, [0, 1], [0.4, 0.6], fps=25.0, join_s=0.0)
    assert out.shape == (25, 1)  # round(1.0 s * 25)
    out = concatenate_units(db, [0, 1], [0.4, 0.6], fps=25.0, n_frames=40)
    assert out.shape == (40, 1)
    np.testing.assert_allclose(out[:8, 0], 1.0)  # far from the join: the segments themselves
    np.testing.assert_allclose(out[12:, 0], 2.0)  # ... and held after the end
    assert concatenate_units(db, [0], [0.5], fps=30.0, n_frames=7).shape == (7, 1)


def test_unsmoothed_concatenation_is_each_segment_time_scaled_onto_the_frames_it_owns():
    # the pieces are resampled all at once; each must equal time_scale of its own segment on the
    # frames k with B_(i-1) <= k / fps < B_i, including one-frame segments and one-frame pieces
    rng = np.random.default_rng(5)
    for _ in range(50):
        segments = [rng.normal(size=(int(rng.integers(1, 7)), 2)) * 50 for _ in range(6)]
        db = make_db(segments, [A] * 6)
        chosen = rng.integers(0, 6, 9)
        durations = rng.uniform(0.01, 0.3, 9)
        out = concatenate_units(db, chosen, durations, fps=25.0, join_s=0.0)
        bounds = np.cumsum(durations)
        times = np.arange(out.shape[0]) / 25.0
        for i, segment in enumerate(chosen):
            owned = np.flatnonzero((times >= (bounds[i - 1] if i else 0.0) - 1e-9)
                                   & (times < bounds[i] - 1e-9))
            if owned.size:
                np.testing.assert_array_equal(out[owned], time_scale(segments[segment],
                                                                     owned.size))


def test_joins_have_no_jump_and_leave_the_rest_alone():
    rng = np.random.default_rng(11)
    fps, join_s = 25.0, 0.08
    n_ramp = round(join_s * fps)
    segments, classes = [], []
    for i in range(6):  # smooth curves with big offsets between them
        t = np.arange(8) / 8.0
        seg = np.column_stack([rng.uniform(-50, 50) + 10 * np.sin(2 * np.pi * t + i),
                               rng.uniform(-5000, 5000) + 800 * t])
        segments.append(seg)
        classes.append(A)
    db = make_db(segments, classes)
    own_max_step = np.max([np.abs(np.diff(s, axis=0)).max(axis=0) for s in segments], axis=0)
    frame_counts = [12, 10, 15, 9, 20, 11]  # >= 8 source frames: every segment is stretched
    durations = np.array(frame_counts) / fps
    out = concatenate_units(db, np.arange(6), durations, fps, join_s=join_s)
    assert out.shape == (sum(frame_counts), 2)
    joins = np.cumsum(frame_counts)[:-1]
    for j in joins:
        assert np.all(np.abs(out[j] - out[j - 1]) <= own_max_step + 1e-9)
    # frames farther than the ramp from every join are the plain stretched segments
    first = 0
    for i, count in enumerate(frame_counts):
        positions = np.linspace(0, 7, count)
        plain = np.column_stack([np.interp(positions, np.arange(8), segments[i][:, c])
                                 for c in range(2)])
        for k in range(count):
            frame = first + k
            if np.min(np.abs(np.concatenate([joins, [10**6]]) - frame - 0.5)) > n_ramp + 1:
                np.testing.assert_allclose(out[frame], plain[k], atol=1e-9)
        first += count
    # without smoothing the joins do jump (the test above is not vacuous)
    raw = concatenate_units(db, np.arange(6), durations, fps, join_s=0.0)
    assert max(np.abs(raw[j] - raw[j - 1])[1] for j in joins) > 10 * own_max_step[1]


def test_synthesize_upper_face_from_transcript():
    rng = np.random.default_rng(3)
    segments = [rng.normal(size=(6, 19)) for _ in range(9)]
    db = make_db(segments, [SIL, FRIC, A] * 3, param_ids=tuple(range(1, 20)))
    transcript = Transcript.from_segments(
        [Segment(0.0, 0.2, "sil"), Segment(0.2, 0.3, "fricative"), Segment(0.3, 0.55, "a"),
         Segment(0.55, 0.7, "ne")]  # ne is not in the database: falls back to fricative
    )
    out = synthesize_upper_face(db, transcript, None, fps=25.0, n_frames=30)
    assert out.shape == (30, 19) and np.all(np.isfinite(out))
    greedy = synthesize_upper_face(db, transcript.phonemes, [0.2, 0.1, 0.25, 0.15], 25.0, 30,
                                   method="greedy")
    assert greedy.shape == (30, 19)


@pytest.mark.parametrize("option, name", [
    ({"fps": 0.0}, "fps"), ({"fps": float("inf")}, "fps"), ({"join_s": -0.01}, "join_s"),
    ({"n_frames": -1}, "n_frames"), ({"n_frames": 2.5}, "n_frames"),
    ({"chosen": [1]}, "segment indices"), ({"durations": [0.0]}, "duration"),
])
def test_concatenate_units_refuses_bad_input(option, name):
    db = make_db([np.zeros((3, 1))], [A])
    arguments = {"chosen": [0], "durations": [0.2], "fps": 25.0, **option}
    with pytest.raises(InputError, match=name):
        concatenate_units(db, arguments.pop("chosen"), arguments.pop("durations"), **arguments)
