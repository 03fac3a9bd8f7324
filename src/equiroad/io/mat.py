"""MATLAB MAT files: v5 (scipy.io; long arrays a block at a time, :mod:`.mat5_stream`)
and v7.3 (HDF5-based, h5py, extra ``[hdf5]``).

Layout, both versions: one numeric vector per channel and either ``time`` (s) or a
scalar ``fs`` (Hz). v5 files may carry the units in a ``units`` struct (channel name ->
text). A v7.3 file is HDF5 behind a 512-byte MATLAB header, each vector a 1 x N dataset
with a ``MATLAB_class`` attribute; its units are not stored. ``.mat`` files are read in
either version (the content says which); they are written as v5 unless the format
``mat73`` is asked for.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np

from equiroad.analysis.checks import MAX_RATE_HZ
from equiroad.errors import InputError
from equiroad.io import mat5_stream
from equiroad.io.atomic import atomic_path, atomic_write, check_output_path
from equiroad.io.hdf5 import h5py_module
from equiroad.io.recording import Channel, Recording, check_one_time_base, check_unique_names
from equiroad.io.registry import FileFormat, read_head
from equiroad.io.series_store import BLOCK_ROWS, read_into_table, release, table_for

__all__ = [
    "FORMATS",
    "is_mat73",
    "read_mat",
    "read_mat73",
    "sniff_mat73",
    "write_mat",
    "write_mat73",
]

_MAT73_HEADER = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created by: equiroad HDF5 schema 1.00 ."
#: A v5 file's descriptive text (its first 116 bytes), without a date.
_MAT5_HEADER = b"MATLAB 5.0 MAT-file, Platform: posix, Created by: equiroad"
_HEADER_TEXT_BYTES = 116
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: A MATLAB variable name.
_MATLAB_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")


def sniff_mat73(head: bytes) -> bool:
    """True when a file's first bytes are those of an HDF5-based (v7.3) MAT file.

    Parameters
    ----------
    head : bytes
        A file's first bytes.
    """
    return head.startswith(b"MATLAB 7.3") or head[512:520] == _HDF5_SIGNATURE


def is_mat73(path: str | Path) -> bool:
    """True for an HDF5-based (v7.3) MAT file.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    return sniff_mat73(read_head(Path(path)))


