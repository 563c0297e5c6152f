"""SYNTHETIC facial motion capture: FAPs played on a neutral face as 3D marker trajectories.

Nothing here was captured from a person. :func:`face_marker_trajectories` takes FAPs (e.g. the
synthetic face motion of :mod:`laughsynth.synthetic.face`), places MPEG-4 feature points on the
preview's documented neutral face (``docs/preview.md``: pupils 64 mm apart, eyes' line 40 mm
above the nose tip, mouth line 22 mm below it, lip corners 52 mm apart, eyelids 11 mm apart),
moves each point by its FAPs (value x FAPU along the MPEG-4 direction, SPEC §9), turns the head
about the skull base by FAPs 48-50 (``R = Rz(roll) Ry(yaw) Rx(pitch)``), sways it, puts it in a
lab (the face looking along a horizontal lab direction, the lab's up axis ``+z`` or ``+y``), and
adds capture noise and gaps. :func:`make_marker_corpus` writes a training corpus of such
captures (C3D, TRC or CSV) beside the audio and transcripts of the bootstrap corpus' laughs, and
optionally the same laughs with their ``.fap`` for comparison.

The generator's face is its own table (:data:`NEUTRAL_POINTS`, :data:`MOVES`), written from the
preview's documentation, not from the retargeting's tables: a round trip through
:func:`laughsynth.capture.retarget` checks one against the other. The points are named after
their feature point (``FP2.1``), the four rigid head markers ``HEAD1``-``HEAD4`` (forehead, nose
bridge, left and right temple), so no marker set is needed.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.markers import MarkerTrajectories, write_markers
from ..validation import check_choice, check_fps, check_integer, check_nonnegative, check_path
from ._random import random_generator

__all__ = ["HEAD_MARKERS", "MOVES", "NEUTRAL_POINTS", "SyntheticCapture",
           "face_marker_trajectories", "make_marker_corpus"]

# The preview's neutral face (docs/preview.md), metres, head frame (+X left, +Y up, +Z forward,
# origin at the skull base): eyes' line, mouth line, chin, half the pupil distance.
_EYE_Y, _MOUTH_Y, _CHIN_Y, _EYE_X = 0.040, -0.022, -0.068, 0.032
_HALF_MOUTH, _LID = 0.026, 0.0055
# The head ellipsoid the upper face lies on: half width, half height, half depth, centre y/z.
_HALF_W, _HALF_H, _HALF_D, _CENTRE_Y, _CENTRE_Z = 0.076, 0.115, 0.100, 0.047, 0.010


def _on_head(x: float, y: float) -> tuple[float, float, float]:
    """A point of the upper face at (x, y), on the head ellipsoid's front."""
    inside = 1.0 - (x / _HALF_W) ** 2 - ((y - _CENTRE_Y) / _HALF_H) ** 2
    return (x, y, _CENTRE_Z + _HALF_D * math.sqrt(max(inside, 0.0)))


def _mirror(point: tuple[float, float, float]) -> tuple[float, float, float]:
    return (-point[0], point[1], point[2])


_LEFT_POINTS: dict[str, tuple[float, float, float]] = {
    "2.4": (_HALF_MOUTH - 0.002, _MOUTH_Y, 0.096),       # inner lip corner
    "2.6": (0.5 * _HALF_MOUTH, _MOUTH_Y, 0.105),          # inner upper lip, halfway
    "2.8": (0.5 * _HALF_MOUTH, _MOUTH_Y, 0.105),          # inner lower lip, halfway
    "8.3": (_HALF_MOUTH, _MOUTH_Y, 0.095),               # outer lip corner
    "8.5": (0.5 * _HALF_MOUTH, _MOUTH_Y + 0.007, 0.111),  # outer upper lip, halfway
    "8.7": (0.5 * _HALF_MOUTH, _MOUTH_Y - 0.008, 0.108),  # outer lower lip, halfway
    "3.1": _on_head(_EYE_X, _EYE_Y + _LID),              # upper eyelid centre
    "3.3": _on_head(_EYE_X, _EYE_Y - _LID),              # lower eyelid centre
    "3.7": _on_head(_EYE_X + 0.015, _EYE_Y + 0.001),     # outer eye corner
    "3.11": _on_head(_EYE_X - 0.015, _EYE_Y),            # inner eye corner
    "4.1": _on_head(_EYE_X - 0.017, _EYE_Y + 0.016),     # inner brow
    "4.3": _on_head(_EYE_X, _EYE_Y + 0.021),             # middle brow
    "4.5": _on_head(_EYE_X + 0.019, _EYE_Y + 0.016),     # outer brow
    "5.1": _on_head(0.044, -0.012),                      # cheek (puff), beside the fold
    "5.3": _on_head(_EYE_X + 0.002, _EYE_Y - 0.030),     # cheekbone (lift): the preview's cheek
}
_RIGHT_OF = {"2.4": "2.5", "2.6": "2.7", "2.8": "2.9", "8.3": "8.4", "8.5": "8.6", "8.7": "8.8",
             "3.1": "3.2", "3.3": "3.4", "3.7": "3.12", "3.11": "3.8", "4.1": "4.2",
             "4.3": "4.4", "4.5": "4.6", "5.1": "5.2", "5.3": "5.4"}

