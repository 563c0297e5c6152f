"""Bursts, bouts, burst rate and intensity: hand-built transcripts and set signal levels."""

import numpy as np
import pytest

from laughsynth.bursts import (
    Burst,
    burst_rate_hz,
    estimate_intensity,
    find_bursts,
    laughter_span,
)
from laughsynth.errors import InputError
from laughsynth.transcript import Segment, Transcript


def build(parts, start=0.0):
    """Transcript from (class, duration_s[, inhaled]) tuples laid end to end from ``start``."""
    segments = []
    t = start
    for part in parts:
        phoneme, duration = part[0], part[1]
        inhaled = part[2] if len(part) > 2 else False
        segments.append(Segment(t, t + duration, phoneme, inhaled))
        t += duration
    return Transcript.from_segments(segments)


def ha(times, period, onset="fricative", vowel="a"):
    """``times`` "ha" bursts, one every ``period`` seconds (onset 0.06 s, vowel the rest)."""
    return [(onset, 0.06), (vowel, period - 0.06)] * times


def test_ha_ha_ha_every_200_ms_is_5_hz():
    transcript = build([("sil", 0.5), *ha(3, 0.2), ("sil", 0.6)])
    bursts = find_bursts(transcript)
    assert [b.start_s for b in bursts] == pytest.approx([0.5, 0.7, 0.9])
    assert [b.end_s for b in bursts] == pytest.approx([0.7, 0.9, 1.1])
    assert {b.bout for b in bursts} == {0}
    assert burst_rate_hz(transcript) == pytest.approx(5.0)
    assert laughter_span(transcript) == pytest.approx((0.5, 1.1))


def test_two_bouts_split_by_a_long_silence():
    # bout 0: 2 bursts 0.25 s apart (4 Hz); bout 1: 3 bursts 0.2 s apart (5 Hz)
    transcript = build([*ha(2, 0.25), ("sil", 1.0), *ha(3, 0.2)])
    bursts = find_bursts(transcript)
    assert [b.bout for b in bursts] == [0, 0, 1, 1, 1]
    # pooled intervals 0.25, 0.2, 0.2 (the 1.25 s across the pause is not one)
    assert burst_rate_hz(transcript) == pytest.approx(3 / 0.65)
    # with a pause threshold above 1 s the silence no longer splits the bout, but the 1.25 s
    # interval is over twice the median: a pause between pulse trains, left out all the same
    assert burst_rate_hz(transcript, max_pause_s=1.5) == pytest.approx(3 / 0.65)


def test_unmarked_pauses_do_not_drag_the_rate_down():
    # 4 Hz pulses, then a 0.6 s exhaled fricative (no bout break), then 4 Hz again
    transcript = build([*ha(4, 0.25), ("fricative", 0.6), *ha(4, 0.25)])
    assert burst_rate_hz(transcript) == pytest.approx(4.0)
    # a slow but regular laugh keeps its own rate
    assert burst_rate_hz(build([*ha(5, 0.4)])) == pytest.approx(2.5)


def test_laughter_episodes_split_at_long_silences_only():
    from laughsynth.bursts import laughter_episodes

    transcript = build([("sil", 0.5), *ha(3, 0.2), ("sil", 0.4), *ha(2, 0.2), ("sil", 1.5),
                        *ha(2, 0.25), ("sil", 0.3)])
    episodes = laughter_episodes(transcript)
    assert len(episodes) == 2
    assert episodes[0].segments[0].start == pytest.approx(0.5)
    assert episodes[0].segments[-1].end == pytest.approx(0.5 + 0.6 + 0.4 + 0.4)
    assert episodes[1].segments[0].start == pytest.approx(0.5 + 1.4 + 1.5)
    assert episodes[1].segments[-1].phoneme != "sil"
    assert laughter_episodes(build([("sil", 2.0)])) == []


def test_short_silence_does_not_split_a_bout():
    transcript = build([*ha(1, 0.2), ("sil", 0.1), *ha(1, 0.2)])
    bursts = find_bursts(transcript)
    assert [b.bout for b in bursts] == [0, 0]
    assert burst_rate_hz(transcript) == pytest.approx(1 / 0.3)


def test_inhalation_ends_a_bout_and_is_never_a_burst():
    transcript = build([
        *ha(2, 0.2),
        ("fricative", 0.1, True), ("a", 0.3, True),  # an inhaled "ha"
        *ha(2, 0.25),
    ])
    bursts = find_bursts(transcript)
    assert len(bursts) == 4
    assert [b.bout for b in bursts] == [0, 0, 1, 1]
    assert all(not (0.4 <= b.start_s < 0.8) for b in bursts)
    assert burst_rate_hz(transcript) == pytest.approx(1 / np.mean([0.2, 0.25]))
    # the inhalation is part of the laughter episode
    assert laughter_span(transcript) == pytest.approx((0.0, 1.3))


def test_onsets_and_vowels_alone():
    transcript = build([
        ("a", 0.15),                        # vowel without onset: starts at the vowel
        ("fricative", 0.05, True), ("e", 0.15),  # inhaled onset: not in the burst, ends the bout
        ("glotstop", 0.03), ("o", 0.12),    # glottal stop onset
        ("fricative", 0.1),                 # onset without a vowel: no burst
    ])
    bursts = find_bursts(transcript)
    assert len(bursts) == 3 and all(isinstance(b, Burst) for b in bursts)
    assert [b.start_s for b in bursts] == pytest.approx([0.0, 0.2, 0.35])
    assert [b.end_s for b in bursts] == pytest.approx([0.15, 0.35, 0.5])
    assert [b.bout for b in bursts] == [0, 1, 1]


