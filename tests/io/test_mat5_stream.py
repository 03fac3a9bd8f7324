"""MATLAB v5 files' long arrays read a block at a time (``io.mat5_stream``): the same
numbers as ``scipy.io.loadmat`` reads whole, stored or compressed, in the layouts MATLAB
writes (doubles stored in a narrower type, big-endian files), mapped onto working files;
a file cut short is refused in one line (issue 31, item 7)."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
import scipy.io as sio
from hypothesis import given, settings
from hypothesis import strategies as st

from equiroad.errors import InputError
from equiroad.io import mat, mat5_stream, series_store
from equiroad.io.mat import read_mat


def _is_mapped(values) -> bool:
    node = values
    while node is not None:
        if isinstance(node, np.memmap):
            return True
        node = getattr(node, "base", None)
    return False


def _variables(n=3000):
    rng = np.random.default_rng(7)
    return {
        "time": np.arange(n) / 500.0,
        "FL": rng.standard_normal(n),
        "FR": rng.standard_normal((n, 1)),
        "M": rng.standard_normal((n, 3)),
        "MT": rng.standard_normal((2, n)),
        "s32": rng.standard_normal(n).astype(np.float32),
        "counts": rng.integers(-300, 300, n).astype(np.int16),
        "note": np.array([1.0, 2.0]),
        "units": {"FL": "m/s^2", "FR": "g"},
    }


def _read_both(path, monkeypatch):
    whole = read_mat(path)
    monkeypatch.setattr(mat, "STREAM_FROM_VALUES", 1000)
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 1000)
    monkeypatch.setattr(series_store, "BLOCK_ROWS", 777)  # block edges inside the arrays
    return whole, read_mat(path)


@pytest.mark.parametrize("compressed", [False, True])
def test_long_arrays_read_in_blocks_are_the_arrays_read_whole(tmp_path, monkeypatch,
                                                              compressed):  # fmt: skip
    path = tmp_path / "drive.mat"
    sio.savemat(path, _variables(), do_compression=compressed)
    found = {a.name: a for a in mat5_stream.numeric_arrays(path)}
    assert {"time", "FL", "FR", "M", "MT", "s32", "counts"} <= set(found)
    assert found["MT"].shape == (2, 3000) and found["s32"].storage == np.dtype("<f4")
    assert (found["FL"].compressed_bytes is not None) == compressed
    whole, blocks = _read_both(path, monkeypatch)
    assert [c.name for c in blocks.channels] == [c.name for c in whole.channels] == [
        "FL", "FR", "M_1", "M_2", "M_3", "MT_1", "MT_2", "s32", "counts", "note"]  # fmt: skip
    for a, b in zip(whole.channels, blocks.channels, strict=True):
        assert (a.fs, a.unit, a.start_s) == (b.fs, b.unit, b.start_s)
        assert np.array_equal(a.values, b.values), a.name
        assert b.values.dtype == float
        assert _is_mapped(b.values) == (a.name != "note"), a.name


def _element(kind: int, payload: bytes, order: str) -> bytes:
    tag = np.array([kind, len(payload)], order + "u4").tobytes()
    return tag + payload + b"\0" * (-len(payload) % 8)


def _matrix(name: str, values: np.ndarray, storage: str, order: str, mclass: int = 6) -> bytes:
    """A numeric miMATRIX as MATLAB writes it (column-major, values in ``storage``)."""
    kinds = {"u1": 2, "i2": 3, "i4": 5, "f4": 7, "f8": 9}
    flags = _element(6, np.array([mclass, 0], order + "u4").tobytes(), order)
    dims = _element(5, np.array(values.shape, order + "i4").tobytes(), order)
    label = _element(1, name.encode(), order)
    real = _element(kinds[storage], values.ravel(order="F").astype(order + storage).tobytes(),
                    order)  # fmt: skip
    return _element(14, flags + dims + label + real, order)


def _deflated(element: bytes, order: str) -> bytes:
    """An miCOMPRESSED element (not padded: its length is the deflated stream's)."""
    stream = zlib.compress(element)
    return np.array([15, len(stream)], order + "u4").tobytes() + stream


def _mat_file(elements: list[bytes], order: str) -> bytes:
    text = b"MATLAB 5.0 MAT-file, written by hand for a test".ljust(116, b" ")
    version = np.array([0x0100], order + "u2").tobytes()
    return text + b"\0" * 8 + version + (b"IM" if order == "<" else b"MI") + b"".join(elements)


@pytest.mark.parametrize("order", ["<", ">"])
@pytest.mark.parametrize("compressed", [False, True])
def test_the_layouts_matlab_writes_read_as_scipy_reads_them(tmp_path, monkeypatch, order,
                                                            compressed):  # fmt: skip
    """Against scipy on a file built by hand: doubles stored as uint8, int16 and int32
    (MATLAB narrows a double array that fits), a single, either byte order."""
    rng = np.random.default_rng(3)
    n = 2500
    arrays = {
        "time": ("f8", np.arange(n)[None, :] / 100.0),
        "a_u8": ("u1", rng.integers(0, 255, (1, n)).astype(float)),
        "b_i16": ("i2", rng.integers(-9000, 9000, (n, 1)).astype(float)),
        "c_i32": ("i4", rng.integers(-(10**6), 10**6, (1, n)).astype(float)),
        "d_f32": ("f4", rng.standard_normal((1, n)).astype(np.float32).astype(float)),
    }
    elements = []
    for name, (storage, values) in arrays.items():
        element = _matrix(name, values, storage, order)
        elements.append(_deflated(element, order) if compressed else element)
    path = tmp_path / "by_hand.mat"
    path.write_bytes(_mat_file(elements, order))
    oracle = sio.loadmat(path, squeeze_me=True)
    assert [a.name for a in mat5_stream.numeric_arrays(path)] == list(arrays)
    monkeypatch.setattr(mat, "STREAM_FROM_VALUES", 1000)
    monkeypatch.setattr(series_store, "MAPPED_FROM_VALUES", 1000)
    monkeypatch.setattr(series_store, "BLOCK_ROWS", 999)
    recording = read_mat(path)
    assert [c.name for c in recording.channels] == ["a_u8", "b_i16", "c_i32", "d_f32"]
    for channel in recording.channels:
        assert np.array_equal(channel.values, oracle[channel.name]), channel.name
        assert _is_mapped(channel.values), channel.name
        assert channel.fs == pytest.approx(100.0, rel=1e-12)


@pytest.mark.parametrize("compressed", [False, True])
def test_a_file_cut_short_in_a_long_array_is_refused_in_one_line(tmp_path, monkeypatch,
                                                                compressed):  # fmt: skip
    path = tmp_path / "cut.mat"
    sio.savemat(path, {"time": np.arange(5000) / 1e3,
                       "FL": np.random.default_rng(0).standard_normal(5000)},
                do_compression=compressed)  # fmt: skip
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 4000])  # inside FL's values
    monkeypatch.setattr(mat, "STREAM_FROM_VALUES", 1000)
    with pytest.raises(InputError, match=r"cut\.mat: variable 'FL' is cut short") as caught:
        read_mat(path)
    assert "\n" not in str(caught.value)


