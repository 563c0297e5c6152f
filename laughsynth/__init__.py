"""laughsynth: whole-body laughter animation in sync with a laugh's audio.

>>> import laughsynth
>>> anim = laughsynth.render("laugh.wav", "laugh.lab")      # doctest: +SKIP
>>> anim.save("out/laugh")                                  # doctest: +SKIP

Submodules load lazily, so ``import laughsynth`` stays cheap.
"""

from __future__ import annotations

import importlib

from .errors import InputError

__version__ = "0.1.0"

_LAZY = {
    "render": ("laughsynth.pipeline", "render"),
    "laugh": ("laughsynth.ondemand", "laugh"),
    "realize_bml": ("laughsynth.bml", "realize_bml"),
    "LiveLaugh": ("laughsynth.live", "LiveLaugh"),
    "LiveFrame": ("laughsynth.live", "LiveFrame"),
    "Animation": ("laughsynth.timeline", "Animation"),
    "Track": ("laughsynth.timeline", "Track"),
    "Transcript": ("laughsynth.transcript", "Transcript"),
    "Segment": ("laughsynth.transcript", "Segment"),
    "read_transcript": ("laughsynth.io.transcripts", "read_transcript"),
    "load_audio": ("laughsynth.io.audio", "load_audio"),
    "extract_prosody": ("laughsynth.prosody", "extract_prosody"),
    "analyze_laugh": ("laughsynth.frontend", "analyze_laugh"),
    "train": ("laughsynth.training", "train"),
    "transcribe": ("laughsynth.transcriber.transcribe", "transcribe"),
    "train_transcriber": ("laughsynth.transcriber.training", "train_transcriber"),
    "RenderInfo": ("laughsynth.timeline", "RenderInfo"),
    "AnimationFile": ("laughsynth.io.mpeg4", "AnimationFile"),
    "Prosody": ("laughsynth.prosody", "Prosody"),
    "load_model": ("laughsynth.bundle", "load_model"),
    "ModelBundle": ("laughsynth.bundle", "ModelBundle"),
    "read_fap": ("laughsynth.io.mpeg4", "read_fap"),
    "read_bap": ("laughsynth.io.mpeg4", "read_bap"),
    "burst_rate_hz": ("laughsynth.bursts", "burst_rate_hz"),
    "estimate_intensity": ("laughsynth.bursts", "estimate_intensity"),
}

__all__ = ["InputError", "__version__", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'laughsynth' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
