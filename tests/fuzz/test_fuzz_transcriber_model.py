"""Fuzz the transcriber-model reader: any JSON in the manifest, mutated array files.

Only :class:`InputError` may escape, as one line naming the directory; whatever reads must be a
model whose arrays have the shapes its states ask for.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

from laughsynth.errors import InputError
from laughsynth.transcriber.model import (
    ARRAYS_FILE,
    TranscriberModel,
    default_transcriber_path,
    read_model,
)

KEYS = ("format", "format_version", "states", "n_features", "n_base_features",
        "context_offsets", "acoustic_weight", "provenance")
JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12),
    lambda children: st.lists(children, max_size=4)
    | st.dictionaries(st.text(max_size=8), children, max_size=4),
    max_leaves=12,
)


@pytest.fixture(scope="module")
def shipped() -> dict:
    root = default_transcriber_path()
    return {p.name: p.read_bytes() for p in root.iterdir()}


def check(directory: Path):
    try:
        model = read_model(directory)
    except InputError as error:
        message = str(error)
        assert "\n" not in message and str(directory) in message
        event("InputError")
        return
    assert isinstance(model, TranscriberModel)
    k = len(model.states)
    assert model.means.shape[0] == k and model.log_transitions.shape == (k, k)
    event("read")


def _write(directory: Path, files: dict):
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)
    for name, data in files.items():
        (directory / name).write_bytes(data)


@given(changes=st.dictionaries(st.sampled_from(KEYS), JSON, min_size=1, max_size=3))
def test_manifests_with_any_json(tmp_path_factory, shipped, changes):
    directory = tmp_path_factory.mktemp("fuzz") / "model"
    manifest = json.loads(shipped["manifest.json"])
    manifest.update(changes)
    _write(directory, {**shipped, "manifest.json": json.dumps(manifest).encode()})
    check(directory)


@given(position=st.integers(min_value=0), data=st.binary(min_size=1, max_size=16),
       truncate=st.booleans())
def test_mutated_array_files(tmp_path_factory, shipped, position, data, truncate):
    directory = tmp_path_factory.mktemp("fuzz") / "model"
    blob = bytearray(shipped[ARRAYS_FILE])
    at = position % len(blob)
    blob = blob[:at] if truncate else blob[:at] + data + blob[at + len(data):]
    _write(directory, {**shipped, ARRAYS_FILE: bytes(blob)})
    check(directory)


@given(name=st.sampled_from(["mean", "scale", "means", "precision", "log_priors",
                             "log_transitions"]),
       shape=st.lists(st.integers(0, 4), max_size=3),
       fill=st.floats(allow_nan=True, allow_infinity=True) | st.integers(-5, 5))
def test_arrays_of_any_shape(tmp_path_factory, shipped, name, shape, fill):
    import io

    directory = tmp_path_factory.mktemp("fuzz") / "model"
    with np.load(io.BytesIO(shipped[ARRAYS_FILE])) as archive:
        arrays = dict(archive)
    arrays[name] = np.full(shape, fill)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    _write(directory, {**shipped, ARRAYS_FILE: buffer.getvalue()})
    check(directory)
