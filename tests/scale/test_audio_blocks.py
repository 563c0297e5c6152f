"""Reading audio without extra copies: resampling block by block, the Greta .wav copied through.

(Peak memory itself is measured by ``scripts/bench_render.py``, in fresh processes.)
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
import soundfile

import laughsynth.io.audio as audio
from laughsynth.io.audio import (
    load_audio,
    load_audio_resampled,
    remember_wav,
    resample,
    write_wav,
)


def sine(freq_hz, rate, duration_s, amplitude=0.5, channels=1):
    t = np.arange(int(round(duration_s * rate))) / rate
    one = amplitude * np.sin(2 * np.pi * freq_hz * t)
    return one if channels == 1 else np.column_stack([one] * channels)


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of 1000 samples: a second of audio is read (and resampled) in many pieces."""
    monkeypatch.setattr(audio, "READ_BLOCK_SAMPLES", 1000)


@pytest.mark.parametrize("channels", [1, 2])
def test_a_file_resampled_in_blocks_equals_the_whole_signal_resampled(tmp_path, small_blocks,
                                                                      channels):
    path = tmp_path / "a.flac"
    soundfile.write(path, sine(440.0, 44100, 1.3, channels=channels), 44100, subtype="PCM_24")
    read = load_audio_resampled(path, 16000)
    samples, rate, n = read.samples, read.file_rate, read.n_file_samples
    whole, file_rate = load_audio(path)
    assert (rate, n) == (44100, whole.size) and whole.size == round(1.3 * 44100)
    np.testing.assert_array_equal(samples, resample(whole, 44100, 16000))
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(samples.size)))
    assert abs(np.argmax(spectrum) * 16000 / samples.size - 440.0) < 1.0


def test_a_loud_float_file_is_clipped_before_resampling_with_one_warning(tmp_path, small_blocks):
    path = tmp_path / "loud.wav"
    soundfile.write(path, sine(300.0, 44100, 0.5, amplitude=1.5), 44100, subtype="FLOAT")
    with pytest.warns(UserWarning, match=r"peak 1\.500"):
        samples = load_audio_resampled(path, 16000).samples
    clipped = np.clip(sine(300.0, 44100, 0.5, amplitude=1.5), -1.0, 1.0)
    np.testing.assert_allclose(samples, resample(clipped.astype(np.float32), 44100, 16000),
                               atol=1e-6)


def test_a_16khz_mono_pcm16_wav_is_copied_through_byte_for_byte(tmp_path):
    source = tmp_path / "in.wav"
    pcm = (sine(220.0, 16000, 0.7) * 32767).astype(np.int16)
    soundfile.write(source, pcm, 16000, subtype="PCM_16")
    read = load_audio_resampled(source, 16000)
    assert read.greta_wav == source
    samples = read.samples.astype(np.float64)  # what a render keeps: Praat's float64 copy
    remember_wav(samples, read.greta_wav)
    assert not samples.flags.writeable  # frozen, so they stay the file's samples
    out = tmp_path / "out.wav"
    write_wav(out, samples, 16000)
    assert out.read_bytes() == source.read_bytes()


def test_changed_samples_or_a_changed_file_are_encoded_not_copied(tmp_path):
    source = tmp_path / "in.wav"
    pcm = (sine(220.0, 16000, 0.5) * 32767).astype(np.int16)
    soundfile.write(source, pcm, 16000, subtype="PCM_16")
    read = load_audio_resampled(source, 16000)
    samples = read.samples
    remember_wav(samples, read.greta_wav)
    louder = samples * 0.5
    write_wav(tmp_path / "half.wav", louder, 16000)
    np.testing.assert_allclose(soundfile.read(tmp_path / "half.wav")[0], louder, atol=1 / 32767)
    # the file changes on disk after it was read: what was read is written, not the new file
    soundfile.write(source, np.zeros(100, dtype=np.int16), 16000, subtype="PCM_16")
    stat = source.stat()
    os.utime(source, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    write_wav(tmp_path / "kept.wav", samples, 16000)
    np.testing.assert_allclose(soundfile.read(tmp_path / "kept.wav")[0], samples, atol=1 / 32767)


@pytest.mark.parametrize("subtype, rate, channels", [("PCM_24", 16000, 1), ("PCM_16", 22050, 1),
                                                     ("PCM_16", 16000, 2)])
def test_other_files_are_not_copied_through(tmp_path, subtype, rate, channels):
    source = tmp_path / "in.wav"
    soundfile.write(source, sine(220.0, rate, 0.3, channels=channels), rate, subtype=subtype)
    read = load_audio_resampled(source, 16000)
    assert read.greta_wav is None
    samples = read.samples
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_wav(tmp_path / "out.wav", samples, 16000)
    info = soundfile.info(tmp_path / "out.wav")
    assert (info.samplerate, info.channels, info.subtype) == (16000, 1, "PCM_16")
    assert (tmp_path / "out.wav").read_bytes() != source.read_bytes()


def test_a_render_of_a_greta_wav_saves_the_very_same_wav(tmp_path):
    import laughsynth

    example = audio.Path(__file__).resolve().parents[2] / "corpora" / "example"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        animation = laughsynth.render(example / "laugh.wav", example / "laugh.lab")
    animation.save(tmp_path / "out")
    assert (tmp_path / "out.wav").read_bytes() == (example / "laugh.wav").read_bytes()


@pytest.mark.parametrize("subtype", ["PCM_16", "PCM_24", "PCM_U8"])
def test_integer_pcm_is_held_in_float32_with_the_very_values_float64_reading_gives(tmp_path,
                                                                                   subtype):
    path = tmp_path / "in.wav"
    soundfile.write(path, sine(330.0, 16000, 0.4, amplitude=0.9), 16000, subtype=subtype)
    read = load_audio_resampled(path, 16000)
    assert read.samples.dtype == np.float32
    np.testing.assert_array_equal(read.samples.astype(np.float64),
                                  soundfile.read(path, dtype="float64")[0])


def test_the_laugh_keeps_praats_copy_of_the_samples_not_its_own(tmp_path):
    from laughsynth.frontend import analyze_laugh

    example = audio.Path(__file__).resolve().parents[2] / "corpora" / "example"
    laugh = analyze_laugh(example / "laugh.wav", example / "laugh.lab")
    assert laugh.samples.dtype == np.float64 and not laugh.samples.flags.owndata
    np.testing.assert_array_equal(laugh.samples, soundfile.read(example / "laugh.wav")[0])
