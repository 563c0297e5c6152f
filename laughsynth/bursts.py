"""Laughter bursts, bouts and intensity: the controls of the rhythmic body model from the audio.

Definitions (paper §4.2: "F1 = the mean frequency of the laughter bursts", taken from the
phonetic transcription):

* **Burst** (one "ha"): one exhaled vocalic pseudo-phoneme (:data:`laughsynth.phonemes.VOCALIC`)
  together with the exhaled onset (:data:`laughsynth.phonemes.BURST_ONSETS`: fricative, plosive,
  glottal stop, click, nareal fricative) that immediately precedes it, if there is one. The burst
  starts at the onset (or at the vowel when it has none) and ends with the vowel. Each vocalic
  segment is its own burst, even when two follow each other directly. Inhaled segments are never
  bursts and never onsets.
* **Bout**: a maximal run of non-silent, exhaled segments; a silence shorter than
  ``max_pause_s`` does not split a bout, a longer one does, and an inhaled segment ends the bout
  (laugh pulses come in exhalation phases, separated by inhalations).
* **Burst rate** (Hz): 1 / the mean onset-to-onset interval between consecutive bursts of the
  same bout, pooled over all bouts. Intervals longer than twice the median interval are pauses
  between pulse trains, not pulse intervals, and are left out (laugh pulses are quasi-periodic;
  a transcript whose inhalations are not marked, e.g. a plain ``.lab``, would otherwise merge
  bouts and drag the rate down).
* **Laughter episodes**: runs of non-silent segments (inhalations included) separated by
  silences of at least ``min_silence_s`` (1 s); each is one rhythmic-movement episode, so the
  shoulders rest during a long silence. The laughter span is the first to the last non-silent
  segment.

Intensity (:func:`estimate_intensity`) combines loudness, the laugh's contrast with the
recording's floor and its pulses per bout; the last two do not depend on the recording's gain,
so a quietly recorded guffaw still reads as stronger than a giggle (see its docstring).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arrays import median, percentile
from .errors import InputError
from .phonemes import BURST_ONSETS, PHONEME_INDEX, VOCALIC
from .timeline import time_spans
from .transcript import Transcript

#: A silence at least this long (seconds) ends a bout.
DEFAULT_MAX_PAUSE_S = 0.35
#: Onset-to-onset intervals longer than this many median intervals are pauses, not pulses.
PAUSE_FACTOR = 2.0
#: A silence at least this long (seconds) separates two rhythmic-movement episodes.
DEFAULT_EPISODE_SILENCE_S = 1.0
#: Loudness mapping (Praat / Parselmouth intensity, dB re 2e-5 with samples taken as Pa).
#: A full-scale sine reads 90.97 dB and a -20 dBFS sine 70.97 dB, so 45 dB is a sine at about
#: -46 dBFS and 80 dB one at about -11 dBFS. Depends on the recording's gain.
LOUDNESS_RANGE_DB: tuple[float, float] = (45.0, 80.0)
#: Contrast mapping: the laughter's 95th-percentile intensity above the recording's floor (its
#: 5th percentile over every frame), in dB. Does not depend on the gain (both scale together).
CONTRAST_RANGE_DB: tuple[float, float] = (25.0, 65.0)
#: Pulses per bout mapping: intense laughter packs more pulses into each exhalation (Ruch &
#: Ekman 2001: up to 9-12). Does not depend on the gain.
PULSES_PER_BOUT_RANGE: tuple[float, float] = (2.0, 10.0)
#: Weights of loudness, contrast and pulses per bout in the intensity (they sum to 1).
LOUDNESS_WEIGHT = 0.3
CONTRAST_WEIGHT = 0.4
PULSES_WEIGHT = 0.3
_SIL = PHONEME_INDEX["sil"]


@dataclass(frozen=True)
class Burst:
    """One laughter burst ("ha"), seconds; ``bout`` numbers the bouts from 0."""

    start_s: float
    end_s: float
    bout: int = 0

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


def _check_pause(max_pause_s: float) -> float:
    try:
        pause = float(max_pause_s)
    except (TypeError, ValueError):
        pause = float("nan")
    if not (np.isfinite(pause) and pause >= 0):
        raise InputError(f"max_pause_s must be a number of seconds >= 0, got {max_pause_s!r}")
    return pause


def find_bursts(transcript: Transcript, max_pause_s: float = DEFAULT_MAX_PAUSE_S) -> list[Burst]:
    """Every burst of a transcript, in time order, with its bout number.

    Parameters
    ----------
    transcript : Transcript
    max_pause_s : float
        Silences at least this long (seconds) split bouts.

    Returns
    -------
    list of Burst
    """
    pause = _check_pause(max_pause_s)
    bursts: list[Burst] = []
    # one pass numbers the bouts and finds the bursts
    bout = -1
    open_bout = False
    silence_s = 0.0  # consecutive silences add up (gap filling can split one pause in two)
    onset = None  # the segment just before, when it is an exhaled onset
    for seg in transcript.segments:
        phoneme = seg.phoneme
        if phoneme == "sil":
            silence_s += seg.duration
            if silence_s >= pause:
                open_bout = False
        else:
            silence_s = 0.0
            if seg.inhaled:
                open_bout = False
            else:
                if not open_bout:
                    bout += 1
                    open_bout = True
                if phoneme in VOCALIC:
                    start = seg.start if onset is None else onset.start
                    bursts.append(Burst(float(start), float(seg.end), bout))
        onset = seg if phoneme in BURST_ONSETS and not seg.inhaled else None
    return bursts


def burst_rate_hz(transcript: Transcript, max_pause_s: float = DEFAULT_MAX_PAUSE_S) -> float | None:
    """Mean burst frequency (Hz) within bouts, or None when no bout holds two bursts.

    1 / mean of the onset-to-onset intervals between consecutive bursts of the same bout (all
    bouts pooled), leaving out intervals longer than :data:`PAUSE_FACTOR` times their median
    (pauses). With None the caller keeps the model's mean F1.
    """
    bursts = find_bursts(transcript, max_pause_s)
    intervals = np.array([
        later.start_s - earlier.start_s
        for earlier, later in zip(bursts, bursts[1:])
        if later.bout == earlier.bout
    ])
    if not intervals.size:
        return None
    pulses = intervals[intervals <= PAUSE_FACTOR * median(intervals)]
    return float(1.0 / np.mean(pulses))


def laughter_span(transcript: Transcript) -> tuple[float, float] | None:
    """(start, end) in seconds of the first to last non-silent segment; None if all silence."""
    voiced = [seg for seg in transcript.segments if seg.phoneme != "sil"]
    if not voiced:
        return None
    return float(voiced[0].start), float(voiced[-1].end)


def laughter_episodes(transcript: Transcript,
                      min_silence_s: float = DEFAULT_EPISODE_SILENCE_S) -> list[Transcript]:
    """The transcript cut into laughter episodes at silences of at least ``min_silence_s``.

    Returns one :class:`Transcript` per episode, holding its segments with their original times
    (its ``segments[0].start`` is the episode's start, ``segments[-1].end`` its end); empty for
    an all-silence transcript. Short silences stay inside their episode.
    """
    pause = _check_pause(min_silence_s)
    episodes: list[list] = []
    current: list = []
    silences: list = []  # the run of silences since the last sound
    for seg in transcript.segments:
        if seg.phoneme == "sil":
            silences.append(seg)
            continue
        # (most sounds follow a sound: no pause to add up)
        if current and (sum(x.duration for x in silences) if silences else 0.0) < pause:
            current.extend(silences)  # a short pause stays inside the episode
        elif current:
            episodes.append(current)
            current = []
        silences = []
        current.append(seg)
    if current:
        episodes.append(current)
    out = []
    for segs in episodes:
        while segs and segs[-1].phoneme == "sil":
            segs.pop()
        if segs:
            out.append(Transcript(tuple(segs), transcript.source))
    return out


def laughter_activity(transcript: Transcript, fps: float, n_frames: int,
                      min_silence_s: float = DEFAULT_EPISODE_SILENCE_S) -> np.ndarray:
    """1.0 on the frames inside a laughter episode (its short pauses included), else 0.0."""
    times = np.arange(int(n_frames)) / float(fps)
    active = np.zeros(times.shape)
    episodes = laughter_episodes(transcript, min_silence_s)
    # bisection on the frame grid: the cost grows with the frames, not episodes x frames
    for span in time_spans(times, [episode.segments[0].start for episode in episodes],
                           [episode.segments[-1].end for episode in episodes], ordered=True):
        active[span] = 1.0
    return active


#: The display gain of INT: 0.55 + 0.9 INT (1 at INT 0.5, the models' own scale).
DISPLAY_GAIN_AT_ZERO, DISPLAY_GAIN_SLOPE = 0.55, 0.9


def display_gain(intensity: float) -> float:
    """How much larger than the models' own output a laugh of INT ``intensity`` is shown.

    ``0.55 + 0.9 INT``: 1 at INT 0.5 (the face models' and the rhythm statistics' own scale),
    0.73 at 0.2 and 1.36 at 0.9, a 1.86-fold difference between a giggle and a guffaw. It
    scales the Duchenne display (:mod:`laughsynth.face.display`) and the body's slow movements
    (:mod:`laughsynth.body.burst_body`).
    """
    return DISPLAY_GAIN_AT_ZERO + DISPLAY_GAIN_SLOPE * float(intensity)


def _mapped(value: float, bounds: tuple[float, float]) -> float:
    low, high = bounds
    return float(np.clip((value - low) / (high - low), 0.0, 1.0))


def estimate_intensity(intensity_db, frame_classes, transcript: Transcript | None = None) -> float:
    """Laughter intensity INT in [0, 1] from the audio and the transcript (deterministic).

    INT = 0.3 a + 0.4 b + 0.3 c over the laughter (non-``sil``) frames, where

    * a, loudness: the energy mean 10 log10(mean(10^(dB/10))) of the laughter frames' intensity,
      mapped linearly from 45 dB -> 0 to 80 dB -> 1 and clipped. The intensity is Praat's
      (dB re 2e-5 with samples read as pascals), relative to digital full scale: a full-scale
      sine reads 91 dB, so 80 dB is a sine at -11 dBFS and 45 dB one at -46 dBFS. This term
      depends on the recording's gain.
    * b, contrast: the 95th percentile of the laughter frames' intensity minus the recording's
      floor (the 5th percentile of every frame), mapped from 25 dB -> 0 to 65 dB -> 1. A gain
      moves the laugh and its background together, so this term does not depend on it (a noisy
      background lowers it).
    * c, pulses per bout: the transcript's bursts divided by its bouts, mapped from 2 -> 0 to
      10 -> 1 (without a transcript, 0). Intense laughter packs more pulses into each forced
      exhalation (Ruch & Ekman 2001: up to 9-12); independent of the gain too.

    A recording 20 dB quieter thus loses at most 0.3 x 20 / 35 = 0.17 of INT, not all of it.
    No laughter frame gives 0. Non-finite intensities are ignored.

    Parameters
    ----------
    intensity_db : array, shape (n_frames,)
        Intensity per frame in dB (Parselmouth ``to_intensity``).
    frame_classes : array of int, shape (n_frames,)
        1-based pseudo-phoneme class of every frame (``Transcript.frame_classes``).
    transcript : Transcript, optional
        For the pulses per bout.

    Returns
    -------
    float in [0, 1]
    """
    level = np.asarray(intensity_db, dtype=float).reshape(-1)
    classes = np.asarray(frame_classes).reshape(-1)
    if classes.shape != level.shape:
        raise InputError(
            f"frame classes need one value per frame, got {classes.size} for {level.size}"
        )
    finite = np.isfinite(level)
    laughing = (classes != _SIL) & finite
    if not laughing.any():
        return 0.0
    mean_db = 10.0 * np.log10(np.mean(10.0 ** (level[laughing] / 10.0)))
    contrast_db = percentile(level[laughing], 95) - percentile(level[finite], 5)
    pulses = 0.0
    if transcript is not None:
        bursts = find_bursts(transcript)
        if bursts:
            pulses = len(bursts) / len({burst.bout for burst in bursts})
    return float(np.clip(LOUDNESS_WEIGHT * _mapped(mean_db, LOUDNESS_RANGE_DB)
                         + CONTRAST_WEIGHT * _mapped(contrast_db, CONTRAST_RANGE_DB)
                         + PULSES_WEIGHT * _mapped(pulses, PULSES_PER_BOUT_RANGE), 0.0, 1.0))
