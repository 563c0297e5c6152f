"""Transcribing laughs made with a set pulse rate, by voices the shipped model never heard."""

import numpy as np
import pytest

import laughsynth
from laughsynth.bursts import burst_rate_hz, find_bursts
from laughsynth.errors import InputError
from laughsynth.io.audio import resample
from laughsynth.synthetic import make_laugh, voices
from laughsynth.transcriber import transcribe, transcribe_detailed

RATE = 16000


@pytest.fixture(scope="module")
def laugh():
    voice = voices(3, seed=23)[2]  # not one of the bootstrap corpus's voices (seed 0)
    plan, samples = make_laugh(voice, seed=5, sample_rate=RATE, n_bouts=2, intensity=0.7,
                               pulse_rate_hz=5.0, bout_kinds="a")
    return plan, samples


def test_burst_count_and_rate_match_the_plan(laugh):
    plan, samples = laugh
    script = transcribe((samples, RATE))
    true_bursts = sum(len(onsets) for onsets in plan.pulse_onsets_s())
    assert len(find_bursts(script)) == true_bursts
    assert burst_rate_hz(script) == pytest.approx(plan.mean_burst_rate_hz, rel=0.05)
    assert script.duration == pytest.approx(samples.size / RATE)


def test_burst_onsets_lie_near_the_planned_onsets(laugh):
    plan, samples = laugh
    found = np.array([b.start_s for b in find_bursts(transcribe((samples, RATE)))])
    planned = np.concatenate(plan.pulse_onsets_s())
    assert np.max(np.min(np.abs(found[:, None] - planned[None, :]), axis=1)) < 0.05


def test_every_burst_peaks_in_its_vowel(laugh):
    _, samples = laugh
    result = transcribe_detailed((samples, RATE))
    env, step = result.frames.envelope_db, result.frames.step_s
    vowels = [s for s in result.transcript.segments if s.phoneme == "a" and not s.inhaled]
    for burst in find_bursts(result.transcript):
        lo, hi = int(np.ceil(burst.start_s / step)), int(burst.end_s / step)
        peak_s = (lo + int(np.argmax(env[lo: hi + 1]))) * step
        vowel = next(v for v in vowels if abs(v.end - burst.end_s) < 1e-9)
        assert vowel.start - step <= peak_s <= vowel.end + step


def test_inhalations_are_flagged(laugh):
    plan, samples = laugh
    script = transcribe((samples, RATE))
    planned_in = [s for s in plan.segments if s.airflow == "i"]
    found_in = [s for s in script.segments if s.inhaled]
    assert planned_in and found_in
    for seg in planned_in:  # each planned inhalation overlaps an inhaled segment found
        assert any(f.start < seg.end and seg.start < f.end for f in found_in)


def test_rate_and_channels_do_not_change_the_bursts(laugh):
    _, samples = laugh
    mono = transcribe((samples, RATE))
    high = resample(samples, RATE, 44100)
    stereo = transcribe((np.column_stack([high, 0.5 * high]), 44100))
    assert [round(b.start_s, 2) for b in find_bursts(stereo)] == pytest.approx(
        [round(b.start_s, 2) for b in find_bursts(mono)], abs=0.021)


def test_silence_and_a_steady_tone_hold_no_bursts():
    quiet = np.random.default_rng(0).normal(0.0, 1e-4, 3 * RATE)
    assert transcribe((quiet, RATE)).phonemes == ("sil",)
    t = np.arange(3 * RATE) / RATE
    tone = 0.3 * np.sign(np.sin(2 * np.pi * 220 * t))
    assert find_bursts(transcribe((tone, RATE))) == []


def test_render_without_a_transcript_transcribes(laugh):
    plan, samples = laugh
    anim = laughsynth.render((samples, RATE), seed=0)
    assert anim.meta.transcript.startswith("automatic transcription")
    assert anim.meta.burst_rate_hz == pytest.approx(plan.mean_burst_rate_hz, rel=0.05)


def test_bad_audio_is_an_input_error(tmp_path):
    with pytest.raises(InputError):
        transcribe(tmp_path / "missing.wav")
    with pytest.raises(InputError):
        transcribe((np.array([np.nan, 0.0]), RATE))
    with pytest.raises(InputError):
        transcribe((np.zeros(100), RATE), model=tmp_path)


def test_a_dc_offset_changes_nothing(laugh):
    _, samples = laugh
    plain = [round(b.start_s, 2) for b in find_bursts(transcribe((samples, RATE)))]
    offset = [round(b.start_s, 2) for b in find_bursts(transcribe((samples + 0.3, RATE)))]
    assert offset == pytest.approx(plain, abs=0.011)


def test_a_click_in_silence_is_not_a_burst():
    quiet = np.random.default_rng(1).normal(0.0, 1e-4, 2 * RATE)
    quiet[RATE] = 0.9
    assert transcribe((quiet, RATE)).phonemes == ("sil",)


def test_a_soft_giggles_short_second_bout_is_laughter_too():
    # measure_body's soft giggle: its second bout holds two calls whose vowel drifts as the
    # pitch falls (cepstral distance just over the repeat threshold), 0.34 s after the first
    plan, samples = make_laugh(voices(8)[1], seed=0, sample_rate=RATE, intensity=0.15,
                               pulse_rate_hz=5.5, n_bouts=2, bout_kinds="ic")
    onsets = plan.pulse_onsets_s()
    assert [len(bout) for bout in onsets] == [4, 2]
    found = np.array([b.start_s for b in find_bursts(transcribe((samples, RATE)))])
    assert found.size == 6
    assert np.all(np.abs(found[4:] - np.asarray(onsets[1])) < 0.05)
