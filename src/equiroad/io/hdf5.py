"""HDF5 (h5py, extra ``[hdf5]``) and MATLAB v7.3 (HDF5-based) recordings.

HDF5 layout: one 1-D dataset per channel at the root, each with attributes ``fs`` (Hz)
and ``unit``. MATLAB v7.3: the MAT v5 layout of :mod:`equiroad.io.formats` (one vector
per channel plus ``time`` or ``fs``) stored the MATLAB way (a 512-byte MATLAB header,
vectors as 1 x N datasets with a ``MATLAB_class`` attribute).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.errors import InputError
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.recording import Channel, Recording

_MAT73_HEADER = b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created by: equiroad HDF5 schema 1.00 ."


def _h5py():
    try:
        import h5py
    except ImportError:
        raise InputError(
            "HDF5 and MATLAB v7.3 files need h5py: pip install 'equiroad[hdf5]'"
        ) from None
    return h5py


def read_hdf5(path: str | Path) -> Recording:
    """Read channels (1-D datasets with an ``fs`` attribute) from an HDF5 file."""
    h5py = _h5py()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    try:
        return _read_hdf5(h5py, p)
    except InputError:
        raise
    except Exception as exc:  # h5py raises several kinds for a damaged file
        raise InputError(f"{p}: not a readable HDF5 file ({type(exc).__name__}: {exc})") from None


def _read_hdf5(h5py, p: Path) -> Recording:
    with h5py.File(p, "r") as handle:
        root_fs = handle.attrs.get("fs")
        channels = []
        for name, item in handle.items():
            if not isinstance(item, h5py.Dataset) or item.ndim != 1:
                continue
            if not np.issubdtype(item.dtype, np.number):
                continue
            fs = item.attrs.get("fs", root_fs)
            if fs is None:
                raise InputError(f"{p}: dataset {name!r} has no 'fs' attribute")
            fs = float(np.asarray(fs).ravel()[0])
            if not (np.isfinite(fs) and fs > 0):
                raise InputError(f"{p}: dataset {name!r}: fs must be positive, got {fs!r}")
            unit = item.attrs.get("unit", "")
            unit = unit.decode() if isinstance(unit, bytes) else str(unit)
            channels.append(Channel(name, np.asarray(item[()], dtype=float), fs, unit))
    if not channels:
        raise InputError(f"{p}: no 1-D numeric datasets")
    return Recording(channels, {}, p)


def write_hdf5(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write one dataset per channel with ``fs`` and ``unit`` attributes."""
    h5py = _h5py()
    out = check_output_path(path, overwrite=overwrite)
    with atomic_path(out) as tmp, h5py.File(tmp, "w") as handle:
        for ch in recording.channels:
            dataset = handle.create_dataset(ch.name, data=ch.values)
            dataset.attrs["fs"] = ch.fs
            dataset.attrs["unit"] = ch.unit
    return out


def is_mat73(path: Path) -> bool:
    """True for an HDF5-based (v7.3) MAT file."""
    try:
        with path.open("rb") as handle:
            head = handle.read(520)
    except OSError:
        return False
    return head.startswith(b"MATLAB 7.3") or head[512:520] == b"\x89HDF\r\n\x1a\n"


def read_mat73(path: str | Path) -> Recording:
    """Read a MATLAB v7.3 file holding channel vectors and ``time`` or ``fs``."""
    h5py = _h5py()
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
            name: np.asarray(item[()]).ravel()
            for name, item in handle.items()
            if isinstance(item, h5py.Dataset) and np.issubdtype(item.dtype, np.number)
            and item.attrs.get("MATLAB_class", b"double") != b"char"
        }  # fmt: skip


def _mat73_recording(p: Path, data: dict) -> Recording:
    if "time" in data:
        from equiroad.io.csv import uniform_sample_rate

        fs = uniform_sample_rate(data.pop("time"), f"{p}: variable 'time'")
    elif "fs" in data:
        fs = float(data.pop("fs")[0])
    else:
        raise InputError(f"{p}: needs a 'time' vector or an 'fs' scalar")
    channels = [Channel(k, v.astype(float), fs) for k, v in data.items() if v.size > 1]
    if not channels:
        raise InputError(f"{p}: no numeric channel vectors")
    return Recording(channels, {}, p)


def write_mat73(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write a MATLAB v7.3 file: channel vectors and ``time`` (units are not stored)."""
    h5py = _h5py()
    out = check_output_path(path, overwrite=overwrite)
    with atomic_path(out) as tmp:
        with h5py.File(tmp, "w", userblock_size=512) as handle:
            variables = {ch.name: ch.values for ch in recording.channels}
            variables["time"] = recording.channels[0].time
            for name, values in variables.items():
                dataset = handle.create_dataset(name, data=np.asarray(values, float)[None, :])
                dataset.attrs["MATLAB_class"] = np.bytes_("double")
        with tmp.open("r+b") as raw:
            raw.write(_MAT73_HEADER.ljust(116, b" ") + b"\0" * 8 + b"\x00\x02IM")
    return out
