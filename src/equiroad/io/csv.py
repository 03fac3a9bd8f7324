"""CSV time histories: a header row, numeric columns, a time column.

Read as people export them (:mod:`equiroad.io.csv_dialect`): the delimiter (``,`` ``;``
tab) and the decimal mark sniffed or given, quoted numbers, the time column found by its
name in any case and with a unit (``Time``, ``time [s]``, ``Time (ms)``, or
``time_column``), units from header decorations (``FL [g]``) or a row of units. Written
with ``,`` and ``.``, ``time`` in seconds; a recording's channels carry their units as
``name [unit]``.
"""

from __future__ import annotations

import csv as _csv
import dataclasses
import io
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from equiroad.analysis.checks import MIN_SAMPLES, check_sample_rate
from equiroad.analysis.time_steps import first_step, median_step
from equiroad.errors import InputError
from equiroad.io.atomic import atomic_write, check_output_path
from equiroad.io.recording import Channel, Recording, check_one_time_base, check_unique_names
from equiroad.io.registry import FileFormat

__all__ = [
    "COMPILED_FROM_BYTES",
    "COMPILED_FROM_VALUES",
    "FORMATS",
    "MAX_LINE",
    "CsvTable",
    "read_csv",
    "read_recording",
    "sample_times",
    "uniform_sample_rate",
    "write_csv",
    "write_csv_blocks",
    "write_recording",
]


#: The longest header or data line read (characters).
MAX_LINE = 1_000_000


@dataclass(frozen=True)
class CsvTable:
    """Columns of a CSV file, in file order.

    Attributes
    ----------
    path : Path
        The file read.
    columns : dict[str, ndarray]
        Column name -> values, in file order; names without their unit decorations, the
        time column as ``time`` in seconds.
    units : dict[str, str]
        Column name -> its unit from the header or the unit row ("" when none).
    time_name : str
        The time column's name in the file (``time``, ``Zeit``, ``time_offset``).
    missing : dict[str, ndarray]
        A column with empty cells -> where they are (bool per row): a channel written
        only on the rows where it has a sample; its values there are NaN.
    """

    path: Path
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    time_name: str = "time"
    missing: dict[str, np.ndarray] = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        """Return a column, or raise :class:`InputError` naming the file and the columns.

        Parameters
        ----------
        name : str
            The column's name.
        """
        if name not in self.columns:
            hint = "; --time-column NAME names the time column" if name == "time" else ""
            raise InputError(f"{self.path}: missing column {name!r} (columns: "
                             f"{', '.join(self.columns)}){hint}")  # fmt: skip
        return self.columns[name]

    def sample_rate(self) -> float:
        """Sample rate (Hz) from the ``time`` column, which must be uniform and increasing."""
        return uniform_sample_rate(self.column("time"), f"{self.path}: column {self.time_name!r}")