def test_no_rate_without_two_bursts_in_a_bout():
    silent = build([("sil", 2.0)])
    assert find_bursts(silent) == []
    assert burst_rate_hz(silent) is None
    assert laughter_span(silent) is None
    single = build([("sil", 0.2), *ha(1, 0.2), ("sil", 1.0), *ha(1, 0.2)])
    assert burst_rate_hz(single) is None
    with pytest.raises(InputError):
        find_bursts(single, max_pause_s=-1)


# -- intensity ----------------------------------------------------------------------------------
A, SIL = 12, 1  # class indices of "a" and "sil"


def test_intensity_hand_values():
    n = 100
    # laughter at 62.5 dB (halfway from 45 to 80: loudness 0.5) over a floor of 17.5 dB (45 dB of
    # contrast: halfway from 25 to 65 dB: 0.5); no transcript: no pulses term
    level = np.concatenate([np.full(n, 62.5), np.full(n, 17.5)])
    classes = np.concatenate([np.full(n, A), np.full(n, SIL)])
    assert estimate_intensity(level, classes) == pytest.approx(0.3 * 0.5 + 0.4 * 0.5)
    script = build([*ha(6, 0.2), ("sil", 0.5), *ha(6, 0.2)])  # 6 pulses per bout: 0.5
    assert estimate_intensity(level, classes, script) == pytest.approx(0.35 + 0.3 * 0.5)
    loud = np.concatenate([np.full(n, 80.0), np.full(n, 10.0)])
    dense = build([*ha(10, 0.2)])
    assert estimate_intensity(loud, classes, dense) == pytest.approx(1.0)


def test_a_quieter_recording_of_the_same_laugh_loses_only_the_loudness_term():
    n = 100
    classes = np.concatenate([np.full(n, A), np.full(n, SIL)])
    script = build([*ha(5, 0.2)])
    level = np.concatenate([np.full(n, 70.0), np.full(n, 15.0)])
    drop = estimate_intensity(level, classes, script) - estimate_intensity(level - 20, classes,
                                                                           script)
    assert drop == pytest.approx(0.3 * 20 / 35)


def test_louder_denser_and_more_contrasted_is_stronger_and_bounded():
    n = 100
    classes = np.concatenate([np.full(n, A), np.full(n, SIL)])

    def level(laugh_db, floor_db):
        return np.concatenate([np.full(n, laugh_db), np.full(n, floor_db)])

    few, many = build([*ha(2, 0.2)]), build([*ha(8, 0.2)])
    assert estimate_intensity(level(72, 20), classes, few) > estimate_intensity(
        level(55, 20), classes, few)
    assert estimate_intensity(level(60, 10), classes, few) > estimate_intensity(
        level(60, 30), classes, few)
    assert estimate_intensity(level(60, 20), classes, many) > estimate_intensity(
        level(60, 20), classes, few)
    for laugh_db, floor_db in ((150, -300), (-300, -300), (60, 60)):
        assert 0.0 <= estimate_intensity(level(laugh_db, floor_db), classes, many) <= 1.0


def test_silence_is_zero():
    n = 50
    assert estimate_intensity(np.full(n, 70.0), np.full(n, SIL)) == 0.0


def test_frame_classes_must_match_the_frames():
    with pytest.raises(InputError):
        estimate_intensity(np.full(20, 60.0), np.full(10, A))


def test_calibration_against_parselmouth():
    """Praat reads a -11 dBFS sine as ~80 dB (loudness 1) and a -46 dBFS sine as ~45 dB (0)."""
    parselmouth = pytest.importorskip("parselmouth")
    rate = 16000
    t = np.arange(rate) / rate
    means = []
    for dbfs in (-11.0, -46.0):
        sound = parselmouth.Sound(10 ** (dbfs / 20) * np.sin(2 * np.pi * 220 * t), rate)
        means.append(float(np.mean(sound.to_intensity(time_step=0.01).values[0])))
    assert means[0] == pytest.approx(80.0, abs=0.1)
    assert means[1] == pytest.approx(45.0, abs=0.1)


def test_consecutive_silences_add_up_to_a_pause():
    # 0.2 s + 0.3 s of silence in two segments split a bout like one 0.5 s silence does
    split = build([*ha(3, 0.2), ("sil", 0.2), ("sil", 0.3), *ha(3, 0.25)])
    whole = build([*ha(3, 0.2), ("sil", 0.5), *ha(3, 0.25)])
    assert [b.bout for b in find_bursts(split)] == [b.bout for b in find_bursts(whole)]
    assert burst_rate_hz(split) == pytest.approx(burst_rate_hz(whole))


def test_bursts_asked_again_are_the_same_in_a_new_list_and_follow_the_pause():
    transcript = build([*ha(2, 0.2), ("sil", 0.5), *ha(2, 0.2)])
    first = find_bursts(transcript)
    first.clear()  # the caller's list: what the next call returns is its own
    again = find_bursts(transcript)
    assert [b.bout for b in again] == [0, 0, 1, 1]
    assert [b.bout for b in find_bursts(transcript, max_pause_s=1.0)] == [0, 0, 0, 0]
    twin = build([*ha(2, 0.2), ("sil", 0.5), *ha(2, 0.2)])  # equal, but another transcript
    assert find_bursts(twin) == again
