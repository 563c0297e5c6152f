"""Training's per-laugh analysis on every core, and a prosody cache for retraining.

:func:`analyse_corpus` reads and analyses every laugh of a corpus (its files checked, its audio's
pitch and intensity measured, its motion put on the model's frame grid), in a pool of
``workers`` processes, and returns them in name order: the arithmetic of each laugh is the same
in any process, so the bundle trained on them is byte-identical whatever the worker count.
Each process's BLAS runs one thread (threadpoolctl): two laughs on two cores, not two cores
fighting over one small solve. The processes are a :class:`WorkerPool`, which training keeps
open after the analysis for its held-out evaluation (one process start for both).

:class:`ProsodyCache` keeps each laugh's prosody in ``DIR/<key>.npz`` (no pickle), the key a
SHA-256 over the audio file's bytes and every analysis setting, so a retraining on the same
audio (a changed transcript or motion, another seed) skips Praat, and an edited audio file is
measured anew.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .parameters import BROW_FAPS, CHEEK_FAPS, EYELID_FAPS, HEAD_FAPS, LIP_JAW_FAPS, UPPER_FACE_FAPS
from .prosody import DEFAULT_ANALYSIS_STEP_S, Prosody
from .validation import check_integer, check_path

#: The FAP groups whose coverage by the capture is checked and reported.
COVERAGE_GROUPS: dict[str, tuple[int, ...]] = {
    "lips/jaw": LIP_JAW_FAPS,
    "head": HEAD_FAPS,
    "brows": BROW_FAPS,
    "eyelids": EYELID_FAPS,
    "cheeks": CHEEK_FAPS,
}
#: Bumped whenever what the cache holds, or how the prosody is measured, changes.
CACHE_FORMAT = 1
#: Default cache folder under the user's cache directory ($XDG_CACHE_HOME or ~/.cache).
CACHE_SUBDIR = Path("laughsynth") / "prosody"


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/laughsynth/prosody`` (``~/.cache/...`` without the variable)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / CACHE_SUBDIR


@dataclass(frozen=True)
class ProsodyCache:
    """Prosody by audio content: ``directory/<key>.npz``.

    Attributes
    ----------
    directory : Path
        Created on the first store.
    """

    directory: Path

    @staticmethod
    def key(audio_path: Path, fps: float) -> str:
        """SHA-256 (hex) of the audio file's bytes and the analysis settings."""
        digest = hashlib.sha256()
        import parselmouth

        from . import __version__

        # the measurement's settings and every version that could change its numbers
        settings = (f"laughsynth-prosody {CACHE_FORMAT} {__version__} "
                    f"praat {parselmouth.PRAAT_VERSION} fps={float(fps)!r} "
                    f"step={min(DEFAULT_ANALYSIS_STEP_S, 0.5 / fps)!r} 16000 Hz 75-1000 Hz 0.45")
        digest.update(settings.encode())
        with open(audio_path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()

    def load(self, key: str) -> tuple[Prosody, float] | None:
        """(prosody, audio duration in seconds) stored under ``key``, or None when there is
        none or it cannot be read (a damaged entry is measured anew, never trusted)."""
        path = self.directory / f"{key}.npz"
        try:
            with np.load(path, allow_pickle=False) as data:
                fields = {name: data[name] for name in data.files}
            prosody = Prosody(
                fps=float(fields["fps"]), f0_hz=fields["f0_hz"],
                intensity_db=fields["intensity_db"], envelope_db=fields["envelope_db"],
                envelope_step_s=float(fields["envelope_step_s"]))
            duration = float(fields["duration_s"])
        except (OSError, KeyError, ValueError, TypeError, EOFError, zipfile.BadZipFile):
            return None
        if not (np.all(np.isfinite(prosody.f0_hz)) and np.all(np.isfinite(prosody.intensity_db))
                and np.isfinite(duration) and duration > 0):
            return None
        return prosody, duration

    def store(self, key: str, prosody: Prosody, duration_s: float) -> None:
        """Write the entry all or nothing; a cache that cannot be written is no error (the
        training goes on without it)."""
        from .io.atomic import atomic_paths

        path = self.directory / f"{key}.npz"
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            with atomic_paths([path]) as (tmp,):
                with open(tmp, "wb") as handle:
                    np.savez(handle, fps=prosody.fps, f0_hz=prosody.f0_hz,
                             intensity_db=prosody.intensity_db, envelope_db=prosody.envelope_db,
                             envelope_step_s=prosody.envelope_step_s, duration_s=duration_s)
        except (OSError, InputError):
            return


@dataclass
class LaughData:
    """One corpus laugh on the model's frame grid."""

    name: str
    classes: np.ndarray  # (n,) 1-based pseudo-phoneme index per frame
    theta: np.ndarray  # (n, 2) contextual features
    lips: np.ndarray  # (n, 23) FAPU
    upper: np.ndarray  # (n, 19) FAPU / 1e-5 rad
    transcript: object
    masked: frozenset = frozenset()  # FAP ids the .fap masks in at least one frame

    def covers(self, group: str) -> bool:
        """Whether the capture masks every FAP of a :data:`COVERAGE_GROUPS` group."""
        return set(COVERAGE_GROUPS[group]) <= self.masked


def _motion_on_grid(animation_file, held, fps: float, n_frames: int, ids) -> np.ndarray:
    """Held values (``held``: ``animation_file.held()``) of ``ids`` resampled (linearly) from
    the file's rate onto frames k / fps."""
    held = held[:, [i - 1 for i in ids]].astype(float)
    source_t = np.arange(animation_file.n_frames) / animation_file.fps
    target_t = np.arange(n_frames) / fps
    if animation_file.n_frames == n_frames and animation_file.fps == fps:
        return held
    return np.column_stack([np.interp(target_t, source_t, held[:, c])
                            for c in range(held.shape[1])])


def laugh_data(recording, fps: float, laugh) -> LaughData:
    """A corpus laugh on the model's frame grid: its analysed ``laugh`` (a
    :class:`~laughsynth.frontend.Laugh`) and its motion resampled to ``fps``."""
    n = laugh.n_frames
    held = recording.fap.held()  # once for both face parts
    lips = _motion_on_grid(recording.fap, held, fps, n, LIP_JAW_FAPS)
    upper = _motion_on_grid(recording.fap, held, fps, n, UPPER_FACE_FAPS)
    return LaughData(recording.name, laugh.frame_classes, laugh.features, lips, upper,
                     laugh.transcript, frozenset(recording.fap.ever_masked))


@dataclass(frozen=True)
class _Task:
    name: str
    files: tuple[Path, ...]
    fps: float
    tier: object
    unknown_labels: str
    normalization: object
    cache: ProsodyCache | None
    marker_motion: object = None  # a module-level function: it crosses to the workers by name


def _analyse(task: _Task):
    """One laugh: ("ok", name, LaughData, notes, the files read) or ("skipped", name,
    reason)."""
    import warnings

    from .io.corpus import load_laugh_and_audio

    try:
        recording, notes, audio = load_laugh_and_audio(task.name, list(task.files),
                                                       tier=task.tier,
                                                       unknown_labels=task.unknown_labels,
                                                       marker_motion=task.marker_motion)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # clipping and transcript fitting: said at render
            data = laugh_data(recording, task.fps, _measure(task, recording, audio))
    except InputError as exc:
        return ("skipped", task.name, str(exc))
    return ("ok", task.name, data, notes, tuple(recording.files))


def _measure(task: _Task, recording, audio=None):
    """The laugh's :class:`~laughsynth.frontend.Laugh`, its prosody from the cache if there.

    ``audio``: the file's samples and rate as the corpus reader decoded them; at the analysis
    rate (16 kHz) they are what the analysis would read from the file, and it takes them
    instead of decoding the file a second time (at another rate it reads the file, resampling
    as it reads).
    """
    from .frontend import analyze_laugh, laugh_from_prosody
    from .io.audio import GRETA_SAMPLE_RATE

    if task.cache is not None:
        key = ProsodyCache.key(recording.audio_path, task.fps)
        found = task.cache.load(key)
        if found is not None:
            return laugh_from_prosody(found[0], found[1], recording.transcript,
                                      normalization=task.normalization)
    source = audio if audio is not None and audio[1] == GRETA_SAMPLE_RATE \
        else recording.audio_path
    laugh = analyze_laugh(source, recording.transcript, fps=task.fps,
                          normalization=task.normalization)
    if task.cache is not None:
        task.cache.store(key, laugh.prosody, laugh.duration_s)
    return laugh


def single_threaded_blas():
    """A context in which BLAS/OpenMP pools run one thread (threadpoolctl), or nothing when
    threadpoolctl is not installed."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def _pin_worker() -> None:
    # the pool's processes live as long as the pool: the limit is never undone
    single_threaded_blas()


def analyse_corpus(corpus_dir, *, fps: float, tier=None, unknown_labels: str = "error",
                   normalization=None, workers: int | None = None, cache_dir=None,
                   progress: bool = True, marker_motion=None, pool: WorkerPool | None = None):
    """Every laugh of a corpus read and analysed, in name order.

    Parameters
    ----------
    corpus_dir : path-like
    fps : float
    tier, unknown_labels
        Transcript options.
    normalization : FeatureNormalization
    workers : int, optional
        Processes (default: the core count); 1 analyses in this process.
    cache_dir : path-like, optional
        A :class:`ProsodyCache` folder; None: no cache.
    progress : bool
        A progress bar (tqdm) on standard error.
    marker_motion : callable, optional
        Retargets a laugh's marker capture (see :func:`laughsynth.io.corpus.load_corpus`); a
        module-level function, so that the worker processes can import it.
    pool : WorkerPool, optional
        The processes to analyse in (``workers`` is then ignored); default: a pool of
        ``workers`` opened and closed here.

    Returns
    -------
    root : Path
    analysed : list of (name, LaughData, the files it was read from)
    skipped : list of (name, reason)
    notes : list of str

    Raises
    ------
    InputError
        The directory cannot be listed, or holds no usable laugh.
    """
    from .io.corpus import corpus_files, no_usable_laugh

    if pool is None:
        with WorkerPool(workers) as own:
            return analyse_corpus(corpus_dir, fps=fps, tier=tier, unknown_labels=unknown_labels,
                                  normalization=normalization, cache_dir=cache_dir,
                                  progress=progress, marker_motion=marker_motion, pool=own)
    cache = None if cache_dir is None else ProsodyCache(check_path(cache_dir, "cache folder"))
    root, laughs = corpus_files(corpus_dir)
    tasks = [_Task(name, tuple(files), fps, tier, unknown_labels, normalization, cache,
                   marker_motion) for name, files in laughs]
    results = _run(tasks, pool, progress)
    analysed, skipped, notes = [], [], []
    for result in results:
        if result[0] == "ok":
            analysed.append((result[1], result[2], result[4]))
            notes += result[3]
        else:
            skipped.append((result[1], result[2]))
    if not analysed:
        raise no_usable_laugh(root, skipped)
    return root, analysed, skipped, notes


def _run(tasks, pool: WorkerPool, progress: bool) -> list:
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), desc="analysing laughs", unit="laugh", disable=not progress)
    with bar:
        out = []
        chunk = max(1, min(16, len(tasks) // (4 * pool.workers)))
        for result in pool.map(_analyse, tasks, chunk):
            out.append(result)
            bar.update(1)
        return out


class _Done:
    """A result computed in this process, when asked for (the in-process pool's future)."""

    def __init__(self, fn, args):
        self._call = (fn, args)

    def result(self):
        fn, args = self._call
        with single_threaded_blas():
            return fn(*args)


class WorkerPool:
    """``workers`` processes (spawned on the first task, never more than its first tasks need),
    each with one BLAS thread; with one worker, everything runs in this process.

    A context manager: the processes end with the ``with`` block. :meth:`map` gives the results
    in the order of the tasks; :meth:`submit` returns something whose ``result()`` is the call's
    value (computed then, in this process, with one worker). ``fn`` must be a module-level
    function (it crosses to the processes by name).
    """

    def __init__(self, workers: int | None = None):
        self.workers = check_integer(workers if workers is not None else os.cpu_count() or 1,
                                     "workers", low=1, high=1024)
        self._executor = None

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def _processes(self, n_tasks: int):
        """The process pool, opened with at most ``n_tasks`` processes; None: this process."""
        if self._executor is None:
            count = min(self.workers, max(1, n_tasks))
            if count == 1 and self.workers == 1:
                return None
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # spawn, not fork: a fork of a process holding threads (tqdm's, BLAS pools) can hang
            context = multiprocessing.get_context("spawn")
            self._executor = ProcessPoolExecutor(max_workers=count, mp_context=context,
                                                 initializer=_pin_worker)
        return self._executor

    def map(self, fn, tasks, chunksize: int = 1):
        """``fn(task)`` for every task, in order (an iterator)."""
        tasks = list(tasks)
        executor = self._processes(len(tasks)) if self.workers > 1 and len(tasks) > 1 else None
        if executor is None:
            return self._serial(fn, tasks)
        return executor.map(fn, tasks, chunksize=chunksize)

    @staticmethod
    def _serial(fn, tasks):
        with single_threaded_blas():
            for task in tasks:
                yield fn(task)

    def submit(self, fn, *args):
        """``fn(*args)`` in a process of the pool, or in this process when asked for."""
        executor = self._processes(self.workers) if self.workers > 1 else None
        if executor is None:
            return _Done(fn, args)
        return executor.submit(fn, *args)