def read_csv(
    path: str | Path,
    delimiter: str | None = None,
    decimal: str | None = None,
    time_column: str | None = None,
    non_finite: str = "refuse",
) -> CsvTable:
    """Read a numeric CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    delimiter, decimal : str, optional
        ``,`` ``;`` or a tab, and ``.`` or ``,``; sniffed when not given.
    time_column : str, optional
        The time column's name; by default the column named ``time`` in any case, with
        or without a unit (s, ms, us, min).
    non_finite : {"refuse", "keep"}
        A NaN or inf value: refused naming its line and column (the default), or kept
        in a channel (``info`` lists them; the time column never holds one).

    Raises
    ------
    InputError
        For a missing or unreadable file, an empty file, a missing or duplicate header,
        a row of the wrong length, a non-numeric or empty cell (naming line and column),
        NaN or inf values, or fewer than the minimum number of samples.
    """
    from equiroad.io.csv_dialect import TIME_UNITS, sniff
    from equiroad.io.inputs import check_input_file
    from equiroad.io.text_encoding import text_encoding

    p = check_input_file(path, text=True)
    encoding = text_encoding(p)
    try:
        with p.open(newline="", encoding=encoding) as handle:
            # a line is read to at most MAX_LINE characters: a 50 MB header is no header
            first = [handle.readline(MAX_LINE + 1) for _ in range(8)]
        first = [line for line in first if line]
        if any(len(line) > MAX_LINE for line in first):
            raise InputError(f"{p}: a line of its first eight is longer than {MAX_LINE} "
                             f"characters: not a CSV table")  # fmt: skip
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read as text CSV ({exc})") from None
    if not first or not first[0].strip():
        raise InputError(f"{p}: empty file or missing header row")
    dialect = dataclasses.replace(sniff(first, str(p), delimiter, decimal), encoding=encoding)
    names = dialect.names
    for i, name in enumerate(names):
        if not name:
            raise InputError(f"{p}: header column {i + 1} has no name")
        if name in names[:i]:
            raise InputError(f"{p}: duplicate column {name!r} in header")
        try:
            float(name.replace(",", "."))
        except ValueError:
            continue
        raise InputError(f"{p}: header row looks numeric ({name!r}); a header row is required")
    data, empty = _numbers(p, dialect)
    if data.size == 0:
        raise InputError(f"{p}: no data rows below the header")
    if data.shape[1] != len(names):
        raise InputError(f"{p}: {data.shape[1]} values per row but {len(names)} header names")
    wanted_time = (time_column or "time").strip().lower()
    if empty is not None:
        timed = [i for i, n in enumerate(names) if n.lower() == wanted_time]
        if timed and np.any(empty[:, timed[0]]):
            row = int(np.argmax(empty[:, timed[0]]))
            line = row + dialect.data_start + 1
            raise InputError(f"{p}: line {line}, column {names[timed[0]]!r}: empty cell (every "
                             f"row needs its time)")  # fmt: skip
    bad = _first_non_finite(data, empty, names, time_column, non_finite == "keep")
    if bad is not None:
        row, col = bad
        value = float(data[row, col])
        line = row + dialect.data_start + 1
        raise InputError(f"{p}: line {line}, column {names[col]!r}: value {value} is not finite")
    if data.shape[0] < MIN_SAMPLES:
        raise InputError(f"{p}: {data.shape[0]} rows, at least {MIN_SAMPLES} are needed")
    columns = {n: np.ascontiguousarray(data[:, i]) for i, n in enumerate(names)}
    missing = {}
    if empty is not None:
        missing = {n: empty[:, i].copy() for i, n in enumerate(names) if np.any(empty[:, i])}
    for name, cells in missing.items():
        # most rows filled: an empty cell is a dropout, not a slower channel's row
        if np.count_nonzero(cells) < 0.5 * cells.size:
            row = int(np.argmax(cells))
            raise InputError(f"{p}: line {row + dialect.data_start + 1}, column {name!r}: "
                             f"empty cell")  # fmt: skip
    units = dict(zip(names, dialect.units, strict=True))
    wanted = time_column.strip().lower() if time_column else "time"
    found = [n for n in names if n.lower() == wanted]
    if time_column and not found:
        raise InputError(f"{p}: no column {time_column!r} (columns: {', '.join(names)})",
                         "time-column")  # fmt: skip
    if found:
        name = found[0]
        unit = units.pop(name) or "s"
        if unit not in TIME_UNITS:
            raise InputError(f"{p}: column {name!r}: unit {unit!r} is not a time unit "
                             f"({', '.join(TIME_UNITS)})")  # fmt: skip
        if "time" in columns and name != "time":
            raise InputError(f"{p}: two time columns, {name!r} and 'time'")
        values = columns.pop(name)
        if TIME_UNITS[unit] != 1.0:  # seconds kept as read (no copy of the column)
            values = values * TIME_UNITS[unit]
        columns = {"time": values, **columns}
        return CsvTable(p, columns, units, name, missing)
    return CsvTable(p, columns, units, missing=missing)


def _first_non_finite(data, empty, names, time_column, keep) -> tuple[int, int] | None:
    """The first (row, column) in row order holding NaN or inf where a cell is not
    empty (only the time column's where ``keep``), a block of rows at a time (a long
    file's values are mapped: no mask of the table's size)."""
    from equiroad.io.series_store import in_blocks

    timed = [i for i, n in enumerate(names) if n.lower() == (time_column or "time").lower()]
    for first, block in in_blocks(data):
        bad = ~np.isfinite(block)
        if empty is not None:
            bad &= ~empty[first : first + block.shape[0]]
        found = np.argwhere(bad)
        if found.size and keep:
            found = found[np.isin(found[:, 1], timed)]  # a time must be finite all the same
        if found.size:
            return first + int(found[0, 0]), int(found[0, 1])
    return None


