"""Fuzz the Praat TextGrid reader: only a well-formed Transcript or a one-line InputError."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st
from transcript_strategies import (
    UNKNOWN,
    check_reads_or_refuses,
    encode,
    encodings,
    labels,
    mutated,
    odd_number_texts,
    one_in,
    time_pairs,
)

HEADER = 'File type = "ooTextFile"\nObject class = "TextGrid"\n\n'
LONG = Path(__file__).resolve().parents[1] / "data" / "transcripts" / "avlc_long.TextGrid"
TIERS = st.sampled_from([None, None, 0, 1, 2, "phonemes", "airflow", "nope", -1])
AIRFLOW_TIERS = st.sampled_from(["auto", "auto", None, 0, 1, "airflow", "nope"])


def quoted(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


@st.composite
def tiers(draw, clean: bool):
    """(class, name, [(start text, end text, label)]) for one to three tiers."""
    out = []
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        point = draw(one_in(5))
        name = draw(st.one_of(st.sampled_from(["phonemes", "airflow", "events"]),
                              st.text(max_size=6)))
        pairs = draw(time_pairs(clean=clean))
        if name == "airflow":
            marks = st.sampled_from(["e", "i", "", "E", "I"] + ([] if clean else ["x"]))
        else:
            marks = labels()
        entries = [(a, a if point else b, draw(marks)) for a, b in pairs]
        out.append(("TextTier" if point else "IntervalTier", name, entries))
    return out


def long_format(grid_bounds, tier_list, sizes) -> str:
    lines = [HEADER + f"xmin = {grid_bounds[0]}", f"xmax = {grid_bounds[1]}",
             "tiers? <exists>", f"size = {sizes[0]}", "item []:"]
    for k, ((kind, name, entries), size) in enumerate(zip(tier_list, sizes[1:]), start=1):
        noun = "points" if kind == "TextTier" else "intervals"
        lines += [f"    item [{k}]:", f"        class = {quoted(kind)}",
                  f"        name = {quoted(name)}", f"        xmin = {grid_bounds[0]}",
                  f"        xmax = {grid_bounds[1]}", f"        {noun}: size = {size}"]
        for j, (start, end, label) in enumerate(entries, start=1):
            lines.append(f"        {noun} [{j}]:")
            if kind == "TextTier":
                lines += [f"            number = {start}", f"            mark = {quoted(label)}"]
            else:
                lines += [f"            xmin = {start}", f"            xmax = {end}",
                          f"            text = {quoted(label)}"]
    return "\n".join(lines) + "\n"


def short_format(grid_bounds, tier_list, sizes) -> str:
    lines = [HEADER + str(grid_bounds[0]), str(grid_bounds[1]), "<exists>", str(sizes[0])]
    for (kind, name, entries), size in zip(tier_list, sizes[1:]):
        lines += [quoted(kind), quoted(name), str(grid_bounds[0]), str(grid_bounds[1]), str(size)]
        for start, end, label in entries:
            lines += [start] if kind == "TextTier" else [start, end]
            lines.append(quoted(label))
    return "\n".join(lines) + "\n"


@st.composite
def textgrid_files(draw) -> str:
    """Long or short text TextGrids: real labels, airflow tiers, now and then wrong counts,
    odd bounds and cuts."""
    clean = draw(st.booleans())  # half the files: no broken number, count or cut
    tier_list = draw(tiers(clean))
    sizes = [len(tier_list)] + [len(entries) for _, _, entries in tier_list]
    grid_bounds = ["0", "100"]
    if not clean:
        if draw(st.booleans()):
            k = draw(st.integers(min_value=0, max_value=len(sizes) - 1))
            sizes[k] = draw(st.sampled_from([sizes[k] + 1, max(sizes[k] - 1, 0), 10**12,
                                             -1, "2.5", "1e3", "x"]))
        if draw(st.booleans()):
            grid_bounds[draw(st.integers(min_value=0, max_value=1))] = draw(odd_number_texts())
    form = long_format if draw(st.booleans()) else short_format
    text = form(grid_bounds, tier_list, sizes)
    return text if clean else draw(mutated(text))


@given(content=textgrid_files(), encoding=encodings(), tier=TIERS, airflow_tier=AIRFLOW_TIERS,
       unknown=UNKNOWN)
def test_near_valid_textgrids(tmp_path, content, encoding, tier, airflow_tier, unknown):
    path = tmp_path / "fuzz.TextGrid"
    path.write_bytes(encode(content, encoding))
    check_reads_or_refuses(path, tier=tier, airflow_tier=airflow_tier, unknown=unknown)


TOKENS = st.one_of(
    st.sampled_from(['"IntervalTier"', '"TextTier"', '"h"', '""', "<exists>", "<absent>",
                     "[1]", "! comment\n", "xmin =", "intervals: size =", '"', "<", "["]),
    odd_number_texts(),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(min_value=-3, max_value=12).map(str),
    st.text(max_size=5).map(quoted),
)


@given(tokens=st.lists(TOKENS, max_size=60), separator=st.sampled_from([" ", "\n", "\r\n"]))
def test_praat_token_soup(tmp_path, tokens, separator):
    # a valid header followed by any sequence of Praat's numbers, texts, flags and comments
    path = tmp_path / "fuzz.TextGrid"
    path.write_text(HEADER + separator.join(tokens), encoding="utf-8")
    check_reads_or_refuses(path)


@given(data=st.binary(max_size=600),
       prefix=st.sampled_from([b"", HEADER.encode(), b"ooBinaryFile", b"{", b"\xef\xbb\xbf"]))
def test_random_bytes_as_textgrid(tmp_path, data, prefix):
    path = tmp_path / "fuzz.TextGrid"
    path.write_bytes(prefix + data)
    check_reads_or_refuses(path)


@functools.lru_cache(maxsize=1)
def binary_textgrid() -> bytes:
    """The AVLC fixture in Praat's binary format (Praat itself writes it)."""
    import parselmouth
    from parselmouth.praat import call

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "binary.TextGrid"
        call(parselmouth.read(str(LONG)), "Save as binary file", str(path))
        return path.read_bytes()


@given(st.data())
def test_corrupted_binary_textgrids(tmp_path, data):
    blob = bytearray(binary_textgrid())
    for _ in range(data.draw(st.integers(min_value=1, max_value=4))):
        at = data.draw(st.integers(min_value=12, max_value=len(blob) - 1))
        blob[at] = data.draw(st.integers(min_value=0, max_value=255))
    cut = data.draw(st.one_of(st.just(len(blob)), st.integers(min_value=12, max_value=len(blob))))
    path = tmp_path / "fuzz.TextGrid"
    path.write_bytes(bytes(blob[:cut]))
    check_reads_or_refuses(path, unknown=data.draw(UNKNOWN))
