"""MPEG-4 FAP and BAP animation files, exactly as the Greta agent parses them.

Layout (both kinds)::

    2.1 <name> <fps> <frame_count>        header
    <mask tokens 0/1>                     for every frame: a mask line ...
    <frame> <int> <int> ...               ... and a value line: one integer per 1 in the mask

* ``.fap``: 69 mask tokens; token k (1-based) is FAP k for k = 1..68, token 69 is always 0.
  Values in FAPU counts; head FAPs 48-50 in 1e-5 rad.
* ``.bap``: 295 mask tokens, BAP ids 1..295 (187..295 unused, always 0). Values in 1e-5 rad.
* Single spaces, LF line endings, no blank lines, frames numbered 0, 1, 2, ...; every value an
  integer (a float stops Greta's parser at that frame).
* Greta applies masked values only and keeps the last value of every parameter, so the last
  frame returns every parameter the file ever masked to 0. The writer appends one neutral frame
  when the animation does not end at 0 (the header counts it).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..parameters import BAP_MASK_TOKENS, FAP_MASK_TOKENS, N_BAP_DEFINED, N_FAP
from ..validation import check_choice, check_integer, check_path
from .files import MiB, read_limited

#: Values Greta reads (C ints, 32 bits); the writer clips to +-INT32_MAX.
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1
#: Largest .fap/.bap file read, bytes. A laugh's file is under a megabyte; 256 MiB holds 1.5
#: hours of every BAP, or 6 hours of every FAP, at 25 fps. Parsing peaks at about six times the
#: file's size in memory (the text, its lines, the tokens and the arrays).
MAX_ANIMATION_FILE_BYTES = 256 * MiB
#: Header frame rates read, frames per second: renders use 10 to 120, capture systems up to
#: 1000; a rate of 1e-300 would make a file of two frames last longer than the universe.
MIN_HEADER_FPS, MAX_HEADER_FPS = 1.0, 1000.0
_INTEGER = re.compile(r"-?[0-9]+")  # what Greta's parser takes: no '+', '_', spaces or points
_FLOAT = re.compile(r"[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?")


def _mask_tokens(kind: str) -> int:
    if kind == "fap":
        return FAP_MASK_TOKENS
    if kind == "bap":
        return BAP_MASK_TOKENS
    raise ValueError(f"kind must be 'fap' or 'bap', not {kind!r}")


def _valid_id_limit(kind: str) -> int:
    return N_FAP if kind == "fap" else N_BAP_DEFINED


#: Frames formatted at a time when writing (bounds the text held in memory: 4096 frames of every
#: BAP are about 2.4 MB).
_WRITE_CHUNK_FRAMES = 4096


def _animation_text_chunks(kind: str, name: str, fps: float, ids, values):
    """The ASCII bytes of a .fap or .bap file (see :func:`format_animation_file`) in pieces of
    at most :data:`_WRITE_CHUNK_FRAMES` frames, the header first."""
    n_tokens = _mask_tokens(kind)
    ids = [int(i) for i in ids]
    limit = _valid_id_limit(kind)
    if any(not 1 <= i <= limit for i in ids) or len(set(ids)) != len(ids):
        raise ValueError(f"{kind} ids must be distinct and in 1..{limit}: {ids}")
    order = np.argsort(ids)
    ids = [ids[i] for i in order]
    arr = np.asarray(values, dtype=float).reshape(-1, len(ids))[:, order] if ids else None
    n_frames = np.asarray(values).shape[0] if np.ndim(values) else 0
    if ids:
        if not np.all(np.isfinite(arr)):
            raise ValueError("animation values must be finite")
        ints = np.clip(np.rint(arr), -INT32_MAX, INT32_MAX).astype(np.int64)
        if n_frames == 0 or np.any(ints[-1] != 0):
            ints = np.vstack([ints, np.zeros((1, len(ids)), dtype=np.int64)])
    else:
        ints = np.zeros((max(n_frames, 1), 0), dtype=np.int64)
    n_frames = ints.shape[0]
    mask = ["0"] * n_tokens
    for i in ids:
        mask[i - 1] = "1"
    mask_line = " ".join(mask).encode("ascii")
    fps_text = f"{fps:g}"
    # the header name must be one printable-ASCII token
    safe_name = re.sub(r"[^!-~]", "_", "_".join(str(name).split())) or "laugh"
    yield f"2.1 {safe_name} {fps_text} {n_frames}\n".encode("ascii")
    # A chunk's value lines are made in one piece, then every line break becomes one followed by
    # the mask line (the mask kept out of the formatting, which would otherwise scan it frame by
    # frame).
    before_values = b"\n" + mask_line + b"\n"
    numbered = np.empty((n_frames, len(ids) + 1), dtype=np.int64)
    numbered[:, 0] = np.arange(n_frames)
    numbered[:, 1:] = ints
    tables = _field_tables(int(np.abs(numbered).max()), numbered.size)
    value_template = " ".join(["%d"] * (len(ids) + 1)) + "\n"
    for first in range(0, n_frames, _WRITE_CHUNK_FRAMES):
        chunk = numbered[first:first + _WRITE_CHUNK_FRAMES]
        if tables is not None:
            # each value's field looked up (its digits, then a space, or a line break after a
            # frame's last value, padded with NUL to 8 bytes) and the padding deleted
            spaced, ended, offset = tables
            fields = np.empty(chunk.shape, dtype=spaced.dtype)
            fields[:, :-1] = spaced[chunk[:, :-1] + offset]
            fields[:, -1] = ended[chunk[:, -1] + offset]
            lines = fields.tobytes().translate(None, b"\0")
        else:
            # %d of an int is its str(); a per-value str() and join costs three times as much
            lines = ((value_template * chunk.shape[0]) % tuple(chunk.ravel().tolist())).encode()
        yield mask_line + b"\n" + lines[:-1].replace(b"\n", before_values) + b"\n"


#: Largest magnitude written through a table of fields (``-524287`` and its separator fill the
#: 8 bytes of a field; the largest table, 16 MB, is made only for values that need it): frame
#: numbers up to 5.8 hours at 25 fps, angles up to 5.2 rad.
_TABLE_LIMIT = 2**19 - 1
#: The field tables made so far, by limit (:func:`_field_tables`).
_FIELD_TABLES: dict[int, tuple[np.ndarray, np.ndarray, int]] = {}
#: Values %-formatted in this process, by the limit of the table that would have served them.
_VALUES_WITHOUT_TABLE: dict[int, int] = {}


def _field_tables(largest: int, n_values: int):
    """``(spaced, ended, limit)``: for v in -limit..limit (index ``v + limit``), ``str(v)``
    followed by a space (``spaced``) or by a line break (``ended``), left-aligned in 8 bytes
    padded with NUL, limit >= ``largest``; None to %-format instead.

    None beyond :data:`_TABLE_LIMIT`, and until this process has written, with this one, as
    many values as half the table's entries (a short render %-formats its few values faster
    than it would make a table; a dialogue agent or a batch worker gets one after a few laughs,
    a long render at once). Tables made are kept for the process.
    """
    if largest > _TABLE_LIMIT:
        return None
    limit = 1023
    while limit < largest:
        limit = 2 * limit + 1
    for made in sorted(_FIELD_TABLES):
        if made >= limit:
            return _FIELD_TABLES[made]
    # a table costs about what %-formatting half as many values costs (60 against 140 ns here)
    waiting = _VALUES_WITHOUT_TABLE[limit] = _VALUES_WITHOUT_TABLE.get(limit, 0) + n_values
    if waiting < limit:
        return None
    fields = np.zeros((2 * limit + 1, 8), dtype=np.uint8)
    values = np.arange(-limit, limit + 1)
    # the values with the same number of digits (10..99, -99..-10, ...) are runs of rows with
    # the same layout: each digit column of a run is one array operation
    for n_digits in range(1, len(str(limit)) + 1):
        low, high = 10 ** (n_digits - 1) if n_digits > 1 else 0, min(10**n_digits - 1, limit)
        for sign, rows in ((0, slice(limit + low, limit + high + 1)),
                           (1, slice(limit - high, limit - max(low, 1) + 1))):
            magnitude = np.abs(values[rows])
            fields[rows, 0] = ord("-")  # overwritten by the first digit when positive
            for column in range(n_digits):
                place = 10 ** (n_digits - 1 - column)
                fields[rows, sign + column] = ord("0") + magnitude // place % 10
            fields[rows, sign + n_digits] = ord(" ")
    ended = fields.copy()
    ended[ended == ord(" ")] = ord("\n")  # the separator is the only space
    spaced, ended = fields.view("S8").reshape(-1), ended.view("S8").reshape(-1)
    spaced.flags.writeable = ended.flags.writeable = False
    _FIELD_TABLES[limit] = (spaced, ended, limit)
    return _FIELD_TABLES[limit]


def format_animation_file(kind: str, name: str, fps: float, ids, values) -> str:
    """The text of a .fap or .bap file.

    Parameters
    ----------
    kind : {"fap", "bap"}
    name : str
        Written in the header (white space replaced by ``_``).
    fps : float
        Header frame rate (Greta plays 25 whatever it says).
    ids : sequence of int
        Parameter ids of the columns of ``values``; all of them are masked in every frame.
    values : array, shape (n_frames, len(ids))
        File units (FAPU counts or 1e-5 rad); rounded to the nearest integer.
    """
    return b"".join(_animation_text_chunks(kind, name, fps, ids, values)).decode("ascii")


def write_animation_file(path, kind: str, name: str, fps: float, ids, values) -> None:
    """Write a .fap/.bap file (see :func:`format_animation_file`); LF line endings, ASCII.

    The text is formatted and written a chunk of frames at a time, so an hour's file is never
    held in memory whole."""
    chunks = _animation_text_chunks(kind, name, fps, ids, values)
    header = next(chunks)  # validates the arguments before the file is created
    with check_path(path, "output path").open("wb") as out:
        out.write(header)
        for chunk in chunks:
            out.write(chunk)


@dataclass
class AnimationFile:
    """A parsed .fap or .bap file.

    Attributes
    ----------
    kind : {"fap", "bap"}
    name : str
    fps : float
    masks : ndarray of bool, shape (n_frames, n_tokens)
        Column k is parameter id k + 1 (the .fap's 69th token is the trailing 0).
    values : ndarray of int64, shape (n_frames, n_tokens)
        The value given in that frame, 0 where unmasked.
    """

    kind: str
    name: str
    fps: float
    masks: np.ndarray
    values: np.ndarray

    @property
    def n_frames(self) -> int:
        return self.masks.shape[0]

    @property
    def duration_s(self) -> float:
        """``n_frames / fps`` seconds (frame k is shown from k / fps to (k + 1) / fps)."""
        return self.n_frames / self.fps

    @property
    def ever_masked(self) -> tuple[int, ...]:
        """Ids masked in at least one frame."""
        return tuple(int(i) + 1 for i in np.flatnonzero(self.masks.any(axis=0)))

    def held(self) -> np.ndarray:
        """What a player shows: each parameter keeps its last given value (0 before the first)."""
        n, width = self.values.shape
        frame = np.where(self.masks, np.arange(n, dtype=np.int32)[:, None], np.int32(-1))
        last_given = np.maximum.accumulate(frame, axis=0) if n else frame
        del frame
        out = self.values[np.maximum(last_given, 0), np.arange(width)[None, :]]
        out[last_given < 0] = 0
        return out

    def last_held(self) -> np.ndarray:
        """What a player shows at the last frame (``held()[-1]``, without the whole table)."""
        if self.n_frames == 0:
            return np.zeros(self.values.shape[1], dtype=np.int64)
        last = self.n_frames - 1 - np.argmax(self.masks[::-1], axis=0)
        given = self.masks.any(axis=0)
        return np.where(given, self.values[last, np.arange(self.values.shape[1])], 0)

    def column(self, ident: int) -> np.ndarray:
        """Held values of one parameter id over the frames."""
        return self.held()[:, int(ident) - 1]

    def with_frames(self, n_frames: int) -> AnimationFile:
        """The first ``n_frames`` frames; padding frames (past the end) mask nothing, so a
        player holds every parameter at its last value."""
        n_frames = check_integer(n_frames, "n_frames", low=0)
        keep = min(n_frames, self.n_frames)
        pad = n_frames - keep
        masks = np.concatenate([self.masks[:keep], np.zeros((pad, self.masks.shape[1]), bool)])
        values = np.concatenate([self.values[:keep],
                                 np.zeros((pad, self.values.shape[1]), np.int64)])
        return AnimationFile(self.kind, self.name, self.fps, masks, values)


def _shown(token: str, limit: int = 24) -> str:
    """A token as an error message quotes it (a line may hold a megabyte of digits)."""
    return repr(token) if len(token) <= limit else repr(token[:limit - 4] + "...")


def _mask_line_problem(line: str, kind: str) -> str | None:
    """Why one mask line is wrong, or None: the reader's messages, one line at a time."""
    tokens = line.split(" ")
    n_tokens = _mask_tokens(kind)
    if len(tokens) != n_tokens:
        return f"mask has {len(tokens)} tokens, {kind} needs {n_tokens}"
    if any(token not in ("0", "1") for token in tokens):
        return "mask tokens must be 0 or 1"
    limit = _valid_id_limit(kind)
    if "1" in tokens[limit:]:
        return f"mask sets a token past id {limit} (must be 0)"
    return None


def _value_line_problem(line: str, frame: int, n_masked: int) -> str | None:
    """Why one value line is wrong, or None: the reader's messages, one line at a time."""
    tokens = line.split(" ")
    for token in tokens:
        if not _INTEGER.fullmatch(token):
            return f"value {_shown(token)} is not an integer"
    for token in tokens:
        # at most 10 significant digits before int(): a token may hold thousands of them
        digits = token.lstrip("-").lstrip("0")
        if len(digits) > 10 or not INT32_MIN <= int(token) <= INT32_MAX:
            return (f"value {_shown(token)} is outside the 32-bit range Greta reads "
                    f"[{INT32_MIN}, {INT32_MAX}]")
    if int(tokens[0]) != frame:
        return f"frame number {int(tokens[0])}, expected {frame}"
    if len(tokens) - 1 != n_masked:
        return f"{len(tokens) - 1} values for {n_masked} masked parameters"
    return None


def _parse_masks(lines: list[str], kind: str) -> tuple[np.ndarray, tuple[int, str] | None]:
    """The masks of ``lines`` and the first wrong line (its index and problem), or None.

    A right mask line is exactly 0/1 at even positions and spaces at odd ones, so the lines of
    the right length make one byte matrix checked at once; only a flagged line is split.
    """
    n_tokens = _mask_tokens(kind)
    width = 2 * n_tokens - 1
    lengths = np.fromiter(map(len, lines), dtype=np.int64, count=len(lines))
    wrong_length = np.flatnonzero(lengths != width)
    rows = int(wrong_length[0]) if wrong_length.size else len(lines)
    chars = np.frombuffer("".join(lines[:rows]).encode("ascii", "replace"),
                          dtype=np.uint8).reshape(rows, width)
    digits = chars[:, 0::2]
    masks = digits == ord("1")
    flagged = np.flatnonzero((~masks & (digits != ord("0"))).any(axis=1)
                             | (chars[:, 1::2] != ord(" ")).any(axis=1)
                             | masks[:, _valid_id_limit(kind):].any(axis=1))
    first = int(flagged[0]) if flagged.size else rows
    if first < len(lines):
        return masks[:first], (first, _mask_line_problem(lines[first], kind)
                               or "malformed mask line")
    return masks, None


#: Character classes of value lines: 0 anything else, 1 a digit, 2 a space, 3 a minus sign.
_VALUE_CLASS = np.zeros(256, dtype=np.uint8)
_VALUE_CLASS[ord("0"):ord("9") + 1] = 1
_VALUE_CLASS[ord(" ")] = 2
_VALUE_CLASS[ord("-")] = 3


def _first_bad_value_character(classes: np.ndarray, spaces: np.ndarray) -> int | None:
    """Where space-joined value lines first break ``-?[0-9]+( -?[0-9]+)*``, or None.

    ``classes``: :data:`_VALUE_CLASS` of each character; ``spaces``: the positions of the spaces.
    """
    size = classes.size
    found = [np.flatnonzero(classes == 0)[:1]]
    minus = np.flatnonzero(classes == 3)
    if minus.size:  # a minus sign starts a token and a digit follows it
        before = np.where(minus > 0, classes[np.maximum(minus - 1, 0)], 2)
        after = np.where(minus + 1 < size, classes[np.minimum(minus + 1, size - 1)], 0)
        found.append(minus[(before != 2) | (after != 1)][:1])
    if spaces.size:  # a space lies between two tokens
        found.append(spaces[1:][np.diff(spaces) == 1][:1])
        found.append(spaces[(spaces == 0) | (spaces == size - 1)][:1])
    positions = np.concatenate(found)
    return int(positions.min()) if positions.size else None


def _parse_values(lines: list[str], masks: np.ndarray
                  ) -> tuple[np.ndarray | None, tuple[int, str] | None]:
    """The values of ``lines`` under ``masks`` (one row per line), or None and the first wrong
    line (its index and problem).

    The characters are checked as one byte array and the tokens converted by one
    ``numpy.fromstring``; the lines these checks flag are then checked one by one, in order, for
    the message (so the first wrong line of the file is the one named).
    """
    rows = len(lines)
    if rows == 0:
        return np.zeros(masks.shape, dtype=np.int64), None
    lengths = np.fromiter(map(len, lines), dtype=np.int64, count=rows)
    starts = np.cumsum(lengths + 1) - (lengths + 1)  # where each line begins, joined by spaces
    joined = " ".join(lines)
    classes = _VALUE_CLASS[np.frombuffer(joined.encode("ascii", "replace"), dtype=np.uint8)]
    spaces = np.flatnonzero(classes == 2)
    bad = _first_bad_value_character(classes, spaces)
    del classes
    good = rows if bad is None else int(np.searchsorted(starts, bad, side="right")) - 1
    end = len(joined) if good == rows else max(int(starts[good]) - 1, 0)  # good lines' text
    parsed = (np.fromstring(joined[:end], dtype=np.int64, sep=" ") if end
              else np.zeros(0, dtype=np.int64))
    del joined
    spaces = spaces[spaces < end]
    counts = (np.searchsorted(spaces, starts[:good] + lengths[:good])
              - np.searchsorted(spaces, starts[:good]) + 1)  # tokens per line
    first_token = np.cumsum(counts) - counts
    candidates = {good} if good < rows else set()
    if parsed.size != int(counts.sum()):  # not after the checks above: look at every line
        candidates.update(range(good))
    elif good:
        token_length = np.diff(np.concatenate([[-1], spaces, [end]])) - 1
        # int64 holds every token of up to 11 characters exactly; a longer one may still be
        # in range (leading zeros), so its line is checked one token at a time
        out = np.flatnonzero((token_length > 11) | (parsed < INT32_MIN) | (parsed > INT32_MAX))
        candidates.update((np.searchsorted(first_token, out, side="right") - 1).tolist())
        candidates.update(np.flatnonzero(parsed[first_token] != np.arange(good)).tolist())
        candidates.update(np.flatnonzero(counts - 1 != masks[:good].sum(axis=1)).tolist())
    for row in sorted(candidates):
        problem = _value_line_problem(lines[row], row, int(masks[row].sum()))
        if problem or row == good:
            return None, (row, problem or "malformed value line")
    values = np.zeros(masks.shape, dtype=np.int64)
    data = np.ones(parsed.size, dtype=bool)
    data[first_token] = False
    values[masks] = parsed[data]
    return values, None


def _strict_lines(text: str, fail) -> list[str]:
    """The lines of a file Greta reads; ``fail(line_no, problem)`` at the first deviation."""
    if "\r" in text:
        fail(text.count("\n", 0, text.index("\r")) + 1, "CR character (line endings must be LF)")
    if not text.endswith("\n"):
        fail(text.count("\n") + 1, "file does not end with a newline")
    body = text[:-1]

    def line_at(position: int) -> int:
        return body.count("\n", 0, position) + 1

    problems = []  # (line, problem): the first line with a blank or badly spaced line wins
    if body == "" or body.startswith("\n"):
        problems.append((1, "blank line"))
    if "\n\n" in body:
        problems.append((line_at(body.index("\n\n") + 1), "blank line"))
    if body.endswith("\n"):
        problems.append((line_at(len(body)), "blank line"))
    spacing = "tokens must be separated by single spaces"
    for pattern, offset in (("  ", 0), ("\t", 0), ("\n ", 1), (" \n", 0)):
        if pattern in body:
            problems.append((line_at(body.index(pattern) + offset), spacing))
    if body.startswith(" ") or body.endswith(" "):
        problems.append((1 if body.startswith(" ") else line_at(len(body)), spacing))
    if problems:
        fail(*min(problems))
    return body.split("\n")


#: ASCII white space other than space and newline (what str.split also splits on) -> space.
_ODD_SPACES = "\t\x0b\x0c\x1c\x1d\x1e\x1f"
_TO_SPACE = str.maketrans(dict.fromkeys(_ODD_SPACES, " "))
_SPACE_RUN = re.compile(" {2,}")


def _lenient_lines(text: str) -> tuple[list[str], list[int]]:
    """Non-blank lines with single spaces between tokens, and their numbers in the file."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    if any(char in text for char in _ODD_SPACES):
        text = text.translate(_TO_SPACE)
    if "  " in text:
        text = _SPACE_RUN.sub(" ", text)
    raw = text.split("\n")
    if text.startswith(" ") or text.endswith(" ") or "\n " in text or " \n" in text:
        raw = [line.strip(" ") for line in raw]
    numbers = [no for no, line in enumerate(raw, 1) if line]
    return [raw[no - 1] for no in numbers], numbers


def _header(line: str, fail) -> tuple[str, float, int]:
    """Name, frame rate (frames per second) and frame count of a header line."""
    header = line.split(" ")
    if len(header) != 4 or header[0] != "2.1":
        fail(f"header must be '2.1 <name> <fps> <frame_count>', got {_shown(line, 60)}")
    if not _FLOAT.fullmatch(header[2]) or not _INTEGER.fullmatch(header[3]):
        fail(f"header fps/frame count not numeric: {_shown(line, 60)}")
    fps = float(header[2])
    if not MIN_HEADER_FPS <= fps <= MAX_HEADER_FPS:
        fail(f"header fps must lie in [{MIN_HEADER_FPS:g}, {MAX_HEADER_FPS:g}], got "
             f"{_shown(header[2])}")
    if len(header[3].lstrip("-").lstrip("0")) > 12:
        fail(f"header frame count {_shown(header[3])} is out of range")
    return header[1], fps, int(header[3])


def parse_animation_file(text: str, kind: str, path: object = "<string>",
                         strict: bool = True) -> AnimationFile:
    """Parse and check a .fap/.bap file against every rule Greta relies on.

    ``strict=False`` reads captured motion from other tools: CRLF (or CR) line endings, blank
    lines, runs of spaces/tabs, a missing final newline and a last frame away from 0 are
    accepted; the structure (header, token counts, integers, frame numbers) is still checked.
    Line numbers in messages are the file's own in both modes.

    Raises
    ------
    InputError
        Naming the file and line, on any deviation: CR characters, blank lines, double spaces,
        a bad header (a frame rate outside [:data:`MIN_HEADER_FPS`, :data:`MAX_HEADER_FPS`]), a
        header count that differs from the frames present, a mask with the wrong number of
        tokens or a non-0/1 token, a 1 on a token that must be 0, frame numbers not 0, 1, 2,
        ..., a value that is not an integer or lies outside Greta's 32-bit range, a value count
        that differs from the mask, or a last frame that leaves a parameter away from 0.
    """
    kind = check_choice(kind, "kind", ("fap", "bap"))
    if not isinstance(text, str):
        raise InputError(f"the text of a .{kind} file must be a str, not {type(text).__name__}",
                         path)
    numbers = None

    def fail(index: int, message: str):
        raise InputError(f"line {numbers[index] if numbers else index + 1}: {message}", path)

    if strict:
        lines = _strict_lines(text, lambda no, message: fail(no - 1, message))
    else:
        lines, numbers = _lenient_lines(text)
        if not lines:
            raise InputError("line 1: empty file", path)
    name, fps, count = _header(lines[0], lambda message: fail(0, message))
    body = lines[1:]
    if len(body) % 2:
        fail(len(lines) - 1, "a mask line without its value line")
    n_frames = len(body) // 2
    if count != n_frames:
        fail(0, f"header says {count} frames, the file holds {n_frames}")
    masks, mask_problem = _parse_masks(body[0::2], kind)
    good = mask_problem[0] if mask_problem else n_frames
    values, value_problem = _parse_values(body[1::2][:good], masks[:good])
    if value_problem:
        fail(2 + 2 * value_problem[0], value_problem[1])
    if mask_problem:
        fail(1 + 2 * mask_problem[0], mask_problem[1])
    result = AnimationFile(kind, name, fps, masks, values)
    if n_frames and strict:
        nonzero = np.flatnonzero(result.last_held()) + 1
        if nonzero.size:
            fail(len(lines) - 1, f"last frame leaves {kind} ids "
                 f"{[int(i) for i in nonzero[:8]]} away from 0")
    return result


def read_animation_file(path, kind: str | None = None, strict: bool = True) -> AnimationFile:
    """Read and check a .fap or .bap file (kind from the suffix unless given).

    ``strict=False``: the lenient reading of :func:`parse_animation_file`, for captured motion.
    Files over :data:`MAX_ANIMATION_FILE_BYTES` are refused before reading.
    """
    path = check_path(path, "animation file path")
    kind = kind or path.suffix.lower().lstrip(".")
    if kind not in ("fap", "bap"):
        raise InputError("not a .fap or .bap file", path)
    raw = read_limited(path, f".{kind} file", MAX_ANIMATION_FILE_BYTES)
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(f"line {line}: not an ASCII text file", path) from None
    return parse_animation_file(text, kind, path, strict=strict)


def read_fap(path, strict: bool = True) -> AnimationFile:
    """Read a .fap file (strictly unless ``strict=False``; see :func:`parse_animation_file`)."""
    return read_animation_file(path, "fap", strict)


def read_bap(path, strict: bool = True) -> AnimationFile:
    """Read a .bap file (strictly unless ``strict=False``; see :func:`parse_animation_file`)."""
    return read_animation_file(path, "bap", strict)


def save_animation(animation, base, name: str | None = None) -> list[Path]:
    """Write ``base.fap``, ``base.bap`` and, when the animation holds audio, ``base.wav``.

    The .wav is 16 kHz mono 16-bit PCM. All files go to temporary names first and are renamed
    together at the end: on any error no output file is left behind.
    """
    from .atomic import atomic_paths

    base = check_path(base, "output base")
    if base.suffix.lower() in (".fap", ".bap", ".wav"):
        base = base.with_suffix("")
    name = name or base.name
    targets = [base.with_name(base.name + ".fap"), base.with_name(base.name + ".bap")]
    if animation.audio is not None:
        targets.append(base.with_name(base.name + ".wav"))
    with atomic_paths(targets) as temps:
        for kind, tmp in zip(("fap", "bap"), temps):
            ids, values = animation.parameters(kind)
            write_animation_file(tmp, kind, name, animation.fps, ids, values)
        if animation.audio is not None:
            from .audio import write_wav

            write_wav(temps[2], animation.audio, animation.sample_rate)
    return targets
