"""Gains files (JSON) as written by ``equiroad tune -o``: kp, ki, kd and the loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

from equiroad.constants import LOOPS, PAPER_KD, PAPER_KI, PAPER_KP
from equiroad.errors import ConfigError
from equiroad.io.atomic import atomic_write, check_output_path

__all__ = [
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
    if not p.is_file():
        raise ConfigError(f"{p}: no such gains file")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{p}: not a JSON gains file ({exc})") from None
    except RecursionError:
        raise ConfigError(f"{p}: not a JSON gains file (nested too deep)") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"{p}: expected a JSON object with kp, ki, kd")
    gains = doc.get("best", doc) if isinstance(doc.get("best"), dict) else doc
    out: dict = {}
    for key in ("kp", "ki", "kd"):
        value = gains.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{p}: key {key!r} must be a number, got {str(value)[:40]!r}")
        if isinstance(value, int) and abs(value) > 1e300:
            raise ConfigError(f"{p}: key {key!r}: {str(value)[:12]}... is too large a number")
        if not math.isfinite(value):
            raise ConfigError(f"{p}: key {key!r} must be finite, got {value!r}")
        out[key] = float(value)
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
