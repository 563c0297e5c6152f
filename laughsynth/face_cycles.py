"""The face of a live laugh without a recording: one pulse's face, played on the body's phase.

A :class:`laughsynth.LiveLaugh` started with :meth:`~laughsynth.LiveLaugh.start` has no audio and
no transcript to drive its face. :func:`face_cycles` renders, once, a laugh on demand at a few
intensities (:func:`laughsynth.ondemand.laugh`: planned bursts, a SYNTHETIC voice, the model's
own face models), and folds them into the face of one pulse: every frame between two pulses of
a bout is given its phase within its pulse (0 at a burst's intensity peak, 2 pi at the next
one; the inhalations between bouts are left out), the frames are averaged in :data:`N_BINS`
phase bins, and the average over the whole cycle -- the held Duchenne display: smile, cheek
raise, narrowed eyes, head back -- is kept apart from the deviation of each bin -- the jaw
opening on each pulse, the head's nod.

The renders are pooled: each is divided by the display gain of its intensity
(:func:`laughsynth.bursts.display_gain`, the rule by which a render's face grows with INT) and
folded together, and each level is that one pulse face times its own gain. One render per
level alone varies with the seed about as much as from a giggle to a guffaw (its jaw's
95th percentile spans 293-439 FAPU at INT 0.5 over three seeds); pooled, a bigger live laugh
always opens the jaw wider, by the same factor as a render.

Live, :meth:`FaceCycles.frame` gives the face at an intensity (interpolated between the
levels) and a phase (interpolated between bins), times an envelope: the player feeds it the
phase of the body's first shoulder harmonic, so the jaw opens on every shoulder pulse at the
body's own, live-controlled, rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bursts import display_gain
from .ondemand import laugh

#: Intensities rendered and pooled.
LEVELS = (0.2, 0.5, 0.9)
#: Phase bins of one pulse.
N_BINS = 24
#: A gap between pulses longer than this many times their median is an inhalation, not a pulse.
GAP_FACTOR = 1.6
#: The face's pulse leads the body's by this much (the body peaks after the sound), seconds.
FACE_LEAD_S = 0.05
#: The pulse faces are rendered this finely (frames per second) and this long (seconds), so
#: every phase bin averages many frames.
RENDER_FPS, RENDER_S = 100.0, 6.0


@dataclass(frozen=True, eq=False)
class FaceCycles:
    """One pulse's face at a few intensities.

    Attributes
    ----------
    levels : ndarray, shape (L,)
        The intensities of ``mean`` and ``cycle`` (others are interpolated, outside clamped).
    ids : tuple of int
        FAP ids of the columns.
    mean : ndarray, shape (L, d)
        The held display at each level (FAPU counts; 1e-5 rad for FAPs 48-50).
    cycle : ndarray, shape (L, N_BINS, d)
        The deviation from it at each phase bin.
    """

    levels: np.ndarray
    ids: tuple
    mean: np.ndarray
    cycle: np.ndarray

    def frame(self, intensity: float, phase_rad: float, envelope: float) -> np.ndarray:
        """The face (d,) at INT ``intensity``, pulse phase ``phase_rad`` (0 = a burst's peak)
        and ``envelope`` in [0, 1] (0 neutral, 1 in full laughter)."""
        levels = self.levels
        x = min(max(intensity, levels[0]), levels[-1])
        upper = int(np.searchsorted(levels, x, side="right"))
        upper = min(max(upper, 1), levels.size - 1)
        w = (x - levels[upper - 1]) / (levels[upper] - levels[upper - 1])
        position = (phase_rad / (2 * math.pi)) % 1.0 * N_BINS
        b0 = int(position) % N_BINS
        b1 = (b0 + 1) % N_BINS
        f = position - int(position)
        face = np.zeros(len(self.ids))
        for level, weight in ((upper - 1, 1.0 - w), (upper, w)):
            if weight:
                cycle = (1.0 - f) * self.cycle[level, b0] + f * self.cycle[level, b1]
                face += weight * (self.mean[level] + cycle)
        return envelope * face


def _fold(samples) -> tuple[np.ndarray, np.ndarray]:
    """(mean (d,), cycle (N_BINS, d)) of ``(values (n, d), times_s (n,), pulses_s)`` pooled."""
    chosen_values, chosen_bins = [], []
    for values, times, pulses in samples:
        peaks = np.asarray(pulses)
        gaps = np.diff(peaks)
        k = np.searchsorted(peaks, times, side="right") - 1
        inside = (k >= 1) & (k < peaks.size - 1)  # from the 2nd pulse on, before the last
        k = np.where(inside, k, 0)
        within_bout = gaps[k] <= GAP_FACTOR * np.median(gaps)
        use = inside & within_bout
        phase = (times[use] - peaks[k[use]]) / gaps[k[use]]
        chosen_values.append(values[use])
        chosen_bins.append(np.minimum((phase * N_BINS).astype(int), N_BINS - 1))
    values = np.concatenate(chosen_values)
    bins = np.concatenate(chosen_bins)
    cycle = np.full((N_BINS, values.shape[1]), np.nan)
    for b in range(N_BINS):
        if np.any(bins == b):
            cycle[b] = values[bins == b].mean(axis=0)
    for c in range(values.shape[1]):  # an empty bin (a very fast laugh): interpolate around
        column = cycle[:, c]
        known = np.flatnonzero(np.isfinite(column))
        if known.size < N_BINS:
            column[:] = np.interp(np.arange(N_BINS), known, column[known], period=N_BINS)
    cycle = (np.roll(cycle, 1, axis=0) + cycle + np.roll(cycle, -1, axis=0)) / 3.0
    mean = cycle.mean(axis=0)
    return mean, cycle - mean


def face_cycles(model=None, *, seed: int = 0, levels=LEVELS) -> FaceCycles | None:
    """Render the pulse faces of ``model`` (None when it has no face models).

    Each of ``levels`` is a laugh on demand of :data:`RENDER_S` seconds at :data:`RENDER_FPS`;
    the pooled cycle is smoothed over three bins around the circle. The result holds INT 0 and 1
    (the display gain being linear in INT, every intensity between is exact).
    """
    from .bundle import load_model

    bundle = load_model(model)
    if bundle.lips is None and bundle.upper_face is None:
        return None
    ids, samples = None, []
    for n, intensity in enumerate(levels):
        animation = laugh(intensity, RENDER_S, seed=seed + n, model=bundle, fps=RENDER_FPS)
        pulses = [p.time_s for p in animation.rhythm[0].pulses]
        if len(pulses) < 4:
            continue
        tracks = [animation.tracks[name] for name in ("lips", "upper_face", "head")
                  if name in animation.tracks]
        ids = tuple(i for track in tracks for i in track.ids)
        values = np.column_stack([track.values for track in tracks])
        times = np.arange(values.shape[0]) / animation.fps
        samples.append((values / display_gain(intensity), times, pulses))
    if ids is None:
        return None
    mean, cycle = _fold(samples)
    # the gain is linear in INT: its two ends interpolate every intensity exactly
    levels = np.array([0.0, 1.0])
    gains = np.array([display_gain(level) for level in levels])
    return FaceCycles(levels, ids, gains[:, None] * mean, gains[:, None, None] * cycle)
