"""Vehicle model files (TOML) with a ``[quarter_car]`` table."""

from __future__ import annotations

import tomllib
from pathlib import Path

from equiroad.errors import ConfigError
from equiroad.models.quarter_car import QuarterCar


def load_model(path: str | Path) -> QuarterCar:
    """Load a :class:`QuarterCar` from a TOML file.

    The file holds one ``[quarter_car]`` table with exactly the keys ``unsprung_mass``,
    ``sprung_mass`` (kg), ``tyre_stiffness``, ``suspension_stiffness`` (N/m),
    ``tyre_damping``, ``suspension_damping`` (N s/m).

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
    others = [k for k in doc if k != "quarter_car"]
    if others:
        raise ConfigError(f"{p}: unknown table or key {others[0]!r} (expected [quarter_car])")
    return QuarterCar.from_mapping(table, source=f"{p}: [quarter_car]")
