"""Render many laughs at once on Dask distributed: a local cluster, or an existing scheduler.

:func:`collect_inputs` turns what the user names (a directory, a glob, or a CSV of
``audio,transcript`` pairs) into :class:`BatchItem` s, each with its output base in the output
directory; :func:`run_batch` renders them on a Dask cluster, one task per laugh, each task the
very render and save a single ``laughsynth render`` makes (so the files are byte-identical to
single runs with the same seed), and returns one :class:`BatchRow` per laugh, which
:func:`write_summary` writes as ``summary.csv``.

A task never fails the batch: a bad file (unreadable audio, a transcript that does not fit its
audio) becomes a row with status ``error`` and its one-line reason, and the other laughs go on.
A laugh without a transcript is transcribed automatically, as ``laughsynth render AUDIO`` does
without ``-t``. A laugh whose outputs all exist already is ``skipped`` (a rerun resumes where an
interrupted batch stopped; the outputs of one laugh are written all or nothing, so existing
outputs are complete ones).
"""

from __future__ import annotations

import csv
import glob
import io
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .errors import InputError
from .validation import check_integer, check_path

#: Audio suffixes a directory or a glob is searched for (what libsndfile reads).
AUDIO_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3")
#: Transcript suffixes looked for beside an audio file, in this order.
TRANSCRIPT_SUFFIXES = (".lab", ".TextGrid", ".txt", ".json")
#: The summary CSV written in the output directory.
SUMMARY_NAME = "summary.csv"
SUMMARY_COLUMNS = ("file", "status", "frames", "seconds", "error")


@dataclass(frozen=True)
class BatchItem:
    """One laugh of a batch.

    Attributes
    ----------
    audio : Path
    transcript : Path or None
        None when none was found beside the audio (or the CSV row gives none): the laugh is
        transcribed automatically, as ``laughsynth render AUDIO`` without ``-t`` does.
    base : Path
        Output base name: ``OUTDIR/<audio name without its suffix>``.
    """

    audio: Path
    transcript: Path | None
    base: Path


@dataclass(frozen=True)
class BatchOptions:
    """The render options every laugh of a batch shares (those of ``laughsynth render``)."""

    seed: int = 0
    fps: float = 25.0
    intensity: float | None = None
    velocity: float | None = None
    body: str = "bursts"
    model: str | None = None
    tier: str | int | None = None
    unknown_labels: str = "error"
    formats: tuple[str, ...] = ("fap", "bap", "wav")


@dataclass(frozen=True)
class BatchRow:
    """One line of the summary: the audio file, ``ok`` / ``error`` / ``skipped``, the frames
    written (empty when unknown), the render's wall time in seconds, the one-line error."""

    file: str
    status: str
    frames: int | None = None
    seconds: float | None = None
    error: str = ""


@dataclass
class BatchResult:
    """What :func:`run_batch` did: one row per laugh, in input order."""

    rows: list[BatchRow] = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(row.status == status for row in self.rows)


# -- inputs -------------------------------------------------------------------------------------
def collect_inputs(inputs, outdir) -> list[BatchItem]:
    """The laughs named by ``inputs``, each with its output base in ``outdir``.

    Parameters
    ----------
    inputs : str or path-like
        A directory (its audio files, not its subdirectories), a glob pattern (``**`` recurses)
        matching audio files, or a ``.csv`` file whose header names the columns ``audio`` and
        ``transcript`` (paths relative to the CSV's folder). For a directory or a glob, each
        audio file's transcript is the file beside it with the same name and a transcript
        suffix (:data:`TRANSCRIPT_SUFFIXES`), if there is one (without, the laugh is transcribed
        automatically).
    outdir : path-like
        The output directory.

    Raises
    ------
    InputError
        Nothing matches, the CSV is malformed, or two laughs would write the same outputs.
    """
    outdir = check_path(outdir, "output directory")
    path = check_path(inputs, "INPUTS")
    text = str(inputs)
    if path.is_dir():
        pairs = [(audio, _transcript_beside(audio)) for audio in _audio_files(path.iterdir())]
        where = f"no audio files ({', '.join(AUDIO_SUFFIXES)}) in the directory"
    elif path.suffix.lower() == ".csv" and path.is_file():
        pairs = _read_pairs(path)
        where = "the CSV lists no laughs"
    elif glob.has_magic(text):
        pairs = [(audio, _transcript_beside(audio))
                 for audio in _audio_files(Path(p) for p in glob.glob(text, recursive=True))]
        where = "no audio files match the pattern"
    else:
        raise InputError("not a directory, a glob pattern or a .csv file", text)
    if not pairs:
        raise InputError(where, text)
    items, seen = [], {}
    for audio, transcript in pairs:
        base = outdir / audio.stem
        if base in seen:
            raise InputError(f"{audio} and {seen[base]} would both write {base}.*: give them "
                             "distinct names (a CSV may list them from different folders with "
                             "different names)", text)
        seen[base] = audio
        items.append(BatchItem(audio, transcript, base))
    return items


