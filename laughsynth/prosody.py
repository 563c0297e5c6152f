"""Per-frame prosody of a laugh (F0 and intensity, via Parselmouth/Praat) and its normalization.

:func:`extract_prosody` measures F0 (Hz, 0 = unvoiced) and intensity (dB, as Praat reports it)
on a fine analysis grid (10 ms by default) and puts them on the animation frame grid
``t_k = k / fps``. :mod:`laughsynth.features` turns a :class:`Prosody` into the speaker- and
gain-independent features the face models use (SPEC §3).

Pitch method
------------
Praat >= 6.4 recommends "To Pitch (filtered autocorrelation)" for intonation. Parselmouth 0.4.x
bundles Praat 6.1, which predates it, so we use "To Pitch (ac)" (raw autocorrelation, Boersma
1993): Praat's preferred intonation method from 1993 to 2023, and the one its manual points to
for signals that need non-standard settings. Laughter reaches 700-900 Hz, above Praat's standard
600 Hz ceiling, hence the 1000 Hz ceiling; the other settings are Praat's standard values
(voicing threshold 0.45, octave cost 0.01, octave-jump cost 0.35, voiced/unvoiced cost 0.14,
Hanning window of 3 periods of the pitch floor, i.e. 40 ms at 75 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .io.audio import all_finite
from .io.signals import HeldSignals
from .validation import (
    check_integer,
    check_positive,
    check_sample_rate,
    check_unit_interval,
)

INTENSITY_FLOOR_DB = 0.0
"""Lowest intensity reported, in dB re 2e-5 (Praat's reference, samples read as pascal).

Praat reports -300 dB for digital silence; 0 dB is a sample amplitude of 2e-5, below the 16-bit
quantization step (3.05e-5), so nothing audible is lost by flooring there and no -300 dB outlier
reaches the models.
"""

DEFAULT_ANALYSIS_STEP_S = 0.01
"""Analysis step in seconds of the Praat pitch and intensity analyses (finer than 25-60 fps)."""


@dataclass
class Prosody:
    """F0 and intensity on the animation frame grid (frame k at t = k / fps seconds).

    Attributes
    ----------
    fps : float
        Frames per second.
    f0_hz : ndarray of float, shape (n_frames,)
        Fundamental frequency in Hz; 0.0 in unvoiced frames.
    intensity_db : ndarray of float, shape (n_frames,)
        Intensity in dB as Praat reports it (re 2e-5, samples read as pascal, so a full-scale sine
        is about 91 dB), floored at :data:`INTENSITY_FLOOR_DB`; never NaN or infinite.
    envelope_db : ndarray of float or None
        The same intensity on the finer analysis grid, sample k at t = k * ``envelope_step_s``
        from 0 to the end of the audio (what times the body's pulses to the bursts).
    envelope_step_s : float or None
        Step of ``envelope_db``, seconds.
    """

    fps: float
    f0_hz: np.ndarray
    intensity_db: np.ndarray
    envelope_db: np.ndarray | None = None
    envelope_step_s: float | None = None

    def __post_init__(self):
        self.fps = float(self.fps)
        self.f0_hz = np.asarray(self.f0_hz, dtype=float).reshape(-1)
        self.intensity_db = np.asarray(self.intensity_db, dtype=float).reshape(-1)
        if self.f0_hz.shape != self.intensity_db.shape:
            raise ValueError(
                f"f0_hz and intensity_db differ in length: "
                f"{self.f0_hz.shape[0]} vs {self.intensity_db.shape[0]}"
            )

    @property
    def voiced(self) -> np.ndarray:
        """Boolean mask of voiced frames (F0 > 0)."""
        return self.f0_hz > 0

    @property
    def n_frames(self) -> int:
        return int(self.f0_hz.shape[0])

    @property
    def times(self) -> np.ndarray:
        """Frame times in seconds, ``k / fps``."""
        return np.arange(self.n_frames) / self.fps


def extract_prosody(
    samples,
    sample_rate,
    fps: float = 25.0,
    n_frames: int | None = None,
    pitch_floor_hz: float = 75.0,
    pitch_ceiling_hz: float = 1000.0,
    time_step_s: float | None = None,
    voicing_threshold: float = 0.45,
) -> Prosody:
    """Measure F0 and intensity of mono samples and put them on the frame grid ``k / fps``.

    Parameters
    ----------
    samples : array_like of float, shape (n_samples,)
        Mono samples, full scale = 1 (e.g. from :func:`laughsynth.io.audio.load_audio`).
    sample_rate : float
        Sample rate in Hz.
    fps : float
        Frames per second of the output grid.
    n_frames : int, optional
        Number of output frames; default ``floor(duration * fps) + 1`` (the frame at the very end
        included). Frames past the end of the audio are unvoiced, at the intensity floor.
    pitch_floor_hz : float
        Lowest F0 candidate in Hz; also sets the window lengths (pitch: 3 / floor = 40 ms,
        intensity: effective 3.2 / floor = 43 ms at 75 Hz).
    pitch_ceiling_hz : float
        Highest F0 candidate in Hz (1000 Hz: laughter reaches 700-900 Hz).
    time_step_s : float, optional
        Analysis step in seconds; default ``min(0.01, 0.5 / fps)`` so the analysis is always at
        least twice as fine as the frame grid.
    voicing_threshold : float
        Praat's voicing threshold (fraction of periodic energy; raise it for fewer voiced frames).

    Returns
    -------
    Prosody
        F0: value of the nearest analysis frame (no interpolation, so unvoiced gaps stay
        unvoiced). Intensity: linear interpolation between analysis frames.

    Notes
    -----
    The audio is padded with half a window of zeros at each end (at least ~0.06 s) so that every
    frame from t = 0 to the last sample has an analysis value, and so that very short sounds
    (shorter than Praat's window) can still be analysed. Silence gives no voiced frames and the
    intensity floor, never NaN.
    """
    fps = check_positive(fps, "fps")
    if time_step_s is None:
        time_step_s = min(DEFAULT_ANALYSIS_STEP_S, 0.5 / fps)
    sound = AnalysisSound(samples, sample_rate, pitch_floor_hz=pitch_floor_hz,
                          time_step_s=time_step_s)
    return sound.prosody(fps, n_frames, pitch_ceiling_hz=pitch_ceiling_hz,
                         voicing_threshold=voicing_threshold)


class AnalysisSound:
    """Mono samples copied into a Praat Sound, padded for the analysis: the one float64 copy
    of the signal a render holds.

    Praat centres its analysis frames in the sound and needs a whole window inside it (the
    intensity window is 6.4 / floor physical seconds, the pitch window 3 / floor): padding each
    end by half the longer window plus two steps puts analysis frames on [0, duration].

    Parameters
    ----------
    samples : array_like of float, shape (n_samples,)
        Mono samples, full scale = 1; float32 or float64 (copied as they are: no float64 copy
        of a float32 array is made on the way).
    sample_rate : float
        Hz.
    pitch_floor_hz : float
        Lowest F0 candidate, Hz (it sets the window lengths, so the padding).
    time_step_s : float
        Analysis step, seconds.

    Attributes
    ----------
    samples : ndarray of float64, shape (n_samples,)
        The samples inside Praat's Sound (a read-only view that keeps the Sound alive): what a
        caller keeps instead of its own copy.
    sample_rate, pitch_floor_hz, time_step_s : float
    """

    def __init__(self, samples, sample_rate, *, pitch_floor_hz: float = 75.0,
                 time_step_s: float = DEFAULT_ANALYSIS_STEP_S):
        with HeldSignals():  # pybind11 turns a Ctrl-C during this import into an ImportError
            import parselmouth

        self.sample_rate = check_sample_rate(sample_rate)
        self.pitch_floor_hz = check_positive(pitch_floor_hz, "pitch_floor_hz")
        self.time_step_s = check_positive(time_step_s, "time_step_s")
        samples = np.asarray(samples)
        if samples.dtype not in (np.float32, np.float64):
            samples = samples.astype(np.float64)
        if samples.ndim != 1:
            raise InputError(f"samples must be mono (1-D), not of shape {samples.shape}")
        if not all_finite(samples):
            raise InputError("samples hold NaN or infinite values")
        pad_s = 0.5 * 6.4 / self.pitch_floor_hz + 2 * self.time_step_s
        self._pad = pad = int(np.ceil(pad_s * self.sample_rate))
        # a Sound of zeros (calloc'd pages, not resident until written) filled in place through
        # its writable view: Praat's copy is the only one made
        self._sound = parselmouth.Sound(np.zeros((1, samples.size + 2 * pad)),
                                        sampling_frequency=self.sample_rate)
        view = self._sound.as_array()[0, pad:pad + samples.size]
        view[...] = samples
        view.setflags(write=False)
        self.samples = view

    def prosody(self, fps: float, n_frames: int | None = None, *,
                pitch_ceiling_hz: float = 1000.0, voicing_threshold: float = 0.45) -> Prosody:
        """F0 and intensity on the frame grid ``k / fps`` (see :func:`extract_prosody`)."""
        fps = check_positive(fps, "fps")
        pitch_floor_hz, time_step_s = self.pitch_floor_hz, self.time_step_s
        pitch_ceiling_hz = check_positive(pitch_ceiling_hz, "pitch_ceiling_hz")
        if pitch_ceiling_hz <= pitch_floor_hz:
            raise InputError(f"pitch_ceiling_hz ({pitch_ceiling_hz}) must exceed "
                             f"pitch_floor_hz ({pitch_floor_hz})")
        voicing_threshold = check_unit_interval(voicing_threshold, "voicing_threshold")
        duration_s = self.samples.size / self.sample_rate
        if n_frames is None:
            n_frames = int(np.floor(duration_s * fps + 1e-9)) + 1
        n_frames = check_integer(n_frames, "n_frames", low=0)
        offset_s = self._pad / self.sample_rate
        sound = self._sound
        pitch = sound.to_pitch_ac(
            time_step=time_step_s,
            pitch_floor=pitch_floor_hz,
            pitch_ceiling=pitch_ceiling_hz,
            voicing_threshold=voicing_threshold,
        )
        pitch_times = np.asarray(pitch.xs(), dtype=float) - offset_s
        pitch_hz = np.nan_to_num(np.asarray(pitch.selected_array["frequency"], dtype=float))
        del pitch  # Praat's pitch candidates: about 100 MB for an hour

        intensity = sound.to_intensity(minimum_pitch=pitch_floor_hz, time_step=time_step_s)
        intensity_times = np.asarray(intensity.xs(), dtype=float) - offset_s
        intensity_db = np.asarray(intensity.values, dtype=float).reshape(-1)
        intensity_db = np.where(np.isfinite(intensity_db), intensity_db, INTENSITY_FLOOR_DB)
        intensity_db = np.maximum(intensity_db, INTENSITY_FLOOR_DB)

        times = np.arange(n_frames) / fps
        inside = times <= duration_s + 1e-9
        fine_times = np.arange(int(np.floor(duration_s / time_step_s + 1e-9)) + 1) * time_step_s
        return Prosody(
            fps=fps,
            f0_hz=np.where(inside, _nearest(pitch_times, pitch_hz, times, time_step_s), 0.0),
            intensity_db=np.where(
                inside, _linear(intensity_times, intensity_db, times), INTENSITY_FLOOR_DB
            ),
            envelope_db=_linear(intensity_times, intensity_db, fine_times),
            envelope_step_s=time_step_s,
        )


def _nearest(src_times, values, times, step_s) -> np.ndarray:
    """Value of the nearest analysis frame; 0 when no frame lies within one step."""
    out = np.zeros(times.shape[0])
    if src_times.shape[0] == 0:
        return out
    index = np.clip(np.rint((times - src_times[0]) / step_s).astype(int), 0, len(src_times) - 1)
    near = np.abs(src_times[index] - times) <= step_s
    out[near] = values[index[near]]
    return out


def _linear(src_times, values, times) -> np.ndarray:
    """Linear interpolation; the floor outside the analysed range."""
    if src_times.shape[0] == 0:
        return np.full(times.shape[0], INTENSITY_FLOOR_DB)
    return np.interp(times, src_times, values, left=INTENSITY_FLOOR_DB, right=INTENSITY_FLOOR_DB)