#: Feature point -> neutral position (metres, head frame) on the documented neutral face.
NEUTRAL_POINTS: dict[str, tuple[float, float, float]] = {
    "2.1": (0.0, _CHIN_Y, 0.092),                 # chin (menton)
    "2.2": (0.0, _MOUTH_Y, 0.110), "2.3": (0.0, _MOUTH_Y, 0.110),  # inner lips meet
    "8.1": (0.0, _MOUTH_Y + 0.008, 0.118), "8.2": (0.0, _MOUTH_Y - 0.010, 0.114),
    "9.3": (0.0, 0.0, 0.130),                     # nose tip
    **_LEFT_POINTS,
    **{_RIGHT_OF[k]: _mirror(v) for k, v in _LEFT_POINTS.items()},
}
#: Rigid head markers: forehead, nose bridge (nasion), left and right temple.
HEAD_MARKERS: dict[str, tuple[float, float, float]] = {
    "HEAD1": _on_head(0.0, _EYE_Y + 0.050),
    "HEAD2": (0.0, _EYE_Y + 0.006, 0.102),
    "HEAD3": _on_head(0.068, 0.045),
    "HEAD4": _on_head(-0.068, 0.045),
}

#: The face distances of the neutral face (metres); each FAPU is one 1024th.
FACE_DISTANCES_M = {"ES": 0.064, "ENS": 0.040, "MNS": 0.022, "MW": 0.052, "IRISD": 0.011}

_L, _R = (1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)
_UP, _DOWN, _FWD = (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0)
#: FAP -> (feature point it moves, direction in the head frame, FAPU) (SPEC §9's signs).
MOVES: dict[int, tuple[str, tuple[float, float, float], str]] = {
    3: ("2.1", _DOWN, "MNS"), 4: ("2.2", _DOWN, "MNS"), 5: ("2.3", _UP, "MNS"),
    6: ("2.4", _L, "MW"), 7: ("2.5", _R, "MW"), 8: ("2.6", _DOWN, "MNS"),
    9: ("2.7", _DOWN, "MNS"), 10: ("2.8", _UP, "MNS"), 11: ("2.9", _UP, "MNS"),
    12: ("2.4", _UP, "MNS"), 13: ("2.5", _UP, "MNS"),
    16: ("2.3", _FWD, "MNS"), 17: ("2.2", _FWD, "MNS"),
    19: ("3.1", _DOWN, "IRISD"), 20: ("3.2", _DOWN, "IRISD"),
    21: ("3.3", _UP, "IRISD"), 22: ("3.4", _UP, "IRISD"),
    31: ("4.1", _UP, "ENS"), 32: ("4.2", _UP, "ENS"), 33: ("4.3", _UP, "ENS"),
    34: ("4.4", _UP, "ENS"), 35: ("4.5", _UP, "ENS"), 36: ("4.6", _UP, "ENS"),
    37: ("4.1", _R, "ES"), 38: ("4.2", _L, "ES"),  # squeeze: toward the midline
    39: ("5.1", _L, "ES"), 40: ("5.2", _R, "ES"),  # puff: outward
    41: ("5.3", _UP, "ENS"), 42: ("5.4", _UP, "ENS"),
    51: ("8.1", _DOWN, "MNS"), 52: ("8.2", _UP, "MNS"),
    53: ("8.3", _L, "MW"), 54: ("8.4", _R, "MW"),
    55: ("8.5", _DOWN, "MNS"), 56: ("8.6", _DOWN, "MNS"),
    57: ("8.7", _UP, "MNS"), 58: ("8.8", _UP, "MNS"),
    59: ("8.3", _UP, "MNS"), 60: ("8.4", _UP, "MNS"),
}

