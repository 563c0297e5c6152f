"""Transcribe a laugh from its audio alone: audio in, a pseudo-phoneme :class:`Transcript` out.

The audio comes in as it does for ``render`` (:func:`laughsynth.frontend.audio_samples`: any
rate and channel count, mixed to mono, clipped to full scale), is resampled to 16 kHz, measured
every 10 ms (:mod:`~laughsynth.transcriber.analysis`), gated into sound and silence with its
intensity peaks found (:mod:`~laughsynth.transcriber.segmentation`), classified frame by frame
and decoded (:mod:`~laughsynth.transcriber.decode`), and the runs of sound that are not laughter
are made silence (:mod:`~laughsynth.transcriber.laughter`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..frontend import audio_samples
from ..io.audio import resample
from ..transcript import Transcript
from .analysis import SAMPLE_RATE, Frames, analyze_frames
from .decode import decode_states, drop_short_vowels, lock_bursts, to_transcript
from .features import frame_features
from .laughter import silence_non_laughter
from .model import TranscriberModel, load_transcriber
from .segmentation import Landmarks, find_landmarks

#: Window of the moving mean removed from the samples (DC offset and drift), seconds.
DC_WINDOW_S = 0.05
#: The source name of an automatic transcript (``Transcript.source``).
AUTOMATIC_SOURCE = "automatic transcription"


@dataclass(frozen=True, eq=False)
class Transcription:
    """A transcript with what it was made from (for benchmarks and plots)."""

    transcript: Transcript
    frames: Frames
    landmarks: Landmarks
    path: np.ndarray          # state index of every 10 ms frame
    states: tuple[str, ...]
    silenced_runs: tuple      # (start_s, end_s) of runs of sound judged not laughter


def prepared(audio) -> tuple[np.ndarray, float, str | None]:
    """16 kHz mono samples, the original duration (s) and the file name of ``audio``.

    A DC offset or a slow drift (cheap microphones) is removed by subtracting the centred
    moving mean over :data:`DC_WINDOW_S` (see :func:`remove_dc`).
    """
    samples, rate, source = audio_samples(audio)
    duration = samples.size / rate
    return remove_dc(resample(samples, rate, SAMPLE_RATE)), duration, source


def remove_dc(samples16: np.ndarray) -> np.ndarray:
    """The samples minus their centred moving mean over :data:`DC_WINDOW_S` (fewer samples at
    the ends).

    A DC offset would otherwise turn the ends of the recording into steps the intensity reads as
    sound, and shift the zero crossings the features count. The moving mean's response is
    sinc(f * 50 ms): at most 5 % at 80 Hz and above (below the lowest laugh F0 measured, and
    well below the mel bands' 80 Hz floor), 1 at 0 Hz; a laugh is left as it is.
    """
    half = int(round(0.5 * DC_WINDOW_S * SAMPLE_RATE))
    sums = np.concatenate([[0.0], np.cumsum(samples16)])
    index = np.arange(samples16.size)
    low = np.maximum(index - half, 0)
    high = np.minimum(index + half + 1, samples16.size)
    return samples16 - (sums[high] - sums[low]) / (high - low)


def analyze_for_transcription(samples16: np.ndarray) -> tuple[Frames, Landmarks, np.ndarray]:
    """The measurements, landmarks and feature vectors of 16 kHz mono samples."""
    frames = analyze_frames(samples16)
    landmarks = find_landmarks(frames.envelope_db)
    return frames, landmarks, frame_features(frames, landmarks)


def transcribe_detailed(audio, *, model=None) -> Transcription:
    """:func:`transcribe` with its intermediate results (see :class:`Transcription`)."""
    transcriber: TranscriberModel = load_transcriber(model)
    samples16, duration, source = prepared(audio)
    frames, landmarks, features = analyze_for_transcription(samples16)
    path = decode_states(transcriber, features, landmarks.sound)
    path = lock_bursts(path, transcriber.states, frames.envelope_db, landmarks.peaks)
    path = drop_short_vowels(path, transcriber.states)
    path, silenced = silence_non_laughter(path, transcriber.states, frames, landmarks)
    name = AUTOMATIC_SOURCE if source is None else f"{AUTOMATIC_SOURCE} of {source}"
    transcript = to_transcript(path, transcriber.states, frames.step_s, duration, name)
    return Transcription(transcript, frames, landmarks, path, transcriber.states,
                         tuple(silenced))


def transcribe(audio, *, model=None) -> Transcript:
    """Transcribe a laugh into pseudo-phonemes from its audio alone.

    Parameters
    ----------
    audio : path or (ndarray, float)
        A file libsndfile reads (any rate, any channel count) or samples with their rate in Hz,
        as :func:`laughsynth.render` takes them.
    model : path, TranscriberModel or None
        A transcriber model directory (``laughsynth train-transcriber``), a model, or None for
        the shipped default (``models/transcriber``).

    Returns
    -------
    Transcript
        Contiguous segments from 0 s to the audio's end, labels = class names, inhalations
        flagged (a TextGrid written from it has its airflow tier filled in).

    Raises
    ------
    InputError
        Unreadable audio or a broken model directory.
    """
    return transcribe_detailed(audio, model=model).transcript


def read_and_transcribe(audio, *, model=None) -> tuple[tuple[np.ndarray, float], Transcript]:
    """The audio read once, as ``(samples, rate)``, and its transcript named after the file.

    What a render without a transcript needs: it renders from the very samples transcribed, so
    the file is read once.
    """
    samples, rate, source = audio_samples(audio)
    transcript = transcribe((samples, rate), model=model)
    if source is not None:
        transcript = replace(transcript, source=f"{transcript.source} of {source}")
    return (samples, rate), transcript
