"""End to end through the command line, on files, as a user runs it."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import soundfile

from laughsynth.cli import main
from laughsynth.io.mpeg4 import read_bap, read_fap

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "corpora" / "example"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "laughsynth.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


def write_lab(path, rows):
    path.write_text("".join(f"{int(round(a * 1e7))} {int(round(b * 1e7))} {lab}\n"
                            for a, b, lab in rows))


def burst_rows(rate_hz, duration_s, lead_s=0.3):
    """'h a h a ...' with one burst every 1/rate_hz seconds, silence around it."""
    rows, t, period = [(0.0, lead_s, "sil")], lead_s, 1.0 / rate_hz
    while t + period <= duration_s - lead_s:
        rows += [(t, t + 0.4 * period, "fricative"), (t + 0.4 * period, t + period, "a")]
        t += period
    rows.append((t, duration_s, "sil"))
    return rows


def noise_wav(path, duration_s, rate=16000, level=0.05, seed=0):
    rng = np.random.default_rng(seed)
    soundfile.write(str(path), level * rng.standard_normal(int(duration_s * rate)), rate,
                    subtype="PCM_16")


@pytest.mark.parametrize("transcript", ["laugh.TextGrid", "laugh.lab"])
def test_render_example_writes_files_greta_parses(tmp_path, transcript):
    proc = run_cli("render", EXAMPLE / "laugh.wav", "--transcript", EXAMPLE / transcript,
                   "-o", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    fap, bap = read_fap(tmp_path / "out.fap"), read_bap(tmp_path / "out.bap")
    assert fap.n_frames == bap.n_frames
    info = soundfile.info(str(tmp_path / "out.wav"))
    assert (info.samplerate, info.channels, info.subtype) == (16000, 1, "PCM_16")
    audio_s = soundfile.info(str(EXAMPLE / "laugh.wav")).duration
    assert fap.n_frames >= int(audio_s * 25)
    assert np.abs(bap.column(24)).max() > 0  # the shoulders move
    assert np.all(bap.column(24) * bap.column(25) <= 0)  # mirrored signs, SPEC §9


def test_known_burst_rate_appears_in_the_shoulder_track(tmp_path):
    for rate_hz in (4.0, 5.5):
        lab, wav = tmp_path / f"b{rate_hz}.lab", tmp_path / f"b{rate_hz}.wav"
        write_lab(lab, burst_rows(rate_hz, 8.0))
        noise_wav(wav, 8.0)
        assert main(["render", str(wav), "-t", str(lab), "-o", str(tmp_path / "o"), "-q"]) == 0
        shoulder = read_bap(tmp_path / "o.bap").column(24).astype(float)
        active = shoulder[int(0.5 * 25): int(7.5 * 25)]
        active = active - active.mean()
        n = 8 * len(active)  # zero padding for a finer peak estimate
        spectrum = np.abs(np.fft.rfft(active * np.hanning(len(active)), n))
        freqs = np.fft.rfftfreq(n, 1 / 25)
        band = (freqs >= 3) & (freqs <= 12.5)
        peak = freqs[band][np.argmax(spectrum[band])]
        assert abs(peak - rate_hz) < 25 / len(active), (rate_hz, peak)


def test_same_seed_same_bytes_other_seed_other_phase(tmp_path):
    args = [EXAMPLE / "laugh.wav", "--transcript", EXAMPLE / "laugh.lab"]
    for name, seed in (("a", 3), ("b", 3), ("c", 4)):
        assert main(["render", *map(str, args), "-o", f"{tmp_path / name}/", "--seed",
                     str(seed), "-q"]) == 0
    for suffix in (".fap", ".bap", ".wav"):
        a, b = (tmp_path / d / f"laugh{suffix}" for d in "ab")
        assert a.read_bytes() == b.read_bytes()
    assert (tmp_path / "a/laugh.bap").read_bytes() != (tmp_path / "c/laugh.bap").read_bytes()


def test_silent_recording_renders(tmp_path):
    wav, lab = tmp_path / "quiet.wav", tmp_path / "quiet.lab"
    soundfile.write(str(wav), np.zeros(16000 * 2), 16000, subtype="PCM_16")
    write_lab(lab, [(0.0, 2.0, "sil")])
    assert main(["render", str(wav), "-t", str(lab), "-o", str(tmp_path / "q"), "-q"]) == 0
    bap = read_bap(tmp_path / "q.bap")
    for shoulder_id in (24, 25, 28, 29):  # no laughter: the shoulders do not shake
        assert np.all(bap.column(shoulder_id) == 0)
    assert read_fap(tmp_path / "q.fap").n_frames == bap.n_frames


def _bad(tmp_path, *args):
    before = set(tmp_path.rglob("*"))
    if "-o" not in args:
        args = (*args, "-o", tmp_path / "out")
    proc = run_cli("render", *args)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("laughsynth: ")
    assert set(tmp_path.rglob("*")) == before  # no output, no temporary file left
    return lines[0]


def test_bad_inputs_exit_2_with_one_line_naming_the_file(tmp_path):
    wav, lab = EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab"
    missing = tmp_path / "nope.wav"
    assert "nope.wav" in _bad(tmp_path, missing, "-t", lab)
    garbage = tmp_path / "garbage.wav"
    garbage.write_text("this is not audio")
    assert "garbage.wav" in _bad(tmp_path, garbage, "-t", lab)
    noise = tmp_path / "noise.mp3"  # the MP3 decoder's own complaints must not reach stderr
    noise.write_bytes(np.random.default_rng(0).integers(0, 256, 3000, dtype=np.uint8).tobytes())
    assert "noise.mp3" in _bad(tmp_path, noise, "-t", lab)
    unsorted = tmp_path / "unsorted.lab"
    write_lab(unsorted, [(0.0, 1.0, "a"), (0.5, 2.0, "h")])
    assert "unsorted.lab" in _bad(tmp_path, wav, "-t", unsorted)
    strange = tmp_path / "strange.lab"
    write_lab(strange, [(0.0, 1.0, "zzz")])
    assert "strange.lab" in _bad(tmp_path, wav, "-t", strange)
    other = tmp_path / "other.lab"  # a transcript of a much longer recording
    write_lab(other, [(0.0, 30.0, "a")])
    assert "other.lab" in _bad(tmp_path, wav, "-t", other)
    assert "intensity" in _bad(tmp_path, wav, "-t", lab, "--intensity", "1.5")
    assert "fps" in _bad(tmp_path, wav, "-t", lab, "--fps", "0")
    broken = tmp_path / "broken_model"
    broken.mkdir()
    (broken / "manifest.json").write_text("{not json")
    assert "broken_model" in _bad(tmp_path, wav, "-t", lab, "--model", broken)


def test_never_overwrites_its_input(tmp_path):
    wav = tmp_path / "laugh.wav"
    soundfile.write(str(wav), 0.1 * np.sin(np.arange(44100) / 10), 44100, subtype="PCM_16")
    lab = tmp_path / "laugh.lab"
    write_lab(lab, [(0.0, 1.0, "a")])
    original = wav.read_bytes()
    proc = run_cli("render", wav, "-t", lab)  # default base = tmp/laugh -> laugh.wav
    assert proc.returncode == 2 and "overwrite" in proc.stderr
    assert wav.read_bytes() == original
    assert not (tmp_path / "laugh.fap").exists()


def test_output_errors_are_one_line_and_leave_earlier_outputs_intact(tmp_path):
    wav, lab = EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab"
    assert main(["render", str(wav), "-t", str(lab), "-o", str(tmp_path / "x"), "-q"]) == 0
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    (tmp_path / "x.wav").unlink()
    (tmp_path / "x.wav").mkdir()  # the .wav target is now a directory
    line = _bad(tmp_path, wav, "-t", lab, "-o", tmp_path / "x")
    assert "x.wav" in line and "directory" in line
    assert (tmp_path / "x.fap").read_bytes() == before["x.fap"]  # not half replaced
    (tmp_path / "file").write_text("")
    assert "file" in _bad(tmp_path, wav, "-t", lab, "-o", tmp_path / "file" / "x")


def test_output_into_a_directory_takes_the_audio_name(tmp_path):
    out = tmp_path / "renders"
    out.mkdir()
    assert main(["render", str(EXAMPLE / "laugh.wav"), "-t", str(EXAMPLE / "laugh.lab"),
                 "-o", str(out), "-q"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["laugh.bap", "laugh.fap", "laugh.wav"]


def test_negative_seed_is_bad_input(tmp_path):
    assert "seed" in _bad(tmp_path, EXAMPLE / "laugh.wav", "-t", EXAMPLE / "laugh.lab",
                          "--seed", "-1")


def test_every_track_starts_and_ends_neutral_and_head_goes_out_as_bap(tmp_path):
    assert main(["render", str(EXAMPLE / "laugh.wav"), "-t", str(EXAMPLE / "laugh.TextGrid"),
                 "-o", str(tmp_path / "n"), "-q"]) == 0
    fap, bap = read_fap(tmp_path / "n.fap"), read_bap(tmp_path / "n.bap")
    for parsed in (fap, bap):
        assert np.all(parsed.held()[0] == 0) and np.all(parsed.held()[-1] == 0)
    for fap_id, bap_id in ((48, 50), (49, 49), (50, 48)):  # SPEC §9 mapping, same values
        assert np.abs(fap.column(fap_id)).max() > 0
        np.testing.assert_array_equal(bap.column(bap_id), fap.column(fap_id))


def test_api_takes_integer_pcm_like_the_file(tmp_path):
    import laughsynth

    pcm, rate = soundfile.read(str(EXAMPLE / "laugh.wav"), dtype="int16")
    from_file = laughsynth.render(EXAMPLE / "laugh.wav", EXAMPLE / "laugh.lab")
    from_pcm = laughsynth.render((pcm, rate), EXAMPLE / "laugh.lab")
    assert from_pcm.meta.intensity == pytest.approx(from_file.meta.intensity)
    with pytest.raises(laughsynth.InputError, match="transpose"):
        laughsynth.render((np.zeros((2, 16000)), 16000), EXAMPLE / "laugh.lab")


def test_output_path_with_a_trailing_slash_is_a_directory(tmp_path):
    out = tmp_path / "new_dir"
    assert main(["render", str(EXAMPLE / "laugh.wav"), "-t", str(EXAMPLE / "laugh.lab"),
                 "-o", str(out) + "/", "-q"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["laugh.bap", "laugh.fap", "laugh.wav"]


def test_every_commands_help_states_each_default_once_and_never_none(capsys):
    import re

    from laughsynth.cli import _build_parser

    parser = _build_parser()
    commands = next(action for action in parser._actions
                    if isinstance(action, __import__("argparse")._SubParsersAction)).choices
    assert {"render", "render-batch", "train"} <= set(commands)
    for name, command in commands.items():
        text = " ".join(command.format_help().split())  # one line: help wraps anywhere
        assert "(default: None)" not in text, name
        assert "(default: False)" not in text, name
        for option_help in re.split(r"\s(?=--?[a-z])", text):
            assert option_help.count("default:") <= 1, (name, option_help)


def test_tier_is_taken_by_name_or_by_0_based_index(tmp_path, capsys):
    textgrid = EXAMPLE / "laugh.TextGrid"
    outputs = []
    for tier in ("phonemes", "0"):
        base = tmp_path / f"tier_{tier}"
        assert main(["render", str(EXAMPLE / "laugh.wav"), "-t", str(textgrid), "--tier", tier,
                     "-o", str(base), "-q"]) == 0
        outputs.append(read_fap(base.with_suffix(".fap")).values)
    np.testing.assert_array_equal(outputs[0], outputs[1])
    # an index past the tiers is bad input, named in one line
    assert main(["render", str(EXAMPLE / "laugh.wav"), "-t", str(textgrid), "--tier", "5",
                 "-o", str(tmp_path / "none"), "-q"]) == 2
    assert "laugh.TextGrid" in capsys.readouterr().err
