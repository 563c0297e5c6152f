"""Fuzz the render-batch CSV reader (``collect_inputs`` on a ``.csv``): it gives batch items or
a one-line InputError, nothing else."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from laughsynth.batch import collect_inputs
from laughsynth.errors import InputError

CELLS = st.sampled_from(["a.wav", "b.flac", "x/a.wav", "", " ", "a.lab", "\"q,uoted\".wav",
                         "../up.wav", "é.wav", "a.wav\x00", "audio", "transcript"])


@st.composite
def csv_texts(draw) -> str:
    header = draw(st.sampled_from(["audio,transcript", "Audio , Transcript", "transcript,audio",
                                   "audio", "wav,lab", "", "\ufeffaudio,transcript",
                                   "audio,transcript,notes"]))
    rows = draw(st.lists(st.lists(CELLS, min_size=0, max_size=4).map(",".join), max_size=6))
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    return newline.join([header, *rows]) + draw(st.sampled_from(["", newline]))


def _check(tmp_path, path):
    try:
        items = collect_inputs(path, tmp_path / "out")
    except InputError as error:
        assert "\n" not in str(error)
        return
    assert items and all(item.base.parent == tmp_path / "out" for item in items)


@given(text=csv_texts())
def test_near_valid_csv_files(tmp_path, text):
    path = tmp_path / "pairs.csv"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    _check(tmp_path, path)


@given(data=st.binary(max_size=400))
def test_random_bytes_as_a_csv(tmp_path, data):
    path = tmp_path / "pairs.csv"
    path.write_bytes(data)
    _check(tmp_path, path)


def test_a_nul_in_a_path_is_refused_in_one_line(tmp_path):
    path = tmp_path / "pairs.csv"
    path.write_text("audio,transcript\na\x00.wav,a.lab\n")
    with pytest.raises(InputError):
        collect_inputs(path, tmp_path / "out")
