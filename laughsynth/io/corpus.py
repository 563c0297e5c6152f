"""A training corpus: a directory of laughs sharing a base name per laugh.

Each laugh ``NAME`` is ``NAME.wav`` (or ``.flac``/``.ogg``/``.mp3``), a transcript
``NAME.lab`` / ``NAME.TextGrid`` / ``NAME.json``, the captured face motion ``NAME.fap`` and,
optionally, ``NAME.bap`` — the formats ``laughsynth render`` writes. The loader checks every
file (the audio is decoded whole) and reports each laugh it skipped and why; one bad file skips
that laugh only, never the corpus.

Motion files are read leniently (``read_fap(..., strict=False)``): captured motion from other
tools may have CRLF line endings, blank lines, runs of spaces and a last frame away from 0; the
structure (header, token counts, integers, frame numbers) is still checked. A laugh whose
``.fap`` never masks any of the 23 lip/jaw FAPs is skipped: it carries no mouth motion.

The motion may instead be a marker capture, ``NAME.c3d``, ``NAME.trc`` or ``NAME.markers.csv``
(``.markers.tsv``), when the caller gives ``marker_motion``, the function that retargets it
(``train`` passes :func:`laughsynth.capture.corpus_marker_motion`); the result is checked as a
``.fap`` is. A laugh with both a ``.fap`` and a capture uses the ``.fap`` (with a note).

Motion that lasts a little longer or shorter than its audio (within :data:`MOTION_TOLERANCE_S`
or :data:`MOTION_TOLERANCE_FRACTION` of the audio, whichever is larger) is trimmed or padded to
the audio's frames: frame k at k / fps for every k / fps <= the audio's duration, the renderer's
grid. Padding frames mask nothing, so every parameter holds its last value. The project's own
renders last the audio plus the 0.5 s return to neutral, so they are trimmed. Beyond the
tolerance the laugh is skipped (the motion belongs to another take).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..parameters import LIP_JAW_FAPS
from ..validation import check_path

AUDIO_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3")
TRANSCRIPT_SUFFIXES = (".lab", ".textgrid", ".json")
#: Marker captures a laugh's motion may be instead of a .fap (retargeted by ``marker_motion``).
MARKER_SUFFIXES = (".c3d", ".trc", ".markers.csv", ".markers.tsv")
#: Motion may differ from its audio's duration by this much, seconds, or by
#: :data:`MOTION_TOLERANCE_FRACTION` of the audio's duration, whichever is larger (a render's
#: 0.5 s return to neutral and a frame fit in it).
MOTION_TOLERANCE_S = 1.0
#: See :data:`MOTION_TOLERANCE_S`.
MOTION_TOLERANCE_FRACTION = 0.10


def motion_tolerance_s(audio_duration_s: float) -> float:
    """How much longer or shorter than ``audio_duration_s`` seconds motion may last, seconds."""
    return max(MOTION_TOLERANCE_S, MOTION_TOLERANCE_FRACTION * audio_duration_s)


@dataclass
class Recording:
    """One laugh of a corpus: parsed transcript and motion, and the files they came from.

    Attributes
    ----------
    duration_s : float
        Duration of the audio (seconds), from its decoded samples.
    fap, bap : AnimationFile
        The motion, trimmed or padded to the audio's frames at the file's own frame rate.
    transcript_path, fap_path, bap_path : Path or None
        The files read for ``transcript``, ``fap`` and ``bap`` (``bap_path`` None without a
        ``.bap``); ``fap_path`` is the marker capture when ``fap`` was retargeted from one.
    other_paths : tuple of Path
        Other files the motion was read with (a corpus marker set).
    motion_adjusted_s : float
        Seconds the ``.fap`` as read was padded (> 0) or trimmed (< 0) to last the audio; 0.0
        when it already did.
    """

    name: str
    audio_path: Path
    transcript: object  # laughsynth.transcript.Transcript, fitted to the audio's duration
    fap: object  # laughsynth.io.mpeg4.AnimationFile
    bap: object | None
    duration_s: float
    transcript_path: Path | None = None
    fap_path: Path | None = None
    bap_path: Path | None = None
    motion_adjusted_s: float = 0.0
    other_paths: tuple = ()

    @property
    def files(self) -> list[Path]:
        """Every file this laugh was read from (audio, transcript, motion)."""
        return [p for p in (self.audio_path, self.transcript_path, self.fap_path, self.bap_path,
                            *self.other_paths) if p is not None]


@dataclass
class Corpus:
    """The laughs that passed every check, the ones skipped with their reasons, and notes.

    Attributes
    ----------
    skipped : list of (str, str)
        Laugh name and the one-line reason it was left out.
    notes : list of str
        One line per laugh whose motion was trimmed or padded by more than one frame, e.g.
        ``"laugh3: laugh3.fap lasts 3.64 s, the audio 3.10 s: trimmed by 0.52 s"``.
    """

    directory: Path
    recordings: list[Recording] = field(default_factory=list)
    skipped: list[tuple[str, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.recordings)


def _one(paths: list[Path], what: str, name: str) -> Path:
    if not paths:
        raise InputError(f"no {what} file")
    if len(paths) > 1:
        raise InputError(f"several {what} files ({', '.join(p.name for p in paths)})")
    return paths[0]


def fit_motion(animation, duration_s: float, path: Path):
    """``animation`` trimmed or padded to the frames of ``duration_s`` seconds of audio.

    Returns
    -------
    animation : AnimationFile
        ``floor(duration_s * fps) + 1`` frames (frame k at k / fps); padding frames mask
        nothing, so a player holds every parameter at its last value.
    adjusted_s : float
        Seconds added (> 0) or removed (< 0).

    Raises
    ------
    InputError
        The motion's duration differs from the audio's by more than
        :func:`motion_tolerance_s`.
    """
    motion_s = animation.duration_s
    tolerance = motion_tolerance_s(duration_s)
    if abs(motion_s - duration_s) > tolerance:
        raise InputError(f"{path.name}: motion lasts {motion_s:.2f} s, audio {duration_s:.2f} s "
                         f"(they may differ by {tolerance:.2f} s)")
    n_frames = math.floor(duration_s * animation.fps + 1e-9) + 1
    adjusted_s = (n_frames - animation.n_frames) / animation.fps
    return animation.with_frames(n_frames), adjusted_s


def _adjustment_note(name: str, path: Path, motion_s: float, duration_s: float,
                     adjusted_s: float) -> str:
    how = (f"trimmed by {-adjusted_s:.2f} s" if adjusted_s < 0
           else f"padded by {adjusted_s:.2f} s (holding the last values)")
    return f"{name}: {path.name} lasts {motion_s:.2f} s, the audio {duration_s:.2f} s: {how}"


def _is_capture(path: Path) -> bool:
    return path.name.lower().endswith(MARKER_SUFFIXES)


def _laugh_name(path: Path) -> str:
    """``NAME`` of ``NAME.wav``, ``NAME.fap``, ``NAME.markers.csv``, ..."""
    lowered = path.name.lower()
    for suffix in (".markers.csv", ".markers.tsv"):
        if lowered.endswith(suffix):
            return path.name[:-len(suffix)]
    return path.stem


def _motion_file(files: list[Path], name: str, notes: list[str]) -> Path:
    """The .fap, else the one marker capture, of one laugh."""
    faps = [p for p in files if p.suffix.lower() == ".fap"]
    captures = [p for p in files if _is_capture(p)]
    if faps and captures:
        notes.append(f"{name}: {faps[0].name} used, "
                     f"{', '.join(p.name for p in captures)} not retargeted")
    if faps or not captures:
        return _one(faps, "motion (.fap)", name)
    return _one(captures, "marker capture", name)


def _laugh_files(files: list[Path], name: str, notes: list[str]):
    """The audio, transcript, motion (.fap or a capture) and optional .bap of one laugh."""
    audio = _one([p for p in files if p.suffix.lower() in AUDIO_SUFFIXES], "audio", name)
    script = _one([p for p in files if p.suffix.lower() in TRANSCRIPT_SUFFIXES], "transcript",
                  name)
    fap = _motion_file(files, name, notes)
    baps = [p for p in files if p.suffix.lower() == ".bap"]
    if len(baps) > 1:
        raise InputError(f"several .bap files ({', '.join(p.name for p in baps)})")
    return audio, script, fap, (baps[0] if baps else None)


def _load_laugh(name: str, files: list[Path], tier, unknown_labels: str, notes: list[str],
                marker_motion=None, audio_out: list | None = None) -> Recording:
    """One laugh, every file read and checked; InputError (one line) for the first problem.

    ``audio_out``, when given, receives the decoded audio, ``(samples, sample_rate)`` as
    :func:`~laughsynth.io.audio.load_audio` gives them, once the laugh is kept."""
    from .audio import load_audio
    from .mpeg4 import read_bap, read_fap
    from .transcripts import read_transcript

    laugh_notes: list[str] = []
    audio, script_path, fap_path, bap_path = _laugh_files(files, name, laugh_notes)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # clipping and transcript fitting: said at render time
        samples, rate = load_audio(audio)
        duration = samples.size / rate
        if audio_out is None:
            del samples
        script = read_transcript(script_path, tier=tier, unknown=unknown_labels)
        script = script.fit_to_duration(duration)
    other_paths: list[Path] = []
    if _is_capture(fap_path):
        if marker_motion is None:
            raise InputError(f"{fap_path.name}: a marker capture; give load_corpus a "
                             "marker_motion function (train does) to retarget it")
        fap, capture_notes, other_paths = marker_motion(fap_path, script)
        laugh_notes += capture_notes
    else:
        fap = read_fap(fap_path, strict=False)
    if not set(fap.ever_masked) & set(LIP_JAW_FAPS):
        raise InputError(f"{fap_path.name}: masks none of the lip/jaw FAPs (3-13, 16-17, 51-60)")
    motion_s = fap.duration_s
    fap, adjusted_s = fit_motion(fap, duration, fap_path)
    if abs(adjusted_s) * fap.fps > 1 + 1e-9:  # a frame's difference is rounding, not news
        laugh_notes.append(_adjustment_note(name, fap_path, motion_s, duration, adjusted_s))
    bap = None
    if bap_path is not None:
        bap = read_bap(bap_path, strict=False)
        bap_s = bap.duration_s
        bap, bap_adjusted_s = fit_motion(bap, duration, bap_path)
        if abs(bap_adjusted_s) * bap.fps > 1 + 1e-9:
            laugh_notes.append(_adjustment_note(name, bap_path, bap_s, duration, bap_adjusted_s))
    notes += laugh_notes  # only for a laugh that is kept
    if audio_out is not None:
        audio_out.append((samples, rate))
    return Recording(name, audio, script, fap, bap, duration, script_path, fap_path, bap_path,
                     motion_adjusted_s=adjusted_s, other_paths=tuple(other_paths))


def load_corpus(directory, *, tier=None, unknown_labels: str = "error",
                marker_motion=None) -> Corpus:
    """Pair and check every laugh of a corpus directory.

    Parameters
    ----------
    directory : path-like
    tier : str or int, optional
        TextGrid tier of the pseudo-phonemes.
    unknown_labels : {"error", "vowel", "sil"}
        How unknown transcript labels are treated (an error skips that laugh).
    marker_motion : callable, optional
        ``marker_motion(path, transcript) -> (AnimationFile, notes, other files)``: retargets a
        laugh's marker capture (:func:`laughsynth.capture.corpus_marker_motion`). Without it, a
        laugh whose only motion is a capture is skipped.

    Returns
    -------
    Corpus
        The laughs kept (motion fitted to the audio, see :func:`fit_motion`), the ones skipped
        with the reason, and a note per laugh whose motion was trimmed or padded.

    Raises
    ------
    InputError
        When the directory is not a path, does not exist, cannot be listed or holds no usable
        laugh at all.
    """
    root, laughs = corpus_files(directory)
    corpus = Corpus(root)
    for name, files in laughs:
        try:
            corpus.recordings.append(_load_laugh(name, files, tier, unknown_labels,
                                                 corpus.notes, marker_motion))
        except InputError as exc:
            corpus.skipped.append((name, str(exc)))
    if not corpus.recordings:
        raise no_usable_laugh(root, corpus.skipped)
    return corpus


def corpus_files(directory) -> tuple[Path, list[tuple[str, list[Path]]]]:
    """The corpus directory and its laughs, each a base name with its files, in name order
    (files without a .fap, marker-capture or audio suffix, such as README.md, are no laugh).

    Raises
    ------
    InputError
        The directory is not a path, does not exist or cannot be listed.
    """
    root = check_path(directory, "corpus directory")
    if not root.is_dir():
        raise InputError("corpus directory not found", root)
    by_name: dict[str, list[Path]] = {}
    try:
        for path in sorted(root.iterdir()):
            if not path.name.startswith(".") and path.is_file():
                by_name.setdefault(_laugh_name(path), []).append(path)
    except OSError as exc:
        raise InputError(f"cannot list the corpus directory ({exc.strerror or exc})",
                         root) from None
    laughs = [(name, files) for name, files in sorted(by_name.items())
              if {p.suffix.lower() for p in files} & ({".fap"} | set(AUDIO_SUFFIXES))
              or any(map(_is_capture, files))]  # README.md, markerset.json, ... are no laugh
    return root, laughs


def load_laugh(name: str, files: list[Path], *, tier=None, unknown_labels: str = "error",
               marker_motion=None) -> tuple[Recording, list[str]]:
    """One laugh of :func:`corpus_files`, every file read and checked, with its notes (motion
    trimmed or padded, a capture retargeted by ``marker_motion``, see :func:`load_corpus`);
    InputError (one line) for its first problem."""
    notes: list[str] = []
    return _load_laugh(name, files, tier, unknown_labels, notes, marker_motion), notes


def load_laugh_and_audio(name: str, files: list[Path], *, tier=None,
                         unknown_labels: str = "error", marker_motion=None):
    """:func:`load_laugh`, and the audio it decoded to check it: ``(recording, notes, (samples,
    sample_rate))``, the samples as :func:`~laughsynth.io.audio.load_audio` gives them (so that
    an analysis of the laugh need not decode it again)."""
    notes: list[str] = []
    audio: list = []
    recording = _load_laugh(name, files, tier, unknown_labels, notes, marker_motion, audio)
    return recording, notes, audio[0]


def no_usable_laugh(root: Path, skipped) -> InputError:
    """The error of a corpus without a usable laugh, with the first reasons."""
    reasons = "; ".join(f"{n}: {r}" for n, r in list(skipped)[:3])
    return InputError("no usable laugh (each needs audio, a transcript and a .fap or a marker "
                      "capture)" + (f" — {reasons}" if reasons else ""), root)
