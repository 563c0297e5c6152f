"""``laughsynth transcribe`` and ``laughsynth train-transcriber``: audio to pseudo-phonemes."""

from __future__ import annotations

from pathlib import Path

from .cli_args import _fraction, _Help, _path, _seed, add_transcript_options
from .errors import InputError

#: Transcript files the transcriber writes, by suffix (lower case).
TRANSCRIPT_OUTPUTS = (".textgrid", ".lab", ".json")

_TRANSCRIBE_EXAMPLES = """examples:
  laughsynth transcribe laugh.wav -o laugh.TextGrid    phonemes + airflow tiers, open in Praat
  laughsynth transcribe laugh.wav -o laugh.lab         HTK labels (inhalations only as 'ni')
  laughsynth transcribe laugh.wav -o laugh.json --model mytranscriber
  laughsynth render laugh.wav -t laugh.TextGrid        render from the (corrected) transcript
"""
_TRAIN_EXAMPLES = """examples:
  laughsynth train-transcriber corpus/ -o mytranscriber      NAME.wav + NAME.TextGrid|.lab|.json
  laughsynth train-transcriber corpus/ -o mytranscriber --held-out-from models/default
  laughsynth transcribe laugh.wav -o laugh.TextGrid --model mytranscriber
"""


def check_transcript_output(path: Path, option: str, created_folder: Path | None = None) -> Path:
    """Refuse an output transcript path whose suffix no writer has, or whose folder is missing.

    ``created_folder`` is a folder the command makes before it writes the transcript (render's
    ``-o DIR/``), so a transcript may go there though it does not exist yet.
    """
    if path.suffix.lower() not in TRANSCRIPT_OUTPUTS:
        raise InputError(f"{option}: write a .TextGrid, .lab or .json transcript, not "
                         f"{path.suffix or 'a name without a suffix'}", path)
    if not path.parent.is_dir() and not (
            created_folder is not None and path.parent.resolve() == created_folder.resolve()):
        raise InputError(f"{option}: the folder does not exist", path)
    if path.is_dir():
        raise InputError(f"{option}: is a directory", path)
    return path


def write_transcript(path: Path, transcript) -> None:
    """Write a transcript by its suffix (TextGrid with the airflow tier, .lab, .json)."""
    from .io.transcripts import write_json, write_lab, write_textgrid

    suffix = path.suffix.lower()
    if suffix == ".textgrid":
        write_textgrid(path, transcript, labels="class", airflow=True)
    elif suffix == ".lab":
        write_lab(path, transcript)
    else:
        write_json(path, transcript)


def transcript_summary(transcript) -> str:
    """Bursts, burst rate and inhalations of a transcript, one line."""
    from .bursts import burst_rate_hz, find_bursts

    bursts = find_bursts(transcript)
    rate = burst_rate_hz(transcript)
    inhalations = sum(1 for s in transcript.segments if s.inhaled)
    return (f"{len(bursts)} burst{'' if len(bursts) == 1 else 's'}, burst rate "
            f"{'n/a' if rate is None else f'{rate:.2f} Hz'}, {inhalations} inhaled "
            f"segment{'' if inhalations == 1 else 's'}")


def add_transcribe(sub) -> None:
    transcribe = sub.add_parser(
        "transcribe", help="audio -> pseudo-phoneme transcript (.TextGrid, .lab, .json)",
        description="Transcribe a laugh from its audio alone into the 14 pseudo-phonemes "
        "(bursts, their vowels, h-like and nareal fricatives, inhalations, silence; speech or "
        "music around the laugh is marked silence), to check and correct in Praat and render.",
        epilog=_TRANSCRIBE_EXAMPLES, formatter_class=_Help,
    )
    transcribe.add_argument("audio", type=_path, help="laugh audio (WAV, FLAC, OGG, MP3)")
    transcribe.add_argument("-o", "--output", type=_path, required=True,
                            help="transcript to write: .TextGrid (phonemes and airflow tiers), "
                            ".lab (HTK) or .json")
    transcribe.add_argument("--model", type=_path, default=None,
                            help="transcriber model directory (default: the shipped one)")
    transcribe.add_argument("--quiet", "-q", action="store_true",
                            help="print nothing on success")
    transcribe.set_defaults(func=_cmd_transcribe)


def add_train_transcriber(sub) -> None:
    train = sub.add_parser(
        "train-transcriber", help="corpus of laughs with transcripts -> a transcriber model",
        description="Fit the transcriber (Gaussian classes and transitions, no pickle) on "
        "laughs with audio and one transcript each; scores it on held-out laughs first.",
        epilog=_TRAIN_EXAMPLES, formatter_class=_Help,
    )
    train.add_argument("corpus", type=_path, help="directory of NAME.wav + NAME.TextGrid|.lab")
    train.add_argument("-o", "--output", type=_path, required=True,
                       help="model directory to write (empty, new or a transcriber model)")
    train.add_argument("--seed", type=_seed, default=0, help="chooses the held-out laughs")
    train.add_argument("--held-out", type=_fraction, default=0.2,
                       help="share of laughs held out, 0 to 0.5")
    train.add_argument("--held-out-from", type=_path, default=None, metavar="MODEL_DIR",
                       help="hold out the laughs a model bundle held out (its manifest's "
                       "provenance), e.g. models/default for the bootstrap corpus")
    add_transcript_options(train)
    train.set_defaults(func=_cmd_train_transcriber)


def _cmd_transcribe(args) -> int:
    from .transcriber import transcribe

    if not args.audio.is_file():
        raise InputError("audio file not found" if not args.audio.exists()
                         else "audio is not a file", args.audio)
    output = check_transcript_output(args.output, "-o")
    if args.model is not None and not args.model.is_dir():
        raise InputError("transcriber model directory not found", args.model)
    transcript = transcribe(args.audio, model=args.model)
    write_transcript(output, transcript)
    if not args.quiet:
        print(f"wrote {output}: {transcript_summary(transcript)}")
    return 0


def held_out_names(bundle_dir: Path) -> list[str]:
    """The held-out laugh names a model bundle's manifest records."""
    from .bundle import read_bundle

    names = list(read_bundle(bundle_dir).provenance.held_out)
    if not names:
        raise InputError("--held-out-from: the bundle records no held-out laughs", bundle_dir)
    return names


def _cmd_train_transcriber(args) -> int:
    from .transcriber import train_transcriber

    held_out = None if args.held_out_from is None else held_out_names(args.held_out_from)
    report = train_transcriber(args.corpus, args.output, seed=args.seed,
                               held_out_fraction=args.held_out, held_out=held_out,
                               tier=args.tier,
                               unknown_labels=args.unknown_labels)
    print(report.text())
    print(f"wrote {args.output}")
    return 0
