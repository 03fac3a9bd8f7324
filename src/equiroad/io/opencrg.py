"""ASAM OpenCRG road surfaces (``.crg``): a longitudinal section as an elevation profile.

Read with the maintained ``pyopencrg`` package (the ``equiroad[opencrg]`` extra), which
reads every OpenCRG body (binary KRBI / KDBI, text LRFI / LDFI) and applies the file's
modifiers. OpenCRG gives heights z over the reference line's length u and the lateral
position v; a wheel track is the section at one v.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError

__all__ = ["BELGIAN_BLOCK", "belgian_block_path", "read_crg_profile"]

#: The Belgian-block surface shipped with equiroad (Apache-2.0, ASAM OpenCRG; see
#: ``equiroad/data/README.md``).
BELGIAN_BLOCK = "belgian_block.crg"


def belgian_block_path() -> Path:
    """The shipped Belgian-block OpenCRG file (10 m of a measured pavé track)."""
    return Path(str(resources.files("equiroad") / "data" / BELGIAN_BLOCK))


def read_crg_profile(path: str | Path, lateral_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The elevation along an OpenCRG surface at one lateral position.

    Parameters
    ----------
    path : str or Path
        The ``.crg`` file.
    lateral_m : float
        Lateral position v (m) of the wheel track on the reference line (0: its centre).

    Returns
    -------
    distance_m, elevation_m : ndarray
        Distance from the section's start (m) and the absolute elevation there (m).

    Raises
    ------
    InputError
        For a missing or unreadable file, a lateral position outside the surface, or a
        section with no valid heights; the message names the file.
    MissingDependency
        Without ``pyopencrg`` (``pip install "equiroad[opencrg]"``).
    """
    crg = optional_import("pyopencrg", "opencrg", "OpenCRG road surfaces")
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such OpenCRG file")
    try:
        road = crg.read(str(p))
    except Exception as exc:  # the reader's own errors differ by body type
        raise InputError(f"{p}: not a readable OpenCRG file ({exc})") from None
    if getattr(road, "read_errors", None):
        raise InputError(f"{p}: not a readable OpenCRG file ({road.read_errors[0]})")
    try:
        u, z = road.long_section(float(lateral_m))
    except Exception as exc:
        raise InputError(f"{p}: no section at v = {lateral_m!r} m ({exc})", "lateral_m") from None
    u, z = np.asarray(u, dtype=float), np.asarray(z, dtype=float)
    valid = np.isfinite(z)
    if valid.sum() < 2:
        raise InputError(f"{p}: the section at v = {lateral_m:g} m has no valid heights")
    if not valid.all():  # OpenCRG allows NaN at a surface's edges: bridge them linearly
        z = np.interp(u, u[valid], z[valid])
    return u - u[0], z
