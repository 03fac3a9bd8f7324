"""Simulate a vehicle from an excitation file into a responses file (``equiroad simulate``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.atomic import check_output_path
from equiroad.io.csv import write_csv
from equiroad.io.formats import format_of, read_recording, write_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.units import LENGTH, VELOCITY, to_si
from equiroad.models.quarter_car import RESPONSE_UNITS, QuarterCar
from equiroad.models.simulate import simulate

__all__ = ["read_excitation", "simulate_file", "write_responses"]


def read_excitation(
    path: str | Path, format: str | None = None, read_options: dict | None = None,
    column: str | None = None, units: str | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, float]:  # fmt: skip
    """An excitation from any recording: ``(time_s, excitation_m, rate_m_s or None, fs_hz)``.

    The channel (CSV column) ``excitation`` in m or mm, and optionally
    ``excitation_rate`` in m/s or mm/s on the same samples; no unit is taken as SI.

    Parameters
    ----------
    path : str or Path
        Excitation file.
    format : str, optional
        Its format when the extension does not tell it.
    read_options : dict, optional
        The reader's options (CSV: ``delimiter``, ``decimal``, ``time_column``;
        ``resample_hz``), as every command takes them.
    column : str, optional
        The excitation's channel when it is not named ``excitation`` (a name or a
        display name).
    units : str, optional
        ``--units``: the excitation's unit (``mm``), or ``NAME=UNIT`` pairs
        (:func:`~equiroad.workflows.reconstruction.unit_for`).

    Raises
    ------
    InputError
        For a missing channel, a unit that is not a length (velocity), or a rate channel
        on other samples, naming the file and channel.
    """
    channel, h, rate = _excitation(path, format, read_options, column, units)
    return channel.time, h, rate, channel.fs


def _excitation(path, format, read_options, column, units):
    """:func:`read_excitation`'s channel (for its times), excitation and rate."""
    # every format through one reader: a CSV's units (excitation (mm)) count as any
    # other format's do
    from equiroad.workflows.reconstruction import unit_for

    recording = read_recording(path, format, **(read_options or {}))
    channel = recording.channel(column or "excitation")
    source = f"{path}: channel {channel.name!r}"
    h = to_si(channel.values, unit_for(units, channel.name, channel.unit), LENGTH,
              "a length", source)  # fmt: skip
    rate = None
    if "excitation_rate" in recording.names():
        ch = recording.channel("excitation_rate")
        if ch.values.size != h.size or abs(ch.fs - channel.fs) > 1e-9 * channel.fs:
            raise InputError(
                f"{path}: channel 'excitation_rate' is not on the excitation's samples"
            )
        unit = unit_for(units, ch.name, ch.unit) if units and "=" in units else ch.unit
        rate = to_si(ch.values, unit, VELOCITY, "a velocity", f"{path}: 'excitation_rate'")
    return channel, h, rate


def write_responses(
    path: str | Path,
    columns: dict[str, np.ndarray],
    fs: float,
    overwrite: bool = False,
    inputs: tuple[str | Path, ...] = (),
) -> Path:
    """Write ``time`` and response columns: the stable CSV columns, or one channel per
    response (with its SI unit) in any other format.

    Parameters
    ----------
    path : str or Path
        Output file.
    columns : dict[str, ndarray]
        ``time`` and the responses, in SI units.
    fs : float
        Sample rate (Hz).
    overwrite : bool
        Replace an existing file.
    inputs : tuple of path
        Input files the output must not replace.
    """
    if format_of(path) == "csv":
        return write_csv(path, columns, overwrite=overwrite, inputs=inputs)
    start = float(columns["time"][0])
    channels = [
        Channel(name, values, fs, RESPONSE_UNITS[name], start)
        for name, values in columns.items()
        if name != "time"
    ]
    return write_recording(path, Recording(channels), overwrite=overwrite)


def simulate_file(
    excitation: str | Path,
    output: str | Path,
    model: Any = None,
    input_format: str | None = None,
    overwrite: bool = False,
    read_options: dict | None = None,
    column: str | None = None,
    units: str | None = None,
) -> dict[str, Any]:
    """Simulate the vehicle driven by an excitation file; write its responses.

    Parameters
    ----------
    excitation : str or Path
        Excitation file (see :func:`read_excitation`).
    output : str or Path
        Responses file, any writable format (by extension); checked before any work.
    model : QuarterCar, NonlinearQuarterCar, HalfCar or FullCar, optional
        The paper's car by default. A half or full car reads a road per corner, channels
        ``excitation_FL`` and so on (``excitation_F``, ``excitation_R``), each with an
        optional ``excitation_rate_FL``; its responses are named by corner and
        accelerometer (:meth:`~equiroad.models.vehicle.FullCar.response_names`).
    input_format : str, optional
        The excitation file's format when its extension does not tell it.
    overwrite : bool
        Replace an existing output.
    read_options, column, units : optional
        The reader's options, the excitation's channel and units
        (:func:`read_excitation`); a half or full car reads its roads by their names
        (``column`` is refused), ``units`` as ``NAME=UNIT`` or one for every road.

    Returns
    -------
    dict
        ``output``, ``samples``, ``fs`` (Hz) and ``rms_NAME`` of each response in its
        SI unit.
    """
    vehicle = QuarterCar.paper() if model is None else model
    format_of(output)
    check_output_path(output, overwrite=overwrite, inputs=(excitation,))
    if hasattr(vehicle, "corner_names"):  # a half or full car: a road per corner
        if column is not None:
            raise InputError("a half or full car reads its roads as excitation_<corner>: "
                             "name them so with 'equiroad convert --rename'", "column")  # fmt: skip
        return _simulate_vehicle_file(excitation, output, vehicle, input_format, overwrite,
                                      read_options, units)  # fmt: skip
    channel, h, rate = _excitation(excitation, input_format, read_options, column, units)
    fs = channel.fs
    if format_of(output) == "csv":
        rms = _simulated_to_csv(output, channel, h, rate, vehicle, overwrite, (excitation,))
    else:
        columns = simulate(h, fs, vehicle, excitation_rate=rate).columns()
        columns["time"] = channel.time
        write_responses(output, columns, fs, overwrite=overwrite, inputs=(excitation,))
        rms = {k: float(np.sqrt(np.mean(v**2))) for k, v in columns.items() if k != "time"}
    return {"output": str(output), "samples": int(h.size), "fs": fs,
            **{f"rms_{k}": v for k, v in rms.items()}}  # fmt: skip


