"""What every transcript reader shares: reading the file within bounds, decoding it, parsing times,
and building the :class:`~laughsynth.transcript.Transcript` from the spans read.

Every reader turns its file into :class:`Record` spans and hands them to :func:`build`, so all
formats share one validation (sorted, non-overlapping, positive durations) on top of
:meth:`Transcript.from_segments` (gaps and a late start filled with ``sil``).
"""

from __future__ import annotations

import codecs
import json
import math
import re
import stat
from pathlib import Path
from typing import NamedTuple

from ...errors import InputError
from ...phonemes import PHONEME_INDEX, PHONEMES, map_label
from ...transcript import Segment, Transcript
from ...validation import check_choice, check_path
from ..atomic import atomic_paths

#: Largest transcript file read, in bytes (64 MiB), checked before reading. A laugh's transcript
#: is a few kilobytes; the longest transcript accepted (:data:`MAX_SEGMENTS` segments) takes about
#: 40 MB as a long-format TextGrid with four tiers, so this refuses only files that are not
#: transcripts.
MAX_TRANSCRIPT_BYTES = 64 * 1024 * 1024
#: Largest JSON transcript (16 MiB): parsing multiplies JSON's size in memory, by about 16 for a
#: list of small numbers, and :data:`MAX_SEGMENTS` segments take about 5 MB of JSON.
MAX_JSON_TRANSCRIPT_BYTES = 16 * 1024 * 1024
#: Most labelled spans (lines, intervals, segments) a transcript may hold: over an hour of
#: continuous speech at 25 segments per second. Each span costs about half a kilobyte once built.
MAX_SEGMENTS = 100_000
#: Gaps or overlaps up to this many seconds are rounding (same as Transcript.from_segments).
GAP_TOLERANCE_S = 1e-4
#: What an unmapped label does (see :func:`laughsynth.phonemes.map_label`).
UNKNOWN_MODES = ("error", "vowel", "sil")
#: A decimal number as the formats write it: ASCII digits, an optional fraction and exponent
#: (``float`` alone would also take "nan", "inf", "1_000" and non-ASCII digits).
NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
#: Bytes read at a time from a file that grew after its size was taken.
_CHUNK_BYTES = 1024 * 1024
_NEWLINE = re.compile(r"\r\n|\r|\n")
#: Texts up to this many characters are split into lines at once.
_LINES_AT_ONCE = 1024 * 1024
#: Tokens longer than this are cut short in error messages.
_SHOWN_CHARS = 40


class Record(NamedTuple):
    """One labelled span as read from a file, before mapping and validation.

    A named tuple, not a dataclass: a reader makes one per line or interval, and a tuple is
    built about three times faster than a frozen dataclass (whose fields are set one by one
    through ``object.__setattr__``): 11 ms less for a 29,000-line file.
    """

    start: float  # seconds
    end: float  # seconds
    label: str
    where: str  # "line 3", "segment 2", "tier 'x' interval 4": named in error messages
    inhaled: bool | None = None  # airflow stated by the file itself (airflow tier, JSON field)


def shown(token: str) -> str:
    """``token`` quoted for an error message, cut to its first 40 characters."""
    if len(token) <= _SHOWN_CHARS:
        return repr(token)
    return f"{token[:_SHOWN_CHARS]!r}... ({len(token)} characters)"


def check_options(extra_labels, unknown) -> None:
    """Reject bad reader options before any label is mapped (they are not the file's fault)."""
    check_choice(unknown, "unknown", UNKNOWN_MODES)
    if extra_labels is None:
        return
    if not isinstance(extra_labels, dict):
        raise InputError(f"extra_labels must be a dict label -> class, not {type(extra_labels)}")
    for key, value in extra_labels.items():
        if not isinstance(key, str) or value not in PHONEME_INDEX:
            raise InputError(
                f"extra_labels maps {key!r} to {value!r}, which is not a class "
                f"(classes: {', '.join(PHONEMES)})"
            )


def transcript_path(path) -> Path:
    """``path`` checked by :func:`laughsynth.validation.check_path` (None, NUL, long names)."""
    return check_path(path, "transcript")


