"""One body pulse per laugh burst, phase-locked to the audio (beyond the paper's mean-rate sync).

The paper (§4.2) sets the shoulders' F1 to the laugh's MEAN burst rate and leaves their phase
random, so the shake meets the bursts at chance phases and its size ignores their loudness.
Here the controls of Eq. 4 become functions of time that follow the laugh:

* **Pulses.** Each exhalation burst of the transcript (:func:`laughsynth.bursts.find_bursts`)
  becomes one pulse, timed at the audio's intensity peak inside the burst (the "ha" as heard;
  the vowel's middle when the burst holds no peak) plus :data:`PULSE_LAG_S`: the body is moved
  by the forced exhalation and, having inertia, peaks a little after the sound does.
* **Phase.** Within a bout the phase runs through pi + 2 pi k at the k-th pulse peak along a
  monotone cubic (:func:`laughsynth.curves.monotone_cubic`), so the local frequency (the local
  burst rate) drifts continuously and the phase never steps or runs backwards: the same rule as
  live control changes (phase continuous, frequency changed), applied at every burst.
* **Shape.** The displacement is A(t) (1 - cos phi) / 2: from the lowest (neutral) pose up to A
  at each pulse peak and back down between pulses; the bout starts at the trough half a cycle
  before its first pulse and ends at the trough after its last, with zero slope, so nothing
  jumps in or out.
* **Amplitude.** A(t) passes through each pulse's amplitude (the Eq. 4 peak A1 + A2 at the
  laugh's INT, times the burst's loudness weight within the laugh, :func:`loudness_weights`).
* **Frame rate.** At 25 fps a 7.5 Hz pulse has 3.3 frames per cycle; drawn at full size it is a
  frame-to-frame zigzag. The amplitude is scaled by :func:`frame_rate_gain`: a pulse faster
  than :data:`SMOOTH_FRACTION` x fps (5 Hz at 25 fps) is made smaller so that its frame-to-frame
  acceleration never exceeds that of a pulse at that rate, and it fades to nothing towards the
  Nyquist frequency: a fast laugh becomes a smaller, smooth tremor, never an alias.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..bursts import DEFAULT_MAX_PAUSE_S, find_bursts
from ..curves import monotone_cubic, monotone_cubics
from ..transcript import Transcript
from .harmonics import band_limit_gain

#: The body's pulse peaks this long after the burst's intensity peak, seconds.
PULSE_LAG_S = 0.05
#: Pulses faster than this fraction of the frame rate are made smaller (see frame_rate_gain).
SMOOTH_FRACTION = 0.2
#: Loudness weights span this many dB below the loudest burst (quieter bursts get the floor).
LOUDNESS_RANGE_DB = 12.0
#: The weight of a burst LOUDNESS_RANGE_DB (or more) below the loudest one.
LOUDNESS_FLOOR = 0.3
#: A burst's intensity peak must stand this many dB above the burst's edges to count as a peak.
PEAK_PROMINENCE_DB = 1.0


@dataclass(frozen=True)
class Pulse:
    """One burst as the body feels it.

    Attributes
    ----------
    time_s : float
        The burst's intensity peak (or its vowel's middle), seconds.
    level_db : float
        The audio's intensity there (dB, as Praat reports it).
    bout : int
        The bout (exhalation phase) the burst belongs to, numbered from 0.
    """

    time_s: float
    level_db: float
    bout: int


def find_pulses(transcript: Transcript, envelope_db, step_s: float,
                max_pause_s: float = DEFAULT_MAX_PAUSE_S) -> tuple[Pulse, ...]:
    """The pulses of a laugh: each burst of the transcript refined on the intensity envelope.

    Parameters
    ----------
    transcript : Transcript
    envelope_db : array, shape (n,)
        Intensity (dB) at times ``k * step_s``.
    step_s : float
        Envelope step, seconds (10 ms from :func:`laughsynth.prosody.extract_prosody`).
    max_pause_s : float
        Silences at least this long split bouts.
    """
    envelope = np.asarray(envelope_db, dtype=float)
    bursts = find_bursts(transcript, max_pause_s)
    starts = np.array([burst.start_s for burst in bursts], dtype=float)
    ends = np.array([burst.end_s for burst in bursts], dtype=float)
    middles = 0.5 * (starts + ends)
    times, levels = middles.copy(), np.full(middles.shape, np.nan)
    # the envelope frames each burst spans; bursts over at least three frames look for a peak
    first = np.maximum(np.floor(starts / step_s).astype(np.int64), 0)
    last = np.minimum(np.ceil(ends / step_s).astype(np.int64), envelope.size - 1)
    wide = last - first >= 2
    if wide.any():
        found, frames, levels[wide] = _window_peaks(envelope, first[wide], last[wide])
        times[np.flatnonzero(wide)[found]] = frames[found] * step_s
    narrow = ~wide
    if envelope.size and narrow.any():  # the envelope at the vowel's middle
        index = np.minimum(np.rint(middles[narrow] / step_s).astype(np.int64), envelope.size - 1)
        levels[narrow] = envelope[index]
    return tuple(Pulse(time, level, burst.bout)
                 for time, level, burst in zip(times.tolist(), levels.tolist(), bursts))


def _window_peaks(envelope: np.ndarray, first: np.ndarray, last: np.ndarray):
    """(found, frame, level) of each window ``envelope[first:last + 1]`` (>= 3 frames).

    A window holds a peak when its largest value (the first of equal ones, as ``np.argmax``
    finds it) lies inside it and stands :data:`PEAK_PROMINENCE_DB` above the higher of its two
    edges: ``frame`` is then that value's envelope frame and ``level`` the value; otherwise the
    level is the window's maximum. All the windows in one set of array operations: a long laugh
    has thousands of bursts.
    """
    sizes = last - first + 1
    offsets = np.cumsum(sizes) - sizes
    # every window's frames, one window after the other
    index = np.arange(sizes.sum()) - np.repeat(offsets - first, sizes)
    values = envelope[index]
    top = np.maximum.reduceat(values, offsets)
    # the first position holding the maximum, or the first NaN (np.argmax's answer)
    holds = np.flatnonzero((values == np.repeat(top, sizes)) | np.isnan(values))
    k = holds[np.searchsorted(holds, offsets)] - offsets
    left, right = values[offsets], values[offsets + sizes - 1]
    edges = np.where(right > left, right, left)  # max(left, right) as Python's max orders NaN
    peak = values[offsets + k]
    found = (k > 0) & (k < sizes - 1) & (peak - edges >= PEAK_PROMINENCE_DB)
    return found, (first + k).astype(float), np.where(found, peak, top)


def loudness_weights(levels_db) -> np.ndarray:
    """Each burst's weight in [LOUDNESS_FLOOR, 1]: 1 for the loudest burst of the laugh, falling
    linearly over LOUDNESS_RANGE_DB dB below it (so the pulse sizes follow the bursts' loudness
    within the laugh whatever the recording's gain)."""
    levels = np.asarray(levels_db, dtype=float)
    if levels.size == 0:
        return levels
    finite = np.isfinite(levels)
    if not finite.any():
        return np.ones_like(levels)
    below = np.where(finite, np.nanmax(levels[finite]) - levels, LOUDNESS_RANGE_DB)
    share = np.clip(1.0 - below / LOUDNESS_RANGE_DB, 0.0, 1.0)
    return LOUDNESS_FLOOR + (1.0 - LOUDNESS_FLOOR) * share


def frame_rate_gain(frequency_hz, fps: float | None) -> np.ndarray:
    """Amplitude gain that keeps a pulse train smooth at ``fps`` (see the module docstring).

    ``min(1, sin^2(pi f_s / fps) / sin^2(pi f / fps))`` with f_s = SMOOTH_FRACTION x fps: the
    largest second difference of A cos(2 pi f k / fps) is 4 A sin^2(pi f / fps), so the gain
    caps it at what a pulse at f_s has; times the anti-alias taper of
    :func:`laughsynth.body.harmonics.band_limit_gain`. 1 without a frame rate.
    """
    f = np.abs(np.asarray(frequency_hz, dtype=float))
    if fps is None:
        return np.ones_like(f)
    reference = math.sin(math.pi * SMOOTH_FRACTION) ** 2
    with np.errstate(divide="ignore"):
        cap = np.where(f > 0, reference / np.sin(np.pi * np.minimum(f / fps, 0.5)) ** 2, 1.0)
    return np.minimum(1.0, cap) * band_limit_gain(f, fps)


@dataclass(frozen=True, eq=False)
class PulseBout:
    """The pulses of one bout: displacement A(t) (1 - cos phi(t)) / 2 on [start_s, end_s].

    Build it with :func:`pulse_bout`. Amplitudes in head-height units (the paper's unit of
    shoulder displacement), times in seconds, phase in radians.
    """

    peaks_s: np.ndarray
    amplitudes: np.ndarray
    knots_s: np.ndarray
    knot_phases: np.ndarray
    start_s: float
    end_s: float

    def phase(self, times_s) -> tuple[np.ndarray, np.ndarray]:
        """(phase in rad, its rate in rad/s) at ``times_s``."""
        return monotone_cubic(self.knots_s, self.knot_phases, times_s)

    def shape_and_rate(self, times_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(active mask, (1 - cos phi) / 2 and the rate in Hz where active) at ``times_s``."""
        t = np.asarray(times_s, dtype=float)
        active = (t >= self.start_s) & (t <= self.end_s)
        phase, rate = self.phase(t[active])
        return active, 0.5 * (1.0 - np.cos(phase)), rate / (2 * np.pi)

    def amplitude(self, times_s) -> np.ndarray:
        """A(t): through each pulse's amplitude, held before the first and after the last."""
        t = np.asarray(times_s, dtype=float)
        if self.peaks_s.size == 1:
            return np.full(t.shape, float(self.amplitudes[0]))
        inside = np.clip(t, self.peaks_s[0], self.peaks_s[-1])
        return monotone_cubic(self.peaks_s, self.amplitudes, inside)[0]

    def displacement(self, times_s, fps: float | None = None) -> np.ndarray:
        """The bout's displacement (head heights) at ``times_s``, 0 outside [start_s, end_s]."""
        t = np.asarray(times_s, dtype=float)
        return bouts_displacement([self], [t.reshape(-1)], fps)[0].reshape(t.shape)

    def pulse_shape(self, times_s) -> np.ndarray:
        """(1 - cos phi) / 2 inside the bout, 0 outside: the pulses' timing without their size."""
        t = np.asarray(times_s, dtype=float)
        active = (t >= self.start_s) & (t <= self.end_s)
        out = np.zeros(t.shape)
        if active.any():
            out[active] = 0.5 * (1.0 - np.cos(self.phase(t[active])[0]))
        return out


def bouts_displacement(bouts, times, fps: float | None = None) -> list[np.ndarray]:
    """:meth:`PulseBout.displacement` of many bouts in one pass (the same arithmetic).

    ``times`` holds one 1-D array of times (seconds) per bout; returns one displacement array
    (head heights) per bout. A long laugh has hundreds of bouts of a few frames each: evaluated
    one by one, their cost is numpy's per-call overhead.
    """
    times = [np.asarray(t, dtype=float).reshape(-1) for t in times]
    if not bouts:
        return []
    actives = [(t >= bout.start_s) & (t <= bout.end_s) for bout, t in zip(bouts, times)]
    inside = [t[active] for t, active in zip(times, actives)]
    phase, rate = monotone_cubics([(b.knots_s, b.knot_phases) for b in bouts], inside)
    shape = 0.5 * (1.0 - np.cos(phase))
    gain = frame_rate_gain(rate / (2 * np.pi), fps)
    # A(t) at all the bouts' times at once: a one-pulse bout's amplitude throughout, the
    # others' curves through their pulses, held before the first and after the last
    sizes = [t.size for t in inside]
    level = np.repeat([float(bout.amplitudes[0]) for bout in bouts], sizes)
    varying = np.repeat([bout.peaks_s.size > 1 for bout in bouts], sizes)
    lows = np.repeat([float(bout.peaks_s[0]) for bout in bouts], sizes)
    highs = np.repeat([float(bout.peaks_s[-1]) for bout in bouts], sizes)
    held = np.clip(np.concatenate(inside), lows, highs)[varying]
    curves = [(bout.peaks_s, bout.amplitudes) for bout in bouts if bout.peaks_s.size > 1]
    counts = [n for n, bout in zip(sizes, bouts) if bout.peaks_s.size > 1]
    level[varying], _ = monotone_cubics(curves, _pieces(held, counts))
    rises = _pieces(level * gain * shape, sizes)
    out = []
    for t, active, rise in zip(times, actives, rises):
        displacement = np.zeros(t.shape)
        displacement[active] = rise
        out.append(displacement)
    return out


def _pieces(values: np.ndarray, sizes) -> list[np.ndarray]:
    """``values`` cut into consecutive pieces of ``sizes`` (views; ``np.split`` costs several
    times more per piece)."""
    ends = np.cumsum(sizes).tolist()
    return [values[end - size:end] for size, end in zip(sizes, ends)]


def pulse_bout(peaks_s, amplitudes, single_period_s: float) -> PulseBout:
    """A bout through pulse peaks (seconds) with their amplitudes (head heights).

    The phase is pi + 2 pi k at the k-th peak; one virtual knot a period before the first peak
    and one after the last (the neighbouring interval's length, or ``single_period_s`` for a
    lone pulse) set the rate at the bout's ends. The bout starts and ends where the phase is a
    multiple of 2 pi: the troughs half a period before its first pulse and after its last.
    """
    peaks = np.asarray(peaks_s, dtype=float)
    amps = np.asarray(amplitudes, dtype=float)
    if peaks.size == 0 or peaks.shape != amps.shape or np.any(np.diff(peaks) <= 0):
        raise ValueError("a pulse bout needs increasing peak times with one amplitude each")
    first = peaks[1] - peaks[0] if peaks.size > 1 else single_period_s
    last = peaks[-1] - peaks[-2] if peaks.size > 1 else single_period_s
    knots = np.concatenate([[peaks[0] - first], peaks, [peaks[-1] + last]])
    phases = np.pi + 2 * np.pi * np.arange(-1, peaks.size + 1)
    # Each virtual knot is as far from its neighbour as the next knot is on the other side, so
    # the monotone cubic's slope there equals the secant: the end pieces are straight lines and
    # the phase crosses 0 (and 2 pi n) exactly halfway, half a period from the end peaks.
    start = peaks[0] - 0.5 * first
    end = peaks[-1] + 0.5 * last
    return PulseBout(peaks, amps, knots, phases, float(start), float(end))
