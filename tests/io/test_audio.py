"""Audio reading, resampling and the Greta .wav, tested on signals whose content we set."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import soundfile

from laughsynth.errors import InputError
from laughsynth.io.audio import GRETA_SAMPLE_RATE, load_audio, resample, write_wav


def sine(freq_hz, rate, duration_s=1.0, amplitude=0.5):
    t = np.arange(int(round(duration_s * rate))) / rate
    return amplitude * np.sin(2 * np.pi * freq_hz * t)


def peak_frequency_hz(samples, rate):
    """Frequency of the largest FFT bin, refined by a parabola through the log magnitudes."""
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(len(samples))))
    k = int(np.argmax(spectrum))
    a, b, c = np.log(spectrum[k - 1 : k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    return (k + shift) * rate / len(samples)


# --- load_audio: lossless formats give back the samples that were written -------------------

LOSSLESS = [
    ("WAV", "PCM_16", 44100, 2.0 / 32768),
    ("WAV", "PCM_24", 48000, 2.0 / 2**23),
    ("WAV", "PCM_32", 8000, 2.0 / 2**31),
    ("WAV", "FLOAT", 44100, 1e-7),
    ("WAV", "DOUBLE", 22050, 1e-12),
    ("FLAC", "PCM_16", 48000, 2.0 / 32768),
    ("FLAC", "PCM_24", 16000, 2.0 / 2**23),
]


@pytest.mark.parametrize("fmt, subtype, rate, tolerance", LOSSLESS)
def test_lossless_formats_round_trip(tmp_path, fmt, subtype, rate, tolerance):
    signal = sine(440.0, rate, duration_s=0.5, amplitude=0.5)
    path = tmp_path / f"tone.{fmt.lower()}"
    soundfile.write(path, signal, rate, format=fmt, subtype=subtype)

    samples, sample_rate = load_audio(path)

    assert sample_rate == rate
    assert samples.dtype == np.float64 and samples.ndim == 1
    assert samples.shape[0] == signal.shape[0]
    np.testing.assert_allclose(samples, signal, atol=tolerance, rtol=0)


@pytest.mark.parametrize(
    "fmt, subtype, suffix",
    [("OGG", "VORBIS", "ogg"), ("MP3", "MPEG_LAYER_III", "mp3")],
)
def test_lossy_formats_keep_frequency_level_and_duration(tmp_path, fmt, subtype, suffix):
    if fmt not in soundfile.available_formats():
        pytest.skip(f"this libsndfile cannot handle {fmt}")
    rate = 44100
    signal = sine(440.0, rate, duration_s=1.0, amplitude=0.5)
    path = tmp_path / f"tone.{suffix}"
    soundfile.write(path, signal, rate, format=fmt, subtype=subtype)

    samples, sample_rate = load_audio(path)

    assert sample_rate == rate
    assert samples.ndim == 1
    assert abs(samples.shape[0] / rate - 1.0) < 0.1
    assert abs(peak_frequency_hz(samples, rate) - 440.0) < 1.0
    middle = samples[rate // 4 : 3 * rate // 4]
    rms = np.sqrt(np.mean(middle**2))
    assert rms == pytest.approx(0.5 / np.sqrt(2), rel=0.1)


def test_stereo_with_opposite_channels_mixes_to_silence(tmp_path):
    rate = 48000
    left = sine(300.0, rate, duration_s=0.3, amplitude=0.8)
    path = tmp_path / "stereo.wav"
    soundfile.write(path, np.column_stack([left, -left]), rate, subtype="PCM_24")

    samples, sample_rate = load_audio(path)

    assert sample_rate == rate
    assert samples.shape == (left.shape[0],)
    np.testing.assert_allclose(samples, 0.0, atol=1e-6)


def test_mixdown_averages_rather_than_sums(tmp_path):
    rate = 44100
    tone = sine(500.0, rate, duration_s=0.3, amplitude=0.8)
    silent = np.zeros_like(tone)
    path = tmp_path / "quad.wav"
    soundfile.write(path, np.column_stack([tone, silent, tone, silent]), rate, subtype="FLOAT")

    samples, _ = load_audio(path)

    np.testing.assert_allclose(samples, tone / 2, atol=1e-6)


def test_float_file_over_full_scale_is_clipped_with_a_warning(tmp_path):
    path = tmp_path / "loud.wav"
    soundfile.write(path, np.array([0.0, 1.5, -2.0, 0.25]), 16000, subtype="FLOAT")

    with pytest.warns(UserWarning, match="loud.wav"):
        samples, _ = load_audio(path)

    np.testing.assert_allclose(samples, [0.0, 1.0, -1.0, 0.25])


# --- load_audio: bad files are one-line InputErrors naming the file ------------------------


def assert_one_line_naming(error: InputError, path):
    message = str(error)
    assert str(path) in message
    assert "\n" not in message
    assert "Traceback" not in message


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.wav"
    with pytest.raises(InputError, match="not found") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_directory(tmp_path):
    path = tmp_path / "folder.wav"
    path.mkdir()
    with pytest.raises(InputError, match="directory") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_text_file_named_wav(tmp_path):
    path = tmp_path / "x.wav"
    path.write_text("this is not audio\n")
    with pytest.raises(InputError, match="cannot read audio") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_empty_file(tmp_path):
    path = tmp_path / "empty.wav"
    path.write_bytes(b"")
    with pytest.raises(InputError) as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_zero_length_audio(tmp_path):
    path = tmp_path / "nothing.wav"
    soundfile.write(path, np.zeros(0), 16000, subtype="PCM_16")
    with pytest.raises(InputError, match="no samples") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_non_finite_samples(tmp_path):
    path = tmp_path / "nan.wav"
    soundfile.write(path, np.array([0.0, np.nan, 0.1]), 16000, subtype="FLOAT")
    with pytest.raises(InputError, match="NaN") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


# --- resample ---------------------------------------------------------------------------------


def test_resample_keeps_frequency_amplitude_and_duration():
    signal = sine(1000.0, 48000, duration_s=1.0, amplitude=0.5)

    out = resample(signal, 48000, 16000)

    assert abs(out.shape[0] - 16000) <= 1
    assert abs(peak_frequency_hz(out, 16000) - 1000.0) < 0.5
    middle = out[2000:-2000]
    assert np.sqrt(np.mean(middle**2)) == pytest.approx(0.5 / np.sqrt(2), rel=0.01)


def test_resample_up_keeps_frequency():
    out = resample(sine(440.0, 8000, duration_s=1.0), 8000, 44100)
    assert abs(out.shape[0] - 44100) <= 1
    assert abs(peak_frequency_hz(out, 44100) - 440.0) < 0.5


def test_resample_equal_rates_is_identity():
    signal = sine(440.0, 16000, duration_s=0.1)
    out = resample(signal, 16000, 16000)
    assert out is signal  # no copy: an hour of audio is 460 MB


def test_resample_rejects_bad_rates():
    with pytest.raises(InputError):
        resample(np.zeros(10), 0, 16000)
    with pytest.raises(InputError):
        resample(np.zeros(10), 16000, -1)


# --- write_wav ----------------------------------------------------------------------------------


def test_write_wav_is_16k_mono_pcm16_even_under_a_temporary_name(tmp_path):
    path = tmp_path / ".laugh.wav.abc123.tmp"
    rate = 44100
    signal = sine(440.0, rate, duration_s=2.0, amplitude=0.5)

    write_wav(path, signal, rate)

    info = soundfile.info(path)
    assert info.format == "WAV"
    assert info.samplerate == 16000 == GRETA_SAMPLE_RATE
    assert info.channels == 1
    assert info.subtype == "PCM_16"
    assert abs(info.frames - 32000) <= 1
    written, _ = soundfile.read(path)
    assert abs(peak_frequency_hz(written, 16000) - 440.0) < 1.0
    middle = written[4000:-4000]
    assert np.sqrt(np.mean(middle**2)) == pytest.approx(0.5 / np.sqrt(2), rel=0.01)


def test_write_wav_clips_and_mixes_down(tmp_path):
    path = tmp_path / "clip.wav"
    stereo = np.zeros((1600, 2))
    stereo[:800] = [0.5, 0.1]  # average 0.3 (a sum would give 0.6)
    stereo[800:] = [5.0, 3.0]  # average 4.0: clipped to full scale

    write_wav(path, stereo, 16000)

    written, rate = soundfile.read(path, dtype="int16")
    assert rate == 16000 and written.ndim == 1
    # 16 kHz in, 16 kHz out: no resampling, so every sample is checked.
    np.testing.assert_allclose(written[:800], 0.3 * 32767, atol=1.5)
    np.testing.assert_array_equal(written[800:], 32767)


def test_write_wav_rejects_unknown_rate_and_nan(tmp_path):
    with pytest.raises(InputError, match="sample rate"):
        write_wav(tmp_path / "a.wav", np.zeros(100), None)
    with pytest.raises(InputError, match="NaN"):
        write_wav(tmp_path / "b.wav", np.array([0.0, np.inf]), 16000)


def test_write_then_load_round_trip(tmp_path):
    path = tmp_path / "rt.wav"
    signal = sine(200.0, 16000, duration_s=0.5, amplitude=0.25)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_wav(path, signal, 16000)
        samples, rate = load_audio(path)
    assert rate == 16000
    np.testing.assert_allclose(samples, signal, atol=2.0 / 32768)


def test_module_import_is_cheap():
    code = (
        "import sys, laughsynth.io.audio; print('soundfile' in sys.modules, 'soxr' in sys.modules)"
    )
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    )
    assert out.stdout.split() == ["False", "False"]


# --- headers that lie, limits, decoder noise, paths ---------------------------------------------


def flac_with_header(tmp_path, name="lie.flac", total_samples=None, sample_rate=None, n=16000):
    """A real 1 s FLAC (16 kHz mono) whose STREAMINFO is rewritten: 20 bits of sample rate,
    3 of channels, 5 of bits per sample and 36 of total samples, from byte 18 (FLAC format)."""
    path = tmp_path / name
    soundfile.write(path, sine(220.0, 16000, duration_s=n / 16000), 16000, subtype="PCM_16")
    data = bytearray(path.read_bytes())
    assert data[:4] == b"fLaC" and data[4] & 0x7F == 0  # STREAMINFO comes first
    fields = int.from_bytes(data[18:26], "big")
    if total_samples is not None:
        fields = (fields & ~(2**36 - 1)) | total_samples
    if sample_rate is not None:
        fields = (fields & ~((2**20 - 1) << 44)) | (sample_rate << 44)
    data[18:26] = fields.to_bytes(8, "big")
    path.write_bytes(bytes(data))
    return path


def test_flac_header_claiming_2_to_the_36_samples_is_refused_before_reading(tmp_path):
    path = flac_with_header(tmp_path, total_samples=2**36 - 1)
    with pytest.raises(InputError, match="hours of audio") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


def test_flac_header_claiming_more_than_the_data_holds_allocates_only_the_data(tmp_path):
    import tracemalloc

    # 10**8 samples (1.7 h at 16 kHz: within the limits) claimed, 16 000 present
    path = flac_with_header(tmp_path, total_samples=10**8)
    tracemalloc.start()
    try:
        try:
            samples, _ = load_audio(path)
            assert samples.size <= 16000
        except InputError as error:
            assert_one_line_naming(error, path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20 * 2**20  # 10**8 float64 samples would be 800 MB


def test_flac_of_unknown_length_is_refused(tmp_path):
    path = flac_with_header(tmp_path, total_samples=0)  # 0: "unknown" in FLAC
    with pytest.raises(InputError, match="number of samples") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


@pytest.mark.parametrize("rate", [2**20 - 1, 500])
def test_header_sample_rates_out_of_bounds_are_refused(tmp_path, rate):
    path = flac_with_header(tmp_path, sample_rate=rate)
    with pytest.raises(InputError, match="sample rate") as caught:
        load_audio(path)
    assert_one_line_naming(caught.value, path)


@pytest.mark.parametrize("rate", [1e300, float("inf"), float("nan"), 0, -16000, "16000", True])
def test_sample_rates_passed_in_go_through_the_common_check(tmp_path, rate):
    with pytest.raises(InputError, match="rate"):
        resample(np.zeros(10), rate, 16000)
    with pytest.raises(InputError, match="rate"):
        resample(np.zeros(10), 16000, rate)
    with pytest.raises(InputError, match="sample_rate"):
        write_wav(tmp_path / "x.wav", np.zeros(10), rate)
    assert not (tmp_path / "x.wav").exists()


def test_resampling_to_more_than_the_sample_limit_is_refused():
    # 1 Hz -> 1 MHz multiplies the samples by a million: 2**21 * 1e6 would be 16 PB of float64
    with pytest.raises(InputError, match="more than"):
        resample(np.zeros(2**21), 1.0, 1e6)


@pytest.mark.parametrize("channels", [1, 3])
def test_block_reading_averages_channels_across_many_blocks(tmp_path, monkeypatch, channels):
    from laughsynth.io import audio

    monkeypatch.setattr(audio, "READ_BLOCK_SAMPLES", 999)  # blocks of 999 // channels frames
    rate = 8000
    tones = np.column_stack([sine(100.0 * (c + 1), rate, 0.7, 0.3) for c in range(channels)])
    path = tmp_path / "tones.wav"
    soundfile.write(path, tones, rate, subtype="DOUBLE")  # exact round trip

    samples, sample_rate = load_audio(path)

    assert sample_rate == rate and samples.shape == (tones.shape[0],)
    np.testing.assert_allclose(samples, tones.mean(axis=1), atol=1e-15, rtol=0)


def test_reading_stereo_holds_one_mono_copy_of_the_signal(tmp_path, monkeypatch):
    import tracemalloc

    from laughsynth.io import audio

    monkeypatch.setattr(audio, "READ_BLOCK_SAMPLES", 2**14)
    rate = 48000
    stereo = np.column_stack([sine(300.0, rate, 5.0), sine(500.0, rate, 5.0)])
    path = tmp_path / "stereo.wav"
    soundfile.write(path, stereo, rate, subtype="PCM_16")
    mono_bytes = stereo.shape[0] * 8
    tracemalloc.start()
    try:
        samples, _ = load_audio(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert samples.shape == (stereo.shape[0],)
    # reading all channels at once, then averaging, would hold 3 copies (2-D + mono)
    assert peak < 1.3 * mono_bytes + 8 * 2**14 * 2


def _damaged_mp3_bytes():
    """An MP3 written here, with 200 bytes past its first frame overwritten (seeded)."""
    import io

    buffer = io.BytesIO()
    soundfile.write(buffer, sine(440.0, 44100, 1.0), 44100, format="MP3")
    data = bytearray(buffer.getvalue())
    rng = np.random.default_rng(0)
    for i in rng.integers(200, len(data), 200):
        data[i] = int(rng.integers(0, 256))
    return bytes(data)


def _wav_holding_mpeg(mp3: bytes) -> bytes:
    """A RIFF/WAVE file whose format tag is 0x55 (MPEG Layer III) and whose data is ``mp3``."""
    import struct

    fmt = (struct.pack("<HHIIHHH", 0x55, 1, 44100, 16000, 1, 0, 12)
           + struct.pack("<HIHHH", 1, 2, 417, 1, 1393))  # MPEGLAYER3WAVEFORMAT
    body = (b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
            + b"data" + struct.pack("<I", len(mp3)) + mp3)
    return b"RIFF" + struct.pack("<I", len(body)) + body


@pytest.mark.parametrize("wrap", ["mp3 named .wav", "MPEG inside a WAV"])
def test_mpeg_data_under_any_name_reads_without_decoder_noise(tmp_path, capfd, wrap):
    if "MP3" not in soundfile.available_formats():
        pytest.skip("this libsndfile cannot read MP3")
    mp3 = _damaged_mp3_bytes()
    path = tmp_path / "laugh.wav"
    path.write_bytes(mp3 if wrap == "mp3 named .wav" else _wav_holding_mpeg(mp3))
    capfd.readouterr()
    soundfile.read(str(path))  # the file does make libmpg123 talk ...
    assert capfd.readouterr().err != ""

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (damaged frames decode loud)
        try:
            load_audio(path)
        except InputError as error:
            assert_one_line_naming(error, path)

    assert capfd.readouterr().err == ""  # ... but not through load_audio


@pytest.mark.parametrize("bad", [None, 5, 1.5, b"x.wav", "", "a\x00b.wav", "x" * 256 + ".wav"])
def test_paths_that_are_not_paths_are_input_errors(bad, tmp_path):
    with pytest.raises(InputError, match="path"):
        load_audio(bad)
    with pytest.raises(InputError, match="path"):
        write_wav(bad, np.zeros(10), 16000)


def test_fifo_and_device_are_refused_without_blocking(tmp_path):
    import os

    fifo = tmp_path / "pipe.wav"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        load_audio(fifo)  # opening a FIFO for reading would wait for a writer forever
    zero = tmp_path / "zero.wav"
    zero.symlink_to("/dev/zero")
    with pytest.raises(InputError, match="not a regular file"):
        load_audio(zero)


def test_audio_format_reads_the_header_only_and_refuses_what_load_audio_refuses(tmp_path):
    import os

    from laughsynth.io.audio import audio_format

    path = tmp_path / "x.wav"
    soundfile.write(path, np.zeros((300, 2)), 22050, subtype="PCM_24")
    header = audio_format(path)
    assert (header.format, header.subtype, header.channels, header.sample_rate,
            header.frames) == ("WAV", "PCM_24", 2, 22050, 300)
    fifo = tmp_path / "pipe.wav"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        audio_format(fifo)
    (tmp_path / "text.wav").write_text("not audio")
    with pytest.raises(InputError, match="cannot read audio"):
        audio_format(tmp_path / "text.wav")
