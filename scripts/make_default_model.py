"""Rebuild ``models/default``: regenerate the SYNTHETIC bootstrap corpus, then train on it.

    python scripts/make_default_model.py [--out models/default] [--seed 0] [--n 48]
        [--transcriber-out models/transcriber] [--only-transcriber]

The transcriber model (``models/transcriber``) is trained on the same corpus afterwards, holding
out exactly the laughs the face bundle held out (its manifest lists them), so the transcriber
benchmark (``scripts/bench_transcriber.py``) scores laughs neither model was fitted on.

The corpus goes to a temporary directory named ``bootstrap`` (its name is recorded in the
bundle's provenance), so nothing is left behind
(:func:`laughsynth.default_model.build_default_model`). The same seed and count
reproduce the shipped bundle (``tests/test_default_model.py`` checks it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from laughsynth.default_model import build_default_model
from laughsynth.errors import InputError
from laughsynth.synthetic.corpus import DEFAULT_N

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "models" / "default"
DEFAULT_TRANSCRIBER_OUT = DEFAULT_OUT.parent / "transcriber"
TRANSCRIBER_DESCRIPTION = (
    "laughsynth default transcriber. Trained on the SYNTHETIC bootstrap corpus "
    "(laughsynth.synthetic: source-filter laughter audio with exact transcripts, nothing "
    "recorded from a person), holding out the default face model's held-out laughs."
)


def build_transcriber(out: Path, bundle_dir: Path, seed: int, n: int):
    """Train the transcriber on the bootstrap corpus minus the bundle's held-out laughs."""
    import tempfile

    from laughsynth.bundle import read_bundle
    from laughsynth.synthetic.corpus import make_bootstrap_corpus
    from laughsynth.transcriber import train_transcriber

    held_out = list(read_bundle(bundle_dir).provenance.held_out)
    with tempfile.TemporaryDirectory() as tmp:
        corpus = Path(tmp) / "bootstrap"
        make_bootstrap_corpus(corpus, seed=seed, n=n)
        return train_transcriber(corpus, out, seed=seed, held_out=held_out,
                                 description=f"{TRANSCRIBER_DESCRIPTION} Corpus seed {seed}, "
                                 f"{n} laughs.")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="bundle directory (default models/default)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--n", type=int, default=DEFAULT_N,
                        help=f"number of laughs (default {DEFAULT_N})")
    parser.add_argument("--transcriber-out", type=Path, default=DEFAULT_TRANSCRIBER_OUT,
                        help="transcriber model directory (default models/transcriber)")
    parser.add_argument("--only-transcriber", action="store_true",
                        help="keep the face bundle --out as it is; retrain the transcriber only")
    args = parser.parse_args(argv)
    try:
        if not args.only_transcriber:
            print(build_default_model(args.out, args.seed, args.n, progress=True).text())
        report = build_transcriber(args.transcriber_out, args.out, args.seed, args.n)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(report.text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
