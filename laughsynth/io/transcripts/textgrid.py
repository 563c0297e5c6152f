"""Praat TextGrids: long or short text format, UTF-8, UTF-16 or Latin-1, and Praat's binary format.

Text TextGrids are read as Praat reads them: the file is a flat sequence of numbers, texts in
double quotes (``""`` inside one is a quote) and flags in angle brackets (``<exists>``); anything
else is a comment for the human reader (``xmin =``, ``item [1]:``, and text after ``!`` to the end
of the line), which is why the long and the short format are one format. Reading the tokens in
order, with line numbers, takes time linear in the file's size, reads every number strictly
(ASCII decimals, finite), and never trusts a count (``intervals: size = 1000000000000``): a
count is only how many entries to read next, and the file must hold them. Binary TextGrids hold
the same fields in the same order (big-endian numbers, counted texts) and are read the same way;
praatio's JSON TextGrids are read with praatio. Writing uses praatio.

One interval tier holds the labels; empty intervals are silence. An airflow tier
(AVLaughterCycle's second tier, ``e`` exhale / ``i`` inhale) sets the inhalation flags.
"""

from __future__ import annotations

import bisect
import math
import re
import struct
from dataclasses import dataclass
from pathlib import Path

from ...errors import InputError
from ...transcript import Transcript
from ...validation import check_choice
from ._records import (
    GAP_TOLERANCE_S,
    MAX_JSON_TRANSCRIPT_BYTES,
    MAX_SEGMENTS,
    NUMBER,
    Record,
    build,
    check_count,
    check_options,
    decode,
    load_json,
    read_bytes,
    shown,
    too_large,
    transcript_path,
)

__all__ = ["read_textgrid", "write_textgrid", "MAX_TEXTGRID_ENTRIES", "MAX_TIERS"]

#: Airflow labels of the AVLaughterCycle second tier.
_AIRFLOW_LABELS = {"e": False, "i": True}
#: Entries (intervals and points) of all tiers together: a label tier, an airflow tier and two
#: more, each as long as the longest transcript read (:data:`MAX_SEGMENTS`).
MAX_TEXTGRID_ENTRIES = 4 * MAX_SEGMENTS
#: Most tiers a TextGrid may have (annotations of a laugh have a handful).
MAX_TIERS = 1_000
#: Tiers named in an error message that lists the file's tiers.
_TIERS_LISTED = 10

#: Praat's text tokens, each after the comments before it. Comments: white space, words (which
#: hold no character that starts a number, a text or a flag), ``[...]`` on one line, ``!`` to the
#: end of the line, and a ``[`` or ``<`` that opens nothing. A text runs to the first quote that is
#: not doubled (``""`` is a quote inside it). One match per token, and no backtracking: whatever
#: the comments stop at starts a token (or is the end). A bracket or a flag looks for its end no
#: further than the next ``[`` or ``<``, so a line of ten thousand of them is not read ten thousand
#: times.
_TOKEN = re.compile(
    r"""(?:\s+ | [^\s"<\[!+\-.\d]+ | \[[^\]\n\[]*\] | ![^\n]* | \[ | <(?![^>\n<]*>))*
        (?: (?P<text>"(?:[^"]|"")*(?P<closed>"?))
          | (?P<flag><[^>\n<]*>)
          | (?P<number>[-+.\d][^\s"<\[!]*)
          | (?P<end>\Z))""",
    re.VERBOSE | re.ASCII,
)
_BINARY_MAGIC = b"ooBinaryFile"
_LONE_SURROGATE = re.compile("[\ud800-\udfff]")
_LEADING_SPACE = re.compile("[\ufeff \t\r\n]*")
_KIND_NAMES = {"text": "a text in quotes", "flag": "a flag such as <exists>",
               "number": "a number"}


@dataclass(frozen=True)
class _Tier:
    name: str
    is_interval: bool
    entries: tuple[tuple[float, float, str], ...]  # (start s, end s, label); points: (t, t, mark)

    def describe(self) -> str:
        return f"{shown(self.name)} ({'interval' if self.is_interval else 'point'} tier)"


