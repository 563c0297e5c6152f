"""Benchmark the transcriber on the bootstrap corpus's held-out laughs, against an energy-peak
baseline, and time it.

    python scripts/bench_transcriber.py [--model models/transcriber] [--snr-db 20] [--repeats 3]

The bootstrap corpus (seed 0, 48 laughs, SYNTHETIC) is regenerated in a temporary folder; only
the laughs the shipped model's manifest lists as held out are scored (neither the transcriber
nor the face bundle was fitted on them). Printed, for the transcriber and the baseline:

* **burst count error**: found minus true bursts per laugh (mean, and mean absolute);
* **burst onset F1**: a found burst onset matches a true one within +-50 ms (one to one, in time
  order); precision, recall, F1 pooled over the laughs;
* **frame accuracy** over 10 ms frames (the 14 classes), and the transcriber's confusion matrix;
* the same on the held-out laughs with white noise added at ``--snr-db`` (re the laugh's power);
* **speed**: seconds of audio transcribed per second of computing (x real time), best of
  ``--repeats``, beside the prosody (Parselmouth) the render computes anyway.

Bursts are :func:`laughsynth.bursts.find_bursts` of each transcript (onset = the h before a
vowel, or the vowel). The baseline is the plain energy-peak method: every intensity peak at
least 3 dB prominent in sound (:func:`laughsynth.transcriber.segmentation.find_landmarks`) is a
burst whose onset is the lowest point in the 150 ms before it; its frames, from that onset to
the next valley, are the vowel ``a`` (the commonest class of laughter nuclei), the rest ``sil``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from laughsynth.bursts import find_bursts
from laughsynth.io.audio import load_audio
from laughsynth.io.transcripts import read_transcript
from laughsynth.phonemes import PHONEMES
from laughsynth.synthetic.corpus import make_bootstrap_corpus
from laughsynth.transcriber.analysis import STEP_S, analyze_frames
from laughsynth.transcriber.model import default_transcriber_path, load_transcriber
from laughsynth.transcriber.segmentation import find_landmarks
from laughsynth.transcriber.transcribe import transcribe_detailed

TOLERANCE_S = 0.05
BASELINE_PROMINENCE_DB = 3.0
BASELINE_LOOKBACK_S = 0.15


def frame_classes(transcript, n: int) -> np.ndarray:
    """Class name of every frame k at k * STEP_S."""
    times = np.arange(n) * STEP_S
    index = np.minimum(np.searchsorted(transcript.ends, times, side="right"), len(transcript) - 1)
    return np.array(transcript.phonemes)[index]


def baseline(samples16) -> tuple[list[float], np.ndarray]:
    """(burst onsets in s, frame classes) of the plain energy-peak method."""
    frames = analyze_frames(samples16)
    marks = find_landmarks(frames.envelope_db, prominence_db=BASELINE_PROMINENCE_DB)
    env = frames.envelope_db
    classes = np.full(frames.n_frames, "sil", dtype=object)
    onsets = []
    lookback = int(round(BASELINE_LOOKBACK_S / STEP_S))
    peaks = list(marks.peaks)
    for i, peak in enumerate(peaks):
        low = max(peak - lookback, peaks[i - 1] + 1 if i else 0)
        onset = low + int(np.argmin(env[low: peak + 1]))
        end = peaks[i + 1] if i + 1 < len(peaks) else min(peak + lookback, env.size - 1)
        valley = peak + int(np.argmin(env[peak: end + 1]))
        classes[onset: valley + 1] = "a"
        onsets.append(onset * STEP_S)
    classes[~marks.sound] = "sil"
    return onsets, classes


def matches(found, truth, tolerance=TOLERANCE_S) -> int:
    """One-to-one matches of two sorted onset lists within the tolerance (greedy in time)."""
    i = j = hits = 0
    while i < len(found) and j < len(truth):
        if abs(found[i] - truth[j]) <= tolerance:
            hits, i, j = hits + 1, i + 1, j + 1
        elif found[i] < truth[j]:
            i += 1
        else:
            j += 1
    return hits


class Score:
    def __init__(self):
        self.count_errors, self.hits, self.found, self.true = [], 0, 0, 0
        self.correct = self.frames = 0
        self.confusion = np.zeros((len(PHONEMES), len(PHONEMES)), dtype=int)

    def add(self, found_onsets, true_onsets, found_classes, true_classes):
        self.count_errors.append(len(found_onsets) - len(true_onsets))
        self.hits += matches(found_onsets, true_onsets)
        self.found += len(found_onsets)
        self.true += len(true_onsets)
        n = min(len(found_classes), len(true_classes))
        self.correct += int(np.sum(found_classes[:n] == true_classes[:n]))
        self.frames += n
        index = {p: k for k, p in enumerate(PHONEMES)}
        for t, f in zip(true_classes[:n], found_classes[:n]):
            self.confusion[index[t], index[f]] += 1

    def line(self, name: str) -> str:
        errors = np.array(self.count_errors)
        precision = self.hits / max(self.found, 1)
        recall = self.hits / max(self.true, 1)
        f1 = 2 * precision * recall / max(precision + recall, 1e-12)
        return (f"{name:<24} count error {errors.mean():+5.2f} (|.| {np.abs(errors).mean():4.2f})"
                f"   onset P {precision:.3f} R {recall:.3f} F1 {f1:.3f}"
                f"   frame accuracy {self.correct / max(self.frames, 1):.3f}")


def confusion_text(confusion: np.ndarray) -> str:
    used = [k for k in range(len(PHONEMES)) if confusion[k].sum() or confusion[:, k].sum()]
    names = [PHONEMES[k][:6] for k in used]
    rows = ["true \\ found " + " ".join(f"{n:>6}" for n in names) + "   recall"]
    for k in used:
        total = confusion[k].sum()
        cells = " ".join(f"{confusion[k, j]:6d}" for j in used)
        rows.append(f"{PHONEMES[k][:12]:<12} {cells}   "
                    + (f"{confusion[k, k] / total:.3f}" if total else "  -  "))
    return "\n".join(rows)


def with_noise(samples, snr_db: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    active = samples[np.abs(samples) > 1e-4]
    power = float(np.mean(active**2)) if active.size else 1e-8
    noisy = samples + rng.normal(0.0, np.sqrt(power / 10 ** (snr_db / 10)), samples.size)
    return np.clip(noisy, -1.0, 1.0)


def score_condition(laughs, model, noise_db, seed):
    ours, plain = Score(), Score()
    for k, (samples, rate, truth) in enumerate(laughs):
        audio = samples if noise_db is None else with_noise(samples, noise_db, seed + k)
        result = transcribe_detailed((audio, rate), model=model)
        n = result.frames.n_frames
        true_onsets = [b.start_s for b in find_bursts(truth)]
        ours.add([b.start_s for b in find_bursts(result.transcript)], true_onsets,
                 frame_classes(result.transcript, n), frame_classes(truth, n))
        base_onsets, base_classes = baseline(audio)
        plain.add(base_onsets, true_onsets, base_classes, frame_classes(truth, n))
    return ours, plain


def timing(laughs, model, repeats: int) -> tuple[float, float, float]:
    """(seconds of audio, best transcription seconds, best prosody seconds) over the laughs."""
    from laughsynth.prosody import extract_prosody

    audio_s = sum(s.size / r for s, r, _ in laughs)
    best_t = best_p = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for samples, rate, _ in laughs:
            transcribe_detailed((samples, rate), model=model)
        best_t = min(best_t, time.perf_counter() - start)
        start = time.perf_counter()
        for samples, rate, _ in laughs:
            extract_prosody(samples, rate, fps=25.0)
        best_p = min(best_p, time.perf_counter() - start)
    return audio_s, best_t, best_p


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", type=Path, default=None,
                        help="transcriber model directory (default: the shipped one)")
    parser.add_argument("--snr-db", type=float, default=20.0, help="noisy condition's SNR, dB")
    parser.add_argument("--repeats", type=int, default=3, help="timing repeats (best taken)")
    args = parser.parse_args(argv)
    model_dir = args.model or default_transcriber_path()
    model = load_transcriber(model_dir)
    manifest = json.loads((Path(model_dir) / "manifest.json").read_text("utf-8"))
    held_out = manifest["provenance"]["held_out"]
    with tempfile.TemporaryDirectory() as tmp:
        corpus = Path(tmp) / "bootstrap"
        make_bootstrap_corpus(corpus, seed=0, n=48)
        laughs = []
        for name in held_out:
            samples, rate = load_audio(corpus / f"{name}.wav")
            laughs.append((samples, rate, read_transcript(corpus / f"{name}.TextGrid")))
    total_s = sum(s.size / r for s, r, _ in laughs)
    print(f"held-out laughs: {len(laughs)} ({total_s:.1f} s of audio, SYNTHETIC bootstrap "
          f"corpus seed 0), model {model_dir}")
    ours, plain = score_condition(laughs, model, None, 0)
    print(ours.line("transcriber"))
    print(plain.line("energy-peak baseline"))
    noisy_ours, noisy_plain = score_condition(laughs, model, args.snr_db, 1000)
    print(noisy_ours.line(f"transcriber, {args.snr_db:g} dB SNR"))
    print(noisy_plain.line(f"baseline, {args.snr_db:g} dB SNR"))
    print("\nconfusion matrix of the transcriber (10 ms frames, clean held-out laughs):")
    print(confusion_text(ours.confusion))
    audio_s, transcribe_s, prosody_s = timing(laughs, model, args.repeats)
    print(f"\nspeed: transcription {audio_s / transcribe_s:.0f}x real time "
          f"({transcribe_s * 1000 / audio_s:.1f} ms per s of audio); the render's prosody "
          f"(Parselmouth) {audio_s / prosody_s:.0f}x real time; best of {args.repeats}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
