"""Short-time analysis of a laugh for the transcriber: one row of measurements every 10 ms.

Everything here is numpy on the 16 kHz mono samples (no Praat, no scipy), because the
transcriber runs inside ``render`` and must cost little beyond what the render computes anyway.
Frame k is centred on t = k * :data:`STEP_S`, k = 0 .. floor(duration / step), the grid of the
prosody's fine envelope (:func:`laughsynth.prosody.extract_prosody`); the signal is padded with
zeros at both ends, so the first and last frames see half a window.

Measurements (:class:`Frames`):

* **Intensity envelope** (dB re 2e-5, samples read as pascal, as Praat reports it): Praat's own
  algorithm (*Sound: To Intensity*, minimum pitch 75 Hz): the mean-subtracted samples squared and
  averaged under a Kaiser window (beta = 2 pi^2 + 1/2) of 6.4 / 75 Hz = 85 ms, so it has the
  same peaks as the envelope the body's pulses lock to (a test checks it against Parselmouth on
  a laugh: median difference 0.05 dB, under 1 dB for 99 % of the frames, the most on the
  steepest onsets, where the 1 ms blocks below shift the window by up to half a block).
  Floored at 0 dB as :mod:`laughsynth.prosody` floors it.
* **Spectrum**: a 25 ms Hann window, 512-point FFT, pooled into :data:`N_MEL` mel bands from
  :data:`MEL_LOW_HZ` to :data:`MEL_HIGH_HZ` (log power, dB).
* **Periodicity** in [0, 1] and **F0** (Hz), on the frames that can hold sound (see
  ``_QUIET_MARGIN_DB``; the others read 0): the highest peak of the normalized autocorrelation of
  a 40 ms Hann-windowed frame between lags of 1/1000 s and 1/75 s (the prosody's pitch range),
  divided by the window's own autocorrelation (Boersma 1993), so a steady vowel reads close to
  1 and noise (an h, an inhalation) close to 0. F0 is 0 where the periodicity is below
  :data:`VOICING_THRESHOLD` (Praat's voicing threshold, 0.45). It is measured on the samples
  resampled to :data:`PITCH_RATE` (8 kHz: the autocorrelation costs half as much, and voicing
  lives below 4 kHz), so F0 is resolved to one 8 kHz lag (2.5 % at 400 Hz): enough to tell voiced
  from unvoiced, which is all the transcriber asks of it.

The FFTs run in single precision (numpy >= 2 computes float32 transforms natively): the features
are rounded to far coarser steps than float32's 1e-7 before they mean anything.
* **Zero-crossing rate** (crossings per sample): high for hiss, low for a nasal murmur.

References
----------
Boersma (1993), Accurate short-term analysis of the fundamental frequency and the
harmonics-to-noise ratio of a sampled sound, IFA Proceedings 17:97-110.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arrays import percentile
from ..errors import InputError

#: The transcriber's sample rate, Hz (Greta's, the render's).
SAMPLE_RATE = 16000
#: Analysis step, seconds: the grid of the prosody's fine intensity envelope.
STEP_S = 0.01
#: Praat's intensity: minimum pitch (Hz) and the physical window it gives (6.4 / pitch, s).
INTENSITY_MIN_PITCH_HZ = 75.0
INTENSITY_WINDOW_S = 6.4 / INTENSITY_MIN_PITCH_HZ
#: Floor of the intensity, dB (as :data:`laughsynth.prosody.INTENSITY_FLOOR_DB`).
INTENSITY_FLOOR_DB = 0.0
#: Spectral window (s) and FFT length (samples at 16 kHz).
SPECTRUM_WINDOW_S = 0.025
N_FFT = 512
#: Mel bands and their range, Hz (the telephone band and above: formants up to F4).
N_MEL = 24
MEL_LOW_HZ, MEL_HIGH_HZ = 80.0, 7600.0
#: Sample rate of the periodicity analysis, Hz.
PITCH_RATE = 8000
#: Autocorrelation window (s: three periods of 75 Hz) and the pitch range searched, Hz.
PITCH_WINDOW_S = 0.04
PITCH_FLOOR_HZ, PITCH_CEILING_HZ = 75.0, 1000.0
#: Praat's octave cost (per octave of lag): favours the fundamental over its subharmonics.
OCTAVE_COST = 0.01
#: Periodicity above which a frame counts as voiced (Praat's default voicing threshold).
VOICING_THRESHOLD = 0.45
#: Frames analysed per block (bounds the memory of the strided views, about 10 MB a block).
_BLOCK = 1024
#: FFT length of the autocorrelation (a 320-sample frame at 8 kHz: no wrap-around below lag
#: 192, and the longest lag searched is 107).
_AC_FFT = 512
#: Frames more than this many dB below the loudest get no pitch analysis (they are silence).
_PITCH_RANGE_DB = 60.0
#: Nor do frames within _QUIET_MARGIN_DB of the quiet level: the 5th percentile of the
#: intensity, but at least _QUIET_BELOW_TOP_DB under the loudest frame (so a steady tone with no
#: quiet part is analysed whole). Such frames are silence to the transcriber's gate anyway
#: (:mod:`laughsynth.transcriber.segmentation` wants sound 6 dB above the floor), and in a
#: recording with long pauses they are most of the frames.
_QUIET_MARGIN_DB = 3.0
_QUIET_BELOW_TOP_DB = 20.0
#: Praat's reference pressure squared (Pa^2): 10 log10(mean square / 4e-10) dB.
_REFERENCE = 4e-10


@dataclass(frozen=True, eq=False)
class Frames:
    """The measurements of one recording on the 10 ms grid (frame k at k * step_s seconds).

    Attributes
    ----------
    step_s : float
        Seconds between frames.
    duration_s : float
        Duration of the audio, seconds.
    envelope_db : ndarray, shape (n,)
        Praat-style intensity, dB re 2e-5 (floored at 0 dB).
    mel_db : ndarray, shape (n, N_MEL)
        Log power per mel band, dB (relative: only differences between bands and frames mean
        anything).
    periodicity : ndarray, shape (n,)
        Normalized autocorrelation peak in [0, 1].
    f0_hz : ndarray, shape (n,)
        F0 in Hz, 0 where unvoiced.
    zcr : ndarray, shape (n,)
        Zero crossings per sample in the spectral window.
    """

    step_s: float
    duration_s: float
    envelope_db: np.ndarray
    mel_db: np.ndarray
    periodicity: np.ndarray
    f0_hz: np.ndarray
    zcr: np.ndarray

    @property
    def n_frames(self) -> int:
        return int(self.envelope_db.shape[0])

    @property
    def times(self) -> np.ndarray:
        """Frame times, seconds."""
        return np.arange(self.n_frames) * self.step_s

    @property
    def voiced(self) -> np.ndarray:
        """Boolean mask of voiced frames."""
        return self.f0_hz > 0


def n_frames_for(duration_s: float, step_s: float = STEP_S) -> int:
    """Frames from t = 0 to the last sample: floor(duration / step) + 1."""
    return int(np.floor(duration_s / step_s + 1e-9)) + 1


def _windows(padded: np.ndarray, centres: np.ndarray, half: int) -> np.ndarray:
    """Rows padded[c - half : c + half + 1] for every centre c (a strided view)."""
    view = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    return view[centres - half]


def _mel_filterbank(n_fft: int, rate: int) -> np.ndarray:
    """Triangular mel filters, shape (n_fft // 2 + 1, N_MEL), each of unit area in bins."""
    def mel(hz):
        return 2595.0 * np.log10(1.0 + hz / 700.0)

    def hz(m):
        return 700.0 * (10.0 ** (m / 2595.0) - 1.0)

    edges = hz(np.linspace(mel(MEL_LOW_HZ), mel(MEL_HIGH_HZ), N_MEL + 2))
    bins = np.arange(n_fft // 2 + 1) * rate / n_fft
    low, centre, high = edges[:-2], edges[1:-1], edges[2:]
    rising = (bins[:, None] - low) / (centre - low)
    falling = (high - bins[:, None]) / (high - centre)
    bank = np.clip(np.minimum(rising, falling), 0.0, None)
    return bank / np.maximum(bank.sum(axis=0, keepdims=True), 1e-12)


_MEL_BANK = _mel_filterbank(N_FFT, SAMPLE_RATE)


def _autocorrelation(frames: np.ndarray, n_fft: int) -> np.ndarray:
    """Autocorrelation of each row (lags 0 .. n_fft // 2), via the power spectrum."""
    padded = np.zeros((frames.shape[0], n_fft), dtype=np.float32)
    padded[:, : frames.shape[1]] = frames  # rfft(x, n) pads more slowly than this
    spectrum = np.fft.rfft(padded, axis=1)
    return np.fft.irfft(spectrum.real**2 + spectrum.imag**2, n_fft, axis=1)[:, : n_fft // 2]


#: Samples summed into one block of the intensity (1 ms at 16 kHz: weighting whole blocks
#: under the smooth 85 ms window is 16 times cheaper and moves the intensity by a few hundredths
#: of a dB, up to about 1 dB on the steepest onsets).
_INTENSITY_BLOCK = 16


def _intensity_db(x: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Praat's intensity (dB re 2e-5) centred on the samples ``centres`` of ``x``.

    Mean square of the samples minus the window's plain mean, weighted by Praat's Kaiser window
    (see the module docstring), on sums over blocks of :data:`_INTENSITY_BLOCK` samples.
    """
    block = _INTENSITY_BLOCK
    half_blocks = int(round(0.5 * INTENSITY_WINDOW_S * SAMPLE_RATE / block))
    pad = (half_blocks + 1) * block
    n_blocks = -(-(x.size + 2 * pad) // block)
    padded = np.zeros(n_blocks * block)
    padded[pad: pad + x.size] = x
    sums = padded.reshape(n_blocks, block).sum(axis=1)
    squares = (padded * padded).reshape(n_blocks, block).sum(axis=1)
    offsets = (np.arange(-half_blocks, half_blocks + 1) + 0.5) / (half_blocks + 0.5)
    kaiser = np.i0((2 * np.pi**2 + 0.5) * np.sqrt(np.clip(1.0 - offsets**2, 0.0, None)))
    kaiser /= kaiser.sum() * block  # weights per sample
    first = (centres + pad) // block - half_blocks
    index = first[:, None] + np.arange(2 * half_blocks + 1)
    mean = sums[index].sum(axis=1) / ((2 * half_blocks + 1) * block)
    power = squares[index] @ kaiser - 2.0 * mean * (sums[index] @ kaiser) + mean**2
    return np.maximum(10.0 * np.log10(np.maximum(power, 1e-30) / _REFERENCE),
                      INTENSITY_FLOOR_DB)


def _periodicity(x: np.ndarray, centres: np.ndarray, audible: np.ndarray):
    """(periodicity, best lag in 8 kHz samples) of the frames centred on ``centres`` (16 kHz
    sample indices); frames not ``audible`` get periodicity 0."""
    from ..io.audio import resample

    n = centres.size
    periodicity = np.zeros(n)
    lag_low = int(np.floor(PITCH_RATE / PITCH_CEILING_HZ))
    lag_high = int(np.ceil(PITCH_RATE / PITCH_FLOOR_HZ))
    lags = np.full(n, float(lag_high))
    loud_frames = np.flatnonzero(audible)
    if loud_frames.size == 0:
        return periodicity, lags
    low = resample(x, SAMPLE_RATE, PITCH_RATE) if x.size > 1 else x.copy()
    half = int(0.5 * PITCH_WINDOW_S * PITCH_RATE)
    padded = np.concatenate([np.zeros(half + 1), low, np.zeros(half + 1)]).astype(np.float32)
    hann = np.hanning(2 * half + 3)[1:-1].astype(np.float32)
    # the window's own autocorrelation: dividing by it makes a steady periodic frame read ~1
    window_ac = _autocorrelation(hann[None, :], _AC_FFT)[0]
    expected = window_ac[lag_low: lag_high + 1] / window_ac[0]
    # Praat's octave cost: of two near-equal peaks (one period and two) the shorter lag wins
    octave_cost = OCTAVE_COST * np.log2(PITCH_FLOOR_HZ * np.arange(lag_low, lag_high + 1)
                                        / PITCH_RATE)
    low_centres = np.minimum(centres * PITCH_RATE // SAMPLE_RATE, low.size - 1) + half + 1
    for first in range(0, loud_frames.size, _BLOCK):
        loud = loud_frames[first: first + _BLOCK]
        frames = _windows(padded, low_centres[loud], half)
        frames = (frames - frames.mean(axis=1, keepdims=True)) * hann
        ac = _autocorrelation(frames, _AC_FFT)
        normalized = ac[:, lag_low: lag_high + 1] / np.maximum(ac[:, :1] * expected, 1e-20)
        best = np.argmax(normalized - octave_cost, axis=1)
        periodicity[loud] = np.clip(normalized[np.arange(loud.size), best], 0.0, 1.0)
        lags[loud] = best + lag_low
    return periodicity, lags


def analyze_frames(samples, sample_rate: int = SAMPLE_RATE, step_s: float = STEP_S) -> Frames:
    """Measure a recording every ``step_s`` seconds (see the module docstring).

    Parameters
    ----------
    samples : array_like of float, shape (n,)
        Mono samples at :data:`SAMPLE_RATE` Hz, full scale 1.
    sample_rate : int
        Must be :data:`SAMPLE_RATE` (resample first; the filters are designed for it).
    step_s : float
        Seconds between frames (default 10 ms).

    Returns
    -------
    Frames
    """
    if sample_rate != SAMPLE_RATE:
        raise InputError(f"the transcriber analyses {SAMPLE_RATE} Hz audio, not {sample_rate} Hz")
    x = np.asarray(samples, dtype=np.float64).reshape(-1)
    if x.size == 0:
        raise InputError("no audio samples to transcribe")
    duration = x.size / SAMPLE_RATE
    n = n_frames_for(duration, step_s)
    centres = np.rint(np.arange(n) * step_s * SAMPLE_RATE).astype(np.int64)
    envelope = _intensity_db(x, centres)
    half_s = int(0.5 * SPECTRUM_WINDOW_S * SAMPLE_RATE)
    pad = half_s + 1
    padded = np.concatenate([np.zeros(pad), x, np.zeros(pad)]).astype(np.float32)
    hann_s = np.hanning(2 * half_s + 3)[1:-1].astype(np.float32)
    mel = np.empty((n, N_MEL))
    # crossings counted once over the signal, then summed per window by a running sum
    signs = np.signbit(padded)
    crossings = np.concatenate([[0], np.cumsum(signs[1:] != signs[:-1])])
    centres_padded = centres + pad
    zcr = (crossings[centres_padded + half_s] - crossings[centres_padded - half_s]) / (2 * half_s)
    for first in range(0, n, _BLOCK):
        c = centres[first: first + _BLOCK] + pad
        spec_frames = _windows(padded, c, half_s)
        spectrum = np.abs(np.fft.rfft(spec_frames * hann_s, N_FFT, axis=1)) ** 2
        mel[first: first + c.size] = 10.0 * np.log10(spectrum @ _MEL_BANK + 1e-12)
    # only frames that can hold sound get a pitch analysis (the dearest step)
    top = float(envelope.max())
    quiet = min(percentile(envelope, 5.0), top - _QUIET_BELOW_TOP_DB)
    audible = ((envelope > max(top - _PITCH_RANGE_DB, INTENSITY_FLOOR_DB + 1e-9))
               & (envelope > quiet + _QUIET_MARGIN_DB))
    periodicity, lags = _periodicity(x, centres, audible)
    f0 = np.where(periodicity >= VOICING_THRESHOLD, PITCH_RATE / lags, 0.0)
    return Frames(step_s=float(step_s), duration_s=float(duration), envelope_db=envelope,
                  mel_db=mel, periodicity=periodicity, f0_hz=f0, zcr=zcr)
