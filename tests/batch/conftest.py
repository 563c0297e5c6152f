"""A folder of laughs for the batch tests: two good ones, one without a transcript (transcribed
automatically), a broken audio file, and a transcript that does not fit its audio."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "corpora" / "example"
GOOD = ("first", "second")
UNTRANSCRIBED = "lonely"
BROKEN = {"broken": "cannot read audio", "misfit": "transcript"}


@pytest.fixture
def laugh_folder(tmp_path) -> Path:
    folder = tmp_path / "in"
    folder.mkdir()
    for name in GOOD:
        shutil.copy(EXAMPLE / "laugh.wav", folder / f"{name}.wav")
        shutil.copy(EXAMPLE / "laugh.lab", folder / f"{name}.lab")
    (folder / "broken.wav").write_bytes(b"RIFF\x00\x00\x00\x00WAVEnot really")
    shutil.copy(EXAMPLE / "laugh.lab", folder / "broken.lab")
    shutil.copy(EXAMPLE / "laugh.wav", folder / "lonely.wav")
    shutil.copy(EXAMPLE / "laugh.wav", folder / "misfit.wav")
    # a transcript ten times longer than its 4.2 s audio: refused, not padded
    (folder / "misfit.lab").write_text("0 400000000 a\n")
    (folder / "notes.md").write_text("not a laugh")
    return folder
