"""Marker trajectories -> MPEG-4 FAPs: rigid head motion separated, FAPU from the neutral face.

The steps (``docs/capture.md`` gives each one's why):

1. The marker set is matched to the capture's names; every missing or unmapped marker is
   named (:func:`~laughsynth.capture.markerset.match_markers`).
2. Gaps of at most 0.1 s are filled, longer ones stay open
   (:func:`~laughsynth.capture.gaps.fill_gaps`); optionally a zero-phase low-pass.
3. A provisional rigid head motion (Kabsch) against the frame where the most head markers are
   seen takes the head's motion out of the face markers, so the neutral frames can be found by
   the face's own stillness.
4. The neutral frames: the one given, or the stillest 0.2 s before the laugh
   (:func:`~laughsynth.capture.neutral.neutral_window`). The rest pose is the mean of every
   marker over them, in the pose of their middle frame.
5. The rigid head motion of every frame against the rest pose (Kabsch) gives FAPs 48-50 and is
   taken out of the face markers.
6. The head frame on the rest pose (+Y the lab's up, +X the face's left, +Z forward) and the
   face distances (FAPU) (:func:`~laughsynth.capture.neutral.head_axes`,
   :func:`~laughsynth.capture.neutral.face_distances`).
7. Each FAP: its feature point's displacement from the rest pose along its axis, in its FAPU,
   with SPEC §9's sign (:data:`~laughsynth.capture.points.FAP_DEFINITIONS`). A FAP whose
   marker is missing, unseen for longer than a short gap or in the neutral frames, or whose
   FAPU cannot be measured is left out for the whole take (unmasked), with the reason.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.markers import MarkerTrajectories, read_markers
from ..validation import check_choice, check_integer, check_number
from .gaps import MAX_FILL_GAP_S, fill_gaps, lowpass
from .markerset import MarkerSet, markerset_for, match_markers, read_markerset
from .neutral import UP_AXES, face_distances, head_axes, neutral_window
from .points import FAP_DEFINITIONS, FAPU_PER_DISTANCE, INNER_FROM_OUTER, POINT_NAMES
from .result import Retargeting
from .rigid import euler_zyx, kabsch

#: RMS distance of the head markers from one rigid motion above which a note warns, metres.
RIGID_TOLERANCE_M = 0.002
#: Radians -> the head FAPs' unit, 1e-5 rad.
HEAD_UNITS_PER_RADIAN = 1e5
#: What each face distance needs, for the reason a FAP in its unit is left out.
_DISTANCE_NEEDS = {
    "ES0": "both eyes (pupils 3.5/3.6, eyelids 3.1-3.4 or eye corners 3.7/3.11, 3.8/3.12)",
    "ENS0": "an eye and the nose (9.15 or 9.3)",
    "MNS0": "the nose (9.15 or 9.3) and the mouth line (2.2, 2.4/2.5 or 8.3/8.4)",
    "MW0": "the lip corners 8.3/8.4 or 2.4/2.5",
    "IRISD0": "the eyelids 3.1/3.3 or 3.2/3.4",
}
_DISTANCE_OF_UNIT = {"ES": "ES0", "ENS": "ENS0", "MNS": "MNS0", "MW": "MW0", "IRISD": "IRISD0"}


def _stabilise(rotation, c_ref, c_cur, positions):
    """Positions with the head's motion taken out, per frame: ``R^T (p - c_cur) + c_ref``."""
    return np.einsum("fji,fmj->fmi", rotation, positions - c_cur[:, None]) + c_ref[:, None]


def _rest_pose(positions, head, face, fps, neutral_frame, before_s, source):
    """Rest positions (the neutral frames' mean, in their middle frame's pose), the neutral
    frames and how they were found."""
    n = positions.shape[0]
    seen = (~np.isnan(positions[:, head]).any(axis=2)).sum(axis=1)
    ref = int(np.argmax(seen))
    if seen[ref] < 3:
        raise InputError(f"at most {seen[ref]} of the head markers are seen in any frame; the "
                         "rigid head motion needs 3", source)
    rotation, c_ref, c_cur, _ = kabsch(positions[ref, head], positions[:, head])
    known = ~np.isnan(rotation).any(axis=(1, 2))
    stable = _stabilise(rotation, c_ref, c_cur, positions)
    if neutral_frame is not None:
        first = last = check_integer(neutral_frame, "neutral frame", low=0, high=n - 1,
                                     source=source)
        if not known[first]:
            raise InputError(f"frame {first}: fewer than 3 head markers are seen in the "
                             "neutral frame", source)
        how = "given"
    else:
        try:
            first, last, how = neutral_window(stable[:, face], known, fps, before_s)
        except InputError as exc:
            raise InputError(str(exc), source) from None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a marker unseen in every one
        rest = np.nanmean(stable[first:last + 1], axis=0)
    middle = (first + last) // 2
    neutral = rotation[middle] @ (rest - c_ref[middle]).T
    return neutral.T + c_cur[middle], (first, last), how