#: Capture noise (metres, per coordinate and frame), gap rate (gaps per second over all
#: markers), longest short gap (seconds), the long gaps' length range (seconds).
NOISE_M = 0.0003
SHORT_GAP_RATE_HZ = 1.0
SHORT_GAP_MAX_S = 0.08
LONG_GAP_S = (0.3, 0.6)
#: Head sway: peak translation (metres) of three slow sines (0.2-0.7 Hz) per axis.
SWAY_M = 0.008


@dataclass(frozen=True)
class SyntheticCapture:
    """A synthetic capture and the truth it was made from.

    Attributes
    ----------
    markers : MarkerTrajectories
        ``FP*`` and ``HEAD*`` markers in the lab (metres), NaN in the gaps.
    ids : tuple of int
        The FAPs played.
    values : ndarray, shape (markers.n_frames, len(ids))
        Their values on the capture's frames (FAPU counts; head in 1e-5 rad).
    gaps : tuple of (str, int, int)
        (marker, first frame, frames) of every gap made.
    """

    markers: MarkerTrajectories
    ids: tuple[int, ...]
    values: np.ndarray
    gaps: tuple = ()


def _rotation(pitch, yaw, roll) -> np.ndarray:
    """``Rz(roll) Ry(yaw) Rx(pitch)`` per frame (radians) -> (n, 3, 3)."""
    cp, sp, cy, sy, cr, sr = (np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw),
                              np.cos(roll), np.sin(roll))
    one, zero = np.ones_like(pitch), np.zeros_like(pitch)
    rx = np.stack([one, zero, zero, zero, cp, -sp, zero, sp, cp], -1).reshape(-1, 3, 3)
    ry = np.stack([cy, zero, sy, zero, one, zero, -sy, zero, cy], -1).reshape(-1, 3, 3)
    rz = np.stack([cr, -sr, zero, sr, cr, zero, zero, zero, one], -1).reshape(-1, 3, 3)
    return rz @ ry @ rx


def _lab_axes(lab_up: str, facing_deg: float) -> np.ndarray:
    """Columns: the head frame's X, Y, Z in lab coordinates (the neutral head upright)."""
    c, s = math.cos(math.radians(facing_deg)), math.sin(math.radians(facing_deg))
    if lab_up == "+z":
        up, forward = np.array([0.0, 0.0, 1.0]), np.array([c, s, 0.0])
    else:
        up, forward = np.array([0.0, 1.0, 0.0]), np.array([s, 0.0, c])
    return np.column_stack([np.cross(up, forward), up, forward])


def _on_grid(values: np.ndarray, fps: float, capture_fps: float) -> np.ndarray:
    """``values`` (frame k at k / fps) on the capture's frames, which last as long (n / fps
    seconds; past the last frame's time the last values hold)."""
    n = values.shape[0]
    t = np.arange(max(2, int(round(n / fps * capture_fps)))) / capture_fps
    source = np.arange(n) / fps
    return np.column_stack([np.interp(t, source, values[:, c]) for c in range(values.shape[1])])


def _sway(rng, n: int, fps: float, amplitude_m: float) -> np.ndarray:
    t = np.arange(n) / fps
    out = np.zeros((n, 3))
    for axis in range(3):
        for _ in range(3):
            f, phase = rng.uniform(0.2, 0.7), rng.uniform(0, 2 * np.pi)
            out[:, axis] += amplitude_m / 3 * np.sin(2 * np.pi * f * t + phase)
    return out


def _gaps(rng, names, n: int, fps: float, rate_hz: float, n_long: int) -> list:
    made = []
    n_short = rng.poisson(rate_hz * n / fps)
    longest = max(1, int(SHORT_GAP_MAX_S * fps))
    for _ in range(n_short):
        length = int(rng.integers(1, longest + 1))
        made.append((names[int(rng.integers(len(names)))], int(rng.integers(0, n - length + 1)),
                     length))
    face = [m for m in names if not m.startswith("HEAD")]
    for _ in range(n_long):
        length = min(n - 2, int(round(rng.uniform(*LONG_GAP_S) * fps)))
        start = int(rng.integers(1, max(2, n - length)))
        made.append((face[int(rng.integers(len(face)))], start, length))
    return made


