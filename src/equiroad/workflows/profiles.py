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

__all__ = [
    "DEFAULT_TRACK_WIDTH_M",
    "LEFT_NAMES",
    "PROFILE_SUFFIXES",
    "RIGHT_NAMES",
    "left_and_right",
    "read_speed_file",
    "speed_of_channel",
    "speed_times",
    "speed_values",
    "write_profiles",
]

#: Name endings that give a unitless CSV column its speed unit.
_NAME_UNITS = {"_kmh": "km/h", "_kph": "km/h", "_mph": "mph", "_ms": "m/s"}


def speed_times(channel: Channel, origin_s: float = 0.0) -> np.ndarray:
    """A channel's sample times (s) less ``origin_s`` (``channel.time - origin_s``, the
    same numbers), a block at a time into a working array: an hours-long speed channel's
    times are not held in memory.

    Parameters
    ----------
    channel : Channel
        The channel.
    origin_s : float
        Subtracted from each time (the record's first time, say).
    """
    from equiroad import working_arrays

    n = int(channel.values.size)
    out = working_arrays.table_for(n, 1)[:, 0]
    for a, b in working_arrays.spans(n, working_arrays.BLOCK_ROWS):
        out[a:b] = (channel.start_s + np.arange(a, b) / channel.fs) - origin_s
        working_arrays.release(out)
    return out


def speed_of_channel(channel: Channel, source: str) -> tuple[np.ndarray, np.ndarray]:
    """``(time_s, speed_m_s)`` of a speed channel, its times as in the file
    (:func:`speed_times` and :func:`speed_values`).

    Parameters
    ----------
    channel, source
        As :func:`speed_values` takes them.
    """
    return speed_times(channel), speed_values(channel, source)


def speed_values(channel: Channel, source: str) -> np.ndarray:
    """A speed channel's values in m/s (by its unit, or its name's ``_kmh``/``_mph``), a
    block at a time into a working array.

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
    from equiroad import working_arrays

    unit = channel.unit.strip()
    if not unit:
        unit = next((u for end, u in _NAME_UNITS.items() if channel.name.lower().endswith(end)),
                    "m/s")  # fmt: skip
    n = int(channel.values.size)
    values = working_arrays.table_for(n, 1)[:, 0]
    for a, b in working_arrays.spans(n, working_arrays.BLOCK_ROWS):
        values[a:b] = to_si(channel.values[a:b], unit, SPEED, "a vehicle speed", source,
                            "m/s, km/h or mph")  # fmt: skip
        working_arrays.release(values, channel.values)
    return values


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
        return time, speed_values(channel, f"{path}: column {chosen!r}")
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


#: Channel names read as a left and a right track (front first).
LEFT_NAMES = ("FL", "RL", "L", "LEFT")
RIGHT_NAMES = ("FR", "RR", "R", "RIGHT")
#: The default track width (m) between a left and a right track in a road file.
DEFAULT_TRACK_WIDTH_M = 1.5
#: The profile files by suffix.
PROFILE_SUFFIXES = (".csv", ".crg", ".rdf")


def left_and_right(names: list[str]) -> tuple[str, str] | None:
    """The left and right tracks among channel names (front first), or None.

    Parameters
    ----------
    names : list of str
        Channel names (``FL``, ``FR``, ``RL``, ``RR``, ``L``, ``R``, ``left``, ``right``
        in any case).
    """
    upper = {n.upper(): n for n in names}
    left = next((upper[n] for n in LEFT_NAMES if n in upper), None)
    right = next((upper[n] for n in RIGHT_NAMES if n in upper), None)
    return (left, right) if left and right else None


def write_profiles(
    path: str | Path, profiles: dict[str, RoadProfile], overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (), track_width_m: float = DEFAULT_TRACK_WIDTH_M,
    comment: str = "the enveloped profile (what the tyre felt), from equiroad",
) -> Path:  # fmt: skip
    """Write profiles on one distance grid, by the file's suffix.

    - ``.csv``: ``distance``, ``elevation`` (one channel) or ``elevation_<channel>``.
    - ``.crg`` (ASAM OpenCRG, :func:`~equiroad.io.opencrg.write_crg`) and ``.rdf``
      (Adams 2-D road, :func:`~equiroad.io.rdf.write_rdf`): one track, or a left and a
      right one (channels ``FL`` and ``FR``, else ``RL`` and ``RR``), ``track_width_m``
      apart in the OpenCRG file.

    Parameters
    ----------
    path : str or Path
        The file.
    profiles : dict
        Channel name -> its profile (all from one speed, so on one grid).
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Files the output must not replace.
    track_width_m : float
        Distance (m) between a left and a right track (OpenCRG).
    comment : str
        What the profile is, for the road files' comment.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in PROFILE_SUFFIXES:
        raise InputError(f"{path}: a profile is written as {', '.join(PROFILE_SUFFIXES)}",
                         "profile-out")  # fmt: skip
    first = next(iter(profiles.values()))
    n = min(p.distance.size for p in profiles.values())
    if suffix == ".csv":
        if len(profiles) == 1:
            return write_csv(path, first.columns(), overwrite=overwrite, inputs=inputs)
        columns = {"distance": first.distance[:n]}
        columns |= {f"elevation_{name}": p.elevation[:n] for name, p in profiles.items()}
        return write_csv(path, columns, overwrite=overwrite, inputs=inputs)
    from equiroad.io.atomic import check_output_path

    check_output_path(path, overwrite=overwrite, inputs=inputs)
    if len(profiles) == 1:
        tracks = {"centre": first.elevation}
    else:
        pair = left_and_right(list(profiles))
        if pair is None:
            raise InputError(
                f"{path}: a road file takes one track or a left and a right one (FL and FR, "
                f"or RL and RR); the channels are {', '.join(profiles)}", "profile-out",
            )  # fmt: skip
        tracks = {"left": profiles[pair[0]].elevation[:n],
                  "right": profiles[pair[1]].elevation[:n]}  # fmt: skip
    if suffix == ".rdf":
        from equiroad.io.rdf import write_rdf

        left = tracks.get("left", tracks.get("centre"))
        assert left is not None
        return write_rdf(path, first.distance[: left.size], left, tracks.get("right"),
                         overwrite=overwrite, comment=comment)  # fmt: skip
    from equiroad.io.opencrg import write_crg

    if not (np.isfinite(track_width_m) and track_width_m > 0):
        raise InputError(f"must be a positive length in m, got {track_width_m!r}", "track-width")
    half = 0.5 * track_width_m
    lateral = ({0.0: tracks["centre"]} if "centre" in tracks
               else {half: tracks["left"], -half: tracks["right"]})  # fmt: skip
    return write_crg(path, first.spacing_m, lateral, overwrite=overwrite, comments=(comment,))
