"""Adams road data files (``.rdf``): a 2-D road of left and right tracks.

Written as the TeimOrbit text that Adams Tire reads (blocks ``[NAME]``, sub-blocks
``(NAME)``, tables ``{...}``, comments from ``$``): ``[MODEL] METHOD = '2D'``,
``ROAD_TYPE = 'poly_line'``, and in ``[PARAMETERS]`` the sub-block ``(XZ_DATA)``, a table
of three columns: x in ascending order and the left and right tracks' heights (MSC
Adams Tire documentation, "Road Data File"; Altair MotionView, "2D Roads"). A poly-line
road is linear between its points. Lengths are written in metres (``[UNITS] LENGTH =
'meter'``); the reader also takes millimetres.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from equiroad.errors import InputError
from equiroad.io.atomic import atomic_write, check_output_path

__all__ = ["read_rdf", "write_rdf"]

_LENGTH_UNITS = {"meter": 1.0, "metre": 1.0, "m": 1.0, "millimeter": 1e-3, "mm": 1e-3}


def write_rdf(
    path: str | Path,
    distance_m: np.ndarray,
    left_m: np.ndarray,
    right_m: np.ndarray | None = None,
    overwrite: bool = False,
    comment: str = "equivalent road from equiroad",
    mu: float = 1.0,
) -> Path:
    """Write a 2-D poly-line road file.

    Parameters
    ----------
    path : str or Path
        The ``.rdf`` file.
    distance_m : ndarray
        x (m), increasing.
    left_m, right_m : ndarray
        The left and right tracks' heights (m); one track is written as both.
    overwrite : bool
        Replace an existing file.
    comment : str
        A line for the file's comment sub-block.
    mu : float
        The road's friction coefficient (the format asks for one).
    """
    x = np.asarray(distance_m, dtype=float)
    left = np.asarray(left_m, dtype=float)
    right = left if right_m is None else np.asarray(right_m, dtype=float)
    if not (x.shape == left.shape == right.shape and x.ndim == 1 and x.size >= 2):
        raise InputError("distance and tracks must be 1-D and of one length (at least 2)")
    if np.any(np.diff(x) <= 0):
        raise InputError("distance must increase", "distance")
    out = check_output_path(path, overwrite=overwrite)
    header = [
        "$---------------------------------------------------------------------MDI_HEADER",
        "[MDI_HEADER]",
        " FILE_TYPE    = 'rdf'",
        " FILE_VERSION = 5.00",
        " FILE_FORMAT  = 'ASCII'",
        "(COMMENTS)",
        "{comment_string}",
        f"'{comment.replace(chr(39), ' ')}'",
        "$--------------------------------------------------------------------------UNITS",
        "[UNITS]",
        " LENGTH = 'meter'",
        " FORCE  = 'newton'",
        " ANGLE  = 'radians'",
        " MASS   = 'kg'",
        " TIME   = 'second'",
        "$--------------------------------------------------------------------------MODEL",
        "[MODEL]",
        " METHOD    = '2D'",
        " ROAD_TYPE = 'poly_line'",
        "$---------------------------------------------------------------------PARAMETERS",
        "[PARAMETERS]",
        " OFFSET                  = 0.0",
        " ROTATION_ANGLE_XY_PLANE = 0.0",
        f" MU                      = {float(mu):g}",
        "(XZ_DATA)",
        "{ x  z_left  z_right }",
    ]
    with atomic_write(out) as handle:
        handle.write("\n".join(header) + "\n")
        np.savetxt(handle, np.column_stack([x, left, right]), fmt="%.10g")
    return out


def read_rdf(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 2-D poly-line road file: ``(x, z_left, z_right)`` in metres.

    Parameters
    ----------
    path : str or Path
        The ``.rdf`` file.

    Raises
    ------
    InputError
        When it is not a 2-D poly-line road, or its table is not three numeric columns.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror})") from None
    road_type = re.search(r"ROAD_TYPE\s*=\s*'([^']*)'", text, re.IGNORECASE)
    if road_type is None or road_type.group(1).strip().lower() != "poly_line":
        found = road_type.group(1) if road_type else "none"
        raise InputError(f"{p}: not a 2-D poly_line road (ROAD_TYPE {found!r})")
    unit = re.search(r"^\s*LENGTH\s*=\s*'([^']*)'", text, re.IGNORECASE | re.MULTILINE)
    name = unit.group(1).strip().lower() if unit else "meter"
    if name not in _LENGTH_UNITS:
        raise InputError(f"{p}: [UNITS] LENGTH {name!r} is not meter or millimeter")
    block = re.split(r"\(XZ_DATA\)", text, flags=re.IGNORECASE)
    if len(block) < 2:
        raise InputError(f"{p}: no (XZ_DATA) table")
    rows = []
    for line in block[1].splitlines():
        line = line.split("$")[0].strip()
        if not line or line.startswith("{"):
            continue
        if line.startswith(("[", "(")):
            break
        values = line.replace(",", " ").split()
        try:
            rows.append([float(v) for v in values])
        except ValueError:
            raise InputError(f"{p}: (XZ_DATA) row {line!r} is not numeric") from None
    if len(rows) < 2 or any(len(r) != 3 for r in rows):
        raise InputError(f"{p}: (XZ_DATA) must be rows of x, z_left, z_right")
    data = np.asarray(rows) * _LENGTH_UNITS[name]
    return data[:, 0], data[:, 1], data[:, 2]