def test_a_long_complex_array_is_refused_as_when_read_whole(tmp_path, monkeypatch):
    path = tmp_path / "complex.mat"
    sio.savemat(path, {"fs": 100.0, "FL": np.arange(3000) * (1 + 1j)})
    with pytest.raises(InputError, match="'FL' is complex") as whole:
        read_mat(path)
    monkeypatch.setattr(mat, "STREAM_FROM_VALUES", 1000)
    with pytest.raises(InputError, match="'FL' is complex") as blocks:
        read_mat(path)
    assert str(whole.value) == str(blocks.value)


@settings(max_examples=40, deadline=None)
@given(reads=st.lists(st.tuples(st.integers(0, 4999), st.integers(0, 300)), min_size=1,
                      max_size=12))  # fmt: skip
def test_a_compressed_array_reads_any_ranges_in_any_order(tmp_path_factory, reads):
    """The inflater against the array: forwards, backwards (it starts again), repeated."""
    path = tmp_path_factory.mktemp("inflate") / "values.mat"
    if not path.exists():
        values = np.random.default_rng(5).standard_normal(5000)
        sio.savemat(path, {"x": values}, do_compression=True)
    values = sio.loadmat(path, squeeze_me=True)["x"]
    (array,) = mat5_stream.numeric_arrays(path)
    read, source = mat5_stream.value_reader(path, array)
    assert source is None
    for start, length in reads:
        stop = min(5000, start + length)
        assert np.array_equal(read(start, stop), values[start:stop])


def test_a_file_it_does_not_follow_is_read_whole(tmp_path):
    """Not a v5 element table: None, and read_mat's own error (scipy's reading)."""
    path = tmp_path / "odd.mat"
    path.write_bytes(b"MATLAB 5.0".ljust(128, b"?") + b"\x01\x02")
    assert mat5_stream.numeric_arrays(path) is None
    with pytest.raises(InputError, match=r"odd\.mat: not a readable MAT file"):
        read_mat(path)
