"""``laughsynth render-batch``: many laughs rendered on Dask distributed (see
:mod:`laughsynth.batch`)."""

from __future__ import annotations

import argparse
import sys

from .cli_args import (
    GRETA_FPS,
    _bounded,
    _fps,
    _Help,
    _path,
    _seed,
    _unit_float,
    add_transcript_options,
)
from .errors import InputError

_BATCH_EXAMPLES = """examples:
  laughsynth render-batch corpus/ -o out/                every audio file of corpus/ with the
                                                          transcript beside it (same name)
  laughsynth render-batch 'takes/**/*.wav' -o out/ --workers 4
  laughsynth render-batch pairs.csv -o out/ --scheduler tcp://10.0.0.5:8786
                                                          on an existing Dask cluster
Rerun the same command to resume: laughs whose outputs exist are skipped. OUTDIR/summary.csv
gives file, status (ok, error, skipped), frames, seconds and error for every laugh. Exit
status: 0 when no laugh failed, 1 when some did, 2 on bad arguments.
"""


def _formats(text: str):
    from . import export

    try:
        return export.parse_formats(text, export.RENDER_FORMATS, "")
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix(": ")) from None


def add_render_batch(sub) -> None:
    batch = sub.add_parser(
        "render-batch", help="render many laughs (a folder, a glob, a CSV) on Dask",
        description="Render every laugh INPUTS names into OUTDIR (OUTDIR/<audio name>.fap, "
        ".bap, .wav: the files 'laughsynth render' writes with the same options), on a local "
        "Dask cluster or on an existing scheduler. A bad file is reported and the batch goes "
        "on.",
        epilog=_BATCH_EXAMPLES, formatter_class=_Help,
    )
    batch.add_argument("inputs", help="a directory (audio files with a transcript of the same "
                       "name beside each), a quoted glob of audio files, or a CSV with columns "
                       "audio,transcript (paths relative to the CSV)")
    batch.add_argument("-o", "--output", type=_path, required=True, metavar="OUTDIR",
                       help="output directory (created)")
    batch.add_argument("--workers", type=_bounded(int, 1, 1024, "a whole number"), default=None,
                       help="local cluster workers (default: the core count); ignored with "
                       "--scheduler")
    batch.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 (its workers "
                       "need laughsynth and the paths)")
    batch.add_argument("--fps", type=_fps, default=GRETA_FPS, help="frames per second")
    batch.add_argument("--seed", type=_seed, default=0, help="seed of every laugh")
    batch.add_argument("--intensity", type=_unit_float, default=None,
                       help="INT in [0, 1] (default: estimated per laugh)")
    batch.add_argument("--velocity", type=_unit_float, default=None,
                       help="VEL in [0, 1] (default: from each laugh's burst rate)")
    batch.add_argument("--body", choices=("bursts", "paper"), default="bursts",
                       help="the body model, as for 'laughsynth render'")
    batch.add_argument("--model", type=_path, default=None,
                       help="model bundle directory (default: the shipped default model)")
    add_transcript_options(batch)
    batch.add_argument("--format", type=_formats, default=None, metavar="LIST",
                       help="files to write per laugh, as for 'laughsynth render' "
                       "(default: fap,bap,wav)")
    batch.add_argument("--quiet", "-q", action="store_true",
                       help="no progress bar and no summary line")
    batch.set_defaults(func=cmd_render_batch)


def cmd_render_batch(args) -> int:
    from .batch import BatchOptions, collect_inputs, require_batch_extra, run_batch, write_summary

    require_batch_extra()
    if args.model is not None and not args.model.is_dir():
        raise InputError("model directory not found", args.model)
    if args.output.exists() and not args.output.is_dir():
        raise InputError("OUTDIR is not a directory", args.output)
    items = collect_inputs(args.inputs, args.output)
    options = BatchOptions(
        seed=args.seed, fps=args.fps, intensity=args.intensity, velocity=args.velocity,
        body=args.body, model=None if args.model is None else str(args.model), tier=args.tier,
        unknown_labels=args.unknown_labels,
        formats=tuple(args.format or ("fap", "bap", "wav")),
    )
    args.output.mkdir(parents=True, exist_ok=True)
    result = run_batch(items, options, workers=args.workers, scheduler=args.scheduler,
                       progress=not args.quiet)
    summary = write_summary(args.output, result.rows)
    failed = result.count("error")
    if not args.quiet:
        print(f"{result.count('ok')} rendered, {result.count('skipped')} skipped (done "
              f"already), {failed} failed: {summary}")
    for row in result.rows:
        if row.status == "error":
            where = "" if row.file in row.error else f"{row.file}: "
            print(f"laughsynth: {where}{row.error}", file=sys.stderr)
    return 1 if failed else 0
