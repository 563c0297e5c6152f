"""Is a run of sound laughter? Speech and music around a laugh are marked silence, not bursts.

A laugh bout is a train of near-identical pulses (Bachorowski et al. 2001: laughter 'calls' are
repeated, mostly one vowel-like sound per bout; Ruch & Ekman 2001: forced exhalations, 4-6 per
second) separated by breathy h's or closures. Speech changes its vowel from one syllable to
the next and links syllables with voiced consonants; music holds voiced notes without breathy
gaps. Each run of sound (frames apart by less than
:data:`~laughsynth.transcriber.decode.RUN_SILENCE_S` of silence) is judged whole on its
intensity peaks:

* **nuclei**: the intensity peaks the classifier's path puts in exhaled vocalic classes;
* **breathy gaps**: the share of the stretches between consecutive nuclei that pass through an
  unvoiced frame (periodicity below :data:`GAP_VOICING`) or dip deep (at least
  :data:`GAP_DEPTH_DB` below the lower nucleus);
* **repeated nucleus**: the share of consecutive peaks whose spectra (cepstra c1..c12 averaged
  over +-20 ms) lie within :data:`NUCLEUS_DISTANCE` of each other (Euclidean, in the features'
  units of 10 dB);
* **laughter frames**: the share of the run's frames the classifier put in laughter states.

A run with two or more nuclei is laughter when both shares reach :data:`MIN_SHARE`; a run with
fewer (one "ha", a lone inhalation) when it is shorter than :data:`MAX_SHORT_RUN_S`.
These thresholds are set by hand on synthetic trials (``scripts/transcriber_trials.py``), not
fitted: no recording of speech or music trained them, and a real phonetician should check the
silenced spans a transcript reports.
"""

from __future__ import annotations

import numpy as np

from ..phonemes import VOCALIC
from .analysis import Frames
from .decode import RUN_SILENCE_S, runs_of
from .features import N_CEPSTRA, base_features
from .model import split_state
from .segmentation import Landmarks

#: A valley with periodicity below this is a breathy (h-like) gap.
GAP_VOICING = 0.45
#: A valley this far below the lower of its two peaks (dB) is a closure, laughter-like too.
GAP_DEPTH_DB = 10.0
#: Consecutive nuclei closer than this (cepstral distance, units of 10 dB) are the same sound.
NUCLEUS_DISTANCE = 2.0
#: Least share of laughter-like gaps and repeated nuclei in a run of laughter.
MIN_SHARE = 0.5
#: A run with fewer than two peaks is laughter only when shorter than this, seconds.
MAX_SHORT_RUN_S = 1.0
#: Frames either side of a peak averaged into its nucleus spectrum.
_NUCLEUS_HALF = 2


def _sound_runs(path: np.ndarray, silence: np.ndarray, step_s: float) -> list[tuple[int, int]]:
    """(first, end) frames of the runs of non-silent frames, joined across short silences."""
    runs: list[list[int]] = []
    gap = int(round(RUN_SILENCE_S / step_s))
    for first, end, is_silent in runs_of(silence):
        if is_silent:
            continue
        if runs and first - runs[-1][1] < gap:
            runs[-1][1] = end
        else:
            runs.append([first, end])
    return [(a, b) for a, b in runs]


def run_evidence(frames: Frames, landmarks: Landmarks, cepstra: np.ndarray, nucleus: np.ndarray,
                 first: int, end: int) -> tuple[int, float, float]:
    """(nuclei, share of laughter-like gaps, share of repeated nuclei) of frames [first, end).

    ``nucleus`` marks the frames the path put in exhaled vocalic states: only peaks there are
    nuclei (the h or nareal onset of a pulse, and an inhalation, may peak too, but they are not
    the repeated vowel).
    """
    peaks = landmarks.peaks[(landmarks.peaks >= first) & (landmarks.peaks < end)]
    peaks = peaks[nucleus[peaks]]
    if peaks.size < 2:
        return int(peaks.size), 0.0, 0.0
    env = frames.envelope_db
    gaps = []
    for left, right in zip(peaks[:-1], peaks[1:]):
        valley = left + int(np.argmin(env[left: right + 1]))
        depth = min(env[left], env[right]) - env[valley]
        breathy = np.min(frames.periodicity[left: right + 1]) < GAP_VOICING
        gaps.append(breathy or depth >= GAP_DEPTH_DB)
    n = cepstra.shape[0]
    nuclei = np.array([cepstra[max(p - _NUCLEUS_HALF, 0): min(p + _NUCLEUS_HALF + 1, n)]
                       .mean(axis=0) for p in peaks])
    distance = np.linalg.norm(np.diff(nuclei, axis=0), axis=1)
    return int(peaks.size), float(np.mean(gaps)), float(np.mean(distance < NUCLEUS_DISTANCE))


def silence_non_laughter(path: np.ndarray, states: tuple[str, ...], frames: Frames,
                         landmarks: Landmarks) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """The path with every run judged not laughter set to ``sil``, and those runs (seconds)."""
    sil = states.index("sil")
    silent = np.array([split_state(s)[0] == "sil" for s in states])[path]
    cepstra = base_features(frames, landmarks)[:, :N_CEPSTRA]
    classes = [split_state(s) for s in states]
    nucleus = np.array([c in VOCALIC and not inhaled for c, inhaled in classes])[path]
    path = path.copy()
    silenced = []
    for first, end in _sound_runs(path, silent, frames.step_s):
        n_nuclei, gaps, repeats = run_evidence(frames, landmarks, cepstra, nucleus,
                                               first, end)
        if n_nuclei >= 2:
            laughter = gaps >= MIN_SHARE and repeats >= MIN_SHARE
        else:
            laughter = (end - first) * frames.step_s < MAX_SHORT_RUN_S
        if not laughter:
            path[first:end] = sil
            silenced.append(((first - 0.5) * frames.step_s if first else 0.0,
                             min((end - 0.5) * frames.step_s, frames.duration_s)))
    return path, silenced