def _numbers(path: Path, dialect) -> tuple[np.ndarray, np.ndarray | None]:
    """The data rows as floats, and where a cell is empty (None: no empty cell): numpy's
    reader on the file, or on its text made plain (quotes off, decimal commas made points)
    for another dialect; a file with empty cells (a channel written only where it has a
    sample) row by row."""
    if dialect.encoding == "utf-8-sig" and path.stat().st_size >= _compiled_from(
        COMPILED_FROM_BYTES
    ):
        from equiroad.io.csv_numbers import parse_numbers

        # the compiled pass (numpy's numbers, bit for bit); None for anything else
        fast = parse_numbers(path, dialect.data_start, len(dialect.names), dialect.delimiter,
                             dialect.decimal)  # fmt: skip
        if fast is not None:
            return fast, None
    plain = dialect.delimiter == "," and dialect.decimal == "."
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "no data": reported below
            if plain:
                try:
                    return np.loadtxt(path, delimiter=",", skiprows=dialect.data_start, ndmin=2,
                                      dtype=float, encoding=dialect.encoding), None  # fmt: skip
                except ValueError:
                    pass  # quoted numbers, say: the slower way below
            return np.loadtxt(_plain_body(path, dialect), delimiter=dialect.delimiter,
                              ndmin=2, dtype=float), None  # fmt: skip
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except ValueError:
        cut = _locate_bad_cell(path, dialect)
        if cut is None:
            raise InputError(f"{path}: cannot parse the numeric data") from None
    if isinstance(cut, str):  # "sparse"
        return _sparse_numbers(path, dialect)
    # the last line cut short (a logger stopped mid-write): read up to the line before
    line, values = cut
    from equiroad.errors import InputWarning

    warnings.warn(f"{path}: line {line} is cut short ({values} of {len(dialect.names)} "
                  f"values) and is the file's last: the file ends mid-line (a logger "
                  f"stopped mid-write?); read up to line {line - 1}", InputWarning,
                  stacklevel=3)  # fmt: skip
    return np.loadtxt(_plain_body(path, dialect), delimiter=dialect.delimiter, ndmin=2,
                      dtype=float, max_rows=line - 1 - dialect.data_start), None  # fmt: skip


def _plain_body(path: Path, dialect) -> io.StringIO:
    """The data rows' text made plain for numpy's reader: quotes off, decimal commas
    made points."""
    text = path.read_text(encoding=dialect.encoding)
    body = text.split("\n", dialect.data_start)[-1].replace('"', "")
    if dialect.decimal == ",":
        body = body.replace(",", ".")
    return io.StringIO(body)


def _sparse_numbers(path: Path, dialect) -> tuple[np.ndarray, np.ndarray]:
    """Every data row, an empty cell NaN and marked: a channel written only on the rows
    where it has a sample (a 10 Hz GPS among 2 kHz rows). Any other fault is one line
    naming its line (a last line cut short: read up to the line before, said)."""
    names = dialect.names
    values, empty = [], []
    with path.open(newline="", encoding=dialect.encoding) as handle:
        rows = enumerate(_csv.reader(handle, delimiter=dialect.delimiter), start=1)
        for _ in range(dialect.data_start):
            next(rows, None)
        for line, row in rows:
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(names):
                if all(not any(c.strip() for c in rest) for _, rest in rows):
                    from equiroad.errors import InputWarning

                    warnings.warn(f"{path}: line {line} is cut short ({len(row)} of "
                                  f"{len(names)} values) and is the file's last; read up to "
                                  f"line {line - 1}", InputWarning, stacklevel=4)  # fmt: skip
                    break
                raise InputError(f"{path}: line {line} has {len(row)} values, the header has "
                                 f"{len(names)}")  # fmt: skip
            cells = [c.strip() for c in row]
            numbers = []
            for name, cell in zip(names, cells, strict=True):
                if not cell:
                    numbers.append(np.nan)
                    continue
                try:
                    numbers.append(
                        float(cell.replace(",", ".") if dialect.decimal == "," else cell)
                    )
                except ValueError:
                    raise InputError(f"{path}: line {line}, column {name!r}: non-numeric value "
                                     f"{cell!r}") from None  # fmt: skip
            values.append(numbers)
            empty.append([not cell for cell in cells])
    return np.asarray(values, dtype=float).reshape(-1, len(names)), np.asarray(
        empty, dtype=bool
    ).reshape(-1, len(names))


