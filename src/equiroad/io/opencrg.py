"""ASAM OpenCRG road surfaces (``.crg``): a longitudinal section as an elevation profile,
and profiles written as a surface for simulation tools.

Read and written with the maintained ``pyopencrg`` package (the ``equiroad[opencrg]``
extra), pure Python, which reads every OpenCRG body (binary KRBI / KDBI, text LRFI /
LDFI) and applies the file's modifiers; chosen over the C API's bindings (``pycrg``)
because it writes as well as reads, needs no compiled library and is tested against the
C API by its authors. The tests compare our reading with ``pycrg`` where it is installed.
OpenCRG gives heights z over the reference line's length u and the lateral position v; a
wheel track is the section at one v, and between two long sections the format
interpolates linearly in v.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from equiroad.dependencies import optional_import
from equiroad.errors import InputError, MissingDependency

__all__ = [
    "BELGIAN_BLOCK",
    "EDGE_MARGIN_M",
    "belgian_block_path",
    "describe_crg",
    "read_crg_profile",
    "write_crg",
]

#: How far (m) the surface written runs on flat beyond its outermost tracks, so a wheel
#: a little off its track still finds road.
EDGE_MARGIN_M = 0.5

#: The Belgian-block surface shipped with equiroad (Apache-2.0, ASAM OpenCRG; see
#: ``equiroad/data/README.md``).
BELGIAN_BLOCK = "belgian_block.crg"


def belgian_block_path() -> Path:
    """The shipped Belgian-block OpenCRG file (10 m of a measured pavé track)."""
    return Path(str(resources.files("equiroad") / "data" / BELGIAN_BLOCK))


def _pyopencrg(path: str | Path):
    """The pyopencrg module; its absence named with the file that needs it."""
    try:
        return optional_import("pyopencrg", "opencrg", "OpenCRG road surfaces")
    except MissingDependency as exc:
        raise exc.about(path) from None


def _read_road(path: str | Path):
    """The file's path and pyopencrg's road of it; each fault one line naming the file."""
    crg = _pyopencrg(path)
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{p}: no such OpenCRG file")
    try:
        road = crg.read(str(p))
    except Exception as exc:  # the reader's own errors differ by body type
        raise InputError(f"{p}: not a readable OpenCRG file ({exc})") from None
    if getattr(road, "read_errors", None):
        raise InputError(f"{p}: not a readable OpenCRG file ({road.read_errors[0]})")
    return p, road


def describe_crg(path: str | Path) -> dict:
    """An OpenCRG surface's extent and heights, for ``equiroad info``.

    Parameters
    ----------
    path : str or Path
        The ``.crg`` file.

    Returns
    -------
    dict
        ``file``, ``length_m``, ``width_m`` (``v_min_m``, ``v_max_m``), ``points`` (along,
        across), ``spacing_m`` (along, across), and the heights' ``min_m``, ``max_m``,
        ``mean_m``, ``std_m`` and ``nan_share`` (OpenCRG allows NaN at a surface's edges).
    """
    p, road = _read_road(path)
    try:
        stats = road.stats()
    except Exception as exc:  # the reader's own errors differ by body type
        raise InputError(f"{p}: not a readable OpenCRG file ({exc})") from None
    nu, nv = int(road.nu), int(road.nv)
    length, v_min, v_max = float(road.length), float(road.v_min), float(road.v_max)
    return {"file": str(p), "length_m": length, "v_min_m": v_min, "v_max_m": v_max,
            "width_m": v_max - v_min, "points": [nu, nv],
            "spacing_m": [length / max(nu - 1, 1), (v_max - v_min) / max(nv - 1, 1)],
            "min_m": float(stats["min"]), "max_m": float(stats["max"]),
            "mean_m": float(stats["mean"]), "std_m": float(stats["std"]),
            "nan_share": float(stats["nan_ratio"])}  # fmt: skip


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
    p, road = _read_road(path)
    v_min, v_max = float(road.v_min), float(road.v_max)
    if not (v_min - 1e-9 <= float(lateral_m) <= v_max + 1e-9):
        # the reader would hold the edge's section: a track off the surface is an error
        raise InputError(f"{p}: no section at v = {lateral_m!r} m (the surface spans "
                         f"{v_min:g} to {v_max:g} m)", "lateral_m")  # fmt: skip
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


def write_crg(
    path: str | Path,
    spacing_m: float,
    tracks: dict[float, np.ndarray],
    overwrite: bool = False,
    comments: tuple[str, ...] = (),
) -> Path:
    """Write profiles as an OpenCRG surface: one long section per track.

    The surface is the tracks at their lateral positions v (m, positive to the left),
    linear between them (the format's lateral interpolation) and flat for
    :data:`EDGE_MARGIN_M` beyond the outermost ones. One track gives a surface that is
    the same profile across its width. Written in full precision (``KDBI``), atomically.

    Parameters
    ----------
    path : str or Path
        The ``.crg`` file.
    spacing_m : float
        The profiles' spacing (m), their first point at u = 0.
    tracks : dict
        Lateral position v (m) -> elevation (m), all of one length.
    overwrite : bool
        Replace an existing file.
    comments : tuple of str
        Lines for the file's comment block.
    """
    from equiroad.io.atomic import atomic_path, check_output_path

    crg = _pyopencrg(path)
    out = check_output_path(path, overwrite=overwrite)
    if not tracks:
        raise InputError("no track to write", "tracks")
    lateral = sorted(float(v) for v in tracks)
    lengths = {np.asarray(tracks[v]).size for v in tracks}
    if len(lengths) != 1 or min(lengths) < 2:
        raise InputError(f"the tracks must have one length of at least 2, got {sorted(lengths)}")
    columns = [np.asarray(tracks[v], dtype=float) for v in sorted(tracks)]
    v = [lateral[0] - EDGE_MARGIN_M, *lateral, lateral[-1] + EDGE_MARGIN_M]
    z = np.column_stack([columns[0], *columns, columns[-1]])
    road = crg.CrgRoad(z, u_inc=float(spacing_m), v=np.array(v), comments=list(comments))
    with atomic_path(out, suffix=".crg") as tmp:
        road.save(str(tmp), fmt="KDBI")
    return out