def face_marker_trajectories(ids, values, fps: float, *, capture_fps: float | None = None,
                             seed=0, noise_m: float = NOISE_M,
                             short_gap_rate_hz: float = SHORT_GAP_RATE_HZ, n_long_gaps: int = 0,
                             lab_up: str = "+z", facing_deg: float = 30.0,
                             sway_m: float = SWAY_M, face_scale: float = 1.0
                             ) -> SyntheticCapture:
    """Play FAPs on the documented neutral face and capture its markers.

    Parameters
    ----------
    ids : sequence of int
        FAP ids of the columns of ``values``; those of :data:`MOVES` move their point, 48-50
        turn the head, others are ignored.
    values : array, shape (n_frames, len(ids))
        FAPU counts, head in 1e-5 rad; frame k at k / ``fps``.
    fps : float
        Frame rate of ``values`` (1 to 1000).
    capture_fps : float, optional
        Frame rate of the capture (default ``fps``); the FAPs are interpolated linearly onto it
        (the capture lasts as long as ``values``, n / ``fps`` seconds).
    seed : int, SeedSequence or Generator
        Noise, gaps, sway.
    noise_m : float
        Standard deviation of the capture noise per coordinate and frame, metres.
    short_gap_rate_hz : float
        Gaps of 1 frame to :data:`SHORT_GAP_MAX_S` per second (over all markers).
    n_long_gaps : int
        Gaps of 0.3-0.6 s on random face markers.
    lab_up : {"+z", "+y"}
        The lab's up axis (C3D labs: +z; OpenSim's TRC: +y).
    facing_deg : float
        The face's direction in the lab's horizontal plane, degrees.
    sway_m : float
        Peak head translation per axis, metres.
    face_scale : float
        The face's size relative to the documented one (its FAPU scale with it).
    """
    ids = [int(i) for i in ids]
    values = np.asarray(values, dtype=float).reshape(-1, len(ids))
    fps = check_fps(fps, "fps", low=1.0, high=1000.0)
    capture_fps = fps if capture_fps is None else check_fps(capture_fps, "capture_fps",
                                                            low=1.0, high=1000.0)
    lab_up = check_choice(lab_up, "lab_up", ("+z", "+y"))
    noise_m = check_nonnegative(noise_m, "noise_m")
    n_long_gaps = check_integer(n_long_gaps, "n_long_gaps", low=0)
    rng = random_generator(seed, "seed")
    faps = _on_grid(values, fps, capture_fps)
    n = faps.shape[0]
    column = {ident: c for c, ident in enumerate(ids)}
    names = [f"FP{p}" for p in NEUTRAL_POINTS] + list(HEAD_MARKERS)
    neutral = np.array(list(NEUTRAL_POINTS.values()) + list(HEAD_MARKERS.values())) * face_scale
    local = np.broadcast_to(neutral, (n, len(names), 3)).copy()
    row = {p: k for k, p in enumerate(NEUTRAL_POINTS)}
    for fap, (point, direction, unit) in MOVES.items():
        if fap in column:
            metres = faps[:, column[fap]] * FACE_DISTANCES_M[unit] * face_scale / 1024.0
            local[:, row[point]] += metres[:, None] * np.asarray(direction)
    angles = [faps[:, column[i]] * 1e-5 if i in column else np.zeros(n) for i in (48, 49, 50)]
    turned = np.einsum("fij,fmj->fmi", _rotation(*angles), local)
    axes = _lab_axes(lab_up, facing_deg)
    origin = (np.array([0.30, -0.20, 1.25]) if lab_up == "+z" else np.array([0.30, 1.25, -0.20]))
    lab = np.einsum("ij,fmj->fmi", axes, turned) + origin + _sway(rng, n, capture_fps,
                                                                  sway_m)[:, None]
    lab += noise_m * rng.standard_normal(lab.shape)
    gaps = _gaps(rng, names, n, capture_fps, short_gap_rate_hz, n_long_gaps)
    for marker, start, length in gaps:
        lab[start:start + length, names.index(marker)] = np.nan
    markers = MarkerTrajectories(tuple(names), capture_fps, lab)
    return SyntheticCapture(markers, tuple(ids), faps, tuple(gaps))


