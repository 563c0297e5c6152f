"""Gaps in marker trajectories: the short ones filled by interpolation, the long ones reported.

A gap is a run of frames where a marker was not seen (NaN; the readers turn (0, 0, 0) and
invalid C3D samples into NaN). A gap of at most ``max_gap_s`` (default
:data:`MAX_FILL_GAP_S`, 0.1 s: a blink of occlusion, shorter than a laugh pulse) is filled by a
cubic spline through the :data:`SPLINE_NEIGHBOURS` seen frames on each side of it (linear when
fewer are there); one at the start or end of the take, where there is no other side, holds the
nearest seen position. A longer gap is left NaN: whatever depends on that marker is not measured
in that take (the retargeting leaves its FAPs unmasked), never invented.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..validation import check_number

#: Longest gap filled by interpolation, seconds.
MAX_FILL_GAP_S = 0.1
#: Seen frames taken on each side of a gap for its spline.
SPLINE_NEIGHBOURS = 4


@dataclass
class GapReport:
    """What :func:`fill_gaps` did, per marker name.

    Attributes
    ----------
    filled : dict of str -> (int, int)
        Marker -> (gaps filled, frames filled).
    long : dict of str -> list of (int, int)
        Marker -> the gaps left open, as (first frame, number of frames).
    """

    fps: float
    max_gap_s: float
    filled: dict = field(default_factory=dict)
    long: dict = field(default_factory=dict)

    @property
    def n_filled(self) -> int:
        return sum(n for n, _ in self.filled.values())

    def lines(self, names=None) -> list[str]:
        """One line for the filled gaps, one per marker with a gap left open."""
        keep = set(names) if names is not None else None
        out = []
        filled = {m: v for m, v in self.filled.items() if keep is None or m in keep}
        if filled:
            frames = sum(f for _, f in filled.values())
            gaps = sum(n for n, _ in filled.values())
            out.append(f"{gaps} gap(s) of at most {self.max_gap_s:g} s filled by interpolation "
                       f"({frames / self.fps:.2f} s of marker time in {len(filled)} "
                       f"marker(s): {', '.join(sorted(filled))})")
        for marker, runs in sorted(self.long.items()):
            if keep is not None and marker not in keep:
                continue
            shown = ", ".join(f"{n / self.fps:.2f} s from {start / self.fps:.2f} s"
                              for start, n in runs[:3])
            more = f" and {len(runs) - 3} more" if len(runs) > 3 else ""
            out.append(f"{marker}: {len(runs)} gap(s) longer than {self.max_gap_s:g} s left "
                       f"open ({shown}{more})")
        return out


def _runs(missing: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    edges = np.diff(np.concatenate([[0], missing.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    return list(zip(starts.tolist(), (ends - starts).tolist()))


def _fill_run(track: np.ndarray, seen: np.ndarray, start: int, length: int) -> None:
    """Fill ``track[start:start + length]`` (frames x 3) from the seen frames around it."""
    before = np.flatnonzero(seen[:start])[-SPLINE_NEIGHBOURS:]
    after = start + length + np.flatnonzero(seen[start + length:])[:SPLINE_NEIGHBOURS]
    frames = np.arange(start, start + length)
    if before.size == 0 or after.size == 0:  # at an end of the take: hold the nearest
        nearest = after[0] if before.size == 0 else before[-1]
        track[frames] = track[nearest]
        return
    knots = np.concatenate([before, after])
    if knots.size >= 4:
        from scipy.interpolate import CubicSpline

        track[frames] = CubicSpline(knots, track[knots], axis=0)(frames)
    else:
        for axis in range(3):
            track[frames, axis] = np.interp(frames, knots, track[knots, axis])


def fill_gaps(positions: np.ndarray, fps: float, names, max_gap_s: float = MAX_FILL_GAP_S
              ) -> tuple[np.ndarray, GapReport]:
    """Fill every gap of at most ``max_gap_s`` seconds; report those and the longer ones.

    Parameters
    ----------
    positions : ndarray, shape (n_frames, n_markers, 3)
        Metres, NaN where a marker was not seen (a row with any NaN is a gap).
    fps : float
        Frames per second.
    names : sequence of str
        Marker names (for the report).
    max_gap_s : float
        Longest gap filled, seconds (>= 0; 0 fills nothing).

    Returns
    -------
    positions : ndarray
        A copy with the short gaps filled; the long ones stay NaN.
    report : GapReport
    """
    max_gap_s = check_number(max_gap_s, "longest gap filled (s)", low=0.0, high=10.0)
    max_frames = int(np.floor(max_gap_s * fps + 1e-9))
    out = np.array(positions, dtype=float, copy=True)
    report = GapReport(float(fps), max_gap_s)
    for column, name in enumerate(names):
        track = out[:, column]
        missing = np.isnan(track).any(axis=1)
        track[missing] = np.nan
        if not missing.any():
            continue
        seen = ~missing
        if not seen.any():
            report.long[name] = [(0, track.shape[0])]
            continue
        filled_gaps = filled_frames = 0
        for start, length in _runs(missing):
            if length <= max_frames:
                _fill_run(track, seen, start, length)
                filled_gaps += 1
                filled_frames += length
            else:
                report.long.setdefault(name, []).append((start, length))
        if filled_gaps:
            report.filled[name] = (filled_gaps, filled_frames)
    return out, report


def lowpass(positions: np.ndarray, fps: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass of every marker coordinate.

    Each run of seen frames is filtered on its own (a gap is not bridged); runs too short for
    the filter's padding (15 frames or fewer) are left as they are.
    """
    from scipy.signal import butter, sosfiltfilt

    cutoff_hz = check_number(cutoff_hz, "low-pass cut-off (Hz)", low=0.0, low_inclusive=False,
                             high=0.5 * fps, high_inclusive=False)
    sos = butter(4, cutoff_hz, fs=fps, output="sos")
    out = np.array(positions, dtype=float, copy=True)
    for column in range(out.shape[1]):
        missing = np.isnan(out[:, column]).any(axis=1)
        for start, length in _runs(~missing):
            if length > 3 * (2 * len(sos) + 1):
                segment = slice(start, start + length)
                out[segment, column] = sosfiltfilt(sos, out[segment, column], axis=0)
    return out
