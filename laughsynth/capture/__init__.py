"""Facial motion capture -> MPEG-4 FAPs: marker sets, gap filling, rigid head motion, FAPU.

Real facial capture comes as 3D marker trajectories (C3D, TRC, CSV: read by
:mod:`laughsynth.io.markers`), not as FAPs. This package turns them into the FAPs ``train``
learns from and the preview shows (``docs/capture.md`` documents every step):

* :mod:`~laughsynth.capture.markerset`: which marker is which MPEG-4 feature point
  (:class:`MarkerSet`, :func:`read_markerset`, :func:`default_markerset`, the check
  :func:`match_markers` naming every missing or unmapped marker);
* :mod:`~laughsynth.capture.gaps`: short gaps filled, long ones reported (:func:`fill_gaps`);
* :mod:`~laughsynth.capture.rigid`: the rigid head motion per frame (:func:`kabsch`);
* :mod:`~laughsynth.capture.neutral`: the neutral frames, the head frame, the FAPU;
* :mod:`~laughsynth.capture.retargeting`: the whole chain (:func:`retarget`,
  :func:`retarget_file`), giving a :class:`Retargeting` (``.write(path)`` writes a .fap);
* :mod:`~laughsynth.capture.corpus`: captures in a training corpus
  (:func:`corpus_marker_motion`).

Names load lazily, so ``import laughsynth.capture`` imports nothing heavy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import attach

_LAZY = {
    "MarkerSet": "markerset",
    "MarkerMatch": "markerset",
    "read_markerset": "markerset",
    "default_markerset": "markerset",
    "naming_markerset": "markerset",
    "match_markers": "markerset",
    "GapReport": "gaps",
    "fill_gaps": "gaps",
    "lowpass": "gaps",
    "kabsch": "rigid",
    "euler_zyx": "rigid",
    "Retargeting": "result",
    "retarget": "retargeting",
    "retarget_file": "retargeting",
    "corpus_marker_motion": "corpus",
    "FAP_DEFINITIONS": "points",
}

__all__ = [
    "FAP_DEFINITIONS", "GapReport", "MarkerMatch", "MarkerSet", "Retargeting",
    "corpus_marker_motion", "default_markerset", "euler_zyx", "fill_gaps", "kabsch", "lowpass",
    "match_markers", "naming_markerset", "read_markerset", "retarget", "retarget_file",
]

if TYPE_CHECKING:
    from .corpus import corpus_marker_motion
    from .gaps import GapReport, fill_gaps, lowpass
    from .markerset import (
        MarkerMatch,
        MarkerSet,
        default_markerset,
        match_markers,
        naming_markerset,
        read_markerset,
    )
    from .points import FAP_DEFINITIONS
    from .result import Retargeting
    from .retargeting import retarget, retarget_file
    from .rigid import euler_zyx, kabsch


__getattr__, __dir__ = attach(__name__, _LAZY)
