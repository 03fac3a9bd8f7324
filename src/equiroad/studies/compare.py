"""Every estimator on the paper's verification suite and on noisy ISO 8608 roads.

Cases:

- sines of 3 mm at 1, 5, 12, 25 Hz, noise-free, measured at 10 kHz, 30 s long, starting
  abruptly from rest and reconstructed as such (``record="from-rest"``: nothing
  detrended); the maximum error in % of the amplitude over the whole record after its
  first second, the last seconds included;
- the chirp 0.1-30 Hz over 30 s: the largest |H1| - 1 over 1-25 Hz (%);
- the sines, the chirp and the events are measured as a sensor samples the continuous
  car (:mod:`equiroad.studies.sampling`), not with ``simulate``'s own interpolation;
- "measured as it comes" and the durability events (:mod:`equiroad.studies.measured`):
  a mid-drive record of another car with noise, an offset and gravity, judged over the
  whole record; a bump, a pothole and a kerb at 10 and 20 m/s;
- a class C road at 20 m/s, 200 s at 1 kHz, with white noise of 5 % of the
  acceleration RMS, 4 seeds: the in-band (0.5-25 Hz) RMS error (the tuning metric), mean
  over the seeds, beside the Wiener bound for the known road and noise spectra;
- wall time of each method on 30 s of 1 kHz data;
- the whole car against four independent quarter cars
  (:mod:`equiroad.studies.whole_car`).

The Wiener bound is the error of the best linear estimator given the road's PSD S_h and
the noise's S_n: S_e = S_h S_n / (S_h |H_a|^2 + S_n), H_a the acceleration response,
weighted by the band filter's |B|^4 (it is applied forwards and backwards) and
integrated over frequency.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from equiroad.analysis.excitations import fade_ends, linear_chirp, sine
from equiroad.analysis.metrics import band_rms
from equiroad.analysis.spectra import transfer_h1
from equiroad.methods.conditioning.steps import Conditioning
from equiroad.methods.reconstruct import reconstruct
from equiroad.models.quarter_car import QuarterCar
from equiroad.models.simulate import simulate
from equiroad.road.iso8608 import gd_of_class, road_excitation
from equiroad.studies.bounds import wiener_bound_for
from equiroad.studies.measured import (
    EVENT_DURATION_S,
    EVENT_FS,
    EVENT_SPEEDS_M_S,
    EVENTS,
    MEASURED,
    event_errors,
    measured_as_it_comes,
)
from equiroad.studies.sampling import sampled_measurement

__all__ = [
    "ESTIMATORS",
    "ROAD",
    "SEEDS",
    "SINE_DURATION_S",
    "SINE_FS",
    "SINE_JUDGED_FROM_S",
    "TARGET_CASE",
    "TARGET_SETS",
    "run_comparison",
    "target_comparison",
    "wiener_bound",
]

SINE_FS = 10_000.0
SINE_DURATION_S = 30.0
#: The sines are judged from this time (s) to the end of the record.
SINE_JUDGED_FROM_S = 1.0
ROAD: dict[str, Any] = {
    "iso_class": "C",
    "speed_m_s": 20.0,
    "duration_s": 200.0,
    "fs": 1000.0,
    "noise_pct": 5.0,
}
SEEDS = (0, 1, 2, 3)
OTHER_CAR_LABEL = "SUV corner, class C, 20 m/s, 2 kHz, 0.5 % noise, 0.1 m/s² offset"

#: The estimators compared, with their settings.
ESTIMATORS: dict[str, dict] = {
    "vrpc": {"method": "vrpc"},
    "inverse": {"method": "inverse"},
    "rpc": {"method": "rpc"},
    "kalman": {"method": "kalman"},
}


def wiener_bound(
    model: QuarterCar, gd_n0: float, speed: float, noise_rms: float, fs: float
) -> float:
    """Smallest in-band RMS excitation error (m) of any linear estimator from the wheel
    acceleration (:func:`equiroad.studies.bounds.wiener_bound_for` for that target).

    Parameters
    ----------
    model : QuarterCar
        The linear model.
    gd_n0 : float
        Road G_d(n0) (m^3).
    speed : float
        Speed (m/s).
    noise_rms : float
        White measurement-noise RMS (m/s^2).
    fs : float
        Sample rate (Hz).
    """
    return wiener_bound_for(model, ("accel_unsprung",), [noise_rms], fs, gd_n0, speed)


#: The targets compared (kalman and the spectral inverse on each, with its own bound).
TARGET_SETS = (
    ("accel_unsprung",), ("accel_sprung",), ("suspension_deflection",), ("tyre_force",),
    ("accel_unsprung", "accel_sprung"),
)  # fmt: skip
#: Their road and noise: class C at 20 m/s, 120 s at 1 kHz from rest, 1 % noise each.
TARGET_CASE: dict[str, Any] = {"iso_class": "C", "speed_m_s": 20.0, "duration_s": 120.0,
                               "fs": 1000.0, "noise_pct": 1.0, "seed": 3}  # fmt: skip


def target_comparison(model: QuarterCar | None = None) -> list[dict[str, Any]]:
    """Every target set of :data:`TARGET_SETS` on :data:`TARGET_CASE`: kalman's and the
    inverse's in-band error (within the set's useful band) beside its Wiener bound.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.

    Returns
    -------
    list of dict
        ``targets``, ``useful_band_hz``, ``wiener_bound_mm``, ``kalman_mm``,
        ``kalman_over_bound``, ``inverse_mm``, ``inverse_over_bound``.
    """
    from equiroad.studies.bounds import useful_band

    model = QuarterCar.paper() if model is None else model
    case = TARGET_CASE
    fs, gd = case["fs"], gd_of_class(case["iso_class"])
    t, h = road_excitation(case["speed_m_s"], case["duration_s"], fs, gd, seed=case["seed"])
    h = fade_ends(t, h)
    clean = simulate(h, fs, model, excitation_rate=np.gradient(h, 1 / fs))
    rng = np.random.default_rng(case["seed"])
    sigma = {}
    measured = {}
    for name in ("accel_unsprung", "accel_sprung", "suspension_deflection", "tyre_force"):
        y = getattr(clean, name)
        sigma[name] = case["noise_pct"] / 100 * float(np.std(y))
        measured[name] = y + sigma[name] * rng.standard_normal(y.size)
    from_rest = Conditioning(record="from-rest")
    out = []
    for targets in TARGET_SETS:
        noise = [sigma[n] for n in targets]
        band = useful_band(model, targets, noise, fs, gd, case["speed_m_s"])
        if band is None:
            continue
        bound = wiener_bound_for(model, targets, noise, fs, gd, case["speed_m_s"], band_hz=band)
        row: dict[str, Any] = {"targets": list(targets), "useful_band_hz": list(band),
                               "wiener_bound_mm": 1e3 * bound}  # fmt: skip
        for method in ("kalman", "inverse"):
            # (the wheel alone is the causal inverse, which weighs no channels)
            weights: dict[str, Any] = (
                {} if method == "inverse" and targets == ("accel_unsprung",) else {"noise": noise}
            )
            rec = reconstruct(measured, fs, model, method, target=targets,
                              conditioning=from_rest, **weights)  # fmt: skip
            error = float(band_rms(rec.excitation - h, fs, band_hz=band, settle_s=1.0))
            row[f"{method}_mm"] = 1e3 * error
            row[f"{method}_over_bound"] = error / bound
        out.append(row)
    return out


def _with_noise(settings: dict, noise) -> dict:
    """Kalman told the noise level (as the Wiener bound is)."""
    return settings | {"noise": noise} if settings["method"] == "kalman" else dict(settings)


def _run(name: str, settings: dict, accel: np.ndarray, fs: float, model, noise=None, **more):
    start = time.perf_counter()
    rec = reconstruct(accel, fs, model, **_with_noise(settings, noise), **more)
    return rec, time.perf_counter() - start


def run_comparison(
    model: QuarterCar | None = None,
    estimators: dict[str, dict] | None = None,
    seeds=SEEDS,
    progress: Callable[[str, int, int], None] | None = None,
    examples: dict | None = None,
    measured_s: float = MEASURED["duration_s"],
    whole_car_s: float | None = None,
) -> dict:
    """Run every case for every estimator; return the table as plain data.

    When ``examples`` is a dict it receives the records behind the figures: ``"chirp"``
    and ``"road"`` (the first seed), each ``{"truth", "fs", "estimates": {name: rec}}``,
    the road also with ``"seed"`` and ``"speed_m_s"``.

    Parameters
    ----------
    model : QuarterCar, optional
        The paper's car by default.
    estimators : dict, optional
        Name -> keyword arguments of :func:`equiroad.reconstruct`.
    seeds : tuple of int
        Seeds of the noisy road cases.
    progress : callable, optional
        ``progress(task, done, total)``.
    examples : dict, optional
        Filled with the records behind the figures (see above).
    measured_s : float
        Length (s) of the "measured as it comes" record (5 min by default).
    whole_car_s : float, optional
        Length (s) of the whole car's noisy drive
        (:func:`~equiroad.studies.whole_car.whole_car_comparison`; its own by default);
        0 leaves the whole car out.
    """
    model = QuarterCar.paper() if model is None else model
    estimators = ESTIMATORS if estimators is None else estimators
    rows: dict[str, dict[str, Any]] = {
        name: {"method": name, "cases": {}, "wall_s": {}} for name in estimators
    }
    # progress counts samples processed (each estimator's cost is about linear in them),
    # so that an estimate of the whole run's time from its first cases holds
    sine_n = SINE_DURATION_S * SINE_FS
    road_n = ROAD["duration_s"] * ROAD["fs"]
    measured_n = 2 * measured_s * MEASURED["fs"]  # with and without gravity
    event_n = EVENT_DURATION_S * EVENT_FS * len(estimators)
    timing_n = 30.0 * 1000.0
    from equiroad.studies.whole_car import WHOLE_CAR_CASE

    car_s = WHOLE_CAR_CASE["duration_s"] if whole_car_s is None else float(whole_car_s)
    # the whole car's estimators cost about ten quarter-car runs of its record
    car_n = 10 * car_s * WHOLE_CAR_CASE["fs"]
    total = round(
        len(estimators) * (5 * sine_n + len(seeds) * road_n + measured_n + timing_n)
        + (len(EVENTS) + 1) * len(EVENT_SPEEDS_M_S) * event_n
        + car_n
    )
    done = 0

    def tick(label: str, samples: float) -> None:
        nonlocal done
        done = min(done + round(samples), total)
        if progress is not None:
            progress(label, done, total)

    from_rest = Conditioning(record="from-rest")
    for f in (1.0, 5.0, 12.0, 25.0):
        t, h, accel = sampled_measurement(partial(sine, 0.003, f, SINE_DURATION_S), SINE_FS, model)
        judged = t >= SINE_JUDGED_FROM_S
        for name, settings in estimators.items():
            rec, wall = _run(name, settings, accel, SINE_FS, model, 0.0, conditioning=from_rest)
            err = 100 * float(np.max(np.abs(rec.excitation - h)[judged])) / 0.003
            rows[name]["cases"][f"sine {f:g} Hz max error % (after 1 s)"] = err
            rows[name]["wall_s"][f"sine {f:g} Hz"] = wall
            tick(f"sine {f:g} Hz", sine_n)
    t, h, accel = sampled_measurement(partial(linear_chirp, 0.003, 0.1, 30.0, 30.0), SINE_FS, model)
    chirp_records = {}
    for name, settings in estimators.items():
        rec, wall = _run(name, settings, accel, SINE_FS, model, 0.0, conditioning=from_rest)
        chirp_records[name] = rec
        freq, h1, _ = transfer_h1(h, rec.excitation, SINE_FS, segment_s=4.0)
        band = (freq >= 1.0) & (freq <= 25.0)
        rows[name]["cases"]["chirp max |H1|-1 % (1-25 Hz)"] = float(
            np.max(np.abs(np.abs(h1[band]) - 1)) * 100
        )
        rows[name]["wall_s"]["chirp"] = wall
        tick("chirp", sine_n)
    if examples is not None:
        examples["chirp"] = {"truth": h, "fs": SINE_FS, "estimates": chirp_records}

    gd = gd_of_class(ROAD["iso_class"])
    fs = ROAD["fs"]
    errors: dict[str, list[float]] = {name: [] for name in estimators}
    bounds = []
    for seed in seeds:
        rng = np.random.default_rng(100 + seed)
        t, h = road_excitation(ROAD["speed_m_s"], ROAD["duration_s"], fs, gd, seed=seed)
        h = fade_ends(t, h)
        clean = simulate(h, fs, model, excitation_rate=np.gradient(h, 1 / fs)).accel_unsprung
        noise_rms = ROAD["noise_pct"] / 100 * float(np.std(clean))
        accel = clean + rng.standard_normal(clean.size) * noise_rms
        bounds.append(wiener_bound(model, gd, ROAD["speed_m_s"], noise_rms, fs))
        road_records = {}
        for name, settings in estimators.items():
            rec, _ = _run(name, settings, accel, fs, model, noise=noise_rms)
            road_records[name] = rec
            errors[name].append(float(band_rms(rec.excitation - h, fs, settle_s=1.0)))
            tick(f"road seed {seed}", road_n)
        if examples is not None and "road" not in examples:
            examples["road"] = {
                "truth": h, "fs": fs, "estimates": road_records, "seed": seed,
                "speed_m_s": ROAD["speed_m_s"],
            }  # fmt: skip
    bound = float(np.mean(bounds))
    label = f"class {ROAD['iso_class']} {ROAD['speed_m_s']:g} m/s, {ROAD['noise_pct']:g} % noise"
    for name in estimators:
        mean_error = float(np.mean(errors[name]))
        rows[name]["cases"][f"{label}: in-band error mm"] = mean_error * 1e3
        rows[name]["cases"][f"{label}: error / Wiener bound"] = mean_error / bound

    for name, row in measured_as_it_comes(
        estimators, measured_s, progress=lambda name: tick("measured as it comes", measured_n)
    ).items():
        label = f"measured as it comes ({measured_s:g} s, {OTHER_CAR_LABEL})"
        rows[name]["cases"][f"{label}: in-band error %"] = row["in_band_error_pct"]
        rows[name]["cases"][f"{label}: peak to peak / true"] = row["ptp_ratio"]
        rows[name]["cases"][f"{label}: with gravity, largest difference mm"] = (
            1e3 * row["gravity_difference_m"]
        )
        rows[name]["wall_s"]["measured as it comes"] = row["wall_s"]
    noise_free = {name: _with_noise(settings, 0.0) for name, settings in estimators.items()}
    events = event_errors(noise_free, model, progress=lambda label: tick(label, event_n))
    for label, by_name in events.items():
        for name, row in by_name.items():
            rows[name]["cases"][f"{label}: peak error % of height"] = row["peak_error_pct"]
            rows[name]["cases"][f"{label}: RMS error mm"] = row["rms_error_mm"]

    timing = simulate(road_excitation(20.0, 30.0, 1000.0, gd, seed=9)[1], 1000.0, model)
    for name, settings in estimators.items():
        _, wall = _run(name, settings, timing.accel_unsprung, 1000.0, model, noise="1%")
        rows[name]["wall_s"]["30 s at 1 kHz"] = wall
        tick("timing", timing_n)
    target_rows = target_comparison(model)
    tick("targets", 0)
    whole_car = None
    if car_s > 0:
        from equiroad.studies.whole_car import whole_car_comparison

        whole_car = whole_car_comparison(
            duration_s=car_s,
            progress=lambda label, k, n: tick(label, car_n / n),
        )  # fmt: skip
    return {
        "estimators": list(rows.values()),
        "targets": target_rows,
        "whole_car": whole_car,
        "wiener_bound_mm": bound * 1e3,
        "road": ROAD,
        "seeds": list(seeds),
        "sine_judged_from_s": SINE_JUDGED_FROM_S,
        "measured": MEASURED | {"duration_s": measured_s},
        "events": {
            k: {"height_m": v[0], "length_m": v[1], "rounding_m": v[2]} for k, v in EVENTS.items()
        },
    }
