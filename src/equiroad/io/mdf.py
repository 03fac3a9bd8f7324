"""ASAM MDF4 measurement files through asammdf (optional extra ``[mdf]``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError
from equiroad.io.atomic import atomic_path, check_output_path
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import FileFormat

__all__ = [
    "FORMATS",
    "read_mdf",
    "write_mdf",
]


def _asammdf():
    return optional_import("asammdf", "mdf", "MDF4 files")


def read_mdf(path: str | Path) -> Recording:
    """Read every channel (except time masters) of an MDF file; uniform time bases only.

    Parameters
    ----------
    path : str or Path
        The file.
    """
    asammdf = _asammdf()
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    try:
        mdf = asammdf.MDF(str(p))
    except Exception as exc:  # asammdf raises several kinds for a bad file
        raise InputError(f"{p}: not a readable MDF file ({exc})") from None
    channels = []
    with mdf:
        for name in mdf.channels_db:
            if name in ("t", "time") or name.startswith("$"):
                continue
            try:
                signal = mdf.get(name)
            except Exception as exc:
                raise InputError(f"{p}: channel {name!r} cannot be read ({exc})") from None
            t = np.asarray(signal.timestamps, dtype=float)
            values = np.asarray(signal.samples)
            if values.ndim != 1 or t.size < 2 or not np.issubdtype(values.dtype, np.number):
                continue
            step = np.diff(t)
            if np.any(np.abs(step - np.median(step)) > 1e-3 * np.median(step)):
                raise InputError(
                    f"{p}: channel {name!r} is not uniformly sampled (use --resample after "
                    "converting it to a uniform base)"
                )
            fs = float((t.size - 1) / (t[-1] - t[0]))
            channels.append(Channel(name, values.astype(float), fs, signal.unit or "", float(t[0])))
    if not channels:
        raise InputError(f"{p}: no numeric channels")
    return Recording(channels, {}, p)


def write_mdf(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write the channels as one MDF 4.10 data group.

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    overwrite : bool
        Replace an existing file.
    """
    asammdf = _asammdf()
    out = check_output_path(path, overwrite=overwrite)
    signals = [
        asammdf.Signal(samples=ch.values, timestamps=ch.time, name=ch.name, unit=ch.unit)
        for ch in recording.channels
    ]
    mdf = asammdf.MDF(version="4.10")
    mdf.append(signals)
    with atomic_path(out, ".mf4") as tmp:
        mdf.save(str(tmp), overwrite=True)
        mdf.close()
    return out


FORMATS = (FileFormat("mdf", "ASAM MDF4", (".mf4", ".mdf"), read_mdf, write_mdf, extra="mdf"),)
