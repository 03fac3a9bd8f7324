"""Reading and writing a :class:`~equiroad.io.recording.Recording` in any supported format.

The format is chosen by the file's extension or given explicitly:

- ``csv``: a header row, ``time`` (s) and one column per channel (units unknown);
- ``rpc3`` (``.rsp``, ``.tim``, ``.drv``, ``.rpc``): MTS RPC III time history;
- ``mat``: MATLAB v5 (scipy.io): one numeric vector per channel and either ``time`` (s)
  or a scalar ``fs`` (Hz); units in an optional ``units`` struct (channel name -> text).
  v7.3 (HDF5-based) files are recognised and read; ``mat73`` writes one (h5py);
- ``hdf5`` (``.h5``, ``.hdf5``): one dataset per channel with ``fs`` and ``unit``
  attributes (h5py, extra ``[hdf5]``);
- ``mdf`` (``.mf4``, ``.mdf``): ASAM MDF4 (asammdf, extra ``[mdf]``);
- ``tdms`` (``.tdms``): NI TDMS waveforms (npTDMS, extra ``[tdms]``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.errors import InputError
from equiroad.io.recording import Channel, Recording

EXTENSIONS = {
    ".csv": "csv",
    ".rsp": "rpc3",
    ".tim": "rpc3",
    ".drv": "rpc3",
    ".rpc": "rpc3",
    ".mat": "mat",
    ".h5": "hdf5",
    ".hdf5": "hdf5",
    ".mf4": "mdf",
    ".mdf": "mdf",
    ".tdms": "tdms",
}
FORMATS = ("csv", "rpc3", "mat", "mat73", "hdf5", "mdf", "tdms")


def format_of(path: str | Path, fmt: str | None = None) -> str:
    """The format name for a path (by extension) or the one given."""
    if fmt is not None:
        if fmt not in FORMATS:
            raise InputError(f"--format: unknown format {fmt!r}; use one of {', '.join(FORMATS)}")
        return fmt
    suffix = Path(path).suffix.lower()
    if suffix not in EXTENSIONS:
        raise InputError(
            f"{path}: unknown file extension {suffix!r} "
            f"(known: {', '.join(EXTENSIONS)}); give --format"
        )
    return EXTENSIONS[suffix]


def read_recording(path: str | Path, fmt: str | None = None) -> Recording:
    """Read a file into a :class:`Recording`."""
    kind = format_of(path, fmt)
    if kind == "rpc3":
        from equiroad.io.rpc3 import read_rpc3

        return read_rpc3(path)
    if kind in ("mat", "mat73"):
        from equiroad.io.hdf5 import is_mat73, read_mat73

        if kind == "mat73" or is_mat73(Path(path)):
            return read_mat73(path)
        return _read_mat(Path(path))
    if kind == "hdf5":
        from equiroad.io.hdf5 import read_hdf5

        return read_hdf5(path)
    if kind == "mdf":
        from equiroad.io.mdf import read_mdf

        return read_mdf(path)
    if kind == "tdms":
        from equiroad.io.tdms import read_tdms

        return read_tdms(path)
    from equiroad.io.csv import read_csv

    table = read_csv(path)
    fs = table.sample_rate()
    start = float(table.column("time")[0])
    channels = [
        Channel(name, values, fs, "", start)
        for name, values in table.columns.items()
        if name != "time"
    ]
    if not channels:
        raise InputError(f"{path}: no channel columns besides 'time'")
    return Recording(channels, {}, Path(path))


def write_recording(
    path: str | Path,
    recording: Recording,
    fmt: str | None = None,
    overwrite: bool = False,
    **options,
) -> Path:
    """Write a :class:`Recording`; ``options`` go to the format's writer."""
    kind = format_of(path, fmt)
    if kind == "rpc3":
        from equiroad.io.rpc3 import write_rpc3

        return write_rpc3(path, recording, overwrite=overwrite, **options)
    writers = {"hdf5": "write_hdf5", "mdf": "write_mdf", "tdms": "write_tdms"}
    if kind in writers:
        import importlib

        module = importlib.import_module(f"equiroad.io.{'hdf5' if kind == 'hdf5' else kind}")
        return getattr(module, writers[kind])(path, recording, overwrite=overwrite)
    _common_time_base(path, recording)
    if kind == "mat73":
        from equiroad.io.hdf5 import write_mat73

        return write_mat73(path, recording, overwrite=overwrite)
    if kind == "mat":
        return _write_mat(Path(path), recording, overwrite)
    from equiroad.io.csv import write_csv

    columns = {"time": recording.channels[0].time}
    columns |= {ch.name: ch.values for ch in recording.channels}
    return write_csv(path, columns, overwrite=overwrite)


