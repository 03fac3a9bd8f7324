"""Reconstruct every corner of a half or full car from one recording: the wheels'
accelerations in, a road per corner out (``equiroad reconstruct --model car.toml`` with
a ``[full_car]`` or ``[half_car]`` table).

The corners are reconstructed together: by the whole car's causal inverse
(:mod:`equiroad.methods.inverse.vehicle`) or Virtual RPC
(:mod:`equiroad.methods.vrpc.vehicle`) from the wheels' accelerations, or by its Kalman
smoother (:mod:`equiroad.methods.kalman.vehicle`) or iterative MIMO RPC
(:mod:`equiroad.methods.rpc.vehicle`) from any set of measured responses (the targets:
wheel and body accelerations, deflections, tyre forces). Each measured
channel and each estimate is conditioned as the quarter car's are
(:mod:`equiroad.methods.conditioning.steps`). The result is re-simulated open loop on the
whole car (each road preceded by the quarter car's lead-in when the record starts
mid-drive): every measured response, the targets and the held-out ones
(``validate``), against its measurement.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.recording import Channel, Recording
from equiroad.io.units import response_to_si
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.vehicle_reconstruct import (
    VehicleReconstruction,
    check_method,
    choose_targets,
    reconstruct_vehicle,
    response_kind,
)
from equiroad.working_arrays import BLOCK_ROWS, SERIES_MAPPED_FROM, release, spans, table_for

__all__ = ["corner_channel", "reconstruct_vehicle_recording", "write_vehicle_report"]


def corner_channel(recording: Recording, corner: str) -> Channel:
    """A corner's wheel acceleration channel: ``accel_unsprung_<corner>`` or the corner's
    name alone.

    Parameters
    ----------
    recording : Recording
        The recording.
    corner : str
        ``FL``... or ``F``, ``R``.
    """
    names = recording.names()
    for name in (f"accel_unsprung_{corner}", corner):
        if name in names:
            return recording.channel(name)
    raise InputError(f"{recording.source}: no channel accel_unsprung_{corner} (or {corner}) for "
                     f"corner {corner} (channels: {', '.join(names)})")  # fmt: skip


def reconstruct_vehicle_recording(
    path: str | Path,
    model: Any,
    file_format: str | None = None,
    units: str | None = None,
    conditioning: Conditioning | None = None,
    read_options: dict[str, Any] | None = None,
    method: str = "inverse",
    targets: tuple[str, ...] | None = None,
    validate: tuple[str, ...] | None = None,
    uncertainty: Any = None,
    **options: Any,
) -> VehicleReconstruction:
    """Every corner's road of a half or full car from one recording (module notes).

    Parameters
    ----------
    path : str or Path
        The recording: its channels named as the car's responses (``accel_unsprung_FL``
        or ``FL`` for a wheel, an accelerometer's name, ``suspension_deflection_FL``,
        ``tyre_force_FL``, ``accel_sprung_FL``).
    model : HalfCar or FullCar
        The vehicle.
    file_format : str, optional
        The input's format when its extension does not tell it.
    units : str, optional
        Overrides the acceleration channels' units (m/s2, g, mm/s2).
    conditioning : Conditioning, optional
        As for :func:`equiroad.reconstruct`; mid-drive by default.
    read_options : dict, optional
        The reader's options (CSV's).
    method, targets, validate, uncertainty, **options
        As for :func:`reconstruct_vehicle`.

    Returns
    -------
    VehicleReconstruction
    """
    from equiroad.workflows.streamed import OpenedRecording, mapped_time

    check_method(method, options)
    # an RPC III file opened lazily, each channel read a block at a time when it is used
    # (the four wheels read whole held four copies of a wheel before any work)
    opened = OpenedRecording.open(path, file_format, read_options or {})
    recording = opened.recording
    present = set(recording.names()) | {f"accel_unsprung_{c}" for c in model.corner_names
                                        if c in recording.names()}  # fmt: skip
    targets, validate = choose_targets(model, method, present, targets, validate)
    channels = {name: _response_channel(recording, model, name) for name in (*targets, *validate)}
    first = channels[targets[0]]
    n = opened.samples(first)
    for channel in channels.values():
        if opened.samples(channel) != n or abs(channel.fs - first.fs) > 1e-9 * first.fs:
            raise InputError(f"{path}: channel {channel.name!r} is not on the other channels' "
                             f"samples; the corners are reconstructed together")  # fmt: skip
    from equiroad.workflows.reconstruction import channel_bad_samples, unit_for

    signals: dict[str, Any] = {}
    flagged: list[str] = []
    for name, channel in channels.items():
        kind = response_kind(model, name)
        accel = kind.startswith("accel")
        given = unit_for(units, channel.name, channel.unit) if accel else channel.unit
        values = opened.whole(channel).values
        # in SI a block at a time, on disk while the corners are reconstructed (a whole
        # car holds many series)
        signals[name] = _in_si(values, given, kind, f"{path}: channel {channel.name!r}")
        del values
        # what no sensor measured, as for a quarter car (a dead channel refused)
        flagged.extend(channel_bad_samples(channel, signals[name], path)[0])
    fs, time = first.fs, mapped_time(n, first.fs, first.start_s)  # Channel.time's numbers
    del recording, opened, channels, channel, first  # the samples as read
    result = reconstruct_vehicle(signals, fs, model, method, targets, validate, conditioning,
                                 time, Path(path), uncertainty, **options)  # fmt: skip
    return dataclasses.replace(result, bad_samples=tuple(flagged))


def _in_si(values: Any, unit: str, kind: str, where: str) -> Any:
    """:func:`~equiroad.io.units.response_to_si` of a channel, a block at a time into a
    working array where it is long (the same numbers)."""
    n = values.size
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = response_to_si(values[a:b], unit, kind, where)
        release(values, out)
    return np.asarray(out)


def _response_channel(recording: Recording, model: Any, name: str) -> Channel:
    """The recording's channel of a response (a wheel's by its corner's name too)."""
    kind = response_kind(model, name)
    if kind == "accel_unsprung":
        return corner_channel(recording, name[len(kind) + 1 :])
    if name not in recording.names():
        raise InputError(f"{recording.source}: no channel {name} (channels: "
                         f"{', '.join(recording.names())})")  # fmt: skip
    return recording.channel(name)


def write_vehicle_report(
    result: VehicleReconstruction,
    report_dir: str | Path,
    settings: dict[str, Any] | None = None,
    model_file: str | Path | None = None,
    speed_m_s: float | None = None,
) -> Path:
    """The HTML report of a whole car's reconstruction (figures, tables, metadata).

    Parameters
    ----------
    result : VehicleReconstruction
        The reconstruction.
    report_dir : str or Path
        A new or empty folder, or one holding an earlier equiroad report.
    settings : dict, optional
        Settings to list on the page (the method's are added).
    model_file : str or Path, optional
        The model file used, listed with its digest among the inputs.
    speed_m_s : float, optional
        Vehicle speed: the roads' PSD over cycles/m.

    Returns
    -------
    Path
        The report's ``index.html``.
    """
    from equiroad.report.pages import run_metadata, vehicle_report

    shown: dict[str, Any] = {"method": result.method, "targets": ", ".join(
        n for n, (_, role) in result.responses.items() if role == "target")}  # fmt: skip
    shown |= dict(settings or {}) | {"speed_m_s": speed_m_s}
    inputs = [result.source] if result.source.is_file() else []
    if model_file is not None:
        inputs.append(Path(model_file))
    meta = run_metadata("reconstruct", shown, {"car": result.model}, inputs)
    return vehicle_report(result, report_dir, meta, speed_m_s)
