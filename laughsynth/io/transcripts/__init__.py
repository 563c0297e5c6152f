"""Read and write pseudo-phoneme transcripts: HTK ``.lab``, Praat TextGrid, Audacity labels, JSON.

Every reader returns a :class:`laughsynth.transcript.Transcript` built with
:meth:`Transcript.from_segments`, so all formats share one validation (sorted, non-overlapping,
positive durations, gaps and a late start filled with ``sil``). Labels are mapped onto the 14
classes with :func:`laughsynth.phonemes.map_label`; ``extra_labels`` extends the table and
``unknown`` decides what an unmapped label does. Every bad input raises
:class:`laughsynth.errors.InputError` with a one-line message that names the file (and the line,
interval or segment where that is known). A transcript file may be at most
:data:`MAX_TRANSCRIPT_BYTES` (64 MiB; a JSON one :data:`MAX_JSON_TRANSCRIPT_BYTES`, 16 MiB),
refused before it is read, and hold at most :data:`MAX_SEGMENTS` (100,000) segments.

One module per format:

:mod:`~laughsynth.io.transcripts.lab` (``.lab``, HTK/HTS)
    ``start end label [more fields...]`` per line, times in 100 ns units or seconds.
:mod:`~laughsynth.io.transcripts.textgrid` (``.TextGrid``, Praat; any case of the suffix)
    Long or short text format, UTF-8, UTF-16 (with byte-order mark) or Latin-1 (Praat's own
    rule: text that is not valid UTF-8 is Latin-1), and Praat's binary format (converted with
    Parselmouth); an airflow tier sets the inhalation flags.
:mod:`~laughsynth.io.transcripts.audacity` (``.txt``, Audacity label track export)
    ``start<TAB>end<TAB>label`` in seconds.
:mod:`~laughsynth.io.transcripts.json_format` (``.json``)
    ``{"segments": [{"start": 0.0, "end": 0.12, "label": "h", "inhaled": false}, ...]}`` or a
    bare list of such objects.

Silence never carries airflow: ``sil`` segments always have ``inhaled=False``.
"""

from __future__ import annotations

from ...errors import InputError
from ...lazy import attach
from ...transcript import Transcript
from ...validation import check_choice
from ._records import (
    MAX_JSON_TRANSCRIPT_BYTES,
    MAX_SEGMENTS,
    MAX_TRANSCRIPT_BYTES,
    transcript_path,
)
from .lab import HTK_UNITS_PER_SECOND, TIME_UNITS, read_lab, write_lab

# the other formats load when first used: a render from a .lab does not pay for the TextGrid
# parser's import
__getattr__, __dir__ = attach(__name__, {
    "read_audacity": "audacity", "read_json": "json_format", "write_json": "json_format",
    "read_textgrid": "textgrid", "write_textgrid": "textgrid",
})

__all__ = [
    "read_transcript",
    "read_lab",
    "read_textgrid",
    "read_audacity",
    "read_json",
    "write_lab",
    "write_textgrid",
    "write_json",
    "HTK_UNITS_PER_SECOND",
    "MAX_TRANSCRIPT_BYTES",
    "MAX_JSON_TRANSCRIPT_BYTES",
    "MAX_SEGMENTS",
]


def read_transcript(
    path,
    *,
    tier=None,
    airflow_tier="auto",
    extra_labels: dict[str, str] | None = None,
    unknown: str = "error",
    time_unit: str = "auto",
) -> Transcript:
    """Read a transcript, choosing the reader by the file's suffix (case-insensitive).

    ``.lab`` -> :func:`read_lab`, ``.textgrid`` -> :func:`read_textgrid`, ``.txt`` ->
    :func:`read_audacity`, ``.json`` -> :func:`read_json`.

    Parameters
    ----------
    path : path-like
        A str or ``os.PathLike``; None, numbers, a NUL character or a path component over 255
        bytes are an :class:`InputError`.
    tier : str or int, optional
        TextGrid only: the tier holding the labels (name, or 0-based index).
    airflow_tier : "auto", str, int or None
        TextGrid only: see :func:`read_textgrid`.
    extra_labels : dict, optional
        label -> class name, added to :data:`laughsynth.phonemes.LABEL_TABLE` (and preferred).
    unknown : {"error", "vowel", "sil"}
        What an unmapped label does.
    time_unit : {"auto", "htk", "seconds"}
        ``.lab`` only: see :func:`read_lab`.

    Returns
    -------
    Transcript
    """
    path = transcript_path(path)
    suffix = path.suffix.lower()
    label_options = {"extra_labels": extra_labels, "unknown": unknown}
    if suffix != ".textgrid" and tier is not None:
        raise InputError(f"tier= applies to TextGrid files only ({suffix or 'no suffix'})", path)
    if suffix != ".lab" and time_unit != "auto":
        check_choice(time_unit, "time_unit", TIME_UNITS)
        raise InputError(f"time_unit= applies to .lab files only ({suffix or 'no suffix'})", path)
    if suffix == ".lab":
        return read_lab(path, time_unit=time_unit, **label_options)
    if suffix == ".textgrid":
        from .textgrid import read_textgrid

        return read_textgrid(path, tier=tier, airflow_tier=airflow_tier, **label_options)
    if suffix == ".txt":
        from .audacity import read_audacity

        return read_audacity(path, **label_options)
    if suffix == ".json":
        from .json_format import read_json

        return read_json(path, **label_options)
    raise InputError(
        f"unknown transcript format {suffix or '(no suffix)'!r}: expected .lab (HTK), "
        ".TextGrid (Praat), .txt (Audacity labels) or .json",
        path,
    )
