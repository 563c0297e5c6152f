"""The pseudo-phoneme transcript of one laugh: what every modality is synchronized on."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .phonemes import PHONEME_INDEX

#: A transcript may differ from its audio by this much and still be padded or trimmed
#: (the larger of the two); anything larger means it belongs to another recording.
LENGTH_TOLERANCE_S = 0.5
LENGTH_TOLERANCE_FRACTION = 0.10


@dataclass(frozen=True)
class Segment:
    """One pseudo-phoneme: ``start``/``end`` in seconds, ``phoneme`` one of the 14 class names."""

    start: float
    end: float
    phoneme: str
    inhaled: bool = False
    label: str = ""  # the label as written in the source file

    @property
    def duration(self) -> float:
        """Duration in seconds."""
        return self.end - self.start


@dataclass(frozen=True)
class Transcript:
    """A validated sequence of contiguous segments starting at 0 s.

    Build it with :meth:`from_segments`, which sorts nothing silently: it checks order, overlap
    and durations and fills gaps (and the start, if the first segment starts after 0) with ``sil``.
    """

    segments: tuple[Segment, ...]
    source: str = ""

    @classmethod
    def from_segments(cls, segments, source: object = "", gap_tolerance_s: float = 1e-4):
        """Validate and build a transcript.

        Parameters
        ----------
        segments : iterable of Segment
        source : path-like
            The file the segments come from (named in errors).
        gap_tolerance_s : float
            Gaps or overlaps up to this size (seconds) are rounding and are closed silently.
        """
        src = str(source)
        segs = list(segments)
        if not segs:
            raise InputError("transcript holds no segments", src or None)
        out: list[Segment] = []
        cursor = 0.0
        for i, seg in enumerate(segs):
            if seg.phoneme not in PHONEME_INDEX:
                raise InputError(f"segment {i + 1} has unknown class {seg.phoneme!r}", src or None)
            if not (math.isfinite(seg.start) and math.isfinite(seg.end)):
                raise InputError(f"segment {i + 1} has a non-finite time", src or None)
            if seg.start < -gap_tolerance_s:
                raise InputError(
                    f"segment {i + 1} starts before 0 s ({seg.start:g} s)", src or None
                )
            if seg.end - seg.start <= 0:
                raise InputError(
                    f"segment {i + 1} ({seg.label or seg.phoneme!r}) has non-positive duration "
                    f"({seg.start:g}..{seg.end:g} s)",
                    src or None,
                )
            if seg.start < cursor - gap_tolerance_s:
                raise InputError(
                    f"segment {i + 1} ({seg.label or seg.phoneme!r}) at {seg.start:g} s overlaps "
                    f"or precedes the previous one ending at {cursor:g} s "
                    "(not sorted or overlapping)",
                    src or None,
                )
            start = seg.start
            if start > cursor + gap_tolerance_s:
                out.append(Segment(cursor, start, "sil", False, ""))
            else:
                start = cursor
            if (type(seg) is Segment and type(seg.inhaled) is bool and start == seg.start
                    and start != 0.0):
                # already the segment it would become: kept, not built again (most are, and
                # building a frozen dataclass is most of this loop's time); a zero start is
                # rebuilt, as 0.0 == -0.0
                out.append(seg)
            else:
                out.append(Segment(start, seg.end, seg.phoneme, bool(seg.inhaled), seg.label))
            cursor = seg.end
        return cls(tuple(out), src)

    # -- views ----------------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """End of the last segment, seconds."""
        return self.segments[-1].end

    @property
    def starts(self) -> np.ndarray:
        return np.array([s.start for s in self.segments])

    @property
    def ends(self) -> np.ndarray:
        return np.array([s.end for s in self.segments])

    @property
    def phonemes(self) -> tuple[str, ...]:
        return tuple(s.phoneme for s in self.segments)

    def __len__(self) -> int:
        return len(self.segments)

    def frame_classes(self, fps: float, n_frames: int) -> np.ndarray:
        """The 1-based class index of every frame (frame k at t = k / fps); ``sil`` past the end."""
        times = np.arange(n_frames) / fps
        idx = np.searchsorted(self.ends, times, side="right")
        classes = np.array([PHONEME_INDEX[p] for p in self.phonemes] + [PHONEME_INDEX["sil"]])
        return classes[np.minimum(idx, len(self.segments))]

    def fit_to_duration(self, duration_s: float) -> Transcript:
        """Pad with ``sil`` or trim so the transcript lasts ``duration_s`` seconds.

        A mismatch up to max(0.5 s, 10 % of the audio) is fixed with a :class:`UserWarning`;
        a larger one raises :class:`InputError` (the transcript belongs to another recording).
        """
        diff = self.duration - duration_s
        tolerance = max(LENGTH_TOLERANCE_S, LENGTH_TOLERANCE_FRACTION * duration_s)
        if abs(diff) < 1e-3:
            return self
        if abs(diff) > tolerance:
            raise InputError(
                f"transcript lasts {self.duration:.3f} s but the audio {duration_s:.3f} s "
                f"(more than {tolerance:.2f} s apart: is it another recording's transcript?)",
                self.source or None,
            )
        segs = list(self.segments)
        if diff < 0:
            if segs[-1].phoneme == "sil":
                last = segs.pop()
                segs.append(Segment(last.start, duration_s, "sil", False, last.label))
            else:
                segs.append(Segment(self.duration, duration_s, "sil", False, ""))
            message = f"transcript {self.duration:.3f} s is shorter than the audio: padded with sil"
        else:
            kept = [s for s in segs if s.start < duration_s - 1e-6]
            last = kept.pop()
            kept.append(Segment(last.start, duration_s, last.phoneme, last.inhaled, last.label))
            segs = kept
            message = f"transcript {self.duration:.3f} s is longer than the audio: trimmed"
        warnings.warn(f"{self.source}: {message} to {duration_s:.3f} s", UserWarning, stacklevel=2)
        return Transcript(tuple(segs), self.source)
