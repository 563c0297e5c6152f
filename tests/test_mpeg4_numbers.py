"""The FAP/BAP writer's two ways of writing integers (tables of fixed-width fields, %-formatting)
write the same file, and it holds Python's str() of every rounded value."""

from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from laughsynth.io import mpeg4


def _fresh_tables(monkeypatch):
    monkeypatch.setattr(mpeg4, "_FIELD_TABLES", {})
    monkeypatch.setattr(mpeg4, "_VALUES_WITHOUT_TABLE", {})


def _table(limit):
    with mock.patch.object(mpeg4, "_FIELD_TABLES", {}), \
            mock.patch.object(mpeg4, "_VALUES_WITHOUT_TABLE", {}):
        return mpeg4._field_tables(limit, 10**9)


TABLES = _table(2**15 - 1)


def _formatted(ids, values, tables) -> str:
    with mock.patch.object(mpeg4, "_field_tables", lambda largest, n_values: tables):
        return mpeg4.format_animation_file("fap", "x", 25, ids, values)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 2000), st.integers(0, 2**32 - 1), st.sampled_from([1, 10, 3e4]))
def test_a_file_is_the_same_whichever_way_its_numbers_were_written(n_frames, seed, scale):
    rng = np.random.default_rng(seed)
    values = rng.uniform(-scale, scale, size=(n_frames, 3))
    ids = (3, 48, 19)
    plain = _formatted(ids, values, None)
    assert _formatted(ids, values, TABLES) == plain
    # what the file says is the rounded values, frame by frame (SPEC: integers, frames 0..n-1)
    lines = plain.splitlines()
    ints = np.rint(values).astype(np.int64)[:, np.argsort(ids)]
    for k in (0, n_frames // 2, n_frames - 1):
        assert lines[1 + 2 * k] == " ".join("1" if t in ids else "0" for t in range(1, 70))
        assert lines[2 + 2 * k].split() == [str(k), *map(str, ints[k].tolist())]


def test_a_file_without_parameters_is_the_same_both_ways():
    assert _formatted((), np.zeros((3, 0)), TABLES) == _formatted((), np.zeros((3, 0)), None)


@pytest.mark.parametrize("limit", [1023, 2**19 - 1])
def test_every_field_is_str_of_its_value_then_its_separator(limit):
    spaced, ended, made = _table(limit)
    assert made == limit and spaced.size == ended.size == 2 * limit + 1
    # the raw 8 bytes of every field: the digits, the separator, then NUL padding (deleted
    # when written)
    for table, separator in ((spaced, " "), (ended, "\n")):
        expected = b"".join(f"{v}{separator}".encode().ljust(8, b"\0")
                            for v in range(-limit, limit + 1))
        assert table.tobytes() == expected


def test_a_table_is_made_once_enough_values_were_written(monkeypatch):
    _fresh_tables(monkeypatch)
    assert mpeg4._field_tables(500, 100) is None  # a short file: %-formatted
    assert mpeg4._field_tables(mpeg4._TABLE_LIMIT + 1, 10**9) is None  # beyond the tables
    tables = mpeg4._field_tables(500, 1000)  # 1,100 values written: half of 2,047 entries
    assert tables is not None and tables[2] == 1023
    assert mpeg4._field_tables(1000, 1) is tables  # and kept
    assert mpeg4._field_tables(1024, 1) is None  # a larger one is not made yet
