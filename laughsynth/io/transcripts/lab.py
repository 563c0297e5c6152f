"""HTK/HTS label files (``.lab``): one ``start end label [more fields...]`` line per segment.

Fields are separated by white space; fields after the label (HTK scores, auxiliary labels) are
ignored. Blank lines and lines starting with ``#`` are skipped; a line ``///`` (HTK's separator
between alternative transcriptions) ends the first transcription, which is the only one read.
Times are HTK units of 100 ns (1 s = 10,000,000) or seconds, see :func:`read_lab`. The inhalation
flag comes only from labels that imply it (``ni``, ``snore``).
"""

from __future__ import annotations

import re

from ...errors import InputError
from ...transcript import Transcript
from ...validation import check_choice
from ._records import (
    MAX_SEGMENTS,
    Record,
    build,
    check_count,
    check_options,
    decode,
    lines,
    parse_time,
    read_bytes,
    transcript_path,
    write_text,
)

__all__ = ["read_lab", "write_lab", "HTK_UNITS_PER_SECOND", "HTK_AUTO_SECONDS_BELOW"]

#: HTK label files count time in units of 100 ns.
HTK_UNITS_PER_SECOND = 10_000_000
#: In ``time_unit="auto"``, integer times whose largest value is below this are seconds: read as
#: 100 ns units the whole file would last under 1 ms, which no laugh does.
HTK_AUTO_SECONDS_BELOW = 10_000
#: The time units ``read_lab`` takes.
TIME_UNITS = ("auto", "htk", "seconds")

_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)


def is_integer_time(token: str) -> bool:
    """True when ``token`` is written as a whole number (no decimal point, no exponent)."""
    return _INTEGER.fullmatch(token.strip()) is not None


def _is_short_digits(token: str) -> bool:
    # HTK's own times: plain ASCII digits, short enough for an exact int (float(int) is then
    # float(token), both correctly rounded)
    return len(token) <= 18 and token.isascii() and token.isdigit()


def read_lab(
    path,
    *,
    extra_labels: dict[str, str] | None = None,
    unknown: str = "error",
    time_unit: str = "auto",
) -> Transcript:
    """Read an HTK/HTS label file: one ``start end label`` line per segment.

    Fields after the label (HTK scores, auxiliary labels) are ignored; blank lines and lines whose
    first character is ``#`` are skipped; a ``///`` line ends the first of several alternative
    transcriptions and nothing after it is read. A line with fewer than three fields is an error.

    Parameters
    ----------
    path : path-like
    extra_labels, unknown
        See :func:`~laughsynth.io.transcripts.read_transcript`.
    time_unit : {"auto", "htk", "seconds"}
        ``"htk"``: times are integers in 100 ns units (1 s = 10,000,000). ``"seconds"``: times
        are seconds. ``"auto"`` reads seconds when any time is written with a decimal point or
        an exponent (HTK times are integers), or when all times are integers below 10,000 (as
        100 ns units the whole file would last under 1 ms; as seconds it is up to 2.8 hours);
        otherwise HTK 100 ns units.

    Returns
    -------
    Transcript
    """
    path = transcript_path(path)
    check_options(extra_labels, unknown)
    check_choice(time_unit, "time_unit", TIME_UNITS)
    text = decode(read_bytes(path), path)
    rows = []  # (line number, start, end, label)
    all_integer = True  # every time written as a whole number (HTK's own)
    for number, line in enumerate(lines(text), start=1):
        fields = line.split(None, 3)
        if not fields or fields[0].startswith("#"):
            continue
        if len(fields) == 1 and fields[0] == "///":
            break
        if len(fields) < 3:
            raise InputError(
                f"line {number}: expected 'start end label', found {len(fields)} field(s): "
                f"{line.strip()[:60]!r}",
                path,
            )
        times = []
        for token in fields[:2]:
            if _is_short_digits(token):
                times.append(float(int(token)))
            else:
                times.append(parse_time(token, f"line {number}", path))
                all_integer = all_integer and is_integer_time(token)
        rows.append((number, times[0], times[1], fields[2]))
        if len(rows) > MAX_SEGMENTS:
            check_count(len(rows), path, "lines")

    if time_unit == "auto":
        largest = max((max(abs(a), abs(b)) for _, a, b, _ in rows), default=0.0)
        seconds = not all_integer or largest < HTK_AUTO_SECONDS_BELOW
    else:
        seconds = time_unit == "seconds"
    scale = 1.0 if seconds else 1.0 / HTK_UNITS_PER_SECOND
    records = [Record(start * scale, end * scale, label, f"line {n}")
               for n, start, end, label in rows]
    return build(records, path, extra_labels, unknown)


def write_lab(path, transcript: Transcript) -> None:
    """Write an HTK label file: ``start end class`` per segment, times in 100 ns integer units.

    The class name is the label, so the file reads back without ``extra_labels``; an inhaled
    nareal fricative is written ``ni`` (AVLC's label, which implies the inhalation). HTK labels
    carry no other airflow: the other inhalation flags are lost.
    """
    text = "".join(
        f"{round(seg.start * HTK_UNITS_PER_SECOND)} {round(seg.end * HTK_UNITS_PER_SECOND)} "
        f"{'ni' if seg.phoneme == 'ne' and seg.inhaled else seg.phoneme}\n"
        for seg in transcript.segments
    )
    write_text(path, text)
