"""What the shortlist size K (``max_candidates``) of unit selection buys: joins, variety, motion.

    python scripts/sweep_candidates.py [--ks 25,32,50,64,100,200] [--seeds 3] [--out DIR]

Unit selection keeps, per target phoneme, the K segments closest in duration (ties in a seeded
random order) and runs its exact dynamic programme over those lists, which costs O(T K^2). This
script renders SYNTHETIC laughs of different character (``scripts/measure_body.py``'s soft
giggle, loud guffaw, fast cackle, one with pauses and two typical ones, plus the example laugh
tiled to 62.5 s) with the shipped model at each K, for ``--seeds`` seeds, and prints the means:

* ``dur``: the chosen segments' duration mismatch, seconds per phoneme;
* ``join``: the scaled continuity cost of a join (the quantity the search minimises, with the
  duration term);
* ``distinct``: distinct segments among the choices, percent; ``reuse``: the share of the
  phonemes that the most-used segment fills, percent (a segment replayed often makes the head
  and brows repeat themselves);
* ``head d2`` and ``upper d2``: the 99th percentile of the frame-to-frame second difference of
  the rendered head (FAPs 48-50, 1e-5 rad) and of the brows, eyelids and cheeks (FAPU), after
  the joins' smoothing: what of the joins' cost is left in the motion;
* ``select ms``: the fastest of 7 unit selections on the 62.5 s laugh (525 phonemes), in a
  fresh database (a process's first search: it computes its joins) and in the shipped one
  once a search has kept its join table (a process that renders many laughs).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_render import make_input  # noqa: E402
from measure_body import make_laughs  # noqa: E402

from laughsynth import render  # noqa: E402
from laughsynth.bundle import load_model  # noqa: E402
from laughsynth.face.segments import class_indices  # noqa: E402
from laughsynth.face.selection import select_units  # noqa: E402
from laughsynth.io.transcripts import read_transcript  # noqa: E402

HEAD_FAPS = (48, 49, 50)
#: brows 31-38, eyelids 19-22, cheeks 39-42
UPPER_FAPS = tuple(range(31, 39)) + (19, 20, 21, 22, 39, 40, 41, 42)


def _columns(ids, faps, wanted):
    ids = list(ids)
    return faps[:, [ids.index(i) for i in wanted if i in ids]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ks", default="25,32,50,64,100,200", help="comma-separated K values")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--out", type=Path, default=None, help="keep the laughs here")
    args = parser.parse_args(argv)
    ks = [int(k) for k in args.ks.split(",") if k]
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory(prefix="sweep-candidates-") as tmp:
        out = args.out or Path(tmp)
        files = make_laughs(out, 0)
        wav, lab, _ = make_input(out, "tiled_62s", tiles=15)
        files["62.5 s"] = (wav, lab)
        base = load_model(None)
        database = base.upper_face
        long_transcript = read_transcript(lab)
        long_classes = class_indices(long_transcript.phonemes)
        long_durations = np.array([s.duration for s in long_transcript.segments])
        # the long laugh's search keeps the table of every segment's joins in the shipped
        # database's cache: the "warm" timings below gather from it
        select_units(database, long_classes, long_durations, seed=0)
        print(f"{len(files)} laughs x {args.seeds} seeds, shipped model "
              f"({database.n_segments} segments)")
        print("    K |  dur (s) |  join | distinct % | reuse % | head d2 | upper d2 | "
              "select ms: fresh, warm")
        for k in ks:
            options = dataclasses.replace(base.unit_selection, max_candidates=k)
            bundle = dataclasses.replace(base, unit_selection=options)
            rows = []
            for audio, transcript_path in files.values():
                transcript = read_transcript(transcript_path)
                classes = class_indices(transcript.phonemes)
                durations = np.array([s.duration for s in transcript.segments])
                for seed in range(args.seeds):
                    chosen = select_units(database, classes, durations, method=options.method,
                                          duration_weight=options.duration_weight,
                                          continuity_weight=options.continuity_weight,
                                          max_candidates=k, seed=seed)
                    mismatch = float(np.mean(np.abs(database.durations_s[chosen] - durations)))
                    # the scaled distance across each join (selection_cost's continuity term)
                    join = float(np.mean(np.linalg.norm(
                        database.end_frames[chosen[:-1]] - database.start_frames[chosen[1:]],
                        axis=1)))
                    _, counts = np.unique(chosen, return_counts=True)
                    animation = render(audio, transcript_path, model=bundle, seed=seed)
                    ids, faps = animation.parameters("fap")
                    head = _columns(ids, faps, HEAD_FAPS)
                    upper = _columns(ids, faps, UPPER_FAPS)
                    rows.append((mismatch, join, 100 * counts.size / chosen.size,
                                 100 * counts.max() / chosen.size,
                                 np.percentile(np.abs(np.diff(head, 2, axis=0)), 99),
                                 np.percentile(np.abs(np.diff(upper, 2, axis=0)), 99)))
            fastest = {"fresh": float("inf"), "warm": float("inf")}
            for _ in range(7):
                # fresh: a copy of the database with an empty cache (a process's first search);
                # warm: the shipped database, whose cache holds the join table by now
                for name, db in (("fresh", dataclasses.replace(database)), ("warm", database)):
                    start = time.perf_counter()
                    select_units(db, long_classes, long_durations, max_candidates=k, seed=0)
                    fastest[name] = min(fastest[name], time.perf_counter() - start)
            means = np.mean(rows, axis=0)
            print(f"{k:5d} | {means[0]:8.4f} | {means[1]:5.3f} | {means[2]:10.1f} | "
                  f"{means[3]:7.1f} | {means[4]:7.0f} | {means[5]:8.1f} | "
                  f"{fastest['fresh'] * 1e3:5.1f} {fastest['warm'] * 1e3:5.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