def _gap_reason(marker: str, gaps, max_gap_s: float) -> str:
    runs = gaps.long.get(marker, [])
    if not runs:
        return ""
    longest = max(runs, key=lambda r: r[1])
    return (f"{marker} unseen for {longest[1] / gaps.fps:.2f} s from {longest[0] / gaps.fps:.2f}"
            f" s (gaps over {max_gap_s:g} s are not filled)")


def _fap_columns(displacement, points, names, distances, stand_ins, context) -> tuple:
    """FAP -> values (FAPU) for the FAPs measurable, and FAP -> reason for the others."""
    neutral, gaps, max_gap_s, head_unknown = context
    values, left_out = {}, {}
    for d in FAP_DEFINITIONS:
        point = d.point if d.point in points else stand_ins.get(d.point)
        distance = _DISTANCE_OF_UNIT[d.unit]
        if point is None:
            left_out[d.fap] = f"no marker for FP {d.point} ({POINT_NAMES[d.point]})"
            continue
        if distance not in distances:
            left_out[d.fap] = f"{distance} ({d.unit}) unknown: it needs {_DISTANCE_NEEDS[distance]}"
            continue
        index = points[point]
        column = d.sign * displacement[:, index, d.axis] / (distances[distance][0]
                                                             / FAPU_PER_DISTANCE)
        if np.isnan(neutral[index]).any():
            left_out[d.fap] = f"{names[index]} is not seen in the neutral frames"
        elif np.isnan(column).any():
            left_out[d.fap] = (_gap_reason(names[index], gaps, max_gap_s) or
                               f"the head pose is unknown in {head_unknown} frame(s) (fewer "
                               "than 3 head markers seen)")
        else:
            values[d.fap] = column
    return values, left_out


def _head_faps(rotation, axes, head_unknown: int) -> tuple[dict, dict]:
    local = np.einsum("ji,fjk,kl->fil", axes, rotation, axes)  # axes^T R axes per frame
    angles = euler_zyx(local) * HEAD_UNITS_PER_RADIAN
    if head_unknown:
        reason = (f"the head pose is unknown in {head_unknown} frame(s) (fewer than 3 head "
                  "markers seen)")
        return {}, {48: reason, 49: reason, 50: reason}
    return {48: angles[:, 0], 49: angles[:, 1], 50: angles[:, 2]}, {}


def _facing_note(neutral, axes, head, points) -> list[str]:
    face_rows = [i for i in points.values() if i not in head]
    if not face_rows:
        return []
    depth = (neutral @ axes)[:, 2]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ahead = np.nanmean(depth[face_rows]) - np.nanmean(depth[head])
    if ahead < 0:
        return ["the face markers lie behind the head markers in the head frame: are the left "
                "and right markers swapped in the marker set (the face would look backwards)?"]
    return []


