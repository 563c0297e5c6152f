"""What retargeting a capture gives: the FAPs it measured, what it left out and why, as a .fap."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..io.mpeg4 import INT32_MAX, AnimationFile, write_animation_file
from ..parameters import (
    BROW_FAPS,
    CHEEK_FAPS,
    EYELID_FAPS,
    FAP_MASK_TOKENS,
    HEAD_FAPS,
    LIP_JAW_FAPS,
)
from ..validation import check_fps, check_path
from .points import FAPU_OF_DISTANCE, FAPU_PER_DISTANCE

#: The FAP groups a retargeting reports its coverage of (as ``train`` does).
GROUPS: dict[str, tuple[int, ...]] = {
    "lips/jaw": LIP_JAW_FAPS, "head": HEAD_FAPS, "brows": BROW_FAPS, "eyelids": EYELID_FAPS,
    "cheeks": CHEEK_FAPS,
}


def _id_ranges(ids) -> str:
    """``[4, 5, 6, 8]`` -> ``"4-6, 8"``."""
    ids = sorted(ids)
    parts, start = [], None
    for k, ident in enumerate(ids):
        if start is None:
            start = ident
        if k + 1 == len(ids) or ids[k + 1] != ident + 1:
            parts.append(str(start) if start == ident else f"{start}-{ident}")
            start = None
    return ", ".join(parts)


@dataclass
class Retargeting:
    """The FAPs measured on one capture.

    Attributes
    ----------
    fps : float
        Frames per second (the capture's unless resampled).
    ids : tuple of int
        The FAPs measured (masked in every frame), ascending.
    values : ndarray, shape (n_frames, len(ids))
        FAPU counts; head FAPs 48-50 in 1e-5 rad. Frame k at k / fps.
    left_out : dict of int -> str
        FAP -> why it was not measured (it stays unmasked).
    distances_m : dict of str -> (float, str)
        ES0, ENS0, MNS0, MW0, IRISD0 (metres) and how each was found.
    neutral : (int, int)
        First and last neutral frame (capture frames).
    head_rms_m : float
        Median over the frames of the head markers' RMS distance from one rigid motion, metres.
    notes : list of str
        What the marker check and the gap filling found, one line each.
    warnings : list of str
        What may be wrong with the capture or the marker set (the face looks backwards, the
        head markers are not rigid, the up axis is far from the face's), one line each.
    """

    name: str
    fps: float
    ids: tuple[int, ...]
    values: np.ndarray
    left_out: dict = field(default_factory=dict)
    distances_m: dict = field(default_factory=dict)
    neutral: tuple[int, int] = (0, 0)
    neutral_how: str = ""
    up: str = "+z"
    head_rms_m: float = float("nan")
    notes: list = field(default_factory=list)
    source: Path | None = None
    capture_fps: float | None = None
    n_gaps_filled: int = 0
    warnings: list = field(default_factory=list)

    @property
    def n_frames(self) -> int:
        return self.values.shape[0]

    @property
    def duration_s(self) -> float:
        return self.n_frames / self.fps

    @property
    def fapu_m(self) -> dict[str, float]:
        """Metres per FAPU (``{"MNS": ..., ...}``) of the distances known."""
        return {FAPU_OF_DISTANCE[k]: v / FAPU_PER_DISTANCE for k, (v, _) in
                self.distances_m.items()}

    def column(self, fap: int) -> np.ndarray:
        """The values of one measured FAP over the frames."""
        return self.values[:, self.ids.index(int(fap))]

    def coverage(self) -> dict[str, tuple[int, int]]:
        """Group -> (FAPs measured, FAPs in the group)."""
        measured = set(self.ids)
        return {g: (len(measured & set(ids)), len(ids)) for g, ids in GROUPS.items()}

    def animation_file(self) -> AnimationFile:
        """The FAPs as a parsed .fap (integers, every measured FAP masked in every frame)."""
        masks = np.zeros((self.n_frames, FAP_MASK_TOKENS), dtype=bool)
        values = np.zeros((self.n_frames, FAP_MASK_TOKENS), dtype=np.int64)
        columns = [i - 1 for i in self.ids]
        masks[:, columns] = True
        values[:, columns] = np.clip(np.rint(self.values), -INT32_MAX, INT32_MAX)
        return AnimationFile("fap", self.name, self.fps, masks, values)

    def resampled(self, fps: float) -> Retargeting:
        """The FAPs linearly interpolated onto frames k / ``fps`` within the capture's span."""
        fps = check_fps(fps, "--fps")
        last_s = (self.n_frames - 1) / self.fps
        n = int(math.floor(last_s * fps + 1e-9)) + 1
        t = np.arange(n) / fps
        source_t = np.arange(self.n_frames) / self.fps
        values = np.column_stack([np.interp(t, source_t, self.values[:, c])
                                  for c in range(self.values.shape[1])]) if self.ids \
            else np.zeros((n, 0))
        return replace(self, fps=fps, values=values, capture_fps=self.capture_fps or self.fps)

    def left_out_lines(self) -> list[str]:
        """The FAPs left out, grouped by reason."""
        by_reason: dict[str, list[int]] = {}
        for fap, reason in sorted(self.left_out.items()):
            by_reason.setdefault(reason, []).append(fap)
        return [f"FAP{'s' if len(faps) > 1 else ''} {_id_ranges(faps)} left out: {reason}"
                for reason, faps in by_reason.items()]

    def summary(self) -> str:
        """Several lines: frames, coverage, neutral, FAPU, notes, what was left out."""
        coverage = ", ".join(f"{g} {m}/{n}" for g, (m, n) in self.coverage().items())
        rate = (f"{self.fps:g} fps (resampled from the capture's {self.capture_fps:g})"
                if self.capture_fps else f"{self.fps:g} fps")
        lines = [f"{self.n_frames} frames at {rate}; FAPs measured: {coverage}",
                 f"neutral: frames {self.neutral[0]}-{self.neutral[1]} of the capture "
                 f"({self.neutral_how}); up: the lab's {self.up}; head markers fit one rigid "
                 f"motion within {self.head_rms_m * 1000:.2f} mm RMS (median)",
                 "face distances: " + ", ".join(f"{k} {v * 1000:.1f} mm ({how})" for k, (v, how)
                                                in self.distances_m.items())]
        return "\n".join(lines + self.notes + self.warnings + self.left_out_lines())

    def corpus_note(self) -> str | None:
        """One line for a training report: the gaps filled, what was left out and the
        warnings; None when there is nothing to say."""
        parts = []
        if self.n_gaps_filled:
            parts.append(f"{self.n_gaps_filled} short gap(s) filled")
        parts += self.left_out_lines() + self.warnings
        if not parts:
            return None
        where = self.source.name if self.source is not None else self.name
        return f"{self.name}: {where} retargeted: " + "; ".join(parts)

    def write(self, path) -> Path:
        """Write the FAPs as a .fap (written whole or not at all; a neutral last frame is
        appended when the capture does not end at rest).

        Raises
        ------
        InputError
            No FAP was measured, or the frame rate is over what a .fap header may say (resample
            first, :meth:`resampled`).
        """
        from ..errors import InputError
        from ..io.atomic import atomic_paths
        from ..io.mpeg4 import MAX_HEADER_FPS

        path = check_path(path, "output .fap")
        where = self.source or path
        if not self.ids:
            raise InputError("no FAP could be measured: " + "; ".join(self.left_out_lines()[:3]),
                             where)
        if self.fps > MAX_HEADER_FPS:
            raise InputError(f"the capture runs at {self.fps:g} fps, more than a .fap header may "
                             f"say ({MAX_HEADER_FPS:g}): resample it (--fps)", where)
        with atomic_paths([path]) as (temp,):
            write_animation_file(temp, "fap", self.name, self.fps, self.ids, self.values)
        return path