def _simulated_to_csv(output, channel, h, rate, vehicle, overwrite, inputs) -> dict[str, float]:
    """Simulate and write the CSV of the responses a block of rows at a time (the same
    bytes as :func:`write_responses` of the whole; a long record's responses are never
    held); returns each response's RMS."""
    from equiroad.io.csv import write_csv_blocks
    from equiroad.io.series_store import release
    from equiroad.models.quarter_car import RESPONSE_NAMES
    from equiroad.models.simulate import simulate_in_blocks

    squares = np.zeros(len(RESPONSE_NAMES))
    fs, start_s = channel.fs, channel.start_s

    def rows():
        for start, y in simulate_in_blocks(h, fs, vehicle, excitation_rate=rate):
            release(h)  # a file read into a working file: its pages back as it goes
            squares[:] += np.einsum("ij,ij->j", y, y)
            # Channel.time's numbers, a block at a time
            t = start_s + np.arange(start, start + y.shape[0]) / fs
            yield np.column_stack([t, y])

    ends = channel.start_s, channel.start_s + (h.size - 1) / fs  # increasing times
    largest = float(max(abs(ends[0]), abs(ends[1])))
    write_csv_blocks(output, ["time", *RESPONSE_NAMES], rows(), largest, overwrite, inputs,
                     total_values=h.size * (1 + len(RESPONSE_NAMES)))  # fmt: skip
    return {name: float(np.sqrt(squares[k] / h.size)) for k, name in enumerate(RESPONSE_NAMES)}


def _unit_of(name: str) -> str:
    """A vehicle response's SI unit, by its kind."""
    for kind, unit in RESPONSE_UNITS.items():
        if name.startswith(kind):
            return unit
    return "m/s2"  # a body accelerometer


def _simulate_vehicle_file(excitation, output, vehicle, input_format, overwrite,
                           read_options=None, units=None) -> dict:  # fmt: skip
    """:func:`simulate_file` for a half or full car."""
    from equiroad.models.vehicle_simulate import simulate_vehicle
    from equiroad.workflows.reconstruction import unit_for

    recording = read_recording(excitation, input_format, **(read_options or {}))
    roads, rates = {}, {}
    fs = start = None
    for corner in vehicle.corner_names:
        name = f"excitation_{corner}"
        channel = recording.channel(name)
        roads[corner] = to_si(channel.values, unit_for(units, name, channel.unit), LENGTH,
                              "a length", f"{excitation}: channel {name!r}")  # fmt: skip
        if fs is None:
            fs, start = channel.fs, channel.start_s
        elif abs(channel.fs - fs) > 1e-9 * fs or channel.values.size != roads[
                vehicle.corner_names[0]].size:  # fmt: skip
            raise InputError(f"{excitation}: channel {name!r} is not on the other roads' samples")
        rate_name = f"excitation_rate_{corner}"
        if rate_name in recording.names():
            ch = recording.channel(rate_name)
            if ch.values.size != channel.values.size:
                raise InputError(f"{excitation}: channel {rate_name!r} is not on the road's "
                                 f"samples")  # fmt: skip
            own = unit_for(units, rate_name, ch.unit) if units and "=" in units else ch.unit
            rates[corner] = to_si(ch.values, own, VELOCITY, "a velocity",
                                  f"{excitation}: {rate_name!r}")  # fmt: skip
    if rates and len(rates) != len(roads):
        raise InputError(f"{excitation}: give every corner's excitation_rate, or none")
    assert fs is not None and start is not None
    responses = simulate_vehicle(roads, fs, vehicle, rates or None)
    n = roads[vehicle.corner_names[0]].size
    time = start + np.arange(n) / fs
    if format_of(output) == "csv":
        write_csv(output, {"time": time} | responses, overwrite=overwrite, inputs=(excitation,))
    else:
        channels = [Channel(name, values, fs, _unit_of(name), start)
                    for name, values in responses.items()]  # fmt: skip
        write_recording(output, Recording(channels), overwrite=overwrite)
    return {
        "output": str(output),
        "samples": int(n),
        "fs": fs,
        "model": type(vehicle).__name__,
        **{f"rms_{k}": float(np.sqrt(np.mean(v**2))) for k, v in responses.items()},
    }