class _PraatText:
    """Reads the tokens of a Praat text file in order, naming the line of any problem.

    ``what`` (what the token is, for error messages) may be a function returning the text, so
    that the many entries of a long tier do not each build a message that is never shown.
    """

    def __init__(self, text: str, path: Path):
        self.text = text  # no newline conversion: it would copy the text
        self.path = path
        self.position = 0

    def error(self, message: str, position: int | None = None) -> InputError:
        at = self.position if position is None else position
        line = self.text.count("\n", 0, at) + 1
        return InputError(f"line {line}: {message}", self.path)

    def _next(self, kind: str, what) -> tuple[str, int]:
        """The next token, which must be of ``kind``; comments are skipped."""
        match = _TOKEN.match(self.text, self.position)
        found, start = match.lastgroup, match.start(match.lastgroup)
        self.position = match.end()
        if found == kind and (kind != "text" or match.group("closed")):
            return match.group(kind), start
        what = _described(what)
        if found == "end":
            raise self.error(f"the file ends where {what} ({_KIND_NAMES[kind]}) should be", start)
        if found == kind:
            raise self.error(f"{what}: the text that starts here has no closing quote", start)
        raise self.error(f"expected {what} ({_KIND_NAMES[kind]}), found "
                         f"{shown(match.group(found))}", start)

    def object_class(self) -> str:
        self.text_field("the file type")
        return self.text_field("the object class")

    def number(self, what) -> float:
        token, start = self._next("number", what)
        if NUMBER.fullmatch(token):
            value = float(token)
            if math.isfinite(value):
                return value
            problem = "is too large (beyond 1.8e308)"
        else:
            problem = "is not a number"
        raise self.error(f"{_described(what)}: {shown(token)} {problem}", start)

    def count(self, what: str, most: int, entry_bytes: int) -> int:
        """A count of what follows: a whole number from 0 to ``most``, refused before anything
        is read (``entry_bytes`` is for the binary reader: a text file's entries are simply read
        until it ends)."""
        start = self.position
        value = self.number(what)
        if value < 0 or value != int(value):
            raise self.error(f"{what} must be a whole number >= 0, not {value:g}", start)
        if value > most:
            raise self.error(f"{what} is {value:.0f}; a transcript may have at most {most:,}",
                             start)
        return int(value)

    def text_field(self, what) -> str:
        token, _ = self._next("text", what)
        return token[1:-1].replace('""', '"')

    class_name = text_field

    def exists(self, what: str) -> bool:
        return self._next("flag", what)[0] == "<exists>"


class _PraatBinary:
    """Reads the fields of a Praat binary file in order (big-endian), within the file's bytes.

    Read here rather than by Praat: Praat (through Parselmouth) crashes the whole process on
    some corrupted binary files (a class-name length byte that points past the name).
    """

    def __init__(self, data: bytes, path: Path):
        self.data = data
        self.path = path
        self.position = len(_BINARY_MAGIC)

    def error(self, message: str, position: int | None = None) -> InputError:
        at = self.position if position is None else position
        return InputError(f"byte {at}: {message}", self.path)

    def _take(self, size: int, what) -> bytes:
        if self.position + size > len(self.data):
            raise self.error(f"the file ends inside {_described(what)}")
        chunk = self.data[self.position: self.position + size]
        self.position += size
        return chunk

    def object_class(self) -> str:
        return self.class_name("the object class")

    def number(self, what) -> float:
        start = self.position
        (value,) = struct.unpack(">d", self._take(8, what))
        if not math.isfinite(value):
            raise self.error(f"{_described(what)} is not a finite number ({value})", start)
        return value

    def count(self, what: str, most: int, entry_bytes: int) -> int:
        """A signed 32-bit count, at most ``most`` and at most what the rest of the file holds
        (each entry takes at least ``entry_bytes``)."""
        start = self.position
        (value,) = struct.unpack(">i", self._take(4, what))
        room = (len(self.data) - self.position) // entry_bytes
        if value < 0 or value > min(most, room):
            raise self.error(f"{what} is {value}; the file has room for {room:,} and a "
                             f"transcript may have at most {most:,}", start)
        return value

    def exists(self, what: str) -> bool:
        return self._take(1, what) != b"\x00"

    def class_name(self, what: str) -> str:
        """One length byte, then Latin-1 characters."""
        length = self._take(1, what)[0]
        return self._take(length, what).decode("latin-1")

    def text_field(self, what) -> str:
        """A 16-bit length and that many Latin-1 bytes; or 0xFFFF, the number of characters
        and UTF-16 (big-endian) code units, two for a character beyond U+FFFF."""
        (length,) = struct.unpack(">H", self._take(2, what))
        if length != 0xFFFF:
            return self._take(length, what).decode("latin-1")
        (length,) = struct.unpack(">H", self._take(2, what))
        raw = self._take(2 * length, what)
        while True:  # every character beyond U+FFFF took a second unit: read on for them
            text = raw.decode("utf-16-be", "surrogatepass")
            if text and "\ud800" <= text[-1] < "\udc00":  # a high half: the low half follows
                raw += self._take(2, what)
            elif len(text) < length:
                raw += self._take(2 * (length - len(text)), what)
            else:
                return _LONE_SURROGATE.sub("\ufffd", text)


