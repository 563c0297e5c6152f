"""Where the sound is, and where its bursts peak: silence, the intensity's peaks and valleys.

A laugh burst ("ha") is one forced exhalation: the intensity rises on the h, peaks in the vowel
and falls before the next pulse (Ruch & Ekman 2001; Bachorowski et al. 2001: 'calls' separated
by dips). So, on the 10 ms intensity envelope (:mod:`laughsynth.transcriber.analysis`):

* **Noise floor**: the :data:`FLOOR_PERCENTILE` th percentile of the envelope (the quiet between
  bouts and around the laugh), but at most :data:`MAX_RANGE_DB` below the loudest frame (a
  recording with no silence at all still gets a floor). It moves with the recording's gain and
  background noise, so the thresholds below are relative to it.
* **Sound**: frames at least :data:`SOUND_MARGIN_DB` above the floor and no more than
  :data:`MAX_RANGE_DB` below the loudest frame. Everything else is silence for the transcriber
  (it may only be ``sil`` or a glottal stop).
* **Peaks**: local maxima of the envelope that stand at least :data:`PEAK_PROMINENCE_DB` above
  the higher of the two lowest points that separate them from a higher peak on either side
  (topographic prominence), and lie in sound. Each is a burst candidate; the deepest point
  between two consecutive peaks is the **valley** where one burst ends and the next begins.

References
----------
Bachorowski, Smoski & Owren (2001), The acoustic features of human laughter, JASA 110(3).
Ruch & Ekman (2001), The expressive pattern of laughter, in Kaszniak (ed.), Emotion, qualia and
consciousness, World Scientific, 426-443.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arrays import percentile

#: Percentile of the envelope taken as the noise floor.
FLOOR_PERCENTILE = 5.0
#: Sound must stand this far above the floor, dB (the h of a pulse is 8-12 dB below its vowel).
SOUND_MARGIN_DB = 6.0
#: Nothing more than this far below the loudest frame is sound, dB.
MAX_RANGE_DB = 55.0
#: A peak must stand this far above what separates it from higher peaks, dB.
PEAK_PROMINENCE_DB = 2.0


@dataclass(frozen=True, eq=False)
class Landmarks:
    """Silence, peaks and valleys of one envelope (frame indices on its grid).

    Attributes
    ----------
    floor_db, top_db : float
        Noise floor and loudest level of the envelope, dB.
    sound : ndarray of bool, shape (n,)
        Frames that hold sound.
    peaks : ndarray of int
        Prominent peaks in sound, in time order.
    prominence_db : ndarray of float
        Each peak's prominence, dB.
    """

    floor_db: float
    top_db: float
    sound: np.ndarray
    peaks: np.ndarray
    prominence_db: np.ndarray

    def valley_between(self, envelope_db, left: int, right: int) -> int:
        """The lowest frame strictly between frames ``left`` and ``right`` (the later one on ties
        is not preferred: the first minimum)."""
        if right - left < 2:
            return left + (right - left) // 2
        return left + 1 + int(np.argmin(envelope_db[left + 1: right]))


def noise_floor_db(envelope_db) -> tuple[float, float]:
    """(floor, top) of an envelope in dB (see the module docstring)."""
    envelope = np.asarray(envelope_db, dtype=float)
    top = float(envelope.max())
    floor = percentile(envelope, FLOOR_PERCENTILE)
    return max(floor, top - MAX_RANGE_DB), top


def prominences(envelope_db, peaks) -> np.ndarray:
    """Topographic prominence (dB) of each local maximum ``peaks`` (sorted frame indices).

    A peak's base on one side is the lowest point between it and the nearest higher point on
    that side (or the end of the envelope); its prominence is its height above the higher base.
    The nearest higher point is found among the local maxima alone, with a monotonic stack: a
    higher frame on the way implies a higher maximum with no lower point in between.
    """
    envelope = np.asarray(envelope_db, dtype=float)
    peaks = np.asarray(peaks, dtype=int)
    levels = envelope[peaks]
    bases = np.empty((2, peaks.size))
    for side, order in ((0, range(peaks.size)), (1, range(peaks.size - 1, -1, -1))):
        stack: list[int] = []
        for i in order:
            while stack and levels[stack[-1]] <= levels[i]:
                stack.pop()
            p = peaks[i]
            if stack:
                q = peaks[stack[-1]]
                span = envelope[q + 1: p] if side == 0 else envelope[p + 1: q]
            else:
                span = envelope[:p] if side == 0 else envelope[p + 1:]
            bases[side, i] = min(float(span.min()), levels[i]) if span.size else levels[i]
            stack.append(i)
    return levels - bases.max(axis=0)


def local_maxima(envelope_db) -> np.ndarray:
    """Frames higher than the previous one and at least as high as the next (plateaus once)."""
    e = np.asarray(envelope_db, dtype=float)
    if e.size < 3:
        return np.zeros(0, dtype=int)
    rising = e[1:-1] > e[:-2]
    not_falling_after = e[1:-1] >= e[2:]
    candidates = np.flatnonzero(rising & not_falling_after) + 1
    # a plateau: keep its first frame only when the plateau ends by falling
    keep = []
    for c in candidates:
        k = c
        while k + 1 < e.size and e[k + 1] == e[c]:
            k += 1
        if k + 1 >= e.size or e[k + 1] < e[c]:
            keep.append(c + (k - c) // 2)
    return np.asarray(keep, dtype=int)


def find_landmarks(envelope_db, prominence_db: float = PEAK_PROMINENCE_DB,
                   sound_margin_db: float = SOUND_MARGIN_DB) -> Landmarks:
    """Silence, prominent peaks and their prominences for one envelope.

    Parameters
    ----------
    envelope_db : array, shape (n,)
        Intensity in dB on a regular grid.
    prominence_db : float
        Least prominence of a burst peak, dB.
    sound_margin_db : float
        Sound stands this far above the noise floor, dB.

    Returns
    -------
    Landmarks
    """
    envelope = np.asarray(envelope_db, dtype=float)
    floor, top = noise_floor_db(envelope)
    sound = (envelope >= floor + sound_margin_db) & (envelope >= top - MAX_RANGE_DB)
    candidates = local_maxima(envelope)
    candidates = candidates[sound[candidates]] if candidates.size else candidates
    prominence = prominences(envelope, candidates)
    keep = prominence >= prominence_db
    return Landmarks(floor_db=floor, top_db=top, sound=sound, peaks=candidates[keep],
                     prominence_db=prominence[keep])
