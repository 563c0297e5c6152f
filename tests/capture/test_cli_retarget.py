"""``laughsynth retarget`` on files, as a user runs it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from laughsynth.cli import main
from laughsynth.io.markers import MarkerTrajectories, write_markers
from laughsynth.io.mpeg4 import read_fap
from laughsynth.synthetic.face_markers import MOVES, face_marker_trajectories

FACE = sorted(MOVES) + [48, 49, 50]


def capture_file(folder, name="take.c3d", drop=()):
    t = np.arange(50) / 25
    values = np.outer(np.sin(2 * np.pi * t), np.linspace(20, 200, len(FACE)))
    values[:8] = 0.0
    capture = face_marker_trajectories(FACE, values, 25.0, capture_fps=100.0, seed=1)
    markers = capture.markers
    keep = [i for i, n in enumerate(markers.names) if n not in drop]
    markers = MarkerTrajectories(tuple(markers.names[i] for i in keep), markers.fps,
                                 markers.positions[:, keep])
    return write_markers(folder / name, markers)


def test_retarget_writes_a_fap_at_the_capture_rate_and_warns(tmp_path, capsys):
    path = capture_file(tmp_path)
    assert main(["retarget", str(path), "-o", str(tmp_path / "out.fap")]) == 0
    fap = read_fap(tmp_path / "out.fap")  # strict: what Greta parses
    assert fap.fps == 100.0 and len(fap.ever_masked) == len(FACE)
    captured = capsys.readouterr()
    assert "wrote" in captured.out and "lips/jaw 23/23" in captured.out
    assert "Greta plays every file at 25 fps" in captured.err


def test_fps_output_folder_and_the_default_name(tmp_path, capsys):
    path = capture_file(tmp_path, "take.markers.csv")
    assert main(["retarget", str(path), "--fps", "25", "-q"]) == 0
    assert read_fap(tmp_path / "take.fap").fps == 25.0
    assert capsys.readouterr().err == ""
    out = f"{tmp_path / 'new'}/"  # a new folder, said with a trailing slash
    assert main(["retarget", str(path), "-o", out, "-q", "--neutral-frame", "0"]) == 0
    assert (tmp_path / "new" / "take.fap").is_file()


def test_a_marker_set_and_a_transcript(tmp_path):
    path = capture_file(tmp_path, "take.trc", drop=("FP5.1",))
    names = [n for n in face_marker_trajectories(FACE, np.zeros((2, len(FACE))), 25.0,
                                                 seed=0).markers.names if n != "FP5.1"]
    markerset = tmp_path / "set.json"
    markerset.write_text(json.dumps({"head": [n for n in names if n.startswith("HEAD")],
                                     "points": {n: n[2:] for n in names if n.startswith("FP")}}))
    lab = tmp_path / "take.lab"
    lab.write_text("0 3000000 sil\n3000000 20000000 a\n")
    assert main(["retarget", str(path), "--markerset", str(markerset), "-t", str(lab),
                 "-o", str(tmp_path / "out"), "-q"]) == 0
    assert 39 not in read_fap(tmp_path / "out.fap").ever_masked  # its marker is missing


@pytest.mark.parametrize("args, problem", [
    (["missing.c3d"], "not found"),
    (["take.c3d", "--neutral-frame", "100000"], "neutral frame"),
    (["take.c3d", "--markerset", "nope.json"], "not found"),
    (["take.c3d", "--units", "m"], "CSV/TSV"),
    (["take.c3d", "-o", "no/such/dir/out"], "does not exist"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch, args, problem):
    monkeypatch.chdir(tmp_path)
    capture_file(tmp_path)
    before = set(tmp_path.iterdir())
    assert main(["retarget", *args]) == 2
    err = capsys.readouterr().err
    assert problem in err and err.count("\n") == 1 and err.startswith("laughsynth: ")
    assert set(tmp_path.iterdir()) == before


def test_the_preview_reads_what_retarget_wrote(tmp_path):
    preview = pytest.importorskip("laughsynth.preview")
    path = capture_file(tmp_path)
    assert main(["retarget", str(path), "--fps", "25", "-q"]) == 0
    motion = preview.load_motion(tmp_path / "take")
    assert motion.faps.shape[0] == read_fap(tmp_path / "take.fap").n_frames