_MARKER_SUFFIX = {"c3d": ".c3d", "trc": ".trc", "csv": ".markers.csv"}


def make_marker_corpus(out_dir, *, n: int = 12, seed: int = 0, fmt: str = "c3d",
                       capture_fps: float = 100.0, fap_dir=None, noise_m: float = NOISE_M,
                       short_gap_rate_hz: float = SHORT_GAP_RATE_HZ, n_long_gaps: int = 0
                       ) -> list[Path]:
    """Write a corpus whose motion is synthetic marker captures (and, optionally, its twin).

    The laughs are the bootstrap corpus' (:func:`laughsynth.synthetic.corpus.laugh_specs` with
    ``n`` and ``seed``): ``NAME.wav``, ``NAME.TextGrid`` and the capture of the FAPs of
    ``NAME.fap`` (:func:`face_marker_trajectories`, seeded per laugh) as ``NAME.c3d``,
    ``NAME.trc`` (lab +y up, as OpenSim) or ``NAME.markers.csv``. With ``fap_dir``, that folder
    receives the same ``NAME.wav``, ``NAME.TextGrid`` and the ``NAME.fap`` itself: the same
    corpus with its FAPs, to compare training on both.

    Returns
    -------
    list of Path
        Every file written.
    """
    from ..io.mpeg4 import read_fap
    from .corpus import laugh_specs, make_laugh_files
    from .face import FACE_FAPS

    out_dir = check_path(out_dir, "out_dir")
    fmt = check_choice(fmt, "fmt", tuple(_MARKER_SUFFIX))
    fap_dir = None if fap_dir is None else check_path(fap_dir, "fap_dir")
    specs = laugh_specs(n, seed)
    endings = (".wav", ".TextGrid", ".fap", _MARKER_SUFFIX[fmt])
    ours = {f"{spec.name}{ending}" for spec in specs for ending in endings}
    written = []
    for folder in (out_dir, fap_dir):
        if folder is not None:
            _refuse_other_laughs(folder, ours)
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"cannot create the folder ({exc.strerror or exc})",
                                 folder) from None
    with tempfile.TemporaryDirectory(prefix=".scratch-", dir=out_dir) as scratch:
        for spec in specs:
            _plan, (wav, grid, fap) = make_laugh_files(spec, out_dir, Path(scratch))
            motion = read_fap(fap)
            capture = face_marker_trajectories(
                FACE_FAPS, motion.held()[:, [i - 1 for i in FACE_FAPS]], motion.fps,
                capture_fps=capture_fps, seed=spec.seed(4), noise_m=noise_m,
                short_gap_rate_hz=short_gap_rate_hz, n_long_gaps=n_long_gaps,
                lab_up="+y" if fmt == "trc" else "+z")
            written.append(write_markers(out_dir / f"{spec.name}{_MARKER_SUFFIX[fmt]}",
                                         capture.markers))
            written += [wav, grid]
            if fap_dir is not None:
                for path in (wav, grid):
                    shutil.copyfile(path, fap_dir / path.name)
                    written.append(fap_dir / path.name)
                os.replace(fap, fap_dir / fap.name)
                written.append(fap_dir / fap.name)
            else:
                fap.unlink()
    return written


_LAUGH_FILE_ENDINGS = (".wav", ".flac", ".ogg", ".mp3", ".lab", ".textgrid", ".json", ".fap",
                       ".bap", ".c3d", ".trc", ".markers.csv", ".markers.tsv")


def _refuse_other_laughs(folder: Path, ours: set) -> None:
    """Refuse a folder that is not a directory or holds laugh files this run would not
    rewrite (a stale corpus would mix with the new one)."""
    if not folder.exists():
        return
    if not folder.is_dir():
        raise InputError("exists and is not a directory", folder)
    stale = sorted(p.name for p in folder.iterdir() if p.is_file() and p.name not in ours
                   and p.name.lower().endswith(_LAUGH_FILE_ENDINGS))
    if stale:
        raise InputError(f"holds {len(stale)} other laugh files (e.g. {stale[0]}); empty it or "
                         "choose another folder", folder)
