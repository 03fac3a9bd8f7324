"""The whole car reconstructed from measured responses in memory: the estimator run on
its targets, each channel and estimate conditioned as the quarter car's are
(:mod:`equiroad.methods.conditioning.steps`), the roads re-simulated open loop on the whole
car (each preceded by the quarter car's lead-in when the record starts mid-drive), and
every measured response, target or held out, judged against its measurement.

The estimators: the whole car's causal inverse (:mod:`equiroad.methods.inverse.vehicle`)
and Virtual RPC (:mod:`equiroad.methods.vrpc.vehicle`) from the wheels' accelerations,
its Kalman smoother (:mod:`equiroad.methods.kalman.vehicle`) and iterative MIMO RPC
(:mod:`equiroad.methods.rpc.vehicle`) from any set of measured responses (wheel and body
accelerations, deflections, tyre forces).
"""

from __future__ import annotations

import functools
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from equiroad.analysis.order_statistics import median
from equiroad.analysis.running_stats import RunningStats
from equiroad.errors import InputError
from equiroad.io.recording import Channel, Recording
from equiroad.methods.conditioning import windows
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.working_arrays import (
    BLOCK_ROWS,
    SERIES_MAPPED_FROM,
    offloaded,
    release,
    spans,
    table_for,
)

if TYPE_CHECKING:
    from equiroad.methods.verdict import Evidence

__all__ = [
    "METHODS",
    "CornerView",
    "VehicleReconstruction",
    "check_method",
    "choose_targets",
    "reconstruct_vehicle",
    "resimulate_roads",
    "response_kind",
]

#: How a whole car is reconstructed, and the options each takes.
METHODS = {
    "inverse": ("form", "highpass_hz", "lowpass_hz", "regularisation"),
    "vrpc": ("kp", "ki", "kd", "dt", "loop"),
    "kalman": ("noise", "lateral_correlation", "speed_m_s", "level", "shaping_corner_hz"),
    "rpc": (
        "gain",
        "max_iterations",
        "tolerance_pct",
        "update",
        "regularisation",
        "highpass_hz",
        "lowpass_hz",
    ),
}


def response_kind(model: Any, name: str) -> str:
    """What a response of the car is: ``accel_unsprung``, ``suspension_deflection``,
    ``tyre_force`` or ``accel_sprung`` (a corner's top mount or a named accelerometer).

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    name : str
        A name of :meth:`~equiroad.models.vehicle.FullCar.response_names`.
    """
    if name in {a.name for a in model.accelerometers}:
        return "accel_sprung"
    for kind in ("accel_unsprung", "suspension_deflection", "tyre_force", "accel_sprung"):
        if name.startswith(kind + "_") and name[len(kind) + 1 :] in model.corner_names:
            return kind
    raise InputError(f"unknown response {name!r} of the car (its responses: "
                     f"{', '.join(model.response_names())})")  # fmt: skip