def retarget(markers: MarkerTrajectories, markerset: MarkerSet | None = None, *,
             neutral_frame: int | None = None, neutral_before_s: float | None = None,
             up: str = "auto", lowpass_hz: float | None = None,
             max_gap_s: float = MAX_FILL_GAP_S, name: str | None = None) -> Retargeting:
    """Measure the FAPs of one facial capture (the steps are in the module docstring).

    Parameters
    ----------
    markers : MarkerTrajectories
        The capture (:func:`laughsynth.io.markers.read_markers`).
    markerset : MarkerSet, optional
        Default: the names' own (``FP2.1``, ``HEAD1``...), else the shipped default layout.
    neutral_frame : int, optional
        0-based frame of the neutral face (default: the marker set's, else found).
    neutral_before_s : float, optional
        When the laugh starts (seconds, e.g. the end of the transcript's leading silence): the
        neutral frames are searched before it (default: in the first third of the take).
    up : {"auto", "+x", "-x", "+y", "-y", "+z", "-z"}
        The lab axis pointing up; "auto": the one nearest to the face's eyes-over-mouth
        direction in the neutral frames.
    lowpass_hz : float, optional
        Zero-phase 4th-order Butterworth cut-off (Hz) for the trajectories (default: the marker
        set's, else none).
    max_gap_s : float
        Longest gap filled by interpolation, seconds.
    name : str, optional
        The .fap header name (default: the capture file's stem).

    Returns
    -------
    Retargeting

    Raises
    ------
    InputError
        Fewer than 3 head markers or no face marker found, no left/right pair, a neutral frame
        out of range or without the head, swapped markers (a face distance outside
        [1 mm, 0.5 m]).
    """
    if not isinstance(markers, MarkerTrajectories):
        raise InputError(f"retarget needs MarkerTrajectories, not {type(markers).__name__}")
    up = check_choice(up, "up axis", UP_AXES)
    source = markers.source
    chosen = markerset_for(markers.names, markerset)
    match = match_markers(chosen, markers.names, source)
    neutral_frame = chosen.neutral_frame if neutral_frame is None else neutral_frame
    lowpass_hz = chosen.lowpass_hz if lowpass_hz is None else lowpass_hz
    if neutral_before_s is not None:
        neutral_before_s = check_number(neutral_before_s, "laugh start (s)", low=0.0)
    columns = sorted(set(match.head.values()) | set(match.points.values()))
    names = [markers.names[c] for c in columns]
    local = {c: i for i, c in enumerate(columns)}
    head = [local[c] for c in match.head.values()]
    points = {point: local[c] for point, c in match.points.items()}
    notes = match.lines()
    alerts: list[str] = []  # what may be wrong with the capture or the marker set
    positions, gaps = fill_gaps(markers.positions[:, columns], markers.fps, names, max_gap_s)
    notes += gaps.lines()
    if lowpass_hz is not None:
        positions = lowpass(positions, markers.fps, lowpass_hz)
        notes.append(f"trajectories low-passed at {lowpass_hz:g} Hz (zero-phase Butterworth)")
    face = sorted(set(points.values()) - set(head)) or sorted(points.values())
    neutral, window, how = _rest_pose(positions, head, face, markers.fps, neutral_frame,
                                      neutral_before_s, source)
    rotation, c_ref, c_cur, residual = kabsch(neutral[head], positions[:, head])
    head_unknown = int(np.isnan(rotation).any(axis=(1, 2)).sum())
    displacement_lab = _stabilise(rotation, c_ref, c_cur, positions) - neutral[None]
    try:
        axes, up_name = head_axes(neutral, points, up, alerts)
        rest = {p: (neutral[i] @ axes) for p, i in points.items() if not np.isnan(neutral[i]).any()}
        distances = face_distances(rest, chosen.face_distances_m)
    except InputError as exc:
        raise InputError(str(exc), source) from None
    alerts += _facing_note(neutral, axes, head, points)
    stand_ins = {inner: outer for inner, outer in INNER_FROM_OUTER.items()
                 if chosen.inner_lips_from_outer and inner not in points and outer in points}
    if stand_ins:
        notes.append("inner-lip FAPs measured on the outer lip (the marker set's "
                     "inner_lips_from_outer): " + ", ".join(f"{i} <- {o}" for i, o in
                                                             stand_ins.items()))
    values, left_out = _fap_columns(displacement_lab @ axes, points, names, distances,
                                    stand_ins, (neutral, gaps, max_gap_s, head_unknown))
    head_values, head_left_out = _head_faps(rotation, axes, head_unknown)
    values.update(head_values)
    left_out.update(head_left_out)
    rms = float(np.nanmedian(residual)) if np.isfinite(residual).any() else float("nan")
    if rms > RIGID_TOLERANCE_M:
        alerts.append(f"the head markers move {rms * 1000:.1f} mm (RMS, median frame) away from "
                     "one rigid motion: are they all on the skull?")
    ids = tuple(sorted(values))
    table = np.column_stack([values[i] for i in ids]) if ids else np.zeros((markers.n_frames, 0))
    return Retargeting(name or capture_name(source), markers.fps, ids, table, left_out,
                       distances, window, how, up_name, rms, notes, source,
                       n_gaps_filled=gaps.n_filled, warnings=alerts)


def capture_name(path) -> str:
    """The base name of a capture file: ``laugh1.c3d``, ``laugh1.markers.csv`` -> ``laugh1``."""
    if path is None:
        return "capture"
    stem = Path(path).stem
    return stem[:-len(".markers")] if stem.lower().endswith(".markers") else stem


def retarget_file(path, markerset=None, *, units: str | None = None,
                  capture_fps: float | None = None, transcript=None,
                  **options) -> Retargeting:
    """Read a marker file (:func:`~laughsynth.io.markers.read_markers`) and :func:`retarget` it.

    ``markerset`` may be a :class:`MarkerSet` or the path of a marker-set JSON file; ``units``
    and ``capture_fps`` are for CSV/TSV tables; ``transcript`` (a path, or a
    :class:`~laughsynth.transcript.Transcript`) starting with the capture: the neutral frames are
    searched in its leading silence; ``options`` are :func:`retarget`'s.
    """
    if markerset is not None and not isinstance(markerset, MarkerSet):
        markerset = read_markerset(markerset)
    if transcript is not None:
        if not hasattr(transcript, "segments"):
            from ..io.transcripts import read_transcript

            # any label but silence is the laugh: unknown ones count as sound
            transcript = read_transcript(transcript, unknown="vowel")
        options["neutral_before_s"] = leading_silence_s(transcript)
    markers = read_markers(path, units=units, fps=capture_fps)
    return retarget(markers, markerset, **options)


def leading_silence_s(transcript) -> float | None:
    """Seconds of ``sil`` before the first sound of ``transcript`` (None when it has none)."""
    for segment in transcript.segments:
        if segment.phoneme != "sil":
            return float(segment.start)
    return None
