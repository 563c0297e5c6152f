"""Playing the chosen segments: time scaling, concatenation and smoothing of the joins (SPEC §4).

Each chosen segment is resampled onto the frames of its target phoneme (:func:`time_scale`), the
pieces are laid end to end on the output frame grid, and each join is smoothed so that the step
across it is no larger than the segments' own steps next to it (:func:`concatenate_units`).
:func:`synthesize_upper_face` runs the whole of unit selection: search
(:func:`laughsynth.face.selection.select_units`), then concatenation.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..transcript import Transcript
from ..validation import check_integer, check_nonnegative, check_positive
from .segments import SegmentDatabase, target_durations
from .selection import (
    DEFAULT_CONTINUITY_WEIGHT,
    DEFAULT_DURATION_WEIGHT,
    DEFAULT_MAX_CANDIDATES,
    select_units,
)

__all__ = ["DEFAULT_JOIN_S", "time_scale", "concatenate_units", "synthesize_upper_face"]

#: Half-width in seconds of the raised-cosine correction on each side of a join.
DEFAULT_JOIN_S = 0.08
#: Frame k at t = k / fps belongs to the segment containing t; this slack (seconds) keeps a frame
#: that falls on a boundary up to rounding of the cumulative durations in the later segment.
_BOUNDARY_SLACK_S = 1e-9


def time_scale(segment: np.ndarray, n_target: int) -> np.ndarray:
    """Resample a segment's frames onto ``n_target`` frames by linear interpolation in time.

    The first and last target frames take the first and last source values exactly; one target
    frame takes the value at the segment's middle. Returns shape (n_target, d).
    """
    segment = np.asarray(segment, dtype=float)
    n_source = segment.shape[0]
    if n_target <= 0:
        return np.zeros((0,) + segment.shape[1:])
    if n_source == 1:
        return np.repeat(segment, n_target, axis=0)
    if n_target == 1:
        positions = np.array([(n_source - 1) / 2.0])
    else:
        positions = np.linspace(0.0, n_source - 1, n_target)
    lower = np.minimum(np.floor(positions).astype(np.int64), n_source - 2)
    frac = (positions - lower)[:, None]
    return (1.0 - frac) * segment[lower] + frac * segment[lower + 1]


def _raised_cosine(n_ramp: int) -> np.ndarray:
    """Weights 1 .. 0 over n_ramp + 1 frames (the last one 0)."""
    return 0.5 * (1.0 + np.cos(np.pi * np.arange(n_ramp + 1) / n_ramp))


def _frame_pieces(bounds: np.ndarray, n_frames: int, fps: float):
    """The frames each target phoneme owns: arrays ``(phonemes, firsts, stops)``.

    Frame k at t = k / fps belongs to phoneme i when ``bounds[i-1] <= t < bounds[i]``; a phoneme
    shorter than a frame interval may own no frame and is left out. The pieces tile the frames
    ``0 .. stops[-1] - 1`` in order.
    """
    owner = np.searchsorted(bounds, np.arange(n_frames) / fps + _BOUNDARY_SLACK_S, side="right")
    phonemes = np.arange(bounds.size)
    firsts = np.searchsorted(owner, phonemes, side="left")
    stops = np.searchsorted(owner, phonemes, side="right")
    owns = stops > firsts
    return phonemes[owns], firsts[owns], stops[owns]


def _piece_frames(firsts: np.ndarray, stops: np.ndarray):
    """For every frame of every piece: its piece, its offset from the piece's first frame and
    its output frame index."""
    lengths = stops - firsts
    piece = np.repeat(np.arange(lengths.size), lengths)
    offset = np.arange(piece.size) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    return piece, offset, firsts[piece] + offset


def _time_scale_pieces(db: SegmentDatabase, segments, firsts, stops, out: np.ndarray) -> None:
    """``out[first:stop] = time_scale(db.segment(s), stop - first)`` for every piece, in one
    pass with the same arithmetic as :func:`time_scale` (the positions of ``np.linspace``)."""
    piece, offset, frame = _piece_frames(firsts, stops)
    n_target = (stops - firsts)[piece]
    start = db.offsets[segments]
    n_source = (db.offsets[segments + 1] - start)[piece]
    last = np.maximum(n_source - 1, 0).astype(float)
    # np.linspace(0, last, n) is k * (last / (n - 1)) with its last position set to ``last``
    positions = offset * (last / np.maximum(n_target - 1, 1))
    positions[offset == n_target - 1] = last[offset == n_target - 1]
    single_target = n_target == 1
    positions[single_target] = last[single_target] / 2.0
    single_source = n_source == 1
    lower = np.minimum(np.floor(positions).astype(np.int64), n_source - 2)
    lower[single_source] = 0
    frac = (positions - lower)[:, None]
    below = start[piece] + lower
    above = np.minimum(below + 1, db.frames.shape[0] - 1)
    values = (1.0 - frac) * db.frames[below] + frac * db.frames[above]
    values[single_source] = db.frames[below[single_source]]  # a one-frame segment is held
    out[frame] = values


def _join_corrections(out: np.ndarray, firsts, stops) -> tuple[np.ndarray, np.ndarray]:
    """Offsets to add at the start (``alpha``) and at the end (``beta``) of every piece.

    At the join of pieces A and B (values ``a`` then ``b``, mean ``m``), the local velocity ``s``
    (the mean of A's last step and B's first step, where they exist) is kept: A's last frame is
    moved to ``m - s / 2`` and B's first to ``m + s / 2``. Computed from the uncorrected values.
    """
    alpha = np.zeros((firsts.size, out.shape[1]))
    beta = np.zeros((firsts.size, out.shape[1]))
    if firsts.size < 2:
        return alpha, beta
    join = stops[:-1]
    end_a, start_b = out[join - 1], out[join]
    has_a = (join - firsts[:-1] >= 2)[:, None]
    has_b = (stops[1:] - join >= 2)[:, None]
    step_a = out[join - 1] - out[np.maximum(join - 2, 0)]
    step_b = out[np.minimum(join + 1, out.shape[0] - 1)] - out[join]
    # the mean of the steps that exist (np.mean of two is their sum / 2, of one the step itself)
    velocity = np.where(has_a & has_b, (step_a + step_b) / 2,
                        np.where(has_a, step_a, np.where(has_b, step_b, 0.0)))
    middle = 0.5 * (end_a + start_b)
    beta[:-1] = middle - 0.5 * velocity - end_a
    alpha[1:] = middle + 0.5 * velocity - start_b
    return alpha, beta


def _apply_corrections(out: np.ndarray, firsts, stops, alpha, beta, n_ramp: int) -> np.ndarray:
    """``out`` with each piece's corrections faded out by a raised cosine over ``n_ramp`` frames.

    The ramp is shortened in a piece too short for it, so that the ramp from one end reaches 0
    before the other end; a one-frame piece between two joins takes the mean of both corrections.
    """
    corrected = out.copy()
    lengths = stops - firsts
    last = lengths.size - 1
    # a phoneme of one frame takes the mean of the corrections it has: alpha unless it is the
    # first piece, beta unless the last (np.mean over the stacked corrections, as per piece)
    ones = np.flatnonzero(lengths == 1)
    for has_alpha, has_beta in ((True, True), (True, False), (False, True)):
        pieces = ones[((ones > 0) == has_alpha) & ((ones < last) == has_beta)]
        parts = [c[pieces] for c, on in ((alpha, has_alpha), (beta, has_beta)) if on]
        corrected[firsts[pieces]] += np.mean(parts, axis=0)
    # weights[r, i]: the ramp of r frames, _raised_cosine(r)[i], as the per-piece code took it
    weights = np.zeros((n_ramp + 1, n_ramp + 1))
    for ramp_len in range(1, n_ramp + 1):
        weights[ramp_len, :ramp_len] = _raised_cosine(ramp_len)[:ramp_len]
    piece, offset, frame = _piece_frames(firsts, stops)
    ramp = np.minimum(n_ramp, lengths - 1)[piece]
    from_end = lengths[piece] - 1 - offset
    # alpha before beta, as in a frame both ramps reach (a short piece)
    for corrections, distance in ((alpha, offset), (beta, from_end)):
        inside = (distance < ramp) & (ramp > 0)
        rows = frame[inside]
        corrected[rows] += weights[ramp[inside], distance[inside]][:, None] \
            * corrections[piece[inside]]
    return corrected


def concatenate_units(
    db: SegmentDatabase,
    chosen,
    target_durations_s,
    fps: float,
    n_frames: int | None = None,
    join_s: float = DEFAULT_JOIN_S,
) -> np.ndarray:
    """Time-scale the chosen segments to their target durations, concatenate and smooth the joins.

    Frame grid: frame k at t = k / fps belongs to target phoneme i when
    ``B_i <= t < B_{i+1}`` with ``B`` the cumulative target durations (``B_0 = 0``), as in
    :meth:`Transcript.frame_classes`. Phoneme i's ``n_i`` frames take its segment resampled by
    :func:`time_scale` (first/last frame = the segment's first/last value); a phoneme shorter
    than a frame interval may own no frame and is skipped. Frames at or after the end of the
    transcript hold the last value.

    Joins: where segment A ends at value ``a`` and B starts at ``b``, the local velocity
    ``s = (last step of A + first step of B) / 2`` is kept across the join: A's last frame is
    moved to ``m - s / 2`` and B's first to ``m + s / 2`` (``m = (a + b) / 2``), and each
    correction fades out with a raised cosine over ``round(join_s * fps)`` frames into its segment
    (fewer when the segment is shorter), so the step across a join is never larger than the
    segments' own steps next to it. A one-frame phoneme between two joins takes the mean of the two
    corrections.

    Parameters
    ----------
    db : SegmentDatabase
    chosen : array of int, shape (T,)
        Segment indices (from :func:`~laughsynth.face.selection.select_units`).
    target_durations_s : array, shape (T,)
        Seconds (> 0).
    fps : float
        Output frame rate (Hz); need not equal ``db.fps``.
    n_frames : int, optional
        Output length; default ``round(sum(target_durations_s) * fps)``.
    join_s : float
        Half-width in seconds of the correction on each side of a join (default 0.08 s, at
        least one frame); 0 turns the smoothing off.

    Returns
    -------
    ndarray, shape (n_frames, d)
        File units (FAPU counts; 1e-5 rad for the head FAPs), columns ``db.param_ids``.
    """
    chosen = np.asarray(chosen, dtype=np.int64).reshape(-1)
    durations = target_durations(target_durations_s, chosen.shape[0])
    fps = check_positive(fps, "fps")
    if chosen.size and (chosen.min() < 0 or chosen.max() >= db.n_segments):
        raise InputError(f"segment indices must lie in 0..{db.n_segments - 1}")
    join_s = check_nonnegative(join_s, "join_s")
    bounds = np.cumsum(durations)
    if n_frames is None:
        n_frames = int(np.floor(bounds[-1] * fps + 0.5)) if bounds.size else 0
    n_frames = check_integer(n_frames, "n_frames", low=0)
    out = np.zeros((n_frames, db.n_params))
    if n_frames == 0 or chosen.size == 0:
        return out

    phonemes, firsts, stops = _frame_pieces(bounds, n_frames, fps)
    _time_scale_pieces(db, chosen[phonemes], firsts, stops, out)
    covered = int(stops[-1])
    if join_s == 0:  # smoothing off: plain concatenation
        out[covered:] = out[covered - 1]
        return out
    alpha, beta = _join_corrections(out, firsts, stops)
    n_ramp = max(1, int(np.floor(join_s * fps + 0.5)))
    corrected = _apply_corrections(out, firsts, stops, alpha, beta, n_ramp)
    corrected[covered:] = corrected[covered - 1]
    return corrected


def synthesize_upper_face(
    db: SegmentDatabase,
    transcript_classes,
    transcript_durations,
    fps: float,
    n_frames: int,
    method: str = "dp",
    seed=0,
    duration_weight: float = DEFAULT_DURATION_WEIGHT,
    continuity_weight: float = DEFAULT_CONTINUITY_WEIGHT,
    max_candidates: int | None = DEFAULT_MAX_CANDIDATES,
    join_s: float = DEFAULT_JOIN_S,
) -> np.ndarray:
    """Head, brow, eyelid and cheek FAPs for a transcript: select, then concatenate.

    Runs :func:`~laughsynth.face.selection.select_units` then :func:`concatenate_units`.

    Parameters
    ----------
    db : SegmentDatabase
    transcript_classes : Transcript or sequence of int or str
        The target phonemes; a :class:`~laughsynth.transcript.Transcript` also gives the
        durations when ``transcript_durations`` is None.
    transcript_durations : array, shape (T,), or None
        Target durations in seconds (> 0).
    fps : float
        Output frame rate (Hz).
    n_frames : int
        Output length in frames.
    method, seed, duration_weight, continuity_weight, max_candidates
        See :func:`~laughsynth.face.selection.select_units` (weights default to 10 and 1).
    join_s : float
        See :func:`concatenate_units`.

    Returns
    -------
    ndarray, shape (n_frames, d)
        File units (FAPU counts; 1e-5 rad for the head FAPs), columns ``db.param_ids``.
    """
    if isinstance(transcript_classes, Transcript):
        transcript = transcript_classes
        transcript_classes = transcript.phonemes
        if transcript_durations is None:
            transcript_durations = [s.duration for s in transcript.segments]
    chosen = select_units(
        db, transcript_classes, transcript_durations, method=method,
        duration_weight=duration_weight, continuity_weight=continuity_weight,
        max_candidates=max_candidates, seed=seed,
    )
    return concatenate_units(db, chosen, transcript_durations, fps, n_frames=n_frames,
                             join_s=join_s)
