"""Is a run of sound laughter? Speech and music around a laugh are marked silence, not bursts.

A laugh bout is a train of near-identical pulses (Bachorowski et al. 2001: laughter 'calls' are
repeated, mostly one vowel-like sound per bout; Ruch & Ekman 2001: forced exhalations, 4-6 per
second) separated by breathy h's or closures. Speech changes its vowel from one syllable to
the next and links syllables with voiced consonants; music holds voiced notes without breathy
gaps. Within each run of sound (frames apart by less than
:data:`~laughsynth.transcriber.decode.RUN_SILENCE_S` of silence):

* the **nuclei** are the intensity peaks the classifier's path puts in exhaled vocalic classes;
* two consecutive nuclei are **linked** (two pulses of one bout) when the stretch between them
  passes through an unvoiced frame (periodicity below :data:`GAP_VOICING`: an h) or dips deep
  (at least :data:`GAP_DEPTH_DB` below the lower nucleus: a closure), *and* their spectra
  (cepstra c1..c12 averaged over +-20 ms) lie within :data:`NUCLEUS_DISTANCE` of each other
  (Euclidean, in the features' units of 10 dB): the same vowel again;
* a run of at most :data:`NEIGHBOUR_MAX_NUCLEI` nuclei with breathy or deep gaps, within
  :data:`NEIGHBOUR_GAP_S` of laughter, is laughter (a bout's tail whose vowel drifts);
* a **chain** of at least :data:`MIN_CHAIN` linked nuclei is laughter, from the lowest point of
  the intensity before its first nucleus to the lowest point after its last (so its h's and
  the inhalation that closes it are kept); a run holding only two nuclei, linked, is a two-pulse
  laugh; a run with fewer than two nuclei (one "ha", a lone inhalation) is kept when it is
  shorter than :data:`MAX_SHORT_RUN_S` and holds at least :data:`MIN_SHORT_SOUND_S` of sound
  (within 20 dB of its loudest) in the short-time (25 ms) spectrum's level: the 85 ms intensity
  window spreads a click or a pop over 90 ms, the spectrum's does not.

Everything else in a run (speech, music, a lone syllable) becomes ``sil``, and is reported.
These thresholds are set by hand on synthetic trials (``scripts/transcriber_trials.py``), not
fitted: no recording of speech or music trained them, and a real phonetician should check the
silenced spans a transcript reports.
"""

from __future__ import annotations

import numpy as np

from ..arrays import percentile
from ..phonemes import VOCALIC
from .analysis import Frames
from .decode import RUN_SILENCE_S, runs_of
from .features import N_CEPSTRA, base_features
from .model import split_state
from .segmentation import Landmarks

#: A valley with periodicity below this is a breathy (h-like) gap.
GAP_VOICING = 0.45
#: A valley this far below the lower of its two peaks (dB) is a closure, laughter-like too.
GAP_DEPTH_DB = 6.0
#: Consecutive nuclei closer than this (cepstral distance, units of 10 dB) are the same sound.
NUCLEUS_DISTANCE = 2.0
#: Least nuclei in a chain of laughter (a run holding only two, linked, is laughter too).
MIN_CHAIN = 3
#: A run with fewer than two peaks is laughter only when shorter than this, seconds.
MAX_SHORT_RUN_S = 1.0
#: ... and only when it holds at least this much short-time sound, seconds.
MIN_SHORT_SOUND_S = 0.05
#: Short-time sound stands this far above the short-time level's 5th percentile, dB, and no
#: more than _SHORT_SOUND_RANGE_DB below the run's loudest short-time frame.
_SHORT_SOUND_MARGIN_DB = 6.0
_SHORT_SOUND_RANGE_DB = 20.0
#: A short run (at most this many nuclei) this close to a laughter span, seconds, is a bout of
#: the same laugh when its gaps are breathy or deep, whether or not its vowels repeat closely:
#: the last calls of a bout change their vowel as the pitch falls, and a laughter episode goes
#: on through pauses under a second (:data:`laughsynth.bursts.DEFAULT_EPISODE_SILENCE_S`).
NEIGHBOUR_MAX_NUCLEI = 2
NEIGHBOUR_GAP_S = 1.0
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


