"""SYNTHETIC data with known truth, in the style of scikit-learn's ``sklearn.datasets.make_*``.

Nothing here was recorded from a person. The generators make what the project cannot ship
real data for, each with the truth it was made from:

* :mod:`~laughsynth.synthetic.plan` and :mod:`~laughsynth.synthetic.voice`: laughter audio from
  a source-filter model, with its exact pseudo-phoneme transcript (:func:`plan_laugh`,
  :func:`synthesize`, :func:`make_laugh`, :func:`write_laugh`, :func:`voices`);
* :mod:`~laughsynth.synthetic.face`: FACS-based face motion driven by a laugh's audio and plan
  (:func:`face_motion`);
* :mod:`~laughsynth.synthetic.corpus`: the bundled example laugh (:func:`make_example`) and the
  bootstrap training corpus (:func:`make_bootstrap_corpus`);
* :mod:`~laughsynth.synthetic.markers`: shoulder-marker videos with known harmonics, to check
  ``laughsynth analyze`` (:func:`make_marker_videos`; needs the ``analysis`` extra).

The recipe of the shipped default model, which trains on the bootstrap corpus, sits above both
this package and training, in :mod:`laughsynth.default_model`.

Every generator takes a seed: the same seed gives the same samples, frames and files. Names load
lazily, so ``import laughsynth.synthetic`` imports nothing heavy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import attach

_LAZY = {
    "BOUT_KINDS": "plan",
    "LaughPlan": "plan",
    "PlannedSegment": "plan",
    "plan_laugh": "plan",
    "planned_f0_hz": "plan",
    "to_segments": "plan",
    "lab_text": "plan",
    "Voice": "voice",
    "voices": "voice",
    "synthesize": "voice",
    "make_laugh": "voice",
    "write_laugh": "voice",
    "face_motion": "face",
    "FACE_FAPS": "face",
    "LaughSpec": "corpus",
    "laugh_specs": "corpus",
    "make_bootstrap_corpus": "corpus",
    "make_example": "corpus",
    "make_marker_videos": "markers",
}

__all__ = [
    "BOUT_KINDS", "FACE_FAPS", "LaughPlan", "LaughSpec", "PlannedSegment", "Voice",
    "face_motion", "lab_text", "laugh_specs", "make_bootstrap_corpus",
    "make_example", "make_laugh", "make_marker_videos", "plan_laugh", "planned_f0_hz",
    "synthesize", "to_segments", "voices", "write_laugh",
]

if TYPE_CHECKING:  # what editors and type checkers see; at run time the names load on first use
    from .corpus import LaughSpec, laugh_specs, make_bootstrap_corpus, make_example
    from .face import FACE_FAPS, face_motion
    from .markers import make_marker_videos
    from .plan import (
        BOUT_KINDS,
        LaughPlan,
        PlannedSegment,
        lab_text,
        plan_laugh,
        planned_f0_hz,
        to_segments,
    )
    from .voice import Voice, make_laugh, synthesize, voices, write_laugh


__getattr__, __dir__ = attach(__name__, _LAZY)
