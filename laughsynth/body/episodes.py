"""The rhythmic body of a whole laugh: one rhythmic-movement episode per run of laughter.

A transcript is cut into laughter episodes at silences of at least 1 s
(:func:`laughsynth.bursts.laughter_episodes`); each episode starts from the neutral pose and
returns to it (paper §3.3.1), so the shoulders rest during long silences. The shoulder F1 of an
episode is, in this order: set by a given velocity (Eq. 4); else the episode's own burst rate;
else the whole laugh's burst rate (paper §4.2: F1 = the mean burst frequency); else the model's
mean F1 (VEL 0.5). Episode i draws its random phases from ``seed + i``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bursts import burst_rate_hz, laughter_episodes
from ..timeline import Track, is_ordered, time_span
from ..transcript import Transcript
from .skeleton import BodyDimensions, shoulder_track, torso_lean_track
from .statistics import RBMStatistics
from .timing import RhythmicMovement, rhythmic_movement


@dataclass(frozen=True)
class LaughRhythm:
    """The rhythmic-movement episodes of a laugh and where their shoulder F1 came from.

    Attributes
    ----------
    movements : tuple of RhythmicMovement
        One per laughter episode, in time order (empty for an all-silence transcript).
    f1_source : str
        ``"velocity"``, ``"burst rate"``, ``"model mean"``, or ``""`` without episodes.
    """

    movements: tuple[RhythmicMovement, ...]
    f1_source: str


def laugh_rhythm(transcript: Transcript, stats: RBMStatistics, *, fps: float, intensity: float,
                 velocity: float | None, seed: int, release_s: float) -> LaughRhythm:
    """Build the episodes of a laugh (see the module docstring for the choice of F1).

    Parameters
    ----------
    transcript : Transcript
    stats : RBMStatistics
    fps : float
        Output frame rate: harmonics it cannot carry are attenuated, and an F1 above 0.8 x
        Nyquist is clamped (:func:`rhythmic_movement`).
    intensity : float in [0, 1]
        INT of every episode.
    velocity : float in [0, 1] or None
        VEL of every episode; None lets the burst rates set F1.
    seed : int
    release_s : float
        Seconds each episode takes to return to neutral after its end.
    """
    laugh_rate = burst_rate_hz(transcript)
    movements = []
    sources = []
    for i, episode in enumerate(laughter_episodes(transcript)):
        f1 = None
        if velocity is None:
            f1 = burst_rate_hz(episode) or laugh_rate
        sources.append("velocity" if velocity is not None
                       else "burst rate" if f1 is not None else "model mean")
        movements.append(rhythmic_movement(
            stats, episode.segments[0].start, episode.segments[-1].end, intensity,
            velocity=velocity, shoulder_f1_hz=f1, seed=seed + i, release_s=release_s, fps=fps,
        ))
    return LaughRhythm(tuple(movements), sources[0] if sources else "")


def rhythm_tracks(movements, times_s: np.ndarray, dims: BodyDimensions,
                  fps: float) -> tuple[Track, Track]:
    """The shoulder and torso-sway BAP tracks (1e-5 rad) of the episodes at ``times_s``.

    Each episode is evaluated on its own frames only, [start_s, end_s + release_s), where it
    can differ from 0: a render's cost grows with its duration, not with the number of
    episodes times the number of frames.
    """
    times_s = np.asarray(times_s, dtype=float)
    shoulder_up = np.zeros_like(times_s)
    torso_lean = np.zeros_like(times_s)
    flat = times_s.reshape(-1)
    ordered = is_ordered(flat)
    up_flat, lean_flat = shoulder_up.reshape(-1), torso_lean.reshape(-1)
    for movement in movements:
        span = time_span(flat, movement.start_s, movement.stop_s, ordered=ordered)
        up, lean = movement.evaluate(flat[span], fps=fps)
        up_flat[span] += up
        lean_flat[span] += lean
    return shoulder_track(shoulder_up, dims), torso_lean_track(torso_lean, dims)


def zero_tracks(body: str, n_frames: int, dims: BodyDimensions) -> tuple[Track, Track]:
    """The shoulder and trunk tracks of a body at rest, with the ids that body drives."""
    from .spine import spine_track

    rest = np.zeros(n_frames)
    if body == "paper":
        return shoulder_track(rest, dims), torso_lean_track(rest, dims)
    return shoulder_track(rest, dims), spine_track(rest, None, rest, dims.lean_weights)
