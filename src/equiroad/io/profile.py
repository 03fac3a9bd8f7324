"""Road profiles and excitations as two-column files.

Accepted: a CSV with a header naming the columns (``distance`` or ``distance_m`` with
``elevation``, ``elevation_m`` or ``elevation_mm``; or ``time`` with ``excitation``), or
a whitespace-separated text file of two numeric columns without a header (distance
in m, elevation in m).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from equiroad.errors import InputError
from equiroad.io.units import LENGTH

__all__ = [
    "Series",
    "read_series",
]

# column suffixes: none or _m (metres), _mm (millimetres)
_UNITS = {"": 1.0} | {f"_{unit}": factor for unit, factor in LENGTH.items()}
#: Units a decorated header may give a length (``elevation [mm]``).
_UNITS_BY_NAME = dict(LENGTH)


@dataclass(frozen=True)
class Series:
    """A two-column series: ``kind`` is "profile" (m, m) or "excitation" (s, m).

    Attributes
    ----------
    kind : str
        "profile" or "excitation".
    x : ndarray
        Distance (m) or time (s).
    y : ndarray
        Elevation or excitation (m).
    path : Path
        The file read.
    """

    kind: str
    x: np.ndarray
    y: np.ndarray
    path: Path


def _column(names: list[str], stem: str, path: Path | None = None) -> tuple[int, float] | None:
    """The column of ``stem`` (``elevation``, ``elevation_mm``, ``Elevation [mm]``) and its
    factor to metres; a unit that is not a length is an error naming it."""
    from equiroad.io.csv_dialect import base_and_unit

    for i, header in enumerate(names):
        base, unit = base_and_unit(header)
        base = base.lower()
        if unit and base == stem:
            if stem == "time":
                from equiroad.io.csv_dialect import TIME_UNITS

                if unit in TIME_UNITS:
                    return i, TIME_UNITS[unit]
            elif unit in _UNITS_BY_NAME:
                return i, _UNITS_BY_NAME[unit]
            raise InputError(f"{path}: column {header!r}: unit {unit!r} is not "
                             f"{'a time' if stem == 'time' else 'a length (m, mm)'}")  # fmt: skip
        for suffix, factor in _UNITS.items():
            if base == stem + suffix:
                return i, factor
    return None


def read_series(
    path: str | Path, delimiter: str | None = None, decimal: str | None = None
) -> Series:
    """Read a profile (distance, elevation) or an excitation (time, excitation).

    Parameters
    ----------
    path : str or Path
        A CSV or whitespace-separated text file; an Excel ``sep=`` first line is read as
        the delimiter.
    delimiter : str, optional
        The delimiter of a file with a header [the first of ``,``, ``;`` or a tab in
        it]; whitespace without a header.
    decimal : str, optional
        The decimal mark, ``.`` (the default) or ``,``.

    Raises
    ------
    InputError
        For a missing file, an unknown header, non-numeric values (naming the line), or
        fewer than 4 points. NaN values are passed on (the IRI names their position).
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such file")
    if decimal not in (None, ".", ","):
        raise InputError(f"{p}: the decimal mark is . or ,, got {decimal!r}", "decimal")
    from equiroad.io.text_encoding import text_encoding

    encoding = text_encoding(p)
    try:
        with p.open(encoding=encoding) as handle:
            first = handle.readline()
            skip = 0
            if first.strip().lower().startswith("sep=") and len(first.strip()) == 5:
                delimiter, skip = delimiter or first.strip()[4], 1
                first = handle.readline()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read as text ({exc})") from None
    if delimiter is not None and delimiter == decimal:
        raise InputError(f"{p}: the delimiter and the decimal mark are both {delimiter!r}")
    # a header is a row that is not numbers, whatever separates them
    headed = not _is_numeric_row(first.replace(",", " ").replace(";", " "))
    if headed:
        delimiter = delimiter or next((d for d in (",", ";", "\t") if d in first), None)
    if headed and delimiter is not None:
        names = [h.strip() for h in first.strip().split(delimiter)]
        data = _load(p, delimiter, skip + 1, decimal, encoding)
        if data.shape[1] != len(names):
            raise InputError(f"{p}: {data.shape[1]} values per row but {len(names)} header names")
        dist, elev = _column(names, "distance", p), _column(names, "elevation", p)
        if dist is not None and elev is not None:
            x = data[:, dist[0]] * dist[1]
            return Series("profile", x, data[:, elev[0]] * elev[1], p)
        time, excite = _column(names, "time", p), _column(names, "excitation", p)
        if time is not None and excite is not None:
            return Series("excitation", data[:, time[0]], data[:, excite[0]] * excite[1], p)
        raise InputError(
            f"{p}: expected columns distance, elevation (a profile) or time, excitation; "
            f"found {', '.join(names)}"
        )
    data = _load(p, delimiter, skip, decimal, encoding)
    if data.shape[1] != 2:
        raise InputError(
            f"{p}: expected two columns (distance m, elevation m), found {data.shape[1]}"
        )
    return Series("profile", data[:, 0], data[:, 1], p)


def _is_numeric_row(text: str) -> bool:
    try:
        [float(v) for v in text.split()]
    except ValueError:
        return False
    return bool(text.split())


def _load(path: Path, delimiter: str | None, skiprows: int, decimal: str | None = None,
          encoding: str = "utf-8-sig") -> np.ndarray:  # fmt: skip
    comma = None if decimal != "," else (lambda cell: float(cell.replace(",", ".")))
    try:
        data = np.loadtxt(path, delimiter=delimiter, skiprows=skiprows, ndmin=2,
                          encoding=encoding, converters=comma)  # fmt: skip
    except ValueError:
        with path.open(encoding=encoding) as handle:
            for line, row in enumerate(handle, start=1):
                if line <= skiprows:
                    continue
                cells = row.strip().split(delimiter) if delimiter else row.split()
                for cell in cells:
                    try:
                        float(cell.replace(",", ".") if comma else cell)
                    except ValueError:
                        raise InputError(
                            f"{path}: line {line}: non-numeric value {cell.strip()!r}"
                        ) from None
        raise InputError(f"{path}: rows of different lengths") from None
    if data.shape[0] < 4:
        raise InputError(f"{path}: {data.shape[0]} points, at least 4 are needed")
    return data
