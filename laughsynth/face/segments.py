"""The upper-face unit database: captured motion cut into one segment per pseudo-phoneme.

Unit selection (paper §4.1, SPEC §4) plays a target transcript with segments of captured head,
eyebrow, eyelid and cheek motion. This module holds those segments (:class:`SegmentDatabase`),
cut from recordings at their phoneme boundaries and stored in a model bundle as plain arrays, and
says which segments may play a phoneme: those of its class, or when the database has none, the
first non-empty tier of :data:`FALLBACK_TIERS` (the other members of the class's group, then the
neighbouring group, then ``sil``, then every segment). The search is in
:mod:`laughsynth.face.selection`, the time scaling and joins in
:mod:`laughsynth.face.concatenation`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..parameters import N_FAP, UPPER_FACE_FAPS
from ..phonemes import PHONEME_INDEX, PHONEMES
from ..transcript import Transcript
from ..validation import check_positive

__all__ = [
    "SegmentDatabase",
    "FALLBACK_TIERS",
    "MIN_SEGMENT_FRAMES",
    "VOWEL_LIKE",
    "VOICED_OTHER",
    "AIRFLOW_NOISE",
    "CLOSURE",
    "class_indices",
    "target_durations",
]

#: A captured segment needs a first and a last frame to be time-scaled.
MIN_SEGMENT_FRAMES = 2
#: Standard deviations below this (file units) count as "never moves": scale 1.
_SCALE_FLOOR = 1e-9

#: Groups of classes whose facial motion is alike (used only when a class has no segment).
VOWEL_LIKE: tuple[str, ...] = ("ic", "e", "o", "a", "vowel", "cackle")
VOICED_OTHER: tuple[str, ...] = ("grunt", "nasal")
AIRFLOW_NOISE: tuple[str, ...] = ("fricative", "ne")
CLOSURE: tuple[str, ...] = ("plosive", "glotstop", "click")
_NEIGHBOUR_GROUP = {
    VOWEL_LIKE: VOICED_OTHER, VOICED_OTHER: VOWEL_LIKE,
    AIRFLOW_NOISE: CLOSURE, CLOSURE: AIRFLOW_NOISE,
}


def _fallback_tiers() -> dict[str, tuple[tuple[str, ...], ...]]:
    tiers: dict[str, tuple[tuple[str, ...], ...]] = {"sil": (("sil",),)}
    for group, neighbour in _NEIGHBOUR_GROUP.items():
        for name in group:
            rest = tuple(other for other in group if other != name)
            tiers[name] = ((name,), rest, neighbour, ("sil",))
    return tiers


#: class name -> tiers of classes tried in order; the first tier with any segment is used, and
#: when every tier is empty all segments of the database are candidates. For example ``"a"`` tries
#: ``a``, then ``ic e o vowel cackle``, then ``grunt nasal``, then ``sil``.
FALLBACK_TIERS: dict[str, tuple[tuple[str, ...], ...]] = _fallback_tiers()


def class_indices(classes, what: str = "target classes") -> np.ndarray:
    """1-based class indices (1..14) from class indices or class names.

    ``what`` names the sequence in the error raised for an unknown name or an index out of range.
    """
    arr = np.asarray(classes) if not isinstance(classes, np.ndarray) else classes
    if arr.dtype.kind in "iu" and arr.ndim == 1:  # fast path for per-frame label arrays
        if arr.size and (arr.min() < 1 or arr.max() > len(PHONEMES)):
            bad = int(np.flatnonzero((arr < 1) | (arr > len(PHONEMES)))[0])
            raise InputError(f"{what}: class index {arr[bad]} at position {bad} is not in 1..14")
        return arr.astype(np.int64)
    items = list(classes)
    keys = np.empty(len(items), dtype=np.int64)
    for i, item in enumerate(items):
        if isinstance(item, str):
            if item not in PHONEME_INDEX:
                raise InputError(f"{what}: unknown pseudo-phoneme class {item!r} at position {i}")
            keys[i] = PHONEME_INDEX[item]
        else:
            try:
                value = float(item)
                whole = value == int(value)
            except (TypeError, ValueError, OverflowError):  # None, nan, inf
                whole = False
            if not whole or not 1 <= value <= len(PHONEMES):
                raise InputError(f"{what}: class index {item!r} at position {i} is not in 1..14")
            keys[i] = int(value)
    return keys


def target_durations(durations, n: int, what: str = "target durations") -> np.ndarray:
    """``n`` durations in seconds as a float array, each finite and > 0."""
    values = np.asarray(durations, dtype=float).reshape(-1)
    if values.shape[0] != n:
        raise InputError(f"{what}: {values.shape[0]} durations for {n} phonemes")
    if not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise InputError(f"{what}: every duration must be a finite number of seconds > 0")
    return values


@dataclass
class SegmentDatabase:
    """Captured upper-face motion cut into one segment per pseudo-phoneme.

    Attributes
    ----------
    class_keys : ndarray of int, shape (M,)
        1-based pseudo-phoneme class of every segment (1..14, see :mod:`laughsynth.phonemes`).
    durations_s : ndarray, shape (M,)
        Duration of every segment in seconds (its frame count / ``fps``).
    offsets : ndarray of int, shape (M + 1,)
        Segment ``i`` is ``frames[offsets[i]:offsets[i + 1]]``; ``offsets[0] == 0`` and
        ``offsets[-1] == len(frames)``.
    frames : ndarray, shape (total_frames, d)
        The frames of all segments, concatenated, in file units: FAPU counts, and 1e-5 rad for the
        head FAPs 48-50.
    fps : float
        Frame rate of ``frames`` (Hz).
    param_ids : tuple of int
        FAP id of every column (default :data:`laughsynth.parameters.UPPER_FACE_FAPS`).
    scales : ndarray, shape (d,), optional
        Per-parameter divisor of the continuity cost, in file units: the standard deviation of
        each column over all frames (1 where it is below 1e-9). Computed when not given.
    """

    class_keys: np.ndarray
    durations_s: np.ndarray
    offsets: np.ndarray
    frames: np.ndarray
    fps: float
    param_ids: tuple[int, ...] = UPPER_FACE_FAPS
    scales: np.ndarray | None = None

    def __post_init__(self):
        self.class_keys = np.asarray(self.class_keys).reshape(-1)
        self.durations_s = np.asarray(self.durations_s, dtype=float).reshape(-1)
        self.offsets = np.asarray(self.offsets).reshape(-1)
        self.frames = np.asarray(self.frames, dtype=float)
        self.param_ids = tuple(int(i) for i in self.param_ids)
        self.fps = check_positive(self.fps, "segment database: fps")
        self._validate()
        self.class_keys = self.class_keys.astype(np.int64)
        self.offsets = self.offsets.astype(np.int64)
        if self.scales is None:
            std = self.frames.std(axis=0)
            self.scales = np.where(std > _SCALE_FLOOR, std, 1.0)
        else:
            self.scales = np.asarray(self.scales, dtype=float).reshape(-1)
            if self.scales.shape != (self.n_params,) or not np.all(np.isfinite(self.scales)) \
                    or np.any(self.scales <= 0):
                raise InputError(f"segment database: scales must be {self.n_params} numbers > 0")

    def _validate(self) -> None:
        where = "segment database"
        d = len(self.param_ids)
        if d == 0 or len(set(self.param_ids)) != d or any(not 1 <= i <= N_FAP
                                                          for i in self.param_ids):
            raise InputError(f"{where}: param_ids must be distinct FAP ids in 1..{N_FAP}")
        if self.frames.ndim != 2 or self.frames.shape[1] != d:
            raise InputError(f"{where}: frames must have shape (n, {d}), not {self.frames.shape}")
        if not np.all(np.isfinite(self.frames)):
            raise InputError(f"{where}: frames hold non-finite values")
        m = self.class_keys.shape[0]
        if m == 0:
            raise InputError(f"{where}: holds no segment")
        for name, arr in (("class_keys", self.class_keys), ("offsets", self.offsets)):
            if arr.dtype.kind not in "iuf" or (arr.dtype.kind == "f" and (
                    not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)))):
                raise InputError(f"{where}: {name} must be integers")
        if np.any(self.class_keys < 1) or np.any(self.class_keys > len(PHONEMES)):
            raise InputError(f"{where}: class_keys must lie in 1..{len(PHONEMES)}")
        if self.durations_s.shape[0] != m:
            raise InputError(f"{where}: {self.durations_s.shape[0]} durations for {m} segments")
        if not np.all(np.isfinite(self.durations_s)) or np.any(self.durations_s <= 0):
            raise InputError(f"{where}: durations_s must be finite and > 0")
        if self.offsets.shape[0] != m + 1:
            raise InputError(f"{where}: offsets must have M + 1 = {m + 1} entries")
        if self.offsets[0] != 0 or self.offsets[-1] != self.frames.shape[0]:
            raise InputError(f"{where}: offsets must run from 0 to the frame count")
        if np.any(np.diff(self.offsets) < 1):
            raise InputError(f"{where}: every segment needs at least one frame")

    # -- views --------------------------------------------------------------------------------
    @property
    def n_segments(self) -> int:
        return int(self.class_keys.shape[0])

    @property
    def n_params(self) -> int:
        return len(self.param_ids)

    def segment(self, index: int) -> np.ndarray:
        """Frames of segment ``index``, shape (n_i, d), file units."""
        return self.frames[self.offsets[index]: self.offsets[index + 1]]

    @cached_property
    def start_frames(self) -> np.ndarray:
        """First frame of every segment divided by :attr:`scales`, shape (M, d)."""
        return self.frames[self.offsets[:-1]] / self.scales

    @cached_property
    def end_frames(self) -> np.ndarray:
        """Last frame of every segment divided by :attr:`scales`, shape (M, d)."""
        return self.frames[self.offsets[1:] - 1] / self.scales

    def candidates(self, class_key) -> np.ndarray:
        """Indices of the segments that may play a phoneme of ``class_key`` (index or name).

        Segments of the same class; when there is none, the first non-empty tier of
        :data:`FALLBACK_TIERS`; when every tier is empty, all segments.
        """
        name = PHONEMES[int(class_indices([class_key])[0]) - 1]
        cache = self._candidate_cache
        if name not in cache:
            cache[name] = np.arange(self.n_segments)
            for tier in FALLBACK_TIERS[name]:
                keys = [PHONEME_INDEX[c] for c in tier]
                found = np.flatnonzero(np.isin(self.class_keys, keys))
                if found.size:
                    cache[name] = found
                    break
        return cache[name]

    @cached_property
    def _candidate_cache(self) -> dict:
        return {}

    @cached_property
    def selection_cache(self) -> dict:
        """Arrays derived from the database that unit selection keeps between searches (the
        table of join distances, :mod:`laughsynth.face.selection`); empty until a search fills
        it."""
        return {}

    # -- building -------------------------------------------------------------------------------
    @classmethod
    def from_recordings(
        cls,
        recordings,
        fps: float,
        param_ids: Sequence[int] = UPPER_FACE_FAPS,
        min_frames: int = MIN_SEGMENT_FRAMES,
        source: object = "",
    ) -> SegmentDatabase:
        """Cut captured recordings at their phoneme boundaries.

        Parameters
        ----------
        recordings : iterable of (labels, values)
            ``values`` has shape (n, d), the FAPs ``param_ids`` in file units at ``fps``.
            ``labels`` is either a :class:`~laughsynth.transcript.Transcript` (segment
            ``[start, end)`` s becomes frames ``[round(start * fps), round(end * fps))``, cut to
            ``n``) or an (n,) array of 1-based class indices per frame (every run of equal
            indices is one segment).
        fps : float
            Frame rate of every recording (Hz).
        param_ids : sequence of int
            FAP id of every column of ``values``.
        min_frames : int
            Shorter segments are dropped (at least 2: a unit needs a first and a last frame).
        source : path-like
            Named in error messages (e.g. the corpus directory).

        Returns
        -------
        SegmentDatabase
            Durations are the frame counts / ``fps`` (seconds).
        """
        src = str(source) or None
        fps = check_positive(fps, "fps", source=src)
        min_frames = max(int(min_frames), MIN_SEGMENT_FRAMES)
        d = len(tuple(param_ids))
        keys: list[int] = []
        blocks: list[np.ndarray] = []
        for r, item in enumerate(recordings):
            try:
                labels, values = item
            except (TypeError, ValueError):
                raise InputError(f"recording {r}: expected a (labels, values) pair", src) from None
            values = np.asarray(values, dtype=float)
            if values.ndim != 2 or values.shape[1] != d:
                raise InputError(
                    f"recording {r}: values must have shape (n, {d}), not {values.shape}", src
                )
            if not np.all(np.isfinite(values)):
                raise InputError(f"recording {r}: values hold non-finite numbers", src)
            n = values.shape[0]
            if isinstance(labels, Transcript):
                ranges = []
                for seg in labels.segments:
                    first = int(np.floor(seg.start * fps + 0.5))
                    stop = min(int(np.floor(seg.end * fps + 0.5)), n)
                    ranges.append((PHONEME_INDEX[seg.phoneme], first, stop))
            else:
                frame_keys = class_indices(np.asarray(labels).reshape(-1), f"recording {r} labels")
                if frame_keys.shape[0] != n:
                    raise InputError(
                        f"recording {r}: {frame_keys.shape[0]} frame labels for {n} frames", src
                    )
                if n == 0:
                    continue
                cuts = np.flatnonzero(np.diff(frame_keys)) + 1
                starts = np.concatenate([[0], cuts])
                stops = np.concatenate([cuts, [n]])
                ranges = [(int(frame_keys[a]), int(a), int(b)) for a, b in zip(starts, stops)]
            for key, first, stop in ranges:
                if stop - first >= min_frames:
                    keys.append(key)
                    blocks.append(values[first:stop])
        if not blocks:
            raise InputError(f"no phoneme segment of at least {min_frames} frames found", src)
        lengths = np.array([b.shape[0] for b in blocks])
        return cls(
            class_keys=np.array(keys, dtype=np.int64),
            durations_s=lengths / fps,
            offsets=np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
            frames=np.vstack(blocks),
            fps=fps,
            param_ids=tuple(param_ids),
        )

    # -- arrays (model bundle) ------------------------------------------------------------------
    _ARRAY_KEYS = ("class_keys", "durations_s", "offsets", "frames", "fps", "param_ids", "scales")

    def to_arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """Plain numeric arrays for ``np.savez`` (keys prefixed by ``prefix``); no objects.

        ``frames`` are stored as float32: exact for captured FAP values (integers below 2**24),
        about 7 significant digits for motion resampled from another frame rate.
        """
        arrays = {
            "class_keys": self.class_keys.astype(np.int64),
            "durations_s": self.durations_s.astype(np.float64),
            "offsets": self.offsets.astype(np.int64),
            # float32 halves the bundle; captured FAPs are integers, exact below 2**24
            "frames": self.frames.astype(np.float32),
            "fps": np.array(self.fps, dtype=np.float64),
            "param_ids": np.array(self.param_ids, dtype=np.int64),
            "scales": np.asarray(self.scales, dtype=np.float64),
        }
        return {prefix + key: value for key, value in arrays.items()}

    @classmethod
    def from_arrays(
        cls, arrays: Mapping[str, np.ndarray], path: object | None = None, prefix: str = ""
    ) -> SegmentDatabase:
        """Rebuild a database from :meth:`to_arrays` output, e.g. an ``np.load(f,
        allow_pickle=False)`` archive.

        Raises :class:`~laughsynth.errors.InputError` naming ``path`` when a key is missing or an
        array has the wrong type or shape.
        """
        values = {}
        for key in cls._ARRAY_KEYS:
            try:
                arr = np.asarray(arrays[prefix + key])
            except KeyError:
                raise InputError(f"segment database: array {prefix + key!r} is missing", path) \
                    from None
            except ValueError as exc:  # e.g. an object array refused by allow_pickle=False
                raise InputError(f"segment database: array {prefix + key!r}: {exc}", path) \
                    from None
            if arr.dtype.kind not in "iuf":
                raise InputError(
                    f"segment database: array {prefix + key!r} must be numeric, not {arr.dtype}",
                    path,
                )
            values[key] = arr
        if values["fps"].size != 1:
            raise InputError("segment database: fps must be one number", path)
        ids = values["param_ids"].reshape(-1)
        if ids.dtype.kind == "f" and (not np.all(np.isfinite(ids)) or np.any(ids != np.round(ids))):
            raise InputError("segment database: param_ids must be integers", path)
        try:
            return cls(
                class_keys=values["class_keys"],
                durations_s=values["durations_s"],
                offsets=values["offsets"],
                frames=values["frames"],
                fps=float(values["fps"].reshape(-1)[0]),
                param_ids=tuple(int(i) for i in ids),
                scales=values["scales"],
            )
        except InputError as exc:
            raise InputError(str(exc), path) from None
