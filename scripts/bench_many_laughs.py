"""Render cost against its floor on an input of many separate laughs (issue 12).

    python scripts/bench_many_laughs.py [--laughs 100] [--repeat 3]

The input is ``--laughs`` copies of the example laugh, each followed by 1.2 s of silence (so each
is its own laughter episode), made by ``bench_render.make_input``. The **floor** is the same as in
``bench_render.py``: read, resample to 16 kHz, Praat pitch and intensity at 16 kHz. Floor and
render are timed interleaved in one run and the fastest of ``--repeat`` runs of each is kept
(slower runs measure other load on the machine). Prints both times and ``render / floor``.
To time another checkout, run it from outside the worktree with ``PYTHONPATH`` set to that
checkout (the line ``laughsynth from`` says which one was timed).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_render  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laughs", type=int, default=100, help="number of separate laughs")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the fastest counts")
    args = parser.parse_args(argv)

    import laughsynth

    namespace: dict = {}
    exec(bench_render._FLOOR, namespace)  # the floor bench_render.py times
    floor = namespace["floor"]
    with tempfile.TemporaryDirectory() as tmp:
        audio, transcript, duration = bench_render.make_input(
            Path(tmp), f"m{args.laughs}", args.laughs, gap_s=1.2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            laughsynth.render(audio, transcript)  # warm lazy imports and the model cache
            best = bench_render.interleaved(
                {"floor": lambda: floor(str(audio)),
                 "render": lambda: laughsynth.render(audio, transcript)}, args.repeat)
    print(f"laughsynth from {Path(laughsynth.__file__).parent}")
    print(f"{args.laughs} laughs, {duration:.1f} s of audio, best of {args.repeat}")
    print(f"floor   {best['floor']:.3f} s")
    print(f"render  {best['render']:.3f} s")
    print(f"render / floor  {best['render'] / best['floor']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
