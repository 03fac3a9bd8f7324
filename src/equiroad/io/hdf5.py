"""HDF5 recordings (h5py, extra ``[hdf5]``).

Layout: one 1-D dataset per channel at the root, each with attributes ``fs`` (Hz) and
``unit``; a root ``fs`` attribute stands for datasets without one. MATLAB v7.3 files are
HDF5 too; they are the ``mat73`` format of :mod:`equiroad.io.mat`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.recording import Channel, Recording, check_unique_names
from equiroad.io.registry import FileFormat
from equiroad.io.series_store import read_into_table, slices_of

__all__ = [
    "FORMATS",
    "h5py_module",
    "read_hdf5",
    "write_hdf5",
]


def h5py_module():
    """The h5py package, or :class:`~equiroad.errors.MissingDependency` with the extra."""
    return optional_import("h5py", "hdf5", "HDF5 and MATLAB v7.3 files")


def read_hdf5(path: str | Path) -> Recording:
    """Read channels (1-D datasets with an ``fs`` attribute) from an HDF5 file.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    h5py = h5py_module()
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
            # a block of the dataset at a time: a long one onto a working file
            values = read_into_table(slices_of(item), int(item.shape[0]))
            channels.append(Channel(name, values, fs, unit))
    return Recording.of(channels, p, "1-D numeric datasets")


def write_hdf5(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write one dataset per channel with ``fs`` and ``unit`` attributes.

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
    """
    h5py = h5py_module()
    out = check_output_path(path, overwrite=overwrite)
    check_unique_names(out, recording, "an HDF5 dataset")
    for name in recording.names():
        # a / is a group separator in HDF5: "a/b" would be a dataset b in a group a
        if not name or "/" in name or name in (".", ".."):
            raise InputError(f"{out}: channel {name!r} cannot be an HDF5 dataset name "
                             f"(no '/', not empty): rename it")  # fmt: skip
    with atomic_path(out) as tmp, h5py.File(tmp, "w") as handle:
        for ch in recording.channels:
            dataset = handle.create_dataset(ch.name, data=ch.values)
            dataset.attrs["fs"] = ch.fs
            dataset.attrs["unit"] = ch.unit
    return out


FORMATS = (
    FileFormat(
        "hdf5", "HDF5, one dataset per channel with fs and unit attributes", (".h5", ".hdf5"),
        read_hdf5, write_hdf5, extra="hdf5",
    ),
)  # fmt: skip
