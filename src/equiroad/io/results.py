"""Writing reconstructions (one channel or several) in any writable format.

- CSV: the stable columns ``time``, ``excitation``, ``accel_simulated``,
  ``accel_measured``; with several channels (or ``suffix_always``) each but ``time``
  suffixed ``_NAME``.
- RPC III: a rig drive file (``TIME_TYPE = DRIVE``) of the excitations alone, one channel
  per channel, under its channel's name (:func:`drive_channel_name`: ``excitation`` for
  a channel named only for what it measures, ``accel_unsprung``).
- Any other format: one channel per column, with its unit (m, m/s2).

The reconstructions are taken by their attributes (``fs``, ``excitation``,
``columns()``), so this module needs nothing from the estimators.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.io.csv import write_csv
from equiroad.io.formats import write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.registry import format_for_path

__all__ = ["DRIVE_FORMAT", "RESULT_UNITS", "drive_channel_name", "write_reconstructions"]


#: Units of the reconstruction's columns.
RESULT_UNITS = {
    "excitation": "m",
    "excitation_std": "m",
    "accel_simulated": "m/s2",
    "accel_measured": "m/s2",
}
#: The format whose files are rig drive files: the excitation alone.
DRIVE_FORMAT = "rpc3"


def write_reconstructions(
    path: str | Path,
    named: Sequence[tuple[str, Any]],
    time: np.ndarray | None = None,
    format: str | None = None,
    overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (),
    suffix_always: bool = False,
) -> Path:
    """Write one or more reconstructions into one file, atomically.

    Parameters
    ----------
    path : str or Path
        Output file; its extension gives the format unless ``format`` does.
    named : sequence of (str, Reconstruction)
        Channel name and reconstruction; all on one time base.
    time : array_like, optional
        Sample times (s) to write; the first reconstruction's (from 0) by default.
    format : str, optional
        A registered, writable format name.
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Input files the output must not replace.
    suffix_always : bool
        Suffix the column names with the channel name even for one channel.

    Returns
    -------
    Path
        The file written.
    """
    if not named:
        from equiroad.errors import InputError

        raise InputError(f"{path}: nothing to write (no reconstructions)")
    kind = format_for_path(path, format)
    first = named[0][1]
    fs = first.fs
    t = first.time if time is None else np.asarray(time, dtype=float)
    suffixed = suffix_always or len(named) > 1
    if kind.name == DRIVE_FORMAT:
        drive = [Channel(drive_channel_name(name), rec.excitation, fs, "m") for name, rec in named]
        return write_recording(
            path, Recording(drive), kind.name, overwrite=overwrite, time_type="DRIVE"
        )
    columns = [
        (f"{key}_{name}" if suffixed else key, RESULT_UNITS[key], values)
        for name, rec in named
        for key, values in rec.columns().items()
        if key != "time"
    ]
    if kind.name == "csv":
        table = {"time": t} | {column: values for column, _, values in columns}
        return write_csv(path, table, overwrite=overwrite, inputs=inputs)
    start = float(t[0])
    channels = [Channel(column, values, fs, unit, start) for column, unit, values in columns]
    return write_recording(path, Recording(channels), kind.name, overwrite=overwrite)


#: Channel names that say what was measured, not where: a drive channel of such a name
#: is the excitation.
_GENERIC = ("accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force", "excitation")


def drive_channel_name(name: str) -> str:
    """A drive file's channel name for a reconstructed channel: its own (``FL``), one
    channel or several alike, or ``excitation`` where it was named only for what it
    measures.

    Parameters
    ----------
    name : str
        The measured channel's name.
    """
    return "excitation" if name in _GENERIC else name
