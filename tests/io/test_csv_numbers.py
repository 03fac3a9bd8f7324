"""The compiled pass over a CSV's numbers (io.csv_numbers): numpy's reader's values, bit
for bit, for any double in any of the usual spellings; None for what is not a table."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from equiroad.io.csv_numbers import parse_numbers

SPELLINGS = ("%.12g", "%.17g", "%.18e", "%r", "%.6f", "%g", "%.3E")


def _spelt(value: float, spelling: str) -> str:
    return repr(value) if spelling == "%r" else spelling % value


@settings(max_examples=60, deadline=None)
@given(
    values=st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=1,
                    max_size=60),
    spelling=st.sampled_from(SPELLINGS),
    german=st.booleans(),
    crlf=st.booleans(),
)  # fmt: skip
def test_the_numbers_are_numpys(tmp_path_factory, values, spelling, german, crlf):
    rows = [(_spelt(v, spelling), _spelt(-v / 3, "%.17g")) for v in values]
    delimiter, decimal = (";", ",") if german else (",", ".")
    end = "\r\n" if crlf else "\n"
    text = (
        "a"
        + delimiter
        + "b"
        + end
        + "".join(delimiter.join(cell.replace(".", decimal) for cell in row) + end for row in rows)
    )
    path = tmp_path_factory.mktemp("n") / "t.csv"
    path.write_text(text, newline="")
    got = parse_numbers(path, 1, 2, delimiter, decimal)
    expected = np.array([[float(a), float(b)] for a, b in rows])
    assert got is not None
    assert got.shape == expected.shape
    # bit for bit (NaN's payload aside)
    same = (got == expected) | (np.isnan(got) & np.isnan(expected))
    assert same.all() and (np.signbit(got) == np.signbit(expected))[~np.isnan(got)].all()


def test_numpys_own_reader_agrees(tmp_path):
    rng = np.random.default_rng(5)
    data = np.column_stack([np.arange(5000) / 1000.0, rng.standard_normal(5000) * 1e-3,
                            rng.standard_normal(5000) * 1e5])  # fmt: skip
    path = tmp_path / "t.csv"
    np.savetxt(path, data, delimiter=",", fmt=["%.12g", "%.15g", "%.6e"], header="t,a,b",
               comments="")  # fmt: skip
    got = parse_numbers(path, 1, 3, ",", ".")
    assert got is not None
    assert np.array_equal(got, np.loadtxt(path, delimiter=",", skiprows=1))
    # numpy's default (19 digits): too many cells for float(); numpy's reader reads it
    np.savetxt(path, data, delimiter=",", header="t,a,b", comments="")
    assert parse_numbers(path, 1, 3, ",", ".") is None
    from equiroad.io.csv import read_csv

    table = read_csv(path, time_column="t")
    assert np.array_equal(table.columns["b"], np.loadtxt(path, delimiter=",", skiprows=1)[:, 2])


@pytest.mark.parametrize(
    "body",
    ['"1.5",2\n', "1.5,\n", "1.5\n", "1.5,2,3\n", "1.5,x\n", "1.5,2e\n", "1.5,-\n",
     "1.5,2\n3,4,\n", "1,5;2\n"],
)  # fmt: skip
def test_what_is_not_a_table_of_numbers_is_left_to_the_reader(tmp_path, body):
    path = tmp_path / "t.csv"
    path.write_text("a,b\n" + body)
    assert parse_numbers(path, 1, 2, ",", ".") is None


def test_blank_lines_and_a_missing_last_newline(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("a,b\n1,2\n\n 3 , 4 \n5,6")
    assert parse_numbers(path, 1, 2, ",", ".").tolist() == [[1, 2], [3, 4], [5, 6]]


def test_every_catalogued_file_reads_the_same_either_way(monkeypatch):
    """The field catalogue's CSVs (sep= lines, unit rows, decimal commas, sparse and cut
    files, both Excel encodings) read the same by the compiled pass as by numpy's."""
    import warnings

    import equiroad.io.csv as module
    from tests.conftest import VENDORED_DATA

    def read(path):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            options = {"time_column": "time_offset"} if "1ms" in path.name else {}
            if "Zeit" in path.read_text(encoding="utf-8", errors="ignore"):
                options = {"time_column": "Zeit"}
            return module.read_csv(path, **options)

    files = sorted((VENDORED_DATA / "field-files").glob("*.csv"))
    assert len(files) >= 8
    for path in files:
        monkeypatch.setattr(module, "COMPILED_FROM_BYTES", 1 << 60)
        slow = read(path)
        monkeypatch.setattr(module, "COMPILED_FROM_BYTES", 0)
        fast = read(path)
        assert fast.columns.keys() == slow.columns.keys(), path.name
        for name in slow.columns:
            assert np.array_equal(fast.columns[name], slow.columns[name], equal_nan=True), name


