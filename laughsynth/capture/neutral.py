"""The neutral face of a capture: which frames, the head frame's axes, the face distances (FAPU).

MPEG-4's neutral face looks straight ahead with its axes parallel to the world's, its muscles
relaxed, eyelids tangent to the iris, lips closed. A capture finds it in the frames before the
laugh (:func:`neutral_window`), and measures on it the head frame (:func:`head_axes`) and the
five face distances whose 1024th parts are the FAPU (:func:`face_distances`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import InputError
from .points import BILATERAL_PAIRS, LOWER_POINTS, UPPER_POINTS

#: Length of the neutral window, seconds (shorter when the frames before the laugh are fewer).
NEUTRAL_WINDOW_S = 0.2
#: Without a transcript, the neutral window is searched in this first share of the take.
NEUTRAL_SEARCH_FRACTION = 1.0 / 3.0
#: Lab axes that may be up ("auto": the one nearest to the face's eyes-over-mouth direction).
UP_AXES = ("auto", "+x", "-x", "+y", "-y", "+z", "-z")
#: A face whose eyes-over-mouth direction is further than this from the lab's up axis (degrees)
#: gets a note: the neutral head was not upright, or the up axis is another one.
UP_TOLERANCE_DEG = 30.0
#: Face distances outside this range (metres) are refused: a marker set that swaps left and
#: right, or upper and lower, markers gives negative or tiny ones.
MIN_DISTANCE_M, MAX_DISTANCE_M = 0.001, 0.5


def search_range(n_frames: int, fps: float, before_s: float | None) -> tuple[int, str]:
    """How many first frames the neutral window is searched in, and what they are."""
    if before_s is not None:
        end = min(n_frames, int(math.floor(before_s * fps + 1e-9)))
        if end >= 1:
            return end, f"the {end / fps:.2f} s of silence before the laugh"
    end = max(1, int(math.ceil(n_frames * NEUTRAL_SEARCH_FRACTION)))
    why = " (no silence before the laugh in the transcript)" if before_s is not None else ""
    return end, f"the first third of the take, {end / fps:.2f} s{why}"


def _window_spread(face: np.ndarray, width: int) -> np.ndarray:
    """For each window of ``width`` frames, the RMS distance (metres) of the markers seen in
    all of them from their mean position over it; inf where no marker is seen throughout."""
    seen = ~np.isnan(face).any(axis=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # markers never seen
        centred = face - np.nanmean(face, axis=0)  # small numbers: no cancellation below
    centred = np.where(seen[:, :, None], centred, 0.0)
    zero = np.zeros((1,) + centred.shape[1:])
    first = np.concatenate([zero, np.cumsum(centred, axis=0)])
    second = np.concatenate([zero, np.cumsum(centred**2, axis=0)])
    count = np.concatenate([np.zeros((1, seen.shape[1])), np.cumsum(seen, axis=0)])
    mean = (first[width:] - first[:-width]) / width
    variance = ((second[width:] - second[:-width]) / width - mean**2).sum(axis=2)
    full = (count[width:] - count[:-width]) == width
    n_full = full.sum(axis=1)
    total = np.where(full, np.maximum(variance, 0.0), 0.0).sum(axis=1)
    return np.where(n_full > 0, np.sqrt(total / np.maximum(n_full, 1)), np.inf)


def neutral_window(face: np.ndarray, known: np.ndarray, fps: float,
                   before_s: float | None = None) -> tuple[int, int, str]:
    """(first, last) frame of the stillest window before the laugh, and how it was found.

    Parameters
    ----------
    face : ndarray, shape (n_frames, n_markers, 3)
        Face markers with the head's motion taken out (metres; NaN where unknown).
    known : ndarray of bool, shape (n_frames,)
        Frames whose head pose is known.
    fps : float
    before_s : float, optional
        When the laugh starts (seconds): the end of the transcript's leading silence.

    Stillness is the RMS distance of the face markers from their own mean position over the
    window (capture noise adds the same to every window, so it does not move the choice, as it
    would a frame-to-frame speed); the window of :data:`NEUTRAL_WINDOW_S` with the least wins
    (the earliest of equals). A window with a frame whose head pose is unknown is never chosen.
    """
    n = face.shape[0]
    end, where = search_range(n, fps, before_s)
    width = int(np.clip(round(NEUTRAL_WINDOW_S * fps), 1, end))
    stable = np.where(known[:, None, None], face, np.nan)[:end]
    costs = _window_spread(stable, width)
    start = int(np.argmin(costs))
    if not np.isfinite(costs[start]):
        raise InputError(f"no {width} frame(s) in {where} where the head pose is known and the "
                         "face markers are seen: give the neutral frame")
    how = (f"the stillest {width / fps:.2f} s of {where}: face markers within "
           f"{costs[start] * 1000:.2f} mm RMS of their mean")
    return start, start + width - 1, how


def _up_vector(up: str, neutral, points, x0, notes) -> tuple[np.ndarray, str]:
    if up != "auto":
        vector = np.zeros(3)
        vector["xyz".index(up[1])] = 1.0 if up[0] == "+" else -1.0
        return vector, up
    upper = [neutral[points[p]] for p in UPPER_POINTS if p in points]
    lower = [neutral[points[p]] for p in LOWER_POINTS if p in points]
    if not upper or not lower:
        raise InputError("cannot tell which lab axis is up (no eye or brow marker, or no mouth "
                         "or chin marker): give the up axis")
    v = np.mean(upper, axis=0) - np.mean(lower, axis=0)
    v -= (v @ x0) * x0
    axis = int(np.argmax(np.abs(v)))
    vector = np.zeros(3)
    vector[axis] = np.sign(v[axis])
    name = ("+" if v[axis] > 0 else "-") + "xyz"[axis]
    angle = math.degrees(math.acos(min(1.0, abs(v[axis]) / np.linalg.norm(v))))
    if angle > UP_TOLERANCE_DEG:
        notes.append(f"the face's eyes-over-mouth direction is {angle:.0f} degrees from the "
                     f"lab's {name}, taken as up: give the up axis if another one is")
    return vector, name


def head_axes(neutral: np.ndarray, points: dict, up: str, notes: list
              ) -> tuple[np.ndarray, str]:
    """The head frame's axes and the lab axis taken as up.

    Parameters
    ----------
    neutral : ndarray, shape (n_markers, 3)
        Rest positions (lab coordinates, metres).
    points : dict of str -> int
        Feature point -> its row of ``neutral``.
    up : str
        One of :data:`UP_AXES`.

    Returns
    -------
    axes : ndarray, shape (3, 3)
        Columns +X (the character's left), +Y (up), +Z (forward) in lab coordinates: +Y the
        lab's up axis, +X the mean left-minus-right direction of the feature-point pairs
        (:data:`~laughsynth.capture.points.BILATERAL_PAIRS`) made perpendicular to it,
        +Z = X x Y.
    up : str
        The lab axis taken as up (``"+z"``, ...).
    """
    directions = [neutral[points[left]] - neutral[points[right]]
                  for left, right in BILATERAL_PAIRS if left in points and right in points]
    directions = [d / np.linalg.norm(d) for d in directions if np.linalg.norm(d) > 1e-6]
    if not directions:
        raise InputError("no left/right feature-point pair (such as the lip corners 8.3/8.4 or "
                         "the brows 4.1/4.2): the face's left cannot be told from its right")
    x0 = np.mean(directions, axis=0)
    if np.linalg.norm(x0) < 0.5:
        raise InputError("the left/right feature-point pairs point in opposite directions: is "
                         "one pair's left and right swapped in the marker set?")
    x0 /= np.linalg.norm(x0)
    y, up_name = _up_vector(up, neutral, points, x0, notes)
    x = x0 - (x0 @ y) * y
    if np.linalg.norm(x) < 0.5:
        raise InputError(f"the face's left-right line is within 30 degrees of the lab's "
                         f"{up_name}, taken as up: give the up axis")
    x /= np.linalg.norm(x)
    return np.column_stack([x, y, np.cross(x, y)]), up_name


def _middle(face: dict, a: str, b: str):
    return 0.5 * (face[a] + face[b]) if a in face and b in face else None


def _first(*candidates):
    return next(((what, value) for what, value in candidates if value is not None),
                (None, None))


def _eye(face: dict, pupil: str, lids: tuple[str, str], corners: tuple[str, str]):
    return _first((f"pupil {pupil}", face.get(pupil)),
                  (f"eyelids {'/'.join(lids)}", _middle(face, *lids)),
                  (f"eye corners {'/'.join(corners)}", _middle(face, *corners)))


def face_distances(face: dict, given: dict) -> dict:
    """ES0, ENS0, MNS0, MW0, IRISD0 in metres and how each was found (absent when unknown).

    Parameters
    ----------
    face : dict of str -> ndarray (3,)
        Feature point -> rest position in head coordinates (x left, y up, z forward).
    given : dict of str -> float
        Distances the marker set gives (they win).

    The MPEG-4 definitions, with the stand-ins used when a point has no marker: ES0 = 3.5.x -
    3.6.x (a pupil, else the middle of its eyelids 3.1/3.3, which the neutral eye has tangent
    to the iris, else of its corners 3.7/3.11); ENS0 = the eyes' y - 9.15.y (else the nose tip
    9.3); MNS0 = the nose's y - 2.2.y (else the lip corners' 2.4/2.5, else 8.3/8.4: the neutral
    mouth line is level with its corners); MW0 = 8.3.x - 8.4.x (else 2.4/2.5); IRISD0 = 3.1.y -
    3.3.y (the mean of both eyes).

    Raises
    ------
    InputError
        A distance outside [1 mm, 0.5 m] (swapped markers).
    """
    eyes = [_eye(face, "3.5", ("3.1", "3.3"), ("3.7", "3.11")),
            _eye(face, "3.6", ("3.2", "3.4"), ("3.8", "3.12"))]
    nose = _first(("9.15", face.get("9.15")), ("nose tip 9.3", face.get("9.3")))
    mouth = _first(("2.2", face.get("2.2")), ("lip corners 2.4/2.5", _middle(face, "2.4", "2.5")),
                   ("lip corners 8.3/8.4", _middle(face, "8.3", "8.4")))
    seen = [e for e in eyes if e[1] is not None]
    out: dict[str, tuple[float, str]] = {}
    if len(seen) == 2:
        out["ES0"] = (float(eyes[0][1][0] - eyes[1][1][0]), f"{eyes[0][0]} to {eyes[1][0]}")
    if seen and nose[1] is not None:
        eye_y = float(np.mean([e[1][1] for e in seen]))
        out["ENS0"] = (eye_y - float(nose[1][1]),
                       f"eyes ({', '.join(e[0] for e in seen)}) to {nose[0]}")
    if nose[1] is not None and mouth[1] is not None:
        out["MNS0"] = (float(nose[1][1] - mouth[1][1]), f"{nose[0]} to {mouth[0]}")
    corners = next(((a, b) for a, b in (("8.3", "8.4"), ("2.4", "2.5"))
                    if a in face and b in face), None)
    if corners:
        out["MW0"] = (float(face[corners[0]][0] - face[corners[1]][0]),
                      f"lip corners {'/'.join(corners)}")
    lids = [face[a][1] - face[b][1] for a, b in (("3.1", "3.3"), ("3.2", "3.4"))
            if a in face and b in face]
    if lids:
        out["IRISD0"] = (float(np.mean(lids)), "eyelids 3.1/3.3, 3.2/3.4")
    out.update({key: (float(value), "the marker set") for key, value in given.items()})
    for key, (value, how) in out.items():
        if not MIN_DISTANCE_M <= value <= MAX_DISTANCE_M:
            raise InputError(f"{key} measured on the neutral frames is {value * 1000:.1f} mm "
                             f"({how}): are left and right, or upper and lower, markers "
                             "swapped? (or give face_distances_m in the marker set)")
    return out
