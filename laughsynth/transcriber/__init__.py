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

import importlib

_LAZY = {
    "transcribe": "transcribe",
    "transcribe_detailed": "transcribe",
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


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
