"""Throughput of ``laughsynth render-batch`` against the worker count (a local Dask cluster).

    python scripts/bench_batch.py [--laughs 40] [--workers 1,2] [--repeat 1]

A folder of ``--laughs`` copies of the example laugh (``corpora/example``) is rendered into a
fresh output folder by one ``laughsynth render-batch`` process per worker count (the cluster's
start and stop included, as a user pays them), fastest of ``--repeat``. It prints the wall
time, laughs per second and the speed-up over one worker, and checks every run's outputs are
byte-identical.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[1] / "corpora" / "example"


def _digest(folder: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(folder.iterdir()):
        if path.suffix in (".fap", ".bap", ".wav"):
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laughs", type=int, default=40)
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)
    counts = [int(w) for w in args.workers.split(",") if w]
    import laughsynth

    print(f"laughsynth from {Path(laughsynth.__file__).parent}")
    with tempfile.TemporaryDirectory(prefix="bench-batch-") as tmp:
        tmp = Path(tmp)
        inputs = tmp / "in"
        inputs.mkdir()
        for k in range(args.laughs):
            shutil.copy(EXAMPLE / "laugh.wav", inputs / f"laugh{k:04d}.wav")
            shutil.copy(EXAMPLE / "laugh.lab", inputs / f"laugh{k:04d}.lab")
        rows, digests = [], set()
        for workers in counts:
            best = float("inf")
            for _ in range(args.repeat):
                out = tmp / f"out{workers}"
                shutil.rmtree(out, ignore_errors=True)
                start = time.perf_counter()
                subprocess.run([sys.executable, "-m", "laughsynth.cli", "render-batch",
                                str(inputs), "-o", str(out), "--workers", str(workers),
                                "--quiet"], check=True)
                best = min(best, time.perf_counter() - start)
            digests.add(_digest(out))
            rows.append((workers, best))
        first_workers, first_seconds = rows[0]
        for workers, seconds in rows:
            print(f"{args.laughs} laughs ({args.laughs * 4.169:.0f} s of audio), {workers} "
                  f"worker(s): {seconds:6.1f} s, {args.laughs / seconds:5.1f} laughs/s, "
                  f"{first_seconds / seconds:.2f}x the speed of {first_workers} worker(s)",
                  flush=True)
        print(f"outputs {'identical' if len(digests) == 1 else 'DIFFER'} across worker counts")
    return 0


if __name__ == "__main__":
    sys.exit(main())