def read_mat(path: str | Path) -> Recording:
    """Read a MATLAB v5 file (a v7.3 file is read as one): vectors and ``time`` or ``fs``.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    path = Path(path)
    if sniff_mat73(read_head(path)):
        return read_mat73(path)
    from scipy import io

    if not path.is_file():
        raise InputError(f"{path}: no such file")
    long_arrays = _long_arrays(path)
    try:
        names = [name for name, *_ in io.whosmat(path)] if long_arrays else []
        skipped = {a.name for a in long_arrays}
        data = io.loadmat(path, squeeze_me=True, struct_as_record=False,
                          variable_names=[n for n in names if n not in skipped]
                          if long_arrays else None)  # fmt: skip
    except Exception as exc:  # scipy raises several kinds for a bad file
        raise InputError(f"{path}: not a readable MAT file ({exc})") from None
    if long_arrays:
        data = _with_long_arrays(path, data, long_arrays, names)
    units = {}
    if "units" in data and hasattr(data["units"], "_fieldnames"):
        for key in data["units"]._fieldnames:
            value = getattr(data["units"], key)
            units[key] = value if isinstance(value, str) else ""  # '' is saved as []
    fs, start, time_name, time_matrix = _time_base(path, data)
    channels = []
    for name, value in data.items():
        if name.startswith("__") or name in ("fs", "units", time_name):
            continue
        array = np.asarray(value)
        if not (np.issubdtype(array.dtype, np.number) and array.size > 1):
            continue
        if np.iscomplexobj(array):
            raise InputError(f"{path}: variable {name!r} is complex: a measured channel "
                             f"is real (give its real part or magnitude)")  # fmt: skip
        if array.ndim == 1:
            channels.append(Channel(name, np.asarray(array, dtype=float), fs,
                                    units.get(name, ""), start))  # fmt: skip
        elif array.ndim == 2 and min(array.shape) <= _MAX_MATRIX_COLUMNS < max(array.shape):
            # a matrix of channels, one per column (its first the time where it was one)
            columns = array if array.shape[0] > array.shape[1] else array.T
            first = 1 if name == time_matrix else 0
            for j in range(first, columns.shape[1]):
                channels.append(Channel(f"{name}_{j + 1}", np.asarray(columns[:, j], float),
                                        fs, "", start))  # fmt: skip
    return Recording.of(channels, path, "numeric channel vectors")


def _long_arrays(path: Path) -> list:
    """The file's long numeric vectors and matrices of channels (read a block at a time
    below), or none when its element table is not one :mod:`mat5_stream` follows."""
    arrays = mat5_stream.numeric_arrays(path)
    return [a for a in arrays or () if a.size >= STREAM_FROM_VALUES and not a.logical
            and len(a.shape) == 2 and min(a.shape) <= _MAX_MATRIX_COLUMNS]  # fmt: skip


def _with_long_arrays(path: Path, data: dict, long_arrays: list, names: list[str]) -> dict:
    """``data`` with each long array read a block at a time, in the file's order
    (``names``): a vector as one column, a matrix as its columns along the longer side
    (a complex one refused, as read whole)."""
    for array in long_arrays:
        if array.complex:
            raise InputError(f"{path}: variable {array.name!r} is complex: a measured channel "
                             f"is real (give its real part or magnitude)")  # fmt: skip
    read = {a.name: _read_long(path, a) for a in long_arrays}
    ordered = {k: v for k, v in data.items() if k.startswith("__")}
    for name in names:
        if name in read:
            ordered[name] = read[name]
        elif name in data:
            ordered[name] = data[name]
    return ordered


def _read_long(path: Path, array) -> np.ndarray:
    """A long array as float64 columns along its longer side ((N,) for a vector)."""
    read, source = mat5_stream.value_reader(path, array)
    rows, columns = array.shape
    if 1 in (rows, columns):
        return read_into_table(read, array.size, source)
    table = table_for(max(rows, columns), min(rows, columns))
    if rows >= columns:  # each column contiguous in the file
        for j in range(columns):
            first = j * rows
            read_into_table(partial(_shifted, read, first), rows, source, out=table[:, j])
        return table
    for start in range(0, columns, BLOCK_ROWS):  # the rows' values side by side
        stop = min(columns, start + BLOCK_ROWS)
        table[start:stop] = read(start * rows, stop * rows).reshape(stop - start, rows)
        release(table, source)
    return table


def _shifted(read: Callable[[int, int], np.ndarray], first: int, start: int,
             stop: int) -> np.ndarray:  # fmt: skip
    return read(first + start, first + stop)


#: Arrays of this many values or more are read a block at a time (scipy reads whole).
STREAM_FROM_VALUES = 1 << 20

#: Variables a time vector goes by (any case).
TIME_NAMES = ("time", "t", "timestamps", "timestamp", "time_s")
#: A matrix of at most this many columns (or rows) is a set of channels.
_MAX_MATRIX_COLUMNS = 64


def _time_base(path: Path, data: dict) -> tuple[float, float, str | None, str | None]:
    """``(fs, start, time_name, time_matrix)`` from a time vector (by name, any case:
    :data:`TIME_NAMES`), an ``fs`` scalar, or a matrix's first column that is increasing;
    the time vector's name, or the matrix whose first column it is."""
    named = {k.lower(): k for k in data if not k.startswith("__")}
    found = [named[n] for n in TIME_NAMES if n in named]
    if found:
        key = found[0]
        try:
            time = np.atleast_1d(np.squeeze(np.asarray(data[key], dtype=float)))
        except (TypeError, ValueError):
            raise InputError(f"{path}: variable {key!r} is not a vector of numbers") from None
        if time.ndim != 1 or time.size < 2:
            raise InputError(f"{path}: variable {key!r} must be a vector of at least 2 times, "
                             f"got shape {time.shape}")  # fmt: skip
        return (*_rate_of(time, f"{path}: variable {key!r}"), key, None)
    if "fs" in data:
        value = np.asarray(data["fs"])
        try:
            fs = float(value) if value.size == 1 else float("nan")
        except (TypeError, ValueError):
            fs = float("nan")
        if not (np.isfinite(fs) and 0 < fs <= MAX_RATE_HZ):
            shown = value.tolist() if value.size < 5 else f"an array of shape {value.shape}"
            raise InputError(f"{path}: variable 'fs' must be one positive rate in Hz, got "
                             f"{shown!r}")  # fmt: skip
        return fs, 0.0, None, None
    for key, value in data.items():
        array = np.asarray(value)
        if key.startswith("__") or array.ndim != 2 or not np.issubdtype(array.dtype, np.number):
            continue
        columns = array if array.shape[0] > array.shape[1] else array.T
        if columns.shape[1] < 2 or columns.shape[1] > _MAX_MATRIX_COLUMNS:
            continue
        first = columns[:, 0].astype(float)
        if first.size > 2 and np.all(np.diff(first) > 0):
            return (*_rate_of(first, f"{path}: variable {key!r}, column 1"), None, key)
    raise InputError(f"{path}: needs a time vector (a variable named "
                     f"{', '.join(TIME_NAMES)}, any case), an 'fs' scalar, or a matrix whose "
                     f"first column is the time")  # fmt: skip


def _rate_of(time: np.ndarray, source: str) -> tuple[float, float]:
    """A time vector's rate and start: uniform, or a clock's rounding (said)."""
    from equiroad.io.csv import uniform_sample_rate

    try:
        return uniform_sample_rate(time, source), float(time[0])
    except InputError as exc:
        from equiroad.analysis.resampling import rounded_clock

        line = rounded_clock(time) if "not uniformly sampled" in str(exc) else None
        if line is None:
            raise
        import warnings

        from equiroad.errors import InputWarning

        fs, start, jitter = line
        warnings.warn(f"{source}: time stamps within {jitter * 1e3:.3g} ms of a uniform "
                      f"{fs:.6g} Hz clock (rounded as they were logged): read as uniform at "
                      f"{fs:.6g} Hz", InputWarning, stacklevel=3)  # fmt: skip
        return fs, start


