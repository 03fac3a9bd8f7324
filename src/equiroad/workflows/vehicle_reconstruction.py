"""Reconstruct every corner of a half or full car from one recording: the wheels'
accelerations in, a road per corner out (``equiroad reconstruct --model car.toml`` with
a ``[full_car]`` or ``[half_car]`` table).

The corners are reconstructed together by the whole car's causal inverse
(:mod:`equiroad.methods.vehicle_inverse`), with each corner's measurement and estimate
conditioned as the quarter car's are (:mod:`equiroad.methods.conditioning`). The result
is re-simulated open loop on the whole car (each road preceded by the quarter car's
lead-in when the record starts mid-drive): each wheel's acceleration, and each body
accelerometer the recording also holds, against its measurement.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from equiroad.errors import InputError
from equiroad.io.formats import read_recording
from equiroad.io.recording import Channel, Recording
from equiroad.io.units import acceleration_to_si
from equiroad.methods.conditioning import Conditioning

__all__ = ["VehicleReconstruction", "corner_channel", "reconstruct_vehicle_recording"]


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


@dataclass(frozen=True)
class VehicleReconstruction:
    """Every corner's road of one recording.

    Attributes
    ----------
    source : Path
        The recording.
    model : HalfCar or FullCar
        The vehicle.
    time : ndarray
        Sample times (s), the recording's.
    excitations : dict
        Corner -> its road (m), conditioned.
    measured : dict
        Corner -> the wheel acceleration the inverse saw (m/s^2, conditioned).
    resimulated : dict
        Response -> the whole car driven open loop by the roads: every wheel's
        ``accel_unsprung_<corner>``, and each body accelerometer's name.
    body_measured : dict
        Accelerometer -> its measured acceleration (m/s^2, its mean removed), for those
        the recording holds.
    conditioning : Conditioning
    wall_s : float
    method : str
        ``inverse`` or ``vrpc``.
    in_loop : dict
        Virtual RPC's in-loop wheel accelerations (m/s^2) by corner; empty for the
        inverse.
    """

    source: Path
    model: Any
    time: np.ndarray
    excitations: dict[str, np.ndarray]
    measured: dict[str, np.ndarray]
    resimulated: dict[str, np.ndarray]
    body_measured: dict[str, np.ndarray] = field(default_factory=dict)
    conditioning: Conditioning = field(default_factory=Conditioning)
    wall_s: float = 0.0
    method: str = "inverse"
    in_loop: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return 1.0 / float(self.time[1] - self.time[0])

    def _judged_from(self) -> int:
        from equiroad.methods.validation import MID_DRIVE_SETTLE_S

        if self.conditioning.record != "mid-drive":
            return 0
        return min(round(MID_DRIVE_SETTLE_S * self.fs), self.time.size // 4)

    def summary(self) -> dict[str, Any]:
        """Plain data for the terminal and ``--json``.

        Returns
        -------
        dict
            ``method``, ``model``, ``samples``, ``fs_hz``, ``wall_s``; ``channels``: per
            corner its measured RMS, the re-simulated wheel acceleration's error (RMS,
            m/s^2 and % of the measured, judged after 2 s of a mid-drive record), the
            road's RMS and peak to peak (m), and for vrpc the in-loop error
            (``rms_accel_error_m_s2``); ``body``: per measured accelerometer the
            same figures of the re-simulated body acceleration.
        """
        start = self._judged_from()

        def figures(measured: np.ndarray, simulated: np.ndarray) -> dict[str, float | None]:
            rms = float(np.sqrt(np.mean(measured[start:] ** 2)))
            error = float(np.sqrt(np.mean((measured - simulated)[start:] ** 2)))
            return {"rms_measured_m_s2": rms, "resimulated_error_m_s2": error,
                    "resimulated_error_pct": 100 * error / rms if rms > 0 else None}  # fmt: skip

        channels = []
        for corner, h in self.excitations.items():
            entry: dict[str, Any] = {"channel": corner}
            entry |= figures(self.measured[corner], self.resimulated[f"accel_unsprung_{corner}"])
            entry |= {"rms_excitation_m": float(np.std(h)), "excitation_ptp_m": float(np.ptp(h))}
            if corner in self.in_loop:
                error = self.measured[corner] - self.in_loop[corner]
                entry["rms_accel_error_m_s2"] = float(np.sqrt(np.mean(error**2)))
            channels.append(entry)
        body = [{"accelerometer": name} | figures(values, self.resimulated[name])
                for name, values in self.body_measured.items()]  # fmt: skip
        return {
            "method": self.method,
            "model": type(self.model).__name__,
            "samples": int(self.time.size),
            "fs_hz": self.fs,
            "conditioning": self.conditioning.describe(),
            "wall_s": self.wall_s,
            "channels": channels,
            "body": body,
        }

    def save(self, path: str | Path, format: str | None = None, overwrite: bool = False) -> Path:
        """Write the roads: an RPC III drive file of one channel per corner (``FL``...,
        TIME_TYPE DRIVE, for a four-poster), or ``excitation_<corner>`` channels (CSV:
        columns, with ``time``) in any other format.

        Parameters
        ----------
        path : str or Path
            Output file; its extension gives the format unless ``format`` does.
        format : str, optional
            A registered format name.
        overwrite : bool
            Replace an existing file.
        """
        from equiroad.io.csv import write_csv
        from equiroad.io.formats import write_recording
        from equiroad.io.registry import format_for_path

        kind = format_for_path(path, format)
        fs = self.fs
        if kind.name == "rpc3":
            drive = [Channel(corner, h, fs, "m") for corner, h in self.excitations.items()]
            return write_recording(path, Recording(drive), kind.name, overwrite=overwrite,
                                   time_type="DRIVE")  # fmt: skip
        columns = {f"excitation_{c}": h for c, h in self.excitations.items()}
        if kind.name == "csv":
            return write_csv(path, {"time": self.time} | columns, overwrite=overwrite,
                             inputs=(self.source,))  # fmt: skip
        start = float(self.time[0])
        channels = [Channel(name, h, fs, "m", start) for name, h in columns.items()]
        return write_recording(path, Recording(channels), kind.name, overwrite=overwrite)


def reconstruct_vehicle_recording(
    path: str | Path,
    model: Any,
    file_format: str | None = None,
    units: str | None = None,
    conditioning: Conditioning | None = None,
    read_options: dict[str, Any] | None = None,
    method: str = "inverse",
    **options: Any,
) -> VehicleReconstruction:
    """Every corner's road of a half or full car from one recording (module notes).

    Parameters
    ----------
    path : str or Path
        The recording: a wheel acceleration per corner (``accel_unsprung_FL`` or ``FL``
        ...), and optionally the model's body accelerometers by name.
    model : HalfCar or FullCar
        The vehicle.
    file_format : str, optional
        The input's format when its extension does not tell it.
    units : str, optional
        Overrides the channels' units (m/s2, g, mm/s2).
    conditioning : Conditioning, optional
        As for :func:`equiroad.reconstruct`; mid-drive by default.
    read_options : dict, optional
        The reader's options (CSV's).
    method : {"inverse", "vrpc"}
        The whole car's causal inverse (:mod:`equiroad.methods.vehicle_inverse`), or
        Virtual RPC with a loop per wheel (:mod:`equiroad.methods.vehicle_vrpc`).
    **options
        Virtual RPC's ``kp``, ``ki``, ``kd``, ``dt``, ``loop``.

    Returns
    -------
    VehicleReconstruction
    """
    from equiroad.methods.assessment import LEAD_IN_S
    from equiroad.methods.vehicle_inverse import vehicle_inverse
    from equiroad.models.vehicle_simulate import simulate_vehicle

    start = _time.perf_counter()
    conditioning = conditioning or Conditioning()
    recording = read_recording(path, file_format, **(read_options or {}))
    channels = {c: corner_channel(recording, c) for c in model.corner_names}
    first = next(iter(channels.values()))
    for channel in channels.values():
        if channel.values.size != first.values.size or abs(channel.fs - first.fs) > 1e-9 * first.fs:
            raise InputError(f"{path}: channel {channel.name!r} is not on the other wheels' "
                             f"samples; the corners are reconstructed together")  # fmt: skip
    fs = first.fs
    measured = {}
    for corner, channel in channels.items():
        accel = acceleration_to_si(channel.values, units if units is not None else channel.unit,
                                   f"{path}: channel {channel.name!r}")  # fmt: skip
        measured[corner], _ = conditioning.condition_measurement(accel)
    if method == "inverse":
        if options:
            raise InputError(f"the inverse takes no {next(iter(options))}", next(iter(options)))
        raw = vehicle_inverse(measured, fs, model)
    elif method == "vrpc":
        from equiroad.methods.vehicle_vrpc import vehicle_vrpc

        unknown = [k for k in options if k not in ("kp", "ki", "kd", "dt", "loop")]
        if unknown:
            raise InputError(f"vrpc takes no {unknown[0]}", unknown[0])
        raw = vehicle_vrpc(measured, fs, model, **options)
    else:
        raise InputError(f"a whole car is reconstructed by inverse or vrpc, not {method!r}",
                         "method")  # fmt: skip
    if conditioning.is_identity:
        roads = {c: raw[f"excitation_{c}"] for c in model.corner_names}
    else:
        roads = {c: conditioning.condition_excitation(raw[f"excitation_{c}"], fs)
                 for c in model.corner_names}  # fmt: skip
    # re-simulated open loop: mid-drive, each road after the quarter car's lead-in line
    lead = round(LEAD_IN_S * fs) if conditioning.record == "mid-drive" else 0
    driven = {}
    for corner, h in roads.items():
        if lead:
            slope = (h[min(2, h.size - 1)] - h[0]) * fs / max(min(2, h.size - 1), 1)
            line = h[0] + slope * (np.arange(-lead, 0) / fs)
            driven[corner] = np.concatenate([line, h]) - line[0]
        else:
            driven[corner] = h
    responses = simulate_vehicle(driven, fs, model)
    wanted = [f"accel_unsprung_{c}" for c in model.corner_names]
    wanted += [a.name for a in model.accelerometers]
    resimulated = {name: responses[name][lead:] for name in wanted}
    body = {}
    for accelerometer in model.accelerometers:
        if accelerometer.name in recording.names():
            channel = recording.channel(accelerometer.name)
            values = acceleration_to_si(channel.values, channel.unit,
                                        f"{path}: channel {channel.name!r}")  # fmt: skip
            if values.size == first.values.size:
                body[accelerometer.name] = values - np.mean(values)
    in_loop = {c: raw[f"accel_simulated_{c}"] for c in model.corner_names
               if f"accel_simulated_{c}" in raw}  # fmt: skip
    return VehicleReconstruction(Path(path), model, first.time, roads, measured, resimulated,
                                 body, conditioning, _time.perf_counter() - start, method,
                                 in_loop)  # fmt: skip
