"""Read any audio file as mono float samples; resample; write the 16 kHz .wav Greta plays.

Reading goes through libsndfile (the ``soundfile`` package): WAV, FLAC, OGG/Vorbis and, with
libsndfile >= 1.1, MP3, at any sample rate, with any number of channels (averaged to mono) and any
sample format (8/16/24/32-bit integer, 32/64-bit float). Resampling uses libsoxr (``soxr``).

What a file may make the reader allocate is bounded: the header's sample rate, length and
channel count are checked before any sample is read (:data:`MAX_AUDIO_DURATION_S`,
:data:`MAX_AUDIO_SAMPLES`, :data:`MIN_AUDIO_SAMPLE_RATE_HZ`), and the samples are read block by
block into an array that grows only as data arrives, so a header that claims more samples than
the file holds cannot make the reader allocate for them.
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import sys
import warnings
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..validation import MAX_SAMPLE_RATE_HZ, check_integer, check_path, check_sample_rate
from .files import check_regular_file

GRETA_SAMPLE_RATE = 16000
"""Sample rate in Hz of the .wav Greta loads beside a .fap/.bap (16-bit PCM, mono)."""
#: Longest audio read, seconds (6 hours): a laugh lasts seconds, a session recording hours;
#: the limit keeps one float64 copy of the longest file under 10 GB at 48 kHz.
MAX_AUDIO_DURATION_S = 6 * 3600
#: Most samples (frames x channels) a header may give, and most samples resampling may make.
MAX_AUDIO_SAMPLES = 2**31
#: Lowest sample rate read, Hz: below it no voice pitch survives (the telephone uses 8 kHz),
#: and a header claiming 1 Hz would make resampling to 16 kHz allocate 16 000 times the file.
MIN_AUDIO_SAMPLE_RATE_HZ = 1000
#: Samples (frames x channels) read per block.
READ_BLOCK_SAMPLES = 2**20
#: libsndfile's frame count for a file whose header does not give its length (SF_COUNT_MAX).
_UNKNOWN_LENGTH = 2**63 - 1


def _mono(samples: np.ndarray) -> np.ndarray:
    """Average the channels of ``(n_samples, n_channels)`` samples; pass 1-D samples through."""
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim == 2:
        # Averaging (not summing) keeps the level of a signal present on every channel.
        return samples.mean(axis=1)
    if samples.ndim != 1:
        raise InputError(f"audio samples must be 1-D or (samples, channels), not {samples.shape}")
    return samples


@contextlib.contextmanager
def _quiet_native_stderr():
    """Silence what C decoders print on file descriptor 2 (libmpg123 writes "Note: ..." lines
    for damaged MP3 frames), so that a bad file gives the one error line and nothing else."""
    try:
        sys.stderr.flush()  # what Python already wrote must not land in /dev/null
    except (AttributeError, OSError, ValueError):
        pass
    try:
        saved = os.dup(2)
    except OSError:  # no usable stderr: nothing to silence
        yield
        return
    try:
        with open(os.devnull, "wb") as devnull:
            os.dup2(devnull.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _is_mpeg(sound) -> bool:
    """The data is MPEG audio (an MP3 file, or MPEG inside a WAV): libmpg123 decodes it."""
    return sound.format == "MP3" or str(sound.subtype).startswith("MPEG")


def _refuse_header_out_of_bounds(sound, path: Path) -> None:
    """Refuse, before reading a sample, what the header says and no laugh could be."""
    rate = check_sample_rate(sound.samplerate, "the header's sample rate", source=path)
    if rate < MIN_AUDIO_SAMPLE_RATE_HZ:
        raise InputError(f"the header's sample rate is {rate:g} Hz, below the "
                         f"{MIN_AUDIO_SAMPLE_RATE_HZ} Hz a voice needs", path)
    if sound.frames >= _UNKNOWN_LENGTH:
        raise InputError("the header does not give the number of samples (a streamed file?); "
                         "re-encode it, e.g. as WAV", path)
    if sound.frames <= 0:
        raise InputError("audio file holds no samples (zero length)", path)
    hours = sound.frames / rate / 3600
    if hours > MAX_AUDIO_DURATION_S / 3600:
        raise InputError(f"the header gives {hours:.1f} hours of audio, more than the "
                         f"{MAX_AUDIO_DURATION_S / 3600:g} accepted", path)
    if sound.frames * sound.channels > MAX_AUDIO_SAMPLES:
        raise InputError(f"the header gives {sound.frames} samples on {sound.channels} "
                         f"channels, more than the {MAX_AUDIO_SAMPLES} sample-channels accepted",
                         path)


def _read_mono(sound, path: Path, rate_to: int | None = None,
               dtype: str = "float64") -> tuple[np.ndarray, int, float]:
    """Read the whole file block by block, averaging the channels of each block into one array,
    resampled to ``rate_to`` Hz on the way when given (and not the file's rate).

    The output grows (``ndarray.resize`` reallocates in place: no second copy) only as samples
    arrive, up to the header's count, so a header that claims more samples than the data holds
    costs nothing. Peak memory: one float64 copy of the mono signal (at ``rate_to`` when given)
    plus one block; the file's own rate is never held whole. Resampling block by block through
    one libsoxr stream gives the same samples as resampling the whole signal at once.
    ``dtype="float32"`` (mono, not resampled) holds integer PCM of up to 24 bits exactly in half
    the memory.

    Returns
    -------
    samples : ndarray, shape (n,)
    n_read : int
        Samples per channel read from the file (before resampling).
    peak : float
        Largest magnitude read, before clipping: blocks are clipped to [-1, 1] before they are
        resampled (what :func:`clip_to_full_scale` does to a whole signal).
    """
    channels, total = sound.channels, sound.frames
    block_frames = max(1, READ_BLOCK_SAMPLES // channels)
    stream = None
    if rate_to is not None and rate_to != sound.samplerate:
        import soxr

        stream = soxr.ResampleStream(sound.samplerate, rate_to, 1, dtype="float64",
                                     quality="HQ")
        ratio = rate_to / sound.samplerate
        mono_block = np.empty(block_frames)
    block = np.empty((block_frames, channels)) if channels > 1 else None
    expected = total if stream is None else int(math.ceil(total * ratio)) + 1
    out = np.empty(min(expected, block_frames if stream is None else
                       int(math.ceil(block_frames * ratio)) + 1),
                   dtype=dtype if stream is None and block is None else np.float64)
    n = n_out = 0
    peak = 0.0
    while n < total:
        want = min(block_frames, total - n)
        if stream is None and n + want > out.size:
            out.resize(min(total, max(2 * out.size, n + want)), refcheck=False)
        target = out[n:n + want] if stream is None else mono_block[:want]
        if block is None:
            got = sound.read(want, dtype=target.dtype.name, out=target)
            finite = bool(np.isfinite(got).all())
            mono = got
        else:
            got = sound.read(want, dtype="float64", always_2d=True, out=block[:want])
            finite = bool(np.isfinite(got).all())
            mono = target[:got.shape[0]]
            # column by column: numpy's mean over a short axis is many times slower
            np.copyto(mono, got[:, 0])
            for channel in range(1, channels):
                np.add(mono, got[:, channel], out=mono)
            np.divide(mono, channels, out=mono)
        got_frames = got.shape[0]
        del got  # no view of ``out`` may outlive a resize
        if not finite:
            raise InputError("audio holds NaN or infinite samples", path)
        if got_frames:
            peak = max(peak, float(np.max(mono)), -float(np.min(mono)))
        n += got_frames
        ended = got_frames < want  # the data ends before the header's count (lossy formats)
        if stream is not None:
            if peak > 1.0:
                np.clip(mono, -1.0, 1.0, out=mono)
            resampled = stream.resample_chunk(mono, last=ended or n >= total)
            if n_out + resampled.size > out.size:
                out.resize(max(2 * out.size, n_out + resampled.size), refcheck=False)
            out[n_out:n_out + resampled.size] = resampled
            n_out += resampled.size
            del resampled
        del mono, target
        if ended:
            break
    out.resize(n if stream is None else n_out, refcheck=False)
    return out, n, peak


@dataclass(frozen=True)
class AudioFormat:
    """What an audio file's header says (libsndfile's names: ``"WAV"``, ``"PCM_16"``).

    Attributes
    ----------
    format, subtype : str
    channels : int
    sample_rate : int
        Hz.
    frames : int
        Samples per channel the header gives (2**63 - 1 when it does not say).
    """

    format: str
    subtype: str
    channels: int
    sample_rate: int
    frames: int


def audio_format(path) -> AudioFormat:
    """The header of an audio file, read as :func:`load_audio` opens it: a regular file only
    (a FIFO would block), decoder noise silenced; no sample is read.

    Raises
    ------
    InputError
        Not a path, not a regular file, or not audio libsndfile opens (one line).
    """
    import soundfile

    path = check_path(path, "audio path")
    check_regular_file(path, "audio file")
    try:
        with _quiet_native_stderr():
            info = soundfile.info(str(path))
    except (soundfile.SoundFileError, RuntimeError, OSError) as error:
        raise InputError(f"cannot read audio ({' '.join(str(error).split())})", path) from None
    return AudioFormat(info.format, info.subtype, info.channels, info.samplerate, info.frames)


def load_audio(path) -> tuple[np.ndarray, int]:
    """Read an audio file as mono float samples.

    Parameters
    ----------
    path : str or path-like
        A WAV, FLAC, OGG or MP3 file (anything libsndfile reads), any sample rate from 1 kHz to
        1 MHz, any number of channels, integer or float samples, at most
        :data:`MAX_AUDIO_DURATION_S` seconds and :data:`MAX_AUDIO_SAMPLES` sample-channels.

    Returns
    -------
    samples : ndarray of float64, shape (n_samples,)
        Mono samples in [-1, 1] (full scale = 1). Channels are averaged. Float files whose peak
        exceeds full scale are clipped to [-1, 1], with a warning.
    sample_rate : int
        The file's sample rate in Hz (no resampling happens here).

    Raises
    ------
    InputError
        The path is not a path, the file is missing, a directory, not a regular file,
        unreadable, not audio, corrupt, holds no samples, holds NaN / infinite samples, or its
        header gives a sample rate or a length out of bounds. The message is one line naming
        the file.
    """
    return _load(path, None)


@dataclass(frozen=True, eq=False)
class AudioRead:
    """An audio file read at a given rate (:func:`load_audio_resampled`).

    Attributes
    ----------
    samples : ndarray, shape (n,)
        Mono samples at the rate asked for, float64; float32 for a mono file of integer PCM of
        at most 24 bits read at its own rate (those values exactly, in half the memory).
    file_rate : int
        The file's own sample rate, Hz.
    n_file_samples : int
        Samples per channel the file holds (its duration is ``n_file_samples / file_rate``).
    greta_wav : Path or None
        The file, when it is a 16 kHz mono 16-bit PCM WAV read at 16 kHz: samples derived from
        it unchanged may be written by copying it (:func:`remember_wav`).
    """

    samples: np.ndarray
    file_rate: int
    n_file_samples: int
    greta_wav: Path | None


def load_audio_resampled(path, rate_to: int = GRETA_SAMPLE_RATE) -> AudioRead:
    """Read an audio file as mono samples at ``rate_to`` Hz, resampled block by block.

    The same values as ``resample(*load_audio(path), rate_to)``, without ever holding the
    file's own rate whole (an hour at 44.1 kHz is 1.3 GB as float64), and as float32 when that
    holds them exactly (see :class:`AudioRead`). Float files above full scale are clipped before
    resampling, with a warning.

    Raises
    ------
    InputError
        As :func:`load_audio`.
    """
    rate_to = check_sample_rate(rate_to, "rate_to")
    return _load(path, int(rate_to), compact=True)


#: Integer PCM subtypes float32 holds exactly (24-bit mantissa).
_EXACT_IN_FLOAT32 = ("PCM_S8", "PCM_U8", "PCM_16", "PCM_24")


def _load(path, rate_to: int | None, compact: bool = False):
    import soundfile

    path = check_path(path, "audio path")
    check_regular_file(path, "audio file")
    header_frames = 0
    try:
        # libsndfile tells the format from the content, and probing MPEG data runs libmpg123,
        # which may print: the opening (a header read) is silenced for every file.
        with _quiet_native_stderr():
            sound = soundfile.SoundFile(str(path))
        with sound:
            _refuse_header_out_of_bounds(sound, path)
            # only libmpg123 prints while decoding; silencing is process-wide, so only for MPEG
            with _quiet_native_stderr() if _is_mpeg(sound) else contextlib.nullcontext():
                header_frames = sound.frames
                rate = int(sound.samplerate)
                exact = (compact and sound.subtype in _EXACT_IN_FLOAT32 and sound.channels == 1
                         and rate_to in (None, rate))
                samples, n_read, peak = _read_mono(sound, path, rate_to,
                                                   "float32" if exact else "float64")
            greta_wav = (sound.format == "WAV" and sound.subtype == "PCM_16"
                         and sound.channels == 1 and rate == GRETA_SAMPLE_RATE
                         and rate_to == GRETA_SAMPLE_RATE and sound.endian in ("FILE", "LITTLE"))
    except soundfile.LibsndfileError as error:
        # error_string is libsndfile's own one-line reason, e.g. "Format not recognised."
        reason = str(error.error_string).strip().rstrip(".") or "unknown libsndfile error"
        if "does not exist" in reason:  # libsndfile's words for a file it cannot parse at all
            reason = "not an audio format libsndfile reads, or a corrupt file"
        where = f" (the header gives {header_frames} samples)" if header_frames else ""
        raise InputError(f"cannot read audio ({reason}){where}", path) from None
    except (soundfile.SoundFileError, RuntimeError, OSError) as error:
        raise InputError(f"cannot read audio ({' '.join(str(error).split())})", path) from None

    if n_read == 0 or samples.size == 0:
        raise InputError("audio file holds no samples (zero length)", path)
    if peak > 1.0:
        _warn_clipped(path, peak)
        if rate_to is None or rate_to == rate:  # resampled blocks were clipped before
            np.clip(samples, -1.0, 1.0, out=samples)
    if rate_to is None:
        return samples, rate
    return AudioRead(samples, rate, n_read, path if greta_wav else None)


#: id(samples) -> (weak reference to them, the 16 kHz mono PCM16 WAV they are, its stat).
_WAV_SOURCES: dict[int, tuple] = {}


def remember_wav(samples: np.ndarray, path) -> None:
    """Remember that float ``samples`` are exactly the 16 kHz mono 16-bit PCM WAV at ``path``
    (:attr:`AudioRead.greta_wav`), so that :func:`write_wav` copies the file instead of encoding
    them again. They are made read-only, so they stay the file's samples; the file must stay
    as it is on disk too (its size and modification time are checked)."""
    path = Path(path)
    samples.setflags(write=False)
    key = id(samples)
    stat = path.stat()
    _WAV_SOURCES[key] = (weakref.ref(samples, lambda _ref: _WAV_SOURCES.pop(key, None)),
                         path.resolve(), (stat.st_size, stat.st_mtime_ns))


def wav_source(samples) -> Path | None:
    """The 16 kHz mono 16-bit PCM WAV ``samples`` were read from unchanged, if it is unchanged
    on disk too (same size and modification time); else None."""
    entry = _WAV_SOURCES.get(id(samples))
    if entry is None or entry[0]() is not samples or samples.flags.writeable:
        return None
    path, stamp = entry[1], entry[2]
    try:
        stat = path.stat()
    except OSError:
        return None
    return path if (stat.st_size, stat.st_mtime_ns) == stamp else None


def _warn_clipped(source, peak: float) -> None:
    warnings.warn(f"{source}: samples exceed full scale (peak {peak:.3f}); clipped to "
                  "[-1, 1]", UserWarning, stacklevel=4)


def clip_to_full_scale(samples: np.ndarray, source, *, in_place: bool = False) -> np.ndarray:
    """Clip samples to [-1, 1] with a warning naming ``source`` when any lies beyond.

    Every way audio comes in goes through this (a file and the same samples as an array give
    the same render). Float files and arrays may exceed full scale; integer PCM never does.
    ``in_place=True`` clips ``samples`` itself (a float64 array the caller owns) rather than a
    copy.
    """
    peak = max(float(np.max(samples)), -float(np.min(samples))) if samples.size else 0.0
    if peak > 1.0:
        warnings.warn(f"{source}: samples exceed full scale (peak {peak:.3f}); clipped to "
                      "[-1, 1]", UserWarning, stacklevel=3)
        samples = np.clip(samples, -1.0, 1.0, out=samples if in_place else None)
    return samples


def resample(samples, rate_from, rate_to) -> np.ndarray:
    """Resample mono samples from ``rate_from`` Hz to ``rate_to`` Hz (libsoxr, "HQ" quality).

    Parameters
    ----------
    samples : array_like, shape (n_samples,) or (n_samples, n_channels)
    rate_from, rate_to : float
        Sample rates in Hz, > 0 and at most
        :data:`~laughsynth.validation.MAX_SAMPLE_RATE_HZ`.

    Returns
    -------
    ndarray of float64
        About ``n_samples * rate_to / rate_from`` samples; the input itself when the rates are
        equal (not a copy; float32 stays float32).

    Raises
    ------
    InputError
        A rate out of bounds, or an output of more than :data:`MAX_AUDIO_SAMPLES` samples.
    """
    rate_from = check_sample_rate(rate_from, "rate_from")
    rate_to = check_sample_rate(rate_to, "rate_to")
    samples = np.asarray(samples)
    if rate_from == rate_to and samples.dtype in (np.float32, np.float64):
        return samples  # no copy: an hour of audio is 460 MB
    samples = np.asarray(samples, dtype=np.float64)
    if rate_from == rate_to:
        return samples
    if samples.shape[0] == 0:
        return samples.copy()
    n_out = samples.shape[0] * rate_to / rate_from * (samples.shape[1] if samples.ndim > 1 else 1)
    if n_out > MAX_AUDIO_SAMPLES:
        raise InputError(f"resampling {samples.shape[0]} samples from {rate_from:g} Hz to "
                         f"{rate_to:g} Hz would give {n_out:.3g}, more than the "
                         f"{MAX_AUDIO_SAMPLES} accepted")
    import soxr

    return np.asarray(soxr.resample(samples, rate_from, rate_to, quality="HQ"), dtype=np.float64)


def write_wav(path, samples, sample_rate, target_rate: int = GRETA_SAMPLE_RATE) -> None:
    """Write samples as the .wav Greta plays: mono, ``target_rate`` Hz, 16-bit PCM.

    Parameters
    ----------
    path : str or path-like
        Written as given, always in WAV format, whatever the name ends with (callers pass a
        temporary name and rename it themselves).
    samples : array_like, shape (n_samples,) or (n_samples, n_channels)
        Float samples, full scale = 1. Channels are averaged; values are clipped to [-1, 1].
    sample_rate : float
        Rate of ``samples`` in Hz.
    target_rate : int
        Rate of the file in Hz (16000 for Greta).

    Raises
    ------
    InputError
        Unknown sample rate, non-finite samples, or a file that cannot be written.
    """
    import soundfile

    path = check_path(path, "output path")
    if sample_rate is None:
        raise InputError("audio sample rate is unknown", path)
    sample_rate = check_sample_rate(sample_rate, "sample_rate", source=path)
    target_rate = check_integer(target_rate, "target_rate", low=1, high=MAX_SAMPLE_RATE_HZ)
    source = wav_source(samples) if sample_rate == target_rate == GRETA_SAMPLE_RATE else None
    if source is not None:
        _copy_file(source, path)
        return
    samples = _mono(samples)
    if not all_finite(samples):
        raise InputError("audio holds NaN or infinite samples", path)
    samples = resample(samples, sample_rate, target_rate)
    # clipped only when needed: a copy of an hour of audio is 460 MB
    if samples.size and (float(np.max(samples)) > 1.0 or float(np.min(samples)) < -1.0):
        samples = np.clip(samples, -1.0, 1.0)
    try:
        soundfile.write(str(path), samples, target_rate, subtype="PCM_16", format="WAV")
    except (soundfile.SoundFileError, RuntimeError, OSError) as error:
        raise InputError(f"cannot write audio ({' '.join(str(error).split())})", path) from None


def _copy_file(source: Path, path: Path) -> None:
    try:
        shutil.copyfile(source, path)
    except OSError as error:
        raise InputError(f"cannot write audio ({' '.join(str(error).split())})", path) from None


def all_finite(samples: np.ndarray) -> bool:
    """No NaN or infinity in ``samples``, checked block by block (no signal-sized mask)."""
    flat = np.asarray(samples).reshape(-1)
    return all(bool(np.isfinite(flat[i:i + READ_BLOCK_SAMPLES]).all())
               for i in range(0, flat.size, READ_BLOCK_SAMPLES))
