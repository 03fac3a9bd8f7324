"""Gains files (JSON) as written by ``equiroad tune -o``: kp, ki, kd and the loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

from equiroad.constants import LOOPS, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import ConfigError
from equiroad.io.atomic import atomic_write, check_output_path

__all__ = [
    "load_corner_gains",
    "load_gains",
    "resolve_gains",
    "write_gains",
]


def write_gains(path: str | Path, gains: dict, overwrite: bool = False) -> Path:
    """Write a gains file atomically: ``{"kp", "ki", "kd", "loop", ...}``.

    Parameters
    ----------
    path : str or Path
        Output file.
    gains : dict
        ``kp``, ``ki``, ``kd``, ``loop`` and anything else to record.
    overwrite : bool
        Replace an existing file.
    """
    out = check_output_path(path, overwrite=overwrite)
    with atomic_write(out) as handle:
        json.dump(gains, handle, indent=2)
        handle.write("\n")
    return out


def load_gains(path: str | Path) -> dict:
    """Read a gains file; return ``{"kp", "ki", "kd"}``, and ``"loop"`` and ``"dt"`` (the
    step the gains were tuned at, s) when present.

    Parameters
    ----------
    path : str or Path
        The gains file (JSON).

    Raises
    ------
    ConfigError
        For a missing file, invalid JSON, a missing or non-numeric gain, or an unknown
        loop, naming the file and key.
    """
    p = Path(path)
    return _gains_of(_read(p), p)


def _read(p: Path) -> dict:
    """A gains file's JSON object."""
    from equiroad.io.documents import read_json

    doc = read_json(p, "gains file")
    if not isinstance(doc, dict):
        raise ConfigError(f"{p}: expected a JSON object with kp, ki, kd")
    return doc


def _number(p: Path, where: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{p}: {where}key {key!r} must be a number, got {str(value)[:40]!r}")
    if isinstance(value, int) and abs(value) > 1e300:
        raise ConfigError(f"{p}: {where}key {key!r}: {str(value)[:12]}... is too large a number")
    if not math.isfinite(value):
        raise ConfigError(f"{p}: {where}key {key!r} must be finite, got {value!r}")
    return float(value)


def _loop_and_step(doc: dict, p: Path) -> dict:
    """The document's ``dt`` and ``loop``, checked."""
    out: dict = {}
    dt = doc.get("dt")
    if dt is not None:  # the step the gains were tuned at: an explicit loop's depend on it
        if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not math.isfinite(dt):
            raise ConfigError(f"{p}: key 'dt' must be a step in s, got {str(dt)[:40]!r}")
        if not 0 < dt <= 1.0:
            raise ConfigError(f"{p}: key 'dt' must be a step in s above 0 and at most 1, "
                              f"got {dt!r}")  # fmt: skip
        out["dt"] = float(dt)
    loop = doc.get("loop")
    if loop is not None:
        if loop not in LOOPS:
            raise ConfigError(f"{p}: key 'loop' must be one of {', '.join(LOOPS)}, got {loop!r}")
        out["loop"] = loop
    return out


def _gains_of(doc: dict, p: Path) -> dict:
    """One gain set of a parsed gains file, checked."""
    gains = doc.get("best", doc) if isinstance(doc.get("best"), dict) else doc
    out = {key: _number(p, "", key, gains.get(key)) for key in ("kp", "ki", "kd")}
    return out | _loop_and_step(doc, p)


def resolve_gains(
    path: str | Path | None = None,
    kp: float | None = None,
    ki: float | None = None,
    kd: float | None = None,
    loop: str | None = None,
    dt: float | None = None,
) -> dict:
    """Virtual RPC gains, loop and step: each value given, else the gains file's, else the
    paper's (the step only when given or in the file).

    Parameters
    ----------
    path : str or Path, optional
        A gains file (:func:`load_gains`).
    kp, ki, kd : float, optional
        Gains that win over the file's.
    loop : str, optional
        ``"explicit"`` or ``"implicit"`` (case-insensitive), winning over the file's.
    dt : float, optional
        The loop's step (s), winning over the file's.

    Returns
    -------
    dict
        ``{"kp", "ki", "kd", "loop"}`` and ``"dt"`` when given or in the file; the loop
        and step are not validated here (the estimator does it).
    """
    base = {"kp": PAPER_KP, "ki": PAPER_KI, "kd": PAPER_KD, "loop": "explicit"}
    if path is not None:
        base |= load_gains(path)
    given = {"kp": kp, "ki": ki, "kd": kd, "loop": loop, "dt": dt}
    return base | {k: v for k, v in given.items() if v is not None}


def load_corner_gains(path: str | Path, corners: tuple[str, ...]) -> dict:
    """A whole car's gains file: ``per_wheel`` (corner -> its kp, ki, kd), as ``equiroad
    tune --model car.toml --analytic -o`` writes it, or one set for every wheel (a
    quarter car's file, :func:`load_gains`).

    Parameters
    ----------
    path : str or Path
        The gains file (JSON).
    corners : tuple of str
        The car's corners, in its order.

    Returns
    -------
    dict
        ``kp``, ``ki``, ``kd``: one number each, or a list in corner order; ``loop`` and
        ``dt`` when present.

    Raises
    ------
    ConfigError
        As :func:`load_gains`, and for a corner missing or unknown in ``per_wheel``.
    """
    p = Path(path)
    doc = _read(p)
    if "per_wheel" not in doc:
        return _gains_of(doc, p)
    wheels = doc["per_wheel"]
    if not isinstance(wheels, dict) or set(wheels) != set(corners):
        got = ", ".join(map(str, wheels)) if isinstance(wheels, dict) else repr(wheels)[:40]
        raise ConfigError(f"{p}: key 'per_wheel' must give every corner ({', '.join(corners)}), "
                          f"got {got}")  # fmt: skip
    out: dict = {key: [] for key in ("kp", "ki", "kd")}
    for corner in corners:
        row = wheels[corner] if isinstance(wheels[corner], dict) else {}
        for key in out:
            out[key].append(_number(p, f"per_wheel {corner}: ", key, row.get(key)))
    return out | _loop_and_step(doc, p)
