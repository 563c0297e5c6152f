"""The laughter transcriber: a recording in, pseudo-phonemes a person can correct in Praat out.

:func:`transcribe` (audio -> :class:`~laughsynth.transcript.Transcript`) and
:func:`train_transcriber` (a corpus with transcripts -> a model directory); the method is in
``docs/transcriber.md`` and in the docstrings of the submodules, in the order they run:
:mod:`.analysis` (10 ms measurements), :mod:`.segmentation` (silence, intensity peaks),
:mod:`.features`, :mod:`.model` (Gaussian classes + HMM), :mod:`.decode` (Viterbi, bursts locked
to the peaks), :mod:`.laughter` (speech and music around the laugh made silence).
Names load lazily.
"""

from __future__ import annotations

from ..lazy import attach

_LAZY = {
    "transcribe": "transcribe",
    "transcribe_detailed": "transcribe",
    "read_and_transcribe": "transcribe",
    "Transcription": "transcribe",
    "AUTOMATIC_SOURCE": "transcribe",
    "train_transcriber": "training",
    "TranscriberReport": "training",
    "TranscriberModel": "model",
    "load_transcriber": "model",
    "read_model": "model",
    "save_model": "model",
    "default_transcriber_path": "model",
}

__all__ = sorted(_LAZY)


__getattr__, __dir__ = attach(__name__, _LAZY)