@settings(max_examples=40, deadline=None)
@given(
    chunk=st.integers(min_value=1, max_value=80),
    values=st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=1,
                    max_size=30),
    crlf=st.booleans(),
    last_newline=st.booleans(),
)  # fmt: skip
def test_read_a_chunk_at_a_time_it_is_the_whole_files(tmp_path_factory, chunk, values, crlf,
                                                      last_newline):  # fmt: skip
    """Chunks of any size (cut after their last line end; a line longer than a chunk
    carried on), blank lines, slow cells across the cuts: the values of one pass over the
    whole file."""
    import equiroad.io.csv_numbers as module

    end = "\r\n" if crlf else "\n"
    lines = [f"{v:.12g},{v / 7:.17g}" for v in values]
    lines.insert(len(lines) // 2, "")
    text = "a,b" + end + end.join(lines) + (end if last_newline else "")
    path = tmp_path_factory.mktemp("c") / "t.csv"
    path.write_text(text, newline="")
    whole = parse_numbers(path, 1, 2, ",", ".")
    was = module.CHUNK_BYTES
    module.CHUNK_BYTES = chunk
    try:
        chunked = parse_numbers(path, 1, 2, ",", ".")
    finally:
        module.CHUNK_BYTES = was
    expected = np.array([[float(f"{v:.12g}"), float(f"{v / 7:.17g}")] for v in values])
    assert whole is not None and chunked is not None
    assert np.array_equal(whole, expected) and np.array_equal(chunked, expected)


def test_a_long_table_is_read_into_a_working_file_with_the_same_numbers(tmp_path, monkeypatch):
    """A table from MAPPED_FROM_VALUES values on is parsed into a mapped working file a
    chunk at a time (chunks made small here): the same numbers as in memory; the columns
    are mapped (no copy of the table in memory) and contiguous; a full disk for the working
    file is one line naming its folder."""
    from equiroad.errors import InputError
    from equiroad.io import csv_numbers, series_store

    rng = np.random.default_rng(9)
    data = np.column_stack([np.arange(20_000) / 1000.0, rng.standard_normal((20_000, 2))])
    path = tmp_path / "t.csv"
    np.savetxt(path, data, delimiter=",", fmt="%.12g", header="t,a,b", comments="")
    in_memory = parse_numbers(path, 1, 3, ",", ".")
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 1000)
    monkeypatch.setattr(csv_numbers, "CHUNK_BYTES", 4096)
    mapped = parse_numbers(path, 1, 3, ",", ".")
    assert mapped is not None and in_memory is not None
    assert np.array_equal(mapped, in_memory)
    column = mapped[:, 1]
    assert column.flags.c_contiguous
    assert any(isinstance(b, np.memmap) for b in _bases(column))
    assert not any(isinstance(b, np.memmap) for b in _bases(in_memory[:, 1]))
    # a full disk where the working file goes: one line naming its folder and size
    import errno
    import os
    import tempfile

    def full(fd, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "posix_fallocate", full)
    with pytest.raises(InputError, match=r"No space left.*working file.*TMPDIR") as caught:
        parse_numbers(path, 1, 3, ",", ".")
    assert str(caught.value).startswith(tempfile.gettempdir())

    # a file system that cannot allocate ahead: the file is left sparse, and read
    def unsupported(fd, offset, length):
        raise OSError(errno.EOPNOTSUPP, "Operation not supported")

    monkeypatch.setattr(os, "posix_fallocate", unsupported)
    assert np.array_equal(parse_numbers(path, 1, 3, ",", "."), in_memory)


def _bases(array):
    while array is not None:
        yield array
        array = getattr(array, "base", None)


@settings(max_examples=80, deadline=None)
@given(steps=st.lists(st.sampled_from([1e-3, 1e-3 + 1e-12, 2e-3, 0.5, 1e-9, 7.0]), min_size=1,
                      max_size=300),
       noise=st.floats(0, 1e-6), seed=st.integers(0, 2**16))  # fmt: skip
def test_the_median_step_selected_block_by_block_is_numpys(steps, noise, seed):
    """Steps of a few repeated values (a logger's clock, its jitter, a gap, a rate
    change), odd and even counts, in blocks of 7: np.median's number, exactly."""
    import unittest.mock

    from equiroad import working_arrays
    from equiroad.analysis import time_steps

    rng = np.random.default_rng(seed)
    step = np.array(steps) + noise * rng.random(len(steps))
    t = np.concatenate([[0.0], np.cumsum(step)])
    with (unittest.mock.patch.object(working_arrays, "BLOCK_ROWS", 7),
          unittest.mock.patch.object(time_steps, "LARGE_TABLE_BYTES", 0)):  # fmt: skip
        got = time_steps.median_step(t)
    assert got == float(np.median(np.diff(t)))


@settings(max_examples=80, deadline=None)
@given(values=st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=300),
       block=st.integers(1, 40))  # fmt: skip
def test_the_median_of_blocks_is_numpys(values, block):
    """Any values, repeated ones and odd and even counts, given a block at a time (empty
    blocks too): np.median's number, exactly."""
    from equiroad.analysis.time_steps import median_of

    x = np.array(values)

    def blocks():
        yield x[:0]
        for a in range(0, x.size, block):
            yield x[a : a + block]

    assert median_of(blocks) == float(np.median(x))