def _locate_bad_cell(path: Path, dialect) -> tuple[int, int] | str | None:
    """Find the first bad cell with the slow reader and raise an error naming it; or,
    where the bad line is the file's last and short of cells (cut mid-write), return
    (its line, its values); ``"sparse"`` where the first fault is an empty cell."""
    names = dialect.names
    with path.open(newline="", encoding=dialect.encoding) as handle:
        rows = enumerate(_csv.reader(handle, delimiter=dialect.delimiter), start=1)
        for _ in range(dialect.data_start):
            next(rows, None)
        for line, row in rows:
            problem = _row_problem(row, names, dialect.decimal)
            if problem is None:
                continue
            if problem.endswith(": empty cell"):
                return "sparse"  # a channel with samples on some rows only
            cells = [c.strip() for c in row]
            cut = (
                any(cells)
                and len(row) <= len(names)
                and line > dialect.data_start + 1
                and (len(row) < len(names) or not _numeric(cells[-1], dialect.decimal))
            )
            if cut and all(not any(c.strip() for c in rest) for _, rest in rows):
                return line, sum(1 for c in cells if c)
            raise InputError(f"{path}: line {line}{problem}")
    return None


def _row_problem(row: list[str], names: list[str], decimal: str) -> str | None:
    """What is wrong with a data row, as the end of a message after its line, or None."""
    if not row or all(not c.strip() for c in row):
        return " is empty"
    if len(row) != len(names):
        return f" has {len(row)} values, the header has {len(names)}"
    for name, cell in zip(names, row, strict=True):
        if not _numeric(cell.strip(), decimal):
            what = "empty cell" if not cell.strip() else f"non-numeric value {cell!r}"
            return f", column {name!r}: {what}"
    return None


def _numeric(cell: str, decimal: str) -> bool:
    try:
        float(cell.replace(",", ".") if decimal == "," else cell)
    except ValueError:
        return False
    return True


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
    # the steps a block at a time, but for the median (in place: one series of steps)
    i = first_step(t, lambda step: step <= 0)
    if i is not None:
        raise InputError(f"{name}: not increasing at line {i + 3} (t={t[i + 1]!r} after {t[i]!r})")
    median = median_step(t)
    i = first_step(t, lambda step: np.abs(step - median) > 1e-3 * median)
    if i is not None:
        step = np.diff(t[i : i + 2])
        rate = (t.size - 1) / (t[-1] - t[0]) if t[-1] > t[0] else float("nan")
        raise InputError(
            f"{name}: not uniformly sampled at line {i + 3} (step {step[0]:.6g} s, "
            f"usual step {median:.6g} s; mean rate {rate:.6g} Hz): --resample HZ puts "
            f"jittered or irregular time stamps onto a uniform grid"
        )
    fs = (t.size - 1) / (t[-1] - t[0])
    # any positive rate reads (info, convert, a 1 Hz channel written back); the band's
    # floor is the reconstruction's, checked where one is made (check_signal)
    if not (np.isfinite(fs) and fs > 0):
        raise InputError(f"{name}: sample rate must be a positive number, got {fs!r}")
    return float(fs)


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
    check_output_path(path, overwrite=overwrite, inputs=inputs)
    arrays = [np.asarray(v, dtype=float) for v in columns.values()]
    time = np.asarray(columns.get("time", ()), dtype=float)
    largest_time = _largest_magnitude(time)
    rows = arrays[0].shape[0] if arrays else 0
    if any(a.shape != (rows,) for a in arrays):  # np.column_stack's own error
        return write_csv_blocks(path, list(columns), [np.column_stack(arrays)], largest_time,
                                overwrite, inputs)  # fmt: skip

    from equiroad.io.series_store import stacked_rows

    # the rows stacked a chunk at a time: no copy of the whole table
    blocks = (stacked_rows(arrays, first, first + _ROWS_PER_WRITE)
              for first in range(0, rows, _ROWS_PER_WRITE))  # fmt: skip
    return write_csv_blocks(
        path, list(columns), blocks, largest_time, overwrite, inputs, rows * len(arrays)
    )


def _largest_magnitude(values: np.ndarray) -> float:
    """The largest |value| (0 when empty), a block at a time (a mapped column's pages
    given back)."""
    from equiroad.io.series_store import in_blocks

    largest = 0.0
    for _, block in in_blocks(values):
        if block.size:
            largest = max(largest, abs(float(np.max(block))), abs(float(np.min(block))))
    return largest