def _check_names(out: Path, recording: Recording) -> None:
    """MATLAB variable names: a letter first, letters, digits and _ (63 at most), none of
    the file's own (time, fs, units), each once."""
    check_unique_names(out, recording, "a MATLAB variable")
    for ch in recording.channels:
        if not _MATLAB_NAME.match(ch.name) or ch.name in ("time", "fs", "units"):
            raise InputError(f"{out}: channel {ch.name!r} is no MATLAB variable name (a "
                             f"letter, then letters, digits or _, not time, fs or units): "
                             f"rename it")  # fmt: skip


def write_mat(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write a MATLAB v5 file: channel vectors, ``time`` and a ``units`` struct.

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
    """
    from scipy import io

    out = check_output_path(path, overwrite=overwrite)
    check_one_time_base(out, recording)
    _check_names(out, recording)
    content: dict[str, object] = {ch.name: ch.values for ch in recording.channels}
    content["time"] = recording.channels[0].time
    content["units"] = {ch.name: ch.unit for ch in recording.channels}
    with atomic_write(out, "wb") as handle:
        io.savemat(handle, content)
        # scipy's header text carries the time it was written: a fixed one, so that the
        # same data give the same bytes (a rerun is byte-identical)
        handle.seek(0)
        handle.write(_MAT5_HEADER.ljust(_HEADER_TEXT_BYTES, b" "))
    return out


def read_mat73(path: str | Path) -> Recording:
    """Read a MATLAB v7.3 file holding channel vectors and ``time`` or ``fs``.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    h5py = h5py_module()
    p = Path(path)
    try:
        data = _mat73_variables(h5py, p)
    except InputError:
        raise
    except Exception as exc:  # h5py raises several kinds for a damaged file
        raise InputError(f"{p}: not a readable MATLAB v7.3 file ({exc})") from None
    return _mat73_recording(p, data)


def _mat73_variables(h5py, p: Path) -> dict:
    with h5py.File(p, "r") as handle:
        return {
            name: _vector(item)
            for name, item in handle.items()
            if isinstance(item, h5py.Dataset) and np.issubdtype(item.dtype, np.number)
            and item.attrs.get("MATLAB_class", b"double") != b"char"
        }  # fmt: skip


def _vector(item) -> np.ndarray:
    """A v7.3 variable flat: a vector (1, N) or (N, 1) a block at a time (a long one onto
    a working file, as float64), anything else whole."""
    shape = tuple(item.shape)
    if (
        len(shape) == 2
        and 1 in shape
        and max(shape) > 1
        and not np.iscomplexobj(np.zeros(0, item.dtype))
    ):
        n = max(shape)
        if shape[0] == 1:
            return read_into_table(lambda a, b: item[0, a:b], n)
        return read_into_table(lambda a, b: item[a:b, 0], n)
    return np.asarray(item[()]).ravel()


def _mat73_recording(p: Path, data: dict) -> Recording:
    fs, start, time_name, _ = _time_base(p, data)  # v7.3 vectors are read flat
    data = {k: v for k, v in data.items() if k not in (time_name, "fs")}
    complex_ = [k for k, v in data.items() if np.iscomplexobj(v)]
    if complex_:
        raise InputError(f"{p}: variable {complex_[0]!r} is complex: a measured channel is real")
    channels = [Channel(k, v if v.dtype == float else v.astype(float), fs, "", start)
                for k, v in data.items() if v.size > 1]  # fmt: skip
    return Recording.of(channels, p, "numeric channel vectors")


def write_mat73(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write a MATLAB v7.3 file: channel vectors and ``time`` (units are not stored).

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
    """
    h5py = h5py_module()
    out = check_output_path(path, overwrite=overwrite)
    check_one_time_base(out, recording)
    _check_names(out, recording)
    with atomic_path(out) as tmp:
        with h5py.File(tmp, "w", userblock_size=512) as handle:
            variables = {ch.name: ch.values for ch in recording.channels}
            variables["time"] = recording.channels[0].time
            for name, values in variables.items():
                dataset = handle.create_dataset(name, data=np.asarray(values, float)[None, :])
                dataset.attrs["MATLAB_class"] = np.bytes_("double")
        with tmp.open("r+b") as raw:
            raw.write(_MAT73_HEADER.ljust(_HEADER_TEXT_BYTES, b" ") + b"\0" * 8 + b"\x00\x02IM")
    return out


FORMATS = (
    FileFormat(
        "mat", "MATLAB v5 (v7.3 files are read too)", (".mat",), read_mat, write_mat,
        single_rate=True,
    ),
    FileFormat(
        "mat73", "MATLAB v7.3 (HDF5-based)", (".mat",), read_mat73, write_mat73,
        extra="hdf5", sniff=sniff_mat73, single_rate=True,
    ),
)  # fmt: skip
