"""Print the measured figures quoted in docs/face.md and the issue notes, on the example laugh.

    python scripts/face_figures.py

* unit selection: total cost of the DP and the greedy search with 50, 100 and all candidates;
* on the rendered example: correlation of the jaw (FAP 3) with the audio's energy envelope, lip
  corners (FAP 12) in the loudest and quietest quarter of the frames, the lag of the torso's
  pitch behind the head's (frames), and the PD controllers' lag on a head movement at 25/30/60 fps.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import soundfile

import laughsynth
from laughsynth.body.pd import torso_from_head
from laughsynth.bundle import load_model
from laughsynth.face.selection import select_units, selection_cost
from laughsynth.io.transcripts import read_transcript

EXAMPLE = Path(__file__).resolve().parents[1] / "corpora" / "example"


def energy_envelope_db(path: Path, fps: float, n_frames: int) -> np.ndarray:
    """RMS in dB over 40 ms windows centred on each frame (the audio alone)."""
    samples, rate = soundfile.read(str(path))
    half = int(0.02 * rate)
    centres = (np.arange(n_frames) / fps * rate).round().astype(int)
    return np.array([10 * np.log10(np.mean(samples[max(0, c - half): c + half] ** 2) + 1e-12)
                     for c in centres])


def best_lag(leader: np.ndarray, follower: np.ndarray, max_lag: int = 25) -> int:
    leader, follower = leader - leader.mean(), follower - follower.mean()
    scores = [np.dot(leader[: len(leader) - lag], follower[lag:]) for lag in range(max_lag)]
    return int(np.argmax(scores))


def main() -> None:
    bundle = load_model(None)  # the shipped default model
    database = bundle.upper_face
    script = read_transcript(EXAMPLE / "laugh.lab")
    classes = list(script.phonemes)
    durations = [s.duration for s in script.segments]
    weight = bundle.unit_selection.duration_weight
    print(f"unit selection on the example ({len(classes)} phonemes, duration weight {weight:g}):")
    for k in (50, 100, None):
        costs = [selection_cost(database, select_units(database, classes, durations,
                                                       method=m, duration_weight=weight,
                                                       max_candidates=k), durations, weight, 1.0)
                 for m in ("dp", "greedy")]
        print(f"  candidates {str(k or 'all'):>4}: dp {costs[0]:7.2f}  greedy {costs[1]:7.2f}")

    anim = laughsynth.render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.TextGrid")
    n = int(soundfile.info(str(EXAMPLE / "laugh.wav")).duration * anim.fps)
    energy = energy_envelope_db(EXAMPLE / "laugh.wav", anim.fps, n)
    jaw = anim.tracks["lips"].column(3)[:n]
    corners = anim.tracks["lips"].column(12)[:n]
    loud, quiet = energy >= np.quantile(energy, 0.75), energy <= np.quantile(energy, 0.25)
    print("rendered example:")
    print(f"  jaw (FAP 3) vs energy envelope: r = {np.corrcoef(jaw, energy)[0, 1]:.2f}")
    print(f"  lip corners (FAP 12): loudest quarter {corners[loud].mean():.0f} FAPU, "
          f"quietest quarter {corners[quiet].mean():.0f} FAPU")
    lag = best_lag(anim.tracks["head"].column(48), anim.tracks["torso"].column(122))
    print(f"  torso pitch (vl5 tilt) lags head pitch (FAP 48) by {lag} frames "
          f"({lag / anim.fps * 1000:.0f} ms)")
    print("PD torso on a smooth random head movement:")
    rng = np.random.default_rng(0)
    for fps in (25, 30, 60):
        t = np.arange(int(10 * fps)) / fps
        head = np.column_stack([np.interp(t, np.arange(0, 11, 0.5), rng.normal(0, 5000, 22))
                                for _ in range(3)])
        torso = torso_from_head(head, fps)
        lag = best_lag(head[:, 0], torso[:, 0], max_lag=int(fps))
        print(f"  {fps} fps: pitch lag {lag} frames ({lag / fps * 1000:.0f} ms)")


if __name__ == "__main__":
    main()
