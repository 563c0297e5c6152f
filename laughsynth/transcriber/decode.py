"""From frame scores to a transcript: Viterbi path, segments, bursts locked to intensity peaks.

1. **Silence gate.** Frames that hold no sound
   (:func:`~laughsynth.transcriber.segmentation.find_landmarks`) may only be ``sil`` or a
   glottal stop (a glottal stop *is* a short silence inside a bout).
2. **Viterbi.** The most probable state sequence under the model's frame likelihoods (scaled by
   its acoustic weight) and its frame-to-frame transition probabilities.
3. **Segments.** Runs of one state become segments; frame k covers
   [(k - 1/2) step, (k + 1/2) step], clipped to the audio.
4. **Bursts locked to the intensity peaks.** A burst (an exhaled vocalic segment, see
   :mod:`laughsynth.bursts`) that holds two or more prominent intensity peaks is two pulses the
   path merged: it is cut at the deepest valley between them. A burst whose loudest frame lies
   in its onset (the h before it) has its vowel start moved back to that frame, so every burst's
   intensity peak lies in its vowel, where the body's pulse and the jaw lock to it. A vocalic
   segment shorter than :data:`MIN_VOWEL_FRAMES` frames is merged into the segment before it.
5. **Laughter or something else.** Runs of sound separated by at least
   :data:`RUN_SILENCE_S` of silence are judged whole (:func:`laughter_runs`); those that do not
   look like laughter (speech, music) become ``sil``.
"""

from __future__ import annotations

import numpy as np

from ..phonemes import VOCALIC
from ..transcript import Segment, Transcript
from .model import TranscriberModel, split_state

#: Stand-in for log(0), finite so that sums stay ordered.
_IMPOSSIBLE = -1e12
#: Silence (seconds) that separates two runs judged one by one.
RUN_SILENCE_S = 0.3
#: A valley must lie this far (dB) below the lower of the two peaks it separates to split a burst.
SPLIT_DEPTH_DB = 3.0
#: Fewest frames of a vocalic segment (30 ms): a shorter one is merged into its neighbour, and a
#: burst is split only where both pieces keep this many.
MIN_VOWEL_FRAMES = 3


def viterbi(log_emissions: np.ndarray, log_transitions: np.ndarray,
            log_start: np.ndarray) -> np.ndarray:
    """Most probable state path, shape (n,), for (n, K) emission and (K, K) transition scores."""
    n, k = log_emissions.shape
    back = np.zeros((n, k), dtype=np.intp)
    score = log_start + log_emissions[0]
    flat = np.arange(k) * k  # offsets into the flattened (K, K) candidates, column-major
    transitions_t = np.ascontiguousarray(log_transitions.T)
    for t in range(1, n):
        candidates = transitions_t + score  # row j: every predecessor of state j
        best = candidates.argmax(axis=1)
        back[t] = best
        score = candidates.ravel()[flat + best] + log_emissions[t]
    path = np.empty(n, dtype=np.int64)
    path[-1] = int(np.argmax(score))
    for t in range(n - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path


def decode_states(model: TranscriberModel, features: np.ndarray, sound: np.ndarray) -> np.ndarray:
    """The Viterbi state index of every frame, silent frames gated to sil / glottal stop."""
    emissions = model.acoustic_weight * model.log_likelihoods(features)
    allowed_in_silence = np.array([split_state(s)[0] in ("sil", "glotstop") for s in model.states])
    emissions[np.ix_(~sound, ~allowed_in_silence)] = _IMPOSSIBLE
    return viterbi(emissions, model.log_transitions, model.log_priors)


def runs_of(values: np.ndarray) -> list[tuple[int, int, int]]:
    """(first frame, last frame + 1, value) of every run of equal values."""
    values = np.asarray(values)
    if values.size == 0:
        return []
    edges = np.flatnonzero(values[1:] != values[:-1]) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [values.size]])
    return [(int(a), int(b), int(values[a])) for a, b in zip(starts, ends)]


def lock_bursts(path: np.ndarray, states: tuple[str, ...], envelope_db: np.ndarray,
                peaks: np.ndarray) -> np.ndarray:
    """Cut merged bursts at their valleys and move each burst's peak into its vowel (step 4)."""
    path = path.copy()
    classes = [split_state(s) for s in states]
    vocalic = np.array([c in VOCALIC and not inhaled for c, inhaled in classes])
    onset_like = np.array([c in ("fricative", "plosive", "ne", "click") and not inhaled
                           for c, inhaled in classes])
    fricative = states.index("fricative") if "fricative" in states else None
    glotstop = states.index("glotstop") if "glotstop" in states else None
    cut_state = glotstop if glotstop is not None else fricative
    for start, end, state in runs_of(path):
        if not vocalic[state]:
            continue
        inside = peaks[(peaks >= start) & (peaks < end)]
        if cut_state is not None:
            for left, right in zip(inside[:-1], inside[1:]):
                if right - left < 3:
                    continue
                valley = left + 1 + int(np.argmin(envelope_db[left + 1: right]))
                lower = min(envelope_db[left], envelope_db[right])
                pieces_long = min(valley - start, end - valley - 1) >= MIN_VOWEL_FRAMES
                if pieces_long and lower - envelope_db[valley] >= SPLIT_DEPTH_DB:
                    path[valley] = cut_state  # a one-frame closure between two pulses
        # the onset before this vowel: if the burst's loudest frame is there, the vowel starts
        onset_start = start
        while onset_start > 0 and onset_like[path[onset_start - 1]]:
            onset_start -= 1
        if onset_start < start:
            loudest = onset_start + int(np.argmax(envelope_db[onset_start:end]))
            if loudest < start:
                path[loudest:start] = state
    return path


def drop_short_vowels(path: np.ndarray, states: tuple[str, ...]) -> np.ndarray:
    """Vocalic runs shorter than :data:`MIN_VOWEL_FRAMES` take the state before them (after
    them at the start): no pulse is that short, and each vocalic segment counts as a burst."""
    path = path.copy()
    vocalic = np.array([split_state(s)[0] in VOCALIC for s in states])
    runs = runs_of(path)
    for k, (start, end, state) in enumerate(runs):
        if vocalic[state] and end - start < MIN_VOWEL_FRAMES and len(runs) > 1:
            path[start:end] = path[start - 1] if start > 0 else runs[k + 1][2]
    return path


def to_transcript(path: np.ndarray, states: tuple[str, ...], step_s: float,
                  duration_s: float, source: str) -> Transcript:
    """Segments of a state path (step 3), labels = class names, inhalations flagged."""
    segments = []
    for first, end, state in runs_of(path):
        start_s = 0.0 if first == 0 else (first - 0.5) * step_s
        end_s = duration_s if end == path.size else min((end - 0.5) * step_s, duration_s)
        if end_s <= start_s:
            continue
        phoneme, inhaled = split_state(states[state])
        segments.append(Segment(start_s, end_s, phoneme, inhaled, phoneme))
    if segments and segments[-1].end < duration_s:
        last = segments[-1]
        segments[-1] = Segment(last.start, duration_s, last.phoneme, last.inhaled, last.label)
    return Transcript.from_segments(segments, source)
