"""The 10 ms measurements against signals whose level, pitch and crossings are known."""

import numpy as np
import pytest

from laughsynth.errors import InputError
from laughsynth.transcriber.analysis import SAMPLE_RATE, analyze_frames, n_frames_for

T = np.arange(SAMPLE_RATE) / SAMPLE_RATE  # one second


def test_full_scale_sine_reads_praats_9097_db():
    # Praat: a full-scale sine as pascal has mean square 1/2 -> 10 log10(0.5 / 4e-10) dB
    frames = analyze_frames(np.sin(2 * np.pi * 440 * T))
    middle = frames.envelope_db[20:80]
    assert np.allclose(middle, 10 * np.log10(0.5 / 4e-10), atol=0.05)


def test_level_follows_gain():
    loud = analyze_frames(np.sin(2 * np.pi * 300 * T)).envelope_db[20:80]
    quiet = analyze_frames(0.1 * np.sin(2 * np.pi * 300 * T)).envelope_db[20:80]
    assert np.allclose(loud - quiet, 20.0, atol=0.05)


@pytest.mark.parametrize("f0", [110.0, 250.0, 440.0])
def test_periodic_frames_are_voiced_at_their_f0(f0):
    square = np.sign(np.sin(2 * np.pi * f0 * T)) * 0.3
    frames = analyze_frames(square)
    assert np.all(frames.periodicity[10:90] > 0.9)
    assert np.median(frames.f0_hz[10:90]) == pytest.approx(f0, rel=0.03)


def test_white_noise_is_unvoiced():
    noise = np.random.default_rng(0).normal(0.0, 0.1, SAMPLE_RATE)
    frames = analyze_frames(noise)
    assert np.mean(frames.voiced[10:90]) < 0.1


def test_zero_crossing_rate_of_a_sine():
    frames = analyze_frames(0.5 * np.sin(2 * np.pi * 1000 * T + 0.3))
    assert np.allclose(frames.zcr[10:90], 2 * 1000 / SAMPLE_RATE, atol=0.005)


def test_mel_spectrum_peaks_in_the_band_of_the_tone():
    low = analyze_frames(np.sin(2 * np.pi * 300 * T)).mel_db[50]
    high = analyze_frames(np.sin(2 * np.pi * 5000 * T)).mel_db[50]
    assert np.argmax(low) < 4 < 18 < np.argmax(high)


def test_frame_grid_reaches_the_last_sample():
    x = np.zeros(12345)
    frames = analyze_frames(x)
    assert frames.n_frames == n_frames_for(12345 / SAMPLE_RATE) == 12345 // 160 + 1
    assert np.all(frames.f0_hz == 0)


def test_other_rates_and_empty_audio_are_refused():
    with pytest.raises(InputError):
        analyze_frames(np.zeros(100), sample_rate=44100)
    with pytest.raises(InputError):
        analyze_frames(np.zeros(0))


def test_intensity_agrees_with_praat_on_a_laugh():
    import parselmouth

    from laughsynth.synthetic import make_laugh, voices
    from laughsynth.transcriber.analysis import _intensity_db

    _, x = make_laugh(voices(1, seed=3)[0], seed=1, sample_rate=SAMPLE_RATE)
    praat = parselmouth.Sound(x, SAMPLE_RATE).to_intensity(minimum_pitch=75.0, time_step=0.01,
                                                          subtract_mean=True)
    times, levels = praat.xs(), praat.values[0]
    # Praat's frame at time t is centred on sample t * rate - 1/2 (0-based)
    ours = _intensity_db(x, np.rint(times * SAMPLE_RATE - 0.5).astype(int))
    sound = levels > 30.0
    difference = np.abs(ours - levels)[sound]
    assert np.median(difference) < 0.1 and np.percentile(difference, 99) < 1.0
