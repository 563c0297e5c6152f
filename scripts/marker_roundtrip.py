"""Facial capture round trip: FAPs -> SYNTHETIC markers -> retargeted FAPs, and training on both.

    python scripts/marker_roundtrip.py [--n 48] [--seed 0] [--fmt c3d] [--noise-mm 0.3]
                                       [--skip-train] [--out DIR]

1. Round trip: the face motion of the bootstrap corpus' laughs (``laughsynth.synthetic.face``)
   is captured as markers on the documented neutral face (``laughsynth.synthetic.face_markers``:
   100 Hz, head turned by FAPs 48-50 and swaying, noise, short gaps and one long gap per laugh),
   written as C3D/TRC/CSV, read back and retargeted (``laughsynth.capture``). The error against
   the FAPs played is printed per FAP group in FAPU and for the head in degrees, beside one
   marker's noise in FAPU, for three captures: without noise or gaps, with them, and with them
   low-passed at 12 Hz.
2. Training: the same laughs as a corpus of captures and as a corpus of .fap files
   (``make_marker_corpus``), each trained with ``laughsynth.training.train``; the held-out reports
   side by side.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from laughsynth.capture import retarget_file
from laughsynth.io.markers import write_markers
from laughsynth.synthetic.corpus import SAMPLE_RATE, laugh_specs
from laughsynth.synthetic.face import FACE_FAPS, face_motion
from laughsynth.synthetic.face_markers import (
    FACE_DISTANCES_M,
    MOVES,
    face_marker_trajectories,
    make_marker_corpus,
)
from laughsynth.synthetic.plan import lab_text, plan_laugh
from laughsynth.synthetic.voice import synthesize
from laughsynth.training import LIP_GROUPS, UPPER_GROUPS

SUFFIX = {"c3d": ".c3d", "trc": ".trc", "csv": ".markers.csv"}
FACE_GROUPS = {**LIP_GROUPS, **{g: ids for g, ids in UPPER_GROUPS.items() if 48 not in ids}}


def _laugh(spec):
    kinds = [spec.first_bout_kind] + [None] * (spec.n_bouts - 1)
    plan = plan_laugh(np.random.default_rng(spec.seed(1)), spec.voice, n_bouts=spec.n_bouts,
                      intensity=spec.intensity, bout_kinds=kinds,
                      final_inhalation=spec.final_inhalation)
    samples = synthesize(plan, spec.voice, sample_rate=SAMPLE_RATE, seed=spec.seed(2))
    ids, values = face_motion(plan, samples, SAMPLE_RATE, spec.voice, seed=spec.seed(3))
    return plan, np.rint(values)  # the integers a .fap holds


#: The captures compared: (name, capture options, retargeting options).
CONDITIONS = (
    ("A", "no noise or gaps, the neutral frame given (frame 0, where every FAP is 0)",
     dict(noise_m=0.0, short_gap_rate_hz=0.0), dict(neutral_frame=0)),
    ("B", "no noise or gaps, the neutral frames found (the transcript's leading silence)",
     dict(noise_m=0.0, short_gap_rate_hz=0.0), {}),
    ("C", "NOISE mm noise, 1 short gap/s, 1 long gap per laugh, neutral found",
     dict(n_long_gaps=1), {}),
    ("D", "as C, low-passed at 12 Hz", dict(n_long_gaps=1), dict(lowpass_hz=12.0)),
)


def round_trip(specs, fmt: str, noise_m: float, folder: Path) -> dict:
    """Per condition: group -> errors (FAPU; head in degrees), and the gap counts."""
    out = {name: {"errors": {}, "left_out": 0, "faps": 0, "filled": 0}
           for name, *_ in CONDITIONS}
    groups = {**FACE_GROUPS, "head (deg)": (48, 49, 50)}
    for k, spec in enumerate(specs):
        plan, values = _laugh(spec)
        lab = folder / f"{spec.name}.lab"
        lab.write_text(lab_text(plan))
        for name, _, capture_options, options in CONDITIONS:
            capture = face_marker_trajectories(
                FACE_FAPS, values, 25.0, capture_fps=100.0,
                seed=np.random.SeedSequence([spec.entropy[0], k, 5]),
                **{"noise_m": noise_m, **capture_options})
            path = write_markers(folder / f"{spec.name}{SUFFIX[fmt]}", capture.markers)
            result = retarget_file(path, transcript=lab, **options)
            record = out[name]
            record["left_out"] += len(result.left_out)
            record["faps"] += len(FACE_FAPS)
            record["filled"] += result.n_gaps_filled
            for fap in result.ids:
                error = result.column(fap) - capture.values[:, FACE_FAPS.index(fap)]
                if fap in (48, 49, 50):
                    error = np.degrees(error * 1e-5)
                group = next(g for g, ids in groups.items() if fap in ids)
                record["errors"].setdefault(group, []).append(error)
    return out


def print_round_trip(out, noise_m: float) -> None:
    floor = {g: max(noise_m / (FACE_DISTANCES_M[MOVES[f][2]] / 1024) for f in ids)
             for g, ids in FACE_GROUPS.items()}
    print("round trip: retargeted minus played FAPs, RMS (95th percentile of |error|); FAPU, "
          "head in degrees")
    for name, text, *_ in CONDITIONS:
        print(f"  {name}: {text.replace('NOISE', f'{noise_m * 1000:g}')}")
    print(f"  {'group':<24}" + "".join(f"{name:>17}" for name, *_ in CONDITIONS)
          + f"{'1 marker noise':>16}")
    for group in [*FACE_GROUPS, "head (deg)"]:
        cells = []
        for name, *_ in CONDITIONS:
            errors = np.concatenate(out[name]["errors"].get(group, [np.zeros(0)]))
            rms, p95 = np.sqrt(np.mean(errors**2)), np.percentile(np.abs(errors), 95)
            cells.append(f"{rms:.2f} ({p95:.2f})")
        noise = f"{floor[group]:16.1f}" if group in floor else ""
        print(f"  {group:<24}" + "".join(f"{c:>17}" for c in cells) + noise)
    for name, *_ in CONDITIONS:
        r = out[name]
        print(f"  {name}: {r['filled']} short gaps filled; {r['left_out']} of {r['faps']} FAPs "
              "left out (long gaps)")


def print_side_by_side(reports: dict) -> None:
    """The held-out reports of ``reports`` (column title -> TrainReport) side by side."""
    titles, values = list(reports), list(reports.values())
    first = values[0]
    print("held-out reports side by side: " + " | ".join(
        f"({chr(ord('a') + k)}) {title}" for k, title in enumerate(titles)))
    same = all(r.held_out == first.held_out for r in values)
    print(f"  held out ({'the same' if same else 'NOT the same'} laughs): "
          f"{', '.join(first.held_out)}")
    print(f"  coverage: {'; '.join(str(r.coverage) for r in values)}")

    def table(label, left, right, rows):
        head = "".join(f"   |{left:>9}{right:>9}" for _ in values)
        print(f"  {label:<28}{head}")
        for group in rows(first):
            cells = "".join(f"   |{a:9.1f}{b:9.1f}" for a, b in (rows(r)[group] for r in values))
            print(f"  {group:<28}{cells}")

    table("lips/jaw RMSE (FAPU)", "CGM", "mean", lambda r: r.lips_rmse)
    table("upper face RMSE", "unit sel.", "random", lambda r: r.upper_rmse)
    cells = "".join(f"   |{r.continuity[0]:9.2f}{r.continuity[1]:9.2f}" for r in values)
    print(f"  {'continuity cost per join':<28}{cells}")


def _write_markerset(folder: Path, fmt: str, **options) -> None:
    """``folder/markerset.json``: the captures' own names (FP*, HEAD*) and ``options``."""
    import json

    from laughsynth.io.markers import read_markers

    names = read_markers(next(folder.glob(f"*{SUFFIX[fmt]}"))).names
    markerset = {"head": [n for n in names if n.startswith("HEAD")],
                 "points": {n: n[2:] for n in names if n.startswith("FP")}, **options}
    (folder / "markerset.json").write_text(json.dumps(markerset, indent=1))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=48, help="laughs")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fmt", choices=tuple(SUFFIX), default="c3d")
    parser.add_argument("--noise-mm", type=float, default=0.3)
    parser.add_argument("--skip-train", action="store_true")
    parser.add_argument("--out", type=Path, default=None, help="keep the corpora here")
    args = parser.parse_args(argv)
    from laughsynth.training import train

    specs = laugh_specs(args.n, args.seed)
    noise_m = args.noise_mm / 1000
    with tempfile.TemporaryDirectory() as scratch:
        start = time.perf_counter()
        out = round_trip(specs, args.fmt, noise_m, Path(scratch))
        print_round_trip(out, noise_m)
        print(f"  ({time.perf_counter() - start:.1f} s)")
        if args.skip_train:
            return 0
        root = args.out or Path(scratch) / "corpora"
        start = time.perf_counter()
        make_marker_corpus(root / "markers", n=args.n, seed=args.seed, fmt=args.fmt,
                           fap_dir=root / "fap", noise_m=noise_m)
        made = time.perf_counter() - start
        times = {}
        reports = {}
        for title, corpus in ((".fap files", "fap"), (f"{args.fmt.upper()} captures", "markers"),
                              (f"{args.fmt.upper()} captures, 12 Hz low-pass", "markers")):
            if "low-pass" in title:
                _write_markerset(root / "markers", args.fmt, lowpass_hz=12.0)
            start = time.perf_counter()
            reports[title] = train(root / corpus, root / f"model_{len(reports)}", seed=args.seed,
                                   progress=False)
            times[title] = time.perf_counter() - start
        print()
        print_side_by_side(reports)
        print(f"  (corpora made in {made:.1f} s; trained in "
              + ", ".join(f"{t:.1f} s on {title}" for title, t in times.items())
              + ", retargeting included)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
