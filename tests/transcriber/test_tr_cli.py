"""``transcribe``, ``train-transcriber`` and ``render`` without a transcript, on files."""

from pathlib import Path

import numpy as np
import pytest

from laughsynth.cli import main
from laughsynth.io.transcripts import read_transcript
from laughsynth.synthetic import make_laugh, voices, write_laugh

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "corpora" / "example" / "laugh.wav"


def test_transcribe_writes_a_textgrid_with_the_airflow_tier(tmp_path, capsys):
    out = tmp_path / "laugh.TextGrid"
    assert main(["transcribe", str(EXAMPLE), "-o", str(out)]) == 0
    text = out.read_text("utf-8")
    assert 'name = "phonemes"' in text and 'name = "airflow"' in text
    script = read_transcript(out)  # the airflow tier sets the inhalation flags on reading
    assert any(s.inhaled for s in script.segments)
    assert "bursts" in capsys.readouterr().out


@pytest.mark.parametrize("suffix", [".lab", ".json"])
def test_transcribe_other_formats_read_back(tmp_path, suffix):
    out = tmp_path / f"laugh{suffix}"
    assert main(["transcribe", str(EXAMPLE), "-o", str(out), "-q"]) == 0
    grid = tmp_path / "laugh.TextGrid"
    main(["transcribe", str(EXAMPLE), "-o", str(grid), "-q"])
    assert read_transcript(out).phonemes == read_transcript(grid).phonemes


@pytest.mark.parametrize("args, message", [
    (["-o", "{tmp}/x.txt"], ".TextGrid, .lab or .json"),
    (["-o", "{tmp}/missing/x.lab"], "folder does not exist"),
    (["-o", "{tmp}/x.lab", "--model", "{tmp}"], "transcriber"),
])
def test_transcribe_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, message):
    args = [a.format(tmp=tmp_path) for a in args]
    assert main(["transcribe", str(EXAMPLE), *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("x.*"))


def test_transcribe_missing_audio(tmp_path, capsys):
    assert main(["transcribe", str(tmp_path / "none.wav"), "-o", str(tmp_path / "x.lab")]) == 2
    assert "not found" in capsys.readouterr().err


def test_render_without_transcript_says_so_and_keeps_it(tmp_path, capsys):
    kept = tmp_path / "auto.TextGrid"
    assert main(["render", str(EXAMPLE), "-o", f"{tmp_path}/", "--save-transcript",
                 str(kept)]) == 0
    err = capsys.readouterr().err
    assert "transcribed" in err and "automatically" in err and str(kept) in err
    assert (tmp_path / "laugh.fap").is_file() and (tmp_path / "laugh.bap").is_file()
    assert len(read_transcript(kept)) > 3


def test_save_transcript_needs_an_automatic_one(tmp_path, capsys):
    grid = ROOT / "corpora" / "example" / "laugh.TextGrid"
    status = main(["render", str(EXAMPLE), "-t", str(grid), "-o", f"{tmp_path}/",
                   "--save-transcript", str(tmp_path / "x.lab")])
    assert status == 2 and "--save-transcript" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_train_transcriber_on_a_small_corpus(tmp_path, capsys):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    speakers = voices(3, seed=4)
    for k, voice in enumerate(speakers):
        plan, samples = make_laugh(voice, seed=k, sample_rate=16000, n_bouts=2)
        wav, lab, _grid = write_laugh(corpus / f"laugh{k}", plan, samples, 16000)
        lab.unlink()  # one transcript per laugh: the TextGrid, with its airflow tier
    model = tmp_path / "model"
    assert main(["train-transcriber", str(corpus), "-o", str(model), "--held-out", "0.34"]) == 0
    out = capsys.readouterr().out
    assert "held out 1" in out and "frame accuracy" in out
    script = tmp_path / "x.json"
    assert main(["transcribe", str(corpus / "laugh0.wav"), "-o", str(script), "--model",
                 str(model), "-q"]) == 0
    assert np.isclose(read_transcript(script).duration,
                      read_transcript(corpus / "laugh0.TextGrid").duration, atol=0.01)


def test_train_transcriber_on_no_corpus(tmp_path, capsys):
    assert main(["train-transcriber", str(tmp_path), "-o", str(tmp_path / "m")]) == 2
    assert "no laugh" in capsys.readouterr().err


def test_save_transcript_with_a_bad_suffix_renders_nothing(tmp_path, capsys):
    status = main(["render", str(EXAMPLE), "-o", f"{tmp_path}/", "--save-transcript",
                   str(tmp_path / "x.txt")])
    assert status == 2 and ".TextGrid, .lab or .json" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_save_transcript_may_go_into_the_folder_render_makes(tmp_path, capsys):
    out = tmp_path / "new"
    kept = out / "laugh.lab"
    assert main(["render", str(EXAMPLE), "-o", f"{out}/", "--save-transcript", str(kept),
                 "-q"]) == 0
    assert (out / "laugh.fap").is_file() and len(read_transcript(kept)) > 3


def test_save_transcript_into_another_missing_folder_is_refused(tmp_path, capsys):
    status = main(["render", str(EXAMPLE), "-o", f"{tmp_path}/new/", "--save-transcript",
                   str(tmp_path / "elsewhere" / "laugh.lab")])
    assert status == 2 and "folder does not exist" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
