"""CSV time histories: one header row, numeric columns, ``time`` in seconds."""

from __future__ import annotations

import csv as _csv
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equiroad.analysis.checks import MIN_SAMPLES, check_sample_rate
from equiroad.errors import InputError
from equiroad.io.atomic import atomic_write, check_output_path
from equiroad.io.recording import Channel, Recording, check_one_time_base
from equiroad.io.registry import FileFormat

__all__ = [
    "FORMATS",
    "CsvTable",
    "read_csv",
    "read_recording",
    "uniform_sample_rate",
    "write_csv",
    "write_recording",
]


@dataclass(frozen=True)
class CsvTable:
    """Columns of a CSV file, in file order.

    Attributes
    ----------
    path : Path
        The file read.
    columns : dict[str, ndarray]
        Column name -> values, in file order.
    """

    path: Path
    columns: dict[str, np.ndarray]

    def column(self, name: str) -> np.ndarray:
        """Return a column, or raise :class:`InputError` naming the file and the columns.

        Parameters
        ----------
        name : str
            The column's name.
        """
        if name not in self.columns:
            raise InputError(
                f"{self.path}: missing column {name!r} (columns: {', '.join(self.columns)})"
            )
        return self.columns[name]

    def sample_rate(self) -> float:
        """Sample rate (Hz) from the ``time`` column, which must be uniform and increasing."""
        return uniform_sample_rate(self.column("time"), f"{self.path}: column 'time'")


def read_csv(path: str | Path) -> CsvTable:
    """Read a numeric CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Raises
    ------
    InputError
        For a missing or unreadable file, an empty file, a missing or duplicate header,
        a row of the wrong length, a non-numeric or empty cell (naming line and column),
        NaN or inf values, or fewer than the minimum number of samples.
    """
    p = Path(path)
    if not p.exists():
        raise InputError(f"{p}: no such file")
    if p.is_dir():
        raise InputError(f"{p}: is a folder, not a CSV file")
    try:
        with p.open(newline="", encoding="utf-8-sig") as handle:
            header = next(_csv.reader(handle), None)
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read as text CSV ({exc})") from None
    if not header or not any(h.strip() for h in header):
        raise InputError(f"{p}: empty file or missing header row")
    names = [h.strip() for h in header]
    for i, name in enumerate(names):
        if not name:
            raise InputError(f"{p}: header column {i + 1} has no name")
        if name in names[:i]:
            raise InputError(f"{p}: duplicate column {name!r} in header")
        try:
            float(name)
        except ValueError:
            continue
        raise InputError(f"{p}: header row looks numeric ({name!r}); a header row is required")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "no data": reported below
            data = np.loadtxt(
                p, delimiter=",", skiprows=1, ndmin=2, dtype=float, encoding="utf-8-sig"
            )
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except ValueError:
        _locate_bad_cell(p, names)
        raise InputError(f"{p}: cannot parse the numeric data") from None
    if data.size == 0:
        raise InputError(f"{p}: no data rows below the header")
    if data.shape[1] != len(names):
        raise InputError(f"{p}: {data.shape[1]} values per row but {len(names)} header names")
    bad = np.argwhere(~np.isfinite(data))
    if bad.size:
        row, col = bad[0]
        value = float(data[row, col])
        raise InputError(f"{p}: line {row + 2}, column {names[col]!r}: value {value} is not finite")
    if data.shape[0] < MIN_SAMPLES:
        raise InputError(f"{p}: {data.shape[0]} rows, at least {MIN_SAMPLES} are needed")
    return CsvTable(p, {n: np.ascontiguousarray(data[:, i]) for i, n in enumerate(names)})


def _locate_bad_cell(path: Path, names: list[str]) -> None:
    """Find the first bad cell with the slow reader and raise an error naming it."""
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = _csv.reader(handle)
        next(reader)
        for line, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                raise InputError(f"{path}: line {line} is empty")
            if len(row) != len(names):
                raise InputError(
                    f"{path}: line {line} has {len(row)} values, the header has {len(names)}"
                )
            for name, cell in zip(names, row, strict=True):
                try:
                    float(cell)
                except ValueError:
                    what = "empty cell" if not cell.strip() else f"non-numeric value {cell!r}"
                    raise InputError(f"{path}: line {line}, column {name!r}: {what}") from None


def uniform_sample_rate(time: np.ndarray, name: str = "time") -> float:
    """Return the sample rate (Hz) of a uniformly spaced, increasing time column.

    The spacing may deviate from the median step by 0.1 % (rounding in files).

    Parameters
    ----------
    time : ndarray
        Sample times (s).
    name : str
        What the column is, for messages.
    """
    t = np.asarray(time, dtype=float)
    if t.size < 2:
        raise InputError(f"{name}: fewer than 2 samples")
    step = np.diff(t)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        i = bad[0]
        raise InputError(f"{name}: not increasing at line {i + 3} (t={t[i + 1]!r} after {t[i]!r})")
    median = float(np.median(step))
    off = np.flatnonzero(np.abs(step - median) > 1e-3 * median)
    if off.size:
        i = off[0]
        raise InputError(
            f"{name}: not uniformly sampled at line {i + 3} (step {step[i]:.6g} s, "
            f"usual step {median:.6g} s)"
        )
    fs = (t.size - 1) / (t[-1] - t[0])
    return check_sample_rate(float(fs), name)


def write_csv(
    path: str | Path,
    columns: dict[str, np.ndarray],
    overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (),
) -> Path:
    """Write equal-length columns with a header row, atomically.

    Parameters
    ----------
    path : str or Path
        Output file.
    columns : dict of str to array_like
        Column name -> values, all of one length, in output order.
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Input files the output must not replace.

    Raises
    ------
    InputError
        When the output folder is missing, the path is an input, or the file exists and
        ``overwrite`` is false.
    """
    out = check_output_path(path, overwrite=overwrite, inputs=inputs)
    data = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    with atomic_write(out) as handle:
        handle.write(",".join(columns) + "\n")
        np.savetxt(handle, data, delimiter=",", fmt="%.12g")
    return out


def read_recording(path: str | Path) -> Recording:
    """A CSV file as a :class:`Recording`: one channel per column besides ``time``.

    CSV carries no units, so every channel's unit is "" (taken as SI, or given by the
    caller).

    Parameters
    ----------
    path : str or Path
        The file.
    """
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


def write_recording(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write a :class:`Recording` on one time base as ``time`` and one column per channel.

    Parameters
    ----------
    path : str or Path
        The file.
    recording : Recording
        The channels to write.
    overwrite : bool
        Replace an existing file.
    """
    check_one_time_base(path, recording)
    columns = {"time": recording.channels[0].time}
    columns |= {ch.name: ch.values for ch in recording.channels}
    return write_csv(path, columns, overwrite=overwrite)


FORMATS = (
    FileFormat(
        "csv", "text, a header row, time (s) and one column per channel", (".csv",),
        read_recording, write_recording, single_rate=True,
    ),
)  # fmt: skip
