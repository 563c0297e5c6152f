"""The FAP/BAP writer's two ways of writing integers (a table of str(v), %-formatting) write the
same file, and it holds Python's str() of every rounded value."""

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from laughsynth.io import mpeg4

LIMIT = 2**15 - 1
TABLE = np.array([str(v) for v in range(-LIMIT, LIMIT + 1)], dtype=object)


def _formatted(ids, values, table) -> str:
    with mock.patch.object(mpeg4, "_decimal_table", lambda largest, n_values: table):
        return mpeg4.format_animation_file("fap", "x", 25, ids, values)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 2000), st.integers(0, 2**32 - 1), st.sampled_from([1, 10, 3e4]))
def test_a_file_is_the_same_whichever_way_its_numbers_were_written(n_frames, seed, scale):
    rng = np.random.default_rng(seed)
    values = rng.uniform(-scale, scale, size=(n_frames, 3))
    ids = (3, 48, 19)
    plain = _formatted(ids, values, None)
    assert _formatted(ids, values, TABLE) == plain
    # what the file says is the rounded values, frame by frame (SPEC: integers, frames 0..n-1)
    lines = plain.splitlines()
    ints = np.rint(values).astype(np.int64)[:, np.argsort(ids)]
    for k in (0, n_frames // 2, n_frames - 1):
        assert lines[1 + 2 * k] == " ".join("1" if t in ids else "0" for t in range(1, 70))
        assert lines[2 + 2 * k].split() == [str(k), *map(str, ints[k].tolist())]


def test_the_table_is_made_once_enough_values_were_written(monkeypatch):
    monkeypatch.setattr(mpeg4, "_DECIMAL_TABLES", {})
    monkeypatch.setattr(mpeg4, "_VALUES_WITHOUT_TABLE", {})
    assert mpeg4._decimal_table(500, 100) is None  # a short file: %-formatted
    assert mpeg4._decimal_table(mpeg4._TABLE_LIMIT + 1, 10**9) is None  # beyond the table
    table = mpeg4._decimal_table(500, 4096)  # 2 x 2047 entries' worth written: made now
    assert table is not None and table.size == 2 * 1023 + 1
    assert table[0] == "-1023" and table[1023] == "0" and table[-1] == "1023"
    assert mpeg4._decimal_table(1000, 1) is table  # and kept
    assert mpeg4._decimal_table(1024, 1) is None  # a larger one is not made yet