def _unit(kind: str) -> str:
    return {"suspension_deflection": "m", "tyre_force": "N"}.get(kind, "m/s^2")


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
    conditioning : Conditioning
    wall_s : float
    method : str
        ``inverse``, ``vrpc``, ``kalman`` or ``rpc``.
    in_loop : dict
        Virtual RPC's in-loop wheel accelerations (m/s^2) by corner; empty for the
        inverse.
    responses : dict
        Every measured response the result is judged on (SI, conditioned) -> its role,
        ``target`` or ``held-out``.
    parameters : dict
        The estimator's own figures (Kalman's q and noise levels).
    excitation_std : dict
        Corner -> its road's one-sigma band (m, per sample;
        :mod:`equiroad.methods.evidence.vehicle_band`); empty where no band was found.
    band : dict
        Corner -> what its band is made of (``trusted_band_hz``, the parts' medians);
        ``note``: what the band holds, or why there is none.
    low_bands : dict
        Corner -> what the conditioning's low band took out of its road
        (:class:`~equiroad.methods.conditioning.steps.LowBandPart`), for :meth:`profiles`;
        empty without a low band.
    bad_samples : tuple of str
        What no sensor measured in the responses read (a dropout, a held value,
        clipping), one line each with its times.
    """

    source: Path
    model: Any
    time: np.ndarray
    excitations: dict[str, np.ndarray]
    measured: dict[str, np.ndarray]
    resimulated: dict[str, np.ndarray]
    conditioning: Conditioning = field(default_factory=Conditioning)
    wall_s: float = 0.0
    method: str = "inverse"
    in_loop: dict[str, np.ndarray] = field(default_factory=dict)
    responses: dict[str, tuple[np.ndarray, str]] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)
    excitation_std: dict[str, np.ndarray] = field(default_factory=dict)
    band: dict[str, Any] = field(default_factory=dict)
    low_bands: dict[str, Any] = field(default_factory=dict)
    bad_samples: tuple[str, ...] = ()

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return 1.0 / float(self.time[1] - self.time[0])

    @property
    def body_measured(self) -> dict[str, np.ndarray]:
        """Accelerometer -> its measured acceleration (m/s^2, conditioned), for those
        measured (targets or held out)."""
        points = {a.name for a in self.model.accelerometers}
        return {name: values for name, (values, _) in self.responses.items() if name in points}

    def compared(self, name: str) -> tuple[np.ndarray, np.ndarray, str]:
        """A measured response and its re-simulation as they are judged, and its unit:
        a travel's or a tyre force's mean left out of both after the judged start (its
        static zero is not measured).

        Parameters
        ----------
        name : str
            A response in :attr:`responses`.
        """
        measured = self.responses[name][0]
        simulated = self.resimulated[name]
        kind = response_kind(self.model, name)
        if not kind.startswith("accel"):
            start = self._judged_from()
            measured = measured - np.mean(measured[start:])
            simulated = simulated - np.mean(simulated[start:])
        return measured, simulated, _unit(kind)

    def profiles(self, speed: Any, spacing_m: float | None = None,
                 low_speed_m_s: float | None = None, speed_name: str = "speed",
                 deenvelope_m: float | None = None) -> dict[str, Any]:  # fmt: skip
        """Every corner's road over distance (:func:`equiroad.methods.profile.profile_of`):
        its low band applied over distance, as a quarter car's is.

        Parameters
        ----------
        speed, spacing_m, low_speed_m_s, speed_name, deenvelope_m
            As for :func:`equiroad.to_profile` (its defaults where None).

        Returns
        -------
        dict
            Corner -> :class:`~equiroad.road.speed.RoadProfile`.
        """
        from equiroad.methods.profile import profile_of
        from equiroad.road.speed import DEFAULT_SPACING_M, LOW_SPEED_M_S

        spacing = DEFAULT_SPACING_M if spacing_m is None else spacing_m
        low = LOW_SPEED_M_S if low_speed_m_s is None else low_speed_m_s
        return {c: profile_of(h, self.fs, self.low_bands.get(c), speed, spacing, low, speed_name,
                              deenvelope_m) for c, h in self.excitations.items()}  # fmt: skip

    def _judged_from(self) -> int:
        from equiroad.methods.evidence.validation import MID_DRIVE_SETTLE_S

        if self.conditioning.record != "mid-drive":
            return 0
        return min(round(MID_DRIVE_SETTLE_S * self.fs), self.time.size // 4)

    def evidence(self) -> Evidence:
        """What checks the car's model: every held-out response, re-simulated on the whole
        car from the roads and compared as :func:`~equiroad.methods.evidence.validation.validate`
        compares a quarter car's, and at every corner whose wheel is measured the model's
        resonance in its road (:func:`~equiroad.methods.verdict.resonance_check`, with
        the corner's own response to its road: :class:`CornerView`)."""
        from equiroad.methods.evidence.validation import compare_series
        from equiroad.methods.verdict import (
            Evidence,
            held_out_checks,
            resonance_check,
            resonance_checks,
        )

        start = self._judged_from()
        checked = {}
        for name, (_, role) in self.responses.items():
            if role == "held-out":
                measured, simulated, _ = self.compared(name)
                m, s = measured[start:], simulated[start:]
                checked[name] = compare_series(s - s.mean(), m - m.mean(), self.fs)
                release(measured, simulated)
        not_run = []
        figures = {}
        for corner, wheel in self.measured.items():
            view = CornerView(self.model, corner)
            road = self.excitations[corner]
            given_back = functools.partial(release, road, wheel)
            found, why = resonance_check(road, wheel, self.fs, view, after_block=given_back)
            release(road, wheel)
            figures[corner] = found if found is not None else {"not_run": why}
        checks, skipped = resonance_checks(figures)
        not_run += skipped
        if not checked:
            not_run.append("held-out channels: every measured response is a target")
        return Evidence(tuple(held_out_checks(checked) + checks), tuple(not_run))

    def summary(self) -> dict[str, Any]:
        """Plain data for the terminal and ``--json`` (``evidence``: :meth:`evidence`).

        Returns
        -------
        dict
            ``method``, ``model``, ``samples``, ``fs_hz``, ``wall_s``; ``channels``: per
            corner its measured RMS, the re-simulated wheel acceleration's error (RMS,
            m/s^2 and % of the measured, judged after 2 s of a mid-drive record), the
            road's RMS and peak to peak (m), and for vrpc the in-loop error
            (``rms_accel_error_m_s2``); ``body``: per measured accelerometer the
            same figures of the re-simulated body acceleration; ``responses``: every
            measured response, its ``role`` (``target`` or ``held-out``), ``unit``,
            ``rms_measured``, ``resimulated_error`` and ``resimulated_error_pct``;
            ``targets``; ``parameters``; ``bad_samples``.
        """
        start = self._judged_from()
        # a long record's figures a block at a time (whole-record temporaries of every
        # series held 835 MB at the end of three hours), to rounding
        long = self.time.size >= windows.WINDOWED_FROM_SAMPLES

        def figures(measured: np.ndarray, simulated: np.ndarray) -> dict[str, float | None]:
            if long:
                rms = _stats(measured, start=start).rms
                error = _stats(measured, simulated, start).rms
            else:
                rms = float(np.sqrt(np.mean(measured[start:] ** 2)))
                error = float(np.sqrt(np.mean((measured - simulated)[start:] ** 2)))
            release(measured, simulated)  # a long record's working files: one at a time
            return {"rms_measured_m_s2": rms, "resimulated_error_m_s2": error,
                    "resimulated_error_pct": 100 * error / rms if rms > 0 else None}  # fmt: skip

        channels = []
        for corner, h in self.excitations.items():
            entry: dict[str, Any] = {"channel": corner}
            if corner in self.measured:
                entry |= figures(self.measured[corner],
                                 self.resimulated[f"accel_unsprung_{corner}"])  # fmt: skip
            if long:
                road = _stats(h)
                entry |= {"rms_excitation_m": road.std, "excitation_ptp_m": road.ptp}
            else:
                entry |= {"rms_excitation_m": float(np.std(h)),
                          "excitation_ptp_m": float(np.ptp(h))}  # fmt: skip
            if corner in self.excitation_std:
                entry["trusted_band_hz"] = self.band[corner]["trusted_band_hz"]
                entry["band_median_m"] = median(self.excitation_std[corner])
                entry["band_parts"] = {k: v for k, v in self.band[corner].items()
                                       if k != "trusted_band_hz"}  # fmt: skip
            if corner in self.in_loop:
                if long:
                    rms_error = _stats(self.measured[corner], self.in_loop[corner]).rms
                else:
                    error = self.measured[corner] - self.in_loop[corner]
                    rms_error = float(np.sqrt(np.mean(error**2)))
                entry["rms_accel_error_m_s2"] = rms_error
            release(h, self.excitation_std.get(corner), self.in_loop.get(corner))
            channels.append(entry)
        body = [{"accelerometer": name} | figures(values, self.resimulated[name])
                for name, values in self.body_measured.items()]  # fmt: skip
        responses = []
        for name, (_, role) in self.responses.items():
            values, simulated, unit = self.compared(name)
            got = figures(values, simulated)
            responses.append({"response": name, "role": role, "unit": unit,
                              "rms_measured": got["rms_measured_m_s2"],
                              "resimulated_error": got["resimulated_error_m_s2"],
                              "resimulated_error_pct": got["resimulated_error_pct"]})  # fmt: skip
        return {
            "method": self.method,
            "model": type(self.model).__name__,
            "evidence": self.evidence().as_dict(),
            "samples": int(self.time.size),
            "fs_hz": self.fs,
            "conditioning": self.conditioning.describe(),
            "wall_s": self.wall_s,
            "channels": channels,
            "body": body,
            "responses": responses,
            "targets": [n for n, (_, role) in self.responses.items() if role == "target"],
            "parameters": self.parameters,
            "band": self.band.get("note", "no band"),
            "bad_samples": list(self.bad_samples),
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
        columns |= {f"excitation_std_{c}": std for c, std in self.excitation_std.items()}
        if kind.name == "csv":
            return write_csv(path, {"time": self.time} | columns, overwrite=overwrite,
                             inputs=(self.source,))  # fmt: skip
        start = float(self.time[0])
        channels = [Channel(name, h, fs, "m", start) for name, h in columns.items()]
        return write_recording(path, Recording(channels), kind.name, overwrite=overwrite)


class CornerView:
    """One corner of a half or full car as the resonance check sees a quarter car: the
    wheel's response to its own road on the whole car, and the corner's natural
    frequencies (its quarter car's, carrying the corner's load).

    Parameters
    ----------
    car : HalfCar or FullCar
    corner : str
        One of its corners.
    """

    def __init__(self, car: Any, corner: str) -> None:
        self.car, self.corner = car, corner
        self.index = list(car.corner_names).index(corner)

    def frequency_response(self, frequency_hz: np.ndarray) -> dict[str, np.ndarray]:
        """``accel_unsprung``: the wheel's acceleration per metre of its own road.

        Parameters
        ----------
        frequency_hz : ndarray
            Frequencies (Hz).
        """
        response = self.car.frequency_response(frequency_hz)[f"accel_unsprung_{self.corner}"]
        return {"accel_unsprung": response[:, self.index]}

    def natural_frequencies_hz(self) -> list[float]:
        """The corner's quarter car's body and wheel-hop frequencies (Hz)."""
        from equiroad.models.quarter_car import QuarterCar
        from equiroad.models.vehicle_uncertainty import corner_loads

        load = corner_loads(self.car)[self.corner]
        quarter = QuarterCar(sprung_mass=load, **vars(self.car.corners[self.corner]))
        return list(quarter.natural_frequencies_hz())


def resimulate_roads(
    roads: Mapping[str, np.ndarray],
    fs: float,
    model: Any,
    mid_drive: bool,
    rates: Mapping[str, np.ndarray] | None = None,
    responses: Sequence[str] | None = None,
) -> dict[str, np.ndarray]:
    """Every response of the car driven open loop by the roads; mid-drive, each road
    preceded by the quarter car's lead-in line (:data:`~equiroad.methods.evidence.assessment.
    LEAD_IN_S`, its first slope back to rest), which is cut off again.

    Parameters
    ----------
    roads : mapping
        Corner -> its road (m).
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The car.
    mid_drive : bool
        Whether the record starts mid-drive (the car moving).
    rates : mapping, optional
        Corner -> its road's rate h' (m/s) where the estimator gives it; by central
        differences of h otherwise (:func:`~equiroad.models.vehicle_simulate.
        simulate_vehicle`), which near Nyquist is not the rate the tyre damper saw.
    responses : sequence of str, optional
        The responses wanted; every one by default.
    """
    from equiroad.methods.evidence.assessment import LEAD_IN_S
    from equiroad.models.vehicle_simulate import LeadIn, simulate_vehicle

    lead = round(LEAD_IN_S * fs) if mid_drive else 0
    if not lead:
        return simulate_vehicle(roads, fs, model, rates, responses)
    # each road preceded by its line and shifted to start at rest: the line and the road
    # read through by the simulation, not joined into copies of the record
    lines, line_rates, offsets = {}, {}, {}
    for corner, h in roads.items():
        slope = (h[min(2, h.size - 1)] - h[0]) * fs / max(min(2, h.size - 1), 1)
        line = h[0] + slope * (np.arange(-lead, 0) / fs)
        lines[corner], offsets[corner] = line - line[0], float(line[0])
        line_rates[corner] = np.full(lead, slope)
    lead_in = LeadIn(lines, line_rates if rates is not None else None, offsets)
    return simulate_vehicle(roads, fs, model, rates, responses, lead_in)


def _conditioned_rates(raw: Mapping[str, Any], roads: Mapping[str, np.ndarray], model: Any,
                       fs: float) -> dict[str, np.ndarray] | None:  # fmt: skip
    """The estimator's own road rates, less the rate of what the conditioning took off
    (a smooth trend and low band, so its differences are its rate); None when the
    estimator gives none, or gives none for a tyre without damping."""
    if not all(f"excitation_rate_{c}" in raw for c in model.corner_names):
        return None
    out = {}
    for corner in model.corner_names:
        h, rate, road = raw[f"excitation_{corner}"], raw[f"excitation_rate_{corner}"], roads[corner]
        n = road.size
        table = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
        # a block at a time, each with a sample either side: np.gradient's differences
        # (central inside, one-sided at the ends), the same numbers
        for a, b in spans(n, BLOCK_ROWS):
            first, last = max(0, a - 1), min(n, b + 1)
            removed = np.asarray(h[first:last]) - road[first:last]
            slope = np.gradient(removed, 1.0 / fs)[a - first : b - first]
            table[a:b] = np.asarray(rate[a:b]) - slope
            release(h, rate, road, table)
        out[corner] = np.asarray(table)  # each on disk before the next
    return out


def _stats(x: np.ndarray, less: np.ndarray | None = None, start: int = 0) -> RunningStats:
    """The figures of ``x[start:]`` (less ``less``), a block at a time, the pages of
    both given back as it goes."""
    stats = RunningStats()
    for a, b in spans(x.size, BLOCK_ROWS, start):
        stats.add(x[a:b] if less is None else np.asarray(x[a:b]) - less[a:b])
        release(x, less)
    return stats


def _on_disk(x: np.ndarray) -> np.ndarray:
    """``x`` as a working array: as it is where it is one already (a long record's
    conditioned series), else :func:`~equiroad.working_arrays.offloaded`."""
    if x.size >= windows.WINDOWED_FROM_SAMPLES:
        return x
    return offloaded(x, SERIES_MAPPED_FROM)


def _sample_times(n: int, fs: float) -> np.ndarray:
    """``np.arange(n) / fs``, a block at a time onto a working array where long."""
    out = table_for(n, 1, SERIES_MAPPED_FROM)[:, 0]
    for a, b in spans(n, BLOCK_ROWS):
        out[a:b] = np.arange(a, b) / fs
        release(out)
    return np.asarray(out)


def _loop_targets(model: Any, targets: tuple[str, ...]) -> dict[str, str]:
    """Corner -> the kind of response its Virtual RPC loop tracks: one target per corner,
    each a wheel, the body over it or its travel."""
    from equiroad.methods.vrpc.vehicle import TRACKABLE

    kinds = {}
    for name in targets:
        kind = response_kind(model, name)
        corner = name[len(kind) + 1 :]
        if kind not in TRACKABLE or corner not in model.corner_names or corner in kinds:
            raise InputError(f"vrpc runs a loop per corner on one response at that corner "
                             f"({', '.join(f'{k}_<corner>' for k in TRACKABLE)}); got "
                             f"{', '.join(targets)}", "targets")  # fmt: skip
        kinds[corner] = kind
    missing = [c for c in model.corner_names if c not in kinds]
    if missing:
        raise InputError(f"vrpc needs a target at every corner; none at {missing[0]}", "targets")
    return kinds


def check_method(method: str, options: Mapping[str, Any]) -> None:
    """A whole car's method and its options checked (:data:`METHODS`).

    Parameters
    ----------
    method : str
        The method's name.
    options : mapping
        Its options.
    """
    if method not in METHODS:
        raise InputError(f"a whole car is reconstructed by {', '.join(METHODS)}, not "
                         f"{method!r}", "method")  # fmt: skip
    unknown = [k for k in options if k not in METHODS[method]]
    if unknown:
        takes = ", ".join(METHODS[method]) or "no options"
        raise InputError(f"{method} takes {takes}, not {unknown[0]}", unknown[0])


def choose_targets(
    model: Any,
    method: str,
    present: set[str],
    targets: tuple[str, ...] | None,
    validate: tuple[str, ...] | None,
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The targets and the held-out checks: as given, or the method's defaults (those
    of :func:`reconstruct_vehicle`).

    Parameters
    ----------
    model : HalfCar or FullCar
        The car.
    method : str
        The method.
    present : set of str
        The responses measured.
    targets, validate : tuple of str or None
        As asked.
    """
    wheels = tuple(f"accel_unsprung_{c}" for c in model.corner_names)
    points = [a.name for a in model.accelerometers if a.name in present]
    if targets is None:
        targets = wheels + tuple(points) if method == "kalman" else wheels
    elif method == "vrpc":
        _loop_targets(model, tuple(targets))
    targets = tuple(targets)
    if not targets:
        raise InputError("no target: give the responses to reconstruct from", "targets")
    for name in (*targets, *(validate or ())):
        response_kind(model, name)
    # the model's accelerometers the recording holds are always judged, with those asked
    checks = tuple(dict.fromkeys([*(validate or ()), *(p for p in points if p not in targets)]))
    both = [name for name in checks if name in targets]
    if both:
        raise InputError(f"{both[0]} is a target: a held-out check must not be one", "validate")
    return targets, checks


def reconstruct_vehicle(
    measured: Mapping[str, Any],
    fs: float,
    model: Any,
    method: str = "inverse",
    targets: tuple[str, ...] | None = None,
    validate: tuple[str, ...] | None = None,
    conditioning: Conditioning | None = None,
    time: np.ndarray | None = None,
    source: str | Path = "measured",
    uncertainty: Any = None,
    **options: Any,
) -> VehicleReconstruction:
    """Every corner's road of a half or full car from measured responses in memory
    (module notes): what :func:`reconstruct_vehicle_recording` does after reading.

    Parameters
    ----------
    measured : mapping
        Response name -> its samples in SI units (m/s^2, m, N), all on the same samples;
        more may be given than are used.
    fs : float
        Sample rate (Hz).
    model : HalfCar or FullCar
        The vehicle.
    method : {"inverse", "vrpc", "kalman", "rpc"}
        The whole car's inverse (causal from the wheels, or ``form="spectral"``, the
        default with other targets, from any: :mod:`equiroad.methods.inverse.vehicle_spectral`),
        Virtual RPC with a loop per wheel, its Kalman smoother, or iterative MIMO RPC
        (module notes).
    targets : tuple of str, optional
        The measured responses the estimate is made from: the inverse and Virtual RPC
        take every wheel's acceleration (the default, and RPC's); Kalman and RPC any
        set, Kalman's by default every wheel's acceleration and every accelerometer of
        the model that is measured.
    validate : tuple of str, optional
        Held-out responses, re-simulated against their measurement and not used; the
        model's measured accelerometers that are not targets always are. A travel's or
        a tyre force's mean is left out of its figures (its static zero).
    conditioning : Conditioning, optional
        As for :func:`equiroad.reconstruct`; mid-drive by default.
    time : ndarray, optional
        The samples' times (s); from 0 by default.
    source : str or Path
        Where the data came from, for the result.
    uncertainty : VehicleUncertainty, optional
        What the car's parameters are known to: its part goes into the band
        (:mod:`equiroad.methods.evidence.vehicle_band`); without it the band holds the noise's
        and the conditioning's parts only.
    **options
        The method's options (:data:`METHODS`).

    Returns
    -------
    VehicleReconstruction
    """

    start = _time.perf_counter()
    conditioning = conditioning or Conditioning()
    check_method(method, options)
    targets, validate = choose_targets(model, method, set(measured), targets, validate)
    missing = [name for name in (*targets, *validate) if name not in measured]
    if missing:
        raise InputError(f"no measured {missing[0]} (given: {', '.join(measured)})", "measured")
    wheels = tuple(f"accel_unsprung_{c}" for c in model.corner_names)
    signals = {}
    for name in (*targets, *validate):
        kind = response_kind(model, name)
        values = np.asarray(measured[name], dtype=float)
        conditioned, _ = windows.condition_measurement(conditioning, values,
                                                       kind.startswith("accel"),
                                                       SERIES_MAPPED_FROM)  # fmt: skip
        release(values)
        signals[name] = _on_disk(conditioned)  # on disk while the rest runs
        del values, conditioned
    if len({v.size for v in signals.values()}) > 1:
        raise InputError("the measured channels differ in length", "measured")
    corner_accels = {c: signals[w] for c, w in zip(model.corner_names, wheels, strict=True)
                     if w in signals}  # fmt: skip
    parameters: dict[str, Any] = {}
    raw: dict[str, Any]
    if method == "inverse":
        form = options.pop("form", None) or ("causal" if targets == wheels else "spectral")
        if form == "causal":
            from equiroad.methods.inverse.vehicle import vehicle_inverse

            if targets != wheels or options:
                raise InputError("the causal inverse takes every wheel's acceleration and no "
                                 "regularisation; form=spectral takes any targets",
                                 "form")  # fmt: skip
            raw = vehicle_inverse(corner_accels, fs, model,
                                  outputs=("excitation", "excitation_rate"))  # fmt: skip
        elif form == "spectral":
            from equiroad.methods.inverse.vehicle_spectral import vehicle_spectral_inverse

            raw = vehicle_spectral_inverse({n: signals[n] for n in targets}, fs, model, **options)
        else:
            raise InputError(f"must be causal or spectral, got {form!r}", "form")
        parameters = {"form": form}
    elif method == "vrpc":
        from equiroad.methods.vrpc.vehicle import vehicle_vrpc

        kinds = _loop_targets(model, targets)
        by_corner = {c: signals[f"{kinds[c]}_{c}"] for c in model.corner_names}
        raw = vehicle_vrpc(by_corner, fs, model, tracked=kinds, **options)
        if any(kind != "accel_unsprung" for kind in kinds.values()):
            raw = {k: v for k, v in raw.items() if not k.startswith("accel_simulated_")}
    elif method == "rpc":
        from equiroad.methods.rpc.vehicle import vehicle_rpc

        raw = vehicle_rpc({n: signals[n] for n in targets}, fs, model, **options)
        parameters = {k: v for k, v in raw["details"].items() if k != "history"}
        parameters["iterations_rms_error_pct"] = [h["rms_error_pct"]
                                                  for h in raw["details"]["history"]]  # fmt: skip
    else:
        from equiroad.methods.kalman.vehicle import vehicle_kalman

        start_kind = "moving" if conditioning.record == "mid-drive" else "rest"
        raw = vehicle_kalman({n: signals[n] for n in targets}, fs, model, start=start_kind,
                             **options)  # fmt: skip
        parameters = raw["parameters"]
    low_bands = {}
    if conditioning.is_identity:
        roads = {c: raw[f"excitation_{c}"] for c in model.corner_names}
    else:
        roads = {}
        for c in model.corner_names:
            road, part = windows.condition_excitation_parts(conditioning, raw[f"excitation_{c}"],
                                                            fs, SERIES_MAPPED_FROM)  # fmt: skip
            roads[c] = _on_disk(road)
            release(raw[f"excitation_{c}"])
            del road
            if part is not None:
                low_bands[c] = part
    n = next(iter(roads.values())).size
    wanted = list(dict.fromkeys([*wheels, *(a.name for a in model.accelerometers), *signals]))
    rates = _conditioned_rates(raw, roads, model, fs)
    in_loop = {c: raw[f"accel_simulated_{c}"] for c in model.corner_names
               if f"accel_simulated_{c}" in raw}  # fmt: skip
    del raw  # the estimator's own series, before the re-simulation and the band
    resimulated = resimulate_roads(roads, fs, model, conditioning.record == "mid-drive", rates,
                                   wanted)  # fmt: skip
    del rates
    roles = {name: (signals[name], "target" if name in targets else "held-out") for name in signals}
    times = _sample_times(n, fs) if time is None else offloaded(time, SERIES_MAPPED_FROM)
    # every series' pages back before the band's draws (a pass that reads one whole keeps
    # its pages: at three hours 275 MB of them stayed resident)
    release(*roads.values(), *signals.values(), *resimulated.values(), *in_loop.values(), times)
    std, band = _band(corner_accels, roads, fs, model, conditioning, uncertainty)
    return VehicleReconstruction(Path(source), model, times, roads, corner_accels, resimulated,
                                 conditioning, _time.perf_counter() - start, method, in_loop,
                                 roles, parameters, std, band, low_bands)  # fmt: skip


def _band(wheels, roads, fs, model, conditioning, uncertainty) -> tuple[dict, dict]:
    """The band, through the wheels' inverse (it needs them all), and what it holds."""
    if len(wheels) < len(model.corner_names):
        note = ("no band: it is taken through the whole car's inverse from every wheel's "
                "acceleration, and not every wheel is a target")  # fmt: skip
        return {}, {"note": note}
    from equiroad.methods.evidence.vehicle_band import vehicle_band

    std, parts = vehicle_band(wheels, roads, fs, model, conditioning, uncertainty)
    note = ("the model's uncertainty (the file's [uncertainty]), the noise's and the "
            "conditioning's, in each corner's trusted band" if uncertainty is not None else
            "the noise's and the conditioning's only: the model file gives no uncertainty "
            "(equiroad identify writes one)")  # fmt: skip
    return std, {"note": note} | parts
