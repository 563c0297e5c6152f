"""Frame cost of a live laugh over a long session with control changes.

    python scripts/bench_live.py [--minutes 60] [--change-every 1.0] [--fps 25] [--no-face]

Plays one open-ended ``LiveLaugh`` (face and body, as an agent that laughs on and on; the pulse
faces are rendered before the clock starts) for ``--minutes`` minutes of frames, changing its
controls every ``--change-every`` seconds (INT, VEL and the phase distance C drawn at random,
seeded), and prints the median and 99th-percentile time of
``next_frame()`` over the first and the last ten minutes (or the first and last sixth of a
shorter run), and their ratio, both in wall-clock time (``time.perf_counter``: what a player
waits for, but it counts the time other processes hold the CPU) and in this thread's CPU time
(``time.thread_time``: the frame's own cost, steady on a busy machine). The frames are computed
as fast as possible (no real-time pacing).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from laughsynth import LiveLaugh


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=60.0)
    parser.add_argument("--change-every", type=float, default=1.0, help="seconds")
    parser.add_argument("--fps", type=float, default=25.0)
    parser.add_argument("--no-face", action="store_true", help="the body alone")
    args = parser.parse_args(argv)
    live = LiveLaugh(fps=args.fps, seed=0, face=not args.no_face)
    live.start(intensity=0.6, velocity=0.5)
    rng = np.random.default_rng(0)
    n = int(round(args.minutes * 60 * args.fps))
    every = max(1, int(round(args.change_every * args.fps)))
    costs = np.empty(n)
    cpu_costs = np.empty(n)
    changes = 0
    for k in range(n):
        if k and k % every == 0:
            live.set_controls(intensity=float(rng.uniform(0.2, 1.0)),
                              velocity=float(rng.uniform(0.0, 1.0)),
                              phase_distance=float(rng.uniform(0.0, np.pi)))
            changes += 1
        begin, cpu_begin = time.perf_counter(), time.thread_time()
        live.next_frame()
        cpu_costs[k] = time.thread_time() - cpu_begin
        costs[k] = time.perf_counter() - begin
    window = min(n // 6, int(10 * 60 * args.fps))
    print(f"{n} frames ({args.minutes:g} min at {args.fps:g} fps, "
          f"{'body only' if args.no_face else 'face and body'}), {changes} control changes, "
          f"windows of {window} frames")
    for clock, series in (("wall", costs), ("CPU", cpu_costs)):
        first, last = series[:window] * 1e3, series[-window:] * 1e3
        for name, part in (("first", first), ("last", last)):
            print(f"  {clock:>4} {name:>5}: p50 {np.median(part):.3f} ms   "
                  f"p99 {np.percentile(part, 99):.3f} ms")
        print(f"  {clock:>4} last / first: p50 {np.median(last) / np.median(first):.2f}   "
              f"p99 {np.percentile(last, 99) / np.percentile(first, 99):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