def _described(what) -> str:
    return what() if callable(what) else what


def _read_tiers(reader) -> list[_Tier]:
    """The tiers of a TextGrid, read field by field from a :class:`_PraatText` or
    :class:`_PraatBinary` (the two formats hold the same fields in the same order)."""
    kind = reader.object_class()
    if kind != "TextGrid":
        raise reader.error(f"is a Praat {shown(kind)}, not a TextGrid")
    reader.number("the TextGrid's xmin")
    reader.number("the TextGrid's xmax")
    if not reader.exists("the tiers flag"):
        return []
    # the smallest tier: a class name, an empty name, two times and a count (4 + 2 + 16 + 4)
    n_tiers = reader.count("the number of tiers", MAX_TIERS, 26)
    tiers: list[_Tier] = []
    total = 0
    for number in range(1, n_tiers + 1):
        kind = reader.class_name(f"tier {number} class")
        if kind not in ("IntervalTier", "TextTier"):
            raise reader.error(f"tier {number} class is {shown(kind)}, not \"IntervalTier\" or "
                               "\"TextTier\"")
        name = reader.text_field(f"tier {number} name")
        reader.number(f"tier {shown(name)} xmin")
        reader.number(f"tier {shown(name)} xmax")
        is_interval = kind == "IntervalTier"
        noun = "intervals" if is_interval else "points"
        # an entry is one or two times (8 bytes each) and a text of at least 2 bytes
        size = reader.count(f"the number of {noun} of tier {shown(name)}", MAX_SEGMENTS,
                            18 if is_interval else 10)
        total += size
        if total > MAX_TEXTGRID_ENTRIES:
            raise reader.error(f"the tiers hold more than {MAX_TEXTGRID_ENTRIES:,} intervals and "
                               "points together")
        tiers.append(_Tier(name, is_interval, tuple(_entries(reader, name, is_interval, size))))
    return tiers


def _entries(reader, name: str, is_interval: bool, size: int):
    """The ``size`` intervals (start, end, text) or points (time, time, mark) of one tier."""
    noun = "interval" if is_interval else "point"
    for k in range(1, size + 1):
        def where(field: str, k: int = k) -> str:
            return f"tier {shown(name)} {noun} {k} {field}"

        start = reader.number(lambda: where("xmin" if is_interval else "time"))
        end = reader.number(lambda: where("xmax")) if is_interval else start
        yield start, end, reader.text_field(lambda: where("text")).strip()


def _parse_praatio_json(text: str, path: Path) -> list[_Tier]:
    """The tiers of one of praatio's JSON TextGrids (they need no Praat header)."""
    from praatio.utilities import errors as praatio_errors
    from praatio.utilities import textgrid_io

    load_json(text, path)  # syntax and depth first: praatio's own parse would raise anything
    try:
        parsed = textgrid_io.parseTextgridStr(text, includeEmptyIntervals=True)
        tiers = []
        for tier in parsed["tiers"]:
            is_interval = tier["class"] == "IntervalTier"
            entries = []
            for entry in tier["entries"]:
                if is_interval:
                    start, end, label = entry
                else:
                    start, label = entry
                    end = start
                entries.append((float(start), float(end), str(label).strip()))
                check_count(len(entries), path, "entries in a tier")
            tiers.append(_Tier(str(tier["name"]), is_interval, tuple(entries)))
    except (praatio_errors.PraatioException, ValueError, IndexError, KeyError, TypeError,
            AttributeError, OverflowError) as err:
        if isinstance(err, InputError):
            raise
        detail = str(err).strip().splitlines()[0][:120] if str(err).strip() else ""
        reason = f"{type(err).__name__}: {detail}" if detail else type(err).__name__
        raise InputError(f"cannot parse the JSON TextGrid ({reason})", path) from None
    return tiers