def nucleus_links(frames: Frames, cepstra: np.ndarray, peaks: np.ndarray,
                  *, repeat: bool = True) -> np.ndarray:
    """For each pair of consecutive nuclei: do they look like two pulses of one bout?

    True when the stretch between them is a breathy or deep gap and (with ``repeat``) their
    spectra repeat.
    """
    env = frames.envelope_db
    n = cepstra.shape[0]
    nuclei = np.array([cepstra[max(p - _NUCLEUS_HALF, 0): min(p + _NUCLEUS_HALF + 1, n)]
                       .mean(axis=0) for p in peaks])
    distance = np.linalg.norm(np.diff(nuclei, axis=0), axis=1)
    links = np.zeros(max(peaks.size - 1, 0), dtype=bool)
    for i, (left, right) in enumerate(zip(peaks[:-1], peaks[1:])):
        depth = min(env[left], env[right]) - float(np.min(env[left: right + 1]))
        breathy = float(np.min(frames.periodicity[left: right + 1])) < GAP_VOICING
        links[i] = (breathy or depth >= GAP_DEPTH_DB) and (
            not repeat or distance[i] < NUCLEUS_DISTANCE)
    return links


def laughter_spans(frames: Frames, peaks: np.ndarray, links: np.ndarray, first: int,
                   end: int) -> list[tuple[int, int]]:
    """Frame spans [a, b) of one run that are laughter: chains of linked nuclei.

    A chain of at least :data:`MIN_CHAIN` linked nuclei (or the run's only two nuclei, linked)
    is laughter; it reaches out to the lowest point of the intensity between its first nucleus
    and the nucleus before it (its h and the silence before belong to it), and likewise after
    its last (the inhalation that closes a bout), or to the run's ends.
    """
    env = frames.envelope_db
    spans: list[list[int]] = []
    last_kept = -2  # index of the last nucleus of the previous chain kept
    i = 0
    while i < peaks.size:
        j = i
        while j < links.size and links[j]:
            j += 1
        length = j - i + 1
        if length >= MIN_CHAIN or (length == 2 and peaks.size == 2):
            b = end if j == peaks.size - 1 else \
                peaks[j] + 1 + int(np.argmin(env[peaks[j] + 1: peaks[j + 1] + 1]))
            if last_kept == i - 1 and spans:  # two bouts with nothing else between them
                spans[-1][1] = int(b)
            else:
                a = first if i == 0 else \
                    peaks[i - 1] + int(np.argmin(env[peaks[i - 1]: peaks[i]]))
                spans.append([int(a), int(b)])
            last_kept = j
        i = j + 1
    return [(a, b) for a, b in spans]


def silence_non_laughter(path: np.ndarray, states: tuple[str, ...], frames: Frames,
                         landmarks: Landmarks) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """The path with every stretch judged not laughter set to ``sil``, and those stretches
    (start, end) in seconds."""
    sil = states.index("sil")
    silent = np.array([split_state(s)[0] == "sil" for s in states])[path]
    cepstra = base_features(frames, landmarks)[:, :N_CEPSTRA]
    classes = [split_state(s) for s in states]
    nucleus = np.array([c in VOCALIC and not inhaled for c, inhaled in classes])[path]
    keep = np.zeros(path.size, dtype=bool)
    level = 10.0 * np.log10(np.sum(10.0 ** (frames.mel_db / 10.0), axis=1))
    short_sound = level >= percentile(level, 5.0) + _SHORT_SOUND_MARGIN_DB
    neighbours = []  # short runs that are laughter if a laugh is next to them
    for first, end in _sound_runs(path, silent, frames.step_s):
        peaks = landmarks.peaks[(landmarks.peaks >= first) & (landmarks.peaks < end)]
        peaks = peaks[nucleus[peaks]]
        if peaks.size < 2:
            run_level = level[first:end]
            sounding = short_sound[first:end] & (run_level >= run_level.max()
                                                 - _SHORT_SOUND_RANGE_DB)
            keep[first:end] = ((end - first) * frames.step_s < MAX_SHORT_RUN_S
                               and np.count_nonzero(sounding) * frames.step_s
                               >= MIN_SHORT_SOUND_S)
            continue
        spans = laughter_spans(frames, peaks, nucleus_links(frames, cepstra, peaks), first, end)
        for a, b in spans:
            keep[a:b] = True
        if not spans and peaks.size <= NEIGHBOUR_MAX_NUCLEI and \
                np.all(nucleus_links(frames, cepstra, peaks, repeat=False)):
            neighbours.append((first, end))
    reach = int(round(NEIGHBOUR_GAP_S / frames.step_s))
    for first, end in neighbours:
        if np.any(keep[max(first - reach, 0):first]) or np.any(keep[end:end + reach]):
            keep[first:end] = True
    dropped = ~keep & ~silent
    path = np.where(dropped, sil, path)
    silenced = [((a - 0.5) * frames.step_s if a else 0.0,
                 min((b - 0.5) * frames.step_s, frames.duration_s))
                for a, b, value in runs_of(dropped) if value]
    return path, silenced
