"""Long channels of HDF5, MATLAB v7.3 and TDMS files are read a block at a time onto
mapped working files (``io.series_store.read_into_table``): the same numbers as read
whole, as float64, mapped, never held whole (issue 31, memory that does not grow with
the record, for every input format)."""

from __future__ import annotations

import numpy as np
import pytest

from equiroad.io import series_store
from equiroad.io.formats import read_recording, write_recording
from equiroad.io.recording import Channel, Recording


def _bases(a):
    while a is not None:
        yield a
        a = getattr(a, "base", None)


def _is_mapped(values) -> bool:
    return any(isinstance(b, np.memmap) for b in _bases(values))


def test_a_read_into_a_table_is_the_values_in_blocks(monkeypatch):
    """Against numpy: any dtype and length, block edges anywhere (blocks made small)."""
    monkeypatch.setattr(series_store, "BLOCK_ROWS", 7)
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 50)
    for values in (np.arange(49, dtype=np.int16), np.linspace(-1, 1, 51, dtype=np.float32),
                   np.random.default_rng(1).standard_normal(1000)):  # fmt: skip
        read = series_store.read_into_table(lambda a, b, v=values: v[a:b], values.size)
        assert read.dtype == float and read.flags.c_contiguous
        assert np.array_equal(read, values.astype(float))
        assert _is_mapped(read) == (values.size >= 50)


def _recording(n=5000):
    rng = np.random.default_rng(4)
    return Recording([Channel("FL", rng.standard_normal(n), 1000.0, "m/s2"),
                      Channel("FR", rng.standard_normal(n).astype(np.float32).astype(float),
                              1000.0, "g")])  # fmt: skip


@pytest.mark.parametrize(
    ("suffix", "module"), [(".h5", "h5py"), (".mat", "h5py"), (".tdms", "nptdms")]
)
def test_a_long_channel_is_read_mapped_with_the_same_numbers(tmp_path, monkeypatch, suffix,
                                                              module):  # fmt: skip
    pytest.importorskip(module, reason=f"needs {module} (an extra) for {suffix} files")
    options = {"format": "mat73"} if suffix == ".mat" else {}
    path = write_recording(tmp_path / f"drive{suffix}", _recording(), **options)
    whole = read_recording(path, options.get("format"))
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 1000)
    monkeypatch.setattr(series_store, "BLOCK_ROWS", 999)  # edges inside the channel
    if suffix == ".tdms":
        from equiroad.io import tdms

        monkeypatch.setattr(tdms, "_STREAM_FROM_BYTES", 0)
    mapped = read_recording(path, options.get("format"))
    for a, b in zip(whole.channels, mapped.channels, strict=True):
        assert (a.name, a.fs, a.unit) == (b.name, b.fs, b.unit)
        assert np.array_equal(a.values, b.values)
        assert not _is_mapped(a.values) and _is_mapped(b.values), a.name
