"""Training time on bootstrap corpora of 48, 200 and 1,000 laughs, by worker count and cache.

    python scripts/bench_train.py [--sizes 48,200,1000] [--workers 1,2] [--corpora DIR]
                                  [--repeat 1]

For each size the SYNTHETIC bootstrap corpus (``make_bootstrap_corpus``, seed 0) is made once
into ``--corpora`` (kept there: making 1,000 laughs takes minutes) and trained, each run a fresh
``laughsynth train`` process (its wall time includes the interpreter start and the pool's),
fastest of ``--repeat``:

* ``--no-cache`` with each worker count of ``--workers`` (the cost of a first training);
* with a warm prosody cache (a retraining on the same audio: Praat skipped), the largest
  worker count.

It prints the seconds and laughs per second of each, and checks that every bundle of a size is
byte-identical (whatever the worker count or cache).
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


def _digest(folder: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        if path.is_file():
            digest.update(path.relative_to(folder).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def _corpus(root: Path, n: int) -> Path:
    folder = root / f"bootstrap{n}"
    if not (folder / "laughs.tsv").is_file():
        from laughsynth.synthetic.corpus import make_bootstrap_corpus

        start = time.perf_counter()
        make_bootstrap_corpus(folder, seed=0, n=n)
        print(f"made {n} laughs in {folder} ({time.perf_counter() - start:.0f} s)", flush=True)
    return folder


def _train(corpus: Path, out: Path, extra: list[str], repeat: int) -> float:
    command = [sys.executable, "-m", "laughsynth.cli", "train", str(corpus), "-o", str(out),
               "--no-progress", *extra]
    best = float("inf")
    for _ in range(repeat):
        shutil.rmtree(out, ignore_errors=True)
        start = time.perf_counter()
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - start)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="48,200,1000")
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--corpora", type=Path, default=Path(tempfile.gettempdir()) /
                        "laughsynth-bench-train", help="where the corpora are made and kept")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",") if s]
    counts = [int(w) for w in args.workers.split(",") if w]
    import laughsynth

    print(f"laughsynth from {Path(laughsynth.__file__).parent}")
    with tempfile.TemporaryDirectory(prefix="bench-train-") as tmp:
        tmp = Path(tmp)
        for n in sizes:
            corpus = _corpus(args.corpora, n)
            runs, digests = [], set()
            for workers in counts:
                out = tmp / f"m{n}_{workers}"
                seconds = _train(corpus, out, ["--workers", str(workers), "--no-cache"],
                                 args.repeat)
                runs.append((f"{workers} worker(s), no cache", seconds))
                digests.add(_digest(out))
            cache = tmp / f"cache{n}"
            warm = ["--workers", str(max(counts)), "--cache", str(cache)]
            _train(corpus, tmp / "fill", warm, 1)  # fills the cache
            seconds = _train(corpus, tmp / f"m{n}_warm", warm, args.repeat)
            runs.append((f"{max(counts)} worker(s), warm cache", seconds))
            digests.add(_digest(tmp / f"m{n}_warm"))
            for what, seconds in runs:
                print(f"{n:5d} laughs, {what:26s}: {seconds:6.1f} s ({n / seconds:5.1f} "
                      "laughs/s)", flush=True)
            print(f"{n:5d} laughs: bundles {'identical' if len(digests) == 1 else 'DIFFER'} "
                  f"({', '.join(sorted(digests))})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
