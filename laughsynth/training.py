"""Corpus -> model bundle: fit the face models and report how well they generalize.

``train`` fits, on the laughs of a corpus (:mod:`laughsynth.io.corpus`):

* the per-phoneme contextual Gaussian models of the 23 lip/jaw FAPs (``lips.npz``);
* the segment database of head/brow/eyelid/cheek FAPs for unit selection (``upper_face.npz``);

and takes the rhythmic-movement statistics and body dimensions from ``base_model`` when given,
else from the output bundle itself when it already exists (e.g. after ``analyze --into``), else
the shipped defaults. Before the final fit on every laugh, a held-out split (whole laughs, chosen
by the seed) measures:

* lips/jaw: RMSE per FAP group of the CGM's conditional mean against the per-phoneme-mean
  baseline (the CGM must beat it: otherwise pitch and energy carry nothing);
* upper face: RMSE per FAP group and the mean continuity cost of unit selection (dynamic
  programming) against random same-class segments.

The report warns on every group where a model does not beat its baseline.

Which FAPs the capture covers is checked, never assumed: a laugh *covers* a group when its
``.fap`` masks every FAP of the group at least once (an unmasked FAP would be learned as zeros).
The lip/jaw CGMs are fitted on the laughs covering lips/jaw; the upper-face database on the
laughs covering the head (48-50, which drives head and torso) and every other upper group it
keeps. A group covered by no laugh is not trained (no ``lips.npz``; no ``upper_face.npz`` without
the head, or with the head alone; brows/eyelids/cheeks left out of the database) and the report
says so.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .bundle import ModelBundle, Provenance, UnitSelectionOptions
from .parameters import BROW_FAPS, CHEEK_FAPS, EYELID_FAPS, HEAD_FAPS, LIP_JAW_FAPS, UPPER_FACE_FAPS
from .phonemes import PHONEMES
from .train_workers import (
    COVERAGE_GROUPS,
    WorkerPool,
    analyse_corpus,
    single_threaded_blas,
)
from .validation import check_fps, check_number, check_path, check_seed

LIP_GROUPS: dict[str, tuple[int, ...]] = {
    "jaw (3)": (3,),
    "inner lip (4-13)": tuple(range(4, 14)),
    "lip protrusion (16-17)": (16, 17),
    "outer lip (51-60)": tuple(range(51, 61)),
}
UPPER_GROUPS: dict[str, tuple[int, ...]] = {
    "head (48-50)": HEAD_FAPS,
    "brows (31-38)": BROW_FAPS,
    "eyelids (19-22)": EYELID_FAPS,
    "cheeks (39-42)": CHEEK_FAPS,
}
#: Coverage group -> its row of the upper-face table.
_UPPER_ROW = dict(zip(("head", "brows", "eyelids", "cheeks"), UPPER_GROUPS))


@dataclass
class TrainReport:
    """What ``train`` measured; :meth:`text` formats it.

    Attributes
    ----------
    coverage : dict of str -> int
        Per :data:`COVERAGE_GROUPS` group, how many used laughs cover it.
    notes : list of str
        What was not trained or not evaluated, and why (one line each).
    rhythm_source : str
        Where the rhythmic-movement statistics came from.
    """

    n_laughs: int
    skipped: list
    class_frames: dict
    held_out: list
    lips_rmse: dict = field(default_factory=dict)  # group -> (cgm, baseline)
    upper_rmse: dict = field(default_factory=dict)  # group -> (unit selection, random)
    continuity: tuple = (float("nan"), float("nan"))  # mean join cost (unit selection, random)
    output: Path | None = None
    coverage: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    rhythm_source: str = "shipped defaults"

    @property
    def cgm_beats_baseline(self) -> bool:
        """The CGM has a lower held-out RMSE than the per-phoneme mean on every lip group."""
        return bool(self.lips_rmse) and all(c < b for c, b in self.lips_rmse.values())

    @property
    def unit_selection_beats_random(self) -> bool:
        """Unit selection has a lower held-out RMSE than random segments on every upper group."""
        return bool(self.upper_rmse) and all(s < r for s, r in self.upper_rmse.values())

    def warnings(self) -> list[str]:
        """One line per group (and for the joins) where a model does not beat its baseline."""
        out = [f"WARNING: the CGM does not beat the per-phoneme mean on {group}"
               for group, (cgm, base) in self.lips_rmse.items() if not cgm < base]
        out += [f"WARNING: unit selection does not beat random segments on {group}"
                for group, (sel, rnd) in self.upper_rmse.items() if not sel < rnd]
        if self.upper_rmse and not self.continuity[0] < self.continuity[1]:
            out.append("WARNING: unit selection joins are not smoother than those of random "
                       "segments")
        return out

    def text(self) -> str:
        lines = [f"corpus: {self.n_laughs} laughs used, {len(self.skipped)} skipped"]
        lines += [f"  skipped {name}: {reason}" for name, reason in self.skipped]
        lines.append("frames per class: " + ", ".join(
            f"{name} {self.class_frames.get(name, 0)}" for name in PHONEMES))
        if self.coverage:
            lines.append(f"laughs whose .fap masks every FAP of the group (of {self.n_laughs}): "
                         + ", ".join(f"{g} {n}" for g, n in self.coverage.items()))
        lines += [f"  {note}" for note in self.notes]
        lines.append(f"held out ({len(self.held_out)} laughs): {', '.join(self.held_out)}")
        if self.lips_rmse:
            lines.append("lips/jaw held-out RMSE (FAPU)      CGM   per-phoneme mean")
            for group, (cgm, base) in self.lips_rmse.items():
                lines.append(f"  {group:<30} {cgm:8.1f} {base:12.1f}")
        if self.upper_rmse:
            lines.append("upper face held-out RMSE           unit sel.   random same-class")
            for group, (sel, rnd) in self.upper_rmse.items():
                lines.append(f"  {group:<30} {sel:8.1f} {rnd:12.1f}")
            lines.append(f"  mean continuity cost per join    {self.continuity[0]:8.2f}"
                         f" {self.continuity[1]:12.2f}")
        lines += self.warnings()
        lines.append(f"rhythmic movements: {self.rhythm_source}")
        if self.output is not None:
            lines.append(f"wrote {self.output}")
        return "\n".join(lines)


def _rmse_by_group(truth, predicted, ids, groups) -> dict:
    ids = list(ids)
    out = {}
    for name, members in groups.items():
        cols = [ids.index(i) for i in members]
        out[name] = float(np.sqrt(np.mean((truth[:, cols] - predicted[:, cols]) ** 2)))
    return out


def _phoneme_means(classes, y) -> dict:
    means = {0: y.mean(axis=0)}
    for key in np.unique(classes):
        means[int(key)] = y[classes == key].mean(axis=0)
    return means


def _fit_lips(laughs, min_frames=None):
    from .face.cgm import fit_cgm_per_class

    classes = np.concatenate([d.classes for d in laughs])
    theta = np.vstack([d.theta for d in laughs])
    y = np.vstack([d.lips for d in laughs])
    return fit_cgm_per_class(classes, theta, y, min_frames=min_frames)


def _upper_columns(param_ids) -> list[int]:
    return [UPPER_FACE_FAPS.index(i) for i in param_ids]


def _upper_database(laughs, fps, param_ids=UPPER_FACE_FAPS):
    from .face.segments import SegmentDatabase

    cols = _upper_columns(param_ids)
    return SegmentDatabase.from_recordings([(d.transcript, d.upper[:, cols]) for d in laughs],
                                           fps, param_ids=param_ids)


@dataclass
class _FacePlan:
    """Which laughs and FAP groups each face model is fitted on (indices into the laughs)."""

    lips: list
    upper: list
    upper_groups: list  # coverage group names kept in the upper-face database
    notes: list

    @property
    def upper_ids(self) -> tuple[int, ...]:
        return tuple(i for i in UPPER_FACE_FAPS
                     if any(i in COVERAGE_GROUPS[g] for g in self.upper_groups))


def _names(laughs, indices, limit: int = 4) -> str:
    names = [laughs[i].name for i in indices]
    return ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit
                                       else "")


def _plan_faces(laughs) -> _FacePlan:
    """Fit each face model only on laughs whose capture covers what it learns (never zeros)."""
    everyone = range(len(laughs))
    notes = []
    lips = [i for i in everyone if laughs[i].covers("lips/jaw")]
    if not lips:
        notes.append("lips/jaw: no laugh's .fap masks all 23 lip/jaw FAPs: not trained "
                     "(no lips.npz; the mouth renders neutral)")
    elif len(lips) < len(laughs):
        unused = [i for i in everyone if i not in lips]
        notes.append(f"lips/jaw: fitted on the {len(lips)} laughs covering it; not used: "
                     f"{_names(laughs, unused)}")
    head = [i for i in everyone if laughs[i].covers("head")]
    if not head:
        notes.append("upper face: no laugh's .fap masks the head FAPs 48-50: not trained "
                     "(no upper_face.npz; head, brows, eyelids and cheeks render neutral)")
        return _FacePlan(lips, [], [], notes)
    others = ("brows", "eyelids", "cheeks")
    count = {g: sum(laughs[i].covers(g) for i in head) for g in others}
    groups = ["head"] + [g for g in others if count[g]]
    while True:
        upper = [i for i in head if all(laughs[i].covers(g) for g in groups)]
        if upper:
            break
        # coverage too fragmented for one database: drop the least covered group (never head)
        groups.remove(min(groups[1:], key=lambda g: (count[g], -groups.index(g))))
    for g in others:
        if g not in groups:
            ids = COVERAGE_GROUPS[g]
            why = (f"no laugh's .fap masks all of FAPs {ids[0]}-{ids[-1]}"
                   if not any(d.covers(g) for d in laughs)
                   else f"the laughs masking all of FAPs {ids[0]}-{ids[-1]} do not also mask "
                   f"all of {', '.join(groups)}")
            notes.append(f"{g}: {why}: not trained (left out of upper_face.npz; renders "
                         "neutral)")
    if groups == ["head"]:
        # the renderer needs the head and at least one brow/eyelid/cheek group in the database
        notes.append("upper face: only the head is covered: not trained (no upper_face.npz; "
                     "the renderer needs brows, eyelids or cheeks with it)")
        return _FacePlan(lips, [], [], notes)
    if len(upper) < len(laughs):
        unused = [i for i in everyone if i not in upper]
        notes.append(f"upper face: built from the {len(upper)} laughs covering "
                     f"{', '.join(groups)}; not used: {_names(laughs, unused)}")
    return _FacePlan(lips, upper, groups, notes)


def _evaluate_lips(train, test, report: TrainReport) -> None:
    cgm = _fit_lips(train)
    means = _phoneme_means(np.concatenate([d.classes for d in train]),
                           np.vstack([d.lips for d in train]))
    truth = np.vstack([d.lips for d in test])
    predicted = np.vstack([cgm.predict_mean(d.classes, d.theta) for d in test])
    baseline = np.vstack([np.array([means.get(int(k), means[0]) for k in d.classes])
                          for d in test])
    cgm_rmse = _rmse_by_group(truth, predicted, LIP_JAW_FAPS, LIP_GROUPS)
    base_rmse = _rmse_by_group(truth, baseline, LIP_JAW_FAPS, LIP_GROUPS)
    report.lips_rmse = {g: (cgm_rmse[g], base_rmse[g]) for g in LIP_GROUPS}


def _evaluate_upper(train, test, fps, seed, unit_options, plan: _FacePlan, pool):
    """Unit selection (the bundle's options) against random same-class segments, held out.

    Started in ``pool`` (:class:`~laughsynth.train_workers.WorkerPool`), a share of the held-out
    laughs per task; returns a function that waits for it and writes the figures into a
    report. The random segments are drawn here, in the order of the laughs, from one generator;
    each laugh's selection starts from ``seed`` wherever it runs: the figures are those of one
    loop over the laughs in this process.
    """
    from .face.selection import random_same_class_units

    param_ids = plan.upper_ids
    cols = _upper_columns(param_ids)
    groups = {_UPPER_ROW[g]: UPPER_GROUPS[_UPPER_ROW[g]] for g in plan.upper_groups}
    database = _upper_database(train, fps, param_ids)
    rng = np.random.default_rng(seed)
    jobs = []
    for d in test:
        keys = [s.phoneme for s in d.transcript.segments]
        durations = [s.duration for s in d.transcript.segments]
        jobs.append((keys, durations, d.upper.shape[0], random_same_class_units(database, keys,
                                                                                rng)))
    # interleaved shares: laughs of every length in each (a corpus's names may follow length)
    n_parts = min(len(jobs), 2 * pool.workers if pool.workers > 1 else 1)
    parts = [pool.submit(_held_out_motion, database, fps, seed, unit_options, jobs[k::n_parts])
             for k in range(n_parts)]

    def finish(report: TrainReport) -> None:
        done = [part.result() for part in parts]
        motions = [done[k % n_parts][k // n_parts] for k in range(len(jobs))]
        chosen_rows = [chosen for chosen, _random, _joins in motions]
        random_rows = [random for _chosen, random, _joins in motions]
        joins = [[], []]
        for _chosen, _random, laugh_joins in motions:
            joins[0].extend(laugh_joins[0])
            joins[1].extend(laugh_joins[1])
        truth = np.vstack([d.upper[:, cols] for d in test])
        sel = _rmse_by_group(truth, np.vstack(chosen_rows), param_ids, groups)
        rnd = _rmse_by_group(truth, np.vstack(random_rows), param_ids, groups)
        report.upper_rmse = {g: (sel[g], rnd[g]) for g in groups}
        report.continuity = (float(np.mean(joins[0])) if joins[0] else float("nan"),
                             float(np.mean(joins[1])) if joins[1] else float("nan"))

    return finish


def _held_out_motion(database, fps, seed, unit_options, jobs) -> list:
    """Per held-out laugh ``(keys, durations, n_frames, random picks)``: the motion unit
    selection gives, the motion of the random picks, and the join lengths of each (a worker's
    task of :func:`_evaluate_upper`)."""
    from .face.concatenation import concatenate_units
    from .face.selection import select_units

    weights = {"duration_weight": unit_options.duration_weight,
               "continuity_weight": unit_options.continuity_weight,
               "max_candidates": unit_options.max_candidates}
    out = []
    for keys, durations, n, random_picks in jobs:
        picks = (select_units(database, keys, durations, method=unit_options.method, seed=seed,
                              **weights), random_picks)
        motions, joins = [], ([], [])
        for which, chosen in enumerate(picks):
            motions.append(concatenate_units(database, chosen, durations, fps, n_frames=n,
                                             join_s=unit_options.join_s))
            if len(chosen) > 1:
                steps = database.end_frames[chosen[:-1]] - database.start_frames[chosen[1:]]
                joins[which].extend(np.linalg.norm(steps, axis=1).tolist())
        out.append((motions[0], motions[1], joins))
    return out


def _corpus_digest(corpus) -> str:
    """sha256 over the files every used laugh of a corpus was read from (audio, transcript,
    motion): :func:`_files_digest` of its recordings."""
    return _files_digest([(rec.name, rec.files) for rec in corpus.recordings])


def _files_digest(laughs) -> str:
    """sha256 over the files every used laugh was read from (audio, transcript, motion).

    Laughs in name order, each laugh's files in file-name order, each hashed as its name then its
    bytes: exactly the files :class:`~laughsynth.io.corpus.Recording` lists, whatever characters
    the names hold (no glob) and whatever else lies in the directory (``NAME.x.bak``, notes).
    """
    digest = hashlib.sha256()
    for _name, files in sorted(laughs, key=lambda laugh: laugh[0]):
        for path in sorted(files, key=lambda p: p.name):
            digest.update(path.name.encode())
            digest.update(Path(path).read_bytes())
    return digest.hexdigest()


def train(corpus_dir, output_dir, *, seed: int = 0, held_out_fraction: float = 0.2,
          fps: float = 25.0, base_model=None, tier=None, unknown_labels: str = "error",
          progress: bool = True, description: str | None = None, workers: int | None = None,
          cache_dir=None) -> TrainReport:
    """Fit the face models on a corpus and write a model bundle.

    Parameters
    ----------
    corpus_dir : path-like
        Laughs sharing a base name: audio, transcript, ``.fap`` (see :mod:`laughsynth.io.corpus`).
    output_dir : path-like
        The bundle directory to write. An existing directory is replaced (atomically) only when
        it is empty or a laughsynth bundle holding nothing but bundle files
        (:func:`laughsynth.bundle.check_replaceable`); anything else is refused.
    seed : int
        Chooses the held-out laughs and the random baseline.
    held_out_fraction : float in [0, 0.5]
        Share of laughs held out for the report (at least one when the corpus has two or more).
    fps : float
        Frame rate of the models (Hz); motion captured at another rate is resampled linearly.
    base_model : path-like, optional
        Bundle whose rhythmic-movement statistics, body dimensions and episode matrices are
        used. Default: those of ``output_dir`` when it is already a bundle (so retraining keeps
        what ``analyze --into`` fitted), else the shipped defaults.
    workers : int, optional
        Processes analysing the laughs (default: the core count; 1: this process only). The
        bundle is byte-identical whatever the count.
    cache_dir : path-like, optional
        Folder of the prosody cache (:class:`laughsynth.train_workers.ProsodyCache`): a laugh
        whose audio was measured before with the same settings skips Praat. None: no cache.

    Raises
    ------
    InputError
        Bad options, an output that may not be replaced, an unreadable base/output bundle, or a
        corpus without a usable laugh.
    """
    from .bundle import check_replaceable, write_bundle
    from .capture.corpus import corpus_marker_motion
    from .features import FeatureNormalization

    fps = check_fps(fps)
    seed = check_seed(seed)
    held_out_fraction = check_number(held_out_fraction, "held-out fraction", low=0.0, high=0.5)
    output = check_path(output_dir, "output model directory")
    check_replaceable(output)  # before any work: never train for minutes, then refuse
    base, rhythm_source = _rhythm_base(base_model, output)
    normalization = FeatureNormalization()
    # one pool for the analysis and the held-out evaluation: the processes start once
    with WorkerPool(workers) as pool:
        _root, analysed, skipped, corpus_notes = analyse_corpus(
            corpus_dir, fps=fps, tier=tier, unknown_labels=unknown_labels,
            normalization=normalization, cache_dir=cache_dir, progress=progress,
            marker_motion=corpus_marker_motion, pool=pool)  # captures retargeted on the fly
        laughs = [data for _name, data, _files in analysed]
        plan = _plan_faces(laughs)
        report = TrainReport(len(laughs), skipped, _class_frames(laughs), [],
                             coverage={g: sum(d.covers(g) for d in laughs)
                                       for g in COVERAGE_GROUPS},
                             notes=list(corpus_notes) + list(plan.notes),
                             rhythm_source=rhythm_source)
        unit_options = UnitSelectionOptions()
        with single_threaded_blas():  # small solves: a BLAS thread pool only adds its overhead
            # the upper face's evaluation runs in the pool while this process fits the rest
            finish = _held_out_report(laughs, plan, fps, seed, held_out_fraction, unit_options,
                                      report, pool)
            lips = _fit_lips([laughs[i] for i in plan.lips]) if plan.lips else None
            upper_face = (_upper_database([laughs[i] for i in plan.upper], fps, plan.upper_ids)
                          if plan.upper else None)
            corpus_sha256 = _files_digest([(name, files) for name, _data, files in analysed])
            finish()

    provenance = Provenance(
        description=description or f"face models trained on corpus '{Path(corpus_dir).name}'",
        corpus=Path(corpus_dir).name,
        corpus_sha256=corpus_sha256,
        n_laughs=len(laughs), skipped=tuple(skipped), seed=seed,
        held_out=tuple(report.held_out), held_out_report=_report_record(report),
        laughsynth_version=__version__,
        base_model=None if base_model is None else str(base.path), notes=tuple(report.notes),
    )
    bundle = ModelBundle(
        fps=fps, features=normalization, unit_selection=unit_options, rhythm=base.rhythm,
        body=base.body, episodes=base.episodes, provenance=provenance,
        lips=lips, upper_face=upper_face,
    )
    report.output = write_bundle(bundle, output)
    return report


def _rhythm_base(base_model, output: Path) -> tuple[ModelBundle, str]:
    """The bundle whose rhythm statistics and body the new one keeps, and how to say so."""
    from .bundle import read_bundle

    if base_model is not None:
        base = read_bundle(base_model)
        return base, f"from {base.path}"
    if (output / "manifest.json").is_file():
        return read_bundle(output), f"kept from {output}"  # retraining keeps its rhythm
    return ModelBundle(), "shipped defaults"


def _class_frames(laughs) -> dict:
    counts: dict = {}
    for d in laughs:
        for key, count in zip(*np.unique(d.classes, return_counts=True)):
            name = PHONEMES[int(key) - 1]
            counts[name] = counts.get(name, 0) + int(count)
    return counts


def _held_out_report(laughs, plan, fps, seed, fraction, unit_options, report, pool):
    """Fit on all but a held-out share of whole laughs and measure on the rest (in ``report``).

    The lips/jaw figures are measured here; the upper face's are started in ``pool``. Returns
    the function that waits for them and writes them into ``report``.
    """
    finish_upper = None
    if len(laughs) >= 2 and fraction > 0:
        n_test = max(1, int(round(fraction * len(laughs))))
        order = np.random.default_rng(seed).permutation(len(laughs))
        test_idx = set(order[:n_test].tolist())
        report.held_out = [laughs[i].name for i in sorted(test_idx)]
        split = {}
        for component, members in (("lips/jaw", plan.lips), ("upper face", plan.upper)):
            if not members:
                continue
            test = [laughs[i] for i in members if i in test_idx]
            train_set = [laughs[i] for i in members if i not in test_idx]
            if not test or not train_set:
                report.notes.append(f"{component}: not evaluated (the held-out split leaves no "
                                    f"{'held-out' if not test else 'training'} laugh covering "
                                    "it)")
            else:
                split[component] = (train_set, test)
        if "upper face" in split:  # first: the pool works on it while the lips are measured
            finish_upper = _evaluate_upper(*split["upper face"], fps, seed, unit_options, plan,
                                           pool)
        if "lips/jaw" in split:
            _evaluate_lips(*split["lips/jaw"], report)

    def finish() -> None:
        if finish_upper is not None:
            finish_upper(report)

    return finish


def _report_record(report: TrainReport) -> dict:
    return {
        "lips_rmse_fapu": {g: {"cgm": round(c, 3), "per_phoneme_mean": round(b, 3)}
                           for g, (c, b) in report.lips_rmse.items()},
        "upper_face_rmse": {g: {"unit_selection": round(s, 3), "random": round(r, 3)}
                            for g, (s, r) in report.upper_rmse.items()},
    }
