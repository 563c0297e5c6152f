"""Marker sets: which capture marker is which MPEG-4 feature point, and which ones are rigid.

A marker set is a JSON file (``docs/capture.md`` shows one)::

    {
      "name": "my-lab-face",
      "head": ["FOREHEAD", "NOSE_BRIDGE", "L_TEMPLE", "R_TEMPLE"],
      "points": {"CHIN": "2.1", "L_MOUTH": "8.3", "R_MOUTH": "8.4", ...},
      "inner_lips_from_outer": true,
      "face_distances_m": {"ES0": 0.064},
      "neutral_frame": 0,
      "lowpass_hz": 12
    }

* ``head`` (required, at least 3): markers that move with the skull only (forehead, nose
  bridge, temples, a headband); the rigid head motion is estimated from them.
* ``points`` (required): marker name -> MPEG-4 feature point ``"group.index"`` (``2.1`` the
  chin, ``8.3``/``8.4`` the outer lip corners, ...); each feature point at most once. A marker
  may also be a head marker (a nose-tip marker is rigid and 9.3).
* ``inner_lips_from_outer`` (default false): markers cannot sit on the inner lip contour; with
  this, each inner-lip FAP without its own marker (4-13, 16, 17) is measured on the outer-lip
  point beside it (2.2 <- 8.1, 2.3 <- 8.2, 2.4 <- 8.3, ...), a stated approximation.
* ``face_distances_m`` (optional): ES0, ENS0, MNS0, MW0, IRISD0 in metres, measured on the
  person, instead of from the neutral frame.
* ``neutral_frame`` (optional, 0-based), ``lowpass_hz`` (optional): as the options of
  :func:`laughsynth.capture.retarget`, for every capture the set is used with (a corpus).

Names are matched exactly, then case-insensitively, then after a ``Subject:`` prefix (what
Vicon writes in C3D labels). Without a marker set, markers named after their feature point
(``FP2.1`` or ``FP2_1``) and rigid head markers named ``HEAD1``, ``HEAD2``, ... are understood
as such; a capture with none of those names is read with the shipped default layout
(:func:`default_markerset`, ``laughsynth/capture/default_markerset.json``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..errors import InputError
from ..io.files import MiB, read_limited
from ..validation import check_integer, check_number, check_path
from .points import FACE_DISTANCES, FEATURE_POINTS, POINT_NAMES

#: Largest marker-set file read, bytes.
MAX_MARKERSET_BYTES = 1 * MiB
#: The head needs three markers not on one line for a rotation.
MIN_HEAD_MARKERS = 3
_KEYS = ("name", "description", "head", "points", "inner_lips_from_outer", "face_distances_m",
         "neutral_frame", "lowpass_hz")
_FP_NAME = re.compile(r"^FP(\d{1,2})[._](\d{1,2})$", re.IGNORECASE)
_HEAD_NAME = re.compile(r"^HEAD\d{1,3}$", re.IGNORECASE)


@dataclass(frozen=True)
class MarkerSet:
    """Marker name -> feature point, the rigid head markers, and per-capture options.

    Attributes
    ----------
    points : dict of str -> str
        Marker name -> MPEG-4 feature point (``"8.3"``).
    head : tuple of str
        Rigid head markers (at least :data:`MIN_HEAD_MARKERS`).
    face_distances_m : dict of str -> float
        Face distances (ES0, ENS0, MNS0, MW0, IRISD0; metres) given instead of measured.
    neutral_frame : int or None
        0-based neutral frame for every capture (None: found, see ``docs/capture.md``).
    lowpass_hz : float or None
        Low-pass cut-off for the marker trajectories (Hz), None for none.
    """

    points: dict
    head: tuple[str, ...]
    name: str = ""
    inner_lips_from_outer: bool = False
    face_distances_m: dict = field(default_factory=dict)
    neutral_frame: int | None = None
    lowpass_hz: float | None = None
    source: Path | None = None


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    repeated = sorted({k for k in keys if keys.count(k) > 1})
    if repeated:
        raise InputError(f"key {repeated[0]!r} appears twice in one object")
    return dict(pairs)


def _refuse_constant(name):
    raise InputError(f"{name} is not a JSON number")


def _parse_json(text: str, path):
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_refuse_constant)
    except InputError as exc:
        raise InputError(str(exc), path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"line {exc.lineno}: not JSON ({exc.msg})", path) from None
    except (ValueError, RecursionError) as exc:  # 4301-digit integers, deep nesting
        raise InputError(f"not a marker set ({type(exc).__name__})", path) from None


def _strings(value, what: str, path) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
        raise InputError(f"{what} must be a list of marker names", path)
    names = [v.strip() for v in value]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InputError(f"{what}: marker {repeated[0]!r} appears twice", path)
    return names


def _points(value, path) -> dict:
    if not isinstance(value, dict) or not value:
        raise InputError("'points' must be an object of marker name -> feature point", path)
    points: dict[str, str] = {}
    owner: dict[str, str] = {}
    for marker, point in value.items():
        text = str(point).strip().upper().removeprefix("FP").replace("_", ".") \
            if isinstance(point, str) else None
        if not marker.strip() or text not in FEATURE_POINTS:
            raise InputError(f"points: {marker!r} -> {point!r}: not an MPEG-4 feature point "
                             "(group.index, e.g. \"2.1\" or \"8.3\")", path)
        if text in owner:
            raise InputError(f"points: feature point {text} is given to both {owner[text]!r} "
                             f"and {marker!r}", path)
        owner[text] = marker
        points[marker.strip()] = text
    return points


def _distances(value, path) -> dict:
    if not isinstance(value, dict):
        raise InputError("'face_distances_m' must be an object like {\"ES0\": 0.064}", path)
    out = {}
    for key, number in value.items():
        if key not in FACE_DISTANCES:
            raise InputError(f"face_distances_m: {key!r} is not one of "
                             f"{', '.join(FACE_DISTANCES)}", path)
        out[key] = check_number(number, f"face_distances_m {key}", low=0.001, high=0.5,
                                source=path)
    return out


def markerset_from_dict(data, path=None) -> MarkerSet:
    """A checked :class:`MarkerSet` from the JSON object of a marker-set file."""
    if not isinstance(data, dict):
        raise InputError("a marker set is a JSON object", path)
    unknown = [k for k in data if k not in _KEYS]
    if unknown:
        raise InputError(f"unknown key {unknown[0]!r} (known: {', '.join(_KEYS)})", path)
    for key in ("head", "points"):
        if key not in data:
            raise InputError(f"no {key!r}", path)
    head = _strings(data["head"], "head", path)
    if len(head) < MIN_HEAD_MARKERS:
        raise InputError(f"head: {len(head)} markers; the rigid head motion needs at least "
                         f"{MIN_HEAD_MARKERS}", path)
    inner = data.get("inner_lips_from_outer", False)
    if not isinstance(inner, bool):
        raise InputError("'inner_lips_from_outer' must be true or false", path)
    neutral = data.get("neutral_frame")
    if neutral is not None:
        neutral = check_integer(neutral, "neutral_frame", low=0, source=path)
    lowpass = data.get("lowpass_hz")
    if lowpass is not None:
        lowpass = check_number(lowpass, "lowpass_hz", low=0.5, high=1000.0, source=path)
    name = data.get("name", "")
    if not isinstance(name, str) or not isinstance(data.get("description", ""), str):
        raise InputError("'name' and 'description' must be strings", path)
    return MarkerSet(_points(data["points"], path), tuple(head), name, inner,
                     _distances(data.get("face_distances_m", {}), path), neutral, lowpass,
                     None if path is None else Path(path))


def read_markerset(path) -> MarkerSet:
    """Read and check a marker-set JSON file (at most :data:`MAX_MARKERSET_BYTES`)."""
    path = check_path(path, "marker set path")
    raw = read_limited(path, "marker set", MAX_MARKERSET_BYTES)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text file", path) from None
    return markerset_from_dict(_parse_json(text, path), path)


def default_markerset() -> MarkerSet:
    """The shipped layout ``laughsynth-face-32`` (``docs/capture.md`` draws it)."""
    text = resources.files("laughsynth.capture").joinpath("default_markerset.json").read_text(
        "utf-8")
    return markerset_from_dict(json.loads(text))


def _bare(name: str) -> str:
    """A marker name without a ``Subject:`` prefix."""
    return name.rsplit(":", 1)[-1].strip()


def naming_markerset(names) -> MarkerSet | None:
    """The marker set the names say themselves (``FP2.1``/``FP2_1``, ``HEAD1``...), or None
    when no name follows that convention."""
    points, head = {}, []
    for name in names:
        bare = _bare(name)
        match = _FP_NAME.match(bare)
        if match and f"{int(match[1])}.{int(match[2])}" in FEATURE_POINTS:
            points[name] = f"{int(match[1])}.{int(match[2])}"
        elif _HEAD_NAME.match(bare):
            head.append(name)
    if not points and not head:
        return None
    owners: dict[str, str] = {}
    for name, point in points.items():
        if point in owners:
            raise InputError(f"markers {owners[point]!r} and {name!r} both name feature point "
                             f"{point}")
        owners[point] = name
    return MarkerSet(points, tuple(head), "feature-point names")


@dataclass(frozen=True)
class MarkerMatch:
    """A marker set matched to a capture's marker names.

    Attributes
    ----------
    head : dict of str -> int
        Head marker -> its column in the capture.
    points : dict of str -> int
        Feature point -> the column of its marker.
    missing : tuple of (str, str)
        Markers of the set absent from the capture, with what they are.
    unmapped : tuple of str
        Markers of the capture the set does not use (ignored).
    """

    markerset: MarkerSet
    head: dict
    points: dict
    missing: tuple
    unmapped: tuple

    def lines(self) -> list[str]:
        """What the check found, one line per kind of problem (none when all is well)."""
        out = []
        if self.missing:
            shown = ", ".join(f"{m} ({what})" for m, what in self.missing)
            out.append(f"markers of the marker set missing from the capture "
                       f"({len(self.missing)}): {shown}")
        if self.unmapped:
            out.append(f"markers the marker set does not map, ignored ({len(self.unmapped)}): "
                       + ", ".join(self.unmapped))
        return out


def _find(name: str, exact: dict, folded: dict, bare: dict) -> int | None:
    for table, key in ((exact, name), (folded, name.lower()), (bare, name.lower())):
        if key in table:
            return table[key]
    return None


def match_markers(markerset: MarkerSet, names, source=None) -> MarkerMatch:
    """Match ``markerset`` to the capture's marker ``names`` and name every missing or unmapped
    marker.

    A marker-set name that matches two capture markers (``A:CHIN`` and ``B:CHIN``) is missing
    (ambiguous), as is one that matches none.

    Raises
    ------
    InputError
        Fewer than :data:`MIN_HEAD_MARKERS` head markers or no feature-point marker are in the
        capture (the message lists the missing ones).
    """
    names = list(names)
    exact = {n: i for i, n in enumerate(names)}
    folded: dict[str, int] = {}
    bare: dict[str, int] = {}
    for i, n in enumerate(names):
        for table, key in ((folded, n.lower()), (bare, _bare(n).lower())):
            if key in table and table[key] != i:
                table[key] = -1  # two markers: ambiguous
            else:
                table.setdefault(key, i)
    head, points, missing, used = {}, {}, [], set()
    for marker in markerset.head:
        column = _find(marker, exact, folded, bare)
        if column is None or column < 0:
            missing.append((marker, "head"))
        else:
            head[marker] = column
            used.add(column)
    for marker, point in markerset.points.items():
        column = _find(marker, exact, folded, bare)
        if column is None or column < 0:
            missing.append((marker, f"FP {point}, {POINT_NAMES.get(point, 'unused')}"))
        else:
            points[point] = column
            used.add(column)
    unmapped = tuple(n for i, n in enumerate(names) if i not in used)
    match = MarkerMatch(markerset, head, points, tuple(missing), unmapped)
    problems = []
    if len(head) < MIN_HEAD_MARKERS:
        problems.append(f"{len(head)} of the head markers ({', '.join(markerset.head) or 'none'})"
                        f" found; the rigid head motion needs {MIN_HEAD_MARKERS}")
    if not points:
        problems.append("no feature-point marker found")
    if problems:
        where = f" (marker set {markerset.name})" if markerset.name else ""
        detail = "; ".join(match.lines())
        raise InputError("; ".join(problems) + where + (f" — {detail}" if detail else ""),
                         source)
    return match


def markerset_for(names, markerset: MarkerSet | None = None) -> MarkerSet:
    """``markerset``, else the one the names follow (:func:`naming_markerset`), else the
    shipped default layout."""
    if markerset is not None:
        return markerset
    return naming_markerset(names) or default_markerset()