def read_bytes(path: Path, limit: int = MAX_TRANSCRIPT_BYTES) -> bytes:
    """The file's bytes: a regular file of at most ``limit`` bytes.

    The size is checked before reading, and again while reading (the file may grow); devices,
    FIFOs and sockets are refused, since reading them may never end.
    """
    try:
        info = path.stat()
        if stat.S_ISDIR(info.st_mode):
            raise InputError("is a directory, not a transcript file", path)
        if not stat.S_ISREG(info.st_mode):
            raise InputError("is not a regular file (a device, FIFO or socket)", path)
        if info.st_size > limit:
            raise too_large(path, info.st_size, limit)
        with open(path, "rb") as handle:
            data = _read_within(handle, info.st_size, limit, path)
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a transcript file", path) from None
    except OSError as err:
        raise InputError(f"cannot read the file ({err.strerror or err})", path) from None
    return data


def _read_within(handle, size: int, limit: int, path: Path) -> bytes:
    """Read a file of ``size`` bytes (as stat said), refusing it if it grows beyond ``limit``.

    ``read(n)`` allocates ``n`` bytes before reading: asking for the limit would take 64 MiB for
    every transcript, so the first read asks for the size, and a file that grew is read on in
    chunks.
    """
    chunks = [handle.read(size + 1)]
    total = len(chunks[0])
    while total > size:
        chunk = handle.read(_CHUNK_BYTES)
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
        if total > limit:
            raise too_large(path, total, limit)
    if total > limit:
        raise too_large(path, total, limit)
    return b"".join(chunks) if len(chunks) > 1 else chunks[0]


def too_large(path: Path, size: int, limit: int) -> InputError:
    """The error for a file of ``size`` bytes, over ``limit``."""
    return InputError(f"is {size:,} bytes; this transcript format may have at most {limit:,} "
                      f"bytes ({limit / 2**20:g} MiB)", path)


def check_count(count: int, path: Path, what: str = "segments") -> None:
    """Refuse a transcript with more than :data:`MAX_SEGMENTS` labelled spans."""
    if count > MAX_SEGMENTS:
        raise InputError(f"holds more than {MAX_SEGMENTS:,} {what}; a transcript may hold at most "
                         f"{MAX_SEGMENTS:,}", path)


def decode(data: bytes, path: Path, *, latin1_fallback: bool = False) -> str:
    """Decode UTF-16 (with a byte-order mark), UTF-8 (BOM or not), optionally Latin-1."""
    if data.startswith((codecs.BOM_UTF16_BE, codecs.BOM_UTF16_LE)):
        codec = "utf-16"
    elif data.startswith(codecs.BOM_UTF8):
        codec = "utf-8-sig"
    else:
        codec = "utf-8"
    try:
        return data.decode(codec)
    except UnicodeDecodeError as err:
        if latin1_fallback and codec == "utf-8":
            return data.decode("latin-1")
        raise InputError(
            f"is not {codec.upper().replace('-SIG', '')} text (undecodable byte at offset "
            f"{err.start}); save it as UTF-8",
            path,
        ) from None


def lines(text: str):
    """The lines of ``text``, on any newline convention, keeping tabs and other white space
    inside lines.

    A list for a text of up to a mebibyte (a laugh's transcript is a few kilobytes); beyond, a
    generator that copies nothing but the line it yields, so that a file of millions of short
    lines is refused by its reader (:func:`check_count`) without first holding every line.
    """
    if len(text) <= _LINES_AT_ONCE:
        return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    return _lines_one_by_one(text)


def _lines_one_by_one(text: str):
    start = 0
    for newline in _NEWLINE.finditer(text):
        yield text[start:newline.start()]
        start = newline.end()
    yield text[start:]


def parse_time(token: str, where: str, path: Path, *, decimal_comma: bool = False) -> float:
    """A time written as a decimal number (see :data:`NUMBER`), as a finite float.

    With ``decimal_comma``, ``0,5`` is read as 0.5 (older Audacity versions in some locales).
    """
    text = token.strip()
    if decimal_comma and "," in text and "." not in text:
        text = text.replace(",", ".")
    if not NUMBER.fullmatch(text):
        raise InputError(f"{where}: time {shown(token)} is not a number", path)
    value = float(text)
    if not math.isfinite(value):
        raise InputError(f"{where}: time {shown(token)} is too large (beyond 1.8e308)", path)
    return value