def _audio_files(paths) -> list[Path]:
    return sorted(p for p in paths if p.suffix.lower() in AUDIO_SUFFIXES and p.is_file())


def _transcript_beside(audio: Path) -> Path | None:
    for suffix in TRANSCRIPT_SUFFIXES:
        candidate = audio.with_suffix(suffix)
        if candidate.is_file():
            return candidate
    return None


def _read_pairs(path: Path) -> list[tuple[Path, Path | None]]:
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot read the CSV ({error})", path) from None
    reader = csv.DictReader(io.StringIO(text))
    fields = [name.strip().lower() for name in reader.fieldnames or []]
    if "audio" not in fields or "transcript" not in fields:
        raise InputError("the CSV's header must name the columns audio and transcript", path)
    reader.fieldnames = fields
    pairs = []
    for line, row in enumerate(reader, start=2):
        audio = (row.get("audio") or "").strip()
        transcript = (row.get("transcript") or "").strip()
        if not audio:
            raise InputError(f"line {line}: no audio path", path)
        try:
            audio_path = check_path(audio, "audio path")
            transcript_path = check_path(transcript, "transcript path") if transcript else None
        except InputError as error:
            raise InputError(f"line {line}: {error}", path) from None
        pairs.append((path.parent / audio_path,
                      None if transcript_path is None else path.parent / transcript_path))
    return pairs


# -- one laugh (runs on a worker) ------------------------------------------------------------
def output_targets(item: BatchItem, options: BatchOptions) -> list[Path]:
    """The files a laugh's render writes."""
    from .export.outputs import output_paths

    return list(output_paths(item.base, options.formats).values())


def render_item(item: BatchItem, options: BatchOptions) -> BatchRow:
    """Render and save one laugh as ``laughsynth render`` does; never raises on bad input.

    Skipped (``skipped``) when all its outputs exist already; an error of any kind becomes an
    ``error`` row with a one-line reason (the batch goes on).
    """
    start = time.perf_counter()
    name = str(item.audio)
    try:
        from .io.atomic import recover

        targets = output_targets(item, options)
        recover(targets)  # a save killed midway is rolled back or completed first
        if all(t.is_file() for t in targets):
            return BatchRow(name, "skipped")
        for target in targets:
            if _same_file(target, item.audio) or (item.transcript is not None
                                                  and _same_file(target, item.transcript)):
                raise InputError("an output would overwrite an input; choose another OUTDIR",
                                 target)
        frames = _render_and_save(item, options)
    except InputError as error:
        return BatchRow(name, "error", None, _seconds(start), " ".join(str(error).split()))
    except Exception as error:  # noqa: BLE001 - one broken laugh must not stop the others
        reason = " ".join(f"{type(error).__name__}: {error}".split())
        return BatchRow(name, "error", None, _seconds(start), reason)
    return BatchRow(name, "ok", frames, _seconds(start))


def _render_and_save(item: BatchItem, options: BatchOptions) -> int:
    from .export import save_outputs
    from .pipeline import render

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a worker has no one to tell; the row says the result
        animation = render(item.audio, item.transcript, model=options.model, seed=options.seed,
                           intensity=options.intensity, velocity=options.velocity,
                           fps=options.fps, tier=options.tier,
                           unknown_labels=options.unknown_labels, body=options.body)
        save_outputs(animation, item.base, options.formats)
    return int(animation.n_frames)


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False


