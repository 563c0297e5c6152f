"""Marker captures in a training corpus: retargeted on the fly, as ``train`` reads them.

A laugh whose motion is ``NAME.c3d``, ``NAME.trc`` or ``NAME.markers.csv`` (``.markers.tsv``)
instead of ``NAME.fap`` is retargeted when the corpus is loaded
(:func:`laughsynth.io.corpus.load_corpus` calls :func:`corpus_marker_motion`). The marker set is
the corpus directory's ``markerset.json`` when there is one (its ``neutral_frame`` and
``lowpass_hz`` then apply to every laugh), else the markers' own names or the default layout.
The neutral frames are searched in the transcript's leading silence (the quiet frames before the
laugh). The corpus loader's checks then apply to the result as to a ``.fap`` (motion tolerance,
lip/jaw FAPs); a capture that cannot be retargeted skips that laugh, with the reason.
"""

from __future__ import annotations

from pathlib import Path

from .markerset import read_markerset
from .retargeting import retarget_file

#: The corpus directory's marker set, when it has one.
CORPUS_MARKERSET = "markerset.json"


def corpus_marker_motion(path, transcript):
    """Retarget one corpus capture.

    Returns
    -------
    animation : AnimationFile
        The FAPs at the capture's frame rate.
    notes : list of str
        At most one line (gaps filled, FAPs left out, warnings) for the training report.
    files : list of Path
        Other files read (the corpus marker set), for the corpus digest.
    """
    path = Path(path)
    set_path = path.parent / CORPUS_MARKERSET
    markerset = read_markerset(set_path) if set_path.is_file() else None
    result = retarget_file(path, markerset, transcript=transcript)
    note = result.corpus_note()
    return result.animation_file(), [note] if note else [], [set_path] if markerset else []