def write_csv_blocks(
    path: str | Path,
    names: list[str],
    blocks: Iterable[np.ndarray],
    largest_time_s: float,
    overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (),
    total_values: int = 0,
) -> Path:
    """Write columns given as blocks of rows, atomically: :func:`write_csv` for a table
    too long to hold.

    Parameters
    ----------
    path : str or Path
        Output file.
    names : list of str
        Column names; a ``time`` column is written with microseconds when
        ``largest_time_s`` is an absolute (epoch) time.
    blocks : iterable of ndarray, each shape (M, len(names))
        The rows, in order.
    largest_time_s : float
        The largest absolute time in the ``time`` column (s).
    overwrite, inputs
        As for :func:`write_csv`.
    total_values : int
        The table's values, where known: the compiled formatting is chosen by the
        table's size, not its blocks' (else by each block's).
    """
    out = check_output_path(path, overwrite=overwrite, inputs=inputs)
    # an absolute (epoch) time keeps microseconds; twelve digits would round it to seconds
    formats = ["%.6f" if name == "time" and largest_time_s >= 1e5 else "%.12g" for name in names]
    row = ",".join(formats) + "\n"
    compiled = all(f == "%.12g" for f in formats)
    with atomic_write(out) as handle:
        handle.write(",".join(_quoted(name) for name in names) + "\n")
        for block in blocks:
            block = np.asarray(block, dtype=float).reshape(-1, len(names))
            # np.savetxt's bytes: by the compiled formatting (io.csv_format), else the
            # rows of a chunk in one % of one format (savetxt applies it row by row)
            for first in range(0, block.shape[0], _ROWS_PER_WRITE):
                part = block[first : first + _ROWS_PER_WRITE]
                if compiled and max(block.size, total_values) >= _compiled_from(
                    COMPILED_FROM_VALUES
                ):
                    from equiroad.io.csv_format import format_rows

                    handle.flush()  # ASCII bytes, past the text layer
                    handle.buffer.write(format_rows(part))  # type: ignore[attr-defined]
                else:
                    handle.write((row * part.shape[0]) % tuple(part.ravel().tolist()))
    return out


#: The compiled reader and writer take a file from this size, a block from this many
#: values, where numba is loaded already (a reconstruction's kernels); numba's first load
#: and the pass's (0.8 s) are worth it only from :data:`_UNLOADED_FACTOR` times as much
#: (numpy's reader takes 0.5 us a row, Python's % 0.4 us a value). Below, those.
COMPILED_FROM_BYTES = 1 << 20
COMPILED_FROM_VALUES = 1 << 15
_UNLOADED_FACTOR = 32


def _compiled_from(size: int) -> int:
    import sys

    return size if "numba" in sys.modules else size * _UNLOADED_FACTOR


#: Rows formatted at once by :func:`write_csv_blocks`.
_ROWS_PER_WRITE = 1 << 15


def _quoted(name: str) -> str:
    """A header cell, quoted (RFC 4180) when it holds a comma, a quote or a newline."""
    if any(c in name for c in ',"\n\r'):
        return '"' + name.replace('"', '""') + '"'
    return name


def read_recording(
    path: str | Path,
    delimiter: str | None = None,
    decimal: str | None = None,
    time_column: str | None = None,
    resample_hz: float | None = None,
    non_finite: str = "refuse",
) -> Recording:
    """A CSV file as a :class:`Recording`: one channel per column besides ``time``.

    A channel's unit is the header's decoration or the unit row's entry, else "" (taken
    as SI, or given by the caller).

    Parameters
    ----------
    path : str or Path
        The file.
    delimiter, decimal, time_column : str, optional
        As for :func:`read_csv`.
    resample_hz : float, optional
        Where the time stamps are not uniform (a logger's jitter, an irregular channel),
        the rate (Hz) of the uniform grid they are put onto
        (:func:`~equiroad.analysis.resampling.uniform_from_irregular`); without it such
        a file is refused, saying so.
    non_finite : {"refuse", "keep"}
        As for :func:`read_csv`.
    """
    table = read_csv(path, delimiter, decimal, time_column, non_finite)
    time = table.column("time")
    values = {name: v for name, v in table.columns.items()
              if name != "time" and name not in table.missing}  # fmt: skip
    sparse = [_sparse_channel(path, name, time, table.columns[name], ~empty,
                              table.units.get(name, ""), resample_hz)
              for name, empty in table.missing.items()]  # fmt: skip
    source = f"{path}: column {table.time_name!r}"
    try:
        fs = table.sample_rate()
    except InputError as exc:
        if "not uniformly sampled" not in str(exc):
            raise
        from equiroad.analysis.resampling import rounded_clock, uniform_from_irregular
        from equiroad.errors import InputWarning

        line = rounded_clock(time)
        if resample_hz is None and line is not None:
            # a clock's rounding of uniform samples (stamps to 1 ms at 105 Hz): read at
            # the clock's rate, said
            fs, start, jitter = line
            warnings.warn(f"{source}: time stamps within {jitter * 1e3:.3g} ms of a uniform "
                          f"{fs:.6g} Hz clock (rounded as they were logged): read as uniform "
                          f"at {fs:.6g} Hz", InputWarning, stacklevel=2)  # fmt: skip
        elif resample_hz is None:
            raise
        else:  # jittered or irregular time stamps, resampled as asked (--resample)
            fs = check_sample_rate(float(resample_hz), "resample_hz")
            done = uniform_from_irregular(time, values, fs, source)
            start, values = done.start_s, done.columns
            warnings.warn(f"{path}: {done.describe(fs)}", InputWarning, stacklevel=2)
    else:
        start = float(time[0])
    channels = [Channel(name, v, fs, table.units.get(name, ""), start)
                for name, v in values.items()]  # fmt: skip
    channels += [ch for ch in sparse if ch is not None]
    return Recording.of(channels, path, "channel columns besides 'time'")


