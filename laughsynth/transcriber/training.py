"""Train a transcriber on any corpus of recordings with transcripts (``train-transcriber``).

A corpus is a directory of laughs ``NAME.wav`` (``.flac``, ``.ogg``, ``.mp3``) each with one
transcript ``NAME.TextGrid`` / ``.lab`` / ``.json`` (the render corpus's layout; ``.fap`` files
are ignored). Every 10 ms frame takes the state of the segment that holds it (its class and,
from a TextGrid's airflow tier, its inhalation flag). Whole laughs are held out (a seeded share,
or the names given, e.g. the default face model's held-out split), the model is fitted on the
rest and scored on them (frame accuracy over the 14 classes), and then saved: the held-out laughs
never train the model that is written, so the benchmark can still use them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.corpus import AUDIO_SUFFIXES, TRANSCRIPT_SUFFIXES
from ..transcript import Transcript
from ..validation import check_number, check_path, check_seed
from .analysis import STEP_S
from .model import TranscriberModel, fit_model, save_model, split_state, state_name


@dataclass(frozen=True, eq=False)
class LabelledLaugh:
    """One corpus laugh: its feature vectors and the true state of every frame."""

    name: str
    features: np.ndarray
    states: tuple[str, ...]
    transcript: Transcript
    duration_s: float


@dataclass
class TranscriberReport:
    """What training measured on the held-out laughs."""

    trained_on: list = field(default_factory=list)
    held_out: list = field(default_factory=list)
    frame_accuracy: float | None = None   # 14 classes, held-out frames
    airflow_accuracy: float | None = None  # exhaled / inhaled on non-silent held-out frames

    def text(self) -> str:
        lines = [f"trained on {len(self.trained_on)} laughs; held out {len(self.held_out)}"
                 + (f": {', '.join(self.held_out)}" if self.held_out else "")]
        if self.frame_accuracy is not None:
            lines.append(f"held-out frame accuracy (14 classes) {self.frame_accuracy:.3f}, "
                         f"airflow {self.airflow_accuracy:.3f}")
        return "\n".join(lines)


def frame_states(transcript: Transcript, n_frames: int, step_s: float = STEP_S) -> tuple:
    """The state (class and airflow) of every frame k at k * step_s seconds."""
    times = np.arange(n_frames) * step_s
    index = np.minimum(np.searchsorted(transcript.ends, times, side="right"),
                       len(transcript) - 1)
    names = [state_name(s.phoneme, s.inhaled) for s in transcript.segments]
    return tuple(names[i] for i in index)


def labelled_laugh(name: str, audio, transcript, *, tier=None,
                   unknown_labels: str = "error") -> LabelledLaugh:
    """Features and true states of one laugh (audio path or samples, transcript path or one)."""
    from ..frontend import transcript_for
    from .transcribe import analyze_for_transcription, prepared

    samples16, duration, _ = prepared(audio)
    script = transcript_for(transcript, tier=tier, unknown_labels=unknown_labels)
    script = script.fit_to_duration(duration)
    _frames, _landmarks, features = analyze_for_transcription(samples16)
    return LabelledLaugh(name, features, frame_states(script, features.shape[0]), script,
                         duration)


def corpus_pairs(directory) -> list[tuple[str, Path, Path]]:
    """(name, audio, transcript) of every laugh of a corpus directory, sorted by name."""
    directory = check_path(directory, "corpus")
    if not directory.is_dir():
        raise InputError("corpus directory not found", directory)
    files: dict[str, dict[str, list[Path]]] = {}
    for path in sorted(directory.iterdir()):
        if path.name.startswith(".") or not path.is_file():
            continue
        suffix = path.suffix.lower()
        kind = "audio" if suffix in AUDIO_SUFFIXES else \
            "transcript" if suffix in TRANSCRIPT_SUFFIXES else None
        if kind:
            files.setdefault(path.stem, {}).setdefault(kind, []).append(path)
    pairs = []
    for name, kinds in sorted(files.items()):
        for kind in ("audio", "transcript"):
            if len(kinds.get(kind, [])) > 1:
                raise InputError(f"laugh {name!r} has {len(kinds[kind])} {kind} files "
                                 f"({', '.join(p.name for p in kinds[kind])}); keep one",
                                 directory)
        if "audio" in kinds and "transcript" in kinds:
            pairs.append((name, kinds["audio"][0], kinds["transcript"][0]))
    if not pairs:
        raise InputError("holds no laugh with both audio and a transcript", directory)
    return pairs


def _held_out_names(names: list[str], held_out, fraction: float, seed: int) -> list[str]:
    if held_out is not None:
        chosen = [n for n in names if n in set(held_out)]
        return chosen
    if len(names) < 2 or fraction == 0:
        return []
    count = max(1, int(round(fraction * len(names))))
    rng = np.random.default_rng(seed)
    return sorted(rng.choice(names, size=count, replace=False).tolist())


def held_out_accuracy(model: TranscriberModel, laughs: list[LabelledLaugh]) -> tuple:
    """(class accuracy, airflow accuracy) of the frame-wise Viterbi path on ``laughs``."""
    from .decode import decode_states

    correct = total = flow_correct = flow_total = 0
    for laugh in laughs:
        sound = np.ones(laugh.features.shape[0], dtype=bool)
        path = decode_states(model, laugh.features, sound)
        found = [split_state(model.states[i]) for i in path]
        truth = [split_state(s) for s in laugh.states]
        correct += sum(f[0] == t[0] for f, t in zip(found, truth))
        total += len(truth)
        voiced = [(f, t) for f, t in zip(found, truth) if t[0] != "sil"]
        flow_correct += sum(f[1] == t[1] for f, t in voiced)
        flow_total += len(voiced)
    return correct / max(total, 1), flow_correct / max(flow_total, 1)


def train_transcriber(corpus_dir, output_dir, *, seed: int = 0, held_out_fraction: float = 0.2,
                      held_out=None, tier=None, unknown_labels: str = "error",
                      description: str = "") -> TranscriberReport:
    """Fit a transcriber on a corpus and write it to ``output_dir``.

    Parameters
    ----------
    corpus_dir : path-like
        Laughs with audio and one transcript each (see the module docstring).
    output_dir : path-like
        Model directory to write (empty, absent, or a transcriber model to replace).
    seed : int
        Chooses the held-out laughs when ``held_out`` is None.
    held_out_fraction : float in [0, 0.5]
        Share of laughs held out (at least one of two or more) when ``held_out`` is None.
    held_out : iterable of str, optional
        The names of the laughs to hold out (those the corpus has).
    tier, unknown_labels
        Transcript reading options.
    description : str
        Stored in the model's provenance.

    Returns
    -------
    TranscriberReport
    """
    seed = check_seed(seed)
    fraction = check_number(held_out_fraction, "held-out fraction", low=0.0, high=0.5)
    pairs = corpus_pairs(corpus_dir)
    names = [name for name, _, _ in pairs]
    test_names = set(_held_out_names(names, held_out, fraction, seed))
    laughs = [labelled_laugh(name, audio, script, tier=tier, unknown_labels=unknown_labels)
              for name, audio, script in pairs]
    train = [laugh for laugh in laughs if laugh.name not in test_names]
    test = [laugh for laugh in laughs if laugh.name in test_names]
    if not train:
        raise InputError("every laugh is held out: nothing left to train on", corpus_dir)
    report = TranscriberReport(trained_on=[laugh.name for laugh in train],
                               held_out=[laugh.name for laugh in test])
    provenance = {"corpus": Path(str(corpus_dir)).name, "description": description,
                  "seed": seed, "held_out": report.held_out,
                  "n_training_laughs": len(train)}
    model = fit_model([laugh.features for laugh in train], [laugh.states for laugh in train],
                      provenance)
    if test:
        report.frame_accuracy, report.airflow_accuracy = held_out_accuracy(model, test)
        model.provenance["held_out_frame_accuracy"] = round(report.frame_accuracy, 4)
        model.provenance["held_out_airflow_accuracy"] = round(report.airflow_accuracy, 4)
    save_model(model, output_dir)
    return report
