"""Fuzz the training prosody cache's reader: a damaged or foreign entry is never trusted and
never raises (it is measured anew)."""

from __future__ import annotations

import io

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from laughsynth.train_workers import ProsodyCache

FIELDS = ("fps", "f0_hz", "intensity_db", "envelope_db", "envelope_step_s", "duration_s")
VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5),
                   st.lists(st.floats(allow_nan=True), max_size=5), st.text(max_size=5),
                   st.just([[1.0, 2.0], [3.0, 4.0]]))


def _check(cache):
    found = cache.load("k")
    if found is not None:
        prosody, duration = found
        assert np.all(np.isfinite(prosody.f0_hz)) and duration > 0
        assert prosody.f0_hz.shape == prosody.intensity_db.shape


@given(data=st.binary(max_size=600))
def test_random_bytes_as_an_entry(tmp_path, data):
    (tmp_path / "k.npz").write_bytes(data)
    _check(ProsodyCache(tmp_path))


@given(fields=st.dictionaries(st.sampled_from(FIELDS), VALUES), cut=st.integers(0, 2000))
def test_entries_with_wrong_or_missing_fields_or_cut_short(tmp_path, fields, cut):
    buffer = io.BytesIO()
    np.savez(buffer, **{name: np.asarray(value) for name, value in fields.items()})
    raw = buffer.getvalue()
    (tmp_path / "k.npz").write_bytes(raw[:cut] if cut < len(raw) else raw)
    _check(ProsodyCache(tmp_path))