def _sparse_channel(path, name: str, time: np.ndarray, values: np.ndarray, present: np.ndarray,
                    unit: str, resample_hz: float | None) -> Channel | None:  # fmt: skip
    """A column written only on some rows: a channel of its own at the rate of its rows
    (said), resampled where they are irregular and a rate is given, else left out (said)."""
    from equiroad.errors import InputWarning

    t, v = time[present], values[present]
    source = f"{path}: column {name!r}"
    if t.size < 2:
        warnings.warn(f"{source}: {t.size} sample(s) among its empty cells: left out",
                      InputWarning, stacklevel=3)  # fmt: skip
        return None
    try:
        fs = uniform_sample_rate(t, source)
        start = float(t[0])
    except InputError:
        from equiroad.analysis.resampling import rounded_clock, uniform_from_irregular

        line = rounded_clock(t)
        if line is not None:
            fs, start, _ = line
        elif resample_hz is not None:
            done = uniform_from_irregular(t, {name: v}, float(resample_hz), source)
            fs, start, v = float(resample_hz), done.start_s, done.columns[name]
        else:
            warnings.warn(f"{source}: its samples (the rows that are not empty) are not "
                          f"evenly spaced: left out; --resample HZ reads it", InputWarning,
                          stacklevel=3)  # fmt: skip
            return None
    warnings.warn(f"{source}: written on {t.size} of {time.size} rows: read as a channel of "
                  f"its own at {fs:.6g} Hz", InputWarning, stacklevel=3)  # fmt: skip
    return Channel(name, np.ascontiguousarray(v), fs, unit, start)


def write_recording(path: str | Path, recording: Recording, overwrite: bool = False) -> Path:
    """Write a :class:`Recording` on one time base as ``time`` and one column per channel.

    Parameters
    ----------
    path, recording, overwrite
        The file, its channels and whether an existing file is replaced, as
        :func:`~equiroad.io.formats.write_recording` passes them.
    """
    check_one_time_base(path, recording)
    names = [f"{ch.name} [{ch.unit}]" if ch.unit else ch.name for ch in recording.channels]
    clash = [ch.name for ch in recording.channels if ch.name.lower() == "time"]
    if clash:
        raise InputError(f"{path}: a channel named {clash[0]!r} would be read as the time "
                         f"column; rename it")  # fmt: skip
    check_unique_names(path, recording, "a CSV column")
    columns = {"time": sample_times(recording.channels[0])}
    columns |= {name: ch.values for name, ch in zip(names, recording.channels, strict=True)}
    return write_csv(path, columns, overwrite=overwrite)


def sample_times(channel: Channel) -> np.ndarray:
    """A channel's sample times (s), :attr:`Channel.time`'s numbers; a long channel's
    in a working file, made a block at a time (not held in memory).

    Parameters
    ----------
    channel : Channel
        The channel.
    """
    from equiroad.io.series_store import BLOCK_ROWS, release, table_for

    n = channel.values.size
    times = table_for(n, 1)[:, 0]
    for first in range(0, n, BLOCK_ROWS):
        last = min(n, first + BLOCK_ROWS)
        times[first:last] = channel.start_s + np.arange(first, last) / channel.fs
        release(times)
    return times


FORMATS = (
    FileFormat(
        "csv", "text, a header row, time (s) and one column per channel", (".csv",),
        read_recording, write_recording, single_rate=True,
    ),
)  # fmt: skip
