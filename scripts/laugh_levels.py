"""What a laugh on demand changes with its intensity: pulses, loudness, face and body.

    python scripts/laugh_levels.py [--duration 3] [--seeds 0 1 2 3 4] [--levels 0.2 0.9]

Renders ``laughsynth.laugh(intensity, duration_s, seed)`` (a planned laugh, its SYNTHETIC voice,
the default model; what ``laughsynth laugh`` writes) at each level for each seed and prints the
means over the seeds of: the plan's bursts (pulses), bouts and pulses per bout, the audio's level
over the laughter (RMS, dBFS) and the intensity the pipeline re-estimates from it, the jaw
(FAP 3, 95th percentile, MNS), lip corners (FAP 12, mean over the laughter, MNS), cheek raise
(FAP 41, mean, ENS), the shoulder (BAP 24, 1e-5 rad, 5th-95th percentile range), the trunk
(BAP 89 vt6 tilt and 122 vl5 tilt: 95th percentile of |value|) and the head pitch range (FAP 48),
then the ratio of the last level to the first. Then the same levels live
(``LiveLaugh(seed).start(intensity, 0.5)``, frames 25-150 at 25 fps): the jaw's 5th-95th
percentiles and the lip corners' mean, per seed.
"""

from __future__ import annotations

import argparse

import numpy as np

from laughsynth import LiveLaugh, laugh
from laughsynth.ondemand import SAMPLE_RATE, laugh_plan


def measures(intensity: float, duration_s: float, seed: int) -> dict:
    plan, transcript = laugh_plan(intensity, duration_s, seed)
    animation = laugh(intensity, duration_s, seed=seed)
    laughing = [s for s in transcript.segments if s.phoneme != "sil"]
    onsets = [bout[bout < duration_s] for bout in plan.pulse_onsets_s()]
    bursts = sum(bout.size for bout in onsets)
    bouts = sum(1 for bout in onsets if bout.size)
    audio = animation.audio
    inside = np.zeros(audio.size, dtype=bool)
    for seg in laughing:
        inside[int(seg.start * SAMPLE_RATE): int(seg.end * SAMPLE_RATE)] = True
    rms_db = 20 * np.log10(np.sqrt(np.mean(audio[inside] ** 2)) + 1e-12)
    fap_ids, faps = animation.parameters("fap")
    bap_ids, baps = animation.parameters("bap")
    fap = {i: faps[:, n] for n, i in enumerate(fap_ids)}
    bap = {i: baps[:, n] for n, i in enumerate(bap_ids)}
    frames = np.arange(faps.shape[0]) / animation.fps
    active = np.zeros(frames.size, dtype=bool)
    for seg in laughing:
        active |= (frames >= seg.start) & (frames < seg.end)
    return {
        "bursts": bursts, "bouts": bouts, "pulses per bout": bursts / max(bouts, 1),
        "RMS dBFS": rms_db, "INT re-estimated": animation.meta.intensity_estimated,
        "jaw p95": np.percentile(fap[3], 95), "corners": fap[12][active].mean(),
        "cheeks": fap[41][active].mean() if 41 in fap else 0.0,
        "shoulder range": np.subtract(*np.percentile(bap[24], [95, 5])),
        "trunk p95": max(np.percentile(np.abs(bap.get(i, np.zeros(1))), 95) for i in (89, 122)),
        "head pitch range": np.ptp(fap[48]) if 48 in fap else 0.0,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--levels", type=float, nargs="+", default=[0.2, 0.9])
    args = parser.parse_args()
    table = {level: [measures(level, args.duration, seed) for seed in args.seeds]
             for level in args.levels}
    names = list(next(iter(table.values()))[0])
    print(f"laughsynth.laugh(intensity, {args.duration:g} s), default model, "
          f"means over seeds {args.seeds}")
    print(f"{'':>18}" + "".join(f"{'INT ' + format(level, 'g'):>12}" for level in args.levels)
          + f"{'ratio':>9}")
    for name in names:
        means = [np.mean([row[name] for row in table[level]]) for level in args.levels]
        ratio = (f"{means[-1] - means[0]:+8.1f} dB" if name == "RMS dBFS" else
                 f"{means[-1] / means[0]:8.2f}x" if means[0] else "")
        print(f"{name:>18}" + "".join(f"{m:12.2f}" for m in means) + f"  {ratio}")
    print("live (LiveLaugh.start, frames 25-150): jaw p5-p95 (MNS), corners mean (MNS)")
    for seed in args.seeds:
        cells = []
        for level in args.levels:
            live = LiveLaugh(seed=seed)
            live.start(level, 0.5)
            frames = [live.next_frame() for _ in range(150)][25:]
            jaw = np.percentile([f.fap[3] for f in frames], [5, 95])
            corners = np.mean([f.fap[12] for f in frames])
            cells.append(f"INT {level:g}: jaw {jaw[0]:.0f}-{jaw[1]:.0f}, corners {corners:.0f}")
        print(f"  seed {seed}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
