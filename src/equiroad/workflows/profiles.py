"""Speed channels of a recording and the profiles written over distance.

A speed channel's unit comes from the file (``m/s``, ``km/h``, ``mph``); a CSV column
without one is in m/s unless its name ends in ``_kmh`` or ``_mph`` (the stable surface).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from equiroad.errors import InputError
from equiroad.io.csv import read_csv, write_csv
from equiroad.io.formats import read_recording
from equiroad.io.recording import Channel
from equiroad.io.units import SPEED, to_si
from equiroad.road.speed import RoadProfile

__all__ = ["read_speed_file", "speed_of_channel", "write_profiles"]

#: Name endings that give a unitless CSV column its speed unit.
_NAME_UNITS = {"_kmh": "km/h", "_kph": "km/h", "_mph": "mph", "_ms": "m/s"}


def speed_of_channel(channel: Channel, source: str) -> tuple[np.ndarray, np.ndarray]:
    """``(time_s, speed_m_s)`` of a speed channel, its times as in the file.

    Parameters
    ----------
    channel : Channel
        The channel read.
    source : str
        File and channel, for errors.

    Raises
    ------
    InputError
        When its unit is not a speed (naming the file, the channel and the unit).
    """
    unit = channel.unit.strip()
    if not unit:
        unit = next((u for end, u in _NAME_UNITS.items() if channel.name.lower().endswith(end)),
                    "m/s")  # fmt: skip
    values = to_si(channel.values, unit, SPEED, "a vehicle speed", source, "m/s, km/h or mph")
    return channel.time, values


def read_speed_file(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """``(time_s, speed_m_s)`` from a file of time and speed (``--speed-file``).

    The channel named ``speed`` (or ``speed_kmh``, ``speed_mph``), else the file's only
    channel.

    Parameters
    ----------
    path : str or Path
        Any registered format; a CSV with ``time`` and ``speed`` columns.
    """
    if Path(path).suffix.lower() == ".csv":
        # a GPS log: any rate, its time stamps as logged (checked by the speed's checks)
        table = read_csv(path)
        time = table.column("time")
        names = [n for n in table.columns if n != "time"]
        chosen = _speed_name(path, names)
        channel = Channel(chosen, table.column(chosen), 1.0, "", 0.0)
        return time, speed_of_channel(channel, f"{path}: column {chosen!r}")[1]
    recording = read_recording(path)
    chosen = _speed_name(path, recording.names())
    return speed_of_channel(recording.channel(chosen), f"{path}: channel {chosen!r}")


def _speed_name(path, names: list[str]) -> str:
    """The channel named speed (speed_kmh, ...), else the only one."""
    chosen = next((n for n in names if n.lower().split("_")[0] == "speed"), None)
    if chosen is None:
        if len(names) != 1:
            raise InputError(
                f"{path}: no channel named speed among {', '.join(names)}", "speed-file"
            )
        chosen = names[0]
    return chosen


def write_profiles(
    path: str | Path, profiles: dict[str, RoadProfile], overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (),
) -> Path:  # fmt: skip
    """Write profiles on one distance grid: ``distance``, ``elevation`` (one channel) or
    ``elevation_<channel>`` (several), in m.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    profiles : dict
        Channel name -> its profile (all from one speed, so on one grid).
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Files the output must not replace.
    """
    first = next(iter(profiles.values()))
    if len(profiles) == 1:
        return write_csv(path, first.columns(), overwrite=overwrite, inputs=inputs)
    n = min(p.distance.size for p in profiles.values())
    columns = {"distance": first.distance[:n]}
    columns |= {f"elevation_{name}": p.elevation[:n] for name, p in profiles.items()}
    return write_csv(path, columns, overwrite=overwrite, inputs=inputs)
