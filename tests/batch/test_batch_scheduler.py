"""render-batch against an existing Dask scheduler: one started here on 127.0.0.1 (``dask
scheduler`` and ``dask worker`` subprocesses), as a user's cluster would be."""

from __future__ import annotations

import csv
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from laughsynth.cli import main  # noqa: E402

from .conftest import BROKEN, GOOD, UNTRANSCRIBED  # noqa: E402


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _dask() -> list[str]:
    found = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if found is None:
        pytest.skip("no 'dask' command (the batch extra's distributed installs it)")
    return [found]


def _wait_for_port(port: int, processes, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for process in processes:
            assert process.poll() is None, "a dask process exited early"
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise AssertionError(f"the scheduler did not listen on port {port}")


@pytest.mark.slow
def test_a_batch_on_a_scheduler_started_on_localhost(laugh_folder, tmp_path, capsys):
    dask, port = _dask(), _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    scheduler = subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port",
                                         str(port), "--no-dashboard"], **quiet)
    worker = None
    try:
        _wait_for_port(port, [scheduler])
        worker = subprocess.Popen(dask + ["worker", address, "--nthreads", "1", "--nworkers",
                                          "1", "--no-dashboard", "--host", "127.0.0.1"],
                                  **quiet)
        out = tmp_path / "out"
        status = main(["render-batch", str(laugh_folder), "-o", str(out), "--scheduler",
                       address, "--seed", "3", "--quiet"])
        assert status == 1  # the broken laughs failed; the others rendered
        with open(out / "summary.csv", newline="") as handle:
            rows = {Path(r["file"]).name: r["status"] for r in csv.DictReader(handle)}
        assert rows == {**{f"{n}.wav": "ok" for n in (*GOOD, UNTRANSCRIBED)},
                        **{f"{n}.wav": "error" for n in BROKEN}}
        single = tmp_path / "single"
        assert main(["render", str(laugh_folder / "second.wav"), "-t",
                     str(laugh_folder / "second.lab"), "-o", str(single) + "/", "--seed", "3",
                     "--quiet"]) == 0
        for suffix in (".fap", ".bap", ".wav"):
            assert (out / f"second{suffix}").read_bytes() == \
                (single / f"second{suffix}").read_bytes()
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
        for process in (worker, scheduler):
            if process is not None:
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


@pytest.mark.slow  # the client waits its 10 s timeout
def test_an_unreachable_scheduler_is_one_line_and_status_2(laugh_folder, tmp_path, capsys):
    address = f"tcp://127.0.0.1:{_free_port()}"
    assert main(["render-batch", str(laugh_folder), "-o", str(tmp_path / "o"), "--scheduler",
                 address, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("laughsynth: ") and "cannot reach the Dask scheduler" in err
    assert len(err.splitlines()) == 1
