"""The analysis every path shares: audio -> 16 kHz -> prosody -> features -> frame classes.

``render``, ``train`` and the live player all call :func:`analyze_laugh`, so a model is trained
on exactly the features it is later driven with. Audio comes in one way whatever its form: a
file and the same samples given as an array give the same :class:`Laugh` (both are mixed to
mono, integer PCM is scaled to [-1, 1], samples above full scale are clipped with a warning).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .features import FeatureNormalization, contextual_features
from .io.audio import (
    GRETA_SAMPLE_RATE,
    clip_to_full_scale,
    load_audio,
    load_audio_resampled,
    remember_wav,
    resample,
)
from .prosody import DEFAULT_ANALYSIS_STEP_S, AnalysisSound, Prosody
from .timeline import n_frames_for
from .transcript import Transcript
from .validation import check_fps, check_sample_rate

#: Channel counts above this in an array given as (n_samples, n_channels) are taken for a
#: transposed array (no recording has that many channels and that few samples).
_MAX_CHANNELS = 16


@dataclass(frozen=True, eq=False)
class Laugh:
    """One laugh analysed on the animation frame grid (frame k at t = k / fps).

    Attributes
    ----------
    samples : ndarray, shape (n_samples,)
        Mono float samples in [-1, 1] at ``sample_rate``.
    sample_rate : int
        16000 Hz, the rate Greta plays and the prosody is measured at.
    duration_s : float
        Duration of the audio as given (before resampling), seconds.
    transcript : Transcript
        The transcript, padded or trimmed to the audio's duration.
    prosody : Prosody
        F0 and intensity per frame.
    features : ndarray, shape (n_frames, 2)
        The face models' contextual features (see :mod:`laughsynth.features`).
    frame_classes : ndarray of int, shape (n_frames,)
        1-based pseudo-phoneme class of every frame.
    fps : float
    """

    samples: np.ndarray
    sample_rate: int
    duration_s: float
    transcript: Transcript
    prosody: Prosody
    features: np.ndarray
    frame_classes: np.ndarray
    fps: float

    @property
    def n_frames(self) -> int:
        """Frames covering the audio, the frame at its very end included."""
        return int(self.frame_classes.shape[0])


def audio_samples(audio) -> tuple[np.ndarray, float, str | None]:
    """(mono samples in [-1, 1], their rate in Hz, the file or None) from a path or an array.

    Parameters
    ----------
    audio : path-like or (array_like, float)
        A file libsndfile reads, or samples with their rate: shape (n,) or (n, channels),
        float (full scale 1) or integer PCM (scaled to [-1, 1] as libsndfile does).
    """
    if isinstance(audio, (str, Path)):
        samples, rate = load_audio(audio)
        return samples, float(rate), str(audio)
    try:
        data, rate = audio
    except (TypeError, ValueError):
        raise InputError("audio must be a path or a (samples, sample_rate) pair") from None
    rate = check_sample_rate(rate)
    try:
        samples = np.asarray(data)
    except (TypeError, ValueError):
        raise InputError("audio samples must be an array of numbers") from None
    if samples.dtype.kind in "iu":  # integer PCM: scale to [-1, 1] as libsndfile does
        info = np.iinfo(samples.dtype)
        middle = (int(info.max) + int(info.min) + 1) / 2
        samples = (samples.astype(np.float64) - middle) / (int(info.max) + 1 - middle)
    elif samples.dtype.kind != "f":
        raise InputError(f"audio samples must be numbers, not {samples.dtype}")
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim == 2:
        if samples.shape[1] > _MAX_CHANNELS and samples.shape[0] <= _MAX_CHANNELS:
            raise InputError(f"audio samples of shape {samples.shape}: expected "
                             "(n_samples, n_channels), e.g. transpose them")
        samples = samples.mean(axis=1)
    if samples.ndim != 1 or samples.size == 0:
        raise InputError(f"audio samples must be a non-empty 1-D or (samples, channels) array, "
                         f"not of shape {samples.shape}")
    if not np.all(np.isfinite(samples)):
        raise InputError("audio samples hold NaN or infinite values")
    return clip_to_full_scale(samples, "audio samples"), rate, None


def transcript_for(transcript, *, tier=None, unknown_labels: str = "error",
                   extra_labels: dict | None = None) -> Transcript:
    """A :class:`Transcript` as it is, or one read from a file."""
    if isinstance(transcript, Transcript):
        return transcript
    from .io.transcripts import read_transcript

    return read_transcript(transcript, tier=tier, unknown=unknown_labels,
                           extra_labels=extra_labels)


def analyze_laugh(audio, transcript, *, fps: float = 25.0,
                  normalization: FeatureNormalization | None = None, tier=None,
                  unknown_labels: str = "error", extra_labels: dict | None = None) -> Laugh:
    """Read, resample and measure a laugh on the frame grid.

    Parameters
    ----------
    audio : path-like or (array_like, float)
        See :func:`audio_samples`.
    transcript : path-like or Transcript
        HTK ``.lab``, Praat ``.TextGrid``, Audacity ``.txt`` or ``.json``; fitted to the audio's
        duration (a small mismatch is padded or trimmed with a warning, a large one refused).
    fps : float
        Frames per second of the grid.
    normalization : FeatureNormalization, optional
        How prosody becomes the features (a model bundle's; default the standard one).
    tier, unknown_labels, extra_labels
        Transcript reading options (see :func:`laughsynth.io.transcripts.read_transcript`).

    Returns
    -------
    Laugh
    """
    fps = check_fps(fps, low=1.0, high=1000.0)
    greta_wav = None
    if isinstance(audio, (str, Path)):
        # resampled while it is read: the file's own rate is never held whole
        read = load_audio_resampled(audio, GRETA_SAMPLE_RATE)
        samples, rate, greta_wav = read.samples, GRETA_SAMPLE_RATE, read.greta_wav
        duration = read.n_file_samples / read.file_rate
        del read
    else:
        samples, rate, _source = audio_samples(audio)
        duration = samples.size / rate
    script = _fitted(transcript_for(transcript, tier=tier, unknown_labels=unknown_labels,
                                    extra_labels=extra_labels), duration)
    samples = resample(samples, rate, GRETA_SAMPLE_RATE)  # the samples themselves at 16 kHz
    n_frames = n_frames_for(duration, fps)
    step = min(DEFAULT_ANALYSIS_STEP_S, 0.5 / fps)  # what extract_prosody takes by default
    sound = AnalysisSound(samples, GRETA_SAMPLE_RATE, time_step_s=step)
    # Praat's copy becomes the laugh's samples (float64): ours goes before the analysis runs
    del samples
    samples = sound.samples
    if greta_wav is not None:
        remember_wav(samples, greta_wav)
    prosody = sound.prosody(fps, n_frames)
    return Laugh(
        samples=samples, sample_rate=GRETA_SAMPLE_RATE, duration_s=duration,
        transcript=script, prosody=prosody,
        features=contextual_features(prosody, normalization),
        frame_classes=script.frame_classes(fps, n_frames), fps=fps,
    )


def _fitted(script: Transcript, duration_s: float) -> Transcript:
    """``script`` fitted to the audio's duration, its warnings pointing at the caller's caller."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        script = script.fit_to_duration(duration_s)
    for w in caught:  # re-issued so that they point at the caller
        warnings.warn(str(w.message), UserWarning, stacklevel=3)
    return script


def laugh_from_prosody(prosody: Prosody, duration_s: float, transcript, *,
                       normalization: FeatureNormalization | None = None, tier=None,
                       unknown_labels: str = "error",
                       extra_labels: dict | None = None) -> Laugh:
    """The :class:`Laugh` :func:`analyze_laugh` gives, from its prosody measured before (a
    training cache), without the audio: its ``samples`` are empty.

    Parameters
    ----------
    prosody : Prosody
        As :func:`analyze_laugh` measured it (its ``fps`` and frame count are the laugh's).
    duration_s : float
        The audio's duration, seconds.
    transcript, normalization, tier, unknown_labels, extra_labels
        As for :func:`analyze_laugh`.
    """
    script = _fitted(transcript_for(transcript, tier=tier, unknown_labels=unknown_labels,
                                    extra_labels=extra_labels), float(duration_s))
    return Laugh(
        samples=np.zeros(0), sample_rate=GRETA_SAMPLE_RATE, duration_s=float(duration_s),
        transcript=script, prosody=prosody,
        features=contextual_features(prosody, normalization),
        frame_classes=script.frame_classes(prosody.fps, prosody.n_frames), fps=prosody.fps,
    )