def _common_time_base(path, recording: Recording) -> None:
    if not recording.channels:
        raise InputError(f"{path}: nothing to write (no channels)")
    first = recording.channels[0]
    for ch in recording.channels[1:]:
        if abs(ch.fs - first.fs) > 1e-9 * first.fs or ch.values.size != first.values.size:
            raise InputError(
                f"{path}: channel {ch.name!r} is at {ch.fs:g} Hz with {ch.values.size} samples, "
                f"{first.name!r} at {first.fs:g} Hz with {first.values.size}: one time base needed"
            )


def _read_mat(path: Path) -> Recording:
    from scipy import io

    if not path.is_file():
        raise InputError(f"{path}: no such file")
    try:
        data = io.loadmat(path, squeeze_me=True, struct_as_record=False)
    except NotImplementedError:
        raise InputError(f"{path}: MATLAB v7.3 (HDF5) files are not supported yet") from None
    except Exception as exc:  # scipy raises several kinds for a bad file
        raise InputError(f"{path}: not a readable MAT file ({exc})") from None
    units = {}
    if "units" in data and hasattr(data["units"], "_fieldnames"):
        for key in data["units"]._fieldnames:
            value = getattr(data["units"], key)
            units[key] = value if isinstance(value, str) else ""  # '' is saved as []
    if "time" in data:
        from equiroad.io.csv import uniform_sample_rate

        time = np.atleast_1d(np.asarray(data["time"], dtype=float))
        fs = uniform_sample_rate(time, f"{path}: variable 'time'")
        start = float(time[0])
    elif "fs" in data:
        fs = float(data["fs"])
        start = 0.0
        if not (np.isfinite(fs) and fs > 0):
            raise InputError(f"{path}: variable 'fs' must be a positive rate, got {data['fs']!r}")
    else:
        raise InputError(f"{path}: needs a 'time' vector or an 'fs' scalar")
    channels = []
    for name, value in data.items():
        if name.startswith("__") or name in ("time", "fs", "units"):
            continue
        array = np.asarray(value)
        if array.ndim == 1 and array.size > 1 and np.issubdtype(array.dtype, np.number):
            channels.append(Channel(name, array.astype(float), fs, units.get(name, ""), start))
    if not channels:
        raise InputError(f"{path}: no numeric channel vectors")
    return Recording(channels, {}, path)


def _write_mat(path: Path, recording: Recording, overwrite: bool) -> Path:
    from scipy import io

    from equiroad.io.atomic import atomic_write, check_output_path

    out = check_output_path(path, overwrite=overwrite)
    content = {ch.name: ch.values for ch in recording.channels}
    content["time"] = recording.channels[0].time
    content["units"] = {ch.name: ch.unit for ch in recording.channels}
    with atomic_write(out, "wb") as handle:
        io.savemat(handle, content)
    return out


def describe(recording: Recording) -> dict:
    """Channels, units, rates and durations as plain data (for ``equiroad info``)."""
    return {
        "file": str(recording.source),
        "channels": [
            {
                "name": ch.name,
                "unit": ch.unit,
                "fs": ch.fs,
                "samples": int(ch.values.size),
                "duration_s": ch.duration_s,
            }
            for ch in recording.channels
        ],
    }