def _load_textgrid(path: Path) -> list[_Tier]:
    """All tiers of a TextGrid file (text long/short, UTF-8/UTF-16/Latin-1, binary, or JSON)."""
    data = read_bytes(path)
    if data.startswith(_BINARY_MAGIC):
        tiers = _read_tiers(_PraatBinary(data, path))
    else:
        size = len(data)
        text = decode(data, path, latin1_fallback=True)
        del data  # the text may take four times the file's size: hold one copy at a time
        tiers = _read_text_tiers(text, size, path)
    if not tiers:
        raise InputError("the TextGrid has no tiers", path)
    return tiers


def _read_text_tiers(text: str, size: int, path: Path) -> list[_Tier]:
    """The tiers of a text TextGrid, or of one of praatio's JSON TextGrids (``size`` bytes)."""
    offset = _LEADING_SPACE.match(text).end()
    head = text[offset: offset + 200]
    if head.startswith("{"):
        if size > MAX_JSON_TRANSCRIPT_BYTES:
            raise too_large(path, size, MAX_JSON_TRANSCRIPT_BYTES)
        return _parse_praatio_json(text[offset:], path)
    if not head.startswith('File type = "ooTextFile'):
        raise InputError(
            "is not a Praat text TextGrid (no 'File type = \"ooTextFile\"' header)", path
        )
    if 'Object class = "TextGrid' not in head:
        raise InputError("is a Praat file but not a TextGrid (see its 'Object class')", path)
    return _read_tiers(_PraatText(text, path))


def _tier_list(tiers: list[_Tier]) -> str:
    listed = ", ".join(f"{i}: {t.describe()}" for i, t in enumerate(tiers[:_TIERS_LISTED]))
    more = len(tiers) - _TIERS_LISTED
    return listed + (f" and {more} more" if more > 0 else "")


def _select_tier(tiers: list[_Tier], tier, path: Path, role: str) -> int:
    """Index of the tier asked for by name or 0-based index; it must be an interval tier."""
    if isinstance(tier, bool) or not isinstance(tier, (str, int)):
        raise InputError(f"{role} tier must be a name (str) or a 0-based index (int), not {tier!r}")
    if isinstance(tier, int):
        if not 0 <= tier < len(tiers):
            raise InputError(
                f"{role} tier index {tier} out of range (tiers: {_tier_list(tiers)})", path
            )
        index = tier
    else:
        names = [t.name for t in tiers]
        if tier not in names:
            raise InputError(
                f"no tier named {shown(tier)} (available: {_tier_list(tiers)})", path
            )
        index = names.index(tier)  # the first, if names repeat
    if not tiers[index].is_interval:
        raise InputError(
            f"{role} tier {shown(tiers[index].name)} is a point tier; it must be an interval "
            f"tier (tiers: {_tier_list(tiers)})",
            path,
        )
    return index


def _is_airflow_tier(tier: _Tier) -> bool:
    labels = {label for _, _, label in tier.entries} - {""}
    return tier.is_interval and bool(labels) and all(x.lower() in _AIRFLOW_LABELS for x in labels)


class _Airflow:
    """The airflow interval covering a time, found by bisection in a sorted tier."""

    def __init__(self, tier: _Tier, path: Path):
        self.entries = tier.entries
        self.starts = [start for start, _, _ in tier.entries]
        for k in range(1, len(self.entries)):
            if self.starts[k] < self.entries[k - 1][1] - GAP_TOLERANCE_S:
                raise InputError(f"airflow tier {shown(tier.name)}: interval {k + 1} starts "
                                 "before the previous one ends (intervals must be sorted and "
                                 "must not overlap)", path)

    def at(self, time_s: float) -> bool | None:
        """True/False if the interval covering ``time_s`` says i/e, None if it says nothing."""
        index = bisect.bisect_right(self.starts, time_s) - 1
        # within the overlap tolerance two intervals may cover time_s: the earlier one decides
        for k in (index - 1, index):
            if k >= 0 and self.entries[k][0] <= time_s < self.entries[k][1]:
                return _AIRFLOW_LABELS.get(self.entries[k][2].lower())
        return None


def _airflow_tier(tiers: list[_Tier], airflow_tier, label_index: int, path: Path):
    """The airflow tier asked for (``"auto"``, a name or index, or None), or None."""
    if isinstance(airflow_tier, str) and airflow_tier == "auto":
        for i, candidate in enumerate(tiers):
            if i != label_index and _is_airflow_tier(candidate):
                return _Airflow(candidate, path)
        return None
    if airflow_tier is None:
        return None
    tier = tiers[_select_tier(tiers, airflow_tier, path, "airflow")]
    bad = sorted({label for _, _, label in tier.entries} - {"", "e", "i", "E", "I"})
    if bad:
        raise InputError(
            f"airflow tier {shown(tier.name)} holds labels other than e/i: "
            f"{', '.join(shown(b) for b in bad[:5])}",
            path,
        )
    return _Airflow(tier, path)


