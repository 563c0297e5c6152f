"""render-batch on a real (in-process) Dask LocalCluster: bad files reported, the batch goes
on, a rerun resumes, the files are those of single ``laughsynth render`` runs."""

from __future__ import annotations

import csv
import shutil

import pytest

pytest.importorskip("distributed")

from laughsynth.batch import (  # noqa: E402
    SUMMARY_COLUMNS,
    BatchOptions,
    collect_inputs,
    run_batch,
    write_summary,
)
from laughsynth.cli import main  # noqa: E402
from laughsynth.errors import InputError  # noqa: E402

from .conftest import BROKEN, EXAMPLE, GOOD, UNTRANSCRIBED  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _summary(outdir):
    with open(outdir / "summary.csv", newline="") as handle:
        reader = csv.DictReader(handle)
        assert tuple(reader.fieldnames) == SUMMARY_COLUMNS
        return {row["file"].rsplit("/", 1)[-1]: row for row in reader}


def _batch(folder, outdir, **options):
    items = collect_inputs(folder, outdir)
    outdir.mkdir(exist_ok=True)
    result = run_batch(items, BatchOptions(**options), workers=2, progress=False,
                       processes=False)
    write_summary(outdir, result.rows)
    return _summary(outdir)


@pytest.mark.slow
def test_a_batch_reports_bad_files_resumes_and_matches_single_renders(laugh_folder, tmp_path,
                                                                      capsys):
    out = tmp_path / "out"
    rows = _batch(laugh_folder, out, seed=7)
    assert set(rows) == {f"{n}.wav" for n in (*GOOD, UNTRANSCRIBED, *BROKEN)}  # no notes.md
    for name in GOOD:
        row = rows[f"{name}.wav"]
        assert row["status"] == "ok" and row["error"] == ""
        # 4.169 s and the 0.5 s release at 25 fps, the frame at the very end included
        assert int(row["frames"]) == 117
        assert float(row["seconds"]) > 0
    for name, reason in BROKEN.items():
        row = rows[f"{name}.wav"]
        assert row["status"] == "error" and reason in row["error"] and row["frames"] == ""
        assert "\n" not in row["error"]
        assert not list(out.glob(f"{name}.*"))  # nothing partial
    # the very files a single render with the same seed writes
    single = tmp_path / "single"
    single.mkdir()
    assert main(["render", str(laugh_folder / "first.wav"), "-t",
                 str(laugh_folder / "first.lab"), "-o", str(single / "first"), "--seed", "7",
                 "--quiet"]) == 0
    for suffix in (".fap", ".bap", ".wav"):
        assert (out / f"first{suffix}").read_bytes() == (single / f"first{suffix}").read_bytes()
    # a laugh without a transcript: transcribed automatically, as a render without -t does
    assert rows[f"{UNTRANSCRIBED}.wav"]["status"] == "ok"
    assert main(["render", str(laugh_folder / f"{UNTRANSCRIBED}.wav"), "-o",
                 str(single / UNTRANSCRIBED), "--seed", "7", "--quiet"]) == 0
    for suffix in (".fap", ".bap", ".wav"):
        assert (out / f"{UNTRANSCRIBED}{suffix}").read_bytes() == \
            (single / f"{UNTRANSCRIBED}{suffix}").read_bytes()
    # the same laugh under another name: the same frames, the name in the header aside
    first, second = ((out / f"{n}.fap").read_text().split("\n", 1) for n in GOOD)
    assert first[0].replace("first", "second") == second[0] and first[1] == second[1]
    # a rerun skips what is done (frames kept from the first summary) and retries the rest
    stamps = {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.name != "summary.csv"}
    shutil.copy(EXAMPLE / "laugh.wav", laugh_folder / "broken.wav")  # one fixed meanwhile
    again = _batch(laugh_folder, out, seed=7)
    for name in GOOD:
        assert again[f"{name}.wav"]["status"] == "skipped"
        assert again[f"{name}.wav"]["frames"] == "117"
    assert again["broken.wav"]["status"] == "ok"
    assert again["misfit.wav"]["status"] == "error"
    assert all(out.joinpath(n).stat().st_mtime_ns == t for n, t in stamps.items())


def test_a_csv_lists_pairs_relative_to_itself_and_a_glob_finds_audio(laugh_folder, tmp_path):
    sheet = laugh_folder / "pairs.csv"
    sheet.write_text("audio,transcript\nfirst.wav,second.lab\nlonely.wav,\n")
    items = collect_inputs(sheet, tmp_path / "out")
    assert [(i.audio.name, i.transcript and i.transcript.name) for i in items] == [
        ("first.wav", "second.lab"), ("lonely.wav", None)]
    assert items[0].base == tmp_path / "out" / "first"
    found = collect_inputs(str(laugh_folder / "*n*.wav"), tmp_path / "out")
    assert [i.audio.name for i in found] == ["broken.wav", "lonely.wav", "second.wav"]


@pytest.mark.parametrize("make, message", [
    (lambda d: d / "nothing-here", "not a directory, a glob pattern or a .csv file"),
    (lambda d: str(d / "*.flac"), "no audio files match"),
    (lambda d: _write(d / "bad.csv", "wav,lab\na.wav,a.lab\n"), "must name the columns"),
    (lambda d: _write(d / "twice.csv", "audio,transcript\na/x.wav,x.lab\nb/x.wav,x.lab\n"),
     "would both write"),
])
def test_inputs_that_name_no_batch_are_refused_in_one_line(tmp_path, make, message):
    with pytest.raises(InputError, match=message) as caught:
        collect_inputs(make(tmp_path), tmp_path / "out")
    assert "\n" not in str(caught.value)


def _write(path, text):
    path.write_text(text)
    return path


@pytest.mark.slow
def test_the_command_exits_1_when_a_laugh_failed_and_prints_each_failure(laugh_folder, tmp_path,
                                                                         capsys):
    for name in ("broken", UNTRANSCRIBED, "misfit"):
        for path in laugh_folder.glob(f"{name}.*"):
            path.unlink()
    assert main(["render-batch", str(laugh_folder), "-o", str(tmp_path / "o"), "--workers",
                 "1", "--quiet"]) == 0
    (laugh_folder / "third.wav").write_bytes(b"nonsense")
    (laugh_folder / "third.lab").write_text("0 100 a\n")
    assert main(["render-batch", str(laugh_folder), "-o", str(tmp_path / "o"), "--workers",
                 "1", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err.count("laughsynth: ") == 1 and "third.wav" in err and "cannot read audio" in err
    assert main(["render-batch", str(tmp_path / "missing"), "-o", str(tmp_path / "o")]) == 2
