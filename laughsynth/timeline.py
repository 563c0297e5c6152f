"""One frame grid, named tracks on it, and their merge into MPEG-4 parameter ids.

Frame k is at t = k / fps; frame 0 is the first audio sample. Each modality is a
:class:`Track` (frames x parameters, in the file units: FAPU counts for FAPs, 1e-5 rad for BAPs);
an :class:`Animation` holds them. Tracks that drive the same parameter add up (e.g. the torso that
follows the head and the torso sway of the rhythmic model both tilt the vertebrae).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError
from .parameters import N_BAP_DEFINED, N_FAP

if TYPE_CHECKING:  # the body layer sits above the timeline; only its type is named here
    from .body.timing import RhythmicMovement

#: Extra time after the end of the audio (and of the laugh) in which every track returns to 0.
RELEASE_S = 0.5
#: Every track rises from neutral over the first frames of the animation.
ATTACK_S = 0.2


def frame_times(n_frames: int, fps: float, start_frame: int = 0) -> np.ndarray:
    """Times in seconds of frames ``start_frame .. start_frame + n_frames - 1``."""
    return (start_frame + np.arange(n_frames)) / float(fps)


def time_span(times_s: np.ndarray, start_s: float, stop_s: float, *, closed: bool = False,
              ordered: bool | None = None):
    """Where ``start_s <= times_s < stop_s`` (``<= stop_s`` when ``closed``): an index for
    ``times_s``.

    A slice found by bisection when the times are in increasing order (a frame grid), so that
    something living on a few frames of a long render costs those frames only; an index array
    otherwise. ``ordered``: whether ``times_s`` is non-decreasing, when the caller knows
    (None: checked, one pass over the times).
    """
    times_s = np.asarray(times_s, dtype=float)
    if ordered is None:
        ordered = is_ordered(times_s)
    if not ordered:
        inside = (times_s >= start_s) & ((times_s <= stop_s) if closed else (times_s < stop_s))
        return np.flatnonzero(inside)
    first = int(np.searchsorted(times_s, start_s, side="left"))
    last = int(np.searchsorted(times_s, stop_s, side="right" if closed else "left"))
    return slice(first, max(first, last))


def time_spans(times_s: np.ndarray, starts_s, stops_s, *, closed: bool = False,
               ordered: bool | None = None) -> list:
    """:func:`time_span` of each ``(start, stop)`` pair of ``starts_s`` and ``stops_s``: the same
    indices, found for all the pairs by one bisection call each side when the times are in order
    (a long laugh has thousands of bouts, and numpy's per-call overhead is most of their cost).
    """
    times_s = np.asarray(times_s, dtype=float)
    if ordered is None:
        ordered = is_ordered(times_s)
    if not ordered:
        return [time_span(times_s, start, stop, closed=closed, ordered=False)
                for start, stop in zip(starts_s, stops_s)]
    firsts = np.searchsorted(times_s, np.asarray(starts_s, dtype=float), side="left").tolist()
    lasts = np.searchsorted(times_s, np.asarray(stops_s, dtype=float),
                            side="right" if closed else "left").tolist()
    return [slice(first, max(first, last)) for first, last in zip(firsts, lasts)]


def is_ordered(times_s: np.ndarray) -> bool:
    """``times_s`` (1-D) is non-decreasing, NaN-free: :func:`time_span` may bisect it."""
    times_s = np.asarray(times_s, dtype=float)
    if times_s.ndim != 1:
        return False
    return bool(times_s.size < 2 or np.all(times_s[1:] >= times_s[:-1]))


def n_frames_for(duration_s: float, fps: float) -> int:
    """Frames needed to cover ``duration_s`` seconds, the frame at the very end included."""
    return int(np.floor(duration_s * fps + 1e-9)) + 1


@dataclass
class Track:
    """One modality's parameters over the frame grid.

    Attributes
    ----------
    kind : {"fap", "bap"}
    ids : tuple of int
        The parameter ids of the columns (FAP 1..68 or BAP 1..186).
    values : ndarray, shape (n_frames, len(ids))
        Float values in file units (FAPU counts or 1e-5 rad); rounded only when written.
    """

    kind: str
    ids: tuple[int, ...]
    values: np.ndarray

    def __post_init__(self):
        if self.kind not in ("fap", "bap"):
            raise ValueError(f"Track kind must be 'fap' or 'bap', not {self.kind!r}")
        self.ids = tuple(int(i) for i in self.ids)
        self.values = np.asarray(self.values, dtype=float).reshape(-1, len(self.ids))
        limit = N_FAP if self.kind == "fap" else N_BAP_DEFINED
        if any(not 1 <= i <= limit for i in self.ids):
            raise ValueError(f"{self.kind} ids must lie in 1..{limit}: {self.ids}")
        if len(set(self.ids)) != len(self.ids):
            raise ValueError(f"duplicate ids in track: {self.ids}")

    @property
    def shape(self) -> tuple[int, int]:
        return self.values.shape

    @property
    def n_frames(self) -> int:
        return self.values.shape[0]

    def __array__(self, dtype=None, copy=None):
        return self.values if dtype is None else self.values.astype(dtype)

    def column(self, ident: int) -> np.ndarray:
        """The values of one parameter id."""
        return self.values[:, self.ids.index(int(ident))]


@dataclass(frozen=True)
class RenderInfo:
    """What a render measured and chose.

    Attributes
    ----------
    duration_s : float
        Duration of the audio, seconds (the animation lasts ``RELEASE_S`` longer).
    seed : int
        The seed of every random choice.
    intensity : float
        INT used by the rhythmic body movements, in [0, 1] (given, or estimated).
    intensity_estimated : float
        INT estimated from the audio (:func:`laughsynth.bursts.estimate_intensity`).
    velocity : float or None
        VEL of the first laughter episode (None without laughter).
    burst_rate_hz : float or None
        The transcript's mean burst rate (None when no bout holds two bursts).
    episodes : int
        Rhythmic-movement episodes (runs of laughter).
    shoulder_f1_hz, shoulder_f2_hz, torso_f1_hz : float or None
        Frequencies of the first episode (Hz).
    shoulder_f1_source : str
        Where the shoulder F1 came from: ``"burst rate"``, ``"velocity"`` (given),
        ``"model mean"`` (no burst rate: the model's mean F1 with VEL 0.5), or ``""``.
    transcript : str
        The transcript's source (a file name, or "").
    model : str or None
        The model bundle's directory (None for a bundle built in memory).
    body : str
        ``"bursts"`` or ``"paper"`` (see :func:`laughsynth.pipeline.render`).
    display_gain : float
        The factor of the Duchenne display and the slow body movements, from INT
        (:func:`laughsynth.bursts.display_gain`).
    """

    duration_s: float
    seed: int
    intensity: float
    intensity_estimated: float
    velocity: float | None = None
    burst_rate_hz: float | None = None
    episodes: int = 0
    shoulder_f1_hz: float | None = None
    shoulder_f2_hz: float | None = None
    torso_f1_hz: float | None = None
    shoulder_f1_source: str = ""
    transcript: str = ""
    model: str | None = None
    body: str = "bursts"
    display_gain: float = 1.0


@dataclass
class Animation:
    """Every track of one rendered laugh on one frame grid.

    Attributes
    ----------
    fps : float
        Frames per second (Greta plays 25).
    n_frames : int
    tracks : dict of str -> Track
        e.g. ``"lips"``, ``"upper_face"``, ``"head"``, ``"torso"``, ``"shoulders"``,
        ``"torso_sway"``. Delete or zero one to mute that modality.
    audio : ndarray or None
        Mono float samples in [-1, 1] at ``sample_rate`` (written beside the animation).
    sample_rate : int or None
    meta : RenderInfo or None
        What the render measured and chose (burst rate, intensity, velocity, ...).
    rhythm : tuple of RhythmicMovement
        The rhythmic-movement episodes behind ``shoulders`` and ``torso_sway`` (one per run of
        laughter; empty when the transcript holds none); each evaluates any time.
    """

    fps: float
    n_frames: int
    tracks: dict[str, Track] = field(default_factory=dict)
    audio: np.ndarray | None = None
    sample_rate: int | None = None
    meta: RenderInfo | None = None
    rhythm: tuple[RhythmicMovement, ...] = field(default=(), repr=False)

    def add(self, name: str, track: Track) -> None:
        """Add a track, cutting it to ``n_frames`` or holding its last frame up to it.

        Holding (not zero-padding) is what a player does with a parameter that is no longer given,
        and lets the final fade bring it to 0 without a jump.
        """
        self.tracks[name] = fit_track(track, self.n_frames)

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    def parameters(self, kind: str) -> tuple[tuple[int, ...], np.ndarray]:
        """Merge every track of ``kind`` into (sorted ids, frames x ids), adding shared ids."""
        ids = sorted({i for t in self.tracks.values() if t.kind == kind for i in t.ids})
        col = {ident: c for c, ident in enumerate(ids)}
        merged = np.zeros((self.n_frames, len(ids)))
        for track in self.tracks.values():
            if track.kind != kind:
                continue
            for c, ident in enumerate(track.ids):
                merged[: track.n_frames, col[ident]] += track.values[: self.n_frames, c]
        return tuple(ids), merged

    def save(self, base, name: str | None = None) -> list:
        """Write ``base.fap``, ``base.bap`` and (with audio) ``base.wav``; returns the paths.

        Each file is written to a temporary name and renamed, so a failure leaves no partial output.
        """
        from .io.mpeg4 import save_animation

        return save_animation(self, base, name=name)

    def to_bvh(self, path):
        """Write the upper-body BVH skeleton of the BAPs (and head FAPs) to ``path`` exactly;
        see :mod:`laughsynth.export.skeleton`. Returns the path."""
        from .export.outputs import save_one

        return save_one(self, path, "bvh")

    def to_arkit(self, path):
        """Write the ARKit blendshapes as a Live Link Face CSV to ``path`` exactly; see
        :mod:`laughsynth.export.arkit`. Returns the path."""
        from .export.outputs import save_one

        return save_one(self, path, "arkit")

    def to_arkit_json(self, path):
        """Write the same 61 values as :meth:`to_arkit` as JSON (``{"fps", "names",
        "frames"}``) to ``path`` exactly. Returns the path."""
        from .export.outputs import save_one

        return save_one(self, path, "json")


def fit_track(track: Track, n_frames: int) -> Track:
    """``track`` cut to ``n_frames``, or with its last frame held up to it (zeros if empty)."""
    values = track.values
    if 0 < values.shape[0] < n_frames:
        pad = np.repeat(values[-1:], n_frames - values.shape[0], axis=0)
        values = np.vstack([values, pad])
    elif values.shape[0] == 0:
        values = np.zeros((n_frames, values.shape[1]))
    return Track(track.kind, track.ids, values[:n_frames])


def fade_gain(times_s, end_s: float, release_s: float = RELEASE_S,
              attack_s: float = ATTACK_S) -> np.ndarray:
    """Gain applied to every track: a raised-cosine rise from 0 over the first ``attack_s``
    seconds (the captured face does not pop in at frame 0) and a fall to 0 over ``release_s``
    after ``end_s`` (the player keeps last values, so the file must end at neutral)."""
    t = np.asarray(times_s, dtype=float)
    rise = np.clip(t / attack_s, 0.0, 1.0) if attack_s > 0 else np.ones_like(t)
    fall = np.clip((t - end_s) / release_s, 0.0, 1.0) if release_s > 0 else (t > end_s) * 1.0
    return 0.5 * (1.0 - np.cos(np.pi * rise)) * 0.5 * (1.0 + np.cos(np.pi * fall))


def frame_gains(n_frames: int, fps: float, end_s: float,
                release_s: float = RELEASE_S) -> np.ndarray:
    """:func:`fade_gain` on the frame grid, the last frame exactly 0 (players keep it): what
    a render multiplies every track by, and what a live replay of the render applies too."""
    gain = fade_gain(frame_times(n_frames, fps), end_s, release_s)
    if gain.size:
        gain[-1] = 0.0
    return gain


def apply_fade(animation: Animation, end_s: float, release_s: float = RELEASE_S) -> None:
    """Multiply every track by :func:`frame_gains` (in place).

    Raises
    ------
    InputError
        A track holds a non-finite value (only a broken model bundle can cause that).
    """
    gain = frame_gains(animation.n_frames, animation.fps, end_s, release_s)
    for name, track in animation.tracks.items():
        if not np.all(np.isfinite(track.values)):
            model = animation.meta.model if animation.meta is not None else None
            raise InputError(f"the model produced non-finite values for the {name} track "
                             "(a broken model bundle?)", model)
        track.values = track.values * gain[: track.n_frames, None]