def read_textgrid(
    path,
    *,
    tier=None,
    airflow_tier="auto",
    extra_labels: dict[str, str] | None = None,
    unknown: str = "error",
) -> Transcript:
    """Read a Praat TextGrid (long or short text format, UTF-8/UTF-16/Latin-1, or binary).

    Parameters
    ----------
    path : path-like
    tier : str or int, optional
        The interval tier holding the labels, by name or 0-based index (counting every tier,
        point tiers included). Default: the first interval tier. A point tier is an error.
        Empty intervals are silence.
    airflow_tier : "auto", str, int or None
        The tier giving the airflow per interval, ``e`` (exhale) or ``i`` (inhale), as in the
        AVLaughterCycle TextGrids. ``"auto"``: the first other interval tier whose non-empty
        labels are all ``e``/``i`` (either case), if any. A name or index forces a tier (it must
        then hold only e/i labels); ``None`` ignores airflow tiers.
        A segment is inhaled when the airflow interval covering its midpoint says ``i``. Where
        the airflow tier says nothing (empty interval, or no tier), the label's own implication
        decides (``ni`` inhaled, ``ne?`` exhaled, otherwise exhaled). Where both speak and
        disagree, the airflow tier wins: it is the annotator's statement about this very
        interval. Silence is never inhaled.
    extra_labels, unknown
        See :func:`~laughsynth.io.transcripts.read_transcript`.

    Returns
    -------
    Transcript
    """
    path = transcript_path(path)
    check_options(extra_labels, unknown)
    tiers = _load_textgrid(path)
    if tier is None:
        interval_indices = [i for i, t in enumerate(tiers) if t.is_interval]
        if not interval_indices:
            raise InputError(f"no interval tier (tiers: {_tier_list(tiers)})", path)
        index = interval_indices[0]
    else:
        index = _select_tier(tiers, tier, path, "label")
    phoneme_tier = tiers[index]
    airflow = _airflow_tier(tiers, airflow_tier, index, path)

    records = []
    tier_name = shown(phoneme_tier.name)
    for k, (start, end, label) in enumerate(phoneme_tier.entries, start=1):
        stated = None if airflow is None else airflow.at(0.5 * (start + end))
        where = f"tier {tier_name} interval {k} ({start:g}-{end:g} s)"
        records.append(Record(start, end, label, where, stated))
    return build(records, path, extra_labels, unknown)


def write_textgrid(
    path, transcript: Transcript, labels: str = "source", airflow: bool = True
) -> None:
    """Write a Praat TextGrid in the long text format (via praatio), UTF-8.

    Tier 1 ``"phonemes"`` holds, per segment, the source label (``Segment.label``, falling back to
    the class name when empty) with ``labels="source"``, or the class name with
    ``labels="class"`` (which reads back without ``extra_labels``). With ``airflow=True``, tier 2
    ``"airflow"`` holds ``e`` or ``i`` over every non-silent segment (silences are empty), the
    AVLaughterCycle convention, so the inhalation flags survive a round trip.
    """
    from praatio import textgrid
    from praatio.data_classes.interval_tier import IntervalTier

    from ..atomic import atomic_paths

    path = transcript_path(path)
    check_choice(labels, "labels", ("source", "class"))
    duration = transcript.duration
    segs = transcript.segments
    texts = [s.phoneme if labels == "class" else (s.label or s.phoneme) for s in segs]
    grid = textgrid.Textgrid()
    grid.addTier(
        IntervalTier("phonemes", [(s.start, s.end, t) for s, t in zip(segs, texts)], 0.0, duration)
    )
    if airflow:
        flows = [(s.start, s.end, "i" if s.inhaled else "e") for s in segs if s.phoneme != "sil"]
        grid.addTier(IntervalTier("airflow", flows, 0.0, duration), reportingMode="silence")
    with atomic_paths([path]) as (tmp,):
        grid.save(
            str(tmp),
            format="long_textgrid",
            includeBlankSpaces=True,
            minimumIntervalLength=None,  # praatio would otherwise drop ultrashort intervals
            reportingMode="silence",
        )
