"""Which channels a command takes, and which model each one gets.

- ``--column NAME`` a channel by name; ``--column ALIAS=NAME`` a channel under another
  name (its output columns and its model table are the alias's); ``--column 'Wheel*'``
  every channel whose name matches the pattern (shell-style, in file order).
- ``--all`` every acceleration channel: one whose unit is not an acceleration (m, mm,
  N, km/h ...) or whose name is another response's (``accel_sprung``,
  ``suspension_deflection``, ``tyre_force``) is skipped, and the skipped ones are said.
- A recording's only channel is taken whatever its name.
- A model file's ``[quarter_car.NAME]`` table is the channel's whose name it is, in any
  case; a table that matches no channel taken is said (a typo would otherwise leave a
  wheel on the shared model without a word).
"""

from __future__ import annotations

import dataclasses
import fnmatch
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from equiroad.errors import InputError, InputWarning
from equiroad.io.recording import Channel, Recording
from equiroad.io.units import ACCELERATION

__all__ = [
    "DEFAULT_CHANNEL",
    "NOT_WHEEL_NAMES",
    "check_model_tables",
    "model_for",
    "model_summary",
    "select_channels",
]

#: The channel reconstructed when none is named.
DEFAULT_CHANNEL = "accel_unsprung"
#: Channel names that are another response than a wheel's acceleration.
NOT_WHEEL_NAMES = ("accel_sprung", "suspension_deflection", "tyre_force")


def _acceleration_channels(recording: Recording) -> list[Channel]:
    """``--all``: the acceleration channels; the others said in one warning."""
    taken, skipped = [], []
    for ch in recording.channels:
        unit = ch.unit.strip()
        if unit and unit not in ACCELERATION:
            skipped.append(f"{ch.name} ({unit})")
        elif ch.name.lower() in NOT_WHEEL_NAMES:
            skipped.append(f"{ch.name} (another response than a wheel's acceleration)")
        else:
            taken.append(ch)
    if skipped:
        where = f"{recording.source}: " if recording.source else ""
        warnings.warn(InputWarning(f"{where}--all takes the wheel accelerations only; skipped "
                                   f"{', '.join(skipped)}"), stacklevel=3)  # fmt: skip
    if not taken:
        raise InputError(f"{recording.source}: --all found no acceleration channel "
                         f"(channels: {', '.join(recording.names())})")  # fmt: skip
    return taken


def select_channels(
    recording: Recording,
    columns: Sequence[str] | None,
    all_channels: bool,
    default: str = DEFAULT_CHANNEL,
) -> list[Channel]:
    """The channels to reconstruct (module notes).

    Parameters
    ----------
    recording : Recording
        The recording read.
    columns : Sequence[str] or None
        Names, ``ALIAS=NAME`` mappings or patterns; None for ``default``.
    all_channels : bool
        Take every acceleration channel.
    default : str
        The channel taken when none is named.

    Raises
    ------
    InputError
        For a name the recording does not have or a pattern that matches none (listing
        the channels it has), or one channel taken twice.
    """
    if all_channels:
        return _acceleration_channels(recording)
    names = recording.names()
    if not columns and default not in names and len(recording.channels) == 1:
        return list(recording.channels)  # the only channel: no --column needed
    chosen: list[Channel] = []
    for spec in columns or [default]:
        alias, sep, name = spec.partition("=")
        if sep:
            alias, name = alias.strip(), name.strip()
            if not alias or not name:
                raise InputError(f"--column {spec}: give ALIAS=CHANNEL")
            chosen.append(dataclasses.replace(recording.channel(name), name=alias))
        elif any(c in spec for c in "*?["):
            matched = [ch for ch in recording.channels if fnmatch.fnmatchcase(ch.name, spec)]
            if not matched:
                raise InputError(f"{recording.source}: no channel matches {spec!r} "
                                 f"(channels: {', '.join(names)})")  # fmt: skip
            chosen.extend(matched)
        else:
            chosen.append(recording.channel(spec))
    taken = [ch.name for ch in chosen]
    twice = next((n for n in taken if taken.count(n) > 1), None)
    if twice is not None:
        raise InputError(f"--column: channel {twice!r} is taken twice")
    return chosen


def model_for(models: Mapping[str, Any], name: str) -> tuple[Any, str]:
    """The model of channel ``name`` and the table it came from (``"default"`` for the
    shared one): its own table in any case, else the shared one.

    Parameters
    ----------
    models : mapping
        Table name -> model (``"default"`` the shared one).
    name : str
        The channel.
    """
    if name in models:
        return models[name], name
    lower = {k.lower(): k for k in models if k != "default"}
    if name.lower() in lower:
        key = lower[name.lower()]
        return models[key], key
    return models.get("default"), "default"


def check_model_tables(models: Mapping[str, Any], channels: Sequence[str], source: str) -> None:
    """Warn about a model table that matches none of ``channels`` (in any case).

    Parameters
    ----------
    models : mapping
        Table name -> model (``"default"`` the shared one).
    channels : sequence of str
        The channels taken.
    source : str
        The recording, for the message.
    """
    wanted = {c.lower() for c in channels}
    unmatched = [k for k in models if k != "default" and k.lower() not in wanted]
    if unmatched:
        tables = ", ".join(f"[quarter_car.{k}]" for k in unmatched)
        warnings.warn(InputWarning(f"{source}: model table {tables} matches no channel taken "
                                   f"({', '.join(channels)}); those use the shared model"),
                      stacklevel=3)  # fmt: skip


def model_summary(model: Any, table: str) -> dict[str, Any]:
    """The model a channel used, as plain data for ``--json``: its type, the table it
    came from and its parameters (SI).

    Parameters
    ----------
    model : object or None
        The model (None: Table 1, the default).
    table : str
        The model file's table (``"default"`` for the shared one).
    """
    from equiroad.models.quarter_car import QuarterCar

    if model is None:
        return {"type": "QuarterCar", "table": "Table 1 (the paper's, no model file)",
                **dataclasses.asdict(QuarterCar.paper())}  # fmt: skip
    out: dict[str, Any] = {"type": type(model).__name__, "table": table}
    if dataclasses.is_dataclass(model) and not isinstance(model, type):
        for f in dataclasses.fields(model):
            value = getattr(model, f.name)
            if isinstance(value, (int, float, str, bool)):
                out[f.name] = value
    base = getattr(model, "base", None)
    if base is not None and dataclasses.is_dataclass(base) and not isinstance(base, type):
        out["base"] = dataclasses.asdict(base)
    return out
