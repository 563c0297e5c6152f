"""Marker captures in a training corpus: paired, retargeted on the fly, checked like a .fap; and
training on them against training on the FAPs they were made from."""

from __future__ import annotations

import json

import numpy as np
import pytest
import soundfile

from laughsynth.capture.corpus import corpus_marker_motion
from laughsynth.io.corpus import load_corpus
from laughsynth.io.markers import write_markers
from laughsynth.io.mpeg4 import write_animation_file
from laughsynth.parameters import LIP_JAW_FAPS, UPPER_FACE_FAPS
from laughsynth.synthetic.face_markers import (
    FACE_DISTANCES_M,
    MOVES,
    face_marker_trajectories,
    make_marker_corpus,
)

RATE = 16000
FACE = sorted(MOVES) + [48, 49, 50]


def write_laugh(folder, name, suffix, duration_s=2.0, seed=0):
    t = np.arange(int(duration_s * RATE)) / RATE
    soundfile.write(str(folder / f"{name}.wav"), 0.3 * np.sin(2 * np.pi * 220 * t), RATE,
                    subtype="PCM_16")
    (folder / f"{name}.lab").write_text(f"0 3000000 sil\n3000000 {int(duration_s * 1e7)} a\n")
    n = int(duration_s * 25)
    frames = np.arange(n) / 25
    values = np.outer(np.sin(2 * np.pi * 1.5 * frames), np.linspace(50, 200, len(FACE)))
    values[frames < 0.3] = 0.0  # still in the leading silence
    capture = face_marker_trajectories(FACE, values, 25.0, capture_fps=100.0, seed=seed)
    return write_markers(folder / f"{name}{suffix}", capture.markers)


def test_captures_of_every_format_are_retargeted_and_checked(tmp_path):
    for k, suffix in enumerate((".c3d", ".trc", ".markers.csv", ".markers.tsv")):
        write_laugh(tmp_path, f"laugh{k}", suffix, seed=k)
    corpus = load_corpus(tmp_path, marker_motion=corpus_marker_motion)
    assert [r.name for r in corpus.recordings] == ["laugh0", "laugh1", "laugh2", "laugh3"]
    assert corpus.skipped == []
    for recording in corpus.recordings:
        assert set(LIP_JAW_FAPS) | set(UPPER_FACE_FAPS) <= set(recording.fap.ever_masked)
        assert recording.fap.fps == 100.0
        assert recording.fap_path.name.startswith(recording.name)
    # each capture's short gaps are reported in one line per laugh
    assert all("retargeted" in note for note in corpus.notes if "gap" in note)


def test_a_bad_capture_skips_its_laugh_only_and_no_retargeter_skips_captures(tmp_path):
    write_laugh(tmp_path, "good", ".c3d")
    write_laugh(tmp_path, "bad", ".trc")
    (tmp_path / "bad.trc").write_text("PathFileType\t4\n")
    corpus = load_corpus(tmp_path, marker_motion=corpus_marker_motion)
    assert [r.name for r in corpus.recordings] == ["good"]
    assert corpus.skipped[0][0] == "bad" and "bad.trc" in corpus.skipped[0][1]
    with pytest.raises(Exception, match="marker_motion"):
        load_corpus(tmp_path)


def test_a_fap_beside_a_capture_wins_with_a_note(tmp_path):
    write_laugh(tmp_path, "take", ".c3d")
    write_animation_file(tmp_path / "take.fap", "fap", "take", 25.0, [3], np.ones((51, 1)))
    corpus = load_corpus(tmp_path, marker_motion=corpus_marker_motion)
    assert corpus.recordings[0].fap_path.name == "take.fap"
    assert any("take.c3d not retargeted" in note for note in corpus.notes)


def test_the_corpus_marker_set_applies_and_is_one_of_the_files_read(tmp_path):
    path = write_laugh(tmp_path, "take", ".c3d")
    names = [n for n in _names(path)]
    markerset = {"head": [n for n in names if n.startswith("HEAD")],
                 "points": {n: n[2:] for n in names if n.startswith("FP")},
                 "face_distances_m": {"MNS0": 2 * FACE_DISTANCES_M["MNS"]}}
    plain = load_corpus(tmp_path, marker_motion=corpus_marker_motion).recordings[0]
    (tmp_path / "markerset.json").write_text(json.dumps(markerset))
    halved = load_corpus(tmp_path, marker_motion=corpus_marker_motion).recordings[0]
    assert tmp_path / "markerset.json" in halved.files
    jaw = plain.fap.column(3)
    assert np.max(np.abs(halved.fap.column(3) - jaw / 2)) <= 1  # integers, rounded


def _names(path):
    from laughsynth.io.markers import read_markers

    return read_markers(path).names


@pytest.mark.slow
def test_training_on_captures_reports_what_training_on_their_faps_does(tmp_path):
    from laughsynth.training import train

    make_marker_corpus(tmp_path / "markers", n=12, seed=0, fap_dir=tmp_path / "fap")
    on_markers = train(tmp_path / "markers", tmp_path / "m1", progress=False)
    on_faps = train(tmp_path / "fap", tmp_path / "m2", progress=False)
    assert on_markers.held_out == on_faps.held_out and on_markers.skipped == []
    assert on_markers.coverage == on_faps.coverage
    # the capture adds 0.3 mm of noise per marker: the lip error may grow by what that noise is
    # in FAPU (0.3 mm / MNS = 14 FAPU), with the head's removal, and by no more
    floor = 3e-4 / (FACE_DISTANCES_M["MNS"] / 1024)
    for group, (cgm, mean) in on_markers.lips_rmse.items():
        cgm_faps, mean_faps = on_faps.lips_rmse[group]
        for marker_rmse, fap_rmse in ((cgm, cgm_faps), (mean, mean_faps)):
            extra = np.sqrt(max(0.0, marker_rmse**2 - fap_rmse**2))
            assert extra < 2.5 * floor, (group, marker_rmse, fap_rmse)
    assert set(on_markers.upper_rmse) == set(on_faps.upper_rmse)
