"""Records as a test engineer meets them, and short events: two tables of ``compare``.

**Measured as it comes** (:func:`measured_as_it_comes`): a car other than Table 1
(:data:`OTHER_CAR`, a heavy SUV corner) on an ISO 8608 class C road at 20 m/s, simulated
from rest for ``duration_s + cut_s`` seconds at 2 kHz; the first ``cut_s`` seconds are cut
off (the record starts mid-drive); white noise of 0.5 % of the acceleration's RMS and a
0.1 m/s^2 sensor offset are added; the record is written and read back in g (a logger's
unit, 12 significant digits); the same again with +1 g of gravity. Every estimator runs
with its defaults and the default conditioning (:mod:`equiroad.methods.conditioning.steps`).
Judged over the whole record: the in-band (0.5-25 Hz) RMS error in % of the true road's
in-band RMS, the estimate's peak-to-peak over the true road's, and the largest difference
between the results with and without gravity.

**Events** (:func:`event_errors`): a 30 mm raised-cosine bump 0.5 m long, a 20 mm
pothole 0.6 m long and a 30 mm kerb, both with 50 mm rounded edges, and the 10 m
Belgian-block section of ASAM OpenCRG (its centre line, seen through a tyre contact of
0.1 m; with the ``opencrg`` extra), driven at 10 and 20 m/s, 4 s records at 2 kHz that
start and end at rest (``record="event"``), on the paper's car. Judged over the whole
record: the peak error in % of the event's height (the Belgian block's: its peak to
peak, 105 mm) and the RMS error (mm).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from equiroad.analysis.excitations import event_excitation, fade_ends, profile_excitation
from equiroad.analysis.metrics import band_rms
from equiroad.constants import STANDARD_GRAVITY_M_S2
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.reconstruct import reconstruct
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.sampling import sampled_measurement

__all__ = [
    "BELGIAN_BLOCK_ENVELOPE_M",
    "EVENTS",
    "EVENT_DURATION_S",
    "EVENT_FS",
    "EVENT_SPEEDS_M_S",
    "MEASURED",
    "OTHER_CAR",
    "belgian_block_profile",
    "event_errors",
    "measured_as_it_comes",
    "measured_recording",
]

#: A heavy SUV corner: parameters far from Table 1.
OTHER_CAR = QuarterCar(
    unsprung_mass=75.0, sprung_mass=650.0, tyre_stiffness=260000.0, tyre_damping=150.0,
    suspension_stiffness=42000.0, suspension_damping=4200.0,
)  # fmt: skip

#: The "measured as it comes" scenario (issue 13's target).
MEASURED: dict[str, Any] = {
    "iso_class": "C",
    "speed_m_s": 20.0,
    "duration_s": 300.0,
    "cut_s": 10.0,
    "fs": 2000.0,
    "noise_pct": 0.5,
    "offset_m_s2": 0.1,
    "seed": 1,
}

#: Events: kind -> (height or depth m, length m, edge rounding m).
EVENTS: dict[str, tuple[float, float, float]] = {
    "bump": (0.030, 0.5, 0.0),
    "pothole": (0.020, 0.6, 0.05),
    "kerb": (0.030, 0.0, 0.05),
}
EVENT_SPEEDS_M_S = (10.0, 20.0)
#: Sample rate (Hz) and length (s) of the event records.
EVENT_FS = 2000.0
EVENT_DURATION_S = 4.0
#: The Belgian block's tyre contact length (m) for the events table.
BELGIAN_BLOCK_ENVELOPE_M = 0.1


def measured_recording(
    duration_s: float = MEASURED["duration_s"], gravity: bool = False, **overrides: Any
) -> tuple[np.ndarray, np.ndarray, float]:
    """The scenario's measured acceleration (m/s^2, through g with 12 digits), the true
    excitation beneath the wheel over the record (m) and the sample rate (Hz).

    Parameters
    ----------
    duration_s : float
        Length of the record (s), after the cut.
    gravity : bool
        Add +1 g.
    **overrides
        Any key of :data:`MEASURED`.
    """
    spec = MEASURED | overrides
    fs, cut = spec["fs"], round(spec["cut_s"] * spec["fs"])
    t, h = road_excitation(
        spec["speed_m_s"], duration_s + spec["cut_s"], fs, gd_of_class(spec["iso_class"]),
        seed=spec["seed"],
    )  # fmt: skip
    h = fade_ends(t, h)
    accel = simulate(h, fs, OTHER_CAR, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
    h, accel = h[cut:], accel[cut:]
    rng = np.random.default_rng(spec["seed"] + 100)
    accel = accel + spec["noise_pct"] / 100 * np.std(accel) * rng.standard_normal(accel.size)
    accel = accel + spec["offset_m_s2"] + (STANDARD_GRAVITY_M_S2 if gravity else 0.0)
    in_g = np.array([float(f"{v:.12g}") for v in accel / STANDARD_GRAVITY_M_S2])
    return in_g * STANDARD_GRAVITY_M_S2, h, fs


def measured_as_it_comes(
    estimators: dict[str, dict],
    duration_s: float = MEASURED["duration_s"],
    progress: Callable[[str], None] | None = None,
) -> dict[str, dict[str, float]]:
    """Every estimator on the scenario, with and without gravity (see the module notes).

    Parameters
    ----------
    estimators : dict
        Name -> keyword arguments of :func:`equiroad.reconstruct`.
    duration_s : float
        Length of the record (s).
    progress : callable, optional
        ``progress(estimator_name)`` after each one.

    Returns
    -------
    dict
        Name -> ``in_band_error_pct``, ``ptp_ratio``, ``gravity_difference_m``,
        ``wall_s`` (without gravity).
    """
    plain, truth, fs = measured_recording(duration_s)
    heavy, _, _ = measured_recording(duration_s, gravity=True)
    band_truth = float(band_rms(truth, fs))
    rows = {}
    for name, settings in estimators.items():
        start = time.perf_counter()
        rec = reconstruct(plain, fs, OTHER_CAR, **settings)
        wall = time.perf_counter() - start
        with_gravity = reconstruct(heavy, fs, OTHER_CAR, **settings)
        rows[name] = {
            "in_band_error_pct": 100 * float(band_rms(rec.excitation - truth, fs)) / band_truth,
            "ptp_ratio": float(np.ptp(rec.excitation) / np.ptp(truth)),
            "gravity_difference_m": float(np.max(np.abs(with_gravity.excitation - rec.excitation))),
            "wall_s": wall,
        }
        if progress is not None:
            progress(name)
    return rows


def event_errors(
    estimators: dict[str, dict],
    model: QuarterCar | None = None,
    fs: float = EVENT_FS,
    duration_s: float = EVENT_DURATION_S,
    progress: Callable[[str], None] | None = None,
) -> dict[str, dict[str, dict[str, float]]]:
    """Every estimator on every event at every speed (see the module notes).

    Parameters
    ----------
    estimators : dict
        Name -> keyword arguments of :func:`equiroad.reconstruct`.
    model : QuarterCar, optional
        The paper's car by default.
    fs, duration_s : float
        Sample rate (Hz) and record length (s).
    progress : callable, optional
        ``progress(label)`` after each event.

    Returns
    -------
    dict
        ``"<event> <speed> m/s"`` -> estimator name -> ``peak_error_pct`` (of the
        height), ``rms_error_mm``.
    """
    model = QuarterCar.paper() if model is None else model
    event = Conditioning(record="event")
    table: dict[str, dict[str, dict[str, float]]] = {}
    cases = []
    for kind, (height, length, rounding) in EVENTS.items():
        for speed in EVENT_SPEEDS_M_S:
            drive_over = partial(event_excitation, kind, height, length, speed,
                                 duration_s=duration_s, rounding_m=rounding)  # fmt: skip
            _, h, accel = sampled_measurement(drive_over, fs, model)
            cases.append((f"{kind} {speed:g} m/s", h, accel, height))
    profile = belgian_block_profile()
    if profile is not None:
        for speed in EVENT_SPEEDS_M_S:
            block = partial(profile_excitation, *profile, speed, duration_s=duration_s,
                            envelope_m=BELGIAN_BLOCK_ENVELOPE_M)  # fmt: skip
            _, h, accel = sampled_measurement(block, fs, model)
            cases.append((f"belgian block {speed:g} m/s", h, accel, float(np.ptp(h))))
    for label, h, accel, height in cases:
        row: dict[str, dict[str, float]] = {}
        for name, settings in estimators.items():
            rec = reconstruct(accel, fs, model, conditioning=event, **settings)
            error = rec.excitation - h
            row[name] = {
                "peak_error_pct": 100 * float(np.max(np.abs(error))) / height,
                "rms_error_mm": 1e3 * float(np.sqrt(np.mean(error**2))),
            }
        table[label] = row
        if progress is not None:
            progress(label)
    return table


def belgian_block_profile() -> tuple[np.ndarray, np.ndarray] | None:
    """The shipped Belgian block's centre line ``(distance_m, elevation_m)``, or None
    without the ``opencrg`` extra."""
    from equiroad.errors import MissingDependency
    from equiroad.io.opencrg import belgian_block_path, read_crg_profile

    try:
        return read_crg_profile(belgian_block_path())
    except MissingDependency:
        return None
