"""What the ``laughsynth`` commands share: argparse types that refuse bad values with one line,
the help layout, and where an output base name points."""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import InputError

EXIT_BAD_INPUT = 2
GRETA_FPS = 25.0


class _Help(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown after each option, descriptions and examples kept as written.

    A default is added only where the help does not already say it and where it says something:
    not after None (the help tells what happens then) nor after an on/off flag's False.
    """

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.default is None or \
                (action.default is False and action.nargs == 0):
            return text
        return super()._get_help_string(action)


def _tier_name_or_index(text: str):
    """An argparse type for ``--tier``: a whole number is a 0-based index, anything else a name."""
    return int(text) if text.lstrip("-").isdigit() else text


def add_transcript_options(parser) -> None:
    """``--tier`` and ``--unknown-labels``: how a command reads its transcripts (the
    ``tier`` and ``unknown`` of :func:`laughsynth.io.transcripts.read_transcript`)."""
    parser.add_argument("--tier", type=_tier_name_or_index, default=None,
                        help="TextGrid tier name or 0-based index (default: the first interval "
                        "tier)")
    parser.add_argument("--unknown-labels", choices=("error", "vowel", "sil"), default="error",
                        help="what to do with transcript labels no table knows")


def _bounded(convert, low: float, high: float | None, what: str):
    """An argparse type: ``convert`` the text, then require low <= value (<= high)."""

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {what}: {text!r}") from None
        if not low <= value or (high is not None and not value <= high):
            bounds = f"lie in [{low:g}, {high:g}]" if high is not None else f"be >= {low:g}"
            raise argparse.ArgumentTypeError(f"must {bounds}: {text}")
        return value

    return parse


def _path(text: str) -> Path:
    """An argparse type for paths: what the operating system cannot take is refused here."""
    from .validation import check_path

    try:
        return check_path(text, "path")
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("path")
                                         .lstrip(": ")) from None


_unit_float = _bounded(float, 0.0, 1.0, "a number")
_fps = _bounded(float, 10.0, 120.0, "a number of frames per second")
_seed = _bounded(int, 0, None, "a whole number")
_fraction = _bounded(float, 0.0, 0.5, "a number")
_sheet_step = _bounded(int, 1, 1000, "a whole number")


def output_base(output, audio: Path) -> Path:
    """BASE from -o: a directory (existing, or written with a trailing slash, then created)
    takes the audio's name; a trailing .fap/.bap/.wav/.bvh/.mp4 is dropped; a base whose folder
    does not exist is refused (a typo should not silently create folders)."""
    if output is None:
        return audio.with_suffix("")
    from .validation import check_path

    text = str(output)
    path = check_path(text, "-o")
    if path.is_dir() or text.endswith(("/", "\\")) or path.name in ("", ".", ".."):
        return path / audio.stem
    if path.suffix.lower() in (".fap", ".bap", ".wav", ".bvh", ".mp4"):
        path = path.with_suffix("")
    if path.name.startswith(".") and path.suffix == "":
        raise InputError("output base name is empty (it starts with '.')", path)
    if not path.parent.is_dir():
        raise InputError(f"the folder {path.parent} does not exist (end -o with '/' to write "
                         "into a new folder)", path)
    return path
