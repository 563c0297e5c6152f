"""`laughsynth train` end to end on a tiny SYNTHETIC bootstrap corpus (6 laughs).

Checked against facts set outside the trainer: frame counts from the audio files' lengths, the
files that must survive next to a bundle, the rhythmic statistics written into the output
before training, FAP masks we removed from the capture ourselves, and a sha256 computed here.
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import soundfile

REPO = Path(__file__).resolve().parents[1]

from laughsynth import render  # noqa: E402
from laughsynth.analysis.fit import fit_rhythm_into  # noqa: E402
from laughsynth.body.statistics import DEFAULT_STATISTICS  # noqa: E402
from laughsynth.bundle import read_bundle  # noqa: E402
from laughsynth.cli import main  # noqa: E402
from laughsynth.errors import InputError  # noqa: E402
from laughsynth.io.corpus import load_corpus  # noqa: E402
from laughsynth.io.mpeg4 import read_fap, write_animation_file  # noqa: E402
from laughsynth.parameters import (  # noqa: E402
    BROW_FAPS,
    CHEEK_FAPS,
    EYELID_FAPS,
    HEAD_FAPS,
    LIP_JAW_FAPS,
)
from laughsynth.phonemes import PHONEMES  # noqa: E402
from laughsynth.synthetic.corpus import make_bootstrap_corpus  # noqa: E402
from laughsynth.training import TrainReport, _corpus_digest, train  # noqa: E402

EXAMPLE = REPO / "corpora" / "example"
N_LAUGHS = 6


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    directory = tmp_path_factory.mktemp("bootstrap") / "bootstrap"
    make_bootstrap_corpus(directory, seed=0, n=N_LAUGHS)
    return directory


def copy_corpus(corpus, target):
    shutil.copytree(corpus, target)
    return target


def keep_only_faps(corpus_dir, ids):
    """Rewrite every .fap of a corpus so that it masks only ``ids`` (values kept)."""
    for path in sorted(corpus_dir.glob("*.fap")):
        fap = read_fap(path)
        values = fap.held()[:, [i - 1 for i in ids]]
        write_animation_file(path, "fap", fap.name, fap.fps, ids, values)


def shoulder_stats(f1_hz):
    rng = np.random.default_rng(3)
    shoulder = np.column_stack([np.full(5, 0.02), f1_hz + rng.uniform(-0.1, 0.1, 5), np.zeros(5),
                                np.full(5, 0.008), np.full(5, 6.0), np.zeros(5)])
    torso = np.column_stack([np.full(5, 0.1), np.full(5, 0.8), np.zeros(5), np.full(5, 0.02),
                             np.full(5, 1.6), np.zeros(5)])
    return shoulder, torso


# -- end to end -----------------------------------------------------------------------------------
def test_train_reports_counts_and_held_out_and_writes_a_renderable_bundle(corpus, tmp_path):
    out = tmp_path / "model"
    report = train(corpus, out, seed=0, progress=False)
    text = report.text()
    lines = text.splitlines()

    assert lines[0] == f"corpus: {N_LAUGHS} laughs used, 0 skipped"
    counts_line = next(line for line in lines if line.startswith("frames per class: "))
    counts = dict(item.rsplit(" ", 1) for item in counts_line[18:].split(", "))
    assert list(counts) == list(PHONEMES)
    # every frame of every laugh is in one class: frames = floor(duration * 25) + 1 per laugh
    expected_frames = 0
    for wav in corpus.glob("*.wav"):
        info = soundfile.info(str(wav))
        expected_frames += math.floor(info.frames / info.samplerate * 25 + 1e-9) + 1
    assert sum(int(v) for v in counts.values()) == expected_frames

    # 20 % of 6 laughs, rounded: one held-out laugh, named, and both held-out tables
    held = next(line for line in lines if line.startswith("held out ("))
    assert held.startswith("held out (1 laughs): laugh")
    assert report.held_out[0] in held and (corpus / f"{report.held_out[0]}.wav").exists()
    assert any(line.startswith("lips/jaw held-out RMSE") for line in lines)
    assert any(line.startswith("upper face held-out RMSE") for line in lines)
    for group in ("jaw (3)", "inner lip (4-13)", "head (48-50)", "cheeks (39-42)"):
        assert any(line.strip().startswith(group) for line in lines), group
    assert f"(of {N_LAUGHS}): lips/jaw 6, head 6, brows 6, eyelids 6, cheeks 6" in text
    assert "rhythmic movements: shipped defaults" in lines
    assert lines[-1] == f"wrote {out}"

    assert sorted(p.name for p in out.iterdir()) == ["lips.npz", "manifest.json",
                                                     "upper_face.npz"]
    bundle = read_bundle(out)
    assert bundle.lips.d_out == 23
    assert bundle.provenance.n_laughs == N_LAUGHS
    assert bundle.rhythm == DEFAULT_STATISTICS

    animation = render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", model=out)
    ids, values = animation.parameters("fap")
    assert set(LIP_JAW_FAPS) | set(HEAD_FAPS) <= set(ids)
    jaw = values[:, ids.index(3)]
    assert np.all(np.isfinite(values)) and jaw.max() > 0  # the mouth opens
    written = animation.save(tmp_path / "laugh")
    read_fap(written[0])  # the strict Greta rules hold


def test_second_train_onto_the_same_directory_works_and_is_reproducible(corpus, tmp_path):
    out = tmp_path / "model"
    train(corpus, out, seed=1, progress=False)
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    report = train(corpus, out, seed=1, progress=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == first
    assert f"rhythmic movements: kept from {out}" in report.text()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp dir left


# -- refusing foreign directories -----------------------------------------------------------------
def test_foreign_directory_is_refused_before_any_work(corpus, tmp_path):
    target = tmp_path / "thesis"
    target.mkdir()
    (target / "manifest.json").write_text("{}")
    (target / "thesis.tex").write_text("\\chapter{Laughter}")
    with pytest.raises(InputError, match="refusing to replace it"):
        train(tmp_path / "no-such-corpus", target, progress=False)  # refused before the corpus
    with pytest.raises(InputError, match="refusing to replace it"):
        train(corpus, target, progress=False)
    assert (target / "thesis.tex").read_text() == "\\chapter{Laughter}"


def test_bundle_with_an_extra_file_is_refused_and_kept(corpus, tmp_path):
    out = tmp_path / "model"
    train(corpus, out, progress=False)
    (out / "README.txt").write_text("my notes")
    with pytest.raises(InputError) as info:
        train(corpus, out, progress=False)
    assert "README.txt" in str(info.value) and str(out) in str(info.value)
    assert (out / "README.txt").read_text() == "my notes"


def test_cli_refusal_is_one_line_and_exit_status_2(corpus, tmp_path, capsys):
    target = tmp_path / "work"
    target.mkdir()
    (target / "data.csv").write_text("1,2\n")
    assert main(["train", str(corpus), "-o", str(target), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "refusing to replace it" in err
    assert "Traceback" not in err


# -- rhythmic statistics --------------------------------------------------------------------------
def test_retraining_keeps_the_rhythm_fitted_into_the_output(corpus, tmp_path):
    out = tmp_path / "model"
    train(corpus, out, progress=False)
    shoulder, torso = shoulder_stats(3.5)
    fit_rhythm_into(out, shoulder, torso, source="episodes.csv")
    fitted = read_bundle(out)
    rbm_before = fitted.rhythm
    v_before = fitted.episodes.shoulder

    report = train(corpus, out, progress=False)
    after = read_bundle(out)
    assert after.rhythm == rbm_before
    assert after.rhythm.shoulder.mean[1] == pytest.approx(shoulder[:, 1].mean())
    np.testing.assert_array_equal(after.episodes.shoulder, v_before)
    assert f"rhythmic movements: kept from {out}" in report.text()


def test_base_model_wins_over_the_output_rhythm(corpus, tmp_path):
    base = tmp_path / "base"
    train(corpus, base, progress=False)
    shoulder, torso = shoulder_stats(4.2)
    fit_rhythm_into(base, shoulder, torso, source="base.csv")
    out = tmp_path / "model"
    train(corpus, out, progress=False)
    fit_rhythm_into(out, *shoulder_stats(3.3), source="out.csv")

    report = train(corpus, out, base_model=base, progress=False)
    assert read_bundle(out).rhythm == read_bundle(base).rhythm
    assert f"rhythmic movements: from {base}" in report.text()
    assert read_bundle(out).provenance.base_model == str(base)


# -- capture coverage -----------------------------------------------------------------------------
def test_corpus_masking_only_the_jaw_trains_no_face_model(corpus, tmp_path):
    jaw_only = copy_corpus(corpus, tmp_path / "jaw_only")
    keep_only_faps(jaw_only, (3,))
    out = tmp_path / "model"
    report = train(jaw_only, out, progress=False)
    text = report.text()
    assert "lips/jaw 0, head 0, brows 0, eyelids 0, cheeks 0" in text
    assert "lips/jaw: no laugh's .fap masks all 23 lip/jaw FAPs: not trained" in text
    assert "upper face: no laugh's .fap masks the head FAPs 48-50: not trained" in text
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]
    assert "lip/jaw" in " ".join(read_bundle(out).provenance.notes)
    animation = render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", model=out)
    ids, values = animation.parameters("fap")
    assert np.all(values == 0)  # a neutral face, not learned zeros presented as a model


def test_corpus_without_eyelids_and_cheeks_trains_lips_head_and_brows(corpus, tmp_path):
    partial = copy_corpus(corpus, tmp_path / "partial")
    keep_only_faps(partial, LIP_JAW_FAPS + HEAD_FAPS + BROW_FAPS)
    out = tmp_path / "model"
    text = train(partial, out, progress=False).text()
    assert "lips/jaw 6, head 6, brows 6, eyelids 0, cheeks 0" in text
    for group in ("eyelids", "cheeks"):
        assert f"{group}: no laugh's .fap masks all of FAPs" in text
    table = [line.strip() for line in text.splitlines() if line.startswith("  ")]
    assert any(line.startswith("brows (31-38)") for line in table)
    assert not any(line.startswith(("eyelids (19-22)", "cheeks (39-42)")) for line in table)
    assert read_bundle(out).upper_face.param_ids == HEAD_FAPS + BROW_FAPS
    ids, _ = render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", model=out).parameters("fap")
    assert set(BROW_FAPS) <= set(ids) and not set(EYELID_FAPS) & set(ids)


def test_corpus_with_lips_and_head_only_trains_no_upper_face(corpus, tmp_path):
    partial = copy_corpus(corpus, tmp_path / "partial")
    keep_only_faps(partial, LIP_JAW_FAPS + HEAD_FAPS)
    out = tmp_path / "model"
    text = train(partial, out, progress=False).text()
    assert "lips/jaw 6, head 6, brows 0, eyelids 0, cheeks 0" in text
    assert "upper face: only the head is covered: not trained" in text
    assert "upper face held-out RMSE" not in text
    assert sorted(p.name for p in out.iterdir()) == ["lips.npz", "manifest.json"]
    render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab", model=out)


def test_laughs_missing_part_of_the_lips_are_left_out_of_the_lip_models(corpus, tmp_path):
    mixed = copy_corpus(corpus, tmp_path / "mixed")
    victim = sorted(mixed.glob("*.fap"))[0]
    fap = read_fap(victim)
    ids = tuple(i for i in fap.ever_masked if i not in (51, 52))  # outer lip partly missing
    write_animation_file(victim, "fap", fap.name, fap.fps, ids, fap.held()[:, [i - 1 for i in ids]])
    report = train(mixed, tmp_path / "model", progress=False)
    assert report.coverage["lips/jaw"] == N_LAUGHS - 1 and report.coverage["head"] == N_LAUGHS
    assert f"lips/jaw: fitted on the {N_LAUGHS - 1} laughs covering it; not used: {victim.stem}" \
        in report.text()


def test_fragmented_upper_face_coverage_keeps_one_consistent_database(corpus, tmp_path):
    mixed = copy_corpus(corpus, tmp_path / "mixed")
    faps = sorted(mixed.glob("*.fap"))
    for k, path in enumerate(faps):  # half the laughs lack the cheeks, half the brows
        fap = read_fap(path)
        dropped = CHEEK_FAPS if k % 2 == 0 else BROW_FAPS
        ids = tuple(i for i in fap.ever_masked if i not in dropped)
        write_animation_file(path, "fap", fap.name, fap.fps, ids,
                             fap.held()[:, [i - 1 for i in ids]])
    out = tmp_path / "model"
    report = train(mixed, out, progress=False)
    assert report.coverage == {"lips/jaw": 6, "head": 6, "brows": 3, "eyelids": 6, "cheeks": 3}
    text = report.text()
    # a tie between brows and cheeks: the later group in the table (cheeks) is dropped
    assert "cheeks: the laughs masking all of FAPs 39-42 do not also mask all of head, brows, " \
        "eyelids: not trained" in text
    without_brows = ", ".join(p.stem for p in faps[1::2])
    assert "upper face: built from the 3 laughs covering head, brows, eyelids; not used: " \
        f"{without_brows}" in text
    assert read_bundle(out).upper_face.param_ids == HEAD_FAPS + BROW_FAPS + EYELID_FAPS


# -- report warnings ------------------------------------------------------------------------------
def test_report_warns_where_a_model_loses_to_its_baseline():
    report = TrainReport(
        4, [], {}, ["a"],
        lips_rmse={"jaw (3)": (80.0, 70.0), "inner lip (4-13)": (30.0, 33.0)},
        upper_rmse={"head (48-50)": (3000.0, 3400.0), "brows (31-38)": (9.0, 9.0)},
        continuity=(1.0, 5.0),
    )
    text = report.text()
    assert "WARNING: the CGM does not beat the per-phoneme mean on jaw (3)" in text
    assert "inner lip" not in " ".join(line for line in text.splitlines() if "WARNING" in line)
    assert "WARNING: unit selection does not beat random segments on brows (31-38)" in text
    assert "on head (48-50)" not in text
    assert not report.cgm_beats_baseline and not report.unit_selection_beats_random


def test_report_warns_when_joins_are_not_smoother_than_random():
    report = TrainReport(4, [], {}, ["a"], upper_rmse={"head (48-50)": (3000.0, 3400.0)},
                         continuity=(6.0, 5.0))
    assert "WARNING: unit selection joins are not smoother than those of random segments" \
        in report.text()


def test_report_has_no_warning_when_every_model_wins():
    report = TrainReport(4, [], {}, ["a"], lips_rmse={"jaw (3)": (50.0, 70.0)},
                         upper_rmse={"head (48-50)": (3000.0, 3400.0)}, continuity=(1.0, 5.0))
    assert "WARNING" not in report.text()
    assert report.cgm_beats_baseline and report.unit_selection_beats_random


# -- provenance digest ----------------------------------------------------------------------------
def test_corpus_digest_hashes_exactly_the_files_of_each_laugh(corpus, tmp_path):
    odd = copy_corpus(corpus, tmp_path / "odd")
    first = sorted(odd.glob("*.wav"))[0].stem
    for path in sorted(odd.glob(f"{first}.*")):
        path.rename(odd / path.name.replace(first, "la[1]"))
    (odd / "la[1].x.bak").write_text("editor backup")

    def expected():
        digest = hashlib.sha256()
        names = sorted({p.stem for p in odd.glob("*.wav")})
        for name in names:
            for suffix in sorted((".wav", ".TextGrid", ".fap"), key=lambda s: name + s):
                digest.update((name + suffix).encode())
                digest.update((odd / (name + suffix)).read_bytes())
        return digest.hexdigest()

    value = _corpus_digest(load_corpus(odd))
    assert value == expected()
    (odd / "la[1].x.bak").write_text("another backup")
    (odd / "laughs.tsv").write_text("changed index")
    assert _corpus_digest(load_corpus(odd)) == value
    data = bytearray((odd / "la[1].wav").read_bytes())
    data[-1] ^= 0x01  # the lowest bit of the last sample
    (odd / "la[1].wav").write_bytes(bytes(data))
    assert _corpus_digest(load_corpus(odd)) != value


def test_manifest_records_the_digest_of_the_files_used(corpus, tmp_path):
    out = tmp_path / "model"
    train(corpus, out, progress=False)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["provenance"]["corpus_sha256"] == _corpus_digest(load_corpus(corpus))


def test_train_quiet_prints_nothing_and_writes_the_bundle(corpus, tmp_path, capsys):
    from laughsynth.cli import main as cli_main

    target = tmp_path / "quiet_model"
    assert cli_main(["train", str(corpus), "-o", str(target), "-q", "--no-cache",
                     "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert (target / "manifest.json").is_file()
