"""Vehicle model files (TOML) with a ``[quarter_car]`` table."""

from __future__ import annotations

import tomllib
from pathlib import Path

from equiroad.errors import ConfigError
from equiroad.models.nonlinear import NonlinearQuarterCar
from equiroad.models.quarter_car import QuarterCar


def load_model(path: str | Path) -> QuarterCar | NonlinearQuarterCar:
    """Load a vehicle model from a TOML file.

    The file holds one ``[quarter_car]`` table with exactly the keys ``unsprung_mass``,
    ``sprung_mass`` (kg), ``tyre_stiffness``, ``suspension_stiffness`` (N/m),
    ``tyre_damping``, ``suspension_damping`` (N s/m), and optionally a ``[nonlinear]``
    table (keys in :data:`equiroad.models.nonlinear.NONLINEAR_KEYS`) that makes it a
    :class:`~equiroad.models.nonlinear.NonlinearQuarterCar`.

    Raises
    ------
    ConfigError
        Naming the file and key for a missing file, a TOML syntax error, a missing
        table, or any bad key (see :meth:`QuarterCar.from_mapping`).
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: no such model file")
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p}: cannot read ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: invalid TOML ({exc})") from None
    table = doc.get("quarter_car")
    if not isinstance(table, dict):
        raise ConfigError(f"{p}: missing [quarter_car] table")
    others = [k for k in doc if k not in ("quarter_car", "nonlinear")]
    if others:
        raise ConfigError(
            f"{p}: unknown table or key {others[0]!r} (expected [quarter_car], [nonlinear])"
        )
    base = QuarterCar.from_mapping(table, source=f"{p}: [quarter_car]")
    if "nonlinear" not in doc:
        return base
    if not isinstance(doc["nonlinear"], dict):
        raise ConfigError(f"{p}: 'nonlinear' must be a table")
    return NonlinearQuarterCar.from_mapping(base, doc["nonlinear"], source=f"{p}: [nonlinear]")
