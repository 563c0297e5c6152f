"""Trials of the transcriber on recordings made here: a laugh with a set burst rate, degraded.

    python scripts/transcriber_trials.py [--seed 0]

Each trial synthesizes one SYNTHETIC laugh (:func:`laughsynth.synthetic.make_laugh`, two bouts,
with voices the shipped model never heard: ``voices(4, seed=11)``) at a pulse rate set here,
then degrades it: white noise at 10 dB SNR, reverberation (an exponentially decaying noise
impulse response, RT60 0.6 s), clipping (+18 dB into full scale), 44.1 kHz stereo, 6 s of
silence around it, speech-like babble or music-like tones before and after it (SYNTHETIC too,
made below: they are not recordings of speech or music), and all of that at once. Printed per
trial: the rate set, the laugh's true mean burst rate (the plan jitters the intervals), the rate
the transcriber found (:func:`laughsynth.burst_rate_hz` of its transcript), bursts true/found,
found bursts outside the laugh (in the babble or music), and the spans it marked as silence
because they did not look like laughter.

Speech-like babble: syllables at 4-6 per second, each a consonant (voiced nasal, voiced stop,
/s/, voiceless stop or a glide) and a vowel whose formants are drawn anew every syllable from
eight vowels (Hillenbrand et al. 1995 averages), a falling F0 with accents (110-200 Hz), voicing
running through the voiced consonants. Music-like: a legato melody of harmonic tones (a decaying
piano-like envelope, 3-5 notes per second, 200-800 Hz).
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.signal import lfilter

from laughsynth.bursts import burst_rate_hz, find_bursts
from laughsynth.io.audio import resample
from laughsynth.synthetic import make_laugh, voices
from laughsynth.transcriber.transcribe import transcribe_detailed

RATE = 16000
VOWEL_FORMANTS_HZ = [(270, 2290, 3010), (390, 1990, 2550), (530, 1840, 2480), (660, 1720, 2410),
                     (730, 1090, 2440), (570, 840, 2410), (440, 1020, 2240), (300, 870, 2240)]


def resonator(x, freq, bandwidth, rate=RATE):
    r = np.exp(-np.pi * bandwidth / rate)
    a = [1.0, -2 * r * np.cos(2 * np.pi * freq / rate), r * r]
    return lfilter([1.0 - r], a, x)


def harmonic(f0, rate=RATE):
    phase = 2 * np.pi * np.cumsum(f0) / rate
    out = np.zeros_like(f0)
    for k in range(1, 40):
        out += np.where(k * f0 < rate / 2 - 200, np.sin(k * phase) / k, 0.0)
    return out


def babble(duration_s, rng, rate=RATE):
    """Speech-like babble (see the module docstring), peak 0.5."""
    n = int(duration_s * rate)
    t = np.arange(n) / rate
    f0 = 170 - 50 * t / duration_s + 25 * np.sin(2 * np.pi * 0.7 * t + rng.uniform(0, 6))
    voiced_src = harmonic(f0)
    noise = rng.normal(0, 1, n)
    out = np.zeros(n)
    pos = 0
    while pos < n:
        length = int(rate / rng.uniform(4.0, 6.0))
        seg = slice(pos, min(pos + length, n))
        m = seg.stop - seg.start
        f1, f2, f3 = VOWEL_FORMANTS_HZ[rng.integers(len(VOWEL_FORMANTS_HZ))]
        vowel = voiced_src[seg]
        for f, b in ((f1, 80), (f2, 100), (f3, 150)):
            vowel = resonator(vowel, f, b)
        env = np.ones(m)
        c = int(0.3 * m)
        kind = rng.integers(5)
        if kind == 0:    # voiced nasal: a murmur, voicing continues
            env[:c] = 0.3
        elif kind == 1:  # voiced stop: a short weak closure
            env[: c // 2] = 0.15
        elif kind == 2:  # /s/: voiceless high noise
            env[:c] = 0.0
            hiss = np.diff(np.diff(noise[seg], prepend=0), prepend=0)[:c] * 0.15
            vowel[:c] = hiss
            env[:c] = 1.0
        elif kind == 3:  # voiceless stop: closure then a burst
            env[:c] = 0.02
        ramp = np.minimum(1, np.minimum(np.arange(m), m - np.arange(m)) / (0.015 * rate))
        out[seg] = vowel / (np.std(vowel) + 1e-9) * env * ramp * rng.uniform(0.5, 1.0)
        pos += length
    return 0.5 * out / np.max(np.abs(out))


def music(duration_s, rng, rate=RATE):
    """Legato harmonic tones (see the module docstring), peak 0.5."""
    n = int(duration_s * rate)
    out = np.zeros(n + rate)
    pos = 0
    while pos < n:
        length = int(rate / rng.uniform(3.0, 5.0))
        f = 200 * 2 ** (rng.integers(0, 25) / 12)
        m = length + rate // 2  # notes ring on under the next one
        tt = np.arange(m) / rate
        tone = sum(np.sin(2 * np.pi * k * f * tt) / k**1.5 for k in range(1, 8) if k * f < 7000)
        out[pos: pos + m] += tone * np.exp(-tt / 0.35) * np.minimum(1, tt / 0.01)
        pos += length
    out = out[:n]
    return 0.5 * out / np.max(np.abs(out))


def reverb(x, rng, rt60=0.6, rate=RATE):
    n = int(rt60 * rate)
    t = np.arange(n) / rate
    ir = rng.normal(0, 1, n) * np.exp(-6.9 * t / rt60)
    ir[0] = 1.0 / 0.3  # the direct sound, ~ -10 dB direct-to-reverberant ... over the tail
    wet = np.convolve(x, ir)[: x.size]
    return wet / np.max(np.abs(wet)) * np.max(np.abs(x))


def add_noise(x, snr_db, rng):
    active = x[np.abs(x) > 1e-3]
    power = float(np.mean(active**2))
    return x + rng.normal(0, np.sqrt(power / 10 ** (snr_db / 10)), x.size)


def around(x, before, after):
    return np.concatenate([before, x, after]), before.size / RATE


def trial(name, laugh, plan, rate_set, rng, conditions):
    x, offset = laugh.copy(), 0.0
    rate = RATE
    for condition in conditions:
        if condition == "noise":
            x = add_noise(x, 10.0, rng)
        elif condition == "reverb":
            x = reverb(x, rng)
        elif condition == "clip":
            x = np.clip(x * 10 ** (18 / 20), -1.0, 1.0)
        elif condition in ("speech", "music"):
            make = babble if condition == "speech" else music
            scale = np.max(np.abs(x))
            x, shift = around(x, make(3.0, rng) * scale * 1.6, make(2.5, rng) * scale * 1.6)
            offset += shift
        elif condition == "silence":
            pad = np.zeros(6 * RATE)
            x, shift = around(x, pad, pad)
            offset += shift
    samples = np.clip(x, -1.0, 1.0)
    if "stereo44k" in conditions:
        mono = resample(samples, RATE, 44100)
        mono = np.clip(mono, -1.0, 1.0)  # resampling a clipped signal rings past full scale
        samples, rate = np.column_stack([mono, 0.7 * mono]), 44100
    result = transcribe_detailed((samples, rate))
    found = find_bursts(result.transcript)
    laugh_end = offset + plan.duration
    outside = sum(1 for b in found if b.start_s < offset - 0.05 or b.start_s > laugh_end + 0.05)
    rate_found = burst_rate_hz(result.transcript)
    silenced = ", ".join(f"{a:.2f}-{b:.2f}" for a, b in result.silenced_runs) or "none"
    true_bursts = sum(len(o) for o in plan.pulse_onsets_s())
    print(f"{name:<34} set {rate_set:4.1f} Hz  true {plan.mean_burst_rate_hz:4.2f} Hz  found "
          + ("  n/a  " if rate_found is None else f"{rate_found:5.2f} Hz")
          + f"  bursts {true_bursts:2d}/{len(found):2d}  outside laugh {outside}"
          f"  laugh {offset:.2f}-{laugh_end:.2f} s  silenced: {silenced}")


TRIALS = [
    ("clean", ()),
    ("noise 10 dB SNR", ("noise",)),
    ("reverberation RT60 0.6 s", ("reverb",)),
    ("clipped (+18 dB)", ("clip",)),
    ("44.1 kHz stereo", ("stereo44k",)),
    ("6 s silence either side", ("silence",)),
    ("speech-like babble around", ("speech",)),
    ("music-like tones around", ("music",)),
    ("babble + reverb + noise + clip", ("speech", "reverb", "noise", "clip", "stereo44k")),
]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    speakers = voices(4, seed=11)
    for k, rate_set in enumerate((3.5, 4.5, 5.5, 6.5)):
        voice = speakers[k]
        plan, laugh = make_laugh(voice, seed=args.seed + k, sample_rate=RATE, n_bouts=2,
                                 intensity=0.7, pulse_rate_hz=rate_set, bout_kinds="a")
        print(f"-- laugh {k}: voice {voice.name} (F0 {voice.f0_hz:.0f} Hz), set rate "
              f"{rate_set} Hz, {plan.duration:.2f} s")
        for j, (name, conditions) in enumerate(TRIALS):
            rng = np.random.default_rng([args.seed, k, j])
            trial(name, laugh, plan, rate_set, rng, conditions)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