def _json_integer(text: str) -> int | float:
    """A JSON integer: an int when short (small ones are shared objects), else a float (which
    may be inf), since Python refuses integers of more than 4,300 digits as text."""
    return int(text) if len(text) <= 20 else float(text)


def load_json(text: str, path: Path):
    """Parse JSON text without the ways Python's parser can fail other than a syntax error.

    Integers of more than 20 digits are read as floats (times are seconds, and Python refuses
    integers of more than 4,300 digits as text); nesting too deep for the parser is an
    :class:`InputError`, and so is any syntax error, with its line and column. ``NaN`` and
    ``Infinity`` parse (to float) and are left to the callers' finiteness checks, which know where
    they are.
    """
    try:
        return json.loads(text, parse_int=_json_integer)
    except json.JSONDecodeError as err:
        raise InputError(
            f"invalid JSON at line {err.lineno} column {err.colno}: {err.msg}", path
        ) from None
    except RecursionError:
        # the C parser counts its depth and raises before the stack is at risk
        raise InputError("JSON nested too deeply (a transcript needs three levels)", path) \
            from None


def resolve_inhaled(phoneme: str, stated: bool | None, implied: bool | None) -> bool:
    """The file's own statement (airflow tier, JSON field) wins over the label's implication."""
    if phoneme == "sil":
        return False
    if stated is not None:
        return stated
    return bool(implied)


def build(records, path: Path, extra_labels, unknown, phonemes=None) -> Transcript:
    """Map labels, check order with the file's own positions, and validate via from_segments.

    ``phonemes`` optionally gives the class per record (JSON's explicit class); else the label
    is mapped.
    """
    if not records:
        raise InputError("holds no segments (empty transcript)", path)
    check_count(len(records), path)
    segments = []
    mapping: dict[str, tuple[str, bool | None]] = {}
    previous_end = 0.0
    previous_where = ""
    for k, (start, end, label, where, stated) in enumerate(records):  # Record's fields
        if not (math.isfinite(start) and math.isfinite(end)):
            raise InputError(f"{where}: non-finite time", path)
        if end <= start:
            raise InputError(
                f"{where}: end {end:g} s is not after start {start:g} s "
                f"(label {shown(label)})",
                path,
            )
        if k > 0 and start < previous_end - GAP_TOLERANCE_S:
            raise InputError(
                f"{where}: starts at {start:g} s, before the previous segment "
                f"({previous_where}) ends at {previous_end:g} s: segments must be sorted and "
                "must not overlap",
                path,
            )
        if k == 0 and start < -GAP_TOLERANCE_S:
            raise InputError(f"{where}: starts before 0 s ({start:g} s)", path)
        if end <= previous_end:
            # an overlap within the tolerance (or a start within it before 0 s) is closed by
            # starting at the previous end, which must leave the segment a positive duration
            if k == 0:
                problem = "not after 0 s"
            else:
                problem = (f"not after the previous segment ({previous_where}), which ends at "
                           f"{previous_end:g} s")
            raise InputError(f"{where}: ends at {end:g} s, {problem}", path)
        text = label if phonemes is None or phonemes[k] is None else phonemes[k]
        mapped = mapping.get(text)  # a laugh repeats a handful of labels
        if mapped is None:
            try:
                mapped = mapping[text] = map_label(text, extra_labels, unknown)
            except InputError as err:
                raise InputError(f"{where}: {err}", path) from None
        phoneme, implied = mapped
        inhaled = resolve_inhaled(phoneme, stated, implied)
        segments.append(Segment(start, end, phoneme, inhaled, label.strip()))
        previous_end, previous_where = end, where
    return Transcript.from_segments(segments, source=path, gap_tolerance_s=GAP_TOLERANCE_S)


def write_text(path, text: str) -> None:
    """Write UTF-8 text with ``\\n`` newlines to a temporary file, then rename it onto ``path``."""
    with atomic_paths([check_path(path, "transcript")]) as (tmp,):
        Path(tmp).write_text(text, encoding="utf-8", newline="\n")