def _seconds(start: float) -> float:
    return round(time.perf_counter() - start, 3)


# -- the cluster ---------------------------------------------------------------------------------
def require_batch_extra() -> None:
    """Refuse (InputError) when Dask distributed is not installed."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
    except ImportError:
        raise InputError("render-batch needs Dask distributed: pip install "
                         "'laughsynth[batch]'") from None


def run_batch(items, options: BatchOptions, *, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True,
              processes: bool = True) -> BatchResult:
    """Render ``items`` on a Dask cluster; one row per item, in input order.

    Parameters
    ----------
    items : sequence of BatchItem
    options : BatchOptions
    workers : int, optional
        Workers of the local cluster (one thread each: a render is single-threaded Python and
        Praat); default the machine's core count. Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``): its workers render, and they
        need laughsynth installed and the input and output paths reachable. Default: a local
        cluster started and stopped here.
    progress : bool
        Show a progress bar (tqdm, on standard error).
    processes : bool
        Local cluster workers as processes (the default; threads share one interpreter lock).
    """
    require_batch_extra()
    from distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    items = list(items)
    if workers is not None:
        workers = check_integer(workers, "workers", low=1, high=1024)
    cluster = None
    try:
        if scheduler is None:
            import os

            # no dashboard; the scheduler's HTTP server (health checks) on a free port, not
            # 8787, which a second batch on the machine would find taken
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                   threads_per_worker=1, processes=processes,
                                   dashboard_address=None,
                                   scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
            client = Client(cluster)
        else:
            client = _connect(scheduler)
        with client:
            futures = client.map(render_item, items, options=options, pure=False)
            index = {future.key: n for n, future in enumerate(futures)}
            rows: list[BatchRow | None] = [None] * len(items)
            with tqdm(total=len(items), unit="laugh", disable=not progress,
                      desc="render-batch") as bar:
                for future in as_completed(futures):
                    rows[index[future.key]] = _row_of(future, items[index[future.key]])
                    bar.update(1)
    finally:
        if cluster is not None:
            cluster.close()
    return BatchResult([row for row in rows if row is not None])


def _connect(address: str):
    from distributed import Client

    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise InputError(f"cannot reach the Dask scheduler ({' '.join(str(error).split())})",
                         address) from None


def _row_of(future, item: BatchItem) -> BatchRow:
    """The task's row; a worker that died (killed, out of memory) gives an error row too."""
    try:
        return future.result()
    except Exception as error:  # noqa: BLE001 - the lost task is reported, the batch goes on
        reason = " ".join(f"{type(error).__name__}: {error}".split())
        return BatchRow(str(item.audio), "error", None, None, f"the worker failed ({reason})")


# -- the summary ---------------------------------------------------------------------------------
def previous_frames(outdir) -> dict[str, int]:
    """Frames per file from an earlier ``summary.csv`` in ``outdir`` (for the rows a rerun
    skips); empty when there is none or it cannot be read."""
    path = Path(outdir) / SUMMARY_NAME
    try:
        rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    except (OSError, UnicodeDecodeError, csv.Error):
        return {}
    out = {}
    for row in rows:
        try:
            out[row["file"]] = int(row["frames"])
        except (KeyError, TypeError, ValueError):
            continue
    return out


def write_summary(outdir, rows) -> Path:
    """Write ``OUTDIR/summary.csv`` (columns :data:`SUMMARY_COLUMNS`) all or nothing; the
    frames of skipped rows are taken from the summary it replaces when it has them."""
    from .io.atomic import atomic_paths

    outdir = check_path(outdir, "output directory")
    earlier = previous_frames(outdir)
    path = outdir / SUMMARY_NAME
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        record = asdict(row)
        if row.status == "skipped" and row.frames is None:
            record["frames"] = earlier.get(row.file)
        writer.writerow({k: "" if v is None else v for k, v in record.items()})
    with atomic_paths([path]) as (tmp,):
        tmp.write_text(buffer.getvalue(), encoding="utf-8")
    return path
