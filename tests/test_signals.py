"""A real ``laughsynth render`` interrupted, killed and starved of disk: its outputs stay whole."""

import errno
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "corpora" / "example"
SCRIPT = ROOT / "scripts" / "signal_trials.py"
NAMES = ("laugh.fap", "laugh.bap", "laugh.wav")


def render_command(base: Path) -> list[str]:
    return [sys.executable, "-m", "laughsynth", "render", str(EXAMPLE / "laugh.wav"),
            "-t", str(EXAMPLE / "laugh.TextGrid"), "-o", str(base), "-q"]


def old_outputs(folder: Path) -> dict:
    contents = {name: f"old {name}\n".encode() for name in NAMES}
    for name, data in contents.items():
        (folder / name).write_bytes(data)
    return contents


def contents(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("reference")
    subprocess.run(render_command(folder / "laugh"), check=True, cwd=ROOT)
    return contents(folder)


def trials(*args) -> dict:
    proc = subprocess.run([sys.executable, str(SCRIPT), "--json", *args], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode in (0, 1), proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.slow
def test_sigint_and_sigterm_at_random_moments_leave_old_or_new_outputs_only():
    # A signal is sent only if the render is still running when its moment comes: on a loaded
    # machine (the suite's other workers) a render may end first, so more trials run, from
    # other seeds, until at least half of each signal's trials were sent (up to 4 rounds of 10).
    totals: dict = {}
    for seed in (1, 2, 3, 4):
        summary = trials("--trials", "10", "--signals", "INT", "TERM", "--seed", str(seed))
        for name, counts in summary.items():
            assert counts["broken"] == 0, (name, counts)
            assert counts["stray_files"] == 0, (name, counts)
            assert counts["old_complete"] + counts["new_complete"] == counts["trials"]
            total = totals.setdefault(name, dict.fromkeys(
                ("trials", "signal_sent", "old_complete", "new_after_signal"), 0))
            for key in total:
                total[key] += counts[key]
        if all(t["signal_sent"] >= t["trials"] // 2 for t in totals.values()):
            break
    for name, total in totals.items():
        assert total["signal_sent"] >= total["trials"] // 2, (name, total)
    # not vacuous: some signals interrupted the render, some came during or after the save
    assert sum(t["old_complete"] for t in totals.values()) > 0
    assert sum(t["new_after_signal"] for t in totals.values()) > 0


@pytest.mark.slow
def test_after_sigkill_at_random_moments_the_next_render_is_clean():
    counts = trials("--trials", "4", "--signals", "KILL", "--seed", "2")["SIGKILL"]
    assert counts["broken"] == 0 and counts["stray_files"] == 0, counts
    assert counts["new_complete"] == counts["trials"]


@pytest.mark.slow
def test_sigkill_while_writing_then_a_second_render_leaves_the_new_outputs_only(
        tmp_path, reference):
    # the writing lasts a few milliseconds: on a loaded machine this loop may not see it before
    # the render ends, so it tries again (each try from the old outputs)
    for _attempt in range(20):
        old_outputs(tmp_path)
        proc = subprocess.Popen(render_command(tmp_path / "laugh"), cwd=ROOT)
        work = None
        while proc.poll() is None and work is None:  # kill once the first output is written
            for name in os.listdir(tmp_path):
                if name.startswith(".") and os.path.exists(tmp_path / name / "new-0.fap"):
                    work = name
            time.sleep(0.0005)
        proc.kill()
        proc.wait()
        if work is not None and work in os.listdir(tmp_path):  # killed while writing
            break
    else:
        pytest.fail("in 20 renders, none could be killed while it was writing")
    subprocess.run(render_command(tmp_path / "laugh"), check=True, cwd=ROOT)
    assert contents(tmp_path) == reference


def limit_file_size(limit_bytes: int):
    def preexec():  # as `ulimit -f` does: the process itself sets nothing
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return preexec


@pytest.mark.parametrize("limit_bytes, failing", [
    (20_000, "laugh.fap"),
    pytest.param(100_000, "laugh.wav", marks=pytest.mark.slow),  # libsndfile reports no errno
])
def test_a_file_size_limit_is_one_line_naming_the_output(tmp_path, reference, limit_bytes,
                                                          failing):
    assert len(reference[failing]) > limit_bytes  # the limit cuts that very file
    old = old_outputs(tmp_path)
    proc = subprocess.run(render_command(tmp_path / "laugh"), cwd=ROOT, capture_output=True,
                          text=True, preexec_fn=limit_file_size(limit_bytes))
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        f"laughsynth: {tmp_path / failing}: cannot write the output "
        f"({os.strerror(errno.EFBIG)})"]
    assert contents(tmp_path) == old
