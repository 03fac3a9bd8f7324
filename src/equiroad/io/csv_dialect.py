"""CSV as people export it: the delimiter and decimal mark sniffed, units in the header.

Loggers and spreadsheets write ``;`` with decimal commas, tabs, quoted numbers (RFC
4180), ``Time``, ``time [s]`` or ``Time (ms)``, a channel's unit in its header (``FL [g]``,
``FL (m/s^2)``) or in a row of units under the header. This module reads what a header
and the first rows say; :mod:`equiroad.io.csv` parses the numbers with it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from equiroad.errors import InputError

__all__ = [
    "DECIMALS",
    "DELIMITERS",
    "TIME_UNITS",
    "Dialect",
    "base_and_unit",
    "named_delimiter",
    "sniff",
]

#: Delimiters tried, in order of preference.
DELIMITERS = (",", ";", "\t")
#: Decimal marks.
DECIMALS = (".", ",")
#: Time units a time column may carry, and their factor to s.
TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "min": 60.0}
_DECORATED = re.compile(r"^(?P<name>.*?)\s*(?:\[(?P<br>[^\]]*)\]|\((?P<pa>[^)]*)\))\s*$")
_NUMBER = re.compile(r"^[+-]?(\d+([.,]\d*)?|[.,]\d+)([eE][+-]?\d+)?$")


@dataclass(frozen=True)
class Dialect:
    """How a CSV file is written.

    Attributes
    ----------
    delimiter : str
        ``,``, ``;`` or a tab.
    decimal : str
        ``.`` or ``,``.
    names : list of str
        The header's names, their unit decorations taken off.
    units : list of str
        Each column's unit from its decoration or the unit row ("" when none).
    unit_row : bool
        A row of units follows the header.
    preamble : int
        Lines before the header (Excel's ``sep=,`` line).
    encoding : str
        The codec the file is read with (:func:`~equiroad.io.text_encoding.text_encoding`).
    """

    delimiter: str
    decimal: str
    names: list[str]
    units: list[str]
    unit_row: bool
    preamble: int = 0
    encoding: str = "utf-8-sig"

    @property
    def data_start(self) -> int:
        """Lines before the first data row."""
        return self.preamble + (2 if self.unit_row else 1)


def base_and_unit(header: str) -> tuple[str, str]:
    """``"FL [g]"`` -> ``("FL", "g")``; ``"time (s)"`` -> ``("time", "s")``; a name
    without a decoration has the unit "".

    Parameters
    ----------
    header : str
        One header cell.
    """
    text = header.strip().strip('"').strip()
    match = _DECORATED.match(text)
    if match is None or not match.group("name"):
        return text, ""
    unit = match.group("br") if match.group("br") is not None else match.group("pa")
    return match.group("name").strip(), (unit or "").strip()


def named_delimiter(delimiter: str | None) -> str | None:
    """A delimiter as a user names it: ``tab`` (or ``\\t`` typed out) is a tab, any other
    text itself (checked when the file is read).

    Parameters
    ----------
    delimiter : str or None
        ``--delimiter``'s or a job file's ``delimiter``.
    """
    if delimiter is not None and delimiter.strip().lower() in ("tab", "\\t"):
        return "\t"
    return delimiter


def _split(line: str, delimiter: str) -> list[str]:
    """One line's cells, quotes (RFC 4180) respected."""
    import csv

    return next(csv.reader([line], delimiter=delimiter), [])


def _is_number(cell: str, decimal: str) -> bool:
    text = cell.strip().strip('"').strip()
    if decimal == ",":
        return bool(_NUMBER.match(text)) and "." not in text
    return bool(_NUMBER.match(text)) and "," not in text


def sniff(lines: list[str], source: str, delimiter: str | None = None,
          decimal: str | None = None) -> Dialect:  # fmt: skip
    """The dialect of a CSV file from its first lines.

    The delimiter is the one of :data:`DELIMITERS` that splits the header and the first
    data rows into one and the same number of cells (more than one); the decimal mark is
    a comma when the delimiter is not one and the numbers carry commas. A second row that
    is not numbers but short texts is a row of units.

    Parameters
    ----------
    lines : list of str
        The file's first lines (the header first).
    source : str
        The file, for errors.
    delimiter, decimal : str, optional
        Given instead of sniffed (``--delimiter``, ``--decimal``).

    Raises
    ------
    InputError
        When no delimiter gives a table, or the header is missing.
    """
    rows = [line.rstrip("\r\n") for line in lines if line.strip()]
    if not rows:
        raise InputError(f"{source}: empty file or missing header row")
    preamble = 0
    excel = re.fullmatch(r'"?sep=(.)"?', rows[0].strip(), flags=re.IGNORECASE)
    if excel:  # Excel's first line naming the delimiter (Xsens DOT exports, say)
        preamble = 1
        rows = rows[1:]
        delimiter = delimiter or excel.group(1)
        if not rows:
            raise InputError(f"{source}: a 'sep=' line and no header row")
    if delimiter is not None and delimiter not in DELIMITERS:
        shown = {"\t": "tab"}.get(delimiter, delimiter)
        raise InputError(f"must be one of , ; tab, got {shown!r}", "delimiter")
    if decimal is not None and decimal not in DECIMALS:
        raise InputError(f"must be . or ,, got {decimal!r}", "decimal")
    candidates = [delimiter] if delimiter else list(DELIMITERS)
    chosen = None
    for option in candidates:
        counts = {len(_split(row, option)) for row in rows[: min(len(rows), 6)]}
        if len(counts) == 1 and counts.pop() > 1:
            chosen = option
            break
    if chosen is None:
        if delimiter is not None or len(rows) < 2:
            chosen = delimiter or ","
        else:
            raise InputError(
                f"{source}: no delimiter (comma, semicolon or tab) splits the header and the "
                f"first rows into one number of columns; give --delimiter"
            )
    header = _split(rows[0], chosen)
    body = [_split(row, chosen) for row in rows[1:6]]
    if decimal is None:
        cells = [c for row in body for c in row]
        decimal = "," if chosen != "," and any("," in c and _is_number(c, ",")
                                               for c in cells) else "."  # fmt: skip
    unit_row = bool(body) and not all(_is_number(c, decimal) for c in body[0] if c.strip())
    unit_row = unit_row and all(len(c.strip()) <= 16 and not _is_number(c, decimal)
                                for c in body[0] if c.strip())  # fmt: skip
    unit_row = unit_row and len(body) > 1 and all(_is_number(c, decimal) for c in body[1])
    names, units = [], []
    for k, cell in enumerate(header):
        name, unit = base_and_unit(cell)
        if unit_row and k < len(body[0]) and not unit:
            unit = body[0][k].strip().strip("[]()").strip()
        names.append(name)
        units.append(unit)
    # one name with two units (speed (m/s) and speed (km/h)): each keeps its unit in its
    # name, rather than the two becoming one duplicate
    for name in list(names):
        twins = [j for j, other in enumerate(names) if other == name]
        if len(twins) > 1 and len({units[j] for j in twins}) == len(twins):
            for j in twins:
                names[j] = f"{name} ({units[j]})" if units[j] else name
    return Dialect(chosen, decimal, names, units, unit_row, preamble)
